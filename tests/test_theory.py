"""The theory package: exact expressions, the fast f(x), the elastic
reference, signal capacity, the fit of a, reference data and the CLI entry point.

Tolerances: ``ULP = 2.2e-16``. The fast f(x) is built from positive factors, each
formed to an ulp or two, with an O(1) condition number in ``u = (W -+ 2x)/W``
(module docstring of theory.projection); ten ulps covers the handful of
roundings with a margin of about three over what is observed (<= 3 ulps).
"""

import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from theory import (
    MidlineData,
    ProfileData,
    ReferenceDataError,
    compare_a_chi,
    elastic_capacity,
    elastic_coefficients,
    elastic_profile,
    elastic_rates,
    elastic_slope,
    fit_projection,
    load_reference_csv,
    midline_local_exponent,
    mode_capacity,
    precision_needed,
    projection_function,
    projection_midline,
    projection_midline_limit,
    signal_capacity,
    strip_transmission,
    theory_table,
    write_reference_csv,
)
from theory import symbolic as sym
from theory.elastic import elastic_gamma, elastic_slope_deviation

ULP = 2.0**-52
TOL_ULPS = 10


def _rel_err_ulps(f, ref):
    ref = np.array([float(r) for r in ref])
    return np.max(np.abs(f - ref) / ref) / ULP


def _edge_points(W, rng, n_uniform=8):
    """Uniform points plus points crowding the faces, where every term matters."""
    near = 0.5 * W * (1.0 - np.array([0.0, 2.0**-52, 1e-12, 1e-8, 1e-5, 1e-3, 0.02]))
    return np.concatenate([rng.uniform(-0.5, 0.5, n_uniform) * W, near, -near, [0.0]])


# --- the exact expressions ------------------------------------------------------------


def test_sympy_and_numpy_agree_at_random_n_modes_a_x():
    rng = np.random.default_rng(5)
    worst = 0.0
    with mpmath.workdps(40):
        for _ in range(12):
            n_modes = int(rng.integers(1, 41))
            a = float(np.exp(rng.uniform(np.log(0.05), np.log(10.0))))
            W = float(rng.uniform(0.5, 40.0))
            # x, a, W enter as exact binary mpf values (a sympy Float would print
            # 15 digits into the lambdified code)
            f_sym = sp.lambdify((sym.x, sym.a, sym.W), sym.projection_expr(n_modes), "mpmath")
            xs = _edge_points(W, rng, n_uniform=6)
            ref = [f_sym(mpmath.mpf(float(x)), mpmath.mpf(a), mpmath.mpf(W)) for x in xs]
            worst = max(
                worst, _rel_err_ulps(projection_function(xs, n_modes=n_modes, W=W, a=a), ref)
            )
    assert worst <= TOL_ULPS, worst


def test_integral_is_one_symbolically():
    p = sp.Symbol("p", positive=True)
    assert sp.limit(sym.projection_term(p), p, 0) == 1 / sym.W
    assert sym.term_integral(+1) == 1
    assert sym.term_integral(-1) == 1
    assert sym.projection_integral(4) == 1  # half-integer p
    assert sym.projection_integral(5) == 1


@pytest.mark.parametrize(("n_modes", "a"), [(1, 0.6), (2, 0.6), (9, 0.6), (91, 0.6), (400, 2.0)])
def test_integral_is_one_numerically(n_modes, a):
    # composite Gauss-Legendre, panels graded towards the faces where f varies
    # over W / (Q a); 32 nodes on each of ~40 panels is exact to rounding here
    W = 3.0
    cuts = 0.5 * W * (1.0 - np.geomspace(1.0, 1e-9, 40))
    edges = np.unique(np.concatenate([-cuts, cuts, [-0.5 * W, 0.5 * W]]))
    t, w = np.polynomial.legendre.leggauss(32)
    lo, hi = edges[:-1, None], edges[1:, None]
    nodes = 0.5 * (lo + hi) + 0.5 * (hi - lo) * t
    total = np.sum(projection_function(nodes, n_modes=n_modes, W=W, a=a) * w * 0.5 * (hi - lo))
    assert abs(total - 1.0) < 1e-13


