"""Benchmark: the uncut packing's literature checks (``transmissibility diagnose``) against N.

Each stage in a fresh process: the normal-mode frequencies (dense SVD up to
DENSE_LIMIT degrees of freedom, eigenvalues of C^T C above), the single-bond IPRs
(one sparse LU), the compression scaling (8 FIRE relaxations). Packings are slp,
jammed, seed 0, generated once and cached.

    python tests/benchmarks/bench_diagnose.py [--sizes 1024 4096]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

CACHE = Path(__file__).parent / ".cache"

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from packings import read_packing, mode_frequencies, single_bond_ipr, compression_scaling
p = read_packing(sys.argv[1]); stage = sys.argv[2]
t0 = time.perf_counter()
if stage == "frequencies":
    omega = mode_frequencies(p)
    extra = f"{100 * np.mean(omega < 0.1 * omega.max()):.1f}% below max/10"
elif stage == "ipr":
    ipr = single_bond_ipr(p)
    extra = f"median IPR*M {np.median(ipr.scaled):.2f}, overlap {ipr.soft_mode_overlap:.2f}"
else:
    c = compression_scaling(p); extra = f"exponent {c.exponent:.3f} +- {c.exponent_stderr:.3f}"
print(json.dumps(dict(seconds=time.perf_counter() - t0, M=p.n_backbone,
    peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, extra=extra)))
"""


def packing(n: int) -> Path:
    CACHE.mkdir(exist_ok=True)
    path = CACHE / f"slp_jammed_n{n}_aspect1_seed0.nc"
    if not path.exists():
        code = (
            "import sys; from packings import generate_packing, write_packing; "
            "write_packing(generate_packing(n=int(sys.argv[1]), rng=0, strict=True), sys.argv[2])"
        )
        subprocess.run([sys.executable, "-c", code, str(n), str(path)], check=True)
    return path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 4096])
    args = ap.parse_args()
    print("| N | M | stage | seconds | peak MB | result |")
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        path = packing(n)
        for stage in ("frequencies", "ipr", "compression"):
            res = subprocess.run(
                [sys.executable, "-c", _CHILD, str(path), stage], capture_output=True, text=True
            )
            if res.returncode:
                print(f"| {n} | | {stage} | failed: {res.stderr.strip().splitlines()[-1]} | | |")
                continue
            r = json.loads(res.stdout.strip().splitlines()[-1])
            print(
                f"| {n} | {r['M']} | {stage} | {r['seconds']:.1f} | {r['peak_mb']:.0f} "
                f"| {r['extra']} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
