"""theory.bloch: the exact Bloch analysis of the kagome free modes, checked against
an independent dense SVD of the cut strip built here with numpy.

Tolerances. ``EPS = 2.2e-16``. The Bloch matrices have O(1) entries (unit bond
vectors, phases), so a backward-stable computation (QZ, SVD, det by LU) is
exact to a few eps times a condition number; each tolerance below says which.
The strip compatibility matrices (6WR columns, 6WR - 2W rows, full row rank)
have singular values in [0.019, 2.4] (measured for every strip here), so their
2W null vectors are accurate to ``eps ||C|| / sigma_min ~ 3e-14``; the
multipliers read off them agree with the Bloch roots to <= 8e-15 and the
row-to-row amplitude ratios to <= 4e-12 (measured), against tolerances of 1e-8.
"""

import numpy as np
import pytest
import scipy.linalg as la
import sympy as sp
from threadpoolctl import threadpool_limits

from packings.networks.lattices import TWISTED, kagome_cell, kagome_lattice
from theory.bloch import (
    BULK_TOL,
    _basis_labels,
    _staircase_sum,
    bloch_coefficients,
    bloch_eigenvalues,
    bloch_matrix,
    bloch_roots,
    continuum_limit,
    free_mode_counts,
    free_mode_rates,
    pessimistic_chi_prediction,
)

EPS = np.finfo(float).eps
H = np.sqrt(3.0) / 2.0
POLAR_LEFT = kagome_cell(0.1, -0.1, 0.1, 0.05)  # R_T = (-sqrt3/2, -1/2): every mode on the left
POLAR_RIGHT = kagome_cell(0.1, 0.1, -0.1, 0.05)  # R_T = (+sqrt3/2, -1/2): every mode on the right
MIXED = kagome_cell(-0.1, 0.1, 0.1, 0.05)  # R_T = (0, 1), along the edge: one mode per edge
CELLS = {"twisted": TWISTED, "polar_left": POLAR_LEFT, "polar_right": POLAR_RIGHT, "mixed": MIXED}
QS = [0.0, 0.05, 0.7, 2.0, np.pi, 4.5]


def _match(a, b):
    """Relative distance between two root sets of size 2, best pairing."""
    a, b = np.asarray(a), np.asarray(b)
    assert len(a) == len(b) == 2
    direct = np.abs(a - b) / np.abs(b)
    swapped = np.abs(a - b[::-1]) / np.abs(b[::-1])
    return direct if direct.max() <= swapped.max() else swapped


# --- the cut strip, built independently of theory.bloch ------------------------------


def cut_strip(cell, width, rows):
    """Dense compatibility matrix of the strip: the periodic lattice minus every bond
    crossing x = 0 (``bond_shift[:, 0] != 0``). Row for bond i -> j is
    ``u_ij . (du_j - du_i)``, columns ``2 node + d``."""
    net = kagome_lattice(cell, width=width, rows=rows)
    keep = net.bond_shift[:, 0] == 0
    v = net.bond_vectors()[keep]
    u = v / np.linalg.norm(v, axis=1)[:, None]
    i, j = net.bond_i[keep], net.bond_j[keep]
    C = np.zeros((len(i), 2 * net.n_nodes))
    k = np.arange(len(i))
    for d in range(2):
        C[k, 2 * j + d] += u[:, d]
        C[k, 2 * i + d] -= u[:, d]
    return C, keep


_STRIPS = {}


def strip_modes(name, width, rows):
    """Singular values and the null space (every zero mode, translations included)."""
    key = (name, width, rows)
    if key not in _STRIPS:
        C, keep = cut_strip(CELLS[name], width, rows)
        with threadpool_limits(1):  # the machine may be shared; one thread is fastest here
            _, s, Vt = la.svd(C, full_matrices=True)
        # every singular value is >= 0.019 (measured): the rank is the row count
        rank = int(np.count_nonzero(s > 1e-10 * s[0]))
        _STRIPS[key] = (C, keep, s, Vt[rank:].T)
    return _STRIPS[key]


