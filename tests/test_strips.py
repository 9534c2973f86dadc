"""The strip argument (issue 4): exactness, stability, invariants, the QR routine, bad input."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from packings import read_packing
from transfer import ZeroModeError, cut_packing, zero_modes
from transfer.exponents import compare_exponents, direct_exponents, strip_exponents
from transfer.lyapunov import lyapunov_spectrum
from transfer.strips import StripError, longest_contact, slice_strips, strip_spectrum

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def cuts(packings_by_kind):
    return {
        conv: cut_packing(packings_by_kind("slp", conv, n=256)) for conv in ("jammed", "paper")
    }


def _tolerance(direct):
    """Direct exponents carry eps*cond*exp(|e| d)/d of rounding; the strips'
    end problem is exact to far below that. A factor 100 covers the estimate's
    constant."""
    good = np.abs(direct.exponent) < direct.precision_floor
    return 100 * direct.exponent_error[good] + 1e-12


@pytest.mark.parametrize("convention", ["jammed", "paper"])
def test_strips_equal_the_direct_spectrum(cuts, convention):
    cut = cuts[convention]
    s = strip_exponents(cut)
    d = direct_exponents(cut)
    diff = compare_exponents(s, d)
    assert len(diff) >= 5
    assert np.all(np.abs(diff) <= _tolerance(d))
    assert np.all(np.diff(s.exponent) <= 0)


def test_strips_do_not_depend_on_the_slicing(cuts):
    """Exact composition: the strip width and the shared-layer thickness change
    nothing beyond rounding (the end layers are fixed)."""
    cut = cuts["paper"]
    ref = strip_exponents(cut).exponent
    ell = longest_contact(cut)
    for kwargs in ({"strip_width": 10.0}, {"strip_width": 15.0}, {"overlap": ell + 2.0}):
        other = strip_exponents(cut, **kwargs).exponent
        np.testing.assert_allclose(other, ref, rtol=1e-9, atol=1e-12)


def test_mirrored_system_negates_the_spectrum(cuts):
    cut = cuts["paper"]
    p = cut.packing
    mirrored = p.position.copy()
    mirrored[:, 0] = np.mod(-mirrored[:, 0], p.box_length[0])
    q = dataclasses.replace(p, position=mirrored)
    a = strip_exponents(cut).exponent
    b = strip_exponents(cut_packing(q)).exponent
    np.testing.assert_allclose(b, -a[::-1], rtol=1e-8, atol=1e-10)


def test_mode_count_adds_up(cuts):
    """Every free mode is accounted for: exponents (plus the two removed
    translation directions) or deflated finite modes."""
    cut = cuts["jammed"]
    s = strip_spectrum(cut)
    n_free = zero_modes(cut).n_modes
    n_end = n_free + 2  # the end relation holds every free mode and the translations
    assert len(s.exponent) <= n_end - 2
    assert s.n_dying + (s.n_born - s.n_interior) <= n_end
    # each layer carries at most the n + 2 global modes
    assert max(s.layer_dims) <= n_end


def test_stable_against_a_120_digit_reference():
    """Depth six widths. The 120-digit direct computation (tests/data) agrees
    with the double-precision strips to 1e-6 relative or better for every
    exponent; the double-precision direct method reports finite numbers where
    the reference (and the strips) find modes that never reach the far face."""
    ref = json.loads((DATA / "deep_reference.json").read_text())
    cut = cut_packing(read_packing(DATA / ref["packing"]))
    assert cut.depth / cut.width > 5.5
    r = np.array([float(v) for v in ref["exponent"]])
    # the reference caps a vanishing layer amplitude at 1e-95: |r| at that cap is a finite mode
    cap = np.log(1e95) / (cut.depth - ref["layer"])
    finite = np.abs(r) > 0.99 * cap
    s = strip_exponents(cut)
    np.testing.assert_allclose(s.exponent, r[~finite], rtol=1e-6)
    d = direct_exponents(cut)
    assert np.count_nonzero(finite) > 0
    # direct: its values for those modes are finite numbers, off by orders of magnitude
    assert np.all(np.abs(d.exponent[[0, -1]]) < 0.5 * cap)
    assert np.all(np.abs(d.exponent[[0, -1]]) >= d.precision_floor)


def test_lorenz_spectrum():
    """Benettin's QR routine on Lorenz-63 (sigma 10, rho 28, beta 8/3): about
    0.906, 0, -14.57; the sum is exactly -(sigma + 1 + beta) = -13.667 (the
    trace), which RK4 at dt = 0.01 reproduces to ~1e-3."""
    sigma, rho, beta = 10.0, 28.0, 8.0 / 3.0
    dt = 0.01

    def f(u):
        x, y, z = u
        return np.array([sigma * (y - x), x * (rho - z) - y, x * y - beta * z])

    def jac(u):
        x, y, z = u
        return np.array([[-sigma, sigma, 0], [rho - z, -1, -x], [y, x, -beta]])

    def step(u, Q):
        # RK4 for the state and the tangent frame together
        def g(u, Q):
            return f(u), jac(u) @ Q

        k1 = g(u, Q)
        k2 = g(u + 0.5 * dt * k1[0], Q + 0.5 * dt * k1[1])
        k3 = g(u + 0.5 * dt * k2[0], Q + 0.5 * dt * k2[1])
        k4 = g(u + dt * k3[0], Q + dt * k3[1])
        u = u + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        Q = Q + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        return u, Q

    lam, err = lyapunov_spectrum(
        step, np.array([1.0, 1.0, 1.0]), n_steps=30_000, time_step=dt, transient=2000
    )
    assert lam.sum() == pytest.approx(-(sigma + 1 + beta), abs=2e-3)
    # literature: 0.9056, 0, -14.5723; the run's own error bars are ~0.01
    assert abs(lam[0] - 0.9056) < max(4 * err[0], 0.03)
    assert abs(lam[1]) < max(4 * err[1], 0.02)
    assert abs(lam[2] + 14.5723) < max(4 * err[2], 0.05)


def test_bad_slicing_is_refused(cuts):
    cut = cuts["jammed"]
    ell = longest_contact(cut)
    with pytest.raises(StripError, match="not thicker than the longest contact"):
        slice_strips(cut, overlap=0.9 * ell)
    with pytest.raises(StripError, match="larger than the depth"):
        slice_strips(cut, strip_width=2 * cut.depth)


def test_floppy_network_is_refused(cuts):
    p = cuts["paper"].packing
    q = dataclasses.replace(p, contact_i=p.contact_i[4:], contact_j=p.contact_j[4:])
    with pytest.raises(ZeroModeError, match="contacts on 2M"):
        strip_spectrum(cut_packing(q))


def test_one_strip_relation_is_a_zero_mode_space(cuts):
    """A strip's relation columns are orthonormal strip zero modes restricted to
    its two layers: [A; B] is a contraction (singular values <= 1) of full rank."""
    from transfer import strip_relation

    cut = cuts["paper"]
    sl = slice_strips(cut)
    A, B = strip_relation(cut, sl, 0)
    assert A.shape[1] == B.shape[1] > 0
    sv = np.linalg.svd(np.vstack([A, B]), compute_uv=False)
    assert sv.max() <= 1 + 1e-12


def test_cut_position_changes_nothing_beyond_ensemble_noise(packings_by_kind):
    """Two cut lines (x = 0 and x = Lx / 2) on five packings: the fastest and
    slowest exponents agree within three standard errors of the ensemble."""
    fast, slow = {0: [], 1: []}, {0: [], 1: []}
    for seed in range(5):
        p = packings_by_kind("slp", "jammed", n=256, seed=seed)
        for which, x in enumerate((0.0, 0.5 * p.box_length[0])):
            cut = cut_packing(p, cut_x=x)
            e = strip_exponents(cut).exponent * cut.width
            fast[which].append(e[0])
            slow[which].append(e[-1])
    for series in (fast, slow):
        a, b = np.array(series[0]), np.array(series[1])
        se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
        assert abs(a.mean() - b.mean()) < 3 * se


def _mirrored(p):
    pos = p.position.copy()
    pos[:, 0] = np.mod(-pos[:, 0], p.box_length[0])
    return dataclasses.replace(p, position=pos)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_strips_equal_direct_in_both_orientations(packings_by_kind, seed):
    """Mirroring x swaps born and dying modes; a mode that dies far from the left
    face then carries a huge L-value (up to e^36 here), and the double end
    problem can no longer resolve every direction of the end relation. Seed 0
    mirrored used to give exponents off by up to 20 % while its precision floor
    called them sound. The strips must agree with the direct method in both
    orientations."""
    for convention in ("jammed", "paper"):
        p = packings_by_kind("slp", convention, n=256, seed=seed)
        for q in (p, _mirrored(p)):
            cut = cut_packing(q)
            d = direct_exponents(cut)
            diff = compare_exponents(strip_exponents(cut), d)
            assert len(diff) >= 5
            assert np.all(np.abs(diff) <= _tolerance(d)), (convention, q is p)
