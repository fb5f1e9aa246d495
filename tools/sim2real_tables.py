#!/usr/bin/env python3
"""Re-measures the sim2real README's three paper-experiment tables.

Runs `paper_experiment --json` for every preset, seeds 1-5 and the methods paper, residual,
effects, robust and online (325 runs, two at a time by default; ~17 min on 2 cores), and prints the tables as the README has
them (means over the seeds). Build first: `cargo build --release --example paper_experiment`.

    python3 tools/sim2real_tables.py [--jobs 2] [--seeds 5] [--cache FILE] [--methods robust,online]

`--methods` runs only those methods (the tables show "—" where a method was not run).

`--cache FILE` keeps every run's JSON (one per line) so that a second call only prints.
"""

import argparse
import collections
import concurrent.futures
import json
import os
import subprocess
import sys

PRESETS = [
    "ideal", "paper_noise", "tracking_lag", "servo", "joint_offset", "release_delay",
    "ball_offset", "finger_slip", "drag", "vision_bias", "paper_like", "wind", "base_sway",
]
METHODS = ["paper", "residual", "effects", "robust", "online"]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "target", "release", "examples", "paper_experiment")


def run(preset, method, seed):
    out = subprocess.run(
        [BINARY, "--preset", preset, "--method", method, "--seed", str(seed), "--json"],
        check=True, capture_output=True, text=True, cwd=ROOT,
    ).stdout
    d = json.loads(out)
    d["seed"] = seed
    return d


def mean(runs, key):
    return sum(r[key] for r in runs) / len(runs) if runs else float("nan")


def counts(values):
    c = collections.Counter(values)
    return ", ".join(f"{k} {c[k]}" for k in sorted(c))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--cache")
    ap.add_argument("--methods", default=",".join(METHODS))
    a = ap.parse_args()
    methods = a.methods.split(",")
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        sys.exit(f"--methods: unknown {unknown} (methods: {', '.join(METHODS)})")
    if not os.path.exists(BINARY):
        sys.exit("build first: cargo build --release --example paper_experiment")
    results = []
    if a.cache and os.path.exists(a.cache):
        with open(a.cache) as f:
            results = [json.loads(line) for line in f if line.strip()]
    done = {(r["preset"], r["method"], r["seed"]) for r in results}
    todo = [(p, m, s) for p in PRESETS for m in methods for s in range(1, a.seeds + 1)
            if (p, m, s) not in done]
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for d in pool.map(lambda t: run(*t), todo):
            results.append(d)
            if a.cache:
                with open(a.cache, "a") as f:
                    f.write(json.dumps(d) + "\n")
    by = collections.defaultdict(list)
    for r in results:
        if r["seed"] <= a.seeds:
            by[(r["preset"], r["method"])].append(r)

    print("| preset | gap (training RMS) | correction: training RMS | leave-one-out RMS | "
          "success, corrected | success, uncorrected | noise ceiling | repeat spread |")
    print("|---|---|---|---|---|---|---|---|")
    for p in PRESETS:
        r = by[(p, "paper")]
        print(f"| `{p}` | {mean(r, 'training_rms_before'):.3f} m | "
              f"{mean(r, 'training_rms_after'):.3f} m | {mean(r, 'loo_rms'):.3f} m | "
              f"{mean(r, 'success_rate'):.2f} | {mean(r, 'success_rate_uncorrected'):.2f} | "
              f"{mean(r, 'noise_ceiling'):.2f} | {mean(r, 'repeat_spread'):.3f} m |")
    print()

    def sm(r):
        return f"{mean(r, 'success_rate'):.2f} / {mean(r, 'miss_rms'):.3f} m" if r else "—"

    print("| preset | uncorrected: success / miss RMS | paper: success / miss RMS | residual: "
          "success / miss RMS (forms) | effects + residual: success / miss RMS (effects added) | "
          "noise ceiling (effects plans) |")
    print("|---|---|---|---|---|---|")
    for p in PRESETS:
        pa, re, ef = by[(p, "paper")], by[(p, "residual")], by[(p, "effects")]
        forms = counts(r["correction_form"] for r in re)
        added = counts("+".join(r["effects_added"]) or "none" for r in ef)
        print(f"| `{p}` | {mean(pa, 'success_rate_uncorrected'):.2f} / "
              f"{mean(pa, 'miss_rms_uncorrected'):.3f} m | {sm(pa)} | {sm(re)} ({forms}) | "
              f"{sm(ef)} ({added}) | {mean(ef, 'noise_ceiling'):.2f} |")
    print()

    print("| preset | paper | residual | effects + residual | robust (effects + residual + "
          "jitter-robust) | online (robust, learning from every throw) | noise ceiling: effects / "
          "robust / online plans |")
    print("|---|---|---|---|---|---|---|")
    for p in PRESETS:
        pa, re, ef, ro, on = (by[(p, m)] for m in METHODS)
        print(f"| `{p}` | {sm(pa)} | {sm(re)} | {sm(ef)} | {sm(ro)} | {sm(on)} | "
              f"{mean(ef, 'noise_ceiling'):.2f} / {mean(ro, 'noise_ceiling'):.2f} / "
              f"{mean(on, 'noise_ceiling'):.2f} |")
    print()
    for m in ["robust", "online"]:
        rs = sorted(by[("paper_like", m)], key=lambda r: r["seed"])
        print(f"paper_like {m} per seed:", ", ".join(f"{r['success_rate']:.2f}" for r in rs))


if __name__ == "__main__":
    main()
