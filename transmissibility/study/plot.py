"""Figures of a study: the paper's figures 6 and 7, figure 8's inset measured, the mode counts.

Each function takes the study Dataset (:func:`open_study`) and ``ax=None``, and
returns the Axes it drew on; :func:`save_study_figures` writes them all.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .aggregate import chi_W, depth_averaged, depth_dim, done, ensemble, estimator_table

__all__ = [
    "fit_midline_a",
    "plot_chi_against_inverse_width",
    "plot_chi_estimators",
    "plot_decay_rates_by_shape",
    "plot_midline_projection",
    "plot_mode_counts",
    "save_study_figures",
]


def _axes(ax, figsize=(6.0, 4.5)):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=figsize)
    return ax


def plot_decay_rates_by_shape(ds, *, ax=None, min_count: int = 3):
    """Figure 6: kappa_p W against p for every shape, ensemble mean and standard error.

    Colour marks the width and the marker fill the depth (open: the smallest),
    as in the paper; the line is the elastic medium's pi p / 2. Labels p are
    shown where at least ``min_count`` realisations have an exponential mode.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    min_count : int
        Fewest realisations with an exponential mode p for the point to be drawn.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    ax = _axes(ax)
    depth = depth_dim(ds)
    colors = ["tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown"]
    markers = ["s", "D", "o", "^", "v", "<"]
    kW = done(ds, ds["kappa"] * ds["box_width"]).where(ds["mode_kind"] == 0)
    stats = ensemble(kW)
    p = ds["p"].values
    shown = []
    for iw, w in enumerate(ds["width"].values):
        for idp, d in enumerate(ds[depth].values):
            st = stats.isel(width=iw, **{depth: idp})
            ok = st["count"].values >= min_count
            if not ok.any():
                continue
            face = "none" if idp == 0 and ds.sizes[depth] > 1 else colors[iw % len(colors)]
            ax.errorbar(
                p[ok],
                st["mean"].values[ok],
                yerr=np.nan_to_num(st["stderr"].values[ok]),
                fmt=markers[iw % len(markers)],
                ms=4,
                color=colors[iw % len(colors)],
                mfc=face,
                label=f"W = {w:g}, {depth} {d:g}",
            )
            shown.extend(p[ok].tolist())
    if shown:
        pp = np.array([min(shown), max(shown)])
        ax.plot(pp, np.pi * pp / 2, "k--", lw=1, label="elastic, pi p / 2")
    ax.set_xlabel("p")
    ax.set_ylabel("kappa W")
    ax.set_title(f"decay rates of the pessimistic basis ({ds.attrs.get('study', '')})", fontsize=9)
    ax.legend(fontsize=7)
    return ax


