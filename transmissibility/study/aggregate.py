"""Ensemble statistics of a study: means with standard errors, depth averages, tables.

Every statistic is over the realisations that finished and have the value
(NaN-skipping): the mean, the standard error ``std(ddof=1) / sqrt(n)`` and the
count n. "Averaged over depths" pools the realisations of every depth at a
width, each with weight one, as the paper averages "over different system
depths and different realisations".

chi W is each realisation's chi times its packing's own periodic width
(``box_width``, stored as ``chi_W``), never the grid's nominal width: the
jammed box only approximates the width the spec asks for.
"""

from __future__ import annotations

import os

import numpy as np

from .tasks import WIDTH_SCALED

__all__ = [
    "chi_W",
    "depth_averaged",
    "depth_dependence",
    "depth_dim",
    "done",
    "ensemble",
    "estimator_table",
    "width_scaled",
]


def depth_dim(obj) -> str:
    """The grid dimension besides width and seed: ``depth`` or ``aspect``."""
    dims = obj["status"].dims if hasattr(obj, "data_vars") else obj.dims
    return next(d for d in dims if d not in ("width", "seed"))


def done(ds, da):
    """``da`` where the realisation finished (NaN elsewhere)."""
    return da.where(ds["status"] == 1)


def width_scaled(ds, name: str):
    """A stored rate times the packing's own width, by its name in the store.

    The names are those of :data:`~transmissibility.study.tasks.WIDTH_SCALED`.
    Stores written before these were stored get the same product, the rate times
    ``box_width``, computed here.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
    name : str
        ``chi_W``, ``kappa_0_W``, ``kappa_W``, ... (a key of ``WIDTH_SCALED``).

    Returns
    -------
    xarray.DataArray
        The grid dims and those of its rate; every realisation, finished or not.
    """
    if name in ds:
        return ds[name]
    rate, _ = WIDTH_SCALED[name]
    return ds[rate] * ds["box_width"]


def chi_W(study, estimator: str = "fit", *, pooled: bool = False):
    """chi W by one estimator: mean, standard error and count per shape (or per width).

    Parameters
    ----------
    study : xarray.Dataset or str or path-like
        A study, as :func:`~transmissibility.study.open_study` returns it, or its
        store or exported file.
    estimator : str
        One of the store's ``estimator`` coordinate
        (:data:`~transmissibility.study.ESTIMATORS`); default the paper's basis fit.
    pooled : bool
        Pool the depths at each width, every realisation weight one (the paper's
        "averaged over different system depths and different realisations").

    Returns
    -------
    xarray.Dataset
        ``mean``, ``stderr`` (NaN with fewer than two values) and ``count``, dims
        (width, depth) (or (width, aspect)), or (width,) when pooled; and
        ``chi_W``, dims (width, depth, seed): the realisations' values, NaN where
        a realisation did not finish or the estimator has no value.

    Raises
    ------
    ValueError
        If the study holds no estimator of that name.
    """
    if isinstance(study, str | os.PathLike):
        from .store import open_study

        study = open_study(study)
    names = [str(e) for e in study["estimator"].values]
    if estimator not in names:
        raise ValueError(f"unknown estimator {estimator!r}; the study holds {', '.join(names)}")
    values = done(study, width_scaled(study, "chi_W").sel(estimator=estimator, drop=True))
    stats = depth_averaged(values) if pooled else ensemble(values)
    out = stats.assign(chi_W=values)
    out["chi_W"].attrs = {"long_name": "chi W of each realisation", "units": "1"}
    out.attrs = {"estimator": estimator, "pooled_over_depths": int(pooled)}
    return out


