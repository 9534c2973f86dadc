"""The transfer pipeline on kagome lattices, against the exact Bloch analysis.

``theory.bloch`` computes the free modes' decay rates of a lattice periodic along the
edge from det C(q, lambda) = 0, independently of the transfer code; these tests
hold the strip product, the direct method and the pessimistic basis to them.

Tolerances. The per-strip transfer rates are eigenvalues of a ~2W x 2W matrix
built from orthonormal bases accurate to ~1e-14, so they carry errors of a few
1e-14 relative (measured <= 7e-14 at W = 64); the test asks 1e-8, a
million times looser than the data and a million times tighter than
any finite-depth effect. The finite-depth exponents differ from the rates by
the end layers' correction c / d (d the distance between the end layers), with
c measured 0.0121 for every depth: the test asks that d * error stays within
10% of its value at the smallest depth while the error itself falls 4x.
"""

import numpy as np
import pytest

from packings import kagome_cell, kagome_lattice
from packings.networks.lattices import ROW_SPACING, TWISTED
from packings.regression import fit_line
from theory.bloch import continuum_limit, free_mode_counts, free_mode_rates
from transfer import analyze_modes, cut_packing, direct_decay_rates, strip_spectrum

H = ROW_SPACING
# strips one row apart, shared and end layers one row thick (longest bond 0.52)
SLICING = dict(strip_width=2 * H, shared_layer=H, end_layer=H)
POLAR_LEFT = kagome_cell(0.1, -0.1, 0.1, 0.05)


def _bloch(cell, width):
    """The exact rates of the free modes, descending (q = 0, the translations, left out)."""
    k = np.sort(free_mode_rates(cell, width).kappa.ravel())[::-1]
    return k[np.abs(k) > 1e-6]


def _strips(cell, width, rows, **kw):
    cut = cut_packing(kagome_lattice(cell, width=width, rows=rows))
    return strip_spectrum(cut, **SLICING, quotient="layers", periodic_depth=True, **kw)


@pytest.mark.parametrize("x", [0.05, 0.1, 0.2])
@pytest.mark.parametrize("width", [4, 7])
def test_local_rates_are_the_bloch_rates(x, width):
    cell = kagome_cell(x, x, x, 0.0)
    sp = _strips(cell, width, 16)
    ref = _bloch(cell, width)
    assert sp.periodic_kappa.shape == (sp.slicing.n_strips - 2, len(ref))
    assert np.all(np.isfinite(sp.periodic_kappa))
    rel = np.abs(sp.periodic_kappa - ref) / np.abs(ref)
    assert rel.max() < 1e-8


def test_local_rates_in_the_translation_convention_add_the_two_translations():
    cut = cut_packing(kagome_lattice(TWISTED, width=5, rows=12))
    sp = strip_spectrum(cut, **SLICING, periodic_depth=True)
    ref = np.sort(free_mode_rates(TWISTED, 5).kappa.ravel())[::-1]  # with q = 0's two zeros
    # the double root lambda = 1 of q = 0 is known to sqrt(eps) only in theory.bloch
    np.testing.assert_allclose(
        sp.periodic_kappa, np.broadcast_to(ref, sp.periodic_kappa.shape), atol=1e-7
    )


def test_finite_depth_exponents_approach_the_rates_as_one_over_depth():
    ref = _bloch(TWISTED, 6)
    d, err = [], []
    for rows in (12, 24, 48):
        sp = _strips(TWISTED, 6, rows)
        assert sp.n_free_modes == len(ref) == 10 and sp.n_finite == 0
        d.append(sp.distance)
        err.append(np.abs(sp.kappa - ref).max())
    d, err = np.array(d), np.array(err)
    assert err[-1] < err[0] / 4
    scaled = d * err
    assert np.all(np.abs(scaled / scaled[0] - 1) < 0.1), scaled


