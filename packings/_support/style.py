"""The house style of every figure of the toolkit: sizes, fonts, lines, colours, legends.

Every plot function of the four layers is wrapped in :func:`styled`, makes its new
figures with :func:`subplots` and places its legends with :func:`place_legend`, so
that all figures read alike at talk size: the same font sizes, line widths, panel
size and resolution, legends that cover no data, log axes with readable ticks, and
lengths labelled in their unit. matplotlib is imported only when a figure is drawn
(importing a layer stays light), and no backend is chosen here: that is the
application's choice.
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Callable

import numpy as np

__all__ = [
    "COLORS",
    "DPI",
    "INVERSE_LENGTH_UNIT",
    "LATTICE_LENGTH_UNIT",
    "LENGTH_UNIT",
    "MARKERS",
    "PANEL_SIZE",
    "length_label",
    "length_unit",
    "place_legend",
    "readable_log_ticks",
    "styled",
    "subplots",
]

# sizes in points: legible when a figure fills half a slide (a panel of PANEL_SIZE
# shown about 6 inches wide) and still when a three-panel figure fills a slide
FONT_SIZE = 12.0
TICK_SIZE = 11.0
LEGEND_SIZE = 10.5
LINE_WIDTH = 1.6
MARKER_SIZE = 5.5
# one panel, inches (width, height); a figure of several panels is a grid of these
PANEL_SIZE = (5.2, 3.9)
# room for a legend outside the axes, inches
LEGEND_WIDTH = 2.6
DPI = 200

# Okabe & Ito's colour-blind-safe palette (its yellow left out: too pale on white)
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
MARKERS = ("o", "s", "D", "^", "v", "<", ">")

# the unit of length of the whole toolkit: the largest disk radius
LENGTH_UNIT = "largest radii"
INVERSE_LENGTH_UNIT = "per largest radius"
# a lattice's lengths are in lattice constants (the builders' unit)
LATTICE_LENGTH_UNIT = "lattice spacings"
_LATTICE_KINDS = frozenset({"kagome"})

_RC = {
    "font.size": FONT_SIZE,
    "axes.labelsize": FONT_SIZE,
    "axes.titlesize": FONT_SIZE,
    "xtick.labelsize": TICK_SIZE,
    "ytick.labelsize": TICK_SIZE,
    "legend.fontsize": LEGEND_SIZE,
    "legend.framealpha": 0.9,
    "lines.linewidth": LINE_WIDTH,
    "lines.markersize": MARKER_SIZE,
    "errorbar.capsize": 0.0,
    "axes.linewidth": 0.9,
    "savefig.dpi": DPI,
}

# a legend keeps this far from any data point (points): a marker's radius and a line
_LEGEND_CLEARANCE_PT = MARKER_SIZE / 2 + LINE_WIDTH
# data lines are sampled this densely in display space to test a legend against them
_SAMPLE_STEP_PX = 2.0
# corners and edges tried in turn before a legend goes outside the axes
_INSIDE = (
    "upper right",
    "upper left",
    "lower left",
    "lower right",
    "center right",
    "center left",
    "upper center",
    "lower center",
)
# the figures subplots made: every axes of these is dressed, not just those returned
_NEW_FIGURES: weakref.WeakSet = weakref.WeakSet()
# a log axis spanning fewer decades than this gets 1-2-5 ticks with plain labels
_FEW_DECADES = 2.0


def length_unit(network) -> str:
    """The unit of a network's lengths, in words: lattice spacings for a lattice (its
    ``kind`` attribute), the largest disk radius otherwise."""
    kind = getattr(network, "attrs", {}).get("kind")
    return LATTICE_LENGTH_UNIT if kind in _LATTICE_KINDS else LENGTH_UNIT


def length_label(symbol: str, unit: str = LENGTH_UNIT) -> str:
    """An axis label of a length with its unit, e.g. ``$x$ (largest radii)``.

    Parameters
    ----------
    symbol : str
        The quantity, in mathtext (``"$x$"``).
    unit : str
        Its unit in words; default the largest disk radius.

    Returns
    -------
    str
    """
    return f"{symbol} ({unit})"


def styled(func: Callable) -> Callable:
    """Draw ``func`` in the house style: its rc parameters while it runs, and the house
    font sizes on the axes it returns (also when the caller made those axes) and on
    every axes of a figure it made.

    Parameters
    ----------
    func : callable
        A plot function returning an Axes, or an array or sequence of Axes.

    Returns
    -------
    callable
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        import matplotlib as mpl

        with mpl.rc_context(_RC):
            out = func(*args, **kwargs)
        for ax in _axes_of(out):
            _dress(ax)
        return out

    return wrapper


