"""Figures of the deep limit: channels against depth, trapped modes, g(kappa) and g(0).

Each function takes the summary dataset of :func:`~transmissibility.study.deep.
deep_summary` and ``ax=None``, and returns the Axes it drew on;
:func:`save_deep_figures` writes all four::

    plot_channels      -- channels.png: channels against D/W per width, the Maxwell walk
    plot_trapped       -- trapped.png: modes trapped against the distance from the face
    plot_rate_density  -- rate_density.png: g against kappa W at the deepest shapes
    plot_g0            -- g0.png: g(0) against D/W per width
    plot_width_trend   -- (deep_widths) channels per unit width and g(0) against W

Error bars are standard errors of the ensemble mean. Every figure is in the house style
(:mod:`packings._support.style`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from packings._support.style import (
    COLORS,
    MARKERS,
    length_label,
    place_legend,
    readable_log_ticks,
    styled,
    subplots,
)

__all__ = [
    "DEEP_FIGURES",
    "plot_channels",
    "plot_g0",
    "plot_rate_density",
    "plot_trapped",
    "plot_width_trend",
    "save_deep_figures",
]

DEEP_FIGURES = ("channels.png", "trapped.png", "rate_density.png", "g0.png")
# an elastic strip's rates are the staircase kappa_p W = pi p / 2 (theory.elastic_rates):
# one rate per pi/2 of kappa W, g = 2/pi at every kappa
ELASTIC_G = 2.0 / np.pi
_ELASTIC = r"elastic strip, $g = 2/\pi$"


def _widths(summary):
    return [float(w) for w in summary["width"].values]


def _aspect(summary) -> np.ndarray:
    return np.asarray(summary["aspect"].values, dtype=float)


# the second variable of a panel sits this factor to the right on the log axis, so that
# its error bars do not hide the first's
_OFFSET = 1.04


def _against_aspect(ax, summary, filled: str, hollow: str | None, *, labels, ls):
    """Per width: ``filled`` (solid markers) and ``hollow`` (open markers, shifted by
    _OFFSET) with their ``_stderr`` bars against D/W; ``labels`` formats each entry
    from (width, which), ``ls`` is the line style of (filled, hollow)."""
    a = _aspect(summary)
    for i, w in enumerate(_widths(summary)):
        s = summary.sel(width=w)
        style = dict(color=COLORS[i % len(COLORS)], marker=MARKERS[i % len(MARKERS)])
        ax.errorbar(
            a, s[filled], yerr=s[f"{filled}_stderr"], ls=ls[0], label=labels(w, 0), **style
        )
        if hollow is not None and hollow in s:
            ax.errorbar(
                a * _OFFSET,
                s[hollow],
                yerr=s[f"{hollow}_stderr"],
                mfc="white",
                ls=ls[1],
                label=labels(w, 1),
                **style,
            )


def _finish_against_aspect(ax, ylabel: str) -> None:
    """D/W on a log2 axis, the y axis from zero, the legend outside."""
    ax.set_xscale("log", base=2)
    ax.set_xlabel(r"aspect $D/W$")
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    place_legend(ax, outside=True)


@styled
def plot_channels(summary, *, ax=None, law=None):
    """Channels (free modes that vanish on neither end layer) against D/W, one colour
    per width; open markers: the Maxwell walk's bound; lines: a fitted law.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.deep.deep_summary`.
    ax : matplotlib.axes.Axes, optional
    law : ChannelLaw, optional
        Drawn through every width (:func:`~transmissibility.study.deep.fit_channel_law`).

    Returns
    -------
    matplotlib.axes.Axes
    """
    (ax,) = subplots(ax, legend_outside=True)
    _against_aspect(
        ax,
        summary,
        "n_channels",
        "n_channels_walk",
        labels=lambda w, k: (rf"$W = {w:g}$", rf"Maxwell walk, $W = {w:g}$")[k],
        ls=("none", "none"),
    )
    if law is not None:
        a = _aspect(summary)
        fine = np.geomspace(a.min(), a.max(), 60)
        for i, w in enumerate(_widths(summary)):
            W = float(summary["box_width"].sel(width=w).mean())
            ax.plot(
                fine,
                law.predict(np.full_like(fine, W), fine * W),
                color=COLORS[i % len(COLORS)],
                lw=1.0,
            )
    _finish_against_aspect(ax, r"channels $n_c$")
    return ax


@styled
def plot_trapped(summary, *, width=None, ax=None):
    """Free modes the left face traps within a distance of it (z_left), for every
    aspect at one width; dashed: the Maxwell walk's bound.

    Parameters
    ----------
    summary : xarray.Dataset
    width : float, optional
        A value of the ``width`` coordinate (default the widest).
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    (ax,) = subplots(ax, legend_outside=True)
    if width is None:
        filled = [
            w for w in _widths(summary) if np.isfinite(summary["trapped_left"].sel(width=w)).any()
        ]
        width = max(filled or _widths(summary))
    width = float(width)
    s = summary.sel(width=width)
    d = summary["face_distance"].values
    for j, a in enumerate(_aspect(summary)):
        y = s["trapped_left"].isel(aspect=j).values
        ok = np.isfinite(y)
        if not ok.any():
            continue
        color = COLORS[j % len(COLORS)]
        ax.plot(d[ok], y[ok], color=color, label=rf"$D/W = {a:g}$", drawstyle="steps-post")
        yw = s["trapped_left_walk"].isel(aspect=j).values
        ax.plot(d[ok], yw[ok], color=color, ls="--", lw=1.0, drawstyle="steps-post")
    ax.plot([], [], color="0.4", ls="--", lw=1.0, label="Maxwell walk")
    ax.set_xscale("symlog", linthresh=10.0)
    ax.set_xlabel(length_label("distance from the left face"))
    ax.set_ylabel(r"modes trapped $z_\mathrm{left}$")
    ax.set_title(rf"$W = {width:g}$")
    place_legend(ax, outside=True)
    return ax


