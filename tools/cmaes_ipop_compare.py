#!/usr/bin/env python3
"""Rastrigin 10-D with IPOP: this crate's whole distribution of evaluations against pycma's.

The median of IPOP's evaluations is that of a bimodal distribution (success at λ = 174 after
about 60k evaluations, or at λ = 349 after about 96k), so over a few dozen seeds it lands wherever
the middle run falls. This compares the two distributions as wholes: medians and quartiles with
bootstrap intervals, the share of runs done by 80k evaluations (by λ = 174), and a Mann-Whitney
rank test.

    CMAES_RASTRIGIN_SEEDS=201 CMAES_RASTRIGIN_EACH=1 cargo bench --bench cmaes_quality > ours.txt
    python3 tools/cmaes_ipop_compare.py ours.txt 201 [pycma.txt]

pycma 4.6 (`pip install cma==4.6.0`) runs seeds 1…SEEDS with `cma.fmin(rastrigin, 10 * [3.0],
2.0, {"seed": s, "ftarget": 1e-8}, restarts=9, incpopsize=2)` (about 8 s a run); with a third
argument its runs are read from (and, when it does not exist, written to) that file, one
`seed evaluations` line each. Needs numpy (and cma, when pycma is run).
"""

import math
import os
import re
import sys

import numpy as np


def rastrigin(x):
    x = np.asarray(x)
    return 10.0 * len(x) + float(np.sum(x * x - 10.0 * np.cos(2.0 * np.pi * x)))


def ours(path):
    runs = []
    pattern = re.compile(r"rastrigin-10 IPOP seed (\d+): (\d+) evaluations, f (\S+)")
    with open(path) as f:
        for line in f:
            m = pattern.search(line)
            if m:
                runs.append((int(m.group(2)), float(m.group(3)) < 1e-8))
    if not runs:
        sys.exit(f"{path}: no 'rastrigin-10 IPOP seed' lines (run the bench with CMAES_RASTRIGIN_EACH=1)")
    return runs


def pycma(seeds, cache):
    if cache and os.path.exists(cache):
        with open(cache) as f:
            rows = [line.split() for line in f if line.strip()]
        return [(int(r[1]), r[2] == "True") for r in rows][:seeds]
    import warnings

    import cma

    warnings.filterwarnings("ignore")
    runs = []
    for s in range(1, seeds + 1):
        res = cma.fmin(rastrigin, 10 * [3.0], 2.0, {"seed": s, "verbose": -9, "ftarget": 1e-8},
                       restarts=9, incpopsize=2)
        runs.append((int(res[3]), bool(res[1] < 1e-8)))
    if cache:
        with open(cache, "w") as f:
            for s, (e, ok) in enumerate(runs, 1):
                f.write(f"{s} {e} {ok}\n")
    return runs


def bootstrap(a, stat, rng, k=4000):
    values = [stat(rng.choice(a, len(a))) for _ in range(k)]
    return np.percentile(values, [2.5, 97.5])


def mann_whitney(a, b):
    """Two-sided p of the rank-sum test, normal approximation with the tie correction."""
    x = np.concatenate([a, b])
    order = np.argsort(x, kind="mergesort")
    ranks = np.empty(len(x))
    sorted_x = x[order]
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and sorted_x[j + 1] == sorted_x[i]:
            j += 1
        ranks[order[i:j + 1]] = (i + j) / 2.0 + 1.0
        i = j + 1
    n1, n2 = len(a), len(b)
    u = ranks[:n1].sum() - n1 * (n1 + 1) / 2.0
    _, counts = np.unique(x, return_counts=True)
    n = n1 + n2
    var = n1 * n2 / 12.0 * ((n + 1) - np.sum(counts**3 - counts) / (n * (n - 1)))
    z = (u - n1 * n2 / 2.0) / math.sqrt(var)
    return u / (n1 * n2), math.erfc(abs(z) / math.sqrt(2.0))


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    seeds = int(sys.argv[2])
    mine = ours(sys.argv[1])[:seeds]
    theirs = pycma(seeds, sys.argv[3] if len(sys.argv) > 3 else None)
    rng = np.random.default_rng(1)
    arrays = {}
    for name, runs in (("throwkit", mine), ("pycma", theirs)):
        ok = np.array([e for e, s in runs if s], dtype=float)
        arrays[name] = ok
        lo, hi = bootstrap(ok, np.median, rng)
        q1, med, q3 = np.percentile(ok, [25, 50, 75])
        by174 = np.mean(ok <= 80_000)
        print(f"{name:>8}: {len(ok)}/{len(runs)} successes, median {med:,.0f} (95 % bootstrap "
              f"{lo:,.0f}-{hi:,.0f}), quartiles {q1:,.0f} / {q3:,.0f}, done by 80k: {by174:.2f}, "
              f"mean log10 {np.mean(np.log10(ok)):.4f}")
    a, b = arrays["throwkit"], arrays["pycma"]
    share, p = mann_whitney(a, b)
    print(f"P(throwkit run > pycma run) = {share:.3f} (0.5: alike), Mann-Whitney two-sided p = {p:.2f}")
    diffs = [np.mean(np.log10(rng.choice(a, len(a)))) - np.mean(np.log10(rng.choice(b, len(b))))
             for _ in range(4000)]
    lo, hi = np.percentile(diffs, [2.5, 97.5])
    print(f"geometric-mean ratio throwkit / pycma: {10 ** np.mean(diffs):.3f} "
          f"(95 % bootstrap {10 ** lo:.3f}-{10 ** hi:.3f})")


if __name__ == "__main__":
    main()