def _axes_of(out) -> list:
    from matplotlib.axes import Axes

    if isinstance(out, Axes):
        if out.figure in _NEW_FIGURES:
            return list(out.figure.axes)
        return [out, *out.child_axes]
    if isinstance(out, (list, tuple, np.ndarray)):
        return [a for item in np.ravel(np.asarray(out, dtype=object)) for a in _axes_of(item)]
    return []


def _dress(ax) -> None:
    """The house font sizes on labels, title and ticks (ticks are made lazily, at draw
    time, so their size is stored on the axis rather than read from rc parameters)."""
    ax.xaxis.label.set_fontsize(FONT_SIZE)
    ax.yaxis.label.set_fontsize(FONT_SIZE)
    ax.title.set_fontsize(FONT_SIZE)
    ax.tick_params(which="both", labelsize=TICK_SIZE)


def subplots(
    axes=None,
    *,
    nrows: int = 1,
    ncols: int = 1,
    legend_outside: bool = False,
    panel: tuple[float, float] = PANEL_SIZE,
    **kwargs,
) -> np.ndarray:
    """The axes given, or a new figure of ``nrows x ncols`` house-size panels.

    Parameters
    ----------
    axes : matplotlib.axes.Axes or sequence of Axes, optional
        The caller's axes (returned as they are, as an array).
    nrows, ncols : int
        The grid of a new figure.
    legend_outside : bool
        Widen a new figure by room for a legend outside the axes.
    panel : (float, float)
        Size of one panel, inches.
    **kwargs
        Passed to :func:`matplotlib.pyplot.subplots` (``sharey``, ``gridspec_kw``...).

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (nrows * ncols,) for a new figure
    """
    if axes is not None:
        return np.ravel(np.asarray(axes, dtype=object))
    import matplotlib.pyplot as plt

    size = (ncols * panel[0] + (LEGEND_WIDTH if legend_outside else 0.0), nrows * panel[1])
    fig, new = plt.subplots(
        nrows, ncols, figsize=size, layout="constrained", squeeze=False, **kwargs
    )
    _NEW_FIGURES.add(fig)
    return new.ravel()


def place_legend(ax, *, outside: bool | str = False, handles=None, **kwargs):
    """A legend of ``ax`` where it covers no data point, line, bar or arrow of the figure.

    The corners and edges of the axes are tried in turn (in display space, after
    the figure's layout is settled); if every one covers data, or with
    ``outside``, the legend goes outside the axes: to their right, or below their
    tick labels and axis label.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    outside : bool or {"right", "below"}
        Put it outside the axes without trying inside (busy axes); True is "right".
    handles : sequence of matplotlib artists, optional
        The entries, with their labels (default: every labelled artist of ``ax``,
        the error bars first).
    **kwargs
        Passed to :meth:`matplotlib.axes.Axes.legend` (``ncols``, ``title``...).

    Returns
    -------
    matplotlib.legend.Legend or None
        None when ``ax`` has nothing labelled.
    """
    if handles is None:
        from matplotlib.container import ErrorbarContainer

        # the measurements (error bars) first, then the lines drawn beside them
        found = ax.get_legend_handles_labels()[0]
        handles = sorted(found, key=lambda h: not isinstance(h, ErrorbarContainer))
    labels = [h.get_label() for h in handles]
    if not handles:
        return None
    fig = ax.figure
    if not outside:
        fig.draw_without_rendering()  # settles the layout: where the axes and data are
        points, boxes = _data_in_display(fig)
        clearance = _LEGEND_CLEARANCE_PT * fig.dpi / 72.0
        legend = ax.legend(handles, labels, loc=_INSIDE[0], **kwargs)
        for loc in _INSIDE:
            legend.set_loc(loc)
            if not _covers(legend.get_window_extent().padded(clearance), points, boxes):
                return legend
        legend.remove()
    if outside == "below":
        return ax.legend(
            handles,
            labels,
            loc="upper center",
            bbox_to_anchor=(0.5, 0.0),
            bbox_transform=_below_labels(ax),
            borderaxespad=0.0,
            **kwargs,
        )
    return ax.legend(
        handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kwargs
    )


