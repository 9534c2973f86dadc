"""Sequential linear programming to the jamming point (Torquato & Jiao, PRE 82, 061302, 2010).

Each LP has the displacements ``dr`` (dN, in d = 2 or 3 dimensions) and a growth strain ``eps`` as
variables and maximises ``eps`` subject to the linearised non-overlap rows

    u_ij . (dr_j - dr_i) - sigma_ij eps >= sigma_ij - l_ij

for every pair that could touch within the trust region ``|dr| <= delta``.
Because ``|r + d| >= u . (r + d)``, a solution of these rows is free of
overlaps in the true (non-linear) geometry: the step ``r -> (r + dr) / (1 + eps)``
with the box shrunk by ``1 + eps`` is exact, and an LP step never creates an
overlap. Pairs farther apart than ``2 sqrt(2) delta + sigma_max eps_max`` cannot
touch and are left out (``2 sqrt(d) delta`` in d dimensions).

The trust region follows the backbone's last step, ``delta = 2 max|dr|`` over
particles kept by the LP's active rows (rattlers move freely and are ignored),
between ``delta_min`` and ``delta_max``. A step limited by the trust region
(a non-zero column dual on some displacement) is not convergence but a floppy
mode the LP could follow further: there the trust region is doubled instead,
so that the next contact can form. Shrinking it regardless stalls the LPs at
a false fixed point whose growth per LP is below any tolerance.

The growth strain is bounded by ``delta`` in the first LP and by a few times
the last positive strain afterwards: strains fall from ~1e-4 to ~1e-7 per LP
near jamming while ``delta`` stays ~1e-2, and the bound enters the pair cutoff,
so the loose bound kept about 5 % more rows than the step can reach. An LP whose
strain reaches this bound is still a valid step; the next one gets ``delta``.

The LPs alone end within HiGHS's feasibility tolerance (~1e-10) of the jamming
point, where contacts and near-contacts at 1e-9 cannot be told apart. So once
the force-bearing rows are isostatic (``Nc = d(M - 1) + 1``) the packing is handed to
:func:`packings.protocols.refine.refine_jamming_point`, whose Newton iteration puts every
contact at roundoff; the protocol has converged when that refinement is a
packing (positive forces, no other overlap). Otherwise the LPs go on.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..compatibility import bond_rows
from ..contacts import backbone, isostatic_contacts
from ..geometry import PairGeometry, near_pairs, packing_fraction, pair_geometry
from .lp import INF, LPSolver
from .refine import refine_jamming_point

__all__ = ["GrowthStep", "JammingResult", "growth_lp_step", "jam_slp"]

# Rows whose dual is below this fraction of the largest carry no force.
_DUAL_TOL = 1e-9
# Bound on the next LP's growth strain, in units of the last positive strain.
_EPS_CAP = 8.0


@dataclass
class JammingResult:
    """Outcome of a jamming protocol.

    Attributes
    ----------
    position : ndarray, shape (N, d)
        Final positions wrapped into the box.
    box : ndarray, shape (d,)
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
        One entry per LP: ``eps``, ``max_step``, ``excess``, ``phi``, ``rows``,
        ``delta`` (trust region), ``eps_bound`` (growth bound), ``throttled`` and
        ``eps_capped`` (which bound stopped the step, if any), ``refined`` (the
        refinement's outcome, if tried).
    rattler : ndarray of bool, shape (N,), optional
        Rattlers of the refined contact network (protocols that refine).
    """

    position: np.ndarray
    box: np.ndarray
    converged: bool
    n_lp: int
    lp_seconds: float
    pairs: tuple[np.ndarray, np.ndarray]
    row_dual: np.ndarray
    history: list[dict] = field(default_factory=list)
    rattler: np.ndarray | None = None


def _trust_cutoff(delta: float, eps_max: float, radius_max: float, dim: int) -> float:
    """Gap beyond which a pair cannot touch after steps with every component at most
    ``delta`` (each disk then moves by at most ``sqrt(d) delta``)."""
    return 2.0 * np.sqrt(dim) * delta + 2.0 * radius_max * eps_max


@dataclass(frozen=True)
class GrowthStep:
    """Solution of one growth LP.

    Attributes
    ----------
    dr : ndarray, shape (N, d)
        Displacements.
    eps : float
        Growth strain.
    pairs : PairGeometry
        The pairs whose non-overlap rows the LP held.
    force : ndarray, shape (P,)
        Row duals: contact forces, normalised so that ``sum sigma_a f_a = 1``.
    bound_force : ndarray, shape (N, d)
        Column duals of ``dr``: non-zero where the trust region limits the step.
    active : ndarray of bool, shape (P,)
        Rows that carry force (the contacts of the step).
    bound_active : ndarray of bool, shape (N, d)
        Displacements the trust region limits (the fixed particle excluded).
    """

    dr: np.ndarray
    eps: float
    pairs: PairGeometry
    force: np.ndarray
    bound_force: np.ndarray
    active: np.ndarray
    bound_active: np.ndarray


def growth_lp_step(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    delta: float,
    solver: LPSolver,
    eps_bounds: tuple[float, float] | None = None,
    fixed: int = 0,
    scaled: bool = False,
) -> GrowthStep:
    """Solve one growth LP.

    Parameters
    ----------
    position : ndarray, shape (N, d)
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    delta : float
        Trust region on every displacement component.
    solver : LPSolver
    eps_bounds : (float, float), optional
        Bounds on the growth strain; the upper bound defaults to ``delta`` (it
        enters the pair cutoff), the lower bound to ``-inf`` (the LP may dilate
        to remove overlaps, so it is always feasible).
    fixed : int
        Particle held at rest to remove the d uniform translations.
    scaled : bool
        Pose the LP in units of the trust region (displacements and strain
        divided by ``delta``): the same LP, with bounds of 1 instead of
        ``delta`` ~ 1e-5 and right-hand sides ``gap / delta``. HiGHS's interior
        point then needs fewer iterations and no imprecise ones (N = 16384: 11.6 s
        per LP instead of 21 s). The forces (row duals) are unchanged by it; the
        vertex reached can differ by rounding where the optimum is degenerate
        (rattlers), so the slp protocol keeps the unscaled form and with it the
        packings of its earlier versions.

    Returns
    -------
    GrowthStep
    """
    n, d = position.shape
    lo_eps, hi_eps = eps_bounds if eps_bounds is not None else (-INF, delta)
    geo = near_pairs(position, radius, box, _trust_cutoff(delta, hi_eps, radius.max(), d))
    sigma = radius[geo.i] + radius[geo.j]
    A = sp.hstack(
        [bond_rows(geo.unit, geo.i, geo.j, n), sp.csr_matrix(-sigma[:, None])], format="csc"
    )
    # the row duals (forces, |sum sigma_a f_a| = 1) are the same in either units
    unit = delta if scaled else 1.0
    col_lo = np.full(d * n + 1, -delta / unit)
    col_hi = np.full(d * n + 1, delta / unit)
    col_lo[d * fixed : d * fixed + d] = 0.0
    col_hi[d * fixed : d * fixed + d] = 0.0
    cost = np.zeros(d * n + 1)
    col_lo[-1], col_hi[-1] = lo_eps / unit, hi_eps / unit
    cost[-1] = 1.0
    row_lo = -geo.gap / unit
    sol = solver.solve(
        A,
        cost=cost,
        col_lower=col_lo,
        col_upper=col_hi,
        row_lower=row_lo,
        row_upper=np.full(len(sigma), INF),
        maximize=True,
        context="growth LP",
    )
    bound_force = sol.col_dual[:-1].reshape(n, d).copy()
    bound_force[fixed] = 0.0  # the fixed particle's "bound" only removes translations
    scale = float(np.abs(sol.row_dual).max()) if len(sigma) else 1.0
    if sol.vertex:
        active = _force_rows(geo, sol.row_dual)
        bound_active = np.abs(bound_force) > _DUAL_TOL * scale
    else:
        # an interior solution: every dual and slack is positive, their products
        # ~ the barrier parameter. Strict complementarity sorts them: a row is
        # active if its dual, in units of the largest, exceeds its slack in units
        # of the trust region (N = 16384, first soft LP: the 31074 rows it finds
        # are all among the 31075 of the vertex IPX reaches)
        slack = (sol.row_value - row_lo) * unit / delta
        active = np.abs(sol.row_dual) > scale * slack
        x = sol.x[:-1].reshape(n, d)
        room = np.minimum(x - col_lo[:-1].reshape(n, d), col_hi[:-1].reshape(n, d) - x)
        bound_active = np.abs(bound_force) > scale * room * unit / delta
        bound_active[fixed] = False
    return GrowthStep(
        dr=unit * sol.x[:-1].reshape(n, d),
        eps=float(unit * sol.x[-1]),
        pairs=geo,
        force=sol.row_dual,
        bound_force=bound_force,
        active=active,
        bound_active=bound_active,
    )


def _force_rows(geo: PairGeometry, row_dual: np.ndarray) -> np.ndarray:
    """Rows of the growth LP that carry force (non-zero dual), as a boolean mask."""
    if len(row_dual) == 0:
        return np.zeros(0, dtype=bool)
    return np.abs(row_dual) > _DUAL_TOL * np.abs(row_dual).max()


def _backbone_step(dr: np.ndarray, geo: PairGeometry, active: np.ndarray) -> tuple[float, int]:
    """Largest displacement among particles held by the active rows, and their
    Maxwell excess ``Nc - (d(M - 1) + 1)`` (negative: a floppy mode remains)."""
    n, d = dr.shape
    rattler, kept = backbone(n, geo.i[active], geo.j[active], min_contacts=d + 1)
    held = ~rattler
    excess = int(np.count_nonzero(kept)) - isostatic_contacts(int(np.count_nonzero(held)), dim=d)
    step = float(np.abs(dr[held]).max()) if held.any() else float(np.abs(dr).max())
    return step, excess


def jam_slp(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    delta0: float = 0.1,
    delta_max: float = 0.2,
    delta_min: float = 1e-13,
    refine_below: float = 1e-3,
    max_lps: int = 500,
    solver: LPSolver | None = None,
    callback: Callable[[dict], None] | None = None,
    scaled_lps: bool = False,
) -> JammingResult:
    """Drive a packing to its jamming point by sequential growth LPs.

    Parameters
    ----------
    position : ndarray, shape (N, d)
        Start positions; overlaps are allowed (the first LP dilates them away).
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    delta0, delta_max, delta_min : float
        Initial, largest and smallest trust region.
    refine_below : float
        Newton refinement is tried once the backbone's step is below this and
        the force-bearing rows are isostatic.
    max_lps : int
    solver : LPSolver, optional
    callback : callable, optional
        Called after each LP with the history entry (for progress bars).
    scaled_lps : bool
        Pose each LP in units of its trust region (see :func:`growth_lp_step`).

    Returns
    -------
    JammingResult
        ``converged`` is True when the refinement gave a jammed packing; then
        ``pairs`` are its contacts and ``row_dual`` their forces.
    """
    solver = solver or LPSolver()
    pos = np.mod(np.array(position, dtype=float), box)
    box = np.array(box, dtype=float)
    delta = delta0
    eps_hi = delta
    history: list[dict] = []
    converged, rattler = False, None
    pairs, dual = (np.zeros(0, np.int64), np.zeros(0, np.int64)), np.zeros(0)
    for k in range(1, max_lps + 1):
        eps_hi = min(eps_hi, delta)
        lp = growth_lp_step(
            pos,
            radius,
            box,
            delta=delta,
            solver=solver,
            eps_bounds=(-INF, eps_hi),
            scaled=scaled_lps,
        )
        dr, eps, geo, dual = lp.dr, lp.eps, lp.pairs, lp.force
        capped = eps >= eps_hi * (1.0 - 1e-9)
        active = lp.active
        step, excess = _backbone_step(dr, geo, active)
        throttled = bool(lp.bound_active.any())
        pos = np.mod((pos + dr) / (1.0 + eps), box / (1.0 + eps))
        box = box / (1.0 + eps)
        pairs = (geo.i, geo.j)
        after = pair_geometry(pos, radius, box, geo.i, geo.j)
        entry = {
            "lp": k,
            "eps": eps,
            "max_step": step,
            "excess": excess,
            "throttled": throttled,
            "eps_bound": eps_hi,
            "eps_capped": capped,
            "delta": delta,
            "phi": packing_fraction(radius, box),
            "max_overlap": float(max(0.0, -after.gap.min())) if len(after.gap) else 0.0,
            "rows": len(geo.i),
            "refined": "",
        }
        history.append(entry)
        if excess == 0 and step <= refine_below and not capped:
            ref = refine_jamming_point(pos, radius, box, geo.i[active], geo.j[active])
            entry["refined"] = ref.reason or "converged"
            if ref.converged:
                pos, box, converged, rattler = ref.position, ref.box, True, ref.rattler
                pairs, dual = (ref.contact_i, ref.contact_j), ref.force
                entry["phi"] = packing_fraction(radius, box)
                entry["max_overlap"] = ref.residual
        if callback is not None:
            callback(entry)
        if converged:
            break
        if capped:
            # the strain bound, not the contacts, stopped the step: lift it to
            # the trust region, and widen that if it was the bound
            if eps_hi >= delta:
                delta = min(delta_max, 2.0 * delta)
            eps_hi = delta
            continue
        if throttled:
            # the trust region, not the contacts, stopped the step: widen it
            delta = min(delta_max, 2.0 * delta)
        else:
            delta = min(delta_max, max(delta_min, 2.0 * step))
        eps_hi = _EPS_CAP * eps if eps > 0 else delta
    return JammingResult(
        position=pos,
        box=box,
        converged=converged,
        n_lp=len(history),
        lp_seconds=solver.seconds,
        pairs=pairs,
        row_dual=dual,
        history=history,
        rattler=rattler,
    )