@styled
def plot_rate_density(summary, *, aspect=None, ax=None):
    """g, the channels' decay rates per unit width and unit kappa, against kappa W at
    one aspect (default the deepest), one colour per width; dashed, an elastic strip's.

    Parameters
    ----------
    summary : xarray.Dataset
    aspect : float, optional
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    (ax,) = subplots(ax, legend_outside=True)
    aspect = float(_aspect(summary).max()) if aspect is None else float(aspect)
    x = summary["kappa_W_bin"].values
    for i, w in enumerate(_widths(summary)):
        s = summary.sel(width=w, aspect=aspect)
        if not np.isfinite(s["g"].values).any():
            continue
        ax.errorbar(
            x,
            s["g"],
            yerr=s["g_stderr"],
            color=COLORS[i % len(COLORS)],
            marker=MARKERS[i % len(MARKERS)],
            label=rf"$W = {w:g}$",
        )
    ax.axhline(ELASTIC_G, color="0.4", ls="--", lw=1.0, label=_ELASTIC)
    ax.set_xlabel(r"decay rate $\kappa W$")
    ax.set_ylabel(r"$g(\kappa)$ (per unit width and $\kappa$)")
    ax.set_title(rf"$D/W = {aspect:g}$")
    ax.set_ylim(bottom=0)
    place_legend(ax, outside=True)
    return ax


@styled
def plot_g0(summary, *, ax=None):
    """g(0) against D/W, one colour per width: filled, from the layer quotient (each face
    modulo its own uniform motion); open, from the toolkit's convention (modulo the
    translations of the whole); dashed, an elastic strip's.

    Parameters
    ----------
    summary : xarray.Dataset
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    (ax,) = subplots(ax, legend_outside=True)
    _against_aspect(
        ax,
        summary,
        "g0",
        "g0_finite",
        labels=lambda w, k: rf"$W = {w:g}$, " + ("layer quotient", "convention")[k],
        ls=("-", ":"),
    )
    ax.axhline(ELASTIC_G, color="0.4", ls="--", lw=1.0, label=_ELASTIC)
    h = summary.attrs.get("g0_half_width", np.nan)
    _finish_against_aspect(ax, rf"$g(0)$ ($|\kappa W| < {h:g}$)")
    return ax


