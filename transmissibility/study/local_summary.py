"""Ensemble results of a study of local cuts: means over realisations, errors, laws of decay.

:func:`local_summary` reduces a store with the ``hole`` and/or ``cut_bonds`` analyses
to a small dataset (the one ``notebooks/local_cuts.ipynb`` reads and the figures draw):

- per grid shape and hole radius, on the common r grid: the ensemble mean of ln f(r) and
  its standard error; the mean of ln sigma_k(r) at each rank k of the radial spectrum;
  the mean free-mode count of the annuli cut out on their own; the counts;
- fits of both laws of decay (:func:`transfer.fit_decay_laws`, weighted by the ensemble
  standard error of the mean of the logarithm) to f(r) and to each sigma_k(r) over
  :func:`transfer.default_fit_range`, with their verdicts; and f(r) once more with a
  constant floor beneath each law (``hole_f_floor_*``), the power law's floor counted as
  the modes it would take to fill the cut system evenly (``hole_f_extended_modes``);
- per grid shape, hole radius and rim harmonic m: the power alpha of the intensity
  of the localised basis's modes whose rim harmonic is m, fitted mode by mode over the
  same range and averaged within each realisation, then over realisations (the
  hole's analogue of the strip's kappa_p against p; an elastic medium's is 2(m - 1));
- per grid shape, k and separation s: the mean ln intensity of the most localised mode
  about the cut bonds, and both laws fitted to it (decay length xi and exponent alpha).

Only annuli every realisation of a shape reaches with a positive value enter a mean
(``n_realisations`` says how many); a fit needs three such annuli in its range.
"""

from __future__ import annotations

import numpy as np

__all__ = ["LAWS", "local_summary", "merge_local_summaries"]

LAWS = ("exponential", "power")
# a rank of the radial spectrum whose ensemble mean falls below transfer's FINITE_FLOOR
# in the fit range is zero to rounding there: finite, not fitted
_FINITE_LOG = float(np.log(1e-10))
_VERDICTS = ("exponential", "power", "both", "neither", "unknown", "no fit", "finite")


