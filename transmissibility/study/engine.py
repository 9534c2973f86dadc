"""Running a study: every pending task on dask.distributed, each result written as it lands.

By default a ``LocalCluster`` of process workers with one thread each (dask sets
OMP/MKL/OPENBLAS_NUM_THREADS = 1 in process workers, and every task also pins
BLAS to one thread with threadpoolctl); ``scheduler="tcp://HOST:PORT"`` runs the
same study on an existing cluster, whose workers need the toolkit installed and
the store and the packing cache on a file system (or object store) they share
with the client. ``workers=0`` runs the tasks one after another in this process,
without dask; the results are bit-identical.

Each task writes its own region of the store as it finishes (on the worker that
ran it: the client only counts), so a run that is interrupted (Ctrl-C,
``kill -9``, a lost worker) loses no finished task, and running the same spec
into the same store again computes only what is missing.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .spec import StudySpec
from .store import STATUS, StoreWriter, create_store, empty_record, open_study, read_status
from .tasks import Task, run_task

__all__ = ["StudySummary", "run_study", "study_status", "study_tasks"]


@dataclass(frozen=True)
class StudySummary:
    """What a run of :func:`run_study` did.

    Attributes
    ----------
    store : Path
        The zarr store the run wrote into.
    n_tasks : int
        Realisations in the grid.
    n_already : int
        Done or failed before this run (not recomputed).
    n_done, n_failed : int
        Finished by this run.
    n_lost : int
        Not finished: the worker was lost or the run interrupted (computed on the
        next run).
    seconds : float
        Wall time of the run.
    compute_seconds : float
        From the first task started to the last landed (without starting the cluster).
    workers : int
        Worker processes (0: in this process).
    """

    store: Path
    n_tasks: int
    n_already: int
    n_done: int
    n_failed: int
    n_lost: int
    seconds: float
    compute_seconds: float
    workers: int

    def line(self) -> str:
        """The summary as one line of text.

        Returns
        -------
        str
            Tasks done, failed and already there, the workers and the wall time.
        """
        where = "in-process" if self.workers == 0 else f"{self.workers} workers"
        text = (
            f"{self.store}: {self.n_done} done, {self.n_failed} failed, {self.n_already} "
            f"already there, of {self.n_tasks} ({where}, {self.seconds:.1f} s)"
        )
        if self.n_lost:
            text += f"; {self.n_lost} not finished: run again to complete"
        return text


def _spec_key(spec: StudySpec) -> str:
    """What must match for a store to hold a spec's results."""
    return json.dumps(
        {
            "width": spec.width,
            spec.depth_kind: spec.depth,
            "seeds": spec.seeds,
            "protocol": spec.protocol,
            "convention": spec.convention,
            "cut_x": spec.cut_x,
            "analyses": spec.analyses,
        },
        sort_keys=True,
    )


def _attrs(spec: StudySpec, call: str | None) -> dict:
    from importlib import metadata

    from packings import provenance

    attrs = {
        "study": spec.name,
        "description": spec.description,
        "spec": spec.text,
        "spec_key": _spec_key(spec),
        "protocol": spec.protocol,
        "convention": spec.convention,
        "cut_x": float("nan") if spec.cut_x is None else spec.cut_x,
        "analyses": ",".join(k for k, v in spec.analyses.items() if v),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        **provenance(call),
    }
    for name in ("zarr", "dask", "distributed"):
        try:
            attrs[f"version_{name}"] = metadata.version(name)
        except metadata.PackageNotFoundError:
            attrs[f"version_{name}"] = "not installed"
    return attrs


def study_tasks(spec: StudySpec, *, cache: str | Path, call: str = "") -> list[Task]:
    """Every task of the grid, in grid order.

    Parameters
    ----------
    spec : StudySpec
        The study: its grid, protocol, convention, cut line and analyses.
    cache : str or path-like
        Directory of cached packing files the tasks read and write.
    call : str
        Recorded in the provenance of generated packings.

    Returns
    -------
    list of Task
        One per realisation, width slowest and seed fastest.
    """
    analyses = tuple(k for k, v in spec.analyses.items() if v)
    tasks = []
    for iw, w in enumerate(spec.width):
        for idp, d in enumerate(spec.depth):
            box = spec.box(w, d)
            for isd, seed in enumerate(spec.seeds):
                tasks.append(
                    Task(
                        index=(iw, idp, isd),
                        seed=int(seed),
                        width=w,
                        depth=d,
                        box=box,
                        n=spec.n_particles(w, d),
                        protocol=spec.protocol,
                        convention=spec.convention,
                        cut_x=spec.cut_x,
                        analyses=analyses,
                        cache=str(cache),
                        call=call,
                        lattice=spec.lattice,
                    )
                )
    return tasks


def _prepare(spec: StudySpec, out: Path, call: str | None) -> None:
    if out.exists():
        ds = open_study(out, load=False)
        if ds.attrs.get("spec_key") != _spec_key(spec):
            raise ValueError(
                f"{out} holds another study (its grid or analyses differ from "
                f"{spec.name!r}); write to a new --out: the packing cache is shared, "
                "so no packing is generated twice"
            )
        return
    create_store(out, spec, _attrs(spec, call))


def _progress(total: int, initial: int, progress: bool | None):
    from tqdm.auto import tqdm

    if progress is None:
        progress = sys.stderr.isatty()
    return tqdm(total=total, initial=initial, unit="task", desc="study", disable=not progress)


