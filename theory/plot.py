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
    N_MODES_PAPER,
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
# the mid-line curve is drawn from 3 modes to this multiple of the most modes shown
_N_MODES_RANGE = 3
# points of the mid-line curve
_N_MIDLINE = 80


def _tangent_n_modes(a: float) -> float:
    """The real ``n_modes`` where the local exponent is -0.4 (bisection; it falls with n_modes)."""
    lo, hi = 1.0, 1e3
    for _ in range(80):
        mid = np.sqrt(lo * hi)
        if midline_local_exponent(mid, a=a) > _SUSSMAN_EXPONENT:
            lo = mid
        else:
            hi = mid
    return float(np.sqrt(lo * hi))


def _profiles(ax, n_modes, a: float, profiles: Sequence[ProfileData]) -> None:
    xs = np.linspace(-0.5, 0.5, 801)
    for i, n in enumerate(map(int, n_modes)):
        ax.semilogy(
            xs,
            projection_function(xs, n_modes=n, a=a),
            color=COLORS[i % len(COLORS)],
            label=rf"{n} modes ($N = {n**2}$)",
        )
    for j, prof in enumerate(profiles):
        ax.semilogy(
            prof.x_over_W,
            prof.f_times_W,
            MARKERS[j % len(MARKERS)],
            mfc="none",
            mew=1.3,
            color=COLORS[(len(n_modes) + j) % len(COLORS)],
            label=prof.label,
        )
    ax.set_xlabel(r"$x / W$ (from the mid-line)")
    ax.set_ylabel(r"projection function $f(x)\,W$")
    ax.set_xlim(-0.5, 0.5)
    ax.set_title(rf"projection function, $a = {a:g}$", loc="left")


def _midline(ax, n_modes, a: float, midlines: Sequence[MidlineData], n_colours: int) -> None:
    # the theory lives at integer n_modes, N = n_modes^2: exact points, log-spaced, make a
    # smooth curve (rounding N to the nearest n_modes instead would draw steps)
    shown = [int(n) for n in n_modes]
    n_top = _N_MODES_RANGE * max(100, max(shown))
    n_dense = np.unique(np.geomspace(3, n_top, _N_MIDLINE).astype(int))
    f0 = np.array([projection_midline(n_modes=int(n), a=a) for n in n_dense])
    N = n_dense.astype(float) ** 2
    ax.loglog(N, f0, "k-", label=rf"theory, $a = {a:g}$")
    ax.loglog(
        [n**2 for n in shown],
        [projection_midline(n_modes=n, a=a) for n in shown],
        "o",
        color="k",
        ms=6,
        label="the mode counts at left",
    )
    lim = projection_midline_limit(a=a)
    ax.loglog(N, lim / np.sqrt(N), "--", color=COLORS[0], lw=1.2, label=r"$(\pi^2/2a)\,N^{-1/2}$")
    n_t = max(round(_tangent_n_modes(a)), 1)  # 15 at a = 0.6
    f_t = projection_midline(n_modes=n_t, a=a)
    ax.loglog(
        N,
        f_t * (N / n_t**2) ** _SUSSMAN_EXPONENT,
        ":",
        color=COLORS[1],
        lw=1.6,
        label=rf"$N^{{-0.4}}$ (Sussman et al.), at {n_t} modes",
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
    ax.set_xlabel(r"particles $N = n^2$ ($n$ free modes)")
    ax.set_ylabel(r"mid-line value $f(0)\,W$")
    ax.set_title("at the mid-line", loc="left")
    readable_log_ticks(ax)


@styled
def plot_theory(
    *,
    n_modes: Sequence[int] = N_MODES_PAPER,
    a: float = A_PAPER,
    profiles: Sequence[ProfileData] = (),
    midlines: Sequence[MidlineData] = (),
    ax=None,
    midline_ax=None,
):
    """Theory curves ``f(x) W`` against ``x/W`` and the mid-line ``f(0) W`` against N.

    Parameters
    ----------
    n_modes : sequence of int, optional
        Numbers of free modes of the theory curves, one curve each. Default the
        paper's 9, 17, 33, 91 (:data:`~theory.projection.N_MODES_PAPER`).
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
    _profiles(ax, n_modes, a, profiles)
    if midline_ax is not None:
        _midline(midline_ax, n_modes, a, midlines, len(n_modes) + len(profiles))
        place_legend(midline_ax)
    place_legend(ax)
    return ax