def _log_mean(a: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and standard error of ln a over ``axis``, where every entry is positive."""
    ok = np.isfinite(a) & (a > 0)
    n = a.shape[axis]
    every = ok.all(axis=axis)
    la = np.log(np.where(ok, a, 1.0))  # 0 where not ok: those means are masked below
    mean = la.mean(axis=axis)
    sd = la.std(axis=axis, ddof=1) if n > 1 else np.full(mean.shape, np.nan)
    return np.where(every, mean, np.nan), np.where(every, sd / np.sqrt(n), np.nan), every


def _range(fit_range, r_rim: float, half: float) -> tuple[float, float]:
    """The fit range, or an empty one when the box leaves none past the rim."""
    try:
        return fit_range(r_rim, half)
    except ValueError:
        return (np.inf, -np.inf)


def _fit(r, log_mean, log_err, r_min, r_max, *, floor: bool = False) -> dict:
    """Both laws over [r_min, r_max] (with a floor beneath each if ``floor``), or NaN
    when fewer annuli qualify than the fit needs (three; four with a floor)."""
    from transfer import fit_decay_laws

    ok = np.isfinite(log_mean) & np.isfinite(log_err) & (log_err > 0)
    inside = ok & (r >= r_min) & (r <= r_max)
    if inside.sum() < (4 if floor else 3):
        return {**dict.fromkeys(_FIT_FIELDS + _FLOOR_FIELDS, np.nan), "verdict": "no fit"}
    laws = fit_decay_laws(
        r[inside], np.exp(log_mean[inside]), log_err=log_err[inside], floor=floor
    )
    return {
        "rate": laws.rate,
        "rate_stderr": laws.rate_stderr,
        "alpha": laws.alpha,
        "alpha_stderr": laws.alpha_stderr,
        "p_exp": laws.exponential.p_value,
        "p_pow": laws.power.p_value,
        "floor_pow": laws.power.floor,
        "floor_pow_stderr": laws.power.floor_stderr,
        "verdict": laws.verdict,
    }


def spectrum_fits(r, log_mean, log_err, r_min, r_max) -> list[dict | None]:
    """Both laws for each rank of a radial spectrum, or ``finite`` where it falls to rounding.

    Parameters
    ----------
    r : ndarray, shape (n_r,)
    log_mean, log_err : ndarray, shape (n_r, n_rank)
        Ensemble mean of ln sigma_k(r) and its standard error.
    r_min, r_max : float
        The fit range.

    Returns
    -------
    list of dict or None
        Per rank: None for a rank no realisation has; a rank whose mean falls below
        transfer's ``FINITE_FLOOR`` in the range is zero to rounding there (a finite
        mode): verdict ``"finite"`` and NaN fits; the others as :func:`_fit`.
    """
    out = []
    nan = dict.fromkeys(_FIT_FIELDS, np.nan)
    for k in range(log_mean.shape[1]):
        m = log_mean[:, k]
        if not np.isfinite(m).any():
            out.append(None)
            continue
        in_range = (r >= r_min) & (r <= r_max) & np.isfinite(m)
        if in_range.any() and m[in_range].min() < _FINITE_LOG:
            out.append({**nan, "verdict": "finite"})
            continue
        out.append(_fit(r, m, log_err[:, k], r_min, r_max))
    return out


_FIT_FIELDS = ("rate", "rate_stderr", "alpha", "alpha_stderr", "p_exp", "p_pow")
# the power law's floor (NaN stderr: a fit without one)
_FLOOR_FIELDS = ("floor_pow", "floor_pow_stderr")
_FIT_ATTRS = {
    "rate": ("exponential: rate 1/xi of ln y = c - r/xi", "1 / largest radius"),
    "rate_stderr": ("its standard error", "1 / largest radius"),
    "alpha": ("power law: alpha of ln y = c - alpha ln r", "1"),
    "alpha_stderr": ("its standard error", "1"),
    "p_exp": ("p-value of the exponential's chi2", "1"),
    "p_pow": ("p-value of the power law's chi2", "1"),
}


def _shapes(ds):
    depth = "aspect" if "aspect" in ds.dims else "depth"
    for w in ds["width"].values:
        for d in ds[depth].values:
            yield depth, w, d


def local_summary(ds):
    """The ensemble summary of a local-cuts study (module docstring).

    Parameters
    ----------
    ds : xarray.Dataset
        A study store's dataset (:func:`transmissibility.study.open_study`) with the
        ``hole`` and/or ``cut_bonds`` analyses.

    Returns
    -------
    xarray.Dataset
        Dims ``width``, the depth dim, ``r_bin`` and, as the study has them,
        ``hole_radius``, ``hole_rank``, ``count_bin``, ``bonds_k``, ``bonds_separation``.

    Raises
    ------
    ValueError
        If the store has no local analysis.
    """
    import xarray as xr

    from transfer import default_fit_range

    analyses = set(ds.attrs.get("analyses", "").split(","))
    if not analyses & {"hole", "cut_bonds"}:
        raise ValueError("the study has no local cuts (analyses hole or cut_bonds)")
    done = ds["status"] == 1
    depth = "aspect" if "aspect" in ds.dims else "depth"
    r = ds["r_bin"].values
    shape = (ds.sizes["width"], ds.sizes[depth])
    out = {}
    coords = {"width": ds["width"], depth: ds[depth], "r_bin": ds["r_bin"]}
    half = (
        0.5 * np.minimum(ds["box_width"], ds["box_depth"]).where(done).min("seed").values
    )  # (width, depth): the smallest half box of the shape's realisations
    out["n_realisations"] = (("width", depth), done.sum("seed").values.astype(np.int32))
    out["n_particles"] = (
        ("width", depth),
        ds["n_particles"].where(done).max("seed").fillna(0).values.astype(np.int64),
        {"long_name": "particles of the shape's largest realisation (0: none done)"},
    )
    out["half_box"] = (
        ("width", depth),
        half,
        {"long_name": "half the smallest box side of the shape", "units": "largest radius"},
    )
    if "hole" in analyses:
        out.update(_holes(ds, done, depth, r, half, shape, default_fit_range))
        coords.update(
            hole_radius=ds["hole_radius"],
            hole_rank=ds["hole_rank"],
            count_bin=ds["count_bin"],
            harmonic=np.arange(_HARMONIC_MAX + 1),
        )
    if "cut_bonds" in analyses:
        out.update(_bonds(ds, done, depth, r, half, shape, default_fit_range))
        coords.update(bonds_k=ds["bonds_k"], bonds_separation=ds["bonds_separation"])
    summary = xr.Dataset(
        {k: (v[0], v[1], v[2] if len(v) > 2 else {}) for k, v in out.items()}, coords=coords
    )
    summary.attrs = {
        "study": ds.attrs.get("study", ""),
        "protocol": ds.attrs.get("protocol", ""),
        "convention": ds.attrs.get("convention", ""),
        "protocol_fingerprint": ds.attrs.get("protocol_fingerprint", ""),
        "fit_range": "transfer.default_fit_range: r_rim + 3 layers of 2 to 0.8 x half box",
        **{k: v for k, v in ds.attrs.items() if k.startswith("version_")},
    }
    return summary


def merge_local_summaries(summaries):
    """Several studies' summaries as one, along ``width`` (their packings' sizes).

    Studies of different N share the figures this way: the outer join pads what one
    study lacks (a hole radius, a separation) with NaN, a verdict with ``""``, and
    every figure leaves such an entry out.

    Parameters
    ----------
    summaries : sequence of xarray.Dataset
        From :func:`local_summary`, of distinct widths.

    Returns
    -------
    xarray.Dataset
        The summaries along ``width``; attrs of the first, and ``studies`` naming all.
    """
    import xarray as xr

    summaries = list(summaries)
    if not summaries:
        raise ValueError("merge_local_summaries needs at least one summary")
    widths = np.concatenate([s["width"].values for s in summaries])
    if len(np.unique(widths)) < len(widths):
        raise ValueError(
            f"the summaries share a width (widths {widths.tolist()}): merge distinct studies"
        )
    merged = xr.concat(summaries, dim="width", join="outer", combine_attrs="override")
    for name in merged.data_vars:
        if merged[name].dtype.kind == "O":
            # netCDF's strings take only strings
            merged[name] = merged[name].fillna("")
    merged.attrs["studies"] = ",".join(s.attrs.get("study", "") for s in summaries)
    return merged


def _extended_modes(sub, ir: int, R: float, fit: dict) -> tuple[float, float]:
    """The power law's floor under f(r) counted in modes, and its error.

    f sums to 1 over the cut system (its area per unit of f), so a mode spread evenly
    over it adds ``1 / (n area)`` to every annulus: the floor is ``n_ext / (n area)``.
    """
    n = float(sub["hole_n_free_modes"].isel(hole_radius=ir).mean("seed"))
    area = float((sub["box_width"] * sub["box_depth"]).mean("seed")) - np.pi * R**2
    scale = n * area
    return fit["floor_pow"] * scale, fit["floor_pow_stderr"] * scale


def _done_shapes(ds, done, depth: str, shape: tuple[int, int]):
    """``(i_width, i_depth, sub)`` for every grid shape with a realisation done, ``sub``
    the store's dataset at that shape restricted to the done realisations."""
    for iw in range(shape[0]):
        for idp in range(shape[1]):
            seeds = np.flatnonzero(done.isel(width=iw, **{depth: idp}).values)
            if len(seeds):
                yield iw, idp, ds.isel(width=iw, **{depth: idp}).isel(seed=seeds)


