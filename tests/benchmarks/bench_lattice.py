"""Benchmark: the strip product on a twisted-kagome strip against its exact Bloch rates.

A lattice ``width`` cells wide and ``rows`` rows deep (3 nodes per cell) is cut
between two rows and sliced into strips one row apart (shared and end layers
one row thick), each strip the same up to translation (``periodic_depth``).
Printed per depth: the wall time of the strip product, peak memory, the largest
relative error of the per-strip transfer rates against the Bloch rates of
:func:`theory.bloch.free_mode_rates` (interior strips, every q), and the
finite-depth decay rates' largest error times the depth (the 1/depth correction
of the end layers). The direct method runs beside it while its dense SVD fits.

    python tests/benchmarks/bench_lattice.py [--width 64] [--rows 64 128 256 512]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from packings.networks.lattices import TWISTED, ROW_SPACING, kagome_lattice
from theory.bloch import free_mode_rates
from transfer import cut_packing, strip_spectrum
W, R, direct = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == "1"
h = ROW_SPACING
net = kagome_lattice(TWISTED, width=W, rows=R)
t0 = time.perf_counter()
cut = cut_packing(net)
sp = strip_spectrum(cut, strip_width=2 * h, shared_layer=h, end_layer=h,
                    quotient="layers", periodic_depth=True)
seconds = time.perf_counter() - t0
ref = np.sort(free_mode_rates(TWISTED, W).kappa.ravel())[::-1]
pk = sp.periodic_kappa
# q = 0 holds the translations (rate 0), which the "layers" quotient removes
nz = np.abs(ref) > 1e-6
local_err = float(np.max(np.abs(pk - ref[nz]) / np.abs(ref[nz])))
finite_err = float(np.max(np.abs(sp.kappa - ref[nz])) * sp.distance)
out = dict(nodes=net.n_nodes, seconds=seconds, K=sp.slicing.n_strips, digits=sp.digits,
           local_rel_err=local_err, finite_err_times_d=finite_err,
           peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
if direct:
    from transfer import direct_decay_rates
    t0 = time.perf_counter()
    dr = direct_decay_rates(cut, end_layer=h)
    out["direct_seconds"] = time.perf_counter() - t0
    # the direct method resolves the rates below its precision floor only
    k = np.asarray(dr.kappa)
    out["direct_resolved"] = f"{len(k)}/{len(ref[nz])}"
    out["direct_max_err"] = float(np.max(np.min(np.abs(k[:, None] - ref[nz][None]), axis=1))
                                  if len(k) else np.nan)
print(json.dumps(out))
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--rows", type=int, nargs="+", default=[64, 128, 256, 512])
    ap.add_argument(
        "--direct-rows", type=int, default=0, help="run the direct method up to this depth"
    )
    args = ap.parse_args()
    print(
        "| W | rows | nodes | strips | strips s | peak MB | local rates, max rel. error | "
        "finite-depth max error x d | digits |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for rows in args.rows:
        res = subprocess.run(
            [
                sys.executable,
                "-c",
                _CHILD,
                str(args.width),
                str(rows),
                "1" if rows <= args.direct_rows else "0",
            ],
            capture_output=True,
            text=True,
            check=False,
        )
        if res.returncode:
            print(f"| {args.width} | {rows} | failed: {res.stderr.strip().splitlines()[-1]} |")
            continue
        r = json.loads(res.stdout)
        print(
            f"| {args.width} | {rows} | {r['nodes']} | {r['K']} | {r['seconds']:.1f} | "
            f"{r['peak_mb']:.0f} | {r['local_rel_err']:.1e} | {r['finite_err_times_d']:.4f} | "
            f"{r['digits']} |",
            flush=True,
        )
        if "direct_seconds" in r:
            print(
                f"|  | direct | | | {r['direct_seconds']:.1f} | | "
                f"{r['direct_resolved']} rates resolved, max error {r['direct_max_err']:.2e} "
                "(nearest exact rate) | | |"
            )


if __name__ == "__main__":
    main()