def sector_basis(Z, width, rows, n):
    """Orthonormal basis (rows, 6, k) of the q_n = 2 pi n / W part of the null space Z.

    Node ``3 (r W + c) + s`` is site s of cell c in row r, so Z reshapes to
    (rows, W, 6, n_null); the FFT over c picks the part ``~ e^{+i q_n c}``."""
    F = np.fft.fft(Z.reshape(rows, width, 6, -1), axis=1)[:, n].reshape(6 * rows, -1)
    U, sv, _ = np.linalg.svd(F, full_matrices=False)
    k = int(np.count_nonzero(sv > 1e-8 * sv[0]))  # sv: ~1 or ~1e-14 (measured)
    return U[:, :k].reshape(rows, 6, k), sv


# --- the Bloch matrix ------------------------------------------------------------------


def test_bloch_matrix_gives_the_strip_stretches():
    """C(q, lambda) u_0 e^{iqc} lambda^r is the stretch of every bond of cell (c, r) of
    the cut strip under u(c, r) = u_0 e^{iqc} lambda^r."""
    W, R = 5, 6
    C, keep = cut_strip(TWISTED, W, R)
    rng = np.random.default_rng(1)
    u0 = rng.normal(size=6) + 1j * rng.normal(size=6)
    lam, n = 0.8 * np.exp(0.4j), 2
    q = 2 * np.pi * n / W
    c, r = np.meshgrid(np.arange(W), np.arange(R))  # (R, W), cell index r W + c
    phase = np.exp(1j * q * c) * lam**r
    u = (phase[..., None] * u0).ravel()
    stretch = np.full(6 * W * R, np.nan, dtype=complex)  # bond index 6 (r W + c) + b
    stretch[keep] = C @ u
    expect = (phase.ravel()[:, None] * (bloch_matrix(TWISTED, q, lam) @ u0)).ravel()
    # O(1) entries, |u| <= 1.6 * 1.25^R: a few eps relative
    assert np.allclose(stretch[keep], expect[keep], rtol=0, atol=1e-13)
    assert np.count_nonzero(~keep) == 2 * W  # two cut bonds per cell


def test_bloch_matrix_coefficients_and_laurent_structure():
    C_m1, C_0, C_1 = bloch_coefficients(TWISTED, 0.3)
    lam = 1.3 - 0.2j
    assert np.allclose(bloch_matrix(TWISTED, 0.3, lam), C_m1 / lam + C_0 + C_1 * lam, atol=1e-15)
    # one bond per cell reaches each neighbouring row: rank 1 each
    assert np.linalg.matrix_rank(C_1) == 1 and np.linalg.matrix_rank(C_m1) == 1
    with pytest.raises(ValueError):
        bloch_matrix(TWISTED, 0.3, 0.0)


# --- the roots -------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(CELLS))
@pytest.mark.parametrize("q", QS)
def test_linearisation_discards_the_structural_eigenvalues(name, q):
    res = bloch_eigenvalues(CELLS[name], q)
    assert (res.n_zero, res.n_infinite, len(res.roots)) == (5, 5, 2)
    # discarded at <= 1e-16, kept at >= 0.1 (measured): 15 decades apart
    assert res.separation > 1e10
    # sigma_min / sigma_max of C at a root: backward error, a few eps (cond of C is O(10))
    assert res.residual.max() < 100 * EPS
    for lam in res.roots:
        M = bloch_matrix(CELLS[name], q, lam)
        # |det| over Hadamard's bound: <= sigma_min / sigma_max, so also a few eps
        assert abs(np.linalg.det(M)) / np.prod(np.linalg.norm(M, axis=1)) < 100 * EPS


@pytest.mark.parametrize("name", list(CELLS))
@pytest.mark.parametrize("q", [0.3, 1.1, 2.5, 3.0])
def test_roots_agree_with_the_sampled_determinant_polynomial(name, q):
    """lambda det C(q, lambda) is a quadratic: sample it on the unit circle, read off the
    coefficients by FFT, and solve with numpy.roots."""
    cell = CELLS[name]
    M = 16
    z = np.exp(2j * np.pi * np.arange(M) / M)
    f = np.array([zk * np.linalg.det(bloch_matrix(cell, q, zk)) for zk in z])
    a = np.fft.fft(f) / M  # a[m]: coefficient of z^m (aliases from z^-1 land in a[M-1])
    scale = np.abs(a).max()
    # nothing but z^0, z^1, z^2: the rest is rounding of the dets, ~eps * scale
    assert np.abs(a[3:]).max() < 100 * EPS * scale
    ref = np.roots(a[2::-1])
    got = bloch_roots(cell, q)
    # a root moves by delta p / |p'(lambda)|, delta p ~ M eps * sum |a| * max(1, |lambda|^2)
    dp = 100 * EPS * np.abs(a[:3]).sum() * np.maximum(1.0, np.abs(ref) ** 2)
    dpdl = np.abs(2 * a[2] * ref + a[1])
    assert np.all(_match(got, ref) * np.abs(ref) < dp / dpdl + 1e-15)