def _holes(ds, done, depth, r, half, shape, fit_range) -> dict:
    radii = ds["hole_radius"].values
    n_rank = ds.sizes["hole_rank"]
    dims = ("width", depth, "hole_radius")
    log_f = np.full((*shape, len(radii), len(r)), np.nan)
    log_f_err = np.full_like(log_f, np.nan)
    log_s = np.full((*shape, len(radii), len(r), n_rank), np.nan)
    log_s_err = np.full_like(log_s, np.nan)
    fits_f = {k: np.full((*shape, len(radii)), np.nan) for k in _FIT_FIELDS}
    verdict_f = np.full((*shape, len(radii)), "", dtype=object)
    floor_f = {k: np.full((*shape, len(radii)), np.nan) for k in _FIT_FIELDS}
    floor_verdict = np.full((*shape, len(radii)), "", dtype=object)
    extended = np.full((*shape, len(radii), 2), np.nan)  # the floor in modes, its error
    fits_s = {k: np.full((*shape, len(radii), n_rank), np.nan) for k in _FIT_FIELDS}
    verdict_s = np.full((*shape, len(radii), n_rank), "", dtype=object)
    counts = {
        name: np.full((*shape, len(radii)), np.nan)
        for name in ("n_free_modes", "n_removed", "n_pruned", "n_local_modes", "n_rim")
    }
    count_free = np.full((*shape, len(radii), ds.sizes["count_bin"]), np.nan)
    count_r = np.full_like(count_free, np.nan)
    for iw, idp, sub in _done_shapes(ds, done, depth, shape):
        for ir, R in enumerate(radii):
            f = sub["hole_f"].isel(hole_radius=ir).transpose("seed", "r_bin").values
            m, e, _ = _log_mean(f, 0)
            log_f[iw, idp, ir], log_f_err[iw, idp, ir] = m, e
            lo, hi = _range(fit_range, float(R), float(half[iw, idp]))
            fit = _fit(r, m, e, lo, hi)
            for k in _FIT_FIELDS:
                fits_f[k][iw, idp, ir] = fit[k]
            verdict_f[iw, idp, ir] = fit["verdict"]
            fit = _fit(r, m, e, lo, hi, floor=True)
            for k in _FIT_FIELDS:
                floor_f[k][iw, idp, ir] = fit[k]
            floor_verdict[iw, idp, ir] = fit["verdict"]
            extended[iw, idp, ir] = _extended_modes(sub, ir, float(R), fit)
            s = sub["hole_sigma"].isel(hole_radius=ir).transpose("seed", "r_bin", "hole_rank")
            ms, es, _ = _log_mean(s.values, 0)
            log_s[iw, idp, ir], log_s_err[iw, idp, ir] = ms, es
            for k_rank, fk in enumerate(spectrum_fits(r, ms, es, lo, hi)):
                if fk is None:
                    continue
                for k in _FIT_FIELDS:
                    fits_s[k][iw, idp, ir, k_rank] = fk[k]
                verdict_s[iw, idp, ir, k_rank] = fk["verdict"]
            for name in counts:
                counts[name][iw, idp, ir] = float(
                    sub[f"hole_{name}"].isel(hole_radius=ir).mean("seed")
                )
            cf = sub["hole_count_free"].isel(hole_radius=ir).astype(float)
            count_free[iw, idp, ir] = cf.where(cf >= 0).mean("seed").values
            count_r[iw, idp, ir] = sub["hole_count_r"].isel(hole_radius=ir).mean("seed").values
    out = {
        "hole_log_f": ((*dims, "r_bin"), log_f, {"long_name": "ensemble mean of ln f(r)"}),
        "hole_log_f_err": ((*dims, "r_bin"), log_f_err, {"long_name": "its standard error"}),
        "hole_log_sigma": (
            (*dims, "r_bin", "hole_rank"),
            log_s,
            {"long_name": "ensemble mean of ln sigma_k(r), the radial spectrum at rank k"},
        ),
        "hole_log_sigma_err": ((*dims, "r_bin", "hole_rank"), log_s_err),
        "hole_f_verdict": (dims, verdict_f.astype(str), {"long_name": "law of f(r)"}),
        "hole_sigma_verdict": (
            (*dims, "hole_rank"),
            verdict_s.astype(str),
            {"long_name": "law of sigma_k(r)"},
        ),
        "hole_f_floor_verdict": (
            dims,
            floor_verdict.astype(str),
            {"long_name": "law of f(r), each law with a constant floor beneath it"},
        ),
        "hole_f_extended_modes": (
            dims,
            extended[..., 0],
            {
                "long_name": "the power law's floor in f(r) as modes spread evenly over the "
                "cut system: floor x free modes x area (area: the box less the hole)",
                "units": "1",
            },
        ),
        "hole_f_extended_modes_stderr": (dims, extended[..., 1], {"long_name": "its error"}),
        "hole_count_free": ((*dims, "count_bin"), count_free),
        "hole_count_r": ((*dims, "count_bin"), count_r),
    }
    for k in _FIT_FIELDS:
        ln, units = _FIT_ATTRS[k]
        out[f"hole_f_{k}"] = (dims, fits_f[k], {"long_name": f"f(r): {ln}", "units": units})
        out[f"hole_f_floor_{k}"] = (
            dims,
            floor_f[k],
            {"long_name": f"f(r), each law with a floor: {ln}", "units": units},
        )
        out[f"hole_sigma_{k}"] = (
            (*dims, "hole_rank"),
            fits_s[k],
            {"long_name": f"sigma_k(r): {ln}", "units": units},
        )
    for name, v in counts.items():
        out[f"hole_{name}"] = (dims, v, {"long_name": f"ensemble mean of hole_{name}"})
    out.update(_harmonic_decay(ds, done, depth, r, half, shape, fit_range))
    return out


