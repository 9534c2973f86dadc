"""Figures of a study of local cuts: the ensemble's f(r), radial spectrum, counts and cut bonds.

Each function takes the summary dataset of :func:`~transmissibility.study.local_summary.
local_summary` and ``ax=None`` (``axes=None`` for two panels), and returns the Axes it
drew on; :func:`save_local_study_figures` writes those the study's analyses allow::

    plot_hole_projection  -- hole_projection.png: ensemble f(r), the fitted laws, elastic f(r)
    plot_hole_spectrum    -- hole_spectrum.png: sigma_k(r) of every rank, elastic spectrum
    plot_hole_counts      -- hole_counts.png: annuli cut out on their own against the whole
    plot_hole_harmonics   -- hole_harmonics.png: decay of the localised modes against m
    plot_bonds_decay      -- bonds_decay.png: the cut bonds' mode against r, its decay length

The ensemble values are means of logarithms (``exp`` of the mean of ``ln f`` is the
geometric mean), drawn with the error bars ``exp(m -+ err)`` of the standard error of
that mean. A fitted law is drawn over the annuli it was fitted to, which marks the fit
range (:func:`transfer.default_fit_range`); its slope is the summary's, its intercept
the weighted least-squares one for that slope (the fit's own). The elastic medium beside
the holes is that of a single packing (:func:`transmissibility.runs.elastic_hole_reference`):
:mod:`theory.hole`'s annulus clamped at half the box, ``nu = 0.9`` in plane stress, rim
harmonics ``0..m_max`` with ``2 + 4 m_max`` at least the ensemble's mean free-mode count.
Every figure is in the house style (:mod:`packings._support.style`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from packings._support.style import (
    COLORS,
    LEGEND_WIDTH,
    MARKERS,
    PANEL_SIZE,
    length_label,
    place_legend,
    readable_log_ticks,
    styled,
    subplots,
)

from ..runs import ELASTIC_NU

__all__ = [
    "LOCAL_STUDY_FIGURES",
    "plot_bonds_decay",
    "plot_hole_counts",
    "plot_hole_harmonics",
    "plot_hole_projection",
    "plot_hole_spectrum",
    "save_local_study_figures",
]

# the files save_local_study_figures writes, by the analysis that allows them
LOCAL_STUDY_FIGURES = {
    "hole": ("hole_projection.png", "hole_spectrum.png", "hole_counts.png", "hole_harmonics.png"),
    "cut_bonds": ("bonds_decay.png",),
}

_ELASTIC_PLANE = "stress"  # a packing's own Poisson ratio is the plane-stress one
_ELASTIC = rf"elastic medium ($\nu = {ELASTIC_NU:g}$, plane stress)"
_R_LABEL = length_label("$r$")
_PER_AREA = "per unit area (largest radii$^{-2}$)"
# a fit needs this many annuli in its range (local_summary's rule)
_MIN_FIT_POINTS = 3
# the elastic references are drawn on this many radii from the rim to half the box
_ELASTIC_POINTS = 80
# a log axis fitted to the measured values leaves this fraction of their decades free at
# either end (at least _MIN_MARGIN_DECADES), so that a clamped elastic field falling to
# zero at half the box does not set it
_MARGIN_FRACTION = 0.08
_MIN_MARGIN_DECADES = 0.1
# the spectrum's ranks run along this colour map, short of its pale yellow end
_RANK_CMAP = "viridis"
_RANK_CMAP_END = 0.85
# the counts' axes leave this much headroom above the largest count, for the legend
_HEADROOM = 1.3
# the decay-length panel reaches this far beyond the largest value it shows
_XI_HEADROOM = 1.25
# a lower bound's arrow is this fraction of the panel's top long
_ARROW = 0.12
_LAW_STYLE = {"power": "-", "exponential": "--"}
# the references of each grid shape (elastic medium, half the box) in their own line style
_SHAPE_STYLE = ("-", ":", "-.")
_LAW_NAME = {"power": "power law", "exponential": "exponential"}
# the verdicts that accept each law (transfer.fit_decay_laws)
_ACCEPTS = {"power": ("power", "both"), "exponential": ("exponential", "both")}


def _depth(summary) -> str:
    return "aspect" if "aspect" in summary.dims else "depth"


def _require(summary, what: str, analysis: str, needed: str):
    """The summary, or a one-line ValueError when it lacks the analysis a figure draws."""
    if not hasattr(summary, "data_vars"):
        raise TypeError(
            f"{what} draws a local-cuts summary (local_summary), got {type(summary).__name__}"
        )
    if needed not in summary:
        raise ValueError(f"{what}: the summary has no {analysis} (analysis {analysis!r})")
    return summary


def _shapes(summary) -> list[tuple[int, int, str]]:
    """``(i_width, i_depth, label)`` of every shape with at least one realisation.

    A shape is named by its particle count N where the summary has it (a local cut's
    far field is the whole box), with its depth only where the summary has several.
    """
    depth = _depth(summary)
    sym = "D" if depth == "depth" else "D/W"
    n = summary["n_realisations"].values
    several = summary.sizes[depth] > 1

    def label(iw: int, idp: int) -> str:
        d = f"${sym} = {summary[depth].values[idp]:g}$"
        if "n_particles" not in summary:
            return rf"$W = {summary['width'].values[iw]:g}$, {d}"
        name = f"$N = {int(summary['n_particles'].values[iw, idp])}$"
        return f"{name}, {d}" if several else name

    return [
        (iw, idp, label(iw, idp))
        for iw in range(summary.sizes["width"])
        for idp in range(summary.sizes[depth])
        if n[iw, idp] > 0
    ]


def _at(summary, name: str, iw: int, idp: int):
    return summary[name].isel(width=iw, **{_depth(summary): idp})


def _half_box(summary, iw: int, idp: int) -> float:
    """Half the smallest box side of a shape's realisations.

    The summary's ``half_box``; in a summary without it, the outer edge of the shape's
    farthest annulus with a value, which a realisation fills only up to half its box
    (low by less than one annulus).
    """
    if "half_box" in summary:
        return float(_at(summary, "half_box", iw, idp))
    width = float(summary["r_bin"].attrs.get("annulus_width", np.diff(summary["r_bin"])[0]))
    r = summary["r_bin"].values
    reached = np.zeros(len(r), dtype=bool)
    for name in ("hole_log_f", "bonds_log_intensity"):
        if name in summary:
            v = _at(summary, name, iw, idp)
            reached |= np.isfinite(v).any([d for d in v.dims if d != "r_bin"]).values
    if not reached.any():
        return float("nan")
    return float(r[reached].max() + 0.5 * width)


def _fit_range(r_rim: float, half: float) -> tuple[float, float] | None:
    """The summary's fit range (:func:`transfer.default_fit_range`), None when empty."""
    from transfer import default_fit_range

    if not np.isfinite(half):
        return None
    try:
        return default_fit_range(r_rim, half)
    except ValueError:
        return None


