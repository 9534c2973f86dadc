"""Benchmark: the strip product, run time against depth and against error.

1. Depth scaling at fixed width (W ~ 30): depths of 1, 2, 4, 8 and 16 widths,
   one jammed slp packing per depth (seed 0, generated once and cached in
   ``tests/benchmarks/.cache/``); strip time and peak memory, the direct
   (sparse) method beside it with how many of its rates are below its
   precision floor.
2. Time against error on the deep reference system of the tests
   (``tests/data/references.json``, 100-digit direct method): for strip
   widths and shared-layer thicknesses, the largest relative error of the rates and
   the run time; a Markdown table and ``pareto.png`` (the default marked).

    python tests/benchmarks/bench_strips.py [--depths 1 2 4 8 16] [--width 30] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CACHE = Path(__file__).parent / ".cache"

_GENERATE = r"""
import sys
from packings import generate_packing, write_packing
n, aspect, path = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
write_packing(generate_packing(n=n, aspect=aspect, rng=0, protocol="slp", strict=True,
                               max_lps=5000), path)
"""

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from packings import read_packing
from transfer import cut_packing, direct_decay_rates, strip_decay_rates
cut = cut_packing(read_packing(sys.argv[1]))
t0 = time.perf_counter(); s = strip_decay_rates(cut); ts = time.perf_counter() - t0
peak_s = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
t0 = time.perf_counter(); d = direct_decay_rates(cut); td = time.perf_counter() - t0
print(json.dumps(dict(W=cut.width, D=cut.depth, n_cut=cut.n_cut, strips_s=ts, strips_mb=peak_s,
    n_transmitting=s.n_transmitting, n_strips=s.attrs["n_strips"],
    digits=s.attrs["end_problem_digits"],
    finite=s.n_finite, free=s.n_free_modes, above_error=int(np.count_nonzero(np.abs(s.kappa) >
    np.nan_to_num(s.kappa_stderr, nan=np.inf))), direct_s=td, direct_good=d.n_transmitting,
    direct_n=d.n_free_modes)))
"""

# area per disk at phi ~0.842 for radii uniform in [0.5, 1]: pi <a^2> / phi
_AREA = np.pi * (7.0 / 12.0) / 0.842


def packing_file(width: float, depth_widths: float) -> Path:
    CACHE.mkdir(exist_ok=True)
    n = round(width * width * depth_widths / _AREA)
    path = CACHE / f"slp_jammed_n{n}_aspect{depth_widths:g}_seed0.nc"
    if not path.exists():
        subprocess.run(
            [sys.executable, "-c", _GENERATE, str(n), str(depth_widths), str(path)], check=True
        )
    return path


def depth_scaling(depths, width):
    print(
        "| D/W | W | n_cut | strips | strip s | peak MB | transmitting | above error bar "
        "| finite | end digits | direct s | direct below floor |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for dw in depths:
        path = packing_file(width, dw)
        res = subprocess.run(
            [sys.executable, "-c", _CHILD, str(path)], capture_output=True, text=True, check=False
        )
        if res.returncode:
            print(f"| {dw} | error: {res.stderr.strip().splitlines()[-1]} |")
            continue
        r = json.loads(res.stdout.strip().splitlines()[-1])
        print(
            f"| {dw} | {r['W']:.1f} | {r['n_cut']} | {r['n_strips']} | {r['strips_s']:.1f} "
            f"| {r['strips_mb']:.0f} | {r['n_transmitting']} | {r['above_error']} | {r['finite']} "
            f"| {r['digits']} | {r['direct_s']:.1f} | {r['direct_good']}/{r['direct_n']} |",
            flush=True,
        )


def time_vs_error(out: Path):
    from packings import read_packing
    from transfer import cut_packing, longest_contact, strip_decay_rates

    refs = json.loads((ROOT / "tests" / "data" / "references.json").read_text())
    ref = refs["packings"]["deep_packing.nc"]
    cut = cut_packing(read_packing(ROOT / "tests" / "data" / "deep_packing.nc"))
    r = np.array([float(v) for v in ref["kappa"]])
    ell = longest_contact(cut)
    rows = []
    for shared in (ell + 0.5, ell + 1.0, ell + 2.0):
        for width in (shared + 3.5, 2 * shared, 3 * shared, 5 * shared, 8 * shared):
            t0 = time.perf_counter()
            try:
                s = strip_decay_rates(cut, strip_width=width, shared_layer=shared)
            except ValueError as exc:
                print(f"skip w={width:.2f} t={shared:.2f}: {exc}")
                continue
            sec = time.perf_counter() - t0
            err = (
                float(np.max(np.abs(s.kappa - r) / np.abs(r)))
                if len(s.kappa) == len(r)
                else float("inf")
            )
            default = abs(shared - (ell + 1.0)) < 1e-9 and abs(width - 3 * shared) < 1e-9
            rows.append((width, shared, sec, err, default))
    print("| strip width | shared layer | seconds | max relative error | default |")
    print("|---|---|---|---|---|")
    for w, t, sec, err, d in rows:
        print(f"| {w:.2f} | {t:.2f} | {sec:.2f} | {err:.1e} | {'yes' if d else ''} |")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from transmissibility.figures import save_figure

    fig, ax = plt.subplots(figsize=(5.5, 4))
    sec = np.array([r[2] for r in rows])
    err = np.maximum(np.array([r[3] for r in rows]), 1e-17)
    ax.loglog(sec, err, "o", label="slicings")
    order = np.argsort(sec)
    front, best = [], np.inf
    for i in order:
        if err[i] < best:
            front.append(i)
            best = err[i]
    ax.loglog(sec[front], err[front], "-", label="Pareto front")
    for i, r_ in enumerate(rows):
        if r_[4]:
            ax.loglog(sec[i], err[i], "r*", ms=14, label="default")
    ax.set_xlabel("run time (s)")
    ax.set_ylabel("largest relative error of the rates")
    ax.legend(fontsize=8)
    save_figure(fig, out / "pareto.png")
    print(f"wrote {out / 'pareto.png'}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--depths", type=float, nargs="+", default=[1, 2, 4, 8, 16])
    ap.add_argument("--width", type=float, default=30.0)
    ap.add_argument("--out", default=str(CACHE))
    ap.add_argument("--skip-depths", action="store_true")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    time_vs_error(out)
    if not args.skip_depths:
        depth_scaling(args.depths, args.width)


if __name__ == "__main__":
    main()