@pytest.mark.parametrize("n_modes", [1, 2, 9, 10, 91, 1000, 100_000])
@pytest.mark.parametrize("a", [1e-3, 0.6, 10.0])
def test_positive_and_even(n_modes, a):
    x = np.random.default_rng(n_modes).uniform(-0.5, 0.5, 2001) * 7.0
    f = projection_function(x, n_modes=n_modes, W=7.0, a=a)
    assert np.all(f > 0)
    # the p set is symmetric: the two sides are summed in either order, bit for bit
    assert np.array_equal(f, projection_function(-x, n_modes=n_modes, W=7.0, a=a))


def test_midline_value_of_the_paper():
    assert round(projection_midline(n_modes=10, a=0.6), 4) == 0.6906
    with mpmath.workdps(30):
        exact = sym.projection_expr(10).subs({sym.a: sp.Rational(3, 5), sym.W: 1, sym.x: 0})
        assert abs(projection_midline(n_modes=10, a=0.6) - float(sp.N(exact, 30))) < 4 * ULP


def test_reference_methods_agree():
    """The closed-form mpmath reference (used for many modes) equals the plain sum."""
    xs = _edge_points(2.0, np.random.default_rng(1), n_uniform=3)
    for n_modes, a in [(2001, 0.6), (2000, 0.05), (301, 10.0)]:
        d = sym.projection_function_mp(xs, n_modes=n_modes, W=2.0, a=a, method="direct")
        c = sym.projection_function_mp(xs, n_modes=n_modes, W=2.0, a=a, method="closed")
        assert max(abs(u - v) / u for u, v in zip(d, c, strict=True)) < 1e-45


def test_reference_closed_form_at_1e5_modes_against_the_plain_sum():
    xs = [0.5 - 2.0**-40, 0.1]
    d = sym.projection_function_mp(xs, n_modes=100_000, a=0.6, dps=30, method="direct")
    c = sym.projection_function_mp(xs, n_modes=100_000, a=0.6, dps=30, method="closed")
    assert max(abs(u - v) / u for u, v in zip(d, c, strict=True)) < 1e-25


@pytest.mark.parametrize(
    ("n_modes", "a"),
    [(100_000, 0.6), (99_999, 0.6), (3335, 0.6), (201, 10.0), (100_000, 10.0), (100_000, 0.05)],
)
def test_no_overflow_and_few_ulps_at_many_modes_and_large_pa(n_modes, a):
    """n_modes = 1e5, and p a up to 1e3 (n_modes = 3335 at 0.6, n_modes = 201 at 10) or 5e5."""
    rng = np.random.default_rng(n_modes)
    W = 5.0
    xs = _edge_points(W, rng, n_uniform=4)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        f = projection_function(xs, n_modes=n_modes, W=W, a=a)
    assert np.all(np.isfinite(f))
    ref = sym.projection_function_mp(xs, n_modes=n_modes, W=W, a=a, dps=50)
    assert _rel_err_ulps(f, ref) <= TOL_ULPS


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="W/2"):
        projection_function([0.6], n_modes=9, W=1.0)
    with pytest.raises(ValueError, match="a must"):
        projection_function([0.0], n_modes=9, a=0.0)
    with pytest.raises(ValueError, match="positive integer"):
        projection_function([0.0], n_modes=0)
    assert np.isnan(projection_function([np.nan], n_modes=9)[0])


# --- limits and the exponent ----------------------------------------------------------


