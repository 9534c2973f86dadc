"""Run every benchmark and write their tables into one Markdown page (``make bench``).

Each benchmark runs in a fresh process (so that its peak memory is its own) and
prints Markdown; this script collects their output under one heading each, with the
machine and the versions, and writes the page atomically. A benchmark that fails
gets its error in the page and a non-zero exit status.

    python tests/benchmarks/run_all.py --out docs/benchmarks.md [--only NAME ...]

With ``--only``, the sections of the other benchmarks are kept from the existing
page (each still says when it was run), so that one benchmark can be refreshed
without rerunning the hours of the rest.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).parent
# name: (script arguments, what it measures)
BENCHMARKS = {
    "packings": (["bench_packings.py"], "jamming protocols: time, memory, LPs, counts"),
    "paper protocol": (
        ["bench_packings.py", "--sizes", "--paper-sizes", "256", "1024"],
        "the paper's protocol at the paper's sizes",
    ),
    "scale": (
        ["bench_scale.py", "1024", "4096", "16384", "--seeds", "0", "1", "2"],
        "the soft protocol at scale: time split, memory, checks",
    ),
    "scale 65536": (
        ["bench_scale.py", "65536", "--seeds", "0", "1", "2"],
        "the soft protocol at N = 65536 (half an hour to an hour and a half per seed)",
    ),
    "startup": (["bench_startup.py"], "whole-process times of the command line, imports"),
    "modes": (["bench_modes.py"], "the direct method against N, sparse against dense"),
    "diagnose": (["bench_diagnose.py"], "the literature checks against N"),
    "strips": (["bench_strips.py"], "the strip product against depth, time against error"),
    "lattice": (["bench_lattice.py"], "the strip product on a twisted kagome against Bloch"),
    "theory": (["bench_theory.py"], "the projection function against mpmath"),
    "study": (["bench_study.py"], "the paper study on dask.distributed"),
}


def _sections(page: Path) -> dict[str, str]:
    """The existing page's sections by benchmark name ('## name: what' headings)."""
    if not page.exists():
        return {}
    out, name = {}, None
    for line in page.read_text().splitlines():
        if line.startswith("## "):
            name = line[3:].split(":", 1)[0]
            out[name] = []
        if name is not None:
            out[name].append(line)
    return {k: "\n".join(v).rstrip() for k, v in out.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/benchmarks.md"))
    parser.add_argument("--only", nargs="*", default=list(BENCHMARKS), choices=list(BENCHMARKS))
    args = parser.parse_args()
    sys.path.insert(0, str(HERE.parents[1]))
    from packings import provenance, write_text

    prov = provenance("make bench")
    lines = [
        "# Benchmarks",
        "",
        "Written by `make bench` (`tests/benchmarks/run_all.py`); each section is one",
        "script, run in a fresh process. Machine: "
        f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
        f"transmissibility {prov['version_transmissibility']}, numpy {prov['version_numpy']}, "
        f"scipy {prov['version_scipy']}, highspy {prov['version_highspy']} "
        f"(extras {prov['version_highspy_extras']}). "
        f"Run on {time.strftime('%Y-%m-%d')}.",
        "",
    ]
    old = _sections(args.out)
    status = 0
    for name in BENCHMARKS:
        if name not in args.only:
            if name in old:
                lines += [old[name], ""]
            continue
        argv, what = BENCHMARKS[name]
        t0 = time.perf_counter()
        res = subprocess.run(
            [sys.executable, str(HERE / argv[0]), *argv[1:]],
            capture_output=True,
            text=True,
            check=False,
        )
        seconds = time.perf_counter() - t0
        lines += [f"## {name}: {what}", "", f"`python tests/benchmarks/{' '.join(argv)}`", ""]
        lines += [res.stdout.rstrip(), ""]
        if res.returncode:
            status = 1
            tail = res.stderr.strip().splitlines()[-1:] or ["(no message)"]
            lines += [f"**failed** (exit {res.returncode}): {tail[0]}", ""]
        lines += [f"({seconds:.0f} s, run on {time.strftime('%Y-%m-%d')})", ""]
        print(f"{name}: {seconds:.0f} s{' FAILED' if res.returncode else ''}", flush=True)
        write_text(args.out, "\n".join(lines))  # a partial page survives a later failure
    return status


if __name__ == "__main__":
    sys.exit(main())
