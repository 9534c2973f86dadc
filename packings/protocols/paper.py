"""The paper's jamming procedure (Pinson & Witten, section 2.1).

In equations: docs/physics.md, section "Packings".

From a harmonic gradient-descent start, overlaps are removed by feasibility LPs
and contact-preserving smallest-step projections:

1. Find any ``dr`` with ``u_a . (dr_j - dr_i) >= sigma_a - l_a`` on all near
   pairs, rows in the contact set ``S`` held as equalities (HiGHS; a vertex, so
   many rows are active). Active rows join ``S``.
2. Project to the smallest ``dr`` keeping ``S``: the minimum-norm solution of
   ``C_S dr = sigma_S - l_S``. Rows this step violates join ``S``; go to 1.
   When the projection violates nothing, it is the step; when the LP with the
   enlarged ``S`` has no solution, the last LP solution is.
3. Apply the step and repeat until no overlap remains.

A start that is already jammed (possible at small N) is first expanded until
its overlaps can be removed. Then the box is compressed uniformly; when the
overlaps cannot be removed (the LP is infeasible) the compression is undone and
its step halved, down to a relative compression of 1e-9.

The one departure from the paper's text: after an accepted compression the step
grows back (doubles, up to the first step), where the paper only ever halves it.
The paper does not say it must not grow, and without it a step halved early in
the run stays small for the rest: N = 256 took more than 20000 LPs. Every other
rule is the paper's.

The end state is within ~1e-7 of jamming (the LPs' feasibility tolerance and the
1e-9 floor of the compression step), where contacts and near-contacts are not
separated: at N = 256, pairs spread continuously from 1e-11 to 7e-8.
:func:`packings.generate_packing` therefore finishes it at its exact jamming
point (a few growth LPs and the Newton refinement of :mod:`packings.protocols.refine`).

Where the paper asks for energy per particle below 1e-13, this implementation
asks for no overlap larger than ``overlap_tol`` (1e-12 by default), a stricter
criterion (energy per particle below 1e-24) that the toolkit's contact
detection needs.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..compatibility import bond_rows
from ..geometry import near_pairs, packing_fraction
from .lp import INF, LPError, LPSolver
from .slp import JammingResult

__all__ = ["jam_paper"]

# HighsBasisStatus values (LPSolver.basis)
_LOWER, _BASIC = 0, 1


class _Jammed(Exception):
    """The linearised non-overlap conditions have no solution."""


class _WarmStart:
    """The basis of the last feasibility LP, to start the next compression's first LP.

    Consecutive compressions pose nearly the same LP (the same columns, mostly
    the same pairs), so the last vertex, mapped pair by pair, is a good start:
    a row held as an equality then is nonbasic at its lower bound now, a new
    pair starts basic. HiGHS repairs what does not fit (an alien basis). The
    from-scratch solves were 90 % of the protocol's LP time.
    """

    def __init__(self):
        self.keys = None

    def keep(self, keys: np.ndarray, solver: LPSolver) -> None:
        self.keys = keys
        self.cols, self.rows = solver.basis()

    def start(self, keys: np.ndarray):
        if self.keys is None:
            return None
        order = np.argsort(self.keys)
        at = np.searchsorted(self.keys, keys, sorter=order).clip(0, len(order) - 1)
        found = self.keys[order[at]] == keys
        rows = np.full(len(keys), _BASIC, dtype=np.int8)
        old = self.rows[order[at[found]]]
        rows[found] = np.where(old == _BASIC, _BASIC, _LOWER)
        return self.cols, rows


def _min_norm_solution(CS, bS, *, row_tol: float, n: int) -> np.ndarray:
    """Minimum-norm ``dr`` with ``C_S dr = b_S``: ``C_S^T y`` with ``C_S C_S^T y = b_S``.

    The normal matrix is symmetric positive semi-definite, so it is factorised
    in SuperLU's symmetric mode (minimum-degree ordering of A + A^T, diagonal
    pivots): half the fill and 2.5 times faster than the default ordering. Near
    isostaticity it is ill-conditioned and the solution can miss ``row_tol`` by a
    little; up to two steps of iterative refinement with the same factors bring
    it to roundoff. Only when ``S`` holds a state of self-stress (the normal
    matrix singular) is LSQR used, which converges from zero to the minimum-norm
    least-squares solution, about 100 times slower.
    """
    CS = sp.csr_matrix(CS)
    try:
        lu = spla.splu(
            sp.csc_matrix(CS @ CS.T),
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:  # exactly singular: a state of self-stress in S
        lu = None
    if lu is not None:
        y = lu.solve(bS)
        for _ in range(3):
            dr = CS.T @ y
            residual = bS - CS @ dr
            if not np.all(np.isfinite(dr)):
                break
            if np.abs(residual).max() <= row_tol:
                return dr
            y = y + lu.solve(residual)
    return spla.lsqr(CS, bS, atol=1e-15, btol=1e-15, iter_lim=20 * n)[0]


def _smallest_step(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    delta: float,
    solver: LPSolver,
    row_tol: float,
    warm: _WarmStart,
    max_rounds: int = 50,
) -> np.ndarray:
    """Steps 1 and 2 of the module docstring: one overlap-removing displacement."""
    n, d = position.shape
    geo = near_pairs(position, radius, box, 2.0 * np.sqrt(d) * delta)
    keys = geo.i * n + geo.j
    A = bond_rows(geo.unit, geo.i, geo.j, n).tocsr()
    b = -geo.gap
    in_S = np.zeros(len(b), dtype=bool)
    col_lo = np.full(d * n, -delta)
    col_hi = np.full(d * n, delta)
    col_lo[:d] = col_hi[:d] = 0.0  # particle 0 holds the translations
    last = None
    added = np.flatnonzero(in_S)
    for round_ in range(max_rounds):
        try:
            if round_ == 0:
                sol = solver.solve(
                    A,
                    cost=np.zeros(d * n),
                    col_lower=col_lo,
                    col_upper=col_hi,
                    row_lower=b,
                    row_upper=np.where(in_S, b, INF),
                    context="feasibility LP",
                    start=warm.start(keys),
                )
            else:
                # the same LP with the rows just added to S held as equalities:
                # warm-started from the last basis
                sol = solver.resolve(
                    added, row_lower=b[added], row_upper=b[added], context="feasibility LP"
                )
        except LPError as exc:
            if exc.status != "Infeasible":
                raise
            if last is None:  # infeasible without contact equalities: truly jammed
                raise _Jammed from exc
            # the contact equalities cannot all hold: the last LP solution is the
            # (non-minimal) candidate, as in the paper
            return last.reshape(n, d)
        last = sol.x
        before = in_S.copy()
        in_S |= np.abs(sol.row_value - b) <= row_tol
        CS = A[in_S]
        dr = _min_norm_solution(CS, b[in_S], row_tol=row_tol, n=n)
        dr[:d] = 0.0
        violated = (A @ dr) < b - row_tol
        if not violated.any() and np.abs(dr).max() <= delta:
            warm.keep(keys, solver)  # the basis of the LP just solved
            return dr.reshape(n, d)
        in_S |= violated
        added = np.flatnonzero(in_S & ~before)
    warm.keep(keys, solver)  # the basis of the last LP, which was solved
    return last.reshape(n, d)


def _remove_overlaps(
    position, radius, box, *, solver, overlap_tol, delta, max_steps, row_tol, warm
):
    pos = position.copy()
    for _ in range(max_steps):
        geo = near_pairs(pos, radius, box, 0.0)
        if len(geo.gap) == 0 or -geo.gap.min() <= overlap_tol:
            return pos
        pos = pos + _smallest_step(
            pos, radius, box, delta=delta, solver=solver, row_tol=row_tol, warm=warm
        )
    raise _Jammed


def jam_paper(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    compression0: float = 2e-3,
    compression_min: float = 1e-9,
    growth: float = 2.0,
    overlap_tol: float = 1e-12,
    delta: float = 0.2,
    max_lps: int = 20_000,
    solver: LPSolver | None = None,
    callback: Callable[[dict], None] | None = None,
) -> JammingResult:
    """Compress with overlap-removing LPs until the step falls below ``compression_min``.

    Parameters
    ----------
    position : ndarray, shape (N, d)
        Start (the paper's harmonic gradient-descent configuration).
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    compression0 : float
        First relative (linear) compression step.
    compression_min : float
        Stop when the step has been halved below this.
    growth : float
        Factor by which the step grows after an accepted compression (up to
        ``compression0``); 1 keeps the paper's never-growing step.
    overlap_tol : float
        Largest overlap accepted as "no overlap".
    delta : float
        Bound on each displacement component in one LP; it fixes which pairs are
        near (gap below ``2 sqrt(d) delta``).
    max_lps : int
    solver : LPSolver, optional
        Defaults to HiGHS dual simplex: these LPs have no objective, so simplex
        stops after its feasibility phase.
    callback : callable, optional
        Called after each accepted or rejected compression.

    Returns
    -------
    JammingResult
        ``converged`` is True when the step fell below ``compression_min``.
    """
    solver = solver or LPSolver(solver="simplex")
    box = np.array(box, dtype=float)
    opts = dict(
        solver=solver,
        overlap_tol=overlap_tol,
        delta=delta,
        max_steps=100,
        row_tol=1e-13,
        warm=_WarmStart(),
    )
    pos = np.mod(position, box)
    # A small system can be jammed already at the start density (phi_J varies
    # from sample to sample); then no displacement removes its overlaps and the
    # box is first expanded, by doubling strains, until one does.
    expansion = 0.0
    while True:
        try:
            pos = _remove_overlaps(pos, radius, box, **opts)
            break
        except _Jammed as exc:
            expansion = compression0 if expansion == 0.0 else 2.0 * expansion
            if expansion > 0.1:
                raise RuntimeError(
                    "the paper protocol could not remove the initial overlaps even after "
                    "expanding the box by 10%; start less dense"
                ) from exc
            pos, box = pos * (1.0 + expansion), box * (1.0 + expansion)
    step = compression0
    history: list[dict] = []
    converged = False
    while solver.n_solved < max_lps:
        trial_box = box * (1.0 - step)
        trial = pos * (1.0 - step)
        try:
            trial = _remove_overlaps(trial, radius, trial_box, **opts)
            pos, box, accepted = np.mod(trial, trial_box), trial_box, True
        except _Jammed:
            accepted = False
            step *= 0.5
        else:
            step = min(compression0, growth * step)
        entry = {
            "lp": solver.n_solved,
            "step": step,
            "accepted": accepted,
            "phi": packing_fraction(radius, box),
            "max_overlap": 0.0,
        }
        history.append(entry)
        if callback is not None:
            callback(entry)
        if step < compression_min:
            converged = True
            break
    return JammingResult(
        position=pos,
        box=box,
        converged=converged,
        n_lp=solver.n_solved,
        lp_seconds=solver.seconds,
        pairs=(np.zeros(0, np.int64), np.zeros(0, np.int64)),
        row_dual=np.zeros(0),
        history=history,
    )