def _exp_band(r, m, err) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The annuli with a mean, ``exp(m)`` there and its error bars ``exp(m) - exp(m - err)``,
    ``exp(m + err) - exp(m)`` (none where the error is unknown)."""
    ok = np.isfinite(m)
    y, e = np.exp(m[ok]), np.nan_to_num(err[ok])
    return r[ok], y, np.vstack([y - np.exp(m[ok] - e), np.exp(m[ok] + e) - y])


def _log_ylim(ax, values) -> None:
    """Fit a log y axis to the positive finite ``values``, with a margin."""
    v = np.ravel(np.asarray(values, dtype=float))
    v = v[np.isfinite(v) & (v > 0)]
    if not len(v):
        return
    lo, hi = np.log10(v.min()), np.log10(v.max())
    pad = max(_MARGIN_FRACTION * (hi - lo), _MIN_MARGIN_DECADES)
    ax.set_ylim(10.0 ** (lo - pad), 10.0 ** (hi + pad))


def _pm(value: float, err: float) -> str:
    """``1.05 \\pm 0.06``: the error to one significant digit (two when it starts with
    a 1), the value to the same decimal."""
    if not (np.isfinite(err) and err > 0):
        return f"{value:.3g}"
    lead = math.floor(math.log10(err))
    digits = max(0, (1 if f"{err:e}"[0] == "1" else 0) - lead)
    return f"{value:.{digits}f} \\pm {err:.{digits}f}"


def _fitted_lines(r, m, err, span, fit: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The laws a fit's verdict draws, as ``(r, y)`` over the annuli fitted.

    The slope is the summary's; the intercept is the weighted mean of ``ln y`` plus
    the slope's term, with weights ``1/err^2``: the least-squares intercept for that
    slope (:func:`transfer.fit_decay_laws` weighs by the same errors).
    """
    verdict = fit["verdict"]
    if verdict in ("no fit", "") or span is None:
        return {}
    lo, hi = span
    inside = np.isfinite(m) & np.isfinite(err) & (err > 0) & (r >= lo) & (r <= hi)
    if inside.sum() < _MIN_FIT_POINTS:
        return {}
    ri, w = r[inside], 1.0 / err[inside] ** 2
    laws = [law for law in ("power", "exponential") if verdict in _ACCEPTS[law]]
    # "neither" or "unknown": both, for the eye to judge
    out = {}
    for law in laws or ["power", "exponential"]:
        slope = fit["alpha"] if law == "power" else fit["rate"]
        if not np.isfinite(slope):
            continue
        u_i = np.log(ri) if law == "power" else ri
        c = float(np.sum(w * (m[inside] + slope * u_i)) / np.sum(w))
        rr = np.geomspace(ri[0], ri[-1], 40)
        u = np.log(rr) if law == "power" else rr
        out[law] = (rr, np.exp(c - slope * u))
    return out


