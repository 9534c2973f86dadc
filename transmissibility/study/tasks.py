"""One task of a study: a realisation at a grid point, from its packing to every number stored.

:func:`run_task` is a pure function of its :class:`Task` (parameters and
realisation id): the packing's seed is derived from them, every BLAS call runs
on one thread (so that a task gives the same bits wherever it runs), and the
packing is read from, or written to, a cache of packing files keyed by its
parameters. A failure of the physics (a packing that would not jam, a count
that is wrong) is returned as an error record; it never raises.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["ESTIMATORS", "Task", "cached_packing", "packing_seed", "run_task"]

# chi estimators a study stores, by the analysis that provides them
ESTIMATORS = {
    "fit": ("basis", "least-squares kappa_p of the pessimistic basis, |p| <= 5 (the paper's)"),
    "fit_scaled": ("basis", "least-squares kappa_p of the pessimistic basis, |p| <= n/8"),
    "side": ("basis", "kappa_p from the side intensities ln(I_L/I_R)/(2 Delta), |p| <= 5"),
    "direct_spectrum": (
        "direct_spectrum",
        "slope at zero of the sorted transmission spectrum, translations removed, |p| <= 5",
    ),
    "direct_spectrum_finite": (
        "direct_spectrum",
        "the same with every mode that vanishes on a face removed too",
    ),
    "strips": (
        "strips",
        "slope at zero of the sorted strip spectrum, translations removed, |p| <= 5",
    ),
    "strips_finite": ("strips", "the same with every mode that vanishes on a face removed too"),
}
METHODS = ("direct", "strips")
QUOTIENTS = ("translations", "finite")
# window of the spectrum slopes, as the paper's basis fit
_P_FIT = 5


@dataclass(frozen=True)
class Task:
    """Everything one realisation needs; tasks are equal only if they compute the same.

    Attributes
    ----------
    index : (int, int, int)
        Position in the grid (width, depth, seed).
    seed : int
        Realisation id.
    width, depth : float
        The grid coordinates (``depth`` is D, or D / W for an aspect grid).
    box : (float, float)
        Nominal (W, D).
    n : int
        Disks.
    protocol, convention : str
        The packing protocol (slp, soft or paper) and contact convention (jammed or paper).
    cut_x : float or None
        The cut line x (None: 0, the box edge).
    analyses : tuple of str
        The analyses switched on.
    cache : str
        Directory of cached packing files.
    call : str
        Provenance of generated packings.
    lattice : tuple of float or None
        ``(x1, x2, x3, z, disorder)`` of a kagome study (width in cells, depth in rows).
    """

    index: tuple[int, int, int]
    seed: int
    width: float
    depth: float
    box: tuple[float, float]
    n: int
    protocol: str
    convention: str
    cut_x: float | None
    analyses: tuple[str, ...]
    cache: str
    call: str = ""
    lattice: tuple | None = None

    @property
    def aspect(self) -> float:
        """Box aspect Lx / Ly = D / W."""
        return self.box[1] / self.box[0]


def packing_seed(seed: int, n: int, aspect: float) -> int:
    """The generator seed of realisation ``seed`` at (n, aspect).

    Derived with ``numpy.random.SeedSequence`` from all three, so that the same
    realisation id at two shapes gives independent random starts (the same
    integer seed would start both from the same uniform stream).

    Parameters
    ----------
    seed : int
        Realisation id.
    n : int
        Disks of the packing.
    aspect : float
        Box aspect D / W (rounded to six decimals in the derivation).

    Returns
    -------
    int
        A non-negative seed below 2**62 for the packing generator.
    """
    ss = np.random.SeedSequence([int(seed), int(n), round(float(aspect) * 1e6)])
    return int(ss.generate_state(1, dtype=np.uint64)[0] % np.uint64(2**62))


def _cache_file(cache: Path, protocol: str, convention: str, n: int, aspect: float, seed: int):
    return cache / f"{protocol}_{convention}_n{n}_aspect{aspect:.6g}_seed{seed}.nc"


def cached_packing(task: Task):
    """The task's packing from the cache, or generated and cached.

    Packings of the paper convention by the slp and soft protocols are the
    jammed packing of the same realisation with its weakest contact opened, so
    both conventions share one cached file (and one realisation).

    Returns
    -------
    packing : Packing
    seconds : float
        Generation time (0 when read from the cache).
    cached : bool
    """
    from packings import (
        PackingFileError,
        generate_packing,
        read_packing,
        to_paper_convention,
        write_packing,
    )

    if task.lattice is not None:
        return _lattice_network(task), 0.0, False

    cache = Path(task.cache)
    seed = packing_seed(task.seed, task.n, task.aspect)
    derive = task.convention == "paper" and task.protocol != "paper"
    convention = "jammed" if derive else task.convention
    path = _cache_file(cache, task.protocol, convention, task.n, task.aspect, seed)
    t0 = time.perf_counter()
    packing, cached = None, False
    if path.exists():
        try:
            packing, cached = read_packing(path), True
        except PackingFileError:
            packing = None  # a damaged cache entry is regenerated (atomically replaced)
    if packing is None:
        packing = generate_packing(
            n=task.n,
            aspect=task.aspect,
            rng=seed,
            protocol=task.protocol,
            convention=convention,
            strict=True,
            max_tries=5,
            progress=False,
            call=task.call,
        )
        write_packing(packing, path)
    if derive:
        packing = to_paper_convention(packing)
    return packing, (0.0 if cached else time.perf_counter() - t0), cached


def _lattice_network(task: Task):
    """The kagome network of a lattice task (built in milliseconds: never cached)."""
    from packings import kagome_cell, kagome_lattice

    x1, x2, x3, z, disorder = task.lattice
    seed = packing_seed(task.seed, task.n, task.aspect)
    net = kagome_lattice(
        kagome_cell(x1, x2, x3, z),
        width=round(task.box[0]),
        rows=round(task.box[1]),
        disorder=disorder,
        rng=seed,
    )
    net.attrs.update(seed=seed, protocol="kagome", call=task.call)
    return net


def _chi(values: dict, name: str, fit, n_points: int | None = None) -> None:
    if fit is None:
        return
    k = list(ESTIMATORS).index(name)
    values["chi"][k] = fit.slope
    values["chi_stderr"][k] = fit.slope_stderr
    values["kappa_0"][k] = fit.intercept
    values["kappa_0_stderr"][k] = fit.intercept_stderr
    values["chi_points"][k] = fit.n_points if n_points is None else n_points


def _put(values: dict, name: str, data) -> None:
    """Write ``data`` into the padded array ``values[name]`` (leading entries)."""
    data = np.asarray(data)
    target = values[name]
    if data.shape[0] > target.shape[-1]:
        raise ValueError(
            f"{data.shape[0]} values of '{name}' exceed the store's padded axis of "
            f"{target.shape[-1]}"
        )
    target[..., : data.shape[0]] = data


def _analyse(task: Task, packing, values: dict) -> None:
    from transfer import (
        compare_decay_rates,
        cut_packing,
        decay_spectra,
        fit_decay,
        fit_rank_slope,
        pessimistic_basis,
        projection,
        projection_profile,
        scaled_p_max,
        side_decay_rates,
        zero_modes,
    )
    from transfer.analysis import chi_fit

    todo = set(task.analyses)
    cut = cut_packing(packing, cut_x=task.cut_x)
    W = cut.width
    values["n_cut"] = cut.n_cut
    zero = None
    if todo & {"basis", "projection", "direct_spectrum"}:
        zero = zero_modes(cut)
        values["n_free_modes"] = zero.n_modes
    if "basis" in todo:
        pb = pessimistic_basis(cut, zero)
        decay = fit_decay(cut.x[cut.particles], pb.modes, min_zero=2 * cut.n_cut)
        side = side_decay_rates(cut, pb)
        n = zero.n_modes
        _chi(values, "fit", chi_fit(pb.p, decay, p_max=_P_FIT))
        _chi(values, "fit_scaled", chi_fit(pb.p, decay, p_max=scaled_p_max(n)))
        _chi(values, "side", chi_fit(pb.p, decay, p_max=_P_FIT, kappa=side))
        # p runs over -P .. P on the store's axis; index p + P
        P = (values["kappa"].shape[-1] - 1) // 2
        if np.max(np.abs(pb.p)) > P:
            raise ValueError(f"labels |p| up to {np.max(np.abs(pb.p))} exceed the store's {P}")
        at = pb.p + P
        values["kappa"][at] = decay.kappa
        values["kappa_stderr"][at] = decay.kappa_stderr
        values["kappa_side"][at] = np.where(decay.finite, np.nan, side)
        values["mode_kind"][at] = decay.finite.astype(np.int8)
        values["n_finite_basis"] = int(decay.finite.sum())
        values["n_exponential_basis"] = int(n - decay.finite.sum())
    if "projection" in todo:
        prof = projection_profile(cut, projection(zero.Z))
        values["f_mid_W"] = prof.f_mid * W
        _put(values, "profile", prof.f)
        _put(values, "profile_x", prof.x)
    methods = tuple(m for m in METHODS if {"direct": "direct_spectrum"}.get(m, m) in todo)
    if methods:
        layers = {}
        if task.lattice is not None:
            # a lattice's rows are sqrt 3/2 apart and its bonds shorter than 0.53:
            # end and shared layers of one row (the packings' 3 and 4 would not fit)
            h = float(packing.attrs["row_spacing"])
            layers = dict(end_layer=h, shared_layer=h)
        spectra = decay_spectra(cut, methods=methods, quotients=QUOTIENTS, zero=zero, **layers)
        for (method, quotient), spec in spectra.items():
            i, j = METHODS.index(method), QUOTIENTS.index(quotient)
            _put_row(values, "spectrum_kappa", (i, j), spec.kappa)
            _put_row(values, "spectrum_kappa_stderr", (i, j), spec.kappa_stderr)
            values["n_transmitting"][i, j] = spec.n_transmitting
            values["n_finite"][i, j] = spec.n_finite
            values["n_vanishing_left"][i] = spec.n_vanishing_left
            values["n_vanishing_right"][i] = spec.n_vanishing_right
            values["n_sliding"][i] = spec.n_sliding
            values["precision_floor"][i] = spec.precision_floor
            name = ("direct_spectrum" if method == "direct" else "strips") + (
                "" if quotient == "translations" else "_finite"
            )
            _chi(values, name, fit_rank_slope(spec.kappa, p_max=_P_FIT))
            if method == "strips":
                values["n_free_modes"] = spec.n_free_modes
        if "comparison" in todo:
            for j, q in enumerate(QUOTIENTS):
                try:
                    diff = compare_decay_rates(spectra["strips", q], spectra["direct", q])
                except ValueError:
                    continue  # the methods disagree on the count: n_compared stays -1
                values["n_compared"][j] = len(diff)
                values["max_difference"][j] = float(np.max(np.abs(diff))) if len(diff) else 0.0


def _put_row(values: dict, name: str, at: tuple, data) -> None:
    data = np.asarray(data)
    row = values[name][at]
    if len(data) > len(row):
        raise ValueError(f"{len(data)} rates exceed the store's padded axis of {len(row)}")
    row[: len(data)] = data


def _peak_memory_mb() -> float:
    """Peak resident memory of this process so far (the worker's, under dask)."""
    try:
        import resource
    except ImportError:  # not on POSIX
        return float("nan")
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_task(task: Task, template: dict) -> dict:
    """Compute one realisation.

    Parameters
    ----------
    task : Task
        The realisation: grid point, realisation id, protocol, analyses, cache.
    template : dict of str to ndarray
        Every stored variable of one realisation, filled with its fill value
        (:func:`transmissibility.study.store.empty_record`); copied, not changed.

    Returns
    -------
    dict
        ``index``, ``status`` (1 done, 2 failed), ``error`` (one line, "" if
        none) and ``values`` (the filled copy of ``template``).
    """
    from threadpoolctl import threadpool_info, threadpool_limits

    values = {k: np.array(v, copy=True) for k, v in template.items()}
    t0 = time.perf_counter()
    status, error = 1, ""
    # one BLAS thread: reproducible bits, and no oversubscription of the workers
    with threadpool_limits(limits=1):
        values["blas_threads"] = max(
            (int(i.get("num_threads", 1)) for i in threadpool_info()), default=1
        )
        try:
            packing, seconds, cached = cached_packing(task)
            values["packing_seed"] = int(packing.attrs.get("seed", -1))
            lattice = task.lattice is not None
            values["n_particles"] = packing.n_nodes if lattice else packing.n_particles
            values["n_backbone"] = packing.n_backbone
            values["n_contacts"] = packing.n_bonds if lattice else packing.n_contacts
            values["n_lp"] = int(packing.attrs.get("n_lp", -1))
            values["packing_fraction"] = np.nan if lattice else packing.packing_fraction
            values["box_width"] = float(packing.box_length[1])
            values["box_depth"] = float(packing.box_length[0])
            values["packing_cached"] = int(cached)
            values["seconds_packing"] = seconds
            t1 = time.perf_counter()
            _analyse(task, packing, values)
            values["seconds_analysis"] = time.perf_counter() - t1
        except Exception as exc:  # recorded, never raised: the other tasks go on
            status = 2
            where = traceback.extract_tb(exc.__traceback__)[-1]
            error = (
                f"{type(exc).__name__}: {exc} ({Path(where.filename).name}:{where.lineno})"
            ).replace("\n", " ")
    values["seconds_total"] = time.perf_counter() - t0
    values["peak_memory_mb"] = _peak_memory_mb()
    return {"index": task.index, "status": status, "error": error, "values": values}