def run_study(
    spec: StudySpec,
    out: str | Path,
    *,
    cache: str | Path | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    retry_failed: bool = False,
    call: str | None = None,
    progress: bool | None = None,
) -> StudySummary:
    """Run (or resume) a study into a zarr store.

    Parameters
    ----------
    spec : StudySpec
        The study to run (:func:`~transmissibility.study.load_spec`,
        :func:`~transmissibility.study.parse_spec`).
    out : path-like
        The store (a directory); created, or resumed if it holds this spec.
    cache : path-like, optional
        Directory of cached packing files (default: ``packings`` beside the store).
    scheduler : str, optional
        Address of a running dask scheduler; default: a LocalCluster.
    workers : int, optional
        Local worker processes (default: the machine's cores); 0 runs in this
        process without dask. Ignored with ``scheduler``.
    retry_failed : bool
        Compute failed tasks again (by default they keep their recorded error).
    call : str, optional
        Recorded in the provenance.
    progress : bool, optional
        Progress bar over finished tasks (default: when stderr is a terminal).

    Returns
    -------
    StudySummary
        Tasks done, failed, already there and not finished; the timings.
    """
    t0 = time.perf_counter()
    out = Path(out)
    cache = Path(cache) if cache is not None else out.parent / "packings"
    cache.mkdir(parents=True, exist_ok=True)
    _prepare(spec, out, call)
    status = read_status(out)
    todo = status == STATUS["pending"]
    if retry_failed:
        todo |= status == STATUS["failed"]
    tasks = [t for t in study_tasks(spec, cache=cache, call=call or "") if todo[t.index]]
    n_already = int(status.size - len(tasks))
    template = empty_record(spec)
    n_workers = 0 if workers == 0 and scheduler is None else (workers or os.cpu_count() or 1)
    counts = {"done": 0, "failed": 0}
    bar = _progress(int(status.size), n_already, progress)
    clock = {"first": None, "last": None}

    def start():
        clock["first"] = time.perf_counter()

    def land(landed):
        clock["last"] = time.perf_counter()
        counts["done" if landed["status"] == STATUS["done"] else "failed"] += 1
        bar.update(1)

    try:
        if not tasks:
            pass
        elif n_workers == 0:
            writer = StoreWriter(out)
            start()
            for task in tasks:
                record = run_task(task, template)
                writer.write(record)
                land(record)
        else:
            n_workers = _run_distributed(
                tasks, template, str(out), start, land, scheduler, n_workers
            )
    finally:
        bar.close()
    n_lost = len(tasks) - counts["done"] - counts["failed"]
    return StudySummary(
        store=out,
        n_tasks=int(status.size),
        n_already=n_already,
        n_done=counts["done"],
        n_failed=counts["failed"],
        n_lost=n_lost,
        seconds=time.perf_counter() - t0,
        compute_seconds=(clock["last"] - clock["first"]) if clock["last"] else 0.0,
        workers=n_workers,
    )


# one writer per store in each worker process (a cluster lives for one run)
_WRITERS: dict[str, StoreWriter] = {}


def _run_and_write(task: Task, template: dict, store: str) -> dict:
    """Run one task and write its record into the store, on the worker that runs it;
    return the index and status (all the client needs)."""
    record = run_task(task, template)
    if store not in _WRITERS:
        _WRITERS[store] = StoreWriter(store)
    _WRITERS[store].write(record)
    return {"index": record["index"], "status": record["status"]}


def _run_distributed(tasks, template, store, start, land, scheduler, n_workers) -> int:
    """Submit every task, land each result as it completes; the worker count used."""
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    client = Client(cluster if cluster is not None else scheduler)
    try:
        if cluster is None:
            n_workers = len(client.scheduler_info()["workers"])
        shared = client.scatter(template, broadcast=True)
        start()
        # the tasks are pure functions of their Task, each distinct: dask may key them
        futures = [
            client.submit(_run_and_write, task, shared, store, pure=False) for task in tasks
        ]
        for fut in as_completed(futures):
            try:
                record = fut.result()
            except Exception:  # a lost worker: the task stays pending for the next run
                continue
            land(record)
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return n_workers


def study_status(out: str | Path) -> str:
    """Done, failed and pending tasks per grid point, the failures' errors, the totals.

    Parameters
    ----------
    out : str or path-like
        The study's store, as :func:`~transmissibility.study.open_study` takes it.

    Returns
    -------
    str
        A report of several lines: one per grid point, the first ten failures, the totals.
    """
    ds = open_study(out)
    grid = [d for d in ds["status"].dims if d != "seed"]
    lines = [f"{out}: study {ds.attrs.get('study', '?')!r} ({ds.attrs.get('analyses', '')})"]
    status = ds["status"].values
    for iw, w in enumerate(ds[grid[0]].values):
        for idp, d in enumerate(ds[grid[1]].values):
            s = status[iw, idp]
            lines.append(
                f"  {grid[0]} {w:g}, {grid[1]} {d:g}: {np.sum(s == 1)} done, "
                f"{np.sum(s == 2)} failed, {np.sum(s == 0)} pending"
            )
    failed = np.argwhere(status == STATUS["failed"])
    for idx in failed[:10]:
        lines.append(f"  failed {tuple(int(i) for i in idx)}: {ds['error'].values[tuple(idx)]}")
    if len(failed) > 10:
        lines.append(f"  ... and {len(failed) - 10} more failures")
    lines.append(
        f"total: {np.sum(status == 1)} done, {np.sum(status == 2)} failed, "
        f"{np.sum(status == 0)} pending of {status.size}"
    )
    return "\n".join(lines)