def ensemble(da, *, over=("seed",)):
    """Mean, standard error and count of ``da`` over the dims ``over``.

    Parameters
    ----------
    da : xarray.DataArray
        Values per realisation, e.g. dims (width, depth, seed); NaN where absent.
    over : tuple of str
        The dims to take the statistics over (default: the realisations).

    Returns
    -------
    xarray.Dataset
        ``mean``, ``stderr`` (NaN with fewer than two values) and ``count``,
        each with the dims of ``da`` but ``over``.
    """
    import xarray as xr

    count = da.notnull().sum(over)
    mean = da.mean(over, skipna=True)
    std = da.std(over, ddof=1, skipna=True)
    stderr = (std / np.sqrt(count)).where(count > 1)
    return xr.Dataset({"mean": mean, "stderr": stderr, "count": count})


def depth_averaged(da):
    """Statistics per width with the depths pooled (every realisation weight one).

    Parameters
    ----------
    da : xarray.DataArray
        Values per realisation, dims (width, depth, seed) (or (width, aspect, seed)),
        possibly more; NaN where absent.

    Returns
    -------
    xarray.Dataset
        ``mean``, ``stderr`` and ``count`` (as :func:`ensemble`), dims (width,)
        and any other dims of ``da``.
    """
    return ensemble(da, over=(depth_dim(da), "seed"))


def depth_dependence(da):
    """Per width: the deepest minus the shallowest depth's mean, with its standard error.

    Their ratio z tests for a depth dependence: it is significant where ``abs(z) >> 1``.

    Parameters
    ----------
    da : xarray.DataArray
        Values per realisation, dims (width, depth, seed) (or (width, aspect, seed)),
        possibly more; NaN where absent.

    Returns
    -------
    xarray.Dataset
        ``difference``, its ``stderr`` and ``z``, dims (width,) and any other dims of ``da``.
    """
    import xarray as xr

    depth = depth_dim(da)
    stats = ensemble(da)
    deep, shallow = stats.isel({depth: -1}), stats.isel({depth: 0})
    diff = deep["mean"] - shallow["mean"]
    err = np.sqrt(deep["stderr"] ** 2 + shallow["stderr"] ** 2)
    return xr.Dataset({"difference": diff, "stderr": err, "z": diff / err})


def _cell(mean, stderr, count) -> str:
    if not np.isfinite(mean):
        return "-"
    return f"{mean:.3f} ± {stderr:.3f} ({int(count)})" if np.isfinite(stderr) else f"{mean:.3f}"


def estimator_table(ds, estimators=None) -> str:
    """Markdown: chi W by estimator (columns) for each shape and pooled over depths.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
    estimators : sequence of str, optional
        The estimators to tabulate (default: every one of the store's); those
        with no value in any realisation are left out.

    Returns
    -------
    str
        A Markdown table: a row per (width, depth) with the median N, and a row
        per width pooled over depths; cells are mean ± standard error (count).
    """
    names = [str(e) for e in (ds["estimator"].values if estimators is None else estimators)]
    per = {e: chi_W(ds, e) for e in names}
    names = [e for e in names if int(per[e]["count"].sum()) > 0]
    depth = depth_dim(ds)
    pooled = {e: chi_W(ds, e, pooled=True) for e in names}
    head = f"| W | {depth} | N | " + " | ".join(names) + " |"
    lines = [head, "|" + "---|" * (3 + len(names))]
    for w in ds["width"].values:
        for d in ds[depth].values:
            sel = {"width": w, depth: d}
            done = ds["n_particles"].sel(sel).where(ds["status"].sel(sel) == 1).values
            n = f"{int(np.nanmedian(done))}" if np.isfinite(done).any() else "-"
            cells = [
                _cell(*(float(per[e][k].sel(sel)) for k in ("mean", "stderr", "count")))
                for e in names
            ]
            lines.append(f"| {w:g} | {d:g} | {n} | " + " | ".join(cells) + " |")
        cells = [
            _cell(*(float(pooled[e][k].sel(width=w)) for k in ("mean", "stderr", "count")))
            for e in names
        ]
        lines.append(f"| {w:g} | all | | " + " | ".join(cells) + " |")
    return "\n".join(lines)
