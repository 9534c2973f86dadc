"""Theory against measurement: fit ``a`` to a projection profile, set it against chi W.

If mode ``p`` decays over ``W / (p a)`` (the theory's picture), the decay rates of
the pessimistic basis are ``kappa_p = p a / W``: the ``a`` fitted to the
basis-free projection profile and the ``chi W`` fitted to the ``kappa_p`` of the
same packings measure the same number. :func:`compare_a_chi` reports by how
many combined standard errors they differ.

A system of depth ``D != W`` has, with the same ``kappa_p = p a / W``,
``f(x) = (1/n_modes) sum_p kappa_p e^{2 kappa_p x} / sinh(kappa_p D)``: the square
formula with ``W -> D`` and ``a -> a D / W``, which is how it is fitted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .projection import (
    A_PAPER,
    midline_local_exponent,
    midline_secant_exponent,
    projection_function,
    projection_midline,
    projection_midline_limit,
)

__all__ = [
    "AChiComparison",
    "ProjectionFit",
    "TheoryRow",
    "compare_a_chi",
    "fit_projection",
    "format_theory_table",
    "theory_table",
    "theory_table_csv",
]

# Gauss-Legendre nodes per bin for bin averages: exact for polynomials of degree
# 31; f varies over a bin at most like e^{2 Q a dx / W}, and with Q a dx / W < 5
# the 16-point rule is exact to rounding
_GL_NODES = 16


@dataclass(frozen=True)
class ProjectionFit:
    """``a`` fitted to a measured projection profile.

    Attributes
    ----------
    a : float
    a_stderr : float
        From the Jacobian: ``s^2 / (J^T J)`` with ``s^2`` the residual variance
        (unweighted fit: equal errors on every point assumed), or ``1 / (J^T J)``
        for residuals weighted by a given sigma (absolute errors).
    n_modes : int
        Number of free modes of the model.
    W : float
    depth : float
    n_points : int
    rms_residual : float
        Root-mean-square of ``(model - f) W`` (dimensionless).
    """

    a: float
    a_stderr: float
    n_modes: int
    W: float
    depth: float
    n_points: int
    rms_residual: float


def _bin_model(edges: np.ndarray, *, n_modes: int, depth: float, a_eff: float) -> np.ndarray:
    """Bin averages of ``f`` (square formula, width ``depth``, constant ``a_eff``)."""
    t, w = np.polynomial.legendre.leggauss(_GL_NODES)
    lo, hi = edges[:-1, None], edges[1:, None]
    nodes = 0.5 * (lo + hi) + 0.5 * (hi - lo) * t  # (B, G)
    nodes = np.clip(nodes, -0.5 * depth, 0.5 * depth)
    return projection_function(nodes, n_modes=n_modes, W=depth, a=a_eff) @ w / 2.0


def fit_projection(
    x: np.ndarray,
    f: np.ndarray,
    *,
    n_modes: int,
    W: float,
    depth: float | None = None,
    edges: np.ndarray | None = None,
    sigma: np.ndarray | None = None,
    a0: float = A_PAPER,
) -> ProjectionFit:
    """Least-squares fit of ``a`` in the theory's ``f(x)`` to a measured profile.

    Parameters
    ----------
    x : ndarray, shape (B,)
        Bin centres measured from the mid-line (ignored for the model when ``edges``
        is given).
    f : ndarray, shape (B,)
        Measured profile (1/length), e.g. ``transfer.ProjectionProfile.f``.
    n_modes : int
        Number of free modes the profile averages over.
    W : float
        Width (the period along the faces); ``kappa_p = p a / W``.
    depth : float, optional
        Depth of the system (default ``W``); the profile spans ``[-depth/2, depth/2]``.
    edges : ndarray, shape (B + 1,), optional
        Bin edges: the model is then the bin average of ``f`` (Gauss-Legendre),
        as the measured histogram is.
    sigma : ndarray, shape (B,), optional
        Standard errors of ``f``: weighted residuals and an absolute error on ``a``.
    a0 : float, optional
        Starting value of ``a``. Default :data:`~theory.projection.A_PAPER`.

    Returns
    -------
    ProjectionFit
        The fitted ``a``, its standard error and the rms residual.

    Raises
    ------
    ValueError
        On mismatched shapes, non-finite data or fewer than two points.
    """
    from scipy.optimize import least_squares  # here: keeps ``import theory`` light

    x, f = np.asarray(x, float), np.asarray(f, float)
    depth = float(W if depth is None else depth)
    if x.shape != f.shape or x.ndim != 1:
        raise ValueError(f"x and f must be 1-d of one shape, got {x.shape} and {f.shape}")
    if len(x) < 2:
        raise ValueError(f"a fit with an error bar needs >= 2 points, got {len(x)}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(f))):
        raise ValueError("x and f must be finite")
    if edges is not None:
        edges = np.asarray(edges, float)
        if edges.shape != (len(x) + 1,) or np.any(np.diff(edges) <= 0):
            raise ValueError(f"edges must be increasing with shape ({len(x) + 1},)")
    # unweighted residuals in units of 1/W (equal errors assumed); else in sigmas
    weight = np.full_like(f, W) if sigma is None else 1.0 / np.asarray(sigma, float)
    if weight.shape != f.shape or not np.all(np.isfinite(weight) & (weight > 0)):
        raise ValueError("sigma must be positive and finite, one per point")
    scale = depth / W  # a_eff = a D / W

    def model(a: float) -> np.ndarray:
        if edges is not None:
            return _bin_model(edges, n_modes=n_modes, depth=depth, a_eff=a * scale)
        return projection_function(x, n_modes=n_modes, W=depth, a=a * scale)

    def resid(theta: np.ndarray) -> np.ndarray:
        return (model(theta[0]) - f) * weight

    res = least_squares(
        resid,
        x0=[min(max(a0, 1e-3), 9.0 / scale)],
        bounds=([1e-6], [10.0 / scale]),
        jac="3-point",
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    jtj = float(res.jac[:, 0] @ res.jac[:, 0])
    rss = float(res.fun @ res.fun)
    var = (1.0 if sigma is not None else rss / (len(x) - 1)) / jtj
    rms = float(np.sqrt(np.mean(((model(res.x[0]) - f) * W) ** 2)))
    return ProjectionFit(
        a=float(res.x[0]),
        a_stderr=math.sqrt(var),
        n_modes=int(n_modes),
        W=float(W),
        depth=depth,
        n_points=len(x),
        rms_residual=rms,
    )


@dataclass(frozen=True)
class AChiComparison:
    """``a`` from the projection profile against ``chi W`` from the decay rates.

    Attributes
    ----------
    a, a_stderr : float
    chi_W, chi_W_stderr : float
    difference : float
        ``a - chi W``.
    combined_stderr : float
        ``sqrt(a_stderr^2 + chi_W_stderr^2)`` (independent estimates).
    n_sigma : float
        ``difference / combined_stderr``.
    """

    a: float
    a_stderr: float
    chi_W: float
    chi_W_stderr: float
    difference: float
    combined_stderr: float
    n_sigma: float

    def summary(self) -> str:
        """One line: both values, the difference and its significance."""
        return (
            f"a = {self.a:.4f} +- {self.a_stderr:.4f} (projection), "
            f"chi W = {self.chi_W:.4f} +- {self.chi_W_stderr:.4f} (decay rates): "
            f"differ by {self.difference:+.4f} = {self.n_sigma:+.2f} combined sigma"
        )


def compare_a_chi(fit: ProjectionFit, *, chi: float, chi_stderr: float) -> AChiComparison:
    """Set the fitted ``a`` against ``chi W`` (``chi`` and its error in 1/length,
    e.g. the slope of ``transfer.chi_fit``).

    Parameters
    ----------
    fit : ProjectionFit
        ``a`` fitted to the projection profile (:func:`fit_projection`); its ``W``
        makes ``chi`` dimensionless.
    chi : float
        Slope of ``kappa = chi p + kappa_0`` fitted to the decay rates (1/length).
    chi_stderr : float
        Standard error of ``chi`` (1/length).

    Returns
    -------
    AChiComparison
        Both values, their difference and its size in combined standard errors.
    """
    chi_W, chi_W_se = chi * fit.W, chi_stderr * fit.W
    comb = math.hypot(fit.a_stderr, chi_W_se)
    diff = fit.a - chi_W
    return AChiComparison(
        a=fit.a,
        a_stderr=fit.a_stderr,
        chi_W=chi_W,
        chi_W_stderr=chi_W_se,
        difference=diff,
        combined_stderr=comb,
        n_sigma=diff / comb if comb > 0 else math.copysign(math.inf, diff),
    )


@dataclass(frozen=True)
class TheoryRow:
    """One mode count of :func:`theory_table`.

    Attributes
    ----------
    n_modes : int
        Number of free modes.
    N : int
        ``n_modes^2``, the paper's particle number for ``n_modes`` modes.
    f0_W : float
        ``f(0) W``.
    n_modes_f0_W : float
        ``n_modes f(0) W`` (tends to ``pi^2/(2a)``).
    local_exponent : float
        ``d ln f(0) / d ln N`` (:func:`theory.projection.midline_local_exponent`).
    """

    n_modes: int
    N: int
    f0_W: float
    n_modes_f0_W: float
    local_exponent: float


def theory_table(n_modes, *, a: float = A_PAPER) -> list[TheoryRow]:
    """The theory's mid-line numbers, one row per number of modes.

    Each row holds ``N = n_modes^2``, ``f(0) W``, ``n_modes f(0) W`` and the local
    exponent.

    Parameters
    ----------
    n_modes : iterable of int
        Numbers of free modes, each ``>= 1``: one row each.
    a : float, optional
        Decay constant of the theory: mode ``p`` decays over ``W / (p a)``. Default
        :data:`~theory.projection.A_PAPER`.

    Returns
    -------
    list of TheoryRow
        One row per number of modes, in the order given.
    """
    rows = []
    for n in map(int, n_modes):
        f0 = projection_midline(n_modes=n, a=a)
        rows.append(TheoryRow(n, n**2, f0, n * f0, midline_local_exponent(n, a=a)))
    return rows


def format_theory_table(rows, *, a: float = A_PAPER) -> str:
    """The rows of :func:`theory_table` as aligned text, with the limit of
    ``n_modes f(0) W`` for many modes and the mean exponent over the rows' range.

    Parameters
    ----------
    rows : sequence of TheoryRow
        The rows of :func:`theory_table`.
    a : float, optional
        Decay constant the rows were computed with (for the title and the limits).
        Default :data:`~theory.projection.A_PAPER`.

    Returns
    -------
    str
        The table, lines joined by newlines (no trailing newline).
    """
    lines = [f"projection function at the mid-line, a = {a:g}"]
    head = f"{'n_modes':>7} {'N':>9} {'f(0) W':>12} {'n_modes f(0) W':>14} {'dlnf0/dlnN':>11}"
    lines.append(head)
    for r in rows:
        lines.append(
            f"{r.n_modes:>7d} {r.N:>9d} {r.f0_W:>12.6f} {r.n_modes_f0_W:>14.6f} "
            f"{r.local_exponent:>11.4f}"
        )
    lines.append(
        f"n_modes f(0) W -> {projection_midline_limit(a=a):.10g} (odd n_modes), "
        f"{projection_midline_limit(a=a, parity='even'):.10g} (even n_modes); "
        f"continuum pi^2/(2a) = {math.pi**2 / (2 * a):.10g}"
    )
    ns = sorted(r.n_modes for r in rows)
    if len(ns) >= 2 and ns[0] < ns[-1]:
        lines.append(
            f"mean exponent over N = {ns[0] ** 2}..{ns[-1] ** 2}: "
            f"{midline_secant_exponent(ns[0], ns[-1], a=a):.4f} (asymptote -0.5)"
        )
    return "\n".join(lines)


def theory_table_csv(rows, *, a: float = A_PAPER) -> str:
    """The rows of :func:`theory_table` as CSV, one line per number of modes.

    The header is ``n_modes,N,f0_times_W,n_modes_f0_times_W,local_exponent,a``.

    Parameters
    ----------
    rows : sequence of TheoryRow
        The rows of :func:`theory_table`.
    a : float, optional
        Decay constant the rows were computed with (written in the ``a`` column).
        Default :data:`~theory.projection.A_PAPER`.

    Returns
    -------
    str
        Header line and one line per row, each ending in a newline.
    """
    return "n_modes,N,f0_times_W,n_modes_f0_times_W,local_exponent,a\n" + "".join(
        f"{r.n_modes},{r.N},{r.f0_W!r},{r.n_modes_f0_W!r},{r.local_exponent!r},{a!r}\n"
        for r in rows
    )
