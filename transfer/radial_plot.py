"""Figures of a local cut (a hole, a few cut bonds): the radial measures against r.

Each function draws one :class:`transfer.LocalAnalysis` (:func:`transfer.analyze_local`)
on matplotlib axes in the house style (:mod:`packings._support.style`) and returns the
axes::

    plot_local_cut          -- the cut packing, one localised mode's magnitude as colour
    plot_radial_projection  -- f(r) per unit area, log-log
    plot_radial_spectrum    -- the rim-to-r transmission sigma_k(r), log-log
    plot_localised_modes    -- a few localised modes' intensity against r
    plot_mode_decay         -- each localised mode's power-law exponent against its m
    plot_annulus_counts     -- free modes of annuli cut out on their own, against the whole

Elastic references come in as arrays (transfer does not import theory):
:func:`theory.hole_projection` and :func:`theory.hole_transmission` make them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from packings._support.style import (
    COLORS,
    MARKERS,
    length_label,
    length_unit,
    place_legend,
    readable_log_ticks,
    styled,
    subplots,
)

from .decay_laws import default_fit_range, fit_decay_laws
from .fits import FINITE_FLOOR

if TYPE_CHECKING:  # the analysis (and scipy) is loaded only to draw, not to import
    from .local import LocalAnalysis

__all__ = [
    "plot_annulus_counts",
    "plot_local_cut",
    "plot_localised_modes",
    "plot_mode_decay",
    "plot_radial_projection",
    "plot_radial_spectrum",
]

# the localised modes drawn by default: this many, spread from the most localised to
# the least, one colour each
_N_MODES_SHOWN = 4
# a log axis fitted to the measured values leaves this fraction of their decades free
# at either end (and at least _MIN_MARGIN_DECADES), so that a reference line that
# falls far below them (a clamped elastic field at its outer radius) does not set it
_MARGIN_FRACTION = 0.08
_MIN_MARGIN_DECADES = 0.1
# the colour scale of a mode's magnitude spans at most this many decades below its top
_FIELD_DECADES = 4.0
_FIELD_CMAP = "viridis"
# fitting a law needs this many annuli in the range (fit_decay_laws' minimum)
_MIN_FIT_POINTS = 3
# the spectrum's ranks run along this colour map, short of its pale yellow end
_RANK_CMAP = "viridis"
_RANK_CMAP_END = 0.85
# the rounding floor of the spectrum is drawn when a value comes within this factor of it
_FLOOR_MARGIN = 100.0
# the counts' axes: a margin beside the outer annuli (a fraction of their span) and
# headroom above the largest count (a factor), where the legend goes
_X_PAD = 0.03
_HEADROOM = 1.45

_ELASTIC = "elastic medium"
_UNIFORM = r"uniform over the box, $1/A$"


def _require(result, what: str) -> LocalAnalysis:
    """A LocalAnalysis, or a one-line TypeError naming the function."""
    from .local import LocalAnalysis

    if not isinstance(result, LocalAnalysis):
        raise TypeError(
            f"{what} draws a local cut: give a LocalAnalysis (transfer.analyze_local), "
            f"got {type(result).__name__}"
        )
    return result


def _unit(result: LocalAnalysis) -> str:
    return length_unit(result.cut.network)


def _r_label(result: LocalAnalysis) -> str:
    return length_label("$r$", _unit(result))


def _per_area(result: LocalAnalysis) -> str:
    return f"per unit area ({_unit(result)}$^{{-2}}$)"


def _inner_radius(result: LocalAnalysis) -> float:
    """The hole's radius; 0 for cut bonds."""
    return float(getattr(result.cut.geometry, "radius", 0.0))


def _half_box(result: LocalAnalysis) -> float:
    return 0.5 * float(result.cut.network.box_length.min())


def _area(result: LocalAnalysis) -> float:
    """The area the free modes live on: the box less the hole."""
    box = result.cut.network.box_length
    return float(np.prod(box)) - np.pi * _inner_radius(result) ** 2


def _title(result: LocalAnalysis) -> str:
    n = result.n_modes
    return f"{result.cut.geometry.describe()}, {n} free mode{'s' if n != 1 else ''}"


def _positive(y: np.ndarray) -> np.ndarray:
    """``y`` with its non-positive values as NaN: a log axis leaves them out."""
    y = np.asarray(y, dtype=float)
    return np.where(y > 0, y, np.nan)


