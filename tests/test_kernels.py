"""The compiled (numba) soft-disk kernels against the NumPy reference."""

import numpy as np
import pytest

from packings.geometry import near_pairs
from packings.harmonic import _NeighbourList, harmonic_forces, minimize_harmonic
from packings.protocols._kernels import build_pairs, fire_minimize, pair_forces


def _configuration(seed, n, *, spread, box_aspect=1.0, phi=0.9):
    """Random disks with radii spanning ``spread`` (max / min), some placed far
    outside the box (unwrapped positions, as the minimiser keeps them)."""
    rng = np.random.default_rng(seed)
    radius = np.exp(rng.uniform(0.0, np.log(spread), n))
    radius /= radius.max()
    area = np.pi * np.sum(radius**2) / phi
    ly = np.sqrt(area / box_aspect)
    box = np.array([box_aspect * ly, ly])
    pos = rng.uniform(0.0, 1.0, (n, 2)) * box
    # periodic images: shift a third of the particles by whole boxes
    k = rng.integers(-2, 3, (n, 2)) * (rng.uniform(size=(n, 1)) < 1 / 3)
    return pos + k * box, radius, box


CASES = [
    (0, 64, 1.0, 1.0),
    (1, 300, 2.0, 1.0),
    (2, 500, 20.0, 1.0),  # very unequal radii
    (3, 400, 100.0, 3.0),  # and an elongated box
    (4, 40, 5.0, 1.0),  # too few cells: all pairs
    (5, 2000, 1.4, 0.5),
]


@pytest.mark.parametrize(("seed", "n", "spread", "aspect"), CASES)
def test_pairs_match_near_pairs(seed, n, spread, aspect):
    pos, radius, box = _configuration(seed, n, spread=spread, box_aspect=aspect)
    skin = 0.3
    i, j, sigma, shift = build_pairs(pos, radius, box, skin)
    nl = _NeighbourList(radius, box, skin)
    ri, rj, rsigma, rshift = nl.pairs(pos)
    np.testing.assert_array_equal(i, ri)
    np.testing.assert_array_equal(j, rj)
    np.testing.assert_array_equal(sigma, rsigma)
    np.testing.assert_array_equal(shift, rshift)
    # the shifts put every pair at its minimum image
    d = pos[j] - pos[i] + shift
    assert np.all(np.abs(d) <= 0.5 * box + 1e-12)


@pytest.mark.parametrize(("seed", "n", "spread", "aspect"), CASES)
def test_forces_and_energy_match_numpy(seed, n, spread, aspect):
    pos, radius, box = _configuration(seed, n, spread=spread, box_aspect=aspect)
    geo = near_pairs(pos, radius, box, 0.3)
    sigma = radius[geo.i] + radius[geo.j]
    ref, e_ref = harmonic_forces(pos, box, geo.i, geo.j, sigma)
    i, j, sig, shift = build_pairs(pos, radius, box, 0.3)
    force, energy = pair_forces(pos, i, j, sig, shift)
    # same pairs, same order, same arithmetic: the forces are bit-identical
    np.testing.assert_array_equal(force, ref)
    # the energy is summed sequentially, not pairwise
    assert energy == pytest.approx(e_ref, rel=1e-12, abs=0)
    assert e_ref > 0 and np.abs(ref).max() > 0
    # Newton's third law: the forces sum to zero (to rounding)
    assert np.abs(force.sum(axis=0)).max() <= 1e-12 * np.abs(force).sum()


def test_moved_pairs_keep_their_images():
    """Between rebuilds the stored shifts stay valid for displacements below a
    quarter of the skin per component (what the rebuild criterion allows)."""
    pos, radius, box = _configuration(7, 500, spread=10.0)
    i, j, sig, shift = build_pairs(pos, radius, box, 0.3)
    moved = pos + np.random.default_rng(0).uniform(-0.07, 0.07, pos.shape)
    force, energy = pair_forces(moved, i, j, sig, shift)
    ref, e_ref = harmonic_forces(moved, box, i, j, sig)
    np.testing.assert_array_equal(force, ref)
    assert energy == pytest.approx(e_ref, rel=1e-12)


@pytest.mark.parametrize("method", ["fire", "gradient"])
def test_minimiser_backends_agree(method):
    """Same steps on the same forces; only FIRE's power and norms are summed in
    a different order, so the two relaxations agree to well within tolerance."""
    pos, radius, box = _configuration(8, 200, spread=2.0, phi=0.86)
    kw = dict(method=method, force_tol=1e-9, step_tol=0.0, max_steps=100_000)
    if method == "gradient":
        kw.update(force_tol=0.0, step_tol=1e-6, dt=0.05)
    fast = minimize_harmonic(pos, radius, box, backend="compiled", **kw)
    slow = minimize_harmonic(pos, radius, box, backend="numpy", **kw)
    assert fast.converged and slow.converged
    assert fast.energy_per_particle == pytest.approx(slow.energy_per_particle, rel=1e-6)
    if method == "gradient":
        # no scalar reductions in the update: bit-identical trajectories (so
        # the paper protocol's start is the same as with the NumPy loop)
        assert fast.n_steps == slow.n_steps
        np.testing.assert_array_equal(fast.position, slow.position)


def test_minimiser_is_deterministic():
    pos, radius, box = _configuration(9, 300, spread=1.5, phi=0.87)
    a = fire_minimize(pos, radius, box, False, 0.0, 1e-8, 0.05, 50_000, 0.3)
    b = fire_minimize(pos, radius, box, False, 0.0, 1e-8, 0.05, 50_000, 0.3)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1:] == b[1:]


def test_unknown_backend():
    pos, radius, box = _configuration(0, 20, spread=1.0)
    with pytest.raises(ValueError, match="backend"):
        minimize_harmonic(pos, radius, box, backend="cuda")