def test_continuum_limit_is_derived_and_matches():
    limit = sym.midline_continuum_limit()
    assert sp.simplify(limit - sp.pi**2 / (2 * sym.a)) == 0
    for a in (0.3, 0.45, 0.6):
        value = float(limit.subs(sym.a, a))
        # n_modes large enough that the missing terms, ~4 Q a e^{-Q a}, are < 1e-16, and
        # a small enough that the lattice corrections, 2 sech^2(pi^2/a) ~ 8 e^{-2 pi^2/a},
        # are too (4e-14 at a = 0.6; 2e-8 at a = 1 would fail)
        n_modes = int(2 * 80 / a) + 1
        assert abs(n_modes * projection_midline(n_modes=n_modes, a=a) / value - 1) < 1e-12
        assert abs(projection_midline_limit(a=a) / value - 1) < 1e-12


@pytest.mark.parametrize("a", [0.6, 3.0, 10.0])
@pytest.mark.parametrize("parity", ["odd", "even"])
def test_lattice_limit_by_poisson_summation(a, parity):
    """The limit for many modes is the lattice sum; checked with mpmath, and against 2000 modes."""
    off = 0 if parity == "odd" else mpmath.mpf(1) / 2
    with mpmath.workdps(30):
        lattice = 1 + 2 * mpmath.nsum(
            lambda p: (p + off) * a / mpmath.sinh((p + off) * a), [1 - 2 * off, mpmath.inf]
        )
        if parity == "even":
            lattice -= 1  # no p = 0 term; the sum above counts p = 1/2, 3/2, ... twice
        ghat = mpmath.quad(lambda s: s / mpmath.sinh(s) * mpmath.cos(2 * s), [0, mpmath.inf])
        assert abs(2 * ghat - mpmath.pi**2 / 2 * mpmath.sech(mpmath.pi) ** 2) < 1e-25
    lim = projection_midline_limit(a=a, parity=parity)
    assert abs(lim / float(lattice) - 1) < 1e-13
    n_modes = 2001 if parity == "odd" else 2000
    assert abs(n_modes * projection_midline(n_modes=n_modes, a=a) / lim - 1) < 1e-13
    if a == 10.0:  # the continuum value alone is far off at large a
        assert abs(lim / (math.pi**2 / (2 * a)) - 1) > 0.1


def test_local_exponent_derived_and_evaluated():
    assert sym.local_exponent_limit() == sp.Rational(-1, 2)
    nu = sp.lambdify((sym.n_modes, sym.a), sym.local_exponent_expr(), "mpmath")
    for n_modes in (5, 15, 40):
        assert abs(float(nu(n_modes, 0.6)) - midline_local_exponent(n_modes, a=0.6)) < 1e-10
    assert abs(midline_local_exponent(1000, a=0.6) + 0.5) < 1e-12
    # about -0.4 at N = 225 (n_modes = 15), inside the paper's N = 81 .. 1089
    assert abs(midline_local_exponent(15, a=0.6) + 0.40) < 0.01
    # the continuum exponent is the centred difference of the exact sums
    for n_modes in (9, 17, 33, 91):
        fd = math.log(
            projection_midline(n_modes=n_modes + 1) / projection_midline(n_modes=n_modes - 1)
        ) / (2 * math.log((n_modes + 1) / (n_modes - 1)))
        assert abs(fd - midline_local_exponent(n_modes)) < 1e-3


def test_theory_table_rows():
    rows = theory_table([9, 17, 33, 91], a=0.6)
    assert [r.N for r in rows] == [81, 289, 1089, 8281]
    assert all(abs(r.n_modes_f0_W - r.n_modes * r.f0_W) < 1e-15 for r in rows)
    assert abs(rows[-1].n_modes_f0_W - math.pi**2 / 1.2) < 1e-9
    assert [round(r.local_exponent, 2) for r in rows] == [-0.25, -0.43, -0.5, -0.5]


