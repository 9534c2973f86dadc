"""Benchmark: the fast projection function f(x), time and accuracy against n_modes.

For each (n_modes, a): the best of three timings of ``projection_function`` on 10^6
points spread over [-W/2, W/2] (the toolkit's target: <= 1 s, for 91 and 10^5
modes alike), and the largest relative error, in ulps, against the mpmath
reference at 50 digits (``theory.symbolic.projection_function_mp``) at 200
sample points, half uniform and half crowding the faces x = +-W/2 (distances
2^-52 .. 0.05 of W/2), where every one of the n_modes terms matters. A Markdown table.

    python tests/benchmarks/bench_theory.py [--points 1000000] [--samples 200]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from theory import projection_function
from theory.symbolic import projection_function_mp

ULP = 2.0**-52
CASES = [
    (9, 0.6),
    (91, 0.6),
    (1_000, 0.6),
    (10_000, 0.6),
    (100_000, 0.6),
    (99_999, 0.6),
    (91, 0.05),
    (100_000, 0.05),
    (91, 10.0),
    (100_000, 10.0),
]


def sample_points(n: int, W: float, rng: np.random.Generator) -> np.ndarray:
    """Half uniform, half at distances 2^-52 .. 0.05 (W/2) from either face."""
    k = n // 2
    gaps = np.geomspace(2.0**-52, 0.05, k // 2)
    near = 0.5 * W * (1.0 - gaps)
    return np.concatenate([rng.uniform(-0.5, 0.5, n - 2 * (k // 2)) * W, near, -near])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--samples", type=int, default=200)
    args = ap.parse_args()
    W = 1.0
    x = np.linspace(-0.5 * W, 0.5 * W, args.points)
    rng = np.random.default_rng(0)
    rows = []
    for n_modes, a in CASES:
        projection_function(x[:10], n_modes=n_modes, W=W, a=a)  # build and cache the evaluator
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            f = projection_function(x, n_modes=n_modes, W=W, a=a)
            times.append(time.perf_counter() - t0)
        finite = bool(np.all(np.isfinite(f)) and np.all(f > 0))
        xs = sample_points(args.samples, W, rng)
        t0 = time.perf_counter()
        ref = np.array(
            [float(v) for v in projection_function_mp(xs, n_modes=n_modes, W=W, a=a, dps=50)]
        )
        t_ref = time.perf_counter() - t0
        err = np.abs(projection_function(xs, n_modes=n_modes, W=W, a=a) - ref) / ref / ULP
        worst = int(np.argmax(err))
        rows.append((n_modes, a, min(times), finite, err.max(), np.median(err), xs[worst], t_ref))
        print(
            f"n_modes={n_modes} a={a}: {min(times):.3f} s, max err {err.max():.2f} ulp",
            file=sys.stderr,
        )
    print(f"\nf(x) at {args.points:,} points (best of 3); error vs mpmath (50 digits) at")
    print(f"{args.samples} points, half within 0.05 W/2 of the faces; 1 ulp = 2^-52\n")
    print(
        "| n_modes | a | time (s) | finite, > 0 | max err (ulp) | median err (ulp) | worst x/W |"
    )
    print("|---:|---:|---:|:---:|---:|---:|---:|")
    for n_modes, a, t, ok, emax, emed, xw, _ in rows:
        print(
            f"| {n_modes} | {a:g} | {t:.3f} | {'yes' if ok else 'NO'} | {emax:.2f} | {emed:.2f} "
            f"| {xw / W:+.17g} |"
        )


if __name__ == "__main__":
    main()
