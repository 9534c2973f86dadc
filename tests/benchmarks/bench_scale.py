"""Benchmark: the soft protocol at scale, with the time split and the jamming checks.

Each run is a fresh subprocess (its peak resident memory is its own). Prints a
Markdown table: total (wall) seconds, the CPU seconds of the run (its one-core cost,
which a busy machine barely changes), and the split into relaxation (FIRE, the
initial one and the aimed decompressions), Newton refinement, LPs (HiGHS, the
growth LPs and the rattler LP), I/O (writing and reading the file) and the
rest; peak memory; the counts and the checks every jammed packing must pass
(Nc = d(M - 1) + 1, contact gaps at roundoff, no overlap beyond 1e-10, positive
self-stress, rattlers clear of every particle, contacts separated from open pairs).
``--dim 3`` runs sphere packings (the 3D default radii, the 50:50 mixture 1 : 1.4).
With ``--twice`` each seed is generated a second time in the same subprocess and
the arrays are compared exactly (the bit-identical-per-seed promise).

    python tests/benchmarks/bench_scale.py [N ...] [--seeds 0 1 2] [--twice] [--dim 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

_CHILD = r"""
import json, os, resource, sys, tempfile, time
import numpy as np
import packings.protocols.generate as G
import packings.protocols.lp as LP
import packings.protocols.slp as S
import packings.protocols.soft as SO
from packings.compatibility import compatibility_matrix
from packings.contacts import MIN_SEPARATION_GENERATED
from packings.geometry import near_pairs
from packings.packing import read_packing, write_packing
from packings.rigidity import self_stress

n, seed, twice, dim = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == "1", int(sys.argv[4])
T = dict(relax=0.0, refine=0.0, lp=0.0, n_lp=0, fire_steps=0)

def timed(mod, name, key, steps=False):
    f = getattr(mod, name)
    def g(*a, **k):
        t = time.perf_counter()
        r = f(*a, **k)
        T[key] += time.perf_counter() - t
        if steps:
            T["fire_steps"] += r.n_steps
        return r
    setattr(mod, name, g)

timed(G, "minimize_harmonic", "relax", steps=True)
timed(SO, "minimize_harmonic", "relax", steps=True)
timed(S, "refine_jamming_point", "refine")
if hasattr(SO, "refine_jamming_point"):
    timed(SO, "refine_jamming_point", "refine")
_solve = LP.LPSolver.solve
def solve(self, *a, **k):
    t = time.perf_counter()
    r = _solve(self, *a, **k)
    T["lp"] += time.perf_counter() - t
    T["n_lp"] += 1
    # progress, so that a run stopped by the timeout still says how far it got
    now = time.perf_counter()
    print(f"LP {T['n_lp']}: {now - t:.1f} s, {now - t0:.0f} s in all", file=sys.stderr, flush=True)
    return r
LP.LPSolver.solve = solve

t0 = time.perf_counter()
out = dict(ok=False)
try:
    p = G.generate_packing(
        n=n, dim=dim, rng=seed, protocol="soft", convention="jammed", progress=False
    )
    gen_s = time.perf_counter() - t0
    split = dict(T)  # the second generation (--twice) is not timed
    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = write_packing(p, os.path.join(tmp, "p.nc"))
        q = read_packing(path)
    split["io"] = time.perf_counter() - t
    same_file = all(
        np.array_equal(getattr(p, a), getattr(q, a))
        for a in ("position", "radius", "box_length", "contact_i", "contact_j", "rattler")
    )
    M, Nc = p.n_backbone, p.n_contacts
    geo = near_pairs(p.position, p.radius, p.box_length, 1e-6)
    overlap = float(max(0.0, -geo.gap.min())) if len(geo.gap) else 0.0
    rat = p.rattler[geo.i] | p.rattler[geo.j]
    rattler_gap = float(geo.gap[rat].min()) if rat.any() else float("inf")
    C = compatibility_matrix(
        p.position, p.box_length, p.contact_i, p.contact_j, particles=p.backbone
    )
    stress = self_stress(C, dim=dim)
    checks = dict(
        count=Nc == dim * (M - 1) + 1,
        roundoff=p.attrs["largest_contact_gap"] <= 1e-12,
        overlap=overlap <= 1e-10,
        stress=bool(np.all(stress > 0)),
        rattlers=rattler_gap > 0,
        split=p.attrs["smallest_open_gap"] / p.attrs["largest_contact_gap"]
        >= MIN_SEPARATION_GENERATED,
        file=same_file,
    )
    if twice:
        again = G.generate_packing(n=n, dim=dim, rng=seed, protocol="soft", progress=False)
        checks["identical"] = all(
            np.array_equal(getattr(p, a), getattr(again, a))
            for a in ("position", "radius", "box_length", "contact_i", "contact_j", "rattler")
        )
    out = dict(
        ok=all(checks.values()), failed=[k for k, v in checks.items() if not v],
        Nc=Nc, M=M, phi=p.packing_fraction, gen_s=gen_s,
        largest_gap=p.attrs["largest_contact_gap"], min_stress=float(stress.min()),
    )
    out.update(split)