def _elastic_pair(elastic, what: str) -> tuple[np.ndarray, np.ndarray]:
    """``(r, values)`` of an elastic reference, checked: r 1-D, values (n_r,) or (n_r, k)."""
    try:
        r, values = elastic
    except (TypeError, ValueError):
        raise ValueError(
            f"elastic must be a pair (r, {what}), got {type(elastic).__name__}"
        ) from None
    r = np.asarray(r, dtype=float)
    values = np.asarray(values, dtype=float)
    if r.ndim != 1 or values.ndim not in (1, 2) or len(values) != len(r):
        raise ValueError(
            f"elastic (r, {what}) needs r of shape (n_r,) and {what} of shape (n_r,) or "
            f"(n_r, k), got {r.shape} and {values.shape}"
        )
    return r, values


def _log_ylim(ax, *values) -> None:
    """Fit a log y axis to the positive finite ``values`` (the measurement, not the
    references drawn beside it), with a margin."""
    v = np.concatenate([np.ravel(np.asarray(x, dtype=float)) for x in values])
    v = v[np.isfinite(v) & (v > 0)]
    if len(v) == 0:
        return
    lo, hi = np.log10(v.min()), np.log10(v.max())
    pad = max(_MARGIN_FRACTION * (hi - lo), _MIN_MARGIN_DECADES)
    ax.set_ylim(10.0 ** (lo - pad), 10.0 ** (hi + pad))


def _uniform_line(ax, result: LocalAnalysis) -> None:
    """The intensity per unit area of a unit-norm mode spread evenly: an extended mode."""
    ax.axhline(1.0 / _area(result), color="0.5", ls=":", lw=1.2, label=_UNIFORM)


@styled
def plot_radial_projection(result: LocalAnalysis, *, ax=None, elastic=None):
    """The radial projection function f(r) per unit area against r, on log-log axes.

    f(r) is basis-free: the mean intensity of the free modes on the annulus at r,
    per unit area (:func:`transfer.radial_profile`). The level ``1/A`` of modes spread
    evenly over the box (area A, less the hole) is drawn for comparison.

    Parameters
    ----------
    result : LocalAnalysis
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    elastic : (ndarray, ndarray), optional
        ``(r, f)`` of an elastic medium (:func:`theory.hole_projection`), both of
        shape (n_r,), drawn as a line.

    Returns
    -------
    matplotlib.axes.Axes
    """
    result = _require(result, "plot_radial_projection")
    (ax,) = subplots(ax)
    prof = result.profile
    ax.loglog(prof.r, _positive(prof.f), MARKERS[0], color=COLORS[0], label="this packing")
    if elastic is not None:
        r_el, f_el = _elastic_pair(elastic, "f")
        if f_el.ndim != 1:
            raise ValueError(f"elastic f must have shape (n_r,), got {f_el.shape}")
        ax.loglog(r_el, _positive(f_el), "k-", lw=1.2, label=_ELASTIC)
    _uniform_line(ax, result)
    _log_ylim(ax, prof.f, 1.0 / _area(result))
    ax.set_xlabel(_r_label(result))
    ax.set_ylabel(f"$f(r)$ {_per_area(result)}")
    ax.set_title(_title(result), loc="left")
    readable_log_ticks(ax)
    place_legend(ax)
    return ax


