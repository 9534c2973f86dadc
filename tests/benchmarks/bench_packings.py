"""Benchmark: wall time and peak memory to generate packings, median over 3 seeds.

Run with ``make bench`` (not part of ``make test``). Each run is a fresh
subprocess so that its peak resident memory is its own. Prints a Markdown table.

    python tests/benchmarks/bench_packings.py [--sizes 256 1024 4096] [--soft-sizes 1024 4096]
        [--paper-sizes 64 128]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from packings import generate_packing
from packings.geometry import near_pairs
n, seed, protocol = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
t0 = time.perf_counter()
try:
    p = generate_packing(n=n, rng=seed, protocol=protocol, convention="jammed", strict=True,
                         progress=False)
    geo = near_pairs(p.position, p.radius, p.box_length, 0.0)
    out = dict(ok=True, n_lp=p.attrs["n_lp"], phi=p.packing_fraction,
               overlap=float(max(0.0, -geo.gap.min())) if len(geo.gap) else 0.0,
               count=f"{p.n_contacts}/{2 * p.n_backbone - 1}")
except Exception as exc:
    out = dict(ok=False, error=str(exc))
out["seconds"] = time.perf_counter() - t0
out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""


def run(n: int, seed: int, protocol: str, timeout: float) -> dict:
    try:
        res = subprocess.run(
            [sys.executable, "-c", _CHILD, str(n), str(seed), protocol],
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        return json.loads(res.stdout.strip().splitlines()[-1])
    except subprocess.TimeoutExpired:
        return {"ok": False, "error": f"timeout {timeout:.0f}s", "seconds": timeout, "peak_mb": 0}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[256, 1024, 4096])
    ap.add_argument("--soft-sizes", type=int, nargs="*", default=[1024, 4096])
    ap.add_argument("--paper-sizes", type=int, nargs="*", default=[64, 128])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--timeout", type=float, default=900.0)
    args = ap.parse_args()
    print("| protocol | N | median s | peak MB | LPs | phi | max overlap | Nc/(2M-1) | ok |")
    print("|---|---|---|---|---|---|---|---|---|")
    plan = (
        [("slp", n) for n in args.sizes]
        + [("soft", n) for n in args.soft_sizes]
        + [("paper", n) for n in args.paper_sizes]
    )
    for protocol, n in plan:
        rows = [run(n, s, protocol, args.timeout) for s in args.seeds]
        good = [r for r in rows if r["ok"]]
        med = statistics.median(r["seconds"] for r in rows)
        peak = max(r["peak_mb"] for r in rows)
        if good:
            lps = statistics.median(r["n_lp"] for r in good)
            phi = statistics.median(r["phi"] for r in good)
            ov = max(r["overlap"] for r in good)
            counts = " ".join(r["count"] for r in good)
        else:
            lps, phi, ov, counts = float("nan"), float("nan"), float("nan"), "-"
        errors = "; ".join(r["error"] for r in rows if not r["ok"])
        print(
            f"| {protocol} | {n} | {med:.1f} | {peak:.0f} | {lps:.0f} | {phi:.4f} | {ov:.1e} "
            f"| {counts} | {len(good)}/{len(rows)} {errors} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