def test_roots_agree_with_a_symbolic_determinant():
    """sympy's exact expansion of det C(q, lambda) on the (rounded) float entries."""
    q = 0.9
    C_m1, C_0, C_1 = bloch_coefficients(TWISTED, q)
    lam = sp.Symbol("lam")

    def to_sym(A):  # the binary fractions exactly
        return sp.Matrix(
            6, 6, [sp.Rational(v.real) + sp.I * sp.Rational(v.imag) for v in A.ravel()]
        )

    P = to_sym(C_m1) + lam * to_sym(C_0) + lam**2 * to_sym(C_1)
    poly = sp.Poly(sp.expand(P.det(method="berkowitz")), lam)
    coeffs = [complex(c) for c in poly.all_coeffs()]
    # det P = lambda^6 det C = lambda^5 (quadratic): degree 7, lambda^5 divides it
    assert poly.degree() == 7 and all(c == 0 for c in coeffs[-5:])
    quadratic = np.array(coeffs[:-5])
    assert np.all(np.abs(quadratic) > 1e-3)
    # exact rational arithmetic on the rounded entries: the roots differ by O(eps cond)
    assert _match(bloch_roots(TWISTED, q), np.roots(quadratic)).max() < 1e-12


def test_q0_roots_are_the_translations():
    for cell in CELLS.values():
        assert np.allclose(bloch_roots(cell, 0.0), 1.0, rtol=0, atol=1e-14)


def test_roots_at_minus_q_are_the_conjugates():
    for cell in CELLS.values():
        for q in (0.4, 1.7):
            assert _match(bloch_roots(cell, -q), np.conj(bloch_roots(cell, q))).max() < 1e-13


