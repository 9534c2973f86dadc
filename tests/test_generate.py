"""Checks every generated packing must pass, for every protocol and convention."""

import itertools

import numpy as np
import pytest
import scipy.linalg as la

from packings import (
    Packing,
    bond_order,
    compatibility_matrix,
    maxwell_count,
    rigidity_report,
    self_stress,
)
from packings.contacts import MIN_SEPARATION_GENERATED
from packings.geometry import near_pairs

KINDS = [
    ("slp", "jammed", 2),
    ("slp", "paper", 2),
    ("soft", "jammed", 2),
    ("soft", "paper", 2),
    ("paper", "paper", 2),
    ("paper", "jammed", 2),
    ("slp", "jammed", 3),
    ("slp", "paper", 3),
    ("soft", "jammed", 3),
    ("soft", "paper", 3),
    ("paper", "jammed", 3),
]


def _C(p):
    return compatibility_matrix(
        p.position, p.box_length, p.contact_i, p.contact_j, particles=p.backbone
    )


@pytest.mark.parametrize(("protocol", "convention", "dim"), KINDS)
def test_packing_is_marginally_jammed(packings_by_kind, protocol, convention, dim):
    p = packings_by_kind(protocol, convention, dim=dim)
    assert p.dim == dim and p.position.shape[1] == dim
    geo = near_pairs(p.position, p.radius, p.box_length, 0.0)
    assert len(geo.gap) == 0 or -geo.gap.min() <= 1e-10, "overlap beyond 1e-10"
    M, Nc = p.n_backbone, p.n_contacts
    assert maxwell_count(Nc, M, dim=dim) == convention
    # Maxwell: d(M - 1) + 1 at the jamming point, one fewer in the paper's convention
    assert Nc == dim * (M - 1) + (1 if convention == "jammed" else 0)
    z = np.bincount(p.contact_i, minlength=p.n_particles) + np.bincount(
        p.contact_j, minlength=p.n_particles
    )
    assert z[p.backbone].min() >= dim + 1
    assert np.all(z[p.rattler] == 0)
    # contacts are well separated from open pairs
    assert (
        p.attrs["smallest_open_gap"] / p.attrs["largest_contact_gap"] >= MIN_SEPARATION_GENERATED
    )

    rep = rigidity_report(_C(p), dim=dim)
    # rank cut at eps * size * s_max (roundoff of a dense SVD); only the d
    # uniform translations are free
    assert rep.rank == dim * M - dim
    assert rep.n_zero_modes == dim
    assert rep.condition_number is not None and np.isfinite(rep.condition_number)
    if convention == "jammed":
        assert rep.n_self_stress == 1
        assert rep.min_stress > 0, "the state of self-stress must be all positive"
    else:
        assert rep.n_self_stress == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_self_stress_matches_dense_null_space(packings_by_kind, dim):
    p = packings_by_kind("slp", "jammed", dim=dim)
    C = _C(p)
    sigma = self_stress(C, dim=dim)
    # dense: left null vector of C from the SVD of C^T
    u = la.null_space(C.toarray().T)
    assert u.shape[1] == 1
    cos = abs(float(u[:, 0] @ sigma))
    # angle between the two unit vectors ~ eps * condition number of C
    cond = rigidity_report(C, dim=dim).condition_number
    assert 1 - cos <= 100 * np.finfo(float).eps * cond
    assert np.linalg.norm(C.T @ sigma) <= 100 * np.finfo(float).eps * cond


def test_paper_protocol_halves_its_step_on_failure_and_grows_it_back():
    """The paper's rule: an infeasible LP halves the compression step. The one
    departure: after an accepted compression the step doubles (up to the first
    step), so that a step halved early does not stay small for the whole run."""
    from packings.harmonic import minimize_harmonic
    from packings.protocols.generate import random_start
    from packings.protocols.paper import jam_paper

    start = random_start(32, 1.0, np.random.default_rng(3))
    init = minimize_harmonic(start.position, start.radius, start.box, step_tol=1e-5)
    res = jam_paper(init.position, start.radius, start.box, compression_min=1e-6)
    assert res.converged
    steps = [2e-3] + [h["step"] for h in res.history]
    accepted = [h["accepted"] for h in res.history]
    assert not all(accepted), "an infeasible LP must lead to a halved step"
    assert steps[-1] < 1e-6
    for a, b, ok in zip(steps[:-1], steps[1:], accepted, strict=True):
        assert b == (min(2e-3, 2 * a) if ok else a / 2)
    assert any(b > a for a, b in itertools.pairwise(steps)), "the step never grew back"