# a mode whose intensity falls this low in the fit range is zero there to rounding (the
# square of transfer's FINITE_FLOOR on amplitudes): finite, not fitted
_FINITE_INTENSITY = 1e-20
# the summary's harmonics stop here (the rim of R = 16 resolves about 50, but beyond
# m ~ 20 a harmonic dominates fewer than one mode in five realisations)
_HARMONIC_MAX = 24


def _mode_powers(intensity, r, lo, hi) -> np.ndarray:
    """The power alpha of ``I ~ r^-alpha`` of each mode, NaN where it is finite or
    unreached; ``intensity`` of shape (r_bin, mode)."""
    inside = (r >= lo) & (r <= hi)
    alpha = np.full(intensity.shape[1], np.nan)
    if inside.sum() < 3:
        return alpha
    y = intensity[inside]
    ok = np.all(np.isfinite(y), axis=0) & np.all(y > _FINITE_INTENSITY, axis=0)
    if ok.any():
        slope = np.polyfit(np.log(r[inside]), np.log(y[:, ok]), 1)[0]
        alpha[ok] = -slope
    return alpha


def _mean_stderr(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean, standard error and count over axis 0 of the finite entries of ``a``
    (NaN where fewer than one, resp. two, are finite)."""
    ok = np.isfinite(a)
    n = ok.sum(axis=0)
    mean = np.where(ok, a, 0.0).sum(axis=0) / np.maximum(n, 1)
    var = np.where(ok, (a - mean) ** 2, 0.0).sum(axis=0) / np.maximum(n - 1, 1)
    mean = np.where(n > 0, mean, np.nan)
    return mean, np.where(n > 1, np.sqrt(var / np.maximum(n, 1)), np.nan), n


def _harmonic_decay(ds, done, depth, r, half, shape, fit_range) -> dict:
    radii = ds["hole_radius"].values
    harmonics = np.arange(_HARMONIC_MAX + 1)
    dims = ("width", depth, "hole_radius", "harmonic")
    size = (*shape, len(radii), len(harmonics))
    alpha, err = np.full(size, np.nan), np.full(size, np.nan)
    modes, reals = np.zeros(size), np.zeros(size, dtype=np.int32)
    for iw, idp, sub in _done_shapes(ds, done, depth, shape):
        n_done = sub.sizes["seed"]
        for ir, R in enumerate(radii):
            lo, hi = _range(fit_range, float(R), float(half[iw, idp]))
            at = sub.isel(hole_radius=ir)
            intensity = at["hole_intensity"].transpose("seed", "r_bin", "hole_rank").values
            m_of = at["hole_harmonic"].transpose("seed", "hole_rank").values
            per = np.full((n_done, len(harmonics)), np.nan)  # realisation means
            for i in range(n_done):
                a = _mode_powers(intensity[i], r, lo, hi)
                for m in harmonics:
                    mine = m_of[i] == m
                    modes[iw, idp, ir, m] += mine.sum() / n_done
                    if np.isfinite(a[mine]).any():
                        per[i, m] = np.nanmean(a[mine])
            alpha[iw, idp, ir], err[iw, idp, ir], reals[iw, idp, ir] = _mean_stderr(per)
    return {
        "hole_harmonic_alpha": (
            dims,
            alpha,
            {
                "long_name": "power alpha of I ~ r^-alpha of the modes of rim harmonic m",
                "units": "1",
            },
        ),
        "hole_harmonic_alpha_stderr": (
            dims,
            err,
            {"long_name": "its standard error", "units": "1"},
        ),
        "hole_harmonic_modes": (
            dims,
            modes,
            {"long_name": "localised-basis modes of rim harmonic m per realisation"},
        ),
        "hole_harmonic_realisations": (
            dims,
            reals,
            {"long_name": "realisations with a fitted mode of rim harmonic m"},
        ),
    }


def _bonds(ds, done, depth, r, half, shape, fit_range) -> dict:
    ks, ss = ds["bonds_k"].values, ds["bonds_separation"].values
    dims = ("width", depth, "bonds_k", "bonds_separation")
    base = (*shape, len(ks), len(ss))
    log_i = np.full((*base, len(r)), np.nan)
    log_i_err = np.full_like(log_i, np.nan)
    fits = {k: np.full(base, np.nan) for k in _FIT_FIELDS}
    verdict = np.full(base, "", dtype=object)
    spacing = np.full(base, np.nan)
    n_free = np.full(base, np.nan)
    refused = np.zeros(base)
    for iw, idp, sub in _done_shapes(ds, done, depth, shape):
        for ik in range(len(ks)):
            for js, s in enumerate(ss):
                at = dict(bonds_k=ik, bonds_separation=js)
                a = sub["bonds_intensity"].isel(**at).transpose("seed", "r_bin").values
                m, e, _ = _log_mean(a, 0)
                log_i[iw, idp, ik, js], log_i_err[iw, idp, ik, js] = m, e
                # from two layers past the farthest cut point, short of the far field
                lo, hi = _range(fit_range, 0.5 * (ks[ik] - 1) * float(s), float(half[iw, idp]))
                fit = _fit(r, m, e, lo, hi)
                for k in _FIT_FIELDS:
                    fits[k][iw, idp, ik, js] = fit[k]
                verdict[iw, idp, ik, js] = fit["verdict"]
                spacing[iw, idp, ik, js] = float(sub["bonds_spacing"].isel(**at).mean())
                n_free[iw, idp, ik, js] = float(sub["bonds_n_free_modes"].isel(**at).mean())
                refused[iw, idp, ik, js] = float((sub["bonds_refused"].isel(**at) == 1).sum())
    out = {
        "bonds_log_intensity": (
            (*dims, "r_bin"),
            log_i,
            {"long_name": "ensemble mean of ln intensity of the most localised mode"},
        ),
        "bonds_log_intensity_err": ((*dims, "r_bin"), log_i_err),
        "bonds_verdict": (dims, verdict.astype(str), {"long_name": "law of its decay"}),
        "bonds_spacing": (dims, spacing, {"long_name": "mean distance between cut bonds"}),
        "bonds_n_free_modes": (dims, n_free, {"long_name": "mean free modes"}),
        "bonds_refused": (dims, refused, {"long_name": "realisations whose cut was refused"}),
    }
    for k in _FIT_FIELDS:
        ln, units = _FIT_ATTRS[k]
        out[f"bonds_{k}"] = (dims, fits[k], {"long_name": ln, "units": units})
    return out