# --- the elastic reference ------------------------------------------------------------


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_elastic_profile_solves_navier(plane):
    xx, zz, k, nu = sp.symbols("x z k nu", positive=True)
    A = sp.symbols("A_x A_z")
    B = sp.symbols("B_x B_z")
    Ap, Bp = elastic_coefficients(A, B, nu=nu, plane=plane)
    c, s = sp.cos(k * xx), sp.sin(k * xx)
    u = [
        sp.exp(-k * zz) * ((A[i] * c + B[i] * s) + k * zz * (Bp[i] * c + Ap[i] * s))
        for i in (0, 1)
    ]
    mu = 1
    lam = 2 * nu / (1 - 2 * nu) if plane == "strain" else 2 * nu / (1 - nu)
    div = sp.diff(u[0], xx) + sp.diff(u[1], zz)
    for i, var in enumerate((xx, zz)):
        lap = sp.diff(u[i], xx, 2) + sp.diff(u[i], zz, 2)
        assert sp.simplify(mu * lap + (lam + mu) * sp.diff(div, var)) == 0
    # a wrong Poisson ratio must not pass: the check can fail
    Ap2, Bp2 = elastic_coefficients(A, B, nu=nu / 2, plane=plane)
    u2 = sp.exp(-k * zz) * ((A[0] * c + B[0] * s) + k * zz * (Bp2[0] * c + Ap2[0] * s))
    v2 = sp.exp(-k * zz) * ((A[1] * c + B[1] * s) + k * zz * (Bp2[1] * c + Ap2[1] * s))
    div2 = sp.diff(u2, xx) + sp.diff(v2, zz)
    lap2 = sp.diff(u2, xx, 2) + sp.diff(u2, zz, 2)
    assert sp.simplify(lap2 + (lam + 1) * sp.diff(div2, xx)) != 0


def test_elastic_profile_numbers():
    W, nu = 1.0, 0.3
    k = 2 * np.pi / W
    A, B = [1.0, 0.0], [0.0, 0.5]
    x = np.linspace(0, W, 5)
    u0 = elastic_profile(x, 0.0, k=k, A=A, B=B, nu=nu)
    assert np.allclose(u0, np.outer(np.cos(k * x), A) + np.outer(np.sin(k * x), B))
    # far from the face the amplitude falls like k z e^{-k z} (figure 1a against 1b)
    z = 5.0 * W
    g = elastic_gamma(nu)
    amp = np.abs(elastic_profile(0.0, z, k=k, A=A, B=B, nu=nu))
    assert np.allclose(amp, np.exp(-k * z) * np.abs(np.array(A) + k * z * g * np.array([-1.5, 0])))
    assert (
        np.abs(elastic_profile(0.0, W, k=3 * k, A=A, B=B, nu=nu)).max()
        < np.abs(elastic_profile(0.0, W, k=k, A=A, B=B, nu=nu)).max()
    )


@pytest.mark.parametrize("n_max", [1, 5, 10, 40])
def test_elastic_staircase_slope(n_max):
    W = 22.2
    p, kappa = elastic_rates(n_max, W=W)
    assert len(p) == 8 * n_max + 4
    # four modes per rate: 4 at 0, then 4 at each of +-2 pi n / W
    _, counts = np.unique(np.round(kappa * W / (2 * np.pi)).astype(int), return_counts=True)
    assert np.all(counts == 4)
    slope = elastic_slope(n_max, W=W).slope
    # the least-squares slope is pi/(2W) (1 - 15/(4 L^2 - 1)), L = 4 n_max + 2 (derived
    # in elastic_slope_deviation); exact to rounding, and within 1% once n_max >= 5
    assert abs(slope / (np.pi / (2 * W)) - (1 + elastic_slope_deviation(n_max))) < 1e-12
    if n_max >= 5:
        assert abs(slope / (np.pi / (2 * W)) - 1) < 1e-2


