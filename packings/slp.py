"""Sequential linear programming to the jamming point (Torquato & Jiao, PRE 82, 061302, 2010).

Each LP has the displacements ``dr`` (2N) and a growth strain ``eps`` as
variables and maximises ``eps`` subject to the linearised non-overlap rows

    u_ij . (dr_j - dr_i) - sigma_ij eps >= sigma_ij - l_ij

for every pair that could touch within the trust region ``|dr| <= delta``.
Because ``|r + d| >= u . (r + d)``, a solution of these rows is free of
overlaps in the true (non-linear) geometry: the step ``r -> (r + dr) / (1 + eps)``
with the box shrunk by ``1 + eps`` is exact, and an LP step never creates an
overlap. Pairs farther apart than ``2 sqrt(2) delta + sigma_max eps_max`` cannot
touch and are left out.

The trust region follows the backbone's last step, ``delta = 2 max|dr|`` over
particles kept by the LP's active rows (rattlers move freely and are ignored),
between ``delta_min`` and ``delta_max``. Near jamming the contact network stops
changing and each LP solves the linearised problem whose error is quadratic in
the step, so the steps fall quadratically (1e-4, 1e-8, 1e-16, ...).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .compatibility import bond_rows
from .contacts import backbone
from .geometry import PairGeometry, near_pairs, packing_fraction, pair_geometry
from .lp import INF, LPSolver

__all__ = ["JammingResult", "growth_lp_step", "jam_slp"]


@dataclass
class JammingResult:
    """Outcome of a jamming protocol.

    Attributes
    ----------
    position : ndarray, shape (N, 2)
        Final positions wrapped into the box.
    box : ndarray, shape (2,)
    converged : bool
    n_lp : int
        Number of LPs solved.
    lp_seconds : float
        Time spent inside HiGHS.
    pairs : tuple of ndarray
        ``(i, j)`` of the final LP's rows.
    row_dual : ndarray
        Their duals (contact forces up to normalisation).
    history : list of dict
        One entry per LP: ``eps``, ``max_step``, ``phi``, ``rows``.
    """

    position: np.ndarray
    box: np.ndarray
    converged: bool
    n_lp: int
    lp_seconds: float
    pairs: tuple[np.ndarray, np.ndarray]
    row_dual: np.ndarray
    history: list[dict] = field(default_factory=list)


def _trust_cutoff(delta: float, eps_max: float, radius_max: float) -> float:
    """Gap beyond which a pair cannot touch after steps |dr_x|, |dr_y| <= delta."""
    return 2.0 * np.sqrt(2.0) * delta + 2.0 * radius_max * eps_max


def growth_lp_step(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    delta: float,
    solver: LPSolver,
    eps_bounds: tuple[float, float] | None = None,
    fixed: int = 0,
) -> tuple[np.ndarray, float, PairGeometry, np.ndarray]:
    """Solve one growth LP.

    Parameters
    ----------
    position : ndarray, shape (N, 2)
    radius : ndarray, shape (N,)
    box : ndarray, shape (2,)
    delta : float
        Trust region on every displacement component.
    solver : LPSolver
    eps_bounds : (float, float), optional
        Bounds on the growth strain; the upper bound defaults to ``delta`` (it
        enters the pair cutoff), the lower bound to ``-inf`` (the LP may dilate
        to remove overlaps, so it is always feasible).
    fixed : int
        Particle held at rest to remove the two uniform translations.

    Returns
    -------
    dr : ndarray, shape (N, 2)
    eps : float
    geo : PairGeometry
        The rows' pairs.
    row_dual : ndarray, shape (P,)
    """
    n = len(position)
    lo_eps, hi_eps = eps_bounds if eps_bounds is not None else (-INF, delta)
    geo = near_pairs(position, radius, box, _trust_cutoff(delta, hi_eps, radius.max()))
    sigma = radius[geo.i] + radius[geo.j]
    A = sp.hstack(
        [bond_rows(geo.unit, geo.i, geo.j, n), sp.csr_matrix(-sigma[:, None])], format="csc"
    )
    col_lo = np.full(2 * n + 1, -delta)
    col_hi = np.full(2 * n + 1, delta)
    col_lo[2 * fixed : 2 * fixed + 2] = 0.0
    col_hi[2 * fixed : 2 * fixed + 2] = 0.0
    cost = np.zeros(2 * n + 1)
    col_lo[-1], col_hi[-1] = lo_eps, hi_eps
    cost[-1] = 1.0
    sol = solver.solve(
        A,
        cost=cost,
        col_lower=col_lo,
        col_upper=col_hi,
        row_lower=-geo.gap,
        row_upper=np.full(len(sigma), INF),
        maximize=True,
        context="growth LP",
    )
    return sol.x[:-1].reshape(n, 2), float(sol.x[-1]), geo, sol.row_dual


def _backbone_step(dr: np.ndarray, geo: PairGeometry, row_dual: np.ndarray) -> float:
    """Largest displacement component among particles held by the LP's active rows."""
    if len(row_dual) == 0:
        return float(np.abs(dr).max())
    active = np.abs(row_dual) > 1e-10 * np.abs(row_dual).max()
    rattler, _ = backbone(len(dr), geo.i[active], geo.j[active])
    held = ~rattler
    return float(np.abs(dr[held]).max()) if held.any() else float(np.abs(dr).max())