def _below_labels(ax):
    """Axes coordinates shifted down past the tick labels and the x label, by a distance
    in points, so that it holds when the layout later resizes the axes."""
    from matplotlib.transforms import ScaledTranslation

    fig = ax.figure
    fig.draw_without_rendering()
    depth_px = ax.get_window_extent().y0 - ax.get_tightbbox().y0
    gap_pt = FONT_SIZE / 2
    return ax.transAxes + ScaledTranslation(
        0.0, -(depth_px * 72.0 / fig.dpi + gap_pt) / 72.0, fig.dpi_scale_trans
    )


def _covers(box, points: np.ndarray, boxes: list) -> bool:
    inside = (
        (points[:, 0] >= box.x0)
        & (points[:, 0] <= box.x1)
        & (points[:, 1] >= box.y0)
        & (points[:, 1] <= box.y1)
    )
    return bool(inside.any()) or any(box.overlaps(b) for b in boxes)


def _densify(xy: np.ndarray) -> np.ndarray:
    """Points every ``_SAMPLE_STEP_PX`` along a polyline in display space, shape (K, 2)."""
    # an artist with no data (an empty shape of a partial study) transforms to shape (0,)
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if len(xy) < 2:
        return xy
    seg = np.diff(xy, axis=0)
    n = np.maximum(1, np.ceil(np.hypot(*seg.T) / _SAMPLE_STEP_PX).astype(int))
    # cap a single absurdly long segment (a line far outside the view)
    n = np.minimum(n, 10_000)
    t = np.concatenate([np.arange(k) / k for k in n])
    start = np.repeat(xy[:-1], n, axis=0)
    return np.vstack([start + t[:, None] * np.repeat(seg, n, axis=0), xy[-1:]])


def _artist_points(artist) -> np.ndarray:
    """Display coordinates of what an artist draws (lines sampled along), shape (K, 2)."""
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float).reshape(-1, 2)
        xy = artist.get_transform().transform(xy).reshape(-1, 2)
        drawn = artist.get_linestyle() not in ("None", "none", "", " ")
        return _densify(xy) if drawn else xy[np.all(np.isfinite(xy), axis=1)]
    if isinstance(artist, LineCollection):
        tr = artist.get_transform()
        parts = [_densify(tr.transform(np.asarray(s, dtype=float))) for s in artist.get_segments()]
        return np.vstack(parts) if parts else np.empty((0, 2))
    offsets = np.asarray(artist.get_offsets(), dtype=float).reshape(-1, 2)
    if len(offsets):
        return artist.get_offset_transform().transform(offsets)
    tr = artist.get_transform()
    parts = [_densify(tr.transform(p.vertices)) for p in artist.get_paths()]
    return np.vstack(parts) if parts else np.empty((0, 2))


def _data_in_display(fig) -> tuple[np.ndarray, list]:
    """Every data point of the figure's axes in display space, shape (K, 2), and the
    bars (filled rectangles) as boxes; both only where the axes show them."""
    from matplotlib.patches import Rectangle

    points, boxes = [np.empty((0, 2))], []
    for ax in fig.axes:
        view = ax.get_window_extent()
        artists = [a for a in (*ax.lines, *ax.collections) if a.get_visible()]
        for artist in artists:
            xy = _artist_points(artist)
            keep = (
                (xy[:, 0] >= view.x0)
                & (xy[:, 0] <= view.x1)
                & (xy[:, 1] >= view.y0)
                & (xy[:, 1] <= view.y1)
            )
            points.append(xy[keep])
        for patch in ax.patches:
            if not patch.get_visible():
                continue
            if isinstance(patch, Rectangle):
                boxes.append(patch.get_window_extent())
            else:
                xy = _densify(patch.get_transform().transform(patch.get_path().vertices))
                points.append(xy)
    return np.vstack(points), boxes


def readable_log_ticks(ax, *, which: str = "both") -> None:
    """Ticks at 1, 2 and 5 times powers of ten, labelled plainly (``200``, ``0.05``), on
    the log axes of ``ax`` that span fewer than two decades (where matplotlib's own
    labels of the minor ticks collide); call it once the limits are final.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    which : {"x", "y", "both"}
    """
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for name in ("x", "y") if which == "both" else (which,):
        axis = getattr(ax, f"{name}axis")
        if axis.get_scale() != "log":
            continue
        lo, hi = sorted(getattr(ax, f"get_{name}lim")())
        if lo <= 0 or np.log10(hi / lo) >= _FEW_DECADES:
            continue
        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())