def _floor_lines(r, m, err, span, fit: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The laws with a floor that a fit's verdict draws, as ``(r, y)`` over the annuli
    fitted: refitted here to the same means, range and weights as the summary's
    (:func:`transfer.fit_decay_laws` with ``floor=True``: deterministic, so the same fit)."""
    from transfer import fit_decay_laws

    if fit["verdict"] in ("no fit", "") or span is None:
        return {}
    lo, hi = span
    inside = np.isfinite(m) & np.isfinite(err) & (err > 0) & (r >= lo) & (r <= hi)
    if inside.sum() < _MIN_FIT_POINTS + 1:  # the floor is a third parameter
        return {}
    laws = fit_decay_laws(r[inside], np.exp(m[inside]), log_err=err[inside], floor=True)
    accepted = [law for law in ("power", "exponential") if laws.verdict in _ACCEPTS[law]]
    rr = np.geomspace(r[inside][0], r[inside][-1], 40)
    return {law: (rr, getattr(laws, law)(rr)) for law in accepted or ["power", "exponential"]}


def _law_label(law: str, fit: dict, *, floor: bool = False) -> str:
    """``power law, $\\alpha = 1.05 \\pm 0.06$ ($p = 0.73$)``, or the exponential's xi."""
    if law == "power":
        value = rf"$\alpha = {_pm(fit['alpha'], fit['alpha_stderr'])}$"
        p = fit["p_pow"]
    else:
        rate, err = fit["rate"], fit["rate_stderr"]
        xi = rf"$\xi = {_pm(1.0 / rate, err / rate**2)}$" if rate > 0 else "growing"
        value, p = xi, fit["p_exp"]
    if floor and law == "power" and np.isfinite(fit.get("extended", np.nan)):
        value += f", floor {fit['extended']:.1f} modes"
    shown = f" ({_p(p)})" if np.isfinite(p) else ""
    return f"{_LAW_NAME[law]}{' + floor' if floor else ''}, {value}{shown}"


def _p(p: float) -> str:
    """A p-value in mathtext: two digits, or a bound below 0.001."""
    return "$p < 0.001$" if p < 1e-3 else f"$p = {p:.2g}$"


def _fit_label(name: str, law: str, fit: dict, *, floor: bool = False) -> str:
    """The legend entry of a fitted line: the law, and the verdict unless it is that law."""
    verdict = fit["verdict"]
    said = "" if verdict == law else f" {_verdict_text(verdict)}:"
    return f"{name},{said} {_law_label(law, fit, floor=floor)}"


def _verdict_text(verdict: str) -> str:
    return {
        "power": "power law",
        "exponential": "exponential",
        "both": "both laws fit",
        "neither": "neither law fits",
        "unknown": "no verdict",
    }.get(verdict, verdict)


def _fit_of(summary, prefix: str, iw: int, idp: int, **at) -> dict:
    fit = {
        k: float(_at(summary, f"{prefix}_{k}", iw, idp).isel(**at))
        for k in ("rate", "rate_stderr", "alpha", "alpha_stderr", "p_exp", "p_pow")
    }
    verdict_name = "bonds_verdict" if prefix == "bonds" else f"{prefix}_verdict"
    fit["verdict"] = str(_at(summary, verdict_name, iw, idp).isel(**at).values)
    return fit


def _m_max(n_free: float) -> int:
    """The elastic harmonics' top: ``2 + 4 m_max`` at least the free modes (as one packing's)."""
    return max(1, math.ceil((n_free - 2) / 4))


def _elastic_radii(R: float, half: float, reached: float) -> np.ndarray | None:
    """Radii of an elastic reference: from the rim to the measured annuli's outer edge
    ``reached`` (its field clamped at ``half`` plunges to zero past them)."""
    if not (np.isfinite(half) and half > R):
        return None
    return np.geomspace(R, min(half, reached), _ELASTIC_POINTS)


def _reached(summary, r: np.ndarray, values: np.ndarray) -> float:
    """The outer edge of the farthest annulus where ``values`` (r first) has a value."""
    width = float(summary["r_bin"].attrs.get("annulus_width", np.diff(r)[0]))
    ok = np.isfinite(values).reshape(len(r), -1).any(axis=1)
    return float(r[ok].max() + 0.5 * width) if ok.any() else float("nan")


def _positive(y) -> np.ndarray:
    y = np.asarray(y, dtype=float)
    return np.where(y > 0, y, np.nan)


@styled
def plot_hole_projection(summary, *, ax=None, floor: bool = False):
    """The ensemble's f(r) per unit area about the holes, the laws fitted and the elastic f(r).

    One colour per hole radius R (a marker per grid shape when there are several):
    ``exp`` of the ensemble mean of ``ln f(r)`` with its standard error, on log-log
    axes; the law or laws the verdict accepts (both, for the eye, when it accepts
    neither) drawn over the annuli fitted, with the verdict and exponent in the legend;
    and, thin and grey, the elastic medium's f(r) for the same R clamped at half the box
    (:func:`theory.hole_projection`). The title says when no radius has a fit.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.local_summary.local_summary`, with holes.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    floor : bool
        Draw the laws fitted with a constant floor beneath them (``hole_f_floor_*``:
        decaying modes over modes that fill the box) instead of the pure laws.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from theory import hole_projection

    summary = _require(summary, "plot_hole_projection", "hole", "hole_log_f")
    if floor and "hole_f_floor_alpha" not in summary:
        raise ValueError(
            "plot_hole_projection: the summary has no fits with a floor (hole_f_floor_*); "
            "make it again with local_summary"
        )
    # the fits' legend entries are long: a wider panel keeps the axes at house size
    (ax,) = subplots(ax, legend_outside=True, panel=(PANEL_SIZE[0] + LEGEND_WIDTH, PANEL_SIZE[1]))
    r = summary["r_bin"].values
    radii = summary["hole_radius"].values
    shapes = _shapes(summary)
    several = len(shapes) > 1
    shown, n_fits = [], 0
    # legend entries: the measurements, then the fits, then the elastic medium
    entries = {"data": [], "fits": [], "elastic": {}}
    for ish, (iw, idp, shape) in enumerate(shapes):
        half = _half_box(summary, iw, idp)
        marker = MARKERS[ish % len(MARKERS)]
        for ir, R in enumerate(radii):
            color = COLORS[ir % len(COLORS)]
            m = _at(summary, "hole_log_f", iw, idp).isel(hole_radius=ir).values
            err = _at(summary, "hole_log_f_err", iw, idp).isel(hole_radius=ir).values
            if not np.isfinite(m).any():
                continue
            x, y, bars = _exp_band(r, m, err)
            name = rf"$R = {R:g}$" + (f", {shape}" if several else "")
            data = ax.errorbar(
                x,
                y,
                yerr=bars,
                fmt=marker,
                color=color,
                mfc="white" if ish else color,
                ms=4.5,
                mew=1.2,
                label=name,
            )
            entries["data"].append(data)
            shown.append(y)
            span = _fit_range(float(R), half)
            prefix = "hole_f_floor" if floor else "hole_f"
            fit = _fit_of(summary, prefix, iw, idp, hole_radius=ir)
            if floor:
                at = _at(summary, "hole_f_extended_modes", iw, idp).isel(hole_radius=ir)
                fit["extended"] = float(at)
            draw = _floor_lines if floor else _fitted_lines
            lines = draw(r, m, err, span, fit)
            n_fits += bool(lines)
            for law, (rr, yy) in lines.items():
                (line,) = ax.plot(
                    rr,
                    yy,
                    _LAW_STYLE[law],
                    color=color,
                    lw=1.6,
                    zorder=4,  # over the points it was fitted to
                    label=_fit_label(name, law, fit, floor=floor),
                )
                entries["fits"].append(line)
            rr = _elastic_radii(float(R), half, _reached(summary, r, m))
            n_free = float(_at(summary, "hole_n_free_modes", iw, idp).isel(hole_radius=ir))
            if rr is not None and np.isfinite(n_free):
                f_el = hole_projection(
                    rr,
                    R=float(R),
                    m_max=_m_max(n_free),
                    R_out=half,
                    nu=ELASTIC_NU,
                    plane=_ELASTIC_PLANE,
                )
                (line,) = ax.plot(
                    rr,
                    _positive(f_el),
                    _SHAPE_STYLE[ish % len(_SHAPE_STYLE)],
                    color="0.55",
                    lw=0.9,
                    zorder=1,
                    label=_ELASTIC + (f", {shape}" if several else ""),
                )
                entries["elastic"][ish] = line  # one entry per shape
    ax.set_xscale("log")
    ax.set_yscale("log")
    if shown:
        _log_ylim(ax, np.concatenate(shown))
    ax.set_xlabel(_R_LABEL)
    ax.set_ylabel(rf"$f(r)$ {_PER_AREA}")
    ax.set_title(_projection_title(summary, shapes, n_fits, len(radii)), loc="left")
    readable_log_ticks(ax)
    handles = entries["data"] + entries["fits"] + list(entries["elastic"].values())
    place_legend(ax, outside=True, handles=handles, title="lengths in largest radii")
    return ax


def _realisations(summary, shapes) -> str:
    n = sorted({int(summary["n_realisations"].values[iw, idp]) for iw, idp, _ in shapes})
    if not n:
        return "no realisation"
    return f"{n[0] if len(n) == 1 else f'{n[0]} to {n[-1]}'} realisations"


def _range_text(rim: str, summary, shapes) -> str:
    """The fit range in mathtext, ``$R + 6 \\leq r \\leq 37.5$`` (``rim`` the rim's
    symbol); with several box sizes, its far end as the fraction of half the box."""
    from transfer import default_fit_range

    # the rim's offset and the far fraction, read off the rule itself
    offset = default_fit_range(0.0, math.inf)[0]
    halves = sorted({_half_box(summary, iw, idp) for iw, idp, _ in shapes})
    if len(halves) == 1 and np.isfinite(halves[0]):
        far = f"{default_fit_range(-math.inf, halves[0])[1]:.3g}$"
    else:
        far = f"{default_fit_range(-math.inf, 1.0)[1]:g}$ of half the box"
    return rf"${rim} + {offset:g} \leq r \leq {far}"


def _no_fit(where: str) -> str:
    return f"no fit: fewer than {_MIN_FIT_POINTS} annuli in {where}"


def _projection_title(summary, shapes, n_fits: int, n_radii: int) -> str:
    head = _realisations(summary, shapes) + (f", {shapes[0][2]}" if len(shapes) == 1 else "")
    where = _range_text("R", summary, shapes)
    if not n_fits:
        return f"{head}; {_no_fit(where)}"
    missing = n_radii * len(shapes) - n_fits
    return f"{head}; fits over {where}" + (f" ({missing} without a fit)" if missing else "")


def _pick_shape(summary) -> tuple[int, int, str]:
    """The largest width's first depth with realisations (the most annuli)."""
    shapes = _shapes(summary)
    if not shapes:
        raise ValueError("the summary has no realisation to draw")
    return max(shapes, key=lambda s: (float(summary["width"].values[s[0]]), -s[1]))


@styled
def plot_hole_spectrum(summary, *, ax=None, hole_radius: float | None = None):
    """The radial transmission spectrum sigma_k(r) of every rank k, with the elastic one.

    ``exp`` of the ensemble mean of ``ln sigma_k(r)`` (the rim-to-annulus ratio of RMS
    displacement per particle), one line per rank coloured along a sequential map from
    the largest (k = 0) to the smallest, for one hole radius of the largest width's
    first depth; grey dashed, the elastic medium's singular values of the same ranks
    (:func:`theory.hole_transmission`). Only ranks every realisation has are drawn
    (the summary's means need all). Error bars are left out: they would hide the ranks.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.local_summary.local_summary`, with holes.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    hole_radius : float, optional
        The hole's R (default the largest of the study).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib as mpl

    from theory import hole_transmission

    summary = _require(summary, "plot_hole_spectrum", "hole", "hole_log_sigma")
    radii = summary["hole_radius"].values
    if hole_radius is None:
        ir = int(np.argmax(radii))
    else:
        hits = np.flatnonzero(np.isclose(radii, float(hole_radius)))
        if not len(hits):
            raise ValueError(
                f"hole_radius {hole_radius!r} is not one of the study's {list(radii)}"
            )
        ir = int(hits[0])
    R = float(radii[ir])
    iw, idp, shape = _pick_shape(summary)
    (ax,) = subplots(ax)
    r = summary["r_bin"].values
    log_s = _at(summary, "hole_log_sigma", iw, idp).isel(hole_radius=ir).values  # (r, rank)
    ranks = np.flatnonzero(np.isfinite(log_s).any(axis=0))
    sigma = np.exp(log_s[:, ranks])
    cmap = mpl.colormaps[_RANK_CMAP]
    shade = np.linspace(0.0, _RANK_CMAP_END, max(len(ranks), 1))
    named = {0, (len(ranks) - 1) // 2, len(ranks) - 1} if len(ranks) else set()
    for j, k in enumerate(ranks):
        ax.plot(
            r,
            sigma[:, j],
            "-",
            marker=MARKERS[0],
            ms=3.0,
            color=cmap(shade[j]),
            label=f"rank $k = {k}$" if j in named else None,
        )
    half = _half_box(summary, iw, idp)
    n_free = float(_at(summary, "hole_n_free_modes", iw, idp).isel(hole_radius=ir))
    rr = _elastic_radii(R, half, _reached(summary, r, log_s))
    if rr is not None and np.isfinite(n_free) and len(ranks):
        values, _ = hole_transmission(
            rr, R=R, m_max=_m_max(n_free), R_out=half, nu=ELASTIC_NU, plane=_ELASTIC_PLANE
        ).spectrum()
        # rank by rank beside the measured ones (2 + 4 m_max >= the free modes)
        for j in range(min(len(ranks), values.shape[1])):
            ax.plot(
                rr,
                _positive(values[:, j]),
                "--",
                color="0.55",
                lw=0.9,
                zorder=1,
                label=_ELASTIC if j == 0 else None,
            )
    ax.set_xscale("log")
    ax.set_yscale("log")
    _log_ylim(ax, sigma)
    ax.set_xlabel(_R_LABEL)
    ax.set_ylabel(r"$\sigma_k(r)$, annulus over rim")
    n = int(summary["n_realisations"].values[iw, idp])
    what = f"$R = {R:g}$, {shape}, {n} realisations"
    if not len(ranks):
        ax.set_title(f"{what}: no rank every realisation has", loc="left")
    else:
        ax.set_title(f"{what}: geometric means of {len(ranks)} ranks", loc="left")
    readable_log_ticks(ax)
    # below: the lines cross the whole axes
    place_legend(ax, outside="below", ncols=2)
    return ax


@styled
def plot_hole_counts(summary, *, ax=None):
    """Free modes of annuli cut out on their own, against the whole cut system's.

    Each annulus about the hole, both circles free, has ``2 M_a - N_a - 3`` free modes
    (:func:`transfer.annulus_counts`); the ensemble means, against the annulus'
    mid-radius, one colour per hole radius (a marker per grid shape when there are
    several). The horizontal lines are the mean free modes of the whole cut system,
    far fewer: counting annulus by annulus, as the strip argument counts slab by slab,
    does not bound the modes of the whole.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.local_summary.local_summary`, with holes.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
    """
    from transfer import COUNT_WIDTH

    summary = _require(summary, "plot_hole_counts", "hole", "hole_count_free")
    (ax,) = subplots(ax, legend_outside=True)
    radii = summary["hole_radius"].values
    shapes = _shapes(summary)
    several = len(shapes) > 1
    top, halves = 1.0, []
    # legend entries: the annuli, then the whole systems
    annuli, wholes = [], []
    for ish, (iw, idp, shape) in enumerate(shapes):
        marker = MARKERS[ish % len(MARKERS)]
        halves.append(_half_box(summary, iw, idp))
        for ir, R in enumerate(radii):
            color = COLORS[ir % len(COLORS)]
            name = rf"$R = {R:g}$" + (f", {shape}" if several else "")
            x = _at(summary, "hole_count_r", iw, idp).isel(hole_radius=ir).values
            free = _at(summary, "hole_count_free", iw, idp).isel(hole_radius=ir).values
            ok = np.isfinite(x) & np.isfinite(free)
            whole = float(_at(summary, "hole_n_free_modes", iw, idp).isel(hole_radius=ir))
            if ok.any():
                (line,) = ax.plot(
                    x[ok],
                    free[ok],
                    "-",
                    marker=marker,
                    color=color,
                    mfc="white" if ish else color,
                    mew=1.2,
                    label=f"annuli on their own, {name}",
                )
                annuli.append(line)
                top = max(top, float(free[ok].max()))
            if np.isfinite(whole):
                wholes.append(
                    ax.axhline(
                        whole,
                        color=color,
                        ls=("--", ":", "-.")[ish % 3],
                        lw=1.3,
                        label=f"whole cut system, {name}: ${whole:.3g}$",
                    )
                )
                top = max(top, whole)
    # the annuli reach half the box at most
    ends = [np.max(a.get_xdata()) + 0.5 * COUNT_WIDTH for a in annuli]
    reach = [v for v in (*halves, *ends) if np.isfinite(v)]
    ax.set_xlim(0, max(reach) if reach else None)
    ax.set_ylim(0, _HEADROOM * top)
    ax.set_xlabel(length_label("annulus mid-radius $r$"))
    ax.set_ylabel("free modes (ensemble mean)")
    wide = rf"annuli ${COUNT_WIDTH:g}$ wide"
    if annuli:
        ax.set_title(rf"{wide}, each cut out on its own: $2M_a - N_a - 3$", loc="left")
    else:
        ax.set_title(f"no count: no {wide} between the rim and half the box", loc="left")
    place_legend(ax, outside=True, handles=annuli + wholes)
    return ax


# a harmonic is drawn where at least this many realisations have a fitted mode of it
# (fewer give an error bar from two or so values, which the eye takes for a measurement)
_MIN_HARMONIC_REALISATIONS = 3
_ELASTIC_HARMONIC = r"elastic medium: $2(m-1)$, and $2$ at $m = 0$"


def plot_hole_harmonics(summary, *, ax=None):
    """How fast the localised modes fall off, against their rim harmonic m.

    The power alpha of each localised-basis mode's intensity, ``I ~ r^-alpha`` over the
    fit range, averaged over the modes of the same dominant rim harmonic m in a
    realisation and then over realisations (standard errors), one colour per hole
    radius; only harmonics that at least three realisations have are drawn. The elastic
    medium's intensity of harmonic m falls as ``r^-2(m-1)`` (m >= 2; ``r^-2`` for m = 0):
    the hole's counterpart of the strip's kappa_p against p.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.local_summary.local_summary`, with holes.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
    """
    summary = _require(summary, "plot_hole_harmonics", "hole", "hole_harmonic_alpha")
    (ax,) = subplots(ax, legend_outside=True)
    shapes = _shapes(summary)
    m = summary["harmonic"].values
    top, drawn = 0.0, 0.0
    for ish, (iw, idp, shape) in enumerate(shapes):
        for ir, R in enumerate(summary["hole_radius"].values):
            at = dict(hole_radius=ir)
            a = _at(summary, "hole_harmonic_alpha", iw, idp).isel(**at).values
            e = _at(summary, "hole_harmonic_alpha_stderr", iw, idp).isel(**at).values
            n = _at(summary, "hole_harmonic_realisations", iw, idp).isel(**at).values
            ok = np.isfinite(a) & np.isfinite(e) & (n >= _MIN_HARMONIC_REALISATIONS)
            if not ok.any():
                continue
            name = rf"$R = {R:g}$" + (f", {shape}" if len(shapes) > 1 else "")
            ax.errorbar(
                m[ok],
                a[ok],
                yerr=e[ok],
                fmt=_SHAPE_STYLE[ish % len(_SHAPE_STYLE)],
                marker=MARKERS[ir % len(MARKERS)],
                color=COLORS[ir % len(COLORS)],
                capsize=2.5,
                label=name,
            )
            top = max(top, float(np.max(a[ok] + e[ok])))
            drawn = max(drawn, float(m[ok].max()))
    # the elastic line over the harmonics drawn (the exponent does not depend on nu);
    # m = 1 has no decaying field (a net force)
    shown = m[(m >= 2) & (m <= max(2.0, drawn))]
    ax.plot(shown, 2.0 * (shown - 1.0), "--", color="0.45", lw=1.2, label=_ELASTIC_HARMONIC)
    ax.plot([0], [2.0], "x", color="0.45", ms=7, mew=1.5)  # m = 0: Lame's 1/r field
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]), top=max(top, 1.0) * _HEADROOM)
    ax.set_xlabel(r"dominant rim harmonic $m$")
    ax.set_ylabel(r"$\alpha$ of $I(r) \sim r^{-\alpha}$ (modes of harmonic $m$)")
    ax.set_title("the localised basis: decay against angular content", loc="left")
    place_legend(ax, outside=True)
    return ax


def _pick_law(verdicts: np.ndarray) -> str:
    """The law the verdicts favour: the one accepted more often; the exponential on a tie."""
    v = verdicts[verdicts != "no fit"]
    n = {law: int(np.isin(v, _ACCEPTS[law]).sum()) for law in _ACCEPTS}
    return "power" if n["power"] > n["exponential"] else "exponential"


@styled
def plot_bonds_decay(summary, *, axes=None, k: int | None = None, law: str = "auto"):
    """The cut bonds' most localised mode against r, and its decay against the spacing.

    Left, for ``k`` cut bonds (default the study's first number), ``exp`` of the
    ensemble mean of the mode's ``ln`` intensity per unit area against r on a log y
    axis (an exponential is a straight line), one colour per separation s of the cut
    points, with the law fitted drawn over its range. Right, what the fits give against
    the cut bonds' measured mean spacing, one series per k: the decay length
    ``xi = 1/rate`` (error bars ``1/(rate -+ err)``; an arrow, a lower bound
    ``1/(rate + err)``, where the rate is within its error of 0: no decay resolved), or
    the power law's ``alpha``; filled where the verdict accepts that law, open where
    it rejects it. ``law="auto"`` draws the law the verdicts accept more often. Half the
    box is marked: a longer decay length is not resolved. A panel with no fit says so
    in its title.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.local_summary.local_summary`, with cut bonds.
    axes : sequence of two matplotlib.axes.Axes, optional
        Where to draw (default: a new figure of two panels).
    k : int, optional
        The number of cut bonds of the left panel (default the first of the study).
    law : {"auto", "exponential", "power"}
        What the right panel shows: the decay length xi, the exponent alpha, or the
        one the verdicts favour.

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (2,)
    """
    summary = _require(summary, "plot_bonds_decay", "cut bonds", "bonds_log_intensity")
    if law not in ("auto", "exponential", "power"):
        raise ValueError(f"law must be 'auto', 'exponential' or 'power', got {law!r}")
    ks = summary["bonds_k"].values
    if k is None:
        ik = 0
    else:
        hits = np.flatnonzero(ks == k)
        if not len(hits):
            raise ValueError(f"k = {k!r} is not one of the study's bonds_k {list(ks)}")
        ik = int(hits[0])
    if axes is not None and len(np.ravel(np.asarray(axes, dtype=object))) != 2:
        raise ValueError("plot_bonds_decay draws two panels: give two axes")
    left, right = subplots(axes, ncols=2, legend_outside=True)
    shapes = _shapes(summary)
    if law == "auto":
        law = _pick_law(summary["bonds_verdict"].values)
    _bonds_profiles(summary, left, shapes, ik, law)
    _bonds_lengths(summary, right, shapes, law)
    return np.array([left, right], dtype=object)


def _bonds_profiles(summary, ax, shapes, ik: int, law: str) -> None:
    r = summary["r_bin"].values
    ss = summary["bonds_separation"].values
    k = int(summary["bonds_k"].values[ik])
    several = len(shapes) > 1
    shown, n_fits, refused = [], 0, 0
    for ish, (iw, idp, shape) in enumerate(shapes):
        half = _half_box(summary, iw, idp)
        marker = MARKERS[ish % len(MARKERS)]
        for js, s in enumerate(ss):
            at = dict(bonds_k=ik, bonds_separation=js)
            color = COLORS[js % len(COLORS)]
            n_refused = float(_at(summary, "bonds_refused", iw, idp).isel(**at))
            if not np.isfinite(n_refused):
                continue  # a merged summary: this shape's study has no such separation
            refused += int(n_refused)
            m = _at(summary, "bonds_log_intensity", iw, idp).isel(**at).values
            err = _at(summary, "bonds_log_intensity_err", iw, idp).isel(**at).values
            if not np.isfinite(m).any():
                continue
            x, y, bars = _exp_band(r, m, err)
            name = rf"$s = {s:g}$" + (f", {shape}" if several else "")
            ax.errorbar(
                x,
                y,
                yerr=bars,
                fmt=marker,
                color=color,
                mfc="white" if ish else color,
                ms=4.5,
                mew=1.2,
                label=name,
            )
            shown.append(y)
            # the fit starts past the farthest cut point (local_summary's range)
            span = _fit_range(0.5 * (k - 1) * float(s), half)
            fit = _fit_of(summary, "bonds", iw, idp, **at)
            lines = _fitted_lines(r, m, err, span, {**fit, "verdict": _only(law, fit)})
            n_fits += bool(lines)
            for rr, yy in lines.values():
                ax.plot(rr, yy, _LAW_STYLE[law], color=color, lw=1.3)
    ax.set_yscale("log")
    if shown:
        _log_ylim(ax, np.concatenate(shown))
    ax.set_xlim(0, None)
    ax.set_xlabel(_R_LABEL)
    ax.set_ylabel(rf"$|\mathbf{{u}}|^2$ {_PER_AREA}")
    head = f"$k = {k}$ cut bonds, most localised mode"
    if refused:
        head += f" ({refused} cuts refused)"
    where = _range_text("(k - 1)s/2", summary, shapes)
    if n_fits:
        kind = "power laws" if law == "power" else "exponentials"
        ax.set_title(f"{head}\n{kind} fitted over {where}", loc="left")
    else:
        ax.set_title(f"{head}\n{_no_fit(where)}", loc="left")
    place_legend(ax, outside=True, title="separation (largest radii)")


def _only(law: str, fit: dict) -> str:
    """A verdict that draws ``law`` alone (or nothing, without a fit)."""
    return fit["verdict"] if fit["verdict"] in ("no fit", "") else law


def _bonds_lengths(summary, ax, shapes, law: str) -> None:
    ks = summary["bonds_k"].values
    ss = summary["bonds_separation"].values
    several = len(shapes) > 1
    series, tops, halves, xs = [], [], [], []
    for ish, (iw, idp, shape) in enumerate(shapes):
        halves.append((_half_box(summary, iw, idp), shape))
        for ik, k in enumerate(ks):
            x = _at(summary, "bonds_spacing", iw, idp).isel(bonds_k=ik).values
            at = [dict(bonds_k=ik, bonds_separation=js) for js in range(len(ss))]
            pts = _decay_points(x, [_fit_of(summary, "bonds", iw, idp, **a) for a in at], law)
            xs.append(x[np.isfinite(x)])
            tops += [*(pts["measured"][1] + pts["measured"][2][1]), *pts["bound"][1]]
            style = {
                "color": COLORS[-1 - ik % len(COLORS)],
                "fmt": MARKERS[(ish if several else ik) % len(MARKERS)],
            }
            series.append((f"{k} cut bonds" + (f", {shape}" if several else ""), style, pts))
    for ish, (half, shape) in enumerate(halves):
        if law == "exponential" and np.isfinite(half):
            at = f", {shape}" if several else ""
            ax.axhline(
                half,
                color="0.55",
                ls=_SHAPE_STYLE[(ish + 1) % len(_SHAPE_STYLE)],  # dotted first
                lw=1.3,
                label=f"half the box{at} (${half:.3g}$)",
            )
            tops.append(half)
    top = float(np.nanmax(tops)) if np.isfinite(tops).any() else 1.0
    n_fits = 0
    for name, style, pts in series:
        for kind, (px, py, bars, accepted) in pts.items():
            n_fits += len(px)
            if kind == "bound":
                # a lower bound: an arrow up from it
                bars = np.vstack([np.zeros(len(px)), np.full(len(px), _ARROW * top)])
            for ok in (True, False):
                sel = accepted == ok
                if sel.any():
                    ax.errorbar(
                        px[sel],
                        py[sel],
                        yerr=bars[:, sel],
                        lolims=kind == "bound",
                        mfc=style["color"] if ok else "white",
                        mew=1.3,
                        ms=6,
                        label=_length_label(name, kind, ok, law),
                        **style,
                    )
    if law == "exponential":
        ax.set_ylim(0, _XI_HEADROOM * top)
        ax.set_ylabel(length_label(r"decay length $\xi$"))
    else:
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        ax.set_ylabel(r"exponent $\alpha$ of $|\mathbf{u}|^2 \propto r^{-\alpha}$")
    x_all = np.concatenate(xs) if xs else np.array([])
    if len(x_all):
        ax.set_xscale("log")
        ax.set_xlim(x_all.min() / 1.3, x_all.max() * 1.3)
        readable_log_ticks(ax, which="x")
    ax.set_xlabel(length_label("mean spacing of the cut bonds"))
    verdicts = summary["bonds_verdict"].values
    if not n_fits:
        ax.set_title(f"no fit: every range holds fewer than {_MIN_FIT_POINTS} annuli", loc="left")
    else:
        # '' pads a merged summary where a study has no such entry: not a verdict
        counts = {v: int((verdicts == v).sum()) for v in np.unique(verdicts) if v != ""}
        said = ", ".join(f"{n} {_verdict_text(v)}" for v, n in sorted(counts.items()))
        ax.set_title(f"verdicts: {said}", loc="left")
    place_legend(ax, outside=True)


def _length_label(name: str, kind: str, accepted: bool, law: str) -> str:
    what = "exponential" if law == "exponential" else "power law"
    tail = "" if accepted else f", {what} rejected"
    return f"{name}{', lower bound' if kind == 'bound' else ''}{tail}"


def _decay_points(x: np.ndarray, fits: list[dict], law: str) -> dict:
    """Points of the right panel: ``kind -> (x, y, yerr (2, n), accepted)``.

    ``measured``: xi with ``1/(rate -+ err)`` (or alpha with its error); ``bound``: xi's
    lower bound ``1/(rate + err)`` where ``rate - err <= 0`` (no decay resolved).
    """
    empty = (np.empty(0), np.empty(0), np.empty((2, 0)), np.empty(0, dtype=bool))
    rows = {"measured": [], "bound": []}
    for spacing, fit in zip(x, fits, strict=True):
        if fit["verdict"] in ("no fit", "") or not np.isfinite(spacing):
            continue
        ok = fit["verdict"] in _ACCEPTS[law]
        if law == "power":
            if np.isfinite(fit["alpha"]):
                e = np.nan_to_num(fit["alpha_stderr"])
                rows["measured"].append((spacing, fit["alpha"], e, e, ok))
            continue
        rate, err = fit["rate"], np.nan_to_num(fit["rate_stderr"])
        if not np.isfinite(rate) or rate + err <= 0:
            continue  # growing within its error: no decay length
        if rate - err > 0:
            xi = 1.0 / rate
            rows["measured"].append(
                (spacing, xi, xi - 1.0 / (rate + err), 1.0 / (rate - err) - xi, ok)
            )
        else:
            rows["bound"].append((spacing, 1.0 / (rate + err), 0.0, 0.0, ok))
    out = {}
    for kind, rr in rows.items():
        if not rr:
            out[kind] = empty
            continue
        a = np.array([row[:4] for row in rr], dtype=float)
        out[kind] = (a[:, 0], a[:, 1], a[:, 2:4].T, np.array([row[4] for row in rr]))
    return out


def save_local_study_figures(ds, out_dir) -> list[Path]:
    """The local-cuts figures the study's analyses allow (:data:`LOCAL_STUDY_FIGURES`).

    Parameters
    ----------
    ds : xarray.Dataset
        The study (:func:`~transmissibility.study.open_study`), with the ``hole`` and/or
        ``cut_bonds`` analyses.
    out_dir : str or path-like
        Directory of the figures.

    Returns
    -------
    list of Path
        The files written (none without a local analysis).
    """
    from ..figures import save_figure
    from .local_summary import local_summary

    analyses = set(ds.attrs.get("analyses", "").split(","))
    if not analyses & set(LOCAL_STUDY_FIGURES):
        return []
    summary = local_summary(ds)
    out = Path(out_dir)
    draw = {
        "hole_projection.png": plot_hole_projection,
        "hole_spectrum.png": plot_hole_spectrum,
        "hole_counts.png": plot_hole_counts,
        "hole_harmonics.png": plot_hole_harmonics,
        "bonds_decay.png": plot_bonds_decay,
    }
    paths = []
    for analysis, names in LOCAL_STUDY_FIGURES.items():
        if analysis in analyses:
            paths += [save_figure(draw[name](summary), out / name) for name in names]
    return paths
