"""Newton refinement onto the jamming point, rattler separation, and the SLP trust region."""

import itertools

import numpy as np
import pytest

from packings import compatibility_matrix, generate_packing, self_stress
from packings.contacts import backbone
from packings.geometry import near_pairs, pair_geometry
from packings.protocols.generate import PHI_START as PHI_STARTS
from packings.protocols.generate import random_start
from packings.protocols.lp import LPSolver
from packings.protocols.refine import _roundoff_gap, refine_jamming_point, separate_rattlers
from packings.protocols.slp import _DUAL_TOL, growth_lp_step

PHI_START = PHI_STARTS[2]


def _perturbed(p, size, seed):
    rng = np.random.default_rng(seed)
    dr = size * rng.standard_normal(p.position.shape)
    dr[p.rattler] = 0.0
    return np.mod(p.position + dr, p.box_length)


def test_refinement_returns_to_the_jamming_point(packings_by_kind):
    """A jammed packing nudged by 1e-8 is brought back: the contact set's jamming
    point is an isolated root, so positions agree up to a uniform translation."""
    p = packings_by_kind("slp", "jammed")
    ref = refine_jamming_point(
        _perturbed(p, 1e-8, 1), p.radius, p.box_length, p.contact_i, p.contact_j
    )
    assert ref.converged, ref.reason
    floor = _roundoff_gap(p.box_length)
    assert ref.residual <= floor
    assert ref.iterations <= 6, "Newton should converge quadratically"
    bb = p.backbone
    d = ref.position[bb] - p.position[bb]
    d -= d.mean(axis=0)
    # positions are known to the roundoff of the gaps times the condition of C,
    # far below the 1e-8 nudge
    assert np.abs(d).max() < 1e-10
    np.testing.assert_allclose(ref.box, p.box_length, rtol=1e-12)


def test_refinement_force_is_the_self_stress(packings_by_kind):
    """The Newton system's dual is the network's (unique, positive) self-stress."""
    p = packings_by_kind("slp", "jammed")
    ref = refine_jamming_point(p.position, p.radius, p.box_length, p.contact_i, p.contact_j)
    assert ref.converged, ref.reason
    C = compatibility_matrix(
        p.position, p.box_length, p.contact_i, p.contact_j, particles=p.backbone
    )
    s = self_stress(C)
    f = ref.force / np.linalg.norm(ref.force)
    # two sparse LUs of the same network: agreement to eps times the condition
    # number, which is below 1e8 for these networks
    assert np.all(ref.force > 0)
    assert abs(f @ s - 1.0) < 1e-8
    sigma = p.radius[p.contact_i] + p.radius[p.contact_j]
    assert abs(ref.force @ sigma - 1.0) < 1e-10


def test_refinement_refuses_a_wrong_count(packings_by_kind):
    p = packings_by_kind("slp", "jammed")
    ref = refine_jamming_point(
        p.position, p.radius, p.box_length, p.contact_i[1:], p.contact_j[1:]
    )
    assert not ref.converged
    assert f"2(M - 1) + 1 = {2 * ref.rattler.size - 2 * ref.rattler.sum() - 1}" in ref.reason


def test_refinement_reports_an_overlap_it_creates(packings_by_kind):
    """Grow one disk of a near pair by twice the pair's gap and refine with the old
    contacts: where Newton cannot open that pair again, the refinement must say
    that exactly this pair overlaps, by the amount its own positions give; where
    it converges, that pair must not overlap."""
    from packings.geometry import pair_geometry

    p = packings_by_kind("slp", "jammed")
    geo = near_pairs(p.position, p.radius, p.box_length, 0.5)
    key = set(zip(p.contact_i.tolist(), p.contact_j.tolist(), strict=True))
    bb = ~p.rattler
    near = sorted(
        (g, i, j)
        for i, j, g in zip(geo.i.tolist(), geo.j.tolist(), geo.gap.tolist(), strict=True)
        if (i, j) not in key and bb[i] and bb[j]
    )
    reported = 0
    for g, i, j in near[:5]:
        radius = p.radius.copy()
        radius[i] += 2 * g
        ref = refine_jamming_point(p.position, radius, p.box_length, p.contact_i, p.contact_j)
        gap = pair_geometry(ref.position, radius, ref.box, np.array([i]), np.array([j])).gap[0]
        if ref.converged:
            assert gap > -1e-12
        elif ref.reason.startswith(f"pair ({i}, {j}) overlaps"):
            reported += 1
            assert gap < 0
            assert f"by {-gap:.3g}" in ref.reason
    assert reported >= 1