@styled
def plot_radial_spectrum(
    result: LocalAnalysis, *, ax=None, elastic=None, n_show=None, reference_label=None
):
    """The radial transmission spectrum sigma_k(r) against r, on log-log axes.

    One line per rank k (k = 0 the largest value at each r, as the ``rank`` coordinate
    of ``cut.nc``), coloured along a sequential colour map from the largest rank to the
    smallest; the first, the middle and the last are named in the legend (a colour bar
    would be an axes without an x label). Each value is a
    ratio of root-mean-square displacements per particle, annulus over rim
    (:func:`transfer.radial_spectrum`). Where the values come within a factor 100 of
    the rounding floor (``eps`` times the rim's condition number, relative to the
    largest), the floor is drawn.

    Parameters
    ----------
    result : LocalAnalysis
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    elastic : (ndarray, ndarray), optional
        ``(r, sigma)`` of an elastic medium (:meth:`theory.HoleTransmission.spectrum`):
        r of shape (n_r,), sigma of shape (n_r, n_el) or (n_r,), drawn grey dashed.
    n_show : int, optional
        Draw the ``n_show`` largest ranks only (default all).
    reference_label : str, optional
        The legend's name for ``elastic`` (default the elastic medium's), for another
        reference such as :func:`theory.conformal_hole`.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib as mpl

    result = _require(result, "plot_radial_spectrum")
    spec = result.spectrum
    n_modes = spec.sigma.shape[1]
    if n_show is None:
        n_show = n_modes
    if isinstance(n_show, bool) or not isinstance(n_show, int | np.integer) or n_show < 1:
        raise ValueError(f"n_show must be a positive integer, got {n_show!r}")
    if n_modes == 0:
        raise ValueError("the local cut has no free mode: no spectrum to draw")
    n_show = min(int(n_show), n_modes)
    (ax,) = subplots(ax)
    cmap = mpl.colormaps[_RANK_CMAP]
    shade = np.linspace(0.0, _RANK_CMAP_END, n_show)
    named = sorted({0, (n_show - 1) // 2, n_show - 1})
    sigma = _positive(spec.sigma[:, :n_show])
    for k in range(n_show):
        ax.loglog(
            spec.r,
            sigma[:, k],
            "-",
            marker=MARKERS[0],
            ms=3.0,
            color=cmap(shade[k]),
            label=f"rank $k = {k}$" if k in named else None,
        )
    if elastic is not None:
        r_el, s_el = _elastic_pair(elastic, "sigma")
        s_el = _positive(s_el.reshape(len(r_el), -1))
        for j in range(s_el.shape[1]):
            ax.loglog(
                r_el,
                s_el[:, j],
                "--",
                color="0.55",
                lw=1.0,
                label=(reference_label or _ELASTIC) if j == 0 else None,
            )
    floor = np.finfo(float).eps * spec.rim_cond * _positive(spec.sigma[:, 0])
    shown = [sigma]
    if np.any(sigma < _FLOOR_MARGIN * floor[:, None]):
        ax.loglog(spec.r, floor, "k:", lw=1.2, label="rounding floor")
        shown.append(floor)
    _log_ylim(ax, *shown)
    ax.set_xlabel(_r_label(result))
    ax.set_ylabel(r"$\sigma_k(r)$, annulus over rim")
    ax.set_title(_title(result), loc="left")
    readable_log_ticks(ax)
    # below: the lines cross the whole axes
    place_legend(ax, outside="below", ncols=2)
    return ax


def _check_mode(k, n_modes: int) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= k < n_modes:
        raise ValueError(
            f"mode {k!r} is not a localised mode: the basis has modes 0 to {n_modes - 1}"
        )
    return int(k)


@styled
def plot_localised_modes(result: LocalAnalysis, *, ax=None, modes=None):
    """The intensity per unit area of a few localised-basis modes against r, log y.

    The localised basis orders the free modes by their intensity beyond ``r_far``,
    least first (:func:`transfer.localised_basis`); each is labelled by its dominant
    rim harmonic m. By default four modes are drawn, spread from the most localised
    (mode 0) to the least. ``r_far`` and the level ``1/A`` of a mode spread evenly over
    the box are drawn for comparison.

    Parameters
    ----------
    result : LocalAnalysis
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    modes : sequence of int, optional
        Indices into the basis, 0 the most localised (default: four, evenly spaced
        from the first to the last).

    Returns
    -------
    matplotlib.axes.Axes
    """
    result = _require(result, "plot_localised_modes")
    n_modes = result.profile.mode.shape[1]
    if n_modes == 0:
        raise ValueError("the local cut has no free mode: no localised mode to draw")
    if modes is None:
        modes = np.unique(np.round(np.linspace(0, n_modes - 1, _N_MODES_SHOWN)).astype(int))
    modes = [_check_mode(k, n_modes) for k in np.atleast_1d(np.asarray(modes, dtype=object))]
    if not modes:
        raise ValueError("modes is empty: give at least one localised mode")
    # a legend of several modes and two references finds no free corner among lines
    # that cross the axes: it goes outside
    (ax,) = subplots(ax, legend_outside=True)
    prof, basis = result.profile, result.basis
    for i, k in enumerate(modes):
        ax.semilogy(
            prof.r,
            _positive(prof.mode[:, k]),
            "-",
            marker=MARKERS[i % len(MARKERS)],
            color=COLORS[i % len(COLORS)],
            label=f"mode {k}: $m = {int(basis.harmonic[k])}$",
        )
    _uniform_line(ax, result)
    ax.axvline(basis.r_far, color="0.5", ls="--", lw=1.0, label=r"$r_\mathrm{far}$")
    ax.set_xlabel(_r_label(result))
    ax.set_ylabel(rf"$|\mathbf{{u}}|^2$ {_per_area(result)}")
    ax.set_title(
        rf"least intensity at $r \geq r_\mathrm{{far}} = {basis.r_far:.3g}$ first",
        loc="left",
    )
    readable_log_ticks(ax)
    place_legend(ax, outside=True)
    return ax


def _check_range(fit_range, result: LocalAnalysis) -> tuple[float, float]:
    if fit_range is None:
        try:
            return default_fit_range(_inner_radius(result), _half_box(result))
        except ValueError:
            # a box too small for a range past the rim: nothing is fitted, the title says so
            return _inner_radius(result), _inner_radius(result)
    try:
        lo, hi = (float(v) for v in fit_range)
    except (TypeError, ValueError):
        raise ValueError(f"fit_range must be (r_min, r_max), got {fit_range!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"fit_range needs finite r_min < r_max, got ({lo:g}, {hi:g})")
    return lo, hi


@styled
def plot_mode_decay(result: LocalAnalysis, *, ax=None, fit_range=None):
    """Each localised mode's power-law exponent alpha against its dominant rim harmonic m.

    The analogue of the strip's kappa_p against p: the intensity per unit area of each
    localised-basis mode is fitted by ``|u|^2 ~ r^-alpha`` over ``fit_range``
    (:func:`transfer.fit_decay_laws`). One realisation has no errors to weigh a misfit
    by, so there is no verdict (``"unknown"``) and the error bars are standard errors
    from the residuals. The elastic medium's far field of harmonic m, ``|u| ~
    r^-(m-1)`` (``r^-1`` for m = 0, ``ln r`` for m = 1), gives ``alpha = 2(m - 1)``
    for m >= 1 and 2 for m = 0 (:func:`theory.hole_decay_exponent`). A finite mode
    (intensity below ``FINITE_FLOOR**2`` of its largest on an annulus of the range:
    zero up to rounding, :data:`transfer.FINITE_FLOOR`) has no exponent and is left
    out, and counted in the legend. When the range holds fewer than three annuli, no
    mode is fitted and the title says so.

    Parameters
    ----------
    result : LocalAnalysis
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    fit_range : (float, float), optional
        ``(r_min, r_max)`` in largest radii (default :func:`transfer.default_fit_range`
        of the hole's radius and half the box).

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.ticker import MaxNLocator

    result = _require(result, "plot_mode_decay")
    lo, hi = _check_range(fit_range, result)
    (ax,) = subplots(ax)
    prof, basis = result.profile, result.basis
    r = prof.r
    in_range = int(np.count_nonzero((r >= lo) & (r <= hi)))
    m_all = basis.harmonic.astype(int)
    m, alpha, err = [], [], []
    n_finite = 0
    if in_range >= _MIN_FIT_POINTS:
        inside = (r >= lo) & (r <= hi)
        for k in range(prof.mode.shape[1]):
            y = prof.mode[:, k]
            # a finite mode: zero up to rounding on an annulus of the range (an
            # intensity, so the strip's amplitude floor squared); its "decay" there
            # is the cliff down to rounding, not a law
            if y[inside].min() <= FINITE_FLOOR**2 * y.max():
                n_finite += 1
                continue
            fit = fit_decay_laws(r, y, r_min=max(lo, r[0]), r_max=min(hi, r[-1]))
            m.append(m_all[k])
            alpha.append(fit.alpha)
            err.append(fit.alpha_stderr)
    if m:
        left_out = f" ({n_finite} finite left out)" if n_finite else ""
        ax.errorbar(
            m,
            alpha,
            yerr=err,
            fmt=MARKERS[0],
            color=COLORS[0],
            mfc="none",
            mew=1.3,
            label=f"localised basis{left_out}",
        )
    top = int(max(m_all.max(initial=0), 2))
    ms = np.arange(1, top + 1)
    ax.plot(ms, 2.0 * (ms - 1), "k--", lw=1.2, label=rf"{_ELASTIC}, $\alpha = 2(m - 1)$")
    ax.plot([0], [2.0], "k", ls="", marker="_", ms=14, mew=1.6, label=rf"{_ELASTIC}, $m = 0$")
    ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("dominant rim harmonic $m$")
    ax.set_ylabel(r"exponent $\alpha$ of $|\mathbf{u}|^2 \propto r^{-\alpha}$")
    where = rf"${lo:.3g} \leq r \leq {hi:.3g}$"
    if in_range < _MIN_FIT_POINTS:
        held = f"{in_range} annul{'us' if in_range == 1 else 'i'}"
        ax.set_title(f"no fit: {where} holds {held} ({_MIN_FIT_POINTS} needed)", loc="left")
    else:
        ax.set_title(f"fit over {where}, one packing (no verdict)", loc="left")
    place_legend(ax)
    return ax


@styled
def plot_annulus_counts(result: LocalAnalysis, *, ax=None):
    """Free modes of annuli cut out on their own against the whole cut system's.

    Each annulus, both circles free, has ``2 M_a - N_a - 3`` free modes besides its
    rigid motions (:func:`transfer.annulus_counts`), many more than the whole cut
    system: counting per annulus (the strip argument) does not bound the whole. The
    horizontal bars are the annuli's widths.

    Parameters
    ----------
    result : LocalAnalysis
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
    """
    result = _require(result, "plot_annulus_counts")
    (ax,) = subplots(ax)
    c = result.counts
    if len(c.edges) < 2:
        # the system is too small for one counted annulus between the rim and half the box
        ax.axhline(c.whole, color=COLORS[1], lw=1.6, label=f"whole cut system ({c.whole})")
        ax.set_xlabel(_r_label(result))
        ax.set_ylabel("free modes")
        ax.set_title("no counted annulus fits between the rim and half the box", loc="left")
        place_legend(ax)
        return ax
    mid = 0.5 * (c.edges[1:] + c.edges[:-1])
    half = 0.5 * np.diff(c.edges)
    ax.errorbar(
        mid,
        c.free,
        xerr=half,
        fmt=MARKERS[1],
        color=COLORS[0],
        label=r"annulus on its own, $2M_a - N_a - 3$",
    )
    ax.axhline(c.whole, color=COLORS[1], lw=1.6, label=f"whole cut system ({c.whole})")
    span = c.edges[-1] - c.edges[0]
    ax.set_xlim(c.edges[0] - _X_PAD * span, c.edges[-1] + _X_PAD * span)
    # headroom above the counts: room for the legend inside
    ax.set_ylim(0, _HEADROOM * max(int(c.free.max(initial=0)), c.whole, 1))
    ax.set_xlabel(_r_label(result))
    ax.set_ylabel("free modes")
    width = float(np.diff(c.edges[:2])[0])
    ax.set_title(f"annuli {width:.3g} wide (bars: each annulus' extent)", loc="left")
    place_legend(ax)
    return ax


@styled
def plot_local_cut(result: LocalAnalysis, *, axes=None, mode=0):
    """The cut packing about its centre, one localised mode's magnitude as colour.

    Left, the periodic box centred on the cut: the remaining particles as disks (dots
    for a network without radii) coloured by the magnitude ``|u_i|`` of localised mode
    ``mode`` on a log scale spanning at most four decades, the rim (particles that lost
    a bond) outlined, the hole dashed or the cut bonds in black, the particles removed
    and the rattlers pale (rattlers crossed). Right, the same magnitudes against the
    distance r from the centre, in the same colours: the picture's colour scale.

    Parameters
    ----------
    result : LocalAnalysis
    axes : sequence of 2 matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    mode : int
        The localised mode shown (0: the most localised).

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (2,)
    """
    from matplotlib.colors import LogNorm

    result = _require(result, "plot_local_cut")
    basis = result.basis
    k = _check_mode(mode, basis.Z.shape[1])
    ax, bx = subplots(axes, ncols=2, panel=(5.6, 5.2))
    amp = np.hypot(basis.Z[0::2, k], basis.Z[1::2, k])
    top = float(amp.max())
    norm = LogNorm(vmin=max(float(amp.min()), top * 10.0**-_FIELD_DECADES), vmax=top)
    norm.clip = True  # below the scale's floor: its lowest colour
    _cut_picture(ax, result, amp, norm)
    m = int(basis.harmonic[k])
    ax.set_title(_title(result), loc="left")
    # the magnitudes in the picture's colours: this panel is its colour scale
    bx.scatter(result.cut.radius, amp, c=amp, s=12, cmap=_FIELD_CMAP, norm=norm, edgecolors="none")
    bx.set_yscale("log")
    R = _inner_radius(result)
    if R > 0:
        bx.axvline(R, color="k", ls="--", lw=1.2)
    bx.set_xlabel(_r_label(result))
    bx.set_ylabel(r"$|\mathbf{u}_i|$ (unit-norm mode)")
    bx.set_title(f"mode {k}, $m = {m}$ (the picture's colour scale)", loc="left")
    readable_log_ticks(bx)
    return np.array([ax, bx])


def _cut_picture(ax, result: LocalAnalysis, amp: np.ndarray, norm) -> None:
    """The left panel of :func:`plot_local_cut`, its legend below."""
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    cut = result.cut
    net = cut.network
    box, centre, pos = net.box_length, cut.centre, cut.position
    # pale: every particle that is not part of the cut system (removed, or a rattler)
    pale = np.setdiff1d(np.arange(net.n_nodes), cut.particles)
    gone = np.setdiff1d(net.backbone, cut.particles)
    rattler = np.setdiff1d(np.arange(net.n_nodes), net.backbone)
    rim = cut.particles[cut.rim]
    handles = []
    if net.radius is not None:

        def disks(idx, **kw):
            d = 2 * net.radius[idx]
            coll = EllipseCollection(
                d, d, 0, units="xy", offsets=pos[idx], offset_transform=ax.transData, **kw
            )
            return ax.add_collection(coll)

        disks(cut.particles, array=amp, cmap=_FIELD_CMAP, norm=norm, edgecolors="none")
        if len(pale):
            disks(pale, facecolors="0.9", edgecolors="0.6", linewidths=0.4)
        disks(rim, facecolors="none", edgecolors=COLORS[1], linewidths=1.4)
    else:
        ax.scatter(*pos[cut.particles].T, c=amp, cmap=_FIELD_CMAP, norm=norm, s=10)
        if len(pale):
            ax.scatter(*pos[pale].T, color="0.8", s=6)
        ax.scatter(*pos[rim].T, s=22, fc="none", ec=COLORS[1], lw=1.2)
    if len(gone):
        handles.append(_proxy("o", "0.9", "0.6", "removed"))
    handles.append(_proxy("o", "none", COLORS[1], "rim"))
    if len(rattler):
        ax.scatter(*pos[rattler].T, marker="x", color="0.4", s=12, linewidths=0.8)
        handles.append(Line2D([], [], ls="", marker="x", color="0.4", ms=6, label="rattler"))
    if cut.kind == "hole":
        R = _inner_radius(result)
        ax.add_patch(Circle(centre, R, fill=False, ls="--", color="k", lw=1.4))
        handles.append(Line2D([], [], color="k", ls="--", label=f"hole, $R = {R:.3g}$"))
    else:
        i = net.bond_i[cut.cut]
        seg = np.stack([pos[i], pos[i] + net.bond_vectors(cut.cut)], axis=1)
        ax.add_collection(LineCollection(seg, colors="k", linewidths=3.0, capstyle="round"))
        handles.append(Line2D([], [], color="k", lw=3.0, label="cut bond"))
    ax.set_xlim(centre[0] - box[0] / 2, centre[0] + box[0] / 2)
    ax.set_ylim(centre[1] - box[1] / 2, centre[1] + box[1] / 2)
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("$x$", _unit(result)))
    ax.set_ylabel(length_label("$y$", _unit(result)))
    # below the axes: the picture is full
    place_legend(ax, outside="below", handles=handles, ncols=2)


def _proxy(marker: str, face: str, edge: str, label: str):
    """A legend entry for a collection (whose own entry would show one ellipse)."""
    from matplotlib.lines import Line2D

    return Line2D([], [], ls="", marker=marker, mfc=face, mec=edge, ms=8, mew=1.2, label=label)