def jam_slp(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    delta0: float = 0.1,
    delta_max: float = 0.2,
    delta_min: float = 1e-13,
    eps_tol: float = 1e-13,
    step_tol: float = 1e-10,
    max_lps: int = 500,
    solver: LPSolver | None = None,
    callback: Callable[[dict], None] | None = None,
) -> JammingResult:
    """Drive a packing to its jamming point by sequential growth LPs.

    Parameters
    ----------
    position : ndarray, shape (N, 2)
        Start positions; overlaps are allowed (the first LP dilates them away).
    radius : ndarray, shape (N,)
    box : ndarray, shape (2,)
    delta0, delta_max, delta_min : float
        Initial, largest and smallest trust region. A packing that ends with one
        contact short (Nc = 2M - 2) at ``|eps| <= eps_tol`` is reported by the
        caller's Maxwell check, not hidden here.
    eps_tol, step_tol : float
        Converged when ``|eps| <= eps_tol`` and the backbone's largest step is
        ``<= step_tol``: no LP step compresses further, within tolerance.
    max_lps : int
    solver : LPSolver, optional
    callback : callable, optional
        Called after each LP with the history entry (for progress bars).

    Returns
    -------
    JammingResult
    """
    solver = solver or LPSolver()
    pos = np.mod(np.array(position, dtype=float), box)
    box = np.array(box, dtype=float)
    delta = delta0
    history: list[dict] = []
    converged = False
    geo, dual = None, np.zeros(0)
    for k in range(1, max_lps + 1):
        dr, eps, geo, dual = growth_lp_step(pos, radius, box, delta=delta, solver=solver)
        step = _backbone_step(dr, geo, dual)
        pos = np.mod((pos + dr) / (1.0 + eps), box / (1.0 + eps))
        box = box / (1.0 + eps)
        after = pair_geometry(pos, radius, box, geo.i, geo.j)
        entry = {
            "lp": k,
            "eps": eps,
            "max_step": step,
            "phi": packing_fraction(radius, box),
            "max_overlap": float(max(0.0, -after.gap.min())) if len(after.gap) else 0.0,
            "rows": len(geo.i),
        }
        history.append(entry)
        if callback is not None:
            callback(entry)
        if abs(eps) <= eps_tol and step <= step_tol:
            converged = True
            break
        delta = min(delta_max, max(delta_min, 2.0 * step))
    return JammingResult(
        position=pos,
        box=box,
        converged=converged,
        n_lp=len(history),
        lp_seconds=solver.seconds,
        pairs=(geo.i, geo.j),
        row_dual=dual,
        history=history,
    )
