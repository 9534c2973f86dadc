"""Local cuts (a hole, a few bonds): geometry, exact counts, free modes, radial measures.

Each geometry is a parameter of the same tests; both conventions run through each. The
counts are integer identities checked against a dense SVD of the cut compatibility
matrix, the sparse free modes against the dense ones by subspace angles.
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as la

from packings import kagome_cell, kagome_lattice, read_packing, to_paper_convention
from packings.networks.network import as_network
from transfer import (
    CutBonds,
    CutError,
    Hole,
    Strip,
    analyze_local,
    annuli,
    annulus_counts,
    cut_packing,
    cut_system,
    free_modes,
    localised_basis,
    pessimistic_basis,
    radial_profile,
    radial_spectrum,
    rim_harmonics,
)

DATA = Path(__file__).parent / "data"
EPS = np.finfo(float).eps


@pytest.fixture(scope="module")
def jammed():
    return read_packing(DATA / "square_jammed.nc")  # N = 256, Nc = 2M - 1


@pytest.fixture(scope="module", params=["jammed", "paper"])
def packing(request, jammed):
    return jammed if request.param == "jammed" else to_paper_convention(jammed)


def _centre(p):
    return tuple(0.5 * np.asarray(as_network(p).box_length))


GEOMETRIES = {
    "hole R=3": lambda p: Hole(3.0),
    "hole R=5 off-centre": lambda p: Hole(5.0, centre=(2.0, 3.0)),
    "2 bonds s=4": lambda p: CutBonds.along_line(2, separation=4.0, centre=_centre(p)),
    "3 bonds s=3": lambda p: CutBonds.along_line(3, separation=3.0, centre=_centre(p)),
    "5 bonds s=2, 45 degrees": lambda p: CutBonds.along_line(
        5, separation=2.0, centre=_centre(p), angle=np.pi / 4
    ),
}


def _dense_rank(cut):
    C = cut.compatibility(which="kept").toarray()
    s = la.svdvals(C)
    # the roundoff floor of an SVD: eps times the size times the largest value
    return int(np.count_nonzero(s > EPS * max(C.shape) * s[0]))


@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_counts_are_exact_against_a_dense_svd(packing, name):
    cut = cut_system(packing, GEOMETRIES[name](packing))
    free = free_modes(cut, solver="sparse")
    dofs = 2 * cut.n_backbone
    rank = _dense_rank(cut)
    # rank plus free modes plus the two translations is every degree of freedom
    assert rank + free.n_modes + 2 == dofs
    # and with no state of self-stress left, the rank is the number of bonds (Maxwell)
    assert rank == len(cut.kept)
    assert free.n_modes == free.expected
    if isinstance(cut.geometry, CutBonds) and cut.n_local_modes == 0:
        k = len(cut.geometry.points)
        jammed = as_network(packing).n_bonds == 2 * as_network(packing).n_backbone - 1
        # k cuts leave k - 1 free modes at jamming (one cut only kills the self-stress),
        # k in the paper convention
        assert free.n_modes == (k - 1 if jammed else k)


@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_sparse_modes_span_the_dense_null_space(packing, name):
    cut = cut_system(packing, GEOMETRIES[name](packing))
    sparse, dense = free_modes(cut, solver="sparse"), free_modes(cut, solver="dense")
    assert sparse.n_modes == dense.n_modes > 0
    assert np.allclose(sparse.Z.T @ sparse.Z, np.eye(sparse.n_modes), atol=1e3 * EPS)
    # both are accurate to eps times the condition of the problem they solve
    tol = 1e3 * EPS * max(sparse.cond, dense.cond)
    assert la.subspace_angles(sparse.Z, dense.Z).max() < tol
    C = cut.compatibility(which="kept")
    assert np.abs(C @ sparse.Z).max() < tol


def test_a_hole_removes_the_particles_inside_and_their_bonds(jammed):
    R, centre = 4.0, np.array([7.0, 9.0])
    cut = cut_system(jammed, Hole(R, centre=tuple(centre)))
    net = cut.network
    d = net.position[net.backbone] - centre
    d -= net.box_length * np.round(d / net.box_length)
    inside = net.backbone[np.hypot(*d.T) < R]
    assert not np.isin(inside, cut.particles).any()
    kept_ends = np.concatenate([net.bond_i[cut.kept], net.bond_j[cut.kept]])
    assert np.isin(kept_ends, cut.particles).all()
    # what is left has at least d = 2 bonds on every particle
    z = np.bincount(kept_ends, minlength=net.n_nodes)[cut.particles]
    assert z.min() >= 2
    assert cut.n_removed == len(inside) + cut.n_pruned
    # the free modes the rim took are its Maxwell count, before pruning less after
    assert cut.n_local_modes >= 0
    assert np.all(cut.radius >= R)


def test_a_hole_of_radius_zero_removes_nothing(packing):
    cut = cut_system(packing, Hole(0.0))
    assert cut.n_cut == 0 and cut.n_removed == 0
    assert np.array_equal(cut.particles, as_network(packing).backbone)
    assert free_modes(cut).n_modes == 0


def test_the_strip_is_one_geometry_of_the_same_cut(jammed):
    a, b = cut_packing(jammed, cut_x=3.0), cut_system(jammed, Strip(3.0))
    assert np.array_equal(a.cut, b.cut) and np.array_equal(a.x, b.x)
    assert a.kind == "strip" and b.cut_x == 3.0


@pytest.mark.parametrize(
    ("geometry", "message"),
    [
        (Hole(20.0), r"does not fit in the box: the inscribed circle"),
        (Hole(2.0, centre=(30.0, 1.0)), r"lies outside the box"),
        (Hole(0.3, centre=(0.01, 0.01)), r"contains no particle"),
        (Hole(-1.0), r"radius must be >= 0"),
        (Hole(float("nan")), r"radius must be a finite number"),
        (CutBonds(bonds=(3, 99999)), r"bond 99999 is not a contact"),
        (CutBonds(bonds=(3, 3)), r"listed twice"),
        (CutBonds(bonds=(3,)), r"leaves no free mode"),
        (CutBonds(), r"exactly one of bonds"),
    ],
)
def test_bad_geometries_fail_in_one_line_before_any_work(jammed, geometry, message):
    with pytest.raises(CutError, match=message) as err:
        cut_system(jammed, geometry)
    assert "\n" not in str(err.value)


def test_cut_bonds_that_free_a_particle_are_refused(jammed):
    net = as_network(jammed)
    z = np.bincount(np.concatenate([net.bond_i, net.bond_j]), minlength=net.n_nodes)
    i = int(np.flatnonzero(z == 3)[0])
    two = np.flatnonzero((net.bond_i == i) | (net.bond_j == i))[:2]
    with pytest.raises(CutError, match=r"local floppy motion"):
        cut_system(jammed, CutBonds(bonds=tuple(int(b) for b in two)))


def test_strip_analyses_refuse_a_local_cut(jammed):
    cut = cut_system(jammed, Hole(4.0))
    with pytest.raises(CutError, match=r"needs a strip cut"):
        pessimistic_basis(cut, free_modes(cut))


@pytest.fixture(scope="module")
def hole(jammed):
    cut = cut_system(jammed, Hole(3.0))
    return cut, free_modes(cut), annuli(cut, width=1.5)


def test_the_radial_projection_sums_to_one(hole):
    cut, free, edges = hole
    prof = radial_profile(cut, free.Z, edges=edges)
    total = float((prof.f * prof.area).sum() + prof.outside)
    assert abs(total - 1.0) < 1e2 * EPS * cut.n_backbone
    assert prof.n_particles.sum() <= cut.n_backbone


def test_radial_measures_do_not_depend_on_the_basis(hole):
    cut, free, edges = hole
    Q, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(free.n_modes,) * 2))
    a = radial_spectrum(cut, free.Z, edges=edges)
    b = radial_spectrum(cut, free.Z @ Q, edges=edges)
    assert np.array_equal(np.isnan(a.sigma), np.isnan(b.sigma))
    ok = ~np.isnan(a.sigma)
    # a GSVD is invariant to a rotation of the basis, to rounding amplified by the rim's
    # condition number
    assert np.abs(a.sigma[ok] - b.sigma[ok]).max() < 1e3 * EPS * a.rim_cond * a.sigma[ok].max()
    fa = radial_profile(cut, free.Z, edges=edges).f
    fb = radial_profile(cut, free.Z @ Q, edges=edges).f
    assert np.allclose(fa, fb, rtol=1e3 * EPS, atol=0)


def test_the_localised_basis_is_the_greedy_minimum(hole):
    cut, free, _ = hole
    r_far = 6.0
    basis = localised_basis(cut, free.Z, r_far=r_far)
    assert np.all(np.diff(basis.far_intensity) >= 0)
    assert np.allclose(basis.Z.T @ basis.Z, np.eye(free.n_modes), atol=1e3 * EPS)
    far = np.flatnonzero(cut.radius >= r_far)
    rows = np.column_stack([2 * far, 2 * far + 1]).ravel()
    measured = (basis.Z[rows] ** 2).sum(axis=0)
    assert np.allclose(measured, basis.far_intensity, rtol=1e-10, atol=1e2 * EPS)
    # no unit combination of the modes has less intensity beyond r_far than the first
    c = np.random.default_rng(4).normal(size=(free.n_modes, 200))
    c /= np.linalg.norm(c, axis=0)
    trial = ((free.Z[rows] @ c) ** 2).sum(axis=0)
    assert trial.min() >= basis.far_intensity[0] * (1 - 1e-10)


@pytest.mark.parametrize("m", [0, 2, 3, 5])
def test_rim_harmonics_find_an_imposed_harmonic(hole, m):
    cut, _, _ = hole
    rim = cut.rim
    d = cut.position[cut.particles[rim]] - cut.centre
    theta = np.arctan2(d[:, 1], d[:, 0])
    u = np.zeros((2 * cut.n_backbone, 1))
    # u_r = cos(m theta) on the rim: radial unit vectors times the harmonic
    u[2 * rim, 0] = np.cos(m * theta) * np.cos(theta)
    u[2 * rim + 1, 0] = np.cos(m * theta) * np.sin(theta)
    P = rim_harmonics(cut, u, m_max=len(rim) // 2)
    assert abs(P.sum() - 1) < 1e2 * EPS
    assert int(P[:, 0].argmax()) == m


def test_annulus_counts_against_a_dense_svd(hole):
    cut, free, _ = hole
    edges = annuli(cut, width=4.0)
    counts = annulus_counts(cut, edges=edges, whole=free.n_modes)
    net = cut.network
    for k in range(len(edges) - 1):
        inside = cut.particles[(cut.radius >= edges[k]) & (cut.radius < edges[k + 1])]
        b = cut.kept[np.isin(net.bond_i[cut.kept], inside) & np.isin(net.bond_j[cut.kept], inside)]
        C = net.compatibility(b, particles=inside).toarray()
        s = la.svdvals(C)
        rank = int(np.count_nonzero(s > EPS * max(C.shape) * s[0]))
        # free besides two translations and a rotation
        assert counts.free[k] == 2 * len(inside) - rank - 3
    assert counts.whole == free.n_modes
    assert counts.free.max() > counts.whole  # the strip argument's failure


def test_a_kagome_lattice_with_a_hole_takes_the_dense_path():
    net = kagome_lattice(kagome_cell(0.1, 0.1, 0.1), width=8, rows=8)
    cut = cut_system(net, Hole(3.0))
    free = free_modes(cut)
    assert free.solver == "dense"
    assert _dense_rank(cut) + free.n_modes + 2 == 2 * cut.n_backbone


def test_a_twisted_kagome_hole_spectrum_falls_as_the_conformal_medium_predicts():
    """The twisted kagome's continuum has no bulk modulus, so its free modes around a
    hole are z^-m, m >= 2, two per m (theory.conformal): the radial spectrum's ranks
    fall as r^-2, r^-2, r^-3, r^-3. Each fitted power must round to its prediction:
    lattice corrections at r = 4 to 7 spacings shift it by about 0.1 (0.04 at twice the
    size), while the isotropic elastic hole's slowest harmonic (m = 2, r^-1) and a
    packing's top rank (no decay) are an integer or more away."""
    from theory import conformal_hole
    from transfer.radial import annuli, radial_spectrum

    net = kagome_lattice(kagome_cell(0.1, 0.1, 0.1), width=16, rows=18)
    R = 3.0
    cut = cut_system(net, Hole(R))
    free = free_modes(cut, solver="dense")
    spectrum = radial_spectrum(cut, free.Z, edges=annuli(cut, width=1.0))
    # beyond the rim's first annulus and short of the box's last
    far = (spectrum.r > R + 1.0) & (spectrum.r < 0.5 * cut.network.box_length.min() - 1.0)
    assert far.sum() >= 3
    ranks = 4
    log_sigma = np.log(spectrum.sigma[far, :ranks])
    power = -np.polyfit(np.log(spectrum.r[far]), log_sigma, 1)[0]
    np.testing.assert_array_equal(np.rint(power), conformal_hole(ranks).power)


def test_analyze_local_runs_every_measure(jammed):
    res = analyze_local(jammed, Hole(3.0), annulus_width=2.0)
    assert res.profile.f.shape == res.profile.r.shape
    assert res.spectrum.sigma.shape == (len(res.edges) - 1, res.n_modes)
    assert res.rim_power.shape[1] == res.n_modes
    assert "free modes" in res.summary()
