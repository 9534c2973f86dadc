"""Checks of the uncut packings against the jamming literature (packings.diagnostics)."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg as la

from packings import Packing, compatibility_matrix
from packings.diagnostics import (
    compression_scaling,
    frequency_density,
    inverse_participation_ratio,
    mode_frequencies,
    plot_compression_scaling,
    plot_frequency_density,
    plot_single_bond_ipr,
    single_bond_ipr,
)
from packings.rigidity import SingularNetworkError


def _C(packing):
    return compatibility_matrix(
        packing.position,
        packing.box_length,
        packing.contact_i,
        packing.contact_j,
        particles=packing.backbone,
    )


def _drop_contacts(packing, drop):
    keep = np.ones(packing.n_contacts, dtype=bool)
    keep[list(drop)] = False
    return dataclasses.replace(
        packing, contact_i=packing.contact_i[keep], contact_j=packing.contact_j[keep]
    )


@pytest.fixture(scope="module")
def compressed(packings_by_kind):
    return compression_scaling(packings_by_kind("slp", "jammed"))


# ---------------------------------------------------------------- frequencies


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("convention", ["jammed", "paper"])
def test_mode_frequencies_drop_exactly_the_translations(packings_by_kind, convention, dim):
    p = packings_by_kind("slp", convention, dim=dim)
    m = p.n_backbone
    omega = mode_frequencies(p)
    assert omega.shape == (dim * m - dim,)
    assert np.all(omega >= 0) and np.all(np.diff(omega) >= 0)
    # independent SVD, padded to the dM eigenvalues of C^T C with exact zeros
    s = np.zeros(dim * m)
    sv = la.svdvals(_C(p).toarray())
    s[: len(sv)] = sv
    s.sort()
    floor = np.finfo(float).eps * dim * m * s[-1]
    assert np.all(s[:dim] <= floor)
    np.testing.assert_allclose(omega, s[dim:], rtol=1e-12)
    # the lowest kept frequency is a real mode, not roundoff: measured 2e-2
    # (jammed) and 6e-4 (paper, one contact opened) against a floor of 1e-13 at
    # N = 128; a floppy mode would sit at the floor (ratio ~1)
    assert omega[0] > 1e6 * floor


def test_frequency_density_is_normalised_and_flat_at_low_frequency(packings_by_kind):
    omega = mode_frequencies(packings_by_kind("slp", "jammed"))
    centres, density = frequency_density(omega, 20)
    width = omega.max() / 20
    assert centres.shape == density.shape == (20,)
    np.testing.assert_allclose(centres[0], width / 2)
    np.testing.assert_allclose(np.sum(density * width), 1.0, rtol=1e-12)
    edges = np.linspace(0, 2 * omega.max(), 7)
    _, d2 = frequency_density(omega, edges)
    np.testing.assert_allclose(np.sum(d2 * np.diff(edges)), 1.0, rtol=1e-12)
    # O'Hern et al.: D(omega) is flat down to low frequency. A flat density puts
    # 10% of the modes below omega_max / 10, a 2D Debye solid (D ~ omega) 1%;
    # measured 7.5-8.5% over 8 slp packings at N = 128 and 256.
    assert np.mean(omega < 0.1 * omega.max()) > 0.05


# ---------------------------------------------------------------- IPR


def test_ipr_of_synthetic_fields():
    m = 37
    uniform = np.tile([3.0, 4.0], (m, 1))  # |u|^2 = 25, all sums exact in binary
    assert inverse_participation_ratio(uniform) == 1.0 / m
    one = np.zeros((m, 2))
    one[5] = [0.3, -1.7]
    assert inverse_participation_ratio(one) == 1.0
    # batched, scale-invariant, and bounded by [1/M, 1] (Cauchy-Schwarz)
    rng = np.random.default_rng(0)
    u = rng.normal(size=(50, m, 2))
    ipr = inverse_participation_ratio(u)
    assert ipr.shape == (50,)
    np.testing.assert_allclose(inverse_participation_ratio(7.5 * u), ipr, rtol=1e-14)
    assert np.all((ipr >= 1 / m) & (ipr <= 1))
    with pytest.raises(ValueError, match="zero displacement"):
        inverse_participation_ratio(np.zeros((m, 2)))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., M, 2 or 3\)"):
        inverse_participation_ratio(np.zeros((m, 4)))


@pytest.mark.parametrize("dim", [2, 3])
def test_single_bond_modes_are_extended(packings_by_kind, dim):
    p = packings_by_kind("slp", "jammed", dim=dim)
    res = single_bond_ipr(p)
    m = p.n_backbone
    assert res.n_backbone == m and res.convention == "jammed"
    assert res.ipr.shape == res.contact.shape == (dim * m - dim,)
    assert np.all((res.ipr > 1 / m) & (res.ipr <= 1))
    # Extended modes have IPR * M of order one (2 for a Gaussian random field).
    # Measured medians 2.4-8.8 over slp packings at N = 256 and 1024 with the
    # strongest contact dropped (3D: 3.1 and 6.3, soft N = 256, seeds 0 and 1); a mode on
    # a handful of particles k would give M / k ~ 20-60 at M ~ 121. The bound 10 keeps a
    # margin over the data.
    assert np.median(res.scaled) < 10
    # and they are many different modes, not one soft mode seen M times:
    # median |cos| with the softest mode 0.33-0.84 over 20 slp packings at
    # N = 256-2048 with the strongest contact dropped, 0.995-1.000 with the
    # weakest (and 0.996-1.000 at N = 128); 0.9 separates the two populations
    assert res.soft_mode_overlap < 0.9


def test_weakest_contact_leaves_one_soft_mode(packings_by_kind):
    # sigma_min(C') <= sqrt(2) |sigma_k| for the dropped contact k: dropping the
    # weakest (paper convention) leaves an isolated soft mode that every column
    # of the inverse follows (measured median |cos| 0.9997-0.9999 at N = 256)
    for res in (
        single_bond_ipr(packings_by_kind("slp", "jammed"), drop="weakest"),
        single_bond_ipr(packings_by_kind("slp", "paper")),
    ):
        assert res.soft_mode_overlap > 0.99  # measured 0.995-1.000, see above
        # most columns one mode: their IPRs agree (a few bonds with tiny
        # self-stress escape it, hence quantiles rather than the spread)
        q10, q50, q90 = np.quantile(res.ipr, [0.1, 0.5, 0.9])
        assert (q90 - q10) / q50 < 0.1
    with pytest.raises(ValueError, match="drop must be"):
        single_bond_ipr(packings_by_kind("slp", "jammed"), drop="random")


def test_single_bond_modes_are_columns_of_the_inverse(packings_by_kind):
    p = packings_by_kind("slp", "paper")
    # a chunk that does not divide Nc exercises the block solve's last slab
    res = single_bond_ipr(p, chunk=7)
    A = compatibility_matrix(
        p.position, p.box_length, p.contact_i, p.contact_j, particles=p.backbone, com_rows=True
    ).toarray()
    inv = np.linalg.inv(A)
    m = p.n_backbone
    cols = inv[:, : p.n_contacts].T.reshape(-1, m, 2)
    # both solves are backward stable; the condition number is ~2e4 here
    np.testing.assert_allclose(res.ipr, inverse_participation_ratio(cols), rtol=1e-8)
    assert res.dropped_contact == -1
    np.testing.assert_array_equal(res.contact, np.arange(p.n_contacts))


def test_jammed_drops_the_contact_the_generator_opens(packings_by_kind):
    jammed, paper = packings_by_kind("slp", "jammed"), packings_by_kind("slp", "paper")
    res = single_bond_ipr(jammed, drop="weakest")
    k = res.dropped_contact
    opened = set(zip(jammed.contact_i, jammed.contact_j, strict=True)) - set(
        zip(paper.contact_i, paper.contact_j, strict=True)
    )
    assert opened == {(jammed.contact_i[k], jammed.contact_j[k])}
    # same network up to the 1e-9 opening: the IPRs agree to ~1e-6 (measured)
    ref = single_bond_ipr(paper)
    np.testing.assert_array_equal(jammed.contact_i[res.contact], paper.contact_i)
    np.testing.assert_allclose(res.ipr, ref.ipr, rtol=1e-4)


# ---------------------------------------------------------------- compression


def test_compression_scaling_follows_ohern(compressed):
    c = compressed
    assert c.strain.shape == c.delta_z.shape == c.delta_phi.shape == (8,)
    assert np.all(c.delta_phi > 0) and np.all(np.diff(c.delta_phi) > 0)
    assert np.all(c.delta_z > 0) and np.all(c.fitted)
    assert np.all(np.diff(c.delta_z) > 0)
    # z - z_c(M) = 2 (Nc - 2M + 1) / M: an integer number of excess contacts
    excess = c.delta_z * c.n_backbone / 2
    np.testing.assert_allclose(excess, c.n_contacts - 2 * c.n_backbone + 1, atol=1e-9)
    # every counted contact carries force: the smallest overlap (measured 7e-7)
    # is far above the position error left by the force tolerance (~1e-12)
    assert np.all(c.smallest_overlap > 1e-9)
    # O'Hern et al.: exponent 1/2. Measured 0.54-0.62 (stderr 0.015-0.04) over 8
    # slp packings at N = 128, 256; the fits sit above 1/2 because the smallest
    # strains are in the finite-size regime (delta_phi N^2 ~ 3).
    assert abs(c.exponent - 0.5) < 0.15
    assert 0 < c.exponent_stderr < 0.1


def test_compression_scaling_at_n256(packings_by_kind):
    c = compression_scaling(packings_by_kind("slp", "jammed", n=256))
    assert np.all(c.delta_z > 0) and np.all(np.diff(c.delta_z) > 0)
    assert abs(c.exponent - 0.5) < 0.15  # measured 0.585 for seed 0


def test_compression_scaling_of_spheres_follows_ohern(packings_by_kind):
    """3D: z_c = 6 for large M (d(M - 1) + 1 contacts), the same exponent 1/2; measured
    0.61 +- 0.02 and 0.58 +- 0.01 at N = 256 (seeds 0, 1), above 1/2 for the finite-size
    reason of 2D."""
    p = packings_by_kind("soft", "jammed", dim=3)
    c = compression_scaling(p)
    assert np.all(c.delta_z > 0) and np.all(np.diff(c.delta_z) > 0)
    excess = c.delta_z * c.n_backbone / 2  # an integer number of excess contacts
    np.testing.assert_allclose(excess, c.n_contacts - 3 * (c.n_backbone - 1) - 1, atol=1e-9)
    # the volume fraction grows as (1 - strain)^-3
    np.testing.assert_allclose(c.delta_phi, c.phi_c * ((1 - c.strain) ** -3 - 1), rtol=1e-12)
    assert abs(c.exponent - 0.5) < 0.15


def test_compression_scaling_with_random_starts(packings_by_kind):
    p = packings_by_kind("slp", "jammed")
    c = compression_scaling(p, strains=(1e-3, 1e-2, 1e-1), rng=1)
    assert np.all(c.delta_z > 0) and np.all(np.diff(c.delta_z) > 0)
    with pytest.raises(RuntimeError, match="did not converge"):
        compression_scaling(p, strains=(1e-3, 1e-2, 1e-1), max_steps=5)
    with pytest.raises(ValueError, match="at least 3 values"):
        compression_scaling(p, strains=(1e-3, 1.5, 1e-1))


# ---------------------------------------------------------------- progress


def test_progress_bars_only_on_request(packings_by_kind, capsys):
    """Silent off a terminal (the default here), a bar on stderr when asked; same results."""
    p = packings_by_kind("slp", "jammed")
    strains = (1e-3, 1e-2, 1e-1)
    quiet = single_bond_ipr(p), compression_scaling(p, strains=strains)
    assert capsys.readouterr().err == ""
    shown = (
        single_bond_ipr(p, progress=True),
        compression_scaling(p, strains=strains, progress=True),
    )
    err = capsys.readouterr().err
    assert "single-bond modes" in err and "compressing" in err
    np.testing.assert_array_equal(shown[0].ipr, quiet[0].ipr)
    np.testing.assert_array_equal(shown[1].delta_z, quiet[1].delta_z)


# ---------------------------------------------------------------- bad input


def test_floppy_network_is_refused_with_one_line(packings_by_kind):
    floppy = _drop_contacts(packings_by_kind("slp", "jammed"), [0, 1])
    for func, err, pattern in (
        (mode_frequencies, SingularNetworkError, "floppy modes"),
        (single_bond_ipr, ValueError, r"hypostatic \(-2\).*floppy"),
        (compression_scaling, ValueError, r"hypostatic \(-2\)"),
    ):
        with pytest.raises(err, match=pattern) as info:
            func(floppy)
        assert "\n" not in str(info.value)


def test_eigenvalue_path_equals_the_svd(packings_by_kind, monkeypatch):
    """Above DENSE_LIMIT the frequencies come from the eigenvalues of C^T C: on the
    same packing they equal the SVD's to sqrt(eps) ||C|| (the squaring's cost)."""
    from packings import diagnostics

    p = packings_by_kind("slp", "jammed")
    svd = mode_frequencies(p)
    monkeypatch.setattr(diagnostics, "DENSE_LIMIT", 10)
    eig = mode_frequencies(p)
    assert eig.shape == svd.shape
    np.testing.assert_allclose(eig, svd, rtol=0, atol=10 * np.sqrt(np.finfo(float).eps) * svd[-1])


def test_dense_limit_names_the_size():
    m = 8100
    big = Packing(
        position=np.zeros((m, 2)),
        radius=np.ones(m),
        box_length=np.array([100.0, 100.0]),
        rattler=np.zeros(m, dtype=bool),
        contact_i=np.zeros(0, dtype=np.int64),
        contact_j=np.zeros(0, dtype=np.int64),
    )
    with pytest.raises(ValueError, match="dM = 16200 degrees of freedom"):
        mode_frequencies(big)


# ---------------------------------------------------------------- figures


def test_diagnostic_plots_draw_on_given_axes(packings_by_kind, compressed):
    """Each plot draws on the Axes it is given and returns it (no files, no backend
    switch): the density as one step histogram over [0, max omega], the IPR
    histogram with its median line, the compression points with the fit."""
    import matplotlib.pyplot as plt

    p = packings_by_kind("slp", "jammed")
    omega = mode_frequencies(p)
    fig, axes = plt.subplots(1, 3)
    try:
        assert plot_frequency_density(omega, bins=20, ax=axes[0]) is axes[0]
        (stairs,) = axes[0].patches
        assert np.isclose(stairs.get_data().edges[-1], omega.max())
        ipr = single_bond_ipr(p)
        assert plot_single_bond_ipr(ipr, ax=axes[1]) is axes[1]
        assert np.isclose(axes[1].lines[0].get_xdata()[0], np.median(ipr.scaled))
        assert plot_compression_scaling(compressed, ax=axes[2]) is axes[2]
        x, y = axes[2].lines[0].get_data()
        np.testing.assert_array_equal(x, compressed.delta_phi[compressed.fitted])
        np.testing.assert_array_equal(y, compressed.delta_z[compressed.fitted])
    finally:
        plt.close(fig)
