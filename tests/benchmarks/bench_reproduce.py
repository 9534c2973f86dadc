"""Does the protocol code here make the same packings, bit for bit, as another version?

The protocol fingerprint (:func:`packings.provenance.protocol_fingerprint`) is a hash of
the code: any edit of a protocol module changes it, also one that changes no bit of any
packing (a refactor, a new dimension). This benchmark decides that question by
experiment. It generates the same packings with the other version's code (a checkout,
run in its own process with that checkout first on ``sys.path``) and with the code here,
and compares every array of the two files (positions, radii, box, rattlers, contacts)
bit for bit::

    python tests/benchmarks/bench_reproduce.py --old-code <commit or checkout> [--certify]

A commit is checked out into a temporary git worktree (removed afterwards). ``make
bench`` runs it against 3eab2ba, the code that made the shipped 2D packings: as long as
the code here reproduces them, their data stays this code's.

The cases cover every 2D protocol (slp, soft, paper), both conventions, strict retries,
sizes from 64 to 4096 and boxes of aspect 1 and 2. With ``--certify`` and every case
identical, the pair (fingerprint here, fingerprint there) is recorded in
``packings/fingerprints.toml`` with the evidence; data made by the old fingerprint is
then accepted as made by this code (:func:`packings.provenance.same_packings`).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LINEAGE = ROOT / "packings" / "fingerprints.toml"
ARRAYS = ("position", "radius", "box_length", "rattler", "contact_i", "contact_j")

# (protocol, convention, n, aspect, seed, strict): every protocol and convention
CASES = [
    ("slp", "jammed", 64, 1.0, 0, False),
    ("slp", "jammed", 256, 2.0, 1, False),
    ("slp", "paper", 128, 1.0, 2, True),
    ("slp", "jammed", 1024, 1.0, 3, False),
    ("soft", "jammed", 256, 1.0, 0, False),
    ("soft", "paper", 1024, 2.0, 1, True),
    ("soft", "jammed", 4096, 1.0, 2, False),
    ("paper", "jammed", 64, 1.0, 0, True),
    ("paper", "paper", 96, 1.0, 1, True),
]

_GENERATE = """
import json, sys, time
from packings import generate_packing, write_packing
from packings.provenance import protocol_fingerprint
cases, out = json.loads(sys.argv[1]), sys.argv[2]
for k, (protocol, convention, n, aspect, seed, strict) in enumerate(cases):
    t = time.perf_counter()
    p = generate_packing(n=n, aspect=aspect, rng=seed, protocol=protocol,
                         convention=convention, strict=strict, progress=False)
    write_packing(p, f"{out}/{k}.nc")
    print(json.dumps({"case": k, "seconds": time.perf_counter() - t}), flush=True)
print(json.dumps({"fingerprint": protocol_fingerprint()}), flush=True)
"""


def _generate(code: Path, out: Path, cases: list) -> tuple[str, list[float]]:
    """Generate ``cases`` with the package at ``code`` into ``out``; its fingerprint and times."""
    env = {**os.environ, "PYTHONPATH": str(code), "OPENBLAS_NUM_THREADS": "1"}
    run = subprocess.run(
        [sys.executable, "-c", _GENERATE, json.dumps(cases), str(out)],
        cwd=code,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if run.returncode:
        raise SystemExit(f"generation with {code} failed:\n{run.stderr.strip().splitlines()[-1]}")
    lines = [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")]
    return lines[-1]["fingerprint"], [line["seconds"] for line in lines[:-1]]


@contextlib.contextmanager
def _checkout(old: str, where: Path):
    """The other version's code: a directory as it is, or a revision in a git worktree."""
    if Path(old).is_dir():
        yield Path(old).resolve()
        return
    git = ["git", "-C", str(ROOT)]
    subprocess.run(
        [*git, "worktree", "add", "--detach", str(where), old], check=True, capture_output=True
    )
    try:
        yield where
    finally:
        subprocess.run(
            [*git, "worktree", "remove", "--force", str(where)], check=False, capture_output=True
        )


def _identical(a: Path, b: Path) -> bool:
    import numpy as np
    import xarray as xr

    with xr.open_dataset(a, engine="h5netcdf") as x, xr.open_dataset(b, engine="h5netcdf") as y:
        return all(np.array_equal(x[v].values, y[v].values) for v in ARRAYS)


def _certify(new: str, old: str, evidence: str) -> None:
    import tomllib

    known = tomllib.loads(LINEAGE.read_text()) if LINEAGE.exists() else {}
    if any(e["fingerprint"] == new and e["same_as"] == old for e in known.get("same", [])):
        return
    entry = (
        f'\n[[same]]\nfingerprint = "{new}"\nsame_as = "{old}"\n'
        f'checked = "{datetime.date.today().isoformat()}"\nevidence = "{evidence}"\n'
    )
    tmp = LINEAGE.with_suffix(".toml.tmp")
    tmp.write_text((LINEAGE.read_text() if LINEAGE.exists() else "") + entry)
    os.replace(tmp, LINEAGE)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--old-code", required=True, help="a git revision, or a checkout directory")
    ap.add_argument("--certify", action="store_true", help="record the pair if all are identical")
    ap.add_argument("--quick", action="store_true", help="the cases up to N = 256 only")
    args = ap.parse_args(argv)
    cases = [c for c in CASES if not args.quick or c[2] <= 256]
    with tempfile.TemporaryDirectory() as tmp:
        old_dir, new_dir = Path(tmp, "old"), Path(tmp, "new")
        old_dir.mkdir()
        new_dir.mkdir()
        t0 = time.perf_counter()
        with _checkout(args.old_code, Path(tmp, "code")) as code:
            old_fp, old_s = _generate(code, old_dir, cases)
        new_fp, new_s = _generate(ROOT, new_dir, cases)
        same = [_identical(old_dir / f"{k}.nc", new_dir / f"{k}.nc") for k in range(len(cases))]
    print(f"fingerprint there `{old_fp}`, here `{new_fp}`\n")
    head = "protocol | convention | N | aspect | seed | strict | there (s) | here (s) | identical"
    print(f"| {head} |\n|---|---|---:|---:|---:|---|---:|---:|---|")
    for case, a, b, ok in zip(cases, old_s, new_s, same, strict=True):
        row = [*map(str, case), f"{a:.1f}", f"{b:.1f}", "yes" if ok else "NO"]
        print("| " + " | ".join(row) + " |")
    print(f"\n{sum(same)} of {len(same)} identical ({time.perf_counter() - t0:.0f} s)")
    if args.certify and all(same) and old_fp != new_fp:
        evidence = (
            f"{len(cases)} packings (protocols slp, soft, paper; both conventions; N 64 to "
            f"{max(c[2] for c in cases)}) identical bit for bit "
            "(tests/benchmarks/bench_reproduce.py)"
        )
        _certify(new_fp, old_fp, evidence)
        print(f"recorded in {LINEAGE.relative_to(ROOT)}: {new_fp} makes the packings of {old_fp}")
    return 0 if all(same) else 1


if __name__ == "__main__":
    sys.exit(main())
