"""Benchmark: how fast the command line answers (whole processes, median of 7 runs).

Targets: ``transmissibility --help`` 0.3 s or less, ``transmissibility modes`` on a
1024-disk packing 1.2 s or less, ``import transfer`` 0.6 s or less (with what the
direct method needs of it).

    python tests/benchmarks/bench_startup.py [--runs 7]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CACHE = Path(__file__).parent / ".cache"


def _timed(argv: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    exe = shutil.which("transmissibility") or str(Path(sys.executable).parent / "transmissibility")
    CACHE.mkdir(exist_ok=True)
    packing = CACHE / "startup_slp_jammed_n1024_seed0.nc"
    if not packing.exists():
        cmd = [exe, "generate", "--n-particles", "1024", "--seed", "0", "--out", str(packing)]
        subprocess.run(cmd, check=True, capture_output=True)
    with tempfile.TemporaryDirectory() as tmp:
        modes = str(Path(tmp) / "modes.nc")
        rows = [
            ("transmissibility --help", [exe, "--help"], 0.3),
            (
                "transmissibility modes (N = 1024)",
                [exe, "modes", str(packing), "--out", modes],
                1.2,
            ),
            ("python -c 'import packings'", [sys.executable, "-c", "import packings"], None),
            (
                "python -c 'import transfer' (+ analyze_modes)",
                [sys.executable, "-c", "import transfer; transfer.analyze_modes"],
                0.6,
            ),
            (
                "python -c 'import transmissibility.study'",
                [sys.executable, "-c", "import transmissibility.study"],
                None,
            ),
        ]
        print(f"| command | median s of {args.runs} | target s |")
        print("|---|---|---|")
        for name, argv, target in rows:
            t = _timed(argv, args.runs)
            mark = "" if target is None else f"{target:g} ({'met' if t <= target else 'NOT met'})"
            print(f"| {name} | {t:.3f} | {mark} |", flush=True)


if __name__ == "__main__":
    main()