except Exception as exc:
    out = dict(ok=False, error=f"{type(exc).__name__}: {exc}")
    out.update(T)
out["seconds"] = out.get("gen_s", time.perf_counter() - t0)
usage = resource.getrusage(resource.RUSAGE_SELF)
out["peak_mb"] = usage.ru_maxrss / 1024
# CPU seconds of the whole child (generation, checks, I/O): the one-core cost, which a
# busy machine stretches in wall time but hardly changes
out["cpu_s"] = usage.ru_utime + usage.ru_stime
print(json.dumps(out))
"""


def run(n: int, seed: int, twice: bool, timeout: float, dim: int = 2) -> dict:
    try:
        res = subprocess.run(
            [sys.executable, "-c", _CHILD, str(n), str(seed), "1" if twice else "0", str(dim)],
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        lines = res.stdout.strip().splitlines()
        if not lines:
            return {"ok": False, "error": res.stderr.strip()[-300:], "seconds": 0, "peak_mb": 0}
        return json.loads(lines[-1])
    except subprocess.TimeoutExpired as exc:
        err = exc.stderr.decode() if isinstance(exc.stderr, bytes) else exc.stderr or ""
        last = err.strip().splitlines()[-1] if err.strip() else "before the first LP"
        return {
            "ok": False,
            "error": f"timeout {timeout:.0f}s (last: {last})",
            "seconds": timeout,
            "peak_mb": 0,
        }


def _row(n: int, seed, r: dict) -> str:
    if "Nc" not in r:
        blank = "| | | | | | "
        return (
            f"| {n} | {seed} | {r['seconds']:.1f} {blank}| {r['peak_mb']:.0f} | | | | "
            f"| no: {r.get('error', '')} |"
        )
    other = r["seconds"] - r["relax"] - r["refine"] - r["lp"]
    ok = "yes" if r["ok"] else "no: " + " ".join(r["failed"])
    return (
        f"| {n} | {seed} | {r['seconds']:.1f} | {r.get('cpu_s', float('nan')):.1f} "
        f"| {r['relax']:.1f} ({r['fire_steps']}) "
        f"| {r['refine']:.2f} | {r['lp']:.1f} ({r['n_lp']}) | {r.get('io', 0.0):.2f} "
        f"| {other:.1f} | {r['peak_mb']:.0f} | {r['Nc']} | {r['M']} | {r['phi']:.6f} "
        f"| {r['largest_gap']:.1e} | {ok} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("sizes", type=int, nargs="*", default=[1024, 4096, 16384])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--twice", action="store_true", help="check that a seed repeats exactly")
    ap.add_argument("--timeout", type=float, default=7200.0)
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2, help="disks or spheres")
    args = ap.parse_args()
    print(
        "| N | seed | total s | CPU s | relax s (FIRE steps) | refine s | LP s (LPs) | I/O s "
        "| other s | peak MB | Nc | M | phi | max contact gap | checks ok |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        rows = []
        for s in args.seeds:
            r = run(n, s, args.twice, args.timeout, args.dim)
            rows.append(r)
            print(_row(n, s, r), flush=True)
        if len(rows) > 1:
            med = statistics.median(r["seconds"] for r in rows)
            cpu = statistics.median(r.get("cpu_s", float("nan")) for r in rows)
            peak = max(r["peak_mb"] for r in rows)
            good = sum(bool(r["ok"]) for r in rows)
            print(
                f"| {n} | median | {med:.1f} | {cpu:.1f} | | | | | | {peak:.0f} (max) | | | | "
                f"| {good}/{len(rows)} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