def test_separate_rattlers_clears_them_and_keeps_the_backbone(packings_by_kind):
    p = packings_by_kind("slp", "jammed")
    assert p.rattler.any()
    pos = p.position.copy()
    # push every rattler onto its nearest neighbour: overlapping by 1e-8
    geo = near_pairs(pos, p.radius, p.box_length, 0.5)
    for r in np.flatnonzero(p.rattler):
        mine = np.flatnonzero((geo.i == r) | (geo.j == r))
        k = mine[np.argmin(geo.gap[mine])]
        other = geo.j[k] if geo.i[k] == r else geo.i[k]
        g = pair_geometry(pos, p.radius, p.box_length, np.array([other]), np.array([r]))
        pos[r] -= (g.gap[0] + 1e-8) * g.unit[0]
    moved = separate_rattlers(pos, p.radius, p.box_length, p.rattler)
    np.testing.assert_array_equal(moved[~p.rattler], pos[~p.rattler])
    after = near_pairs(moved, p.radius, p.box_length, 0.0)
    involved = p.rattler[after.i] | p.rattler[after.j]
    assert not involved.any(), "a rattler still touches a neighbour"


def test_growth_lp_reports_a_throttled_step():
    """Below jamming the trust region limits the step (non-zero column duals,
    eps proportional to delta); at the jamming point it does not."""
    start = random_start(64, 1.0, np.random.default_rng(3))
    scale = np.sqrt(PHI_START / 0.70)  # dilute: far from jamming
    solver = LPSolver()
    lp = growth_lp_step(
        start.position * scale, start.radius, start.box * scale, delta=1e-3, solver=solver
    )
    assert np.abs(lp.bound_force).max() > _DUAL_TOL * np.abs(lp.force).max()
    jammed = generate_packing(n=64, rng=0, protocol="slp")
    lp = growth_lp_step(
        jammed.position, jammed.radius, jammed.box_length, delta=1e-3, solver=solver
    )
    rattler, _ = backbone(64, jammed.contact_i, jammed.contact_j)
    assert np.abs(lp.bound_force[~rattler]).max() <= _DUAL_TOL * np.abs(lp.force).max()
    # no growth beyond what the open gaps allow to first order: at most roundoff
    assert lp.eps <= 1e3 * _roundoff_gap(jammed.box_length)


def _relaxed_below_jamming(seed: int, n: int = 64):
    from packings.harmonic import minimize_harmonic

    start = random_start(n, 1.0, np.random.default_rng(seed))
    scale = np.sqrt(PHI_START / 0.80)  # below jamming: FIRE removes every overlap
    box, radius = start.box * scale, start.radius
    relaxed = minimize_harmonic(start.position * scale, radius, box, step_tol=0.0, force_tol=1e-12)
    return relaxed.position, radius, box