def test_layers_quotient_has_no_precision_floor():
    # kappa d = 0.94 * 87 = 82 > ln(1/eps) = 36: the translation convention's
    # orthogonal projection caps zero-mean modes near ln(1/eps) / d, the layer
    # quotient does not (see docs/methods.md)
    ref = _bloch(TWISTED, 2)
    cut = cut_packing(kagome_lattice(TWISTED, width=2, rows=102))
    layers = strip_spectrum(cut, **SLICING, quotient="layers")
    assert np.abs(layers.kappa - ref).max() * layers.distance < 0.02
    capped = strip_spectrum(cut, **SLICING)
    assert np.abs(capped.kappa).max() < 1.2 * np.log(1 / np.finfo(float).eps) / capped.distance


def test_direct_method_agrees_with_the_strips_within_its_precision():
    cut = cut_packing(kagome_lattice(TWISTED, width=4, rows=14))
    strips = strip_spectrum(cut, **SLICING)
    direct = direct_decay_rates(cut, end_layer=H)
    assert direct.n_free_modes == strips.n_free_modes == 6
    np.testing.assert_allclose(
        direct.kappa, strips.kappa, atol=max(direct.kappa_rounding.max(), 1e-12)
    )


def test_disordered_kagome_strips_equal_direct():
    net = kagome_lattice(TWISTED, width=5, rows=12, disorder=0.02, rng=4)
    cut = cut_packing(net)
    strips = strip_spectrum(cut, **SLICING)
    direct = direct_decay_rates(cut, end_layer=H)
    assert strips.n_free_modes == direct.n_free_modes
    np.testing.assert_allclose(
        direct.kappa, strips.kappa, atol=max(direct.kappa_rounding.max(), 1e-12)
    )
    # disorder breaks the Bloch degeneracies but not the count
    assert strips.n_free_modes == 2 * 5 - 2


def test_mode_counts_per_edge_and_a_polarized_lattice():
    width = 6
    tw = _strips(TWISTED, width, 16)
    n_left, n_right = free_mode_counts(TWISTED, width)
    assert (np.count_nonzero(tw.kappa > 0), np.count_nonzero(tw.kappa < 0)) == (n_left, n_right)
    pol = _strips(POLAR_LEFT, width, 16)
    assert free_mode_counts(POLAR_LEFT, width) == (2 * width - 2, 0)
    # one-sided: every free mode decays from the left face
    assert pol.n_free_modes == 2 * width - 2 and np.all(pol.kappa > 0)
    np.testing.assert_allclose(
        np.sort(pol.periodic_kappa[2]), np.sort(_bloch(POLAR_LEFT, width)), rtol=1e-8
    )


def test_continuum_limit_from_the_strips():
    # kappa(q) / q -> c = 1 for the twisted kagome (conformal), with an O(q^2)
    # correction: the slowest rate at W and 2W approaches c four times closer
    c = continuum_limit(TWISTED)
    dev = []
    for width in (16, 32):
        sp = _strips(TWISTED, width, 8)
        slowest = np.abs(sp.periodic_kappa[1]).min()
        dev.append(abs(slowest / (2 * np.pi / width) - c))
    assert abs(c - 1) < 1e-10
    assert 3.6 < dev[0] / dev[1] < 4.4


def test_pessimistic_basis_follows_the_bloch_staircase():
    """The basis of the twisted kagome holds the exact rates in order: at each
    label p the fitted kappa is the Bloch rate of the same rank (finite-depth
    fit error ~1%), so its chi W is what the Bloch rates predict at the basis'
    own labels. The greedy side choice of the basis places p = 0 off the
    middle for this exactly symmetric spectrum (labels -8..5 at W = 8), which is
    why chi W differs from the symmetric staircase's value."""
    width = 8
    res = analyze_modes(kagome_lattice(TWISTED, width=width, rows=20), spectrum=False)
    p, kappa = res.basis.p, res.decay.kappa
    order = np.argsort(p)
    exact = np.sort(_bloch(TWISTED, width))  # ascending, like kappa against p
    np.testing.assert_allclose(kappa[order], exact, rtol=0.02)
    near = np.abs(p[order]) <= 5
    predicted = fit_line(p[order][near].astype(float), exact[near]).slope
    measured = res.chi.slope
    # the fitted kappas carry ~1% errors; the slope over 11 points inherits them
    assert abs(measured - predicted) < 0.05 * abs(predicted)


