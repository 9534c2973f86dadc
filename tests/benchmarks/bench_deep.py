"""Benchmark: the deep strips, time and memory against depth at W = 30.

The packings are the deep_channels study's (seed 0 of W = 30 at D/W = 1 to 32, N = 410
to 13200), from the shipped studies' packing cache (generated if missing: about five
minutes, most of it the deepest). Each run is a fresh process, so that its peak memory
is its own. Prints one Markdown table: per depth the strip count, the time of the strip
product in each quotient and of the channel profile, the end problem's digits (its
scales span exp(|kappa| d), so the digits it needs grow with the depth), the channels
and the peak memory.

    python tests/benchmarks/bench_deep.py [--width 30] [--aspects 1 2 4 8 16 32]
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
from transmissibility.study import load_spec
from transmissibility.study.engine import study_tasks
from transmissibility.study.tasks import cached_packing
from transfer import channel_profile, cut_packing, strip_spectrum

width, aspect, cache = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
tasks = study_tasks(load_spec("deep_channels"), cache=cache)
task = next(t for t in tasks if t.seed == 0 and t.width == width and t.depth == aspect)
packing, gen_s, cached = cached_packing(task)
cut = cut_packing(packing)
t0 = time.perf_counter()
layers = strip_spectrum(cut, quotient="layers")
t1 = time.perf_counter()
trans = strip_spectrum(cut, quotient="translations")
t2 = time.perf_counter()
prof = channel_profile(cut)
t3 = time.perf_counter()
print(json.dumps(dict(
    N=int(packing.n_particles), D=float(cut.depth), W=float(cut.width),
    K=int(layers.slicing.n_strips), layers_s=t1 - t0, translations_s=t2 - t1,
    profile_s=t3 - t2, digits_layers=int(layers.digits), digits_translations=int(trans.digits),
    channels=int(prof.n_channels), walk=int(prof.walk_channels),
    free=int(prof.n_zero_modes - 2),
    peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
)))
"""


def _run(width: float, aspect: float) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, str(width), str(aspect), str(CACHE)],
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode:
        raise SystemExit(f"D/W = {aspect}: {out.stderr.strip().splitlines()[-1]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=float, default=30.0)
    parser.add_argument("--aspects", type=float, nargs="*", default=[1, 2, 4, 8, 16, 32])
    args = parser.parse_args()
    print(
        f"Deep strips at W = {args.width:g} (seed 0 of deep_channels; one core, fresh process)\n"
    )
    print(
        "| D/W | N | strips | layer quotient (s) | translation quotient (s) "
        "| channel profile (s) | digits (layers, translations) | free | channels "
        "| Maxwell walk | peak memory (MB) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for a in args.aspects:
        r = _run(args.width, a)
        print(
            f"| {a:g} | {r['N']} | {r['K']} | {r['layers_s']:.2f} | {r['translations_s']:.2f} "
            f"| {r['profile_s']:.2f} | {r['digits_layers']}, {r['digits_translations']} "
            f"| {r['free']} | {r['channels']} | {r['walk']} | {r['peak_mb']:.0f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