def plot_chi_against_inverse_width(ds, *, estimator: str = "fit", ax=None):
    """Figure 7: chi against 1/W, per depth and averaged over depths, with 0.6/W and pi/(2W).

    Mean and standard error over realisations; 1/W from the realisations' own widths.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
    estimator : str
        The chi estimator (:data:`~transmissibility.study.ESTIMATORS`); default the
        paper's basis fit.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    ax = _axes(ax)
    depth = depth_dim(ds)
    chi = done(ds, ds["chi"].sel(estimator=estimator))
    inv_w = ensemble(done(ds, 1.0 / ds["box_width"]))["mean"]
    per = ensemble(chi)
    pooled = depth_averaged(chi)
    pooled_x = depth_averaged(done(ds, 1.0 / ds["box_width"]))["mean"]
    for idp, d in enumerate(ds[depth].values):
        ax.errorbar(
            inv_w.isel({depth: idp}).values,
            per["mean"].isel({depth: idp}).values,
            yerr=np.nan_to_num(per["stderr"].isel({depth: idp}).values),
            fmt="o",
            ms=4,
            mfc="none",
            alpha=0.7,
            label=f"{depth} {d:g}",
        )
    ax.errorbar(
        pooled_x.values,
        pooled["mean"].values,
        yerr=np.nan_to_num(pooled["stderr"].values),
        fmt="ks",
        ms=5,
        label="averaged over depths",
    )
    x = np.linspace(0, 1.1 * float(np.nanmax(pooled_x.values)), 50)
    ax.plot(x, 0.6 * x, "r-", lw=1, label="0.6 / W (the paper)")
    ax.plot(x, np.pi * x / 2, "k--", lw=1, label="pi / (2W), elastic")
    ax.set_xlim(0, None)
    ax.set_ylim(0, None)
    ax.set_xlabel("1 / W")
    ax.set_ylabel("chi")
    ax.set_title(f"decay-rate slope ({estimator})", fontsize=9)
    ax.legend(fontsize=7)
    return ax


def _midline_model(m, aspect, a):
    from theory import projection_midline

    # depth D = aspect W: the square formula with W -> D and a -> a D / W
    return np.array(
        [projection_midline(m=int(mi), a=a * r) / r for mi, r in zip(m, aspect, strict=True)]
    )


def fit_midline_a(ds):
    """a of the projection theory fitted to every realisation's f(0) W.

    The model is the theory's mid-line value for the realisation's own mode
    count m and aspect D / W (decay rates p a / W); least squares in a, with the
    standard error from the residuals and the Jacobian.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
        It needs the projection analysis (``f_mid_W``).

    Returns
    -------
    (float, float, int)
        a, its standard error, the number of realisations (NaN for a and its
        error with fewer than two realisations).
    """
    from scipy.optimize import minimize_scalar

    ok = (ds["status"] == 1) & np.isfinite(ds["f_mid_W"]) & (ds["n_free_modes"] > 0)
    y = ds["f_mid_W"].values[ok.values]
    m = ds["n_free_modes"].values[ok.values]
    r = (ds["box_depth"] / ds["box_width"]).values[ok.values]
    if len(y) < 2:
        return float("nan"), float("nan"), len(y)

    def sse(a):
        return float(np.sum((_midline_model(m, r, a) - y) ** 2))

    # the theory is evaluated for a D / W <= 10 (theory.projection_function)
    upper = 10.0 / r.max()
    a = float(minimize_scalar(sse, bounds=(0.02, upper), method="bounded").x)
    # a central difference, kept inside the theory's range when a sits at its bound
    hi, lo = min(a * (1 + 1e-5), upper), a * (1 - 1e-5)
    J = (_midline_model(m, r, hi) - _midline_model(m, r, lo)) / (hi - lo)
    s2 = sse(a) / (len(y) - 1)
    return a, float(np.sqrt(s2 / np.sum(J**2))), len(y)


def plot_midline_projection(ds, *, ax=None):
    """Figure 8's inset, measured: f(0) W against N per shape, with the theory.

    The theory with the fitted a at each shape's measured mode count, the
    paper's curve (a = 0.6, N = m^2), and N^-1/2 and N^-0.4 through the data.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
        It needs the projection analysis.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    from theory import projection_midline

    ax = _axes(ax)
    depth = depth_dim(ds)
    f0 = ensemble(done(ds, ds["f_mid_W"]))
    N = ensemble(done(ds, ds["n_particles"].astype(float)))["mean"]
    m = ensemble(done(ds, ds["n_free_modes"].astype(float)))["mean"]
    r = ensemble(done(ds, ds["box_depth"] / ds["box_width"]))["mean"]
    a, a_err, _ = fit_midline_a(ds)
    for idp, d in enumerate(ds[depth].values):
        sel = {depth: idp}
        ax.errorbar(
            N.isel(sel).values,
            f0["mean"].isel(sel).values,
            yerr=np.nan_to_num(f0["stderr"].isel(sel).values),
            fmt="o",
            ms=4,
            label=f"measured, {depth} {d:g}",
        )
    ok = np.isfinite(N.values) & np.isfinite(m.values)
    if np.isfinite(a) and ok.any():
        theo = _midline_model(np.round(m.values[ok]), r.values[ok], a)
        ax.plot(N.values[ok], theo, "kx", ms=6, label=f"theory, fitted a = {a:.2f} ± {a_err:.2f}")
    if ok.any():
        n_lo, n_hi = float(np.nanmin(N.values)), float(np.nanmax(N.values))
        Ns = np.geomspace(0.7 * n_lo, 1.4 * n_hi, 60)
        paper = [projection_midline(m=max(1, round(math.sqrt(x))), a=0.6) for x in Ns]
        ax.plot(Ns, paper, "k-", lw=0.8, label="theory, a = 0.6, N = m^2 (the paper)")
        n0 = math.exp(np.nanmean(np.log(N.values[ok])))
        y0 = math.exp(np.nanmean(np.log(f0["mean"].values[ok])))
        ax.plot(Ns, y0 * (Ns / n0) ** -0.5, "k--", lw=0.8, label="N^-1/2")
        ax.plot(Ns, y0 * (Ns / n0) ** -0.4, "k:", lw=0.8, label="N^-0.4 (Sussman et al.)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("N")
    ax.set_ylabel("f(0) W")
    ax.set_title("mid-line projection", fontsize=9)
    ax.legend(fontsize=6)
    return ax


def plot_mode_counts(ds, *, ax=None, method: str = "strips"):
    """Free, finite, transmitting and vanishing modes against depth (mean per width).

    ``method`` picks the spectrum ("strips" or "direct"); the basis's
    exponential count is shown where the basis was computed.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    method : {"strips", "direct"}
        The spectrum whose counts are drawn (the store's ``spectrum`` coordinate).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    ax = _axes(ax)
    x = ensemble(done(ds, ds["box_depth"] / ds["box_width"]))["mean"]
    series = {
        "free": ds["n_free_modes"],
        "transmitting": ds["n_transmitting"].sel(spectrum=method, quotient="translations"),
        "finite": ds["n_finite"].sel(spectrum=method, quotient="translations"),
        "vanishing on a face": (
            ds["n_vanishing_left"] + ds["n_vanishing_right"] - ds["n_sliding"]
        ).sel(spectrum=method),
        "exponential (basis)": ds["n_exponential_basis"],
    }
    styles = {"free": "k-o", "transmitting": "-s", "finite": "-^", "vanishing on a face": ":v"}
    for iw, w in enumerate(ds["width"].values):
        for name, da in series.items():
            vals = done(ds, da.where(da >= 0).astype(float))
            st = ensemble(vals).isel(width=iw)
            if not np.isfinite(st["mean"].values).any():
                continue
            ax.errorbar(
                x.isel(width=iw).values,
                st["mean"].values,
                yerr=np.nan_to_num(st["stderr"].values),
                fmt=styles.get(name, "--x"),
                ms=4,
                label=f"{name}, W = {w:g}",
            )
    ax.set_xlabel("D / W")
    ax.set_ylabel("modes (mean over realisations)")
    ax.set_title(f"mode counts ({method} spectrum)", fontsize=9)
    ax.legend(fontsize=6)
    return ax


def plot_chi_estimators(ds, *, ax=None):
    """chi W by estimator, per shape and averaged over depths, mean and standard error.

    Parameters
    ----------
    ds : xarray.Dataset
        A study, as :func:`~transmissibility.study.open_study` returns it.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    ax = _axes(ax, figsize=(7.0, 4.5))
    depth = depth_dim(ds)
    names = [e for e in ds["estimator"].values if np.isfinite(chi_W(ds, e).values).any()]
    groups = [(w, d) for w in ds["width"].values for d in ds[depth].values]
    width = 0.8 / max(len(names), 1)
    for k, e in enumerate(names):
        st = ensemble(chi_W(ds, e))
        y = [float(st["mean"].sel(width=w, **{depth: d})) for w, d in groups]
        err = [float(st["stderr"].sel(width=w, **{depth: d})) for w, d in groups]
        ax.errorbar(
            np.arange(len(groups)) + (k - (len(names) - 1) / 2) * width,
            y,
            yerr=np.nan_to_num(err),
            fmt="o",
            ms=4,
            label=e,
        )
    ax.axhline(0.6, color="r", lw=0.8, label="0.6 (the paper)")
    ax.axhline(np.pi / 2, color="k", ls="--", lw=0.8, label="pi / 2 (elastic)")
    ax.set_xticks(np.arange(len(groups)))
    ax.set_xticklabels([f"W {w:g}\n{depth} {d:g}" for w, d in groups], fontsize=7)
    ax.set_ylabel("chi W")
    ax.set_title("chi W by estimator", fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    return ax


def save_study_figures(store, out_dir) -> list[Path]:
    """Every figure the study's analyses allow, and ``chi_table.md``, into ``out_dir``.

    Parameters
    ----------
    store : str or path-like
        The study's store, as :func:`~transmissibility.study.open_study` takes it.
    out_dir : str or path-like
        Directory of the figures (PNG) and the table.

    Returns
    -------
    list of Path
        The files written.
    """
    from packings import write_text

    from ..figures import save_figure
    from .store import open_study

    ds = open_study(store)
    out = Path(out_dir)
    analyses = set(ds.attrs.get("analyses", "").split(","))
    paths = []
    if "basis" in analyses:
        paths.append(save_figure(plot_decay_rates_by_shape(ds), out / "fig6_decay_rates.png"))
        paths.append(save_figure(plot_chi_against_inverse_width(ds), out / "fig7_chi_width.png"))
    if "projection" in analyses:
        paths.append(save_figure(plot_midline_projection(ds), out / "fig8_midline.png"))
    if analyses & {"strips", "direct_spectrum"}:
        method = "strips" if "strips" in analyses else "direct"
        paths.append(save_figure(plot_mode_counts(ds, method=method), out / "mode_counts.png"))
    if analyses & {"basis", "strips", "direct_spectrum"}:
        paths.append(save_figure(plot_chi_estimators(ds), out / "chi_estimators.png"))
        paths.append(write_text(out / "chi_table.md", estimator_table(ds)))
    return paths