def _strip_mp(kR, nu):
    """Transmission in the plain basis e^{-+kz} at enough digits (independent check)."""
    with mpmath.workdps(30 + int(kR * 2 / math.log(10))):
        one, i = mpmath.mpf(1), mpmath.mpc(0, 1)
        g = one / (3 - 4 * mpmath.mpf(nu))
        lam = (3 * g - 1) / (1 - g)
        M = mpmath.matrix([[-g, -i * g], [-i * g, g]])
        Id, Pi = mpmath.eye(2), mpmath.matrix([[1, 0], [0, -1]])
        Dz, Dx = mpmath.matrix([[1, 0], [0, lam + 2]]), mpmath.matrix([[0, i], [i * lam, 0]])
        R = mpmath.mpf(kR)  # k = 1
        # decaying e^{-z}(I + z M) U and growing Pi e^{z}(I - z M) U
        ud, ug = mpmath.exp(-R) * (Id + R * M), mpmath.exp(R) * Pi * (Id - R * M)
        dud = mpmath.exp(-R) * ((M - Id) - R * M)
        dug = mpmath.exp(R) * Pi * ((Id - M) - R * M)
        td, tg = Dz * dud + Dx * ud, Dz * dug + Dx * ug
        S = mpmath.matrix(4, 4)
        for r in range(2):
            for c in range(2):
                S[r, c], S[r, c + 2] = Id[r, c], Pi[r, c]
                S[r + 2, c], S[r + 2, c + 2] = td[r, c], tg[r, c]
        T = mpmath.matrix(2, 2)
        for col in range(2):
            sol = mpmath.lu_solve(S, mpmath.matrix([int(col == 0), int(col == 1), 0, 0]))
            U = ud * mpmath.matrix(sol[0:2]) + ug * mpmath.matrix(sol[2:4])
            T[0, col], T[1, col] = U[0], U[1]
        scaled = T * mpmath.exp(R)
        return np.array([[complex(scaled[r, c]) for c in range(2)] for r in range(2)])


def _strip_shooting(kR, nu):
    """Naive float64 shooting: carry face data from z = 0 to z = R and solve there."""
    g = 1 / (3 - 4 * nu)
    lam = (3 * g - 1) / (1 - g)
    M = g * np.array([[-1, -1j], [-1j, 1]])
    Id, Pi = np.eye(2), np.diag([1.0, -1.0])
    Dz, Dx = np.diag([1.0, lam + 2]), np.array([[0, 1j], [1j * lam, 0]])

    def data(z):  # rows: u (2), traction (2); columns: the four solutions
        ud, ug = np.exp(-z) * (Id + z * M), np.exp(z) * Pi @ (Id - z * M)
        dud, dug = np.exp(-z) * ((M - Id) - z * M), np.exp(z) * Pi @ ((Id - M) - z * M)
        return np.block([[ud, ug], [Dz @ dud + Dx @ ud, Dz @ dug + Dx @ ug]])

    with np.errstate(all="ignore"):  # past kR ~ 700 it overflows outright
        prop = data(kR) @ np.linalg.inv(data(0.0))  # face data at 0 -> face data at R
        tau0 = -np.linalg.solve(prop[2:, 2:], prop[2:, :2])  # free face: traction(R) = 0
        return (prop[:2, :2] + prop[:2, 2:] @ tau0) * np.exp(kR)


@pytest.mark.parametrize("kR", [0.5, 5.0, 50.0, 200.0, 1000.0])
@pytest.mark.parametrize("nu", [0.3, -0.5, 0.45])
def test_strip_transmission_against_mpmath(kR, nu):
    st = strip_transmission(kR / 2.0, 2.0, nu=nu)
    ref = _strip_mp(kR, nu)
    # a 4x4 solve with O(kR) entries: rounding ~ kR eps; 1e-13 holds to kR = 1000
    assert np.abs(st.scaled - ref).max() / np.abs(ref).max() < 1e-13
    # then |d sigma_i| <= |dT| <= 2e-13 sigma_max (Weyl): the logs of the two singular
    # values (ratio ~ kR^2) agree to 2e-13 sigma_max / sigma_i
    sv = np.linalg.svd(ref, compute_uv=False)
    err = np.abs(st.log_singular_values - (-kR + np.log(sv)))
    assert np.all(err <= 2e-13 * sv[0] / sv)
    assert np.all(np.isfinite(st.log_singular_values))
    if kR >= 50:  # where naive shooting fails: cancellations of e^{kR} against e^{-kR}
        shoot = _strip_shooting(kR, nu)
        assert not np.abs(shoot - ref).max() / np.abs(ref).max() < 1e-3