def test_growth_lp_in_trust_region_units_keeps_the_optimum():
    """The growth LP is posed in units of the trust region (bounds of 1, not
    1e-5); that must change neither its optimum nor its forces. The reference
    is the unscaled LP solved by scipy's linprog. Rows hold to HiGHS's
    feasibility tolerance 1e-10 in either LP and every row's eps coefficient is
    sigma >= 1, so the two optima agree to a few 1e-10."""
    import scipy.sparse as sp
    from scipy.optimize import linprog

    from packings.compatibility import bond_rows

    pos, radius, box = _relaxed_below_jamming(5)
    delta = 0.05
    lp = growth_lp_step(pos, radius, box, delta=delta, solver=LPSolver(), scaled=True)
    geo = lp.pairs
    sigma = radius[geo.i] + radius[geo.j]
    A = sp.hstack([bond_rows(geo.unit, geo.i, geo.j, 64), sp.csr_matrix(-sigma[:, None])])
    bounds = [(-delta, delta)] * 128 + [(None, delta)]
    bounds[0] = bounds[1] = (0.0, 0.0)
    cost = np.zeros(129)
    cost[-1] = -1.0
    ref = linprog(
        cost,
        A_ub=-A.tocsr(),
        b_ub=geo.gap,
        bounds=bounds,
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    assert ref.status == 0
    assert abs(lp.eps - ref.x[-1]) <= 1e-9
    plain = growth_lp_step(pos, radius, box, delta=delta, solver=LPSolver())
    assert abs(plain.eps - ref.x[-1]) <= 1e-9
    assert 0 < lp.eps < 0.5 * delta  # the contacts, not the bound, set the optimum
    # forces are the LP duals, of one sign (HiGHS's for a maximisation) and
    # normalised by |sum sigma_a f_a| = 1 in either units
    assert abs(abs(float(sigma @ lp.force)) - 1.0) <= 1e-9
    assert np.all(lp.force <= 0) or np.all(lp.force >= 0)


def test_slp_regression_false_fixed_point():
    """N = 1024, seed 0 used to stall one contact short (Nc = 2M - 2) while the
    trust region shrank; with the throttle test and refinement it is jammed and
    its contacts sit at roundoff, far below the smallest open gap."""
    p = generate_packing(n=1024, rng=0, protocol="slp", convention="jammed")
    assert p.n_contacts == 2 * p.n_backbone - 1
    assert p.attrs["largest_contact_gap"] <= _roundoff_gap(p.box_length)
    assert p.attrs["smallest_open_gap"] >= 1e4 * p.attrs["largest_contact_gap"]


def test_growth_bound_that_stops_a_step_is_lifted(monkeypatch):
    """The growth strain is bounded by a few times the last one (fewer rows);
    an LP stopped by that bound must lift it to the trust region, never stall.
    A bound of 1e-3 times the last strain stops nearly every step."""
    import packings.protocols.slp as slp

    monkeypatch.setattr(slp, "_EPS_CAP", 1e-3)
    start = random_start(64, 1.0, np.random.default_rng(4))
    scale = np.sqrt(PHI_START / 0.845)
    res = slp.jam_slp(start.position * scale, start.radius, start.box * scale, max_lps=300)
    hist = res.history
    assert any(h["eps_capped"] for h in hist), "the tiny bound should have stopped a step"
    for h in hist:
        assert h["eps"] <= h["eps_bound"] * (1 + 1e-9)
    for a, b in itertools.pairwise(hist):
        if a["eps_capped"]:
            # lifted to the trust region, which widens only if it was the bound
            assert b["eps_bound"] == b["delta"]
            assert b["delta"] >= a["delta"]
    assert res.converged
    n_contacts = len(res.pairs[0])
    assert n_contacts == 2 * int(np.count_nonzero(~res.rattler)) - 1


def test_fire_pair_shifts_give_the_minimum_image_forces():
    """The neighbour list stores each pair's periodic image at its rebuild; the
    forces from it must equal the minimum-image forces bit for bit while no
    particle has moved more than half the skin (the minimiser's trajectory does
    not depend on the skin)."""
    from packings.harmonic import _NeighbourList, harmonic_forces

    rng = np.random.default_rng(0)
    start = random_start(256, 1.0, rng)
    scale = np.sqrt(PHI_START / 0.86)
    pos, box = start.position * scale, start.box * scale
    nl = _NeighbourList(start.radius, box, skin=0.3)
    i, j, sigma, shift = nl.pairs(pos)
    moved = pos + rng.uniform(-0.07, 0.07, pos.shape)  # below skin / 4 per component
    fast, e_fast = harmonic_forces(moved, box, i, j, sigma, shift)
    slow, e_slow = harmonic_forces(moved, box, i, j, sigma)
    np.testing.assert_array_equal(fast, slow)
    assert e_fast == e_slow


def test_soft_jamming_point_brackets_the_jamming_point():
    """The decompression ends on a jammed soft packing within its estimated
    distance ``d`` of the soft jamming point: dilated by ``d / 2`` and relaxed,
    it stays jammed (``sqrt(E/N)`` follows the linear law, ~``slope d / 2``);
    dilated by ``2 d`` it unjams (relaxed to forces 1e-5 of the law's overlaps,
    the energy collapses). A slope guess 4x too small makes the first dilation
    overshoot into the unjammed phase: the protocol must see that (the energy
    misses the linear law) and aim shorter, rather than carry on from an
    unjammed packing as its earlier energy threshold did."""
    from packings.harmonic import minimize_harmonic
    from packings.protocols.soft import soft_jamming_point

    def relaxed_root_energy(point, radius, s):
        res = minimize_harmonic(
            point.position * (1 + s),
            radius,
            point.box * (1 + s),
            force_tol=1e-5 * point.slope * point.distance,
            step_tol=0,
        )
        return np.sqrt(res.energy_per_particle)

    for seed, slope in ((0, 1.3), (1, 1.3), (0, 0.3)):
        start = random_start(128, 1.0, np.random.default_rng(seed))
        scale = np.sqrt(PHI_START / 0.85)
        box = start.box * scale
        soft = minimize_harmonic(start.position * scale, start.radius, box, force_tol=1e-6)
        point = soft_jamming_point(
            soft.position,
            start.radius,
            box,
            energy_per_particle=soft.energy_per_particle,
            slope=slope,
        )
        assert point.converged and 0 < point.distance < 1e-6
        law = point.slope * point.distance
        # the law's slope is measured to ~10 % between states; a factor 2 is safe
        assert relaxed_root_energy(point, start.radius, 0.5 * point.distance) > 0.25 * law
        assert relaxed_root_energy(point, start.radius, 2.0 * point.distance) < 1e-2 * law


def test_soft_jamming_point_is_independent_of_the_disk_order():
    """The decompressions run on the disks in a spatial order of their own and
    return them in the caller's: relabelling the input disks must relabel the
    output exactly, bit for bit (the internal order, hence every FIRE step, is
    the same for both labellings)."""
    from packings.harmonic import minimize_harmonic
    from packings.protocols.soft import soft_jamming_point

    start = random_start(128, 1.0, np.random.default_rng(2))
    scale = np.sqrt(PHI_START / 0.85)
    box = start.box * scale
    soft = minimize_harmonic(start.position * scale, start.radius, box, force_tol=1e-6)
    perm = np.random.default_rng(7).permutation(128)
    a = soft_jamming_point(
        soft.position, start.radius, box, energy_per_particle=soft.energy_per_particle
    )
    b = soft_jamming_point(
        soft.position[perm], start.radius[perm], box, energy_per_particle=soft.energy_per_particle
    )
    assert a.n_minimisations > 1
    assert np.array_equal(a.position[perm], b.position)
    assert np.array_equal(a.box, b.box) and a.energy_per_particle == b.energy_per_particle


@pytest.mark.parametrize("solver", ["ipm", "hipo"])
def test_soft_protocol_recovers_from_an_unknown_lp_status(solver):
    """Seeds 1 to 3 at N = 64 start their LPs from overlaps ~1e-8 with trust
    regions ~1e-6; before the LPs were posed in trust-region units, the
    interior point without presolve ended there with status "Unknown" and the
    solver had to re-solve. Both interior points must jam them."""
    for seed in (1, 2, 3):
        p = generate_packing(n=64, rng=seed, protocol="soft", solver=solver)
        assert p.n_contacts == 2 * p.n_backbone - 1
        assert p.attrs["lp_solver"] == solver


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hipo_interior_solution_has_the_vertex_active_set(seed):
    """HiPO runs without crossover: its solution is interior, with every dual
    and slack positive. Read by strict complementarity (dual over the largest
    against slack over the trust region), its contacts and trust-region bounds
    must be exactly those of IPX's vertex, and its strain the same to the
    tolerances both hold rows to (1e-10 in units of delta, and HiPO's duality
    gap of 1e-12). The LPs are large growth steps from below jamming, with
    tens of contacts and of bound displacements, none of them degenerate."""
    pos, radius, box = _relaxed_below_jamming(seed)
    delta = 0.05
    vertex = growth_lp_step(pos, radius, box, delta=delta, solver=LPSolver(), scaled=True)
    interior = growth_lp_step(
        pos, radius, box, delta=delta, solver=LPSolver(solver="hipo"), scaled=True
    )
    assert vertex.active.sum() > 50 and vertex.bound_active.sum() > 0
    assert np.array_equal(vertex.active, interior.active)
    assert np.array_equal(vertex.bound_active, interior.bound_active)
    assert abs(vertex.eps - interior.eps) <= 1e-10 * delta


def test_hipo_interior_solution_finds_the_contacts_of_a_jammed_packing():
    """A jammed packing nudged by 1e-8 and dilated by 1e-8: the growth LP must
    find its contact network again, isostatic with one self-stress, from HiPO's
    interior solution as from IPX's vertex."""
    from pathlib import Path

    from packings import read_packing

    p = read_packing(Path(__file__).parent / "data" / "square_jammed.nc")
    rng = np.random.default_rng(0)
    pos = p.position + 1e-8 * rng.standard_normal(p.position.shape)
    box = p.box_length * (1.0 + 1e-8)
    steps = [
        growth_lp_step(pos, p.radius, box, delta=1e-6, solver=LPSolver(solver=s), scaled=True)
        for s in ("ipm", "hipo")
    ]
    for lp in steps:
        key = np.sort(lp.pairs.i[lp.active] * p.n_particles + lp.pairs.j[lp.active])
        assert np.array_equal(key, np.sort(p.contact_i * p.n_particles + p.contact_j))
        assert not lp.bound_active.any()


def test_hipo_without_highspy_extras_names_the_package(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "highspy_extras" else real(name, *a),
    )
    with pytest.raises(ImportError, match="highspy-extras"):
        LPSolver(solver="hipo")
    with pytest.raises(ValueError, match="unknown LP solver 'clp'"):
        LPSolver(solver="clp")
    with pytest.raises(ValueError, match="unknown LP solver 'clp'"):
        generate_packing(n=64, rng=0, protocol="soft", solver="clp")
