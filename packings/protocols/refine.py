"""Newton refinement of an isostatic contact network onto its exact jamming point.

Sequential LPs end within the HiGHS feasibility tolerance (~1e-10) of the
jamming point, with the contact set read off the LP's row duals (the rows that
carry force). Once that set has the isostatic count ``Nc = d(M - 1) + 1`` (d = 2
or 3), the jamming point is the root of ``Nc`` equations in ``Nc`` unknowns,

    l_a(r + dr) = sigma_a (1 + eps)        for every contact a,

the ``d(M - 1)`` backbone displacements (one particle held fixed) and the growth
strain ``eps``; the configuration is then rescaled by ``1 / (1 + eps)``. The
Jacobian ``[C, -sigma]`` is square and, for a rigid network, invertible: a null
vector ``y`` of its transpose would be a state of self-stress with
``sigma . y = 0``, impossible when the self-stress is positive. Newton's method
converges quadratically, so a few sparse LUs bring every contact gap to
roundoff (``~eps_machine * box``), which the LP cannot do.

The root is the jamming point of that contact set only if it is a packing:
every self-stress force positive (the LP dual of the last Newton system) and no
other backbone pair overlapping. :func:`refine_jamming_point` checks both and
says which failed, so that the caller can go on with LPs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..compatibility import bond_rows, dof_indices
from ..contacts import backbone, isostatic_contacts
from ..geometry import near_pairs, pair_geometry
from .lp import INF, LPSolver

__all__ = ["RefinedPacking", "refine_jamming_point", "separate_rattlers"]

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class RefinedPacking:
    """Outcome of :func:`refine_jamming_point`.

    Attributes
    ----------
    converged : bool
        True if the result is a jammed packing: residual at roundoff, positive
        self-stress, no backbone overlap beyond roundoff.
    reason : str
        Why not, if not converged ("" otherwise).
    position : ndarray, shape (N, d)
        Refined positions (the input positions if the count was wrong).
    box : ndarray, shape (d,)
    contact_i, contact_j : ndarray of int64, shape (Nc,)
        Backbone contacts used.
    rattler : ndarray of bool, shape (N,)
    force : ndarray, shape (Nc,)
        Self-stress with ``sum_a sigma_a f_a = 1`` (the growth LP's dual).
    residual : float
        Largest |gap| over contacts after refinement.
    iterations : int
    """

    converged: bool
    reason: str
    position: np.ndarray
    box: np.ndarray
    contact_i: np.ndarray
    contact_j: np.ndarray
    rattler: np.ndarray
    force: np.ndarray
    residual: float
    iterations: int


def _roundoff_gap(box: np.ndarray) -> float:
    """Error floor of a gap computed from wrapped positions of size ``box``."""
    return 32.0 * _EPS * float(max(np.max(box), 1.0))


def refine_jamming_point(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    contact_i: np.ndarray,
    contact_j: np.ndarray,
    *,
    max_iterations: int = 12,
) -> RefinedPacking:
    """Move a near-jammed packing onto the exact jamming point of its contact set.

    Parameters
    ----------
    position : ndarray, shape (N, d)
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    contact_i, contact_j : ndarray of int, shape (P,)
        Candidate contacts (for example the growth LP's force-bearing rows);
        rattlers are removed from them first.
    max_iterations : int

    Returns
    -------
    RefinedPacking
    """
    n = len(radius)
    position = np.asarray(position, dtype=float)
    d = position.shape[1]
    box = np.asarray(box, dtype=float)
    rattler, kept = backbone(n, np.asarray(contact_i), np.asarray(contact_j), min_contacts=d + 1)
    ci, cj = np.asarray(contact_i)[kept], np.asarray(contact_j)[kept]
    bb = np.flatnonzero(~rattler)
    m = len(bb)

    def result(converged, reason, pos, bx, force=None, residual=np.inf, iterations=0):
        force = np.zeros(0) if force is None else force
        return RefinedPacking(
            converged, reason, pos, bx, ci, cj, rattler, force, float(residual), iterations
        )

    if m == 0 or len(ci) != isostatic_contacts(m, dim=d):
        wanted = f"{d}(M - 1) + 1 = {isostatic_contacts(m, dim=d)}" if m else "a backbone"
        return result(False, f"{len(ci)} contacts on M = {m} is not {wanted}", position, box)
    # one backbone particle is held fixed: its d columns are dropped
    cols = dof_indices(bb[1:], dim=d)
    sigma = radius[ci] + radius[cj]
    floor = _roundoff_gap(box)
    pos, bx = position.copy(), box.copy()
    best, lu, it = np.inf, None, 0
    while it < max_iterations:
        it += 1
        geo = pair_geometry(pos, radius, bx, ci, cj)
        J = sp.hstack(
            [bond_rows(geo.unit, ci, cj, n)[:, cols], sp.csr_matrix(-sigma[:, None])],
            format="csc",
        )
        try:
            lu = spla.splu(J)
        except RuntimeError:  # exactly singular: the contact set has a floppy mode
            return result(False, "the contact network is not rigid", position, box)
        residual = float(np.abs(geo.gap).max())
        if residual <= floor or residual > 0.5 * best:
            break  # at roundoff, or no longer improving quadratically
        best = residual
        x = lu.solve(-geo.gap)
        dr = np.zeros(d * n)
        dr[cols] = x[:-1]
        eps = x[-1]
        bx = bx / (1.0 + eps)
        pos = np.mod((pos + dr.reshape(n, d)) / (1.0 + eps), bx)
    residual = float(np.abs(pair_geometry(pos, radius, bx, ci, cj).gap).max())
    # the dual: C^T f = 0 on the free columns and sigma . f = 1
    rhs = np.zeros(len(ci))
    rhs[-1] = -1.0
    force = lu.solve(rhs, trans="T")
    if residual > floor:
        return result(False, f"Newton stalled at gap {residual:.3g}", pos, bx, force, residual, it)
    if not np.all(force > 0):
        k = int(np.argmin(force))
        return result(
            False,
            f"contact ({ci[k]}, {cj[k]}) carries a negative force: it should open",
            pos,
            bx,
            force,
            residual,
            it,
        )
    geo = near_pairs(pos, radius, bx, 0.0)
    touching = np.zeros(len(geo.i), dtype=bool)
    if len(geo.i):
        key = geo.i * n + geo.j
        touching = np.isin(key, ci * n + cj)
    bad = ~touching & ~rattler[geo.i] & ~rattler[geo.j] & (geo.gap < -floor)
    if bad.any():
        k = int(np.argmin(np.where(bad, geo.gap, np.inf)))
        return result(
            False,
            f"pair ({geo.i[k]}, {geo.j[k]}) overlaps by {-geo.gap[k]:.3g}: it should be a contact",
            pos,
            bx,
            force,
            residual,
            it,
        )
    return result(True, "", pos, bx, force, residual, it)


def separate_rattlers(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    rattler: np.ndarray,
    *,
    delta: float = 1e-2,
    solver: LPSolver | None = None,
) -> np.ndarray:
    """Move rattlers off the disks they touch, leaving the backbone exactly in place.

    Refinement moves the backbone (by up to the last LP step) but not the
    rattlers, and the LPs' vertex solutions leave rattlers touching their cage
    at zero force; either way a rattler can end up touching or overlapping
    (~1e-8) a neighbour. Rattlers carry no load, so one LP moves them, within
    ``|dr| <= delta``, to maximise the smallest gap ``t`` of every pair that
    involves a rattler (``t <= delta``). The rows are the linearised gaps,
    which never overestimate the true ones, so the result is at least ``t``
    everywhere.

    Parameters
    ----------
    position : ndarray, shape (N, d)
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    rattler : ndarray of bool, shape (N,)
    delta : float
        Trust region of the rattler displacements.
    solver : LPSolver, optional

    Returns
    -------
    ndarray, shape (N, d)
        Positions with the rattlers moved.

    Raises
    ------
    LPError
        If HiGHS cannot solve the LP.
    """
    pos = np.array(position, dtype=float)
    rattler = np.asarray(rattler, dtype=bool)
    if not rattler.any():
        return pos
    n, d = pos.shape
    geo = near_pairs(pos, radius, box, 2.0 * np.sqrt(d) * delta)
    near = rattler[geo.i] | rattler[geo.j]
    if not near.any():
        return pos
    i, j, unit = geo.i[near], geo.j[near], geo.unit[near]
    movable = np.flatnonzero(rattler)
    cols = dof_indices(movable, dim=d)
    # rows u . (dr_j - dr_i) - t >= -gap over the rattlers' columns only
    A = bond_rows(unit, i, j, n).tocsc()[:, cols]
    A = sp.hstack([A, sp.csr_matrix(-np.ones((len(i), 1)))], format="csc")
    n_col = A.shape[1]
    lo = np.full(n_col, -delta)
    hi = np.full(n_col, delta)
    lo[-1] = -INF
    cost = np.zeros(n_col)
    cost[-1] = 1.0
    sol = (solver or LPSolver()).solve(
        A,
        cost=cost,
        col_lower=lo,
        col_upper=hi,
        row_lower=-geo.gap[near],
        row_upper=np.full(len(i), INF),
        maximize=True,
        context="rattler LP",
    )
    pos[movable] += sol.x[:-1].reshape(-1, d)
    return np.mod(pos, box)