def test_strip_transmission_limits():
    assert np.allclose(strip_transmission(1e-9, 1.0, nu=0.3).matrix, np.eye(2), atol=1e-8)
    assert np.array_equal(strip_transmission(0.0, 1.0, nu=0.3).matrix, np.eye(2))
    deep = strip_transmission(1.0, 2000.0, nu=0.3)
    assert np.all(deep.matrix == 0)  # e^{-2000} underflows; the logs do not
    assert np.all(np.abs(deep.log_singular_values + 2000.0) < 20.0)
    with pytest.raises(ValueError, match="nu"):
        strip_transmission(1.0, 1.0, nu=0.5)


# --- signal capacity ------------------------------------------------------------------


def test_capacity_numbers():
    W = 30.0
    eps = 1e-3
    assert elastic_capacity(eps, W=W, R=W) == pytest.approx(-2 / math.pi * math.log(eps))
    assert signal_capacity(eps, R=W, chi=math.pi / (2 * W)) == elastic_capacity(eps, W=W, R=W)
    # the paper: chi = 0.6/W, five scalars to depth W need exp(-0.6 * 4) = 0.09
    need = precision_needed(5, R=W, chi=0.6 / W)
    assert need == pytest.approx(math.exp(-2.4), rel=1e-15)
    assert round(need, 2) == 0.09
    assert mode_capacity(need, R=W, chi=0.6 / W) == 5
    assert mode_capacity(need * 1.01, R=W, chi=0.6 / W) == 4
    assert mode_capacity(0.5, R=W, chi=0.6 / W, kappa_0=1.0) == 0
    assert precision_needed(1, R=W, chi=0.6 / W) == 1.0  # p = 0 is free
    for n in range(1, 30):  # the inverse of precision_needed, despite exp/log rounding
        assert mode_capacity(precision_needed(n, R=W, chi=0.6 / W), R=W, chi=0.6 / W) == n
    with pytest.raises(ValueError):
        mode_capacity(1.5, R=W, chi=0.6 / W)


# --- the fit of a and the comparison with chi W ----------------------------------------


def _synthetic(rng, *, n_modes, W, depth, a, rel_noise, relative, bin_width=2.0):
    half = 0.5 * depth
    k = int(np.ceil((half - 0.5 * bin_width) / bin_width))
    edges = bin_width * (np.arange(-k, k + 2) - 0.5)
    edges[0], edges[-1] = -half, half
    t, w = np.polynomial.legendre.leggauss(16)
    lo, hi = edges[:-1, None], edges[1:, None]
    nodes = 0.5 * (lo + hi) + 0.5 * (hi - lo) * t
    true = projection_function(nodes, n_modes=n_modes, W=depth, a=a * depth / W) @ w / 2
    # heteroscedastic (relative) noise goes with its sigma; equal noise without
    sigma = rel_noise * (true if relative else np.full_like(true, true.mean()))
    f = true + sigma * rng.standard_normal(true.shape)
    return 0.5 * (edges[:-1] + edges[1:]), f, edges, sigma


@pytest.mark.parametrize(("depth_over_W", "weighted"), [(1.0, False), (1.0, True), (3.0, False)])
def test_fit_recovers_a(depth_over_W, weighted):
    rng = np.random.default_rng(3)
    W, a_true, n_modes = 30.0, 0.6, 33
    pulls = []
    for _ in range(25):
        x, f, edges, sigma = _synthetic(
            rng,
            n_modes=n_modes,
            W=W,
            depth=W * depth_over_W,
            a=a_true,
            rel_noise=0.03,
            relative=weighted,
        )
        fit = fit_projection(
            x,
            f,
            n_modes=n_modes,
            W=W,
            depth=W * depth_over_W,
            edges=edges,
            sigma=sigma if weighted else None,
        )
        assert fit.a_stderr > 0
        pulls.append((fit.a - a_true) / fit.a_stderr)
    pulls = np.array(pulls)
    # each within 4 standard errors (a 6e-5 chance per fit for a Gaussian pull);
    # the spread of 25 pulls is 1 +- 0.15, so [0.55, 1.6] fails only on a wrong error bar
    assert np.all(np.abs(pulls) < 4), pulls
    assert 0.55 < pulls.std() < 1.6, pulls.std()


