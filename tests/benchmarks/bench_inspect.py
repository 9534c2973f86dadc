"""Benchmark: ``transmissibility inspect`` and ``diagnose`` as whole processes, against N.

For each size, on the slp packing (jammed, seed 0) that ``bench_diagnose.py``
caches: ``inspect`` (counts, gaps, overlaps, self-stress; target well under a
second at N = 1024), ``inspect --conditioning`` (the dense SVDs of rank and
conditioning up to DENSE_LIMIT degrees of freedom, a sparse condition estimate
above) and ``diagnose`` (frequencies, single-bond IPRs, compression). Each row
is the median over its runs of the wall time, with the CPU time and the peak
memory of that process (os.wait4), so that a run beside another job shows as
wall time above CPU time.

    python tests/benchmarks/bench_inspect.py [--sizes 1024 4096] [--runs 5]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from bench_diagnose import packing

# The target of the default inspect at N = 1024 (seconds).
INSPECT_TARGET = 1.0


def _run(argv: list[str]) -> tuple[float, float, float]:
    """Wall seconds, CPU seconds and peak MB of one process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode().strip()
    proc.stderr.close()
    proc.returncode = os.waitstatus_to_exitcode(status)  # already reaped by wait4
    if proc.returncode:
        raise RuntimeError(f"{' '.join(argv)} failed: {err.splitlines()[-1:] or '(no message)'}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 4096])
    ap.add_argument("--runs", type=int, default=5, help="runs of inspect (diagnose: one)")
    args = ap.parse_args()
    exe = shutil.which("transmissibility") or str(Path(sys.executable).parent / "transmissibility")
    load_before = os.getloadavg()[0]
    print("| N | command | runs | median wall s | CPU s | peak MB | target |")
    print("|---|---|---|---|---|---|---|")
    for n in args.sizes:
        path = str(packing(n))
        rows = [
            ("inspect", [exe, "inspect", path], args.runs),
            ("inspect --conditioning", [exe, "inspect", path, "--conditioning"], 3),
            ("diagnose", [exe, "diagnose", path], 1),
        ]
        for name, argv, runs in rows:
            results = sorted(_run(argv) for _ in range(runs))
            wall, cpu, mb = results[len(results) // 2]  # the run of the median wall time
            target = ""
            if name == "inspect" and n == 1024:
                met = "met" if wall <= INSPECT_TARGET else "NOT met"
                target = f"{INSPECT_TARGET:g} s ({met})"
            print(
                f"| {n} | {name} | {runs} | {wall:.2f} | {cpu:.2f} | {mb:.0f} | {target} |",
                flush=True,
            )
    # on a shared machine, how busy it was: wall time far above CPU time shows it too
    print(
        f"\nLoad average (1 minute) {load_before:.1f} at the start, {os.getloadavg()[0]:.1f} "
        f"at the end, on {os.cpu_count()} cores."
    )


if __name__ == "__main__":
    main()
