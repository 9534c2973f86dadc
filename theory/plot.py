"""The theory figure (the paper's figure 8): the projection function and its mid-line
value against N, with measured and reference data beside them."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from packings._support.style import (
    COLORS,
    MARKERS,
    place_legend,
    readable_log_ticks,
    styled,
    subplots,
)

from .projection import (
    A_PAPER,
    M_PAPER,
    midline_local_exponent,
    projection_function,
    projection_midline,
    projection_midline_limit,
)
from .reference import MidlineData, ProfileData

__all__ = ["plot_theory"]

# Sussman et al.'s power law, drawn as a slope through the theory where its
# local exponent is -0.4 (no numbers of theirs are shipped)
_SUSSMAN_EXPONENT = -0.4
# the mid-line curve is drawn from m = 3 to this multiple of the largest m shown
_M_RANGE = 3
# points of the mid-line curve
_N_MIDLINE = 80


def _tangent_m(a: float) -> float:
    """The real ``m`` where the local exponent is -0.4 (bisection; it falls with m)."""
    lo, hi = 1.0, 1e3
    for _ in range(80):
        mid = np.sqrt(lo * hi)
        if midline_local_exponent(mid, a=a) > _SUSSMAN_EXPONENT:
            lo = mid
        else:
            hi = mid
    return float(np.sqrt(lo * hi))


def _profiles(ax, m_values, a: float, profiles: Sequence[ProfileData]) -> None:
    xs = np.linspace(-0.5, 0.5, 801)
    for i, m in enumerate(m_values):
        ax.semilogy(
            xs,
            projection_function(xs, m=int(m), a=a),
            color=COLORS[i % len(COLORS)],
            label=rf"$m = {m}$ ($N = {int(m) ** 2}$)",
        )
    for j, prof in enumerate(profiles):
        ax.semilogy(
            prof.x_over_W,
            prof.f_times_W,
            MARKERS[j % len(MARKERS)],
            mfc="none",
            mew=1.3,
            color=COLORS[(len(m_values) + j) % len(COLORS)],
            label=prof.label,
        )
    ax.set_xlabel(r"$x / W$ (from the mid-line)")
    ax.set_ylabel(r"projection function $f(x)\,W$")
    ax.set_xlim(-0.5, 0.5)
    ax.set_title(rf"projection function, $a = {a:g}$", loc="left")


def _midline(ax, m_values, a: float, midlines: Sequence[MidlineData], n_colours: int) -> None:
    # the theory lives at integer m, N = m^2: exact points, log-spaced, make a smooth curve
    # (rounding N to the nearest m instead would draw steps)
    m_top = _M_RANGE * max(100, max(int(m) for m in m_values))
    m_dense = np.unique(np.geomspace(3, m_top, _N_MIDLINE).astype(int))
    f0 = np.array([projection_midline(m=int(m), a=a) for m in m_dense])
    N = m_dense.astype(float) ** 2
    ax.loglog(N, f0, "k-", label=rf"theory, $a = {a:g}$")
    ax.loglog(
        [int(m) ** 2 for m in m_values],
        [projection_midline(m=int(m), a=a) for m in m_values],
        "o",
        color="k",
        ms=6,
        label=r"the $m$ at left",
    )
    lim = projection_midline_limit(a=a)
    ax.loglog(N, lim / np.sqrt(N), "--", color=COLORS[0], lw=1.2, label=r"$(\pi^2/2a)\,N^{-1/2}$")
    mt = max(round(_tangent_m(a)), 1)  # 15 at a = 0.6
    f_t = projection_midline(m=mt, a=a)
    ax.loglog(
        N,
        f_t * (N / mt**2) ** _SUSSMAN_EXPONENT,
        ":",
        color=COLORS[1],
        lw=1.6,
        label=rf"$N^{{-0.4}}$ (Sussman et al.), at $m = {mt}$",
    )
    for j, mid in enumerate(midlines):
        ax.loglog(
            mid.N,
            mid.f0_times_W,
            MARKERS[(j + 1) % len(MARKERS)],
            mfc="none",
            mew=1.3,
            color=COLORS[(n_colours + j) % len(COLORS)],
            label=mid.label,
        )
    ax.set_xlabel(r"particles $N = m^2$")
    ax.set_ylabel(r"mid-line value $f(0)\,W$")
    ax.set_title("at the mid-line", loc="left")
    readable_log_ticks(ax)


@styled
def plot_theory(
    *,
    m_values: Sequence[int] = M_PAPER,
    a: float = A_PAPER,
    profiles: Sequence[ProfileData] = (),
    midlines: Sequence[MidlineData] = (),
    ax=None,
    midline_ax=None,
):
    """Theory curves ``f(x) W`` against ``x/W`` and the mid-line ``f(0) W`` against N.

    Parameters
    ----------
    m_values : sequence of int, optional
        Mode counts of the theory curves. Default the paper's 9, 17, 33, 91
        (:data:`~theory.projection.M_PAPER`).
    a : float, optional
        Decay constant of the theory: mode ``p`` decays over ``W / (p a)``. Default
        :data:`~theory.projection.A_PAPER`.
    profiles : sequence of ProfileData, optional
        Measured or reference profiles, drawn as markers beside the curves.
    midlines : sequence of MidlineData, optional
        Measured or reference ``f(0) W`` against ``N``, drawn beside the mid-line theory.
    ax : matplotlib.axes.Axes, optional
        Where to draw the profiles (default: the left panel of a new figure of two).
    midline_ax : matplotlib.axes.Axes, optional
        Where to draw the mid-line value against N (default: the right panel of
        the new figure; when ``ax`` is given and this is not, it is not drawn).

    Returns
    -------
    matplotlib.axes.Axes
        The profiles' axes (the mid-line panel is its figure's other axes).
    """
    if ax is None:
        ax, new_mid = subplots(ncols=2, panel=(5.6, 4.4))
        midline_ax = new_mid if midline_ax is None else midline_ax
    _profiles(ax, m_values, a, profiles)
    if midline_ax is not None:
        _midline(midline_ax, m_values, a, midlines, len(m_values) + len(profiles))
        place_legend(midline_ax)
    place_legend(ax)
    return ax