# --- the cut strip: dense SVD ----------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "width", "rows"),
    [("twisted", 6, 24), ("twisted", 5, 20), ("polar_left", 4, 20), ("mixed", 4, 20)],
)
def test_strip_zero_modes_are_the_bloch_solutions(name, width, rows):
    C, _keep, s, Z = strip_modes(name, width, rows)
    cell = CELLS[name]
    # 6WR dof, 6WR - 2W bonds, no state of self-stress survives: 2W zero modes
    assert C.shape[0] == C.shape[1] - 2 * width
    assert Z.shape[1] == 2 * width
    assert np.count_nonzero(s > 1e-10 * s[0]) == C.shape[0]  # full row rank
    assert s[-1] > 5e-3  # the smallest singular value (0.019 to 0.045 measured)
    assert np.abs(C @ Z).max() < 1e-13
    counts = 0
    for n in range(width):
        Y, _ = sector_basis(Z, width, rows, n)
        k = Y.shape[2]
        lam = bloch_roots(cell, 2 * np.pi * n / width)
        assert k == len(lam) == 2
        counts += k
        # the sector is invariant under the row shift: Y_{r+1} = Y_r T exactly
        T, *_ = np.linalg.lstsq(Y[:-1].reshape(-1, k), Y[1:].reshape(-1, k), rcond=None)
        assert np.abs(Y[:-1].reshape(-1, k) @ T - Y[1:].reshape(-1, k)).max() < 1e-12
        ev, V = np.linalg.eig(T)
        # null vectors to ~1e-13 (module docstring): the multipliers agree to ~1e-12
        assert _match(ev, lam).max() < 1e-8
        if n == 0:
            # the translations: every site of every row moves alike
            by_site = Y.reshape(rows, 3, 2, k)
            assert np.abs(by_site - by_site[:1, :1]).max() < 1e-12
            continue
        # each eigen-combination is a pure exponential: the row-to-row amplitude
        # ratio far from both edges is |lambda| (rows where the mode is above 1e-4
        # of its largest value, so the 1e-13 noise is <= 1e-9 relative)
        for j in range(k):
            amp = np.linalg.norm((Y @ V[:, j]), axis=1)
            mid = np.arange(rows // 4, 3 * rows // 4)
            mid = mid[(amp[mid] > 1e-4 * amp.max()) & (amp[mid + 1] > 1e-4 * amp.max())]
            assert len(mid) >= 3
            ratio = amp[mid + 1] / amp[mid]
            bloch = np.abs(lam[np.argmin(np.abs(lam - ev[j]))])
            assert np.abs(ratio / bloch - 1).max() < 1e-8
    # every zero mode of the strip is accounted for by the Bloch count; the free modes
    # (all but the q = 0 translations) are the roots off the unit circle, 2W - 2 of them
    assert counts == Z.shape[1]
    assert sum(free_mode_counts(cell, width)) == Z.shape[1] - 2 == 2 * width - 2


@pytest.mark.parametrize(("name", "width", "rows"), [("twisted", 6, 24), ("polar_left", 4, 20)])
def test_strip_modes_sit_on_the_edge_the_bloch_count_says(name, width, rows):
    """The free modes (all but the translations) of the strip, split by the side of the
    strip that carries more of their weight, number free_mode_counts."""
    _, _, _, Z = strip_modes(name, width, rows)
    n_left = n_right = 0
    for n in range(1, width):
        Y, _ = sector_basis(Z, width, rows, n)
        k = Y.shape[2]
        T, *_ = np.linalg.lstsq(Y[:-1].reshape(-1, k), Y[1:].reshape(-1, k), rcond=None)
        _, V = np.linalg.eig(T)
        for j in range(k):
            amp = np.linalg.norm(Y @ V[:, j], axis=1)
            left, right = amp[: rows // 2].sum(), amp[rows // 2 :].sum()
            n_left += left > right
            n_right += right > left
    assert (n_left, n_right) == free_mode_counts(CELLS[name], width)


# --- counts per edge and polarization --------------------------------------------------


@pytest.mark.parametrize("width", [4, 7, 16])
def test_free_mode_counts(width):
    assert free_mode_counts(TWISTED, width) == (width - 1, width - 1)
    assert free_mode_counts(MIXED, width) == (width - 1, width - 1)
    assert free_mode_counts(POLAR_LEFT, width) == (2 * width - 2, 0)
    assert free_mode_counts(POLAR_RIGHT, width) == (0, 2 * width - 2)


def test_twisted_has_one_root_on_each_side_for_every_q():
    rates = free_mode_rates(TWISTED, 12)
    assert np.all(rates.side[0] == 0) and np.allclose(rates.kappa[0], 0, atol=1e-14)
    assert np.all(rates.side[1:, 0] == 1) and np.all(rates.side[1:, 1] == -1)
    # the twisted kagome's mirror symmetry: |lambda_1 lambda_2| = 1 (kappa_L = -kappa_R),
    # to the roots' accuracy, a few eps
    assert np.allclose(rates.kappa[1:, 0], -rates.kappa[1:, 1], rtol=1e-12, atol=0)
    assert np.all(np.abs(np.log(np.abs(rates.lam[1:]))) > 1e3 * BULK_TOL)


@pytest.mark.parametrize(
    "signs", [(1, 1, 1), (-1, 1, 1), (1, -1, 1), (1, 1, -1), (-1, -1, 1), (1, -1, -1), (-1, 1, -1)]
)
def test_polarization_decides_the_imbalance(signs):
    """Per q != 0 the excess of left over right modes is -2 R_T . x / h (Kane & Lubensky's
    R_T = (1/2) sum a_p sign x_p, rotated to the toolkit's frame)."""
    cell = kagome_cell(*(0.1 * np.array(signs)), 0.05 if signs != (1, 1, 1) else 0.0)
    W = 6
    n_left, n_right = free_mode_counts(cell, W)
    assert n_left + n_right == 2 * (W - 1)
    excess = -2 * cell.polarization[0] / cell.row_spacing
    assert round(excess) == pytest.approx(excess, abs=1e-12)
    assert (n_left - n_right) == round(excess) * (W - 1)


# --- the continuum limit ---------------------------------------------------------------


@pytest.mark.parametrize("x", [0.05, 0.1, 0.2])
def test_twisted_continuum_limit_is_conformal(x):
    cell = kagome_cell(x, x, x, 0.0)
    c = continuum_limit(cell)
    # c = 1 exactly (traceless self-stresses); the SVD of C(0, 1) makes it a few eps
    assert c == pytest.approx(1.0, abs=1e-12)
    # kappa(q)/q -> c with an O(q^2) correction (kappa odd in q on each branch by the
    # mirror symmetry): halving q divides the deviation by 4
    q = np.array([0.04, 0.02, 0.01, 0.005])
    ratio = np.array([-np.log(np.abs(bloch_roots(cell, qq))) / H / qq for qq in q])
    assert np.allclose(ratio[:, 0], c, atol=0.05) and np.allclose(ratio[:, 1], -c, atol=0.05)
    dev = ratio[:, 0] - c
    assert np.all(dev < 0)
    # the roots are good to ~1e-15 / q at worst (near-double root): 1e-13 at q = 0.005,
    # against deviations >= 1e-6
    assert np.allclose(dev[:-1] / dev[1:], 4.0, rtol=0.01)


def test_mixed_sign_lattices_have_quadratic_rates():
    """With mixed signs the small-q roots are real to first order (c = 0) and kappa ~ q^2."""
    for cell in (MIXED, POLAR_LEFT, POLAR_RIGHT):
        assert continuum_limit(cell) == 0.0
        q = np.array([0.02, 0.01, 0.005])
        k = np.array([-np.log(np.abs(bloch_roots(cell, qq))) / H for qq in q])  # (3, 2)
        # kappa / q^2 converges: changes by <= 1% per halving, O(q) relative
        curv = k / q[:, None] ** 2
        assert np.allclose(curv[1:], curv[:-1], rtol=0.01)
        assert np.all(np.abs(curv) > 0.1)


def test_continuum_limit_needs_two_self_stresses():
    with pytest.raises(ValueError, match="self-stress"):
        continuum_limit(kagome_cell(0.0, 0.0, 0.0, 0.0))  # straight lines: more of them


# --- the chi W prediction --------------------------------------------------------------


def test_staircase_window_sum():
    # sum p k(p) over |p| <= 5 is 70, sum p^2 is 110
    assert _staircase_sum(5) == pytest.approx(7 / 11, abs=1e-15)
    assert _staircase_sum(2000) == pytest.approx(0.5, abs=1e-3)  # the naive two per step


def test_basis_labels_follow_the_sides():
    # slowest mode on the right: it is p = 0, its twin p = -1, the left ones 1, 2, ...
    kappa = np.array([1.0, -0.9, 1.0, -0.9, 2.0, -1.8])
    assert list(_basis_labels(kappa)) == [1, 0, 2, -1, 3, -2]
    assert list(_basis_labels(-kappa)) == [-1, 0, -2, 1, -3, 2]
    with pytest.raises(ValueError):
        _basis_labels(np.array([0.0, 1.0]))


def test_chi_prediction_converges_to_the_staircase():
    c = continuum_limit(TWISTED)
    limit = 2 * np.pi * c * 7 / 11  # (14/11) pi c
    prev = None
    for W in (128, 256, 512):
        pred = pessimistic_chi_prediction(TWISTED, W)
        assert list(pred.p) == list(range(-5, 6))
        assert pred.staircase_chi_W == pytest.approx(limit, rel=1e-12)
        err = limit - pred.chi_W
        assert err > 0
        if prev is not None:
            # the rates are c q (1 - a q^2 + O(q^4)): the error falls as 1/W^2 (measured
            # ratios 3.95, 3.99; the O(q^4) term is 5% at W = 64, 1% at 128)
            assert prev / err == pytest.approx(4.0, rel=0.02)
        prev = err
    # the intercept: the mean of the window, +-(3/11) 2 pi c / W (sign: whichever side
    # holds the slowest mode, decided by rounding for the mirror-symmetric twisted kagome)
    assert abs(pred.kappa_0) * W == pytest.approx(6 * np.pi * c / 11, rel=1e-3)


def test_chi_prediction_reference_values():
    """chi W at the widths of the report (regression values of this module)."""
    got = [pessimistic_chi_prediction(TWISTED, W).chi_W for W in (16, 32, 64)]
    assert np.allclose(got, [2.8248769, 3.5473164, 3.8656545], rtol=1e-6)
    with pytest.raises(ValueError, match="window"):
        pessimistic_chi_prediction(TWISTED, 5)