def test_fit_exact_profile_and_comparison():
    W = 10.0
    x = np.linspace(-5.0, 5.0, 41)
    f = projection_function(x, n_modes=17, W=W, a=0.72)
    fit = fit_projection(x, f, n_modes=17, W=W, a0=0.3)
    assert abs(fit.a - 0.72) < 1e-9
    cmp = compare_a_chi(fit, chi=0.6 / W, chi_stderr=0.03 / W)
    assert cmp.chi_W == pytest.approx(0.6)
    assert cmp.n_sigma == pytest.approx((fit.a - 0.6) / math.hypot(fit.a_stderr, 0.03))
    assert "combined sigma" in cmp.summary()
    with pytest.raises(ValueError):
        fit_projection(x[:1], f[:1], n_modes=17, W=W)


# --- reference data and the CLI -------------------------------------------------------


def test_reference_csv_round_trip(tmp_path):
    prof = ProfileData(
        np.array([-0.5, 0.0, 0.25]), np.array([3.0, 0.25, 0.5]), label="ex", source="test"
    )
    mid = MidlineData(np.array([81.0, 289.0]), np.array([0.73, 0.47]), label="mid", source="test")
    for data in (prof, mid):
        path = write_reference_csv(tmp_path / "ref.csv", data)
        back = load_reference_csv(path)
        assert type(back) is type(data) and back.source == "test"
        for field in ("x_over_W", "f_times_W") if data is prof else ("N", "f0_times_W"):
            assert np.array_equal(getattr(back, field), getattr(data, field))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x_over_W,f_times_W\n0,1\n", "2: missing '# source"),
        ("# source: s\nx,f\n0,1\n", ":2: columns must be"),
        ("# source: s\nN,f0_times_W\n81,abc\n", ":3: not a number"),
        ("# source: s\nN,f0_times_W\n81,0.7,1\n", ":3: expected 2 values"),
        ("# source: s\nx_over_W,f_times_W\n0.7,1\n", ":3: x_over_W must lie"),
        ("# source: s\nN,f0_times_W\n81,-1\n", ":3: f0_times_W must be positive"),
        ("# source: s\nN,f0_times_W\nnan,1\n", ":3: values must be finite"),
        ("# source: s\nN,f0_times_W\n", ": no data rows"),
    ],
)
def test_reference_csv_errors(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ReferenceDataError) as err:
        load_reference_csv(path)
    msg = str(err.value)
    assert message.split(": ", 1)[-1] in msg and "\n" not in msg
    assert msg.startswith(f"{path}:")


def test_run_theory_writes_figure_and_table(tmp_path):
    from transmissibility.runs import run_theory

    ref = write_reference_csv(
        tmp_path / "in" / "mid.csv",
        MidlineData(np.array([100.0, 400.0]), np.array([0.7, 0.4]), label="ex", source="test"),
    )
    text = run_theory(
        n_modes=[9, 17, 33, 91], a=0.6, out_dir=tmp_path / "out", reference_csv=[ref]
    )
    assert (tmp_path / "out" / "fig_theory.png").stat().st_size > 10_000
    lines = (tmp_path / "out" / "theory_table.csv").read_text().splitlines()
    assert lines[0].startswith("n_modes,N,f0_times_W")
    row = lines[1].split(",")
    assert (int(row[0]), int(row[1])) == (9, 81)
    assert float(row[2]) == projection_midline(n_modes=9)
    assert "0.730726" in text and "reference: ex" in text