@pytest.mark.parametrize("convention", ["jammed", "paper"])
def test_paper_protocol_ends_at_a_clean_jamming_point(convention):
    """A realisation whose paper-protocol end state used to leave contacts and
    near-contacts unseparated (largest contact gap 6.7e-9 against smallest open
    gap 2.2e-6): finished at its exact jamming point, its contacts are at
    roundoff and three decades or more below every open pair, in either
    convention."""
    from packings import generate_packing

    p = generate_packing(n=108, rng=3510005847180204207, protocol="paper", convention=convention)
    assert maxwell_count(p.n_contacts, p.n_backbone) == convention
    assert p.attrs["largest_contact_gap"] < 1e-12
    assert (
        p.attrs["smallest_open_gap"] / p.attrs["largest_contact_gap"] >= MIN_SEPARATION_GENERATED
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_packing_fraction_in_literature_range(packings_by_kind, seed):
    """Radii uniform in [0.5, 1]: phi_J ~ 0.84, single packings at N = 256 to 1024
    scatter between ~0.835 and ~0.845 (Meer et al., arXiv 2404.02316)."""
    p = packings_by_kind("slp", "jammed", n=256, seed=seed)
    assert 0.835 <= p.packing_fraction <= 0.845


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sphere_packing_fraction_in_literature_range(packings_by_kind, seed):
    """The 50:50 mixture of radii 1 : 1.4: phi_J ~ 0.64-0.65 (O'Hern et al., PRE 68,
    011306, 2003); single packings of N = 256 scatter by ~0.005 about it."""
    p = packings_by_kind("soft", "jammed", dim=3, seed=seed)
    assert p.attrs["radii"] == "bidisperse"
    assert set(np.round(p.radius, 12)) == {1.0, round(1 / 1.4, 12)}
    assert 0.635 <= p.packing_fraction <= 0.655


def _fcc(cells: int):
    """Face-centred cubic spheres of radius 1, touching their 12 neighbours."""
    a = 2.0 * np.sqrt(2.0)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    corner = np.array(list(itertools.product(range(cells), repeat=3)))
    position = ((corner[:, None, :] + basis[None]) * a).reshape(-1, 3)
    return position, np.full(3, cells * a)


def _crystal(position, box):
    radius = np.ones(len(position))
    pairs = near_pairs(position, radius, box, 1e-9)  # the lattice's touching neighbours
    return Packing(
        position=position,
        radius=radius,
        box_length=box,
        rattler=np.zeros(len(position), dtype=bool),
        contact_i=pairs.i,
        contact_j=pairs.j,
    )


def test_bond_order_of_crystals_is_the_known_value():
    fcc = _crystal(*_fcc(4))
    assert fcc.n_contacts == 6 * fcc.n_particles
    # Q_6(fcc) = 0.57452 (Steinhardt, Nelson & Ronchetti 1983), to the digits quoted
    assert bond_order(fcc) == pytest.approx(0.57452, abs=5e-6)
    rows, cols = 6, 6
    tri = np.array(
        [[2.0 * i + (j % 2), np.sqrt(3.0) * j] for i in range(cols) for j in range(rows)]
    )
    triangular = _crystal(tri, np.array([2.0 * cols, np.sqrt(3.0) * rows]))
    assert bond_order(triangular) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(("protocol", "seed"), [("soft", 0), ("soft", 1), ("soft", 2), ("slp", 0)])
def test_sphere_packings_are_amorphous(packings_by_kind, protocol, seed):
    """No crystallisation: for B bonds of independent directions B Q_6^2 has mean 1 (a
    chi^2 of 13 degrees of freedom over 13), so Q_6 sqrt(B) above 5 would be a 25-sigma
    excess; fcc has Q_6 = 0.57, i.e. 15 there."""
    p = packings_by_kind(protocol, "jammed", dim=3, seed=seed)
    assert bond_order(p) * np.sqrt(p.n_contacts) < 5.0
