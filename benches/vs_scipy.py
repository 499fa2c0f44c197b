"""samplekit against scipy.stats.qmc, side by side in one run; prints times and ratios.

Run: .venv/bin/python benches/vs_scipy.py [--quick] [--section all|generators|metrics|samplers|reconstruction]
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
    ap.add_argument("--section", choices=["all", "generators", "metrics", "samplers", "reconstruction"],
                    default="all")
    args = ap.parse_args()
    N = 2**20
    rows = []

    def case(name, ours, theirs, reps=7, target=None, their_reps=None):
        a = best(ours, reps)
        their_reps = max(1, reps // 3) if their_reps is None else their_reps
        b = best(theirs, their_reps) if theirs is not None else float("nan")
        rows.append((name, a, b, target))
        print(f"{name:<44} samplekit {a * 1e3:9.2f} ms   other {b * 1e3:9.2f} ms   ratio {b / a:8.1f}x"
              + (f"   (target {target})" if target else ""), flush=True)

    if args.section in ("all", "generators"):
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
                 lambda: qmc.PoissonDisk(2, radius=r, seed=1).fill_space(), theirs, reps=15, their_reps=2,
                 target=">= 500x")
        # scipy has no lattice rules: numpy's fill of the same shape is the yardstick
        case("lattice sequence d=8 2^20 vs numpy fill (np.ones)", lambda: samplekit.generate("lattice", N, 8, seed=1),
             lambda: np.ones((N, 8)), target="< 20 ms")
        case("qmc.Lattice d=8 2^20 vs numpy fill (np.ones)", lambda: qmc.Lattice(8, seed=1).random(N),
             lambda: np.ones((N, 8)))
        case("lattice fast CBC n=2^20 d=32 (+ points) vs np.ones", lambda: samplekit.generate(
             "lattice", N, 32, seed=1, construction="cbc"), lambda: np.ones((N, 32)), reps=3, target="< 3 s")
    if args.section in ("all", "metrics"):
        # metrics: both on one thread (scipy's workers=1 default), then samplekit on every core
        x8 = samplekit.generate("sobol", 4096, 8, seed=1)
        for m in ["CD", "WD", "MD", "L2-star"]:
            case(f"discrepancy {m} n=4096 d=8, 1 thread each", lambda: qmc.discrepancy(x8, method=m, workers=1),
                 lambda: sq.discrepancy(x8, method=m, workers=1), reps=5, target=">= 20x")
            case(f"discrepancy {m} n=4096 d=8, all cores vs scipy 1", lambda: qmc.discrepancy(x8, method=m, workers=-1),
                 lambda: sq.discrepancy(x8, method=m, workers=1), reps=5)
        x2 = samplekit.generate("sobol", 4096, 2, seed=1)
        case("geometric_discrepancy mindist n=4096 d=2", lambda: qmc.geometric_discrepancy(x2),
             lambda: sq.geometric_discrepancy(x2), target=">= 100x")
        case("geometric_discrepancy mst n=4096 d=2", lambda: qmc.geometric_discrepancy(x2, method="mst"),
             lambda: sq.geometric_discrepancy(x2, method="mst"), reps=3)
        # scipy's O(n²) L2-star at n = 2^20, extrapolated from its n = 2^13 time (x 2^14)
        big = samplekit.generate("sobol", 2**20, 2, seed=1)
        small = big[: 2**13]
        t_small = best(lambda: sq.discrepancy(small, method="L2-star"), 2)
        a = best(lambda: samplekit.metrics.discrepancy(big, "l2star"), 2)
        rows.append(("L2-star n=2^20 d=2 (Heinrich) vs scipy extrapolated", a, t_small * 2**14, "< 10 s"))
        print(f"L2-star n=2^20 d=2 Heinrich: samplekit {a:.2f} s, scipy extrapolated {t_small * 2**14 / 60:.0f} min", flush=True)
        s14 = samplekit.generate("sobol", 2**14, 2, seed=1)
        a = best(lambda: samplekit.metrics.star_discrepancy(s14), 3)
        rows.append(("exact star discrepancy n=2^14 d=2 (no scipy equivalent)", a, float("nan"), "< 1 s"))
        print(f"exact star discrepancy n=2^14 d=2: {a * 1e3:.0f} ms", flush=True)
        a = best(lambda: samplekit.metrics.min_distance(np.random.default_rng(1).random((10**6, 2))), 3)
        rows.append(("min distance n=10^6 d=2 (incl. drawing the points)", a, float("nan"), "< 1 s"))
        a = best(lambda: samplekit.metrics.spectrum(x2, 256), 3)
        rows.append(("periodogram 4096 points, 256x256 frequencies", a, float("nan"), "< 1 s"))
        print(f"periodogram 4096 points 256^2: {a * 1e3:.0f} ms", flush=True)

    if args.section in ("all", "samplers"):
        # render_samples throughput (no scipy equivalent): 1024x1024 pixels x 16 spp x 4 dims
        for s in samplekit.samplers():
            name = s["name"]
            a = best(lambda: samplekit.render_samples(name, (1024, 1024), 16, 4), 3)
            rows.append((f"render_samples {name} 1024^2 x 16 spp x 4 dims: {2**26 / a / 1e6:.0f} M values/s",
                         a, float("nan"), ">= 100 M values/s"))
            print(f"render_samples {name:<14} {2**26 / a / 1e6:6.0f} M values/s", flush=True)
    if args.section in ("all", "reconstruction"):
        # Pillow is a test-only peer: installed by scripts/test.sh
        from PIL import Image
        rng = np.random.default_rng(0)
        # a 4K RGB image with smooth structure and noise (content does not change the cost)
        y, x = np.mgrid[0:2160, 0:3840]
        base = 0.5 + 0.25 * np.sin(x / 97.0)[..., None] * np.cos(y / 53.0)[..., None]
        img = np.clip(base + 0.1 * rng.random((2160, 3840, 3)), 0, 1)
        img8 = (img * 255).astype(np.uint8)
        pil = Image.fromarray(img8)
        case("resample RGB 3840x2160 -> 1920x1080 lanczos-3 (srgb) vs Pillow",
             lambda: samplekit.resample(img8, (1920, 1080), space="srgb", edge="renormalize"),
             lambda: pil.resize((1920, 1080), Image.LANCZOS), reps=5, target=">= 1x")
        case("resample RGB 3840x2160 -> 1920x1080 lanczos-3 (linear light) vs Pillow",
             lambda: samplekit.resample(img8, (1920, 1080)),
             lambda: pil.resize((1920, 1080), Image.LANCZOS), reps=5)
        # render throughput: 1024x1024 zone plate, 64 spp, Mitchell, splat (no peer in Python)
        for name in ("independent", "pmj02bn", "sobol", "zsobol", "stratified", "halton"):
            n = samplekit._samplekit.Film(1024, 1024, 64, name, {}, 0, samplekit.Filter("mitchell")._f, "splat",
                                          samplekit.DEFAULT_MEMORY_LIMIT).sample_count
            a = best(lambda: samplekit.render("zoneplate", size=(1024, 1024), spp=64, sampler=name), 2)
            rows.append((f"render zoneplate 1024^2 x 64 spp mitchell splat, {name}: {n / a / 1e6:.1f} M samples/s",
                         a, float("nan"), ">= 20 M samples/s"))
            print(f"render {name:<12} {n / a / 1e6:6.1f} M samples/s", flush=True)
    print()
    print("| case | samplekit (ms) | other (ms) | ratio | target |")
    print("|---|---:|---:|---:|---|")
    for name, a, b, target in rows:
        other = "" if b != b else f"{b * 1e3:.2f}"
        ratio = "" if b != b else f"{b / a:.1f}x"
        print(f"| {name} | {a * 1e3:.2f} | {other} | {ratio} | {target or ''} |")


if __name__ == "__main__":
    main()
