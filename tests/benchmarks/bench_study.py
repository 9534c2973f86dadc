"""Benchmark: ensemble studies on dask.distributed.

1. The ``paper`` spec (four shapes x 20 realisations) from scratch on two local
   workers: wall time, compute time, peak memory per worker, the time split
   (packings, analyses). Target: 15 minutes or less.
2. The same spec again into a new store with every packing cached. Target: under
   a minute.
3. Throughput against the worker count (1 and 2) on the ``small`` spec's shapes
   with 24 realisations, each from a fresh cache, three times alternating:
   realisations per second from the first task to the last (cluster start-up
   excluded), and wall time. Target: two workers at least 1.8 x one (medians).

    python tests/benchmarks/bench_study.py [--out DIR] [--skip-paper]

The paper store is kept in DIR (default tests/benchmarks/.cache/study), where the
answer's tables and the notebook's data are computed from.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import time
from pathlib import Path

import numpy as np

from transmissibility.study import load_spec, open_study, run_study

CACHE = Path(__file__).parent / ".cache" / "study"


def _report(name: str, summary, store: Path) -> None:
    ds = open_study(store)
    done = ds["status"].values == 1
    gen = ds["seconds_packing"].values[done]
    ana = ds["seconds_analysis"].values[done]
    mem = ds["peak_memory_mb"].values[done]
    print(
        f"| {name} | {summary.workers} | {summary.n_done} | {summary.seconds:.0f} | "
        f"{summary.compute_seconds:.0f} | {gen.sum():.0f} | {ana.sum():.0f} | "
        f"{np.max(mem):.0f} | {summary.n_failed} |"
    )


def paper(out: Path) -> None:
    spec = load_spec("paper")
    print(
        "| run | workers | done | wall s | compute s | packings core-s | analyses core-s "
        "| peak MB per worker | failed |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    store, cache = out / "paper.zarr", out / "packings"
    for path in (store, cache):
        shutil.rmtree(path, ignore_errors=True)
    s = run_study(spec, store, cache=cache, workers=2)
    _report("paper, from scratch", s, store)
    again = out / "paper_cached.zarr"
    shutil.rmtree(again, ignore_errors=True)
    s = run_study(spec, again, cache=cache, workers=2)
    _report("paper, packings cached", s, again)
    shutil.rmtree(again)
    ds = open_study(store)
    for w in ds["width"].values:
        for d in ds["depth"].values:
            sel = ds.sel(width=w, depth=d)
            done = sel["status"].values == 1
            print(
                f"  W {w:g} D {d:g}: N {int(np.median(sel['n_particles'].values[done]))}, "
                f"packing {np.median(sel['seconds_packing'].values[done]):.1f} s, analyses "
                f"{np.median(sel['seconds_analysis'].values[done]):.1f} s (medians)"
            )


def throughput(out: Path, repeats: int = 3) -> None:
    base = load_spec("small")
    spec = dataclasses.replace(base, seeds=tuple(range(24)))
    print("| workers | realisations | wall s | compute s | realisations / s |")
    print("|---|---|---|---|---|")
    rates = {1: [], 2: []}
    for _ in range(repeats):
        for workers in (1, 2):
            store, cache = out / f"small_{workers}.zarr", out / f"packings_small_{workers}"
            for path in (store, cache):
                shutil.rmtree(path, ignore_errors=True)
            t0 = time.perf_counter()
            s = run_study(spec, store, cache=cache, workers=workers)
            wall = time.perf_counter() - t0
            rates[workers].append(s.n_done / s.compute_seconds)
            print(
                f"| {workers} | {s.n_done} | {wall:.1f} | {s.compute_seconds:.1f} | "
                f"{rates[workers][-1]:.2f} |"
            )
            shutil.rmtree(store)
            shutil.rmtree(cache)
    ratio = np.median(rates[2]) / np.median(rates[1])
    print(f"two workers / one (medians of {repeats}): {ratio:.2f} x (target 1.8 x)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CACHE)
    parser.add_argument("--skip-paper", action="store_true")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    throughput(args.out)
    if not args.skip_paper:
        paper(args.out)


if __name__ == "__main__":
    main()
