"""samplekit against scipy.stats.qmc, side by side in one run; prints times and ratios.

Run: .venv/bin/python benches/vs_scipy.py [--quick]
Each case is timed as the best of several repetitions (after one warm-up call).
"""

import argparse
import time

import numpy as np
from scipy.stats import qmc as sq

import samplekit
from samplekit import qmc


def best(f, reps):
    f()
    t = float("inf")
    for _ in range(reps):
        s = time.perf_counter()
        f()
        t = min(t, time.perf_counter() - s)
    return t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="skip the slow scipy PoissonDisk runs")
    args = ap.parse_args()
    N = 2**20
    rows = []

    def case(name, ours, theirs, reps=7, target=None):
        a = best(ours, reps)
        b = best(theirs, max(1, reps // 3)) if theirs is not None else float("nan")
        rows.append((name, a, b, target))
        print(f"{name:<44} samplekit {a * 1e3:9.2f} ms   other {b * 1e3:9.2f} ms   ratio {b / a:8.1f}x"
              + (f"   (target {target})" if target else ""), flush=True)

    case("Halton d=2 2^20 scrambled vs scipy", lambda: samplekit.generate("halton", N, 2, seed=1),
         lambda: sq.Halton(2, seed=1).random(N), target=">= 50x")
    case("qmc.Halton d=2 2^20 scrambled vs scipy", lambda: qmc.Halton(2, seed=1).random(N),
         lambda: sq.Halton(2, seed=1).random(N), target=">= 50x")
    case("LHS d=2 2^20 vs scipy", lambda: samplekit.generate("lhs", N, 2, seed=1),
         lambda: sq.LatinHypercube(2, seed=1).random(N), target=">= 10x")
    for scr in ["lms", "owen"]:
        case(f"Sobol {scr} d=2 2^20 vs scipy", lambda: samplekit.generate("sobol", N, 2, seed=1, scramble=scr),
             lambda: sq.Sobol(2, seed=1).random(N), target=">= 3x")
        case(f"Sobol {scr} d=32 2^16 vs scipy", lambda: samplekit.generate("sobol", 2**16, 32, seed=1, scramble=scr),
             lambda: sq.Sobol(32, seed=1).random(2**16), target=">= 3x")
        case(f"Sobol {scr} d=2 2^20 vs numpy fill (np.ones)", lambda: samplekit.generate("sobol", N, 2, seed=1, scramble=scr),
             lambda: np.ones((N, 2)), target="ratio >= 0.5")
        case(f"Sobol {scr} d=32 2^16 vs numpy fill (np.ones)", lambda: samplekit.generate("sobol", 2**16, 32, seed=1, scramble=scr),
             lambda: np.ones((2**16, 32)), target="ratio >= 0.5")
    case("qmc.Sobol (lms, Gray order) d=2 2^20 vs scipy", lambda: qmc.Sobol(2, seed=1).random(N),
         lambda: sq.Sobol(2, seed=1).random(N), target=">= 3x")
    for r in [0.01, 0.005]:
        theirs = None if args.quick else (lambda: sq.PoissonDisk(2, radius=r, seed=1).fill_space())
        case(f"PoissonDisk d=2 r={r} maximal vs scipy fill_space",
             lambda: qmc.PoissonDisk(2, radius=r, seed=1).fill_space(), theirs, reps=3, target=">= 500x")
    print()
    print("| case | samplekit (ms) | other (ms) | ratio | target |")
    print("|---|---:|---:|---:|---|")
    for name, a, b, target in rows:
        print(f"| {name} | {a * 1e3:.2f} | {b * 1e3:.2f} | {b / a:.1f}x | {target or ''} |")


if __name__ == "__main__":
    main()