@styled
def plot_width_trend(summary, *, axes=None, law=None):
    """The width trend at fixed D/W (one colour per D/W): left, channels per unit width
    against W, with a law's prediction; right, g(0) against W, filled from the layer
    quotient, open from the convention, dashed an elastic strip's.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`~transmissibility.study.deep.deep_summary` (``deep_widths``).
    axes : sequence of two matplotlib.axes.Axes, optional
    law : ChannelLaw, optional
        Its channels per unit width at every W and D/W
        (:func:`~transmissibility.study.deep.fit_channel_law`).

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (2,)
    """
    if axes is not None and len(np.ravel(np.asarray(axes, dtype=object))) != 2:
        raise ValueError("plot_width_trend draws two panels: give two axes")
    left, right = subplots(axes, ncols=2, legend_outside=True)
    for i, a in enumerate(_aspect(summary)):
        s = summary.sel(aspect=a)
        W = s["box_width"].values
        style = dict(color=COLORS[i % len(COLORS)], marker=MARKERS[i % len(MARKERS)])
        left.errorbar(
            W,
            s["n_channels"].values / W,
            yerr=s["n_channels_stderr"].values / W,
            ls="none",
            label=rf"$D/W = {a:g}$",
            **style,
        )
        if law is not None:
            fine = np.geomspace(np.nanmin(W), np.nanmax(W), 60)
            left.plot(fine, law.predict(fine, a * fine) / fine, color=style["color"], lw=1.0)
        for name, k in (("g0", 0), ("g0_finite", 1)):
            right.errorbar(
                W * _OFFSET**k,
                s[name].values,
                yerr=s[f"{name}_stderr"].values,
                ls=("-", ":")[k],
                **({"mfc": "white"} if k else {}),
                label=rf"$D/W = {a:g}$, " + ("layer quotient", "convention")[k],
                **style,
            )
    right.axhline(ELASTIC_G, color="0.4", ls="--", lw=1.0, label=_ELASTIC)
    h = summary.attrs.get("g0_half_width", np.nan)
    for ax in (left, right):
        ax.set_xscale("log")
        readable_log_ticks(ax, which="x")
        ax.set_xlabel(length_label("width $W$"))
        ax.set_ylim(bottom=0)
        place_legend(ax, outside=True)
    left.set_ylabel(r"channels per unit width $n_c / W$")
    right.set_ylabel(rf"$g(0)$ ($|\kappa W| < {h:g}$)")
    if law is not None:
        trained = " and ".join(f"${w:g}$" for w in law.trained_on)
        left.set_title(f"lines: the channel law fitted at $W$ = {trained}", loc="left")
    return np.array([left, right], dtype=object)


def save_deep_figures(summary, out_dir, *, law=None) -> list[Path]:
    """Write :data:`DEEP_FIGURES` into ``out_dir``; returns the paths.

    Parameters
    ----------
    summary : xarray.Dataset
    out_dir : str or path-like
    law : ChannelLaw, optional
        Drawn on channels.png.
    """
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, draw in zip(
        DEEP_FIGURES,
        (
            lambda: plot_channels(summary, law=law),
            lambda: plot_trapped(summary),
            lambda: plot_rate_density(summary),
            lambda: plot_g0(summary),
        ),
        strict=True,
    ):
        ax = draw()
        path = out / name
        tmp = path.with_name(f".{name}.tmp.png")
        ax.figure.savefig(tmp)
        plt.close(ax.figure)
        tmp.replace(path)
        paths.append(path)
    return paths