# The end layers' correction to the finite-depth exponents is c / d with c = 0.0121
# at every depth for layers one row thick (test above); 10% of it covers the
# rounding of the rates (far below it where nothing warns).
END_CORRECTION = 0.0121 * 1.1


def _spectrum_cli(tmp_path, capsys, rows, *options):
    from packings.io.files import read_dataset
    from transmissibility.cli import main

    net = tmp_path / f"kagome{rows}.nc"
    assert main(["lattice", "--width", "4", "--rows", str(rows), "--out", str(net)]) == 0
    capsys.readouterr()
    out = tmp_path / f"s{rows}.nc"
    assert main(["spectrum", str(net), "--out", str(out), *options]) == 0
    printed = capsys.readouterr()
    return read_dataset(out), printed.out, printed.err


def test_spectrum_of_a_network_file_runs_with_the_defaults(tmp_path, capsys):
    """No options: the layers come from the lattice's rows (not from radii it does not
    have), the output says so, and the rates are the Bloch rates."""
    ds, out, err = _spectrum_cli(tmp_path, capsys, 12)
    assert err == ""
    assert ds.attrs["end_layer"] == ds.attrs["shared_layer"] == H
    assert ds.attrs["strip_width"] == 2 * H
    assert "row spacing" in ds.attrs["layer_defaults"] and "row spacing" in out
    assert ds["kappa"].attrs["units"] == "1 / length"
    ref = _bloch(TWISTED, 4)
    assert len(ds["kappa"]) == len(ref)
    assert np.abs(ds["kappa"].values - ref).max() * ds.attrs["distance"] < END_CORRECTION


def test_rates_near_the_translation_floor_are_warned_about_with_the_fix(tmp_path, capsys):
    """kappa d = 0.94 * 33.8 = 31.8: the translation quotient's rounding of zero-mean modes
    (eps exp(kappa d), measured 4e-4 here) reaches a tenth of the end correction; the
    command says so and names the layer quotient, which has no floor."""
    ds, _, err = _spectrum_cli(tmp_path, capsys, 40)
    assert err.count("\n") == 1 and err.startswith("warning:") and "--quotient layers" in err
    assert "--quotient layers" in ds.attrs["warning"]
    fixed, _, err = _spectrum_cli(tmp_path, capsys, 40, "--quotient", "layers")
    assert err == "" and fixed.attrs["warning"] == ""
    ref = _bloch(TWISTED, 4)
    assert np.abs(fixed["kappa"].values - ref).max() * fixed.attrs["distance"] < END_CORRECTION


def test_no_floor_warning_for_modes_that_pair_with_the_translations():
    """A packing's free modes have O(1) face means (measured 0.95 to 1): they pair with
    the translations, the convention has no floor for them, and the warning cannot
    fire whatever kappa d; a lattice's are zero to roundoff (measured 1e-15)."""
    from packings import generate_packing
    from transfer import strip_decay_rates
    from transfer.strips import ZERO_FACE_MEAN

    cut = cut_packing(generate_packing(n=64, rng=5, call="pytest"))
    assert strip_spectrum(cut).face_mean > 1e-3 > ZERO_FACE_MEAN
    spec = strip_decay_rates(cut)
    assert spec.warning == ""
    assert "largest radius" in spec.attrs["layer_defaults"]
    lattice = strip_spectrum(cut_packing(kagome_lattice(TWISTED, width=4, rows=6)), **SLICING)
    assert lattice.face_mean < ZERO_FACE_MEAN


def test_the_direct_method_takes_its_end_layer_from_the_network():
    """A lattice's end layer is one row (its bonds are shorter than a row along x), not
    the 3 largest radii of a packing, which a lattice without radii does not have."""
    from transfer import layer_defaults

    net = kagome_lattice(TWISTED, width=3, rows=8)
    res = analyze_modes(net, basis=False, projection=False)
    assert res.spectrum.end_layer == layer_defaults(cut_packing(net)).end_layer
    assert res.spectrum.end_layer == pytest.approx(net.attrs["row_spacing"])
