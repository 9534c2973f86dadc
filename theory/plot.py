"""The theory figure (the paper's figure 8, left panel), with measured and reference data."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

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


def plot_theory(
    *,
    m_values: Sequence[int] = M_PAPER,
    a: float = A_PAPER,
    profiles: Sequence[ProfileData] = (),
    midlines: Sequence[MidlineData] = (),
    ax=None,
):
    """Theory curves ``f(x) W`` against ``x/W``, data beside them, and the mid-line inset.

    Parameters
    ----------
    m_values : sequence of int, optional
        Mode counts of the theory curves. Default the paper's 9, 17, 33, 91
        (:data:`~theory.projection.M_PAPER`).
    a : float, optional
        Decay constant of the theory: mode ``p`` decays over ``W / (p a)``. Default
        :data:`~theory.projection.A_PAPER`.
    profiles : sequence of ProfileData, optional
        Measured or reference profiles, drawn as markers.
    midlines : sequence of MidlineData, optional
        Measured or reference ``f(0) W`` against ``N``, drawn in the inset.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure); the inset is placed inside it.

    Returns
    -------
    matplotlib.axes.Axes
        The main axes (the inset is its child).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 5.0))
    xs = np.linspace(-0.5, 0.5, 801)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, m in enumerate(m_values):
        ax.semilogy(
            xs,
            projection_function(xs, m=int(m), a=a),
            color=colors[i % len(colors)],
            label=f"m = {m} (N = {int(m) ** 2})",
        )
    for j, prof in enumerate(profiles):
        ax.semilogy(
            prof.x_over_W,
            prof.f_times_W,
            "o",
            ms=3.5,
            mfc="none",
            color=colors[(len(m_values) + j) % len(colors)],
            label=prof.label,
        )
    ax.set_xlabel("x / W (from the mid-line)")
    ax.set_ylabel("f(x) W")
    ax.set_xlim(-0.5, 0.5)
    ax.set_title(f"projection function, a = {a:g}", fontsize=10)
    ax.legend(loc="lower left", fontsize=7)

    ins = ax.inset_axes((0.3, 0.56, 0.4, 0.4))
    m_dense = np.unique(np.geomspace(3, max(300, 3 * max(m_values)), 80).astype(int))
    f0 = np.array([projection_midline(m=int(m), a=a) for m in m_dense])
    N = m_dense.astype(float) ** 2
    ins.loglog(N, f0, "k-", lw=1, label="theory")
    ins.loglog(
        [int(m) ** 2 for m in m_values],
        [projection_midline(m=int(m), a=a) for m in m_values],
        "ko",
        ms=3,
    )
    lim = projection_midline_limit(a=a)
    ins.loglog(N, lim / np.sqrt(N), "k--", lw=0.8, label=r"$(\pi^2/2a)\,N^{-1/2}$")
    mt = max(round(_tangent_m(a)), 1)  # 15 at a = 0.6
    f_t = projection_midline(m=mt, a=a)
    ins.loglog(
        N,
        f_t * (N / mt**2) ** _SUSSMAN_EXPONENT,
        "k:",
        lw=0.8,
        label=rf"$N^{{-0.4}}$ (Sussman et al.), through m = {mt}",
    )
    for j, mid in enumerate(midlines):
        ins.loglog(
            mid.N,
            mid.f0_times_W,
            "s",
            ms=3,
            mfc="none",
            color=colors[(len(m_values) + len(profiles) + j) % len(colors)],
            label=mid.label,
        )
    ins.set_xlabel("N", fontsize=7)
    ins.set_ylabel("f(0) W", fontsize=7)
    ins.tick_params(labelsize=6)
    ins.legend(fontsize=5.5, loc="upper right")
    return ax
