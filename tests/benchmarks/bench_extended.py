"""Benchmark: the pessimistic basis in extended precision, time against digits and N.

The packings are the paper study's (seed 0 of each shape, W = 22.2 and 73.5, depths
29.5 and 59: N = 301 to 1992) and the deep study's (W = 15 and 22.2, eight widths
deep), from the shipped studies' packing cache (generated if missing, a few minutes).
Each run is a fresh process, so that its peak memory is its own. Prints two Markdown
tables: time against digits at N = 602 and 1992, and the "auto" precision (two
precisions that agree) at every shape with what it changes against double.

    python tests/benchmarks/bench_extended.py [--digits 40 80 160] [--quick]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

CACHE = Path(__file__).parent / ".cache" / "shipped" / "packings.cache"

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from transmissibility.study import load_spec
from transmissibility.study.engine import study_tasks
from transmissibility.study.tasks import cached_packing
from transfer import basis_fits, cut_packing, extended_free_modes, free_modes
from transfer.precision import _fits
from transfer.estimators import P_FIT, chi_fit

spec_name, index, precision, cache = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
task = [t for t in study_tasks(load_spec(spec_name), cache=cache) if t.seed == 0][index]
packing, _, _ = cached_packing(task)
cut = cut_packing(packing)
t0 = time.perf_counter()
free = free_modes(cut)
t1 = time.perf_counter()
double = basis_fits(cut, free)
t2 = time.perf_counter()
refine_s, steps, faces = float("nan"), -1, ""
if precision == "auto":
    fits = basis_fits(cut, free, precision="auto")
    # the modes exactly zero on each end layer against the strips' exact count
    from packings.compatibility import dof_indices
    from transfer import decay_rates
    ext = extended_free_modes(cut, digits=fits.digits, free=free)
    x = cut.x[cut.particles]
    ends = [dof_indices(np.flatnonzero(x < x.min() + 3.0)),
            dof_indices(np.flatnonzero(x > x.max() - 3.0))]
    strips = decay_rates(cut, method="strips", end_layer=3.0)
    faces = f"{sum(ext.n_vanishing(e) for e in ends)}, {strips.n_finite}"
else:
    ext = extended_free_modes(cut, digits=int(precision), free=free)
    refine_s, steps = time.perf_counter() - t2, ext.steps
    fits = _fits(cut, ext, None)
t3 = time.perf_counter()
W = cut.width
window = np.abs(fits.basis.p) <= P_FIT
both = ~(double.decay.finite | fits.decay.finite) & window
chi_d, chi_e = chi_fit(double.basis.p, double.decay), chi_fit(fits.basis.p, fits.decay)
print(json.dumps(dict(
    n=packing.n_particles, W=W, D=cut.depth, n_modes=free.n_modes,
    free_s=t1 - t0, double_s=t2 - t1, extended_s=t3 - t2, refine_s=refine_s, steps=steps,
    faces=faces,
    digits=fits.digits, checked=fits.checked_digits if fits.verified else -1,
    finite_double=int(double.decay.finite.sum()), finite_ext=int(fits.decay.finite.sum()),
    same_labels=bool(np.array_equal(double.basis.p, fits.basis.p)),
    max_dkW=float(np.max(np.abs(double.decay.kappa[both] - fits.decay.kappa[both])) * W)
    if both.any() else 0.0,
    bound_kW=float(np.nanmax(fits.decay.kappa_rounding) * W),
    chiW_double=chi_d.slope * W if chi_d else float("nan"),
    chiW_ext=chi_e.slope * W if chi_e else float("nan"),
    peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)))
"""

# (spec, index of the seed-0 task in the spec's order, label)
SHAPES = [
    ("paper", 0, "W 22.2, D 29.5"),
    ("paper", 1, "W 22.2, D 59"),
    ("paper", 2, "W 73.5, D 29.5"),
    ("paper", 3, "W 73.5, D 59"),
    ("deep", 0, "W 15, D/W 8"),
    ("deep", 1, "W 22.2, D/W 8"),
]


def run(spec: str, index: int, precision: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, spec, str(index), precision, str(CACHE)],
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode:
        raise SystemExit(f"bench_extended: {spec} #{index} at {precision}: {out.stderr.strip()}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--digits", type=int, nargs="+", default=[40, 80, 160])
    ap.add_argument("--quick", action="store_true", help="the two smallest shapes only")
    args = ap.parse_args()
    CACHE.mkdir(parents=True, exist_ok=True)
    shapes = SHAPES[:2] if args.quick else SHAPES
    print("Time against digits (seed 0; the free modes in double, then refined):\n")
    print(
        "| N | W, D | free modes | digits | refinement steps | double basis (s) "
        "| refinement (s) | extended basis in all (s) | peak memory (MB) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for spec, index, label in [SHAPES[1]] if args.quick else [SHAPES[1], SHAPES[3]]:
        for digits in args.digits:
            r = run(spec, index, str(digits))
            print(
                f"| {r['n']} | {label} | {r['n_modes']} | {digits} | {r['steps']} "
                f"| {r['double_s']:.2f} | {r['refine_s']:.1f} | {r['extended_s']:.1f} "
                f"| {r['peak_mb']:.0f} |"
            )
    print("\n`auto` precision at every shape (seed 0), against double:\n")
    print(
        "| N | W, D | free modes | digits (checked at) | time (s) | finite: double, "
        "extended | max abs(Delta kappa W), abs(p) <= 5 | rounding bound (kappa W) "
        "| chi W double | chi W extended | modes zero on an end layer: extended, strips |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for spec, index, label in shapes:
        r = run(spec, index, "auto")
        print(
            f"| {r['n']} | {label} | {r['n_modes']} | {r['digits']} ({r['checked']}) "
            f"| {r['extended_s']:.1f} | {r['finite_double']}, {r['finite_ext']} "
            f"| {r['max_dkW']:.2g} | {r['bound_kW']:.1g} | {r['chiW_double']:.3f} "
            f"| {r['chiW_ext']:.3f} | {r['faces']} |"
        )


if __name__ == "__main__":
    main()
