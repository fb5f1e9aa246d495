"""Single pycma runs on Rastrigin 10-D at each population size IPOP passes through (pycma's sequence; 30 seeds each),
next to `CMAES_RASTRIGIN_LAMBDAS=1 cargo bench --bench cmaes_quality`; also prints pycma's strategy
parameters at those sizes, for comparison with the tutorial's (`cmaes::Params`).

    pip install cma && python3 tools/cmaes_rastrigin_lambdas.py
"""
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import cma  # noqa: E402


def rastrigin(x):
    x = np.asarray(x)
    return 10 * len(x) + float(np.sum(x * x - 10 * np.cos(2 * np.pi * x)))


def main():
    for lam in [10, 21, 43, 87, 174, 349]:
        ok, failed = [], []
        for s in range(30):
            es = cma.CMAEvolutionStrategy(10 * [3.0], 2.0, {"seed": 1000 + s, "verbose": -9,
                                                           "ftarget": 1e-8, "popsize": lam})
            while not es.stop():
                x = es.ask()
                es.tell(x, [rastrigin(v) for v in x])
            (ok if es.result.fbest < 1e-8 else failed).append(es.result.evaluations)
        a = es.adapt_sigma
        print(f"pycma rastrigin-10 λ = {lam:3}: {len(ok):2}/30 single runs succeed; mean evaluations "
              f"{np.mean(ok) if ok else 0:6.0f} (successes), {np.mean(failed) if failed else 0:6.0f} "
              f"(failures); c_sigma {a.cs:.4f}, d_sigma {a.damps:.4f}, c_1 {es.sp.c1:.5f}, "
              f"c_mu {es.sp.cmu:.5f}")


if __name__ == "__main__":
    main()
