"""The density of decay rates g(kappa) (transfer.rate_density, theory.bloch): the
estimator's sums, the strips of a deformed kagome lattice against its exact Bloch
density, and a long packing's Lyapunov rates against its end problem's rates."""

import numpy as np
import pytest

from packings import TWISTED, generate_packing, kagome_cell, kagome_lattice
from theory import bloch_rate_counting, bloch_rate_density, continuum_limit, free_mode_rates
from transfer import (
    cut_packing,
    lyapunov_rates,
    rate_counting,
    rate_density,
    strip_spectrum,
)

# a polarized lattice besides the twisted one: its rates are not symmetric about zero
CELLS = {"twisted": TWISTED, "polarized": kagome_cell(0.1, -0.1, 0.1, 0.0)}


def test_density_integrates_to_the_rates_per_unit_width():
    rng = np.random.default_rng(0)
    rates = [rng.normal(size=n) for n in (7, 11, 9)]
    widths = [5.0, 8.0, 6.5]
    edges = np.linspace(-10, 10, 41)  # every rate inside
    g = rate_density(rates, widths, edges=edges)
    want = np.mean([len(r) / w for r, w in zip(rates, widths, strict=True)])
    assert np.sum(g.density * np.diff(edges)) == pytest.approx(want, rel=1e-12)
    above, _ = rate_counting(rates, widths, kappa=np.array([-10.0, 10.0]))
    assert above == pytest.approx([want, 0.0], abs=1e-12)


def test_bad_rates_are_refused():
    with pytest.raises(ValueError, match="one width per realisation"):
        rate_density([np.ones(3)], [1.0, 2.0], edges=np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="finite"):
        rate_density([np.array([np.nan])], [1.0], edges=np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="ascending"):
        rate_density([np.ones(3)], [1.0], edges=np.array([1.0, 0.0]))


def test_bloch_density_is_finite_at_zero_as_the_continuum_says():
    """The twisted kagome's rates are +- c |q| near q = 0, so g(0+) = 1/(pi c): two
    branches (q and -q) of dq/dkappa = 1/c, over 2 pi."""
    c, delta, n_q = continuum_limit(TWISTED), 0.1, 8192
    g = bloch_rate_density(TWISTED, np.array([0.0, delta]), n_q=n_q)[0]
    # the Riemann sum misses at most one point per end of the four branch intervals in
    # the bin; kappa(q) = c |q| (1 + O(q^2)) in lattice units (spacing 1) gives a
    # relative error of order delta^2 over the bin
    tol = 4.0 / (n_q * delta) + delta**2 / (np.pi * c)
    assert abs(g - 1.0 / (np.pi * c)) <= tol


def _pieces(cell) -> int:
    """Monotone pieces of the Bloch branches kappa_b(q): the indicator of
    kappa_b(q) > kappa is a union of at most this many intervals."""
    k = free_mode_rates(cell, 4096).kappa[1:]  # q = 0 holds the translations
    n = 0
    for b in range(k.shape[1]):
        d = np.diff(k[:, b])
        d = d[np.abs(d) > 0]
        n += 1 + int(np.count_nonzero(np.diff(np.sign(d)) != 0))
    return n


@pytest.mark.parametrize("name", sorted(CELLS))
def test_strip_rates_have_the_bloch_density(name):
    """A lattice strip W cells wide samples the Bloch branches at W wavenumbers: its
    integrated density differs from the infinite strip's by at most one rate per
    monotone piece of a branch, plus the two translations at q = 0, over W."""
    cell, width = CELLS[name], 8
    net = kagome_lattice(cell, width=width, rows=24)
    h = float(net.attrs["row_spacing"])
    spec = strip_spectrum(
        cut_packing(net), strip_width=2 * h, shared_layer=h, end_layer=h, quotient="layers"
    )
    kappa = np.linspace(-3.0, 3.0, 2001)
    measured, _ = rate_counting([spec.kappa], [width], kappa=kappa)
    exact = bloch_rate_counting(cell, kappa)
    assert np.max(np.abs(measured - exact)) <= (_pieces(cell) + 2) / width


def test_lyapunov_rates_equal_the_end_problem_rates_in_a_long_packing():
    """The interior mean of the local strip rates and the end problem's rates of the
    same strips are two estimates of one spectrum; they agree within the local rates'
    block standard errors (4 of them: a two-sided 6e-5 chance for Gaussian errors)."""
    p = generate_packing(n=1654, aspect=16.0, rng=1, protocol="soft")
    spec = strip_spectrum(cut_packing(p), quotient="layers")
    lyap = lyapunov_rates(spec)
    assert len(lyap) == len(spec.kappa) > 0
    assert np.all(np.abs(lyap - spec.kappa) <= 4.0 * spec.kappa_stderr)


def test_a_short_strip_has_no_interior():
    p = generate_packing(n=128, rng=0)
    spec = strip_spectrum(cut_packing(p), quotient="layers")
    with pytest.raises(ValueError, match="no interior"):
        lyapunov_rates(spec, skip=spec.local_kappa.shape[0])
