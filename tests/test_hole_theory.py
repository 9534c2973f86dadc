"""The elastic reference for a circular hole (theory.hole) against its exact derivation.

Tolerances: ``ULP = 2.2e-16``. ``G_m(r)`` is built from O(1) scaled powers
``exp(-(m -+ 1) t)``, ``t = ln(r/R)``, each with the relative error ``|s t| ULP`` of
rounding its argument, and a well-conditioned 4x4 solve: ``10 (1 + (m + 1) t) ULP``
relative covers it. Other tolerances are stated where they are used.
"""

import math
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from theory import (
    HoleTransmission,
    hole_decay_exponent,
    hole_field,
    hole_projection,
    hole_transmission,
)
from theory import symbolic as sym
from theory.elastic import elastic_gamma
from theory.hole import _system  # the scaled system, for its condition number

ULP = 2.0**-52
# (nu, plane) pairs from the ordinary to both ends of the allowed range; a 2D packing
# near jamming has the plane-stress nu close to 1
MEDIA = [(0.3, "strain"), (0.4999, "strain"), (0.9999, "stress"), (-0.99, "stress")]


def _lam(nu, plane):
    """``lambda/mu`` (plane stress: the 2D ``lambda``)."""
    return 2 * nu / (1 - 2 * nu) if plane == "strain" else 2 * nu / (1 - nu)


def _reference(m, r, **kw):
    """``G_m(r)`` from the exact solutions in 40-digit arithmetic, as floats."""
    G = sym.hole_field_mp(m, r, **kw)
    return np.array([[[float(g[i, j]) for j in range(2)] for i in range(2)] for g in G])


def _rel_err(G, ref):
    """Relative error at each radius in the max-norm (a 2-norm would square ``G``, which
    underflows for large ``m`` far out)."""
    return np.abs(G - ref).max(axis=(1, 2)) / np.abs(ref).max(axis=(1, 2))


# --- the exact derivation ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("m", "expected"),
    [
        (0, [1, 1, -1, -1]),
        (1, [2, 0, 0, -2]),
        (2, [3, 1, -1, -3]),
        (3, [4, 2, -2, -4]),
        (sym.m, [sym.m + 1, sym.m - 1, 1 - sym.m, -sym.m - 1]),
    ],
)
def test_exponents_are_michells(m, expected):
    assert [sp.simplify(s - e) for s, e in zip(sym.hole_exponents(m), expected, strict=True)] == [
        0
    ] * 4
    assert [s for s, *_ in sym.hole_radial_expr(m)] == sym.hole_exponents(m)


@pytest.mark.parametrize("m", [0, 1, 2, 3, sym.m])
def test_every_solution_is_in_equilibrium_and_they_are_independent(m):
    solutions = sym.hole_solutions_expr(m)
    assert len(solutions) == 4
    for u_r, u_theta in solutions:
        for f in sym.polar_stress_divergence(u_r, u_theta):
            assert sp.simplify(f) == 0
    # independent: the radial parts at two radii span four dimensions
    values = {sym.kappa: sp.Rational(9, 5)} | ({sym.m: 4} if m is sym.m else {})
    radial = sym.hole_radial_expr(m)
    rows = [
        [(f_r if k == 0 else f_t).subs(values).subs(sym.r, rv) for _, f_r, f_t in radial]
        for rv in (sp.Integer(1), sp.Rational(3, 2))
        for k in (0, 1)
    ]
    assert sp.Matrix(rows).rank() == 4


def test_the_check_can_fail_and_nu_enters_one_pair_only():
    radial = sym.hole_radial_expr(sym.m)
    c, s = sp.cos(sym.m * sym.theta), sp.sin(sym.m * sym.theta)
    nu_free = [not (f_r.has(sym.kappa) or f_t.has(sym.kappa)) for _, f_r, f_t in radial]
    # s = m - 1 and s = -(m + 1) are gradients of harmonic potentials: free of nu
    assert nu_free == [False, True, False, True]
    # the decaying nu-dependent field with a wrong kappa is not in equilibrium
    _, f_r, f_t = radial[2]
    wrong = {sym.kappa: sym.kappa + 1}
    f = sym.polar_stress_divergence(f_r.subs(wrong) * c, f_t.subs(wrong) * s)
    assert sp.simplify(f[0]) != 0


def test_m1_has_kelvins_log_field():
    radial = sym.hole_radial_expr(1)
    kelvin = [(f_r, f_t) for _, f_r, f_t in radial if f_r.has(sp.log) or f_t.has(sp.log)]
    assert len(kelvin) == 1
    f_r, f_t = kelvin[0]
    # the log part is a translation (1, -1) times -kappa log r
    assert sp.simplify(sp.diff(f_r, sym.r) * sym.r + sym.kappa) == 0
    assert sp.simplify(sp.diff(f_t, sym.r) * sym.r - sym.kappa) == 0


# --- the numeric field against the exact one -----------------------------------------------


@pytest.mark.parametrize("m", [2, 3, 7, 40])
@pytest.mark.parametrize(("nu", "plane"), MEDIA)
def test_infinite_plane_against_the_exact_decaying_pair(m, nu, plane):
    r = np.geomspace(1.0, 1e3, 13) * 0.7
    G = hole_field(m, r, R=0.7, nu=nu, plane=plane)
    ref = _reference(m, r, R=0.7, nu=nu, plane=plane)
    t = np.log(r / 0.7)
    assert np.all(_rel_err(G, ref) <= 10 * (1 + (m + 1) * t) * ULP)
    assert np.allclose(G[0], np.eye(2), rtol=0, atol=4 * ULP)


@pytest.mark.parametrize("m", [0, 1, 2, 5, 30, 200])
@pytest.mark.parametrize("ratio", [1.5, 2.0, 1e4])
@pytest.mark.parametrize(("nu", "plane"), MEDIA)
def test_annulus_against_the_exact_solutions(m, ratio, nu, plane):
    """The solve adds ``cond`` ulps (the module's scaled 4x4 system; tens to hundreds
    only in the thinner annuli near incompressibility) to the powers' ``(m + 1) t``."""
    R = 2.0
    R_out = ratio * R
    # away from R_out, where G -> 0 and only its absolute error is small; below
    # 10 R, where G stays above the underflow threshold for m <= 200
    r = R * np.geomspace(1.0, min(math.sqrt(ratio), 10.0), 9)
    G = hole_field(m, r, R=R, R_out=R_out, nu=nu, plane=plane)
    ref = _reference(m, r, R=R, R_out=R_out, nu=nu, plane=plane)
    t = np.log(r / R)
    kappa = 1 / elastic_gamma(nu, plane=plane)
    cond = 1.0 if m == 0 else np.linalg.cond(_system(m, math.log(ratio), kappa))
    assert np.all(np.isfinite(G))
    assert np.all(_rel_err(G, ref) <= 10 * (cond + (m + 1) * t) * ULP)
    ends = hole_field(m, [R, R_out], R=R, R_out=R_out, nu=nu, plane=plane)
    assert np.allclose(ends[0], np.eye(2), rtol=0, atol=4 * cond * ULP)
    assert np.allclose(ends[1], 0.0, rtol=0, atol=4 * cond * ULP)


@pytest.mark.parametrize("m", [0, 2, 3, 4])
def test_annulus_converges_to_the_plane(m):
    """``|G_annulus - G_plane| / |G_plane|`` at fixed ``r`` falls like ``R_out^-2(m-1)``
    (``R_out^-2`` for m = 0); the next correction is ``(r/R_out)^2`` relative, which
    bounds the deviation of the fitted power."""
    r = np.array([2.0])
    plane_field = hole_field(m, r, R=1.0, nu=0.3)
    R_outs = np.array([40.0, 80.0])
    diff = [
        _rel_err(hole_field(m, r, R=1.0, R_out=R_out, nu=0.3), plane_field)[0] for R_out in R_outs
    ]
    power = -np.diff(np.log(diff))[0] / math.log(2.0)
    expected = 2 if m == 0 else 2 * (m - 1)
    assert abs(power / expected - 1) < (r[0] / R_outs[0]) ** 2


@pytest.mark.parametrize("m", [0, 1, 2, 5])
@pytest.mark.parametrize("R_out", [None, 6.0])
@pytest.mark.parametrize(("nu", "plane"), [(0.3, "strain"), (0.95, "stress")])
def test_field_solves_navier_by_finite_differences(m, R_out, nu, plane):
    """A second central difference of step ``h`` errs by ``h^2/12`` times the fourth
    derivative; for a field of harmonic ``m`` (powers down to ``r^-(m+1)``) each
    derivative brings ``~ (m + 3)/r``, so relative to the size ``(m + 3)^2 |u| / r^2`` of
    a second derivative (times ``lambda + 2 mu``, the largest coefficient) the error is
    ``((m + 3) h / r)^2 / 12``; ten times that, plus the rounding ``4 ULP |u| / h^2``
    of each difference, bounds the residual (``|u|`` the field's amplitude on the
    circle, not at the point, which may lie near a node of ``cos m theta``).
    A wrong ``lambda`` must leave a residual ten times above it (``m >= 1``: ``m = 0``
    fields are divergence-free or of constant divergence, in equilibrium for any
    ``lambda``); as ``lambda (grad div u)`` stays of the size of ``lap u`` when
    ``lambda`` is large, halving ``lambda`` changes the residual by ``~ |lap u| / 2``."""
    if m == 1 and R_out is None:
        pytest.skip("m = 1 needs a finite R_out")
    lam = _lam(nu, plane)

    def u_xy(x, y, j):
        rr, th = np.hypot(x, y), np.arctan2(y, x)
        G = hole_field(m, rr, R=1.0, R_out=R_out, nu=nu, plane=plane)[:, :, j]
        c, s = (1.0, 1.0) if m == 0 else (np.cos(m * th), np.sin(m * th))
        u_r, u_t = G[:, 0] * c, G[:, 1] * s
        return np.stack([u_r * np.cos(th) - u_t * np.sin(th), u_r * np.sin(th) + u_t * np.cos(th)])

    for rr in (1.6, 3.0):
        h = 2e-4 * rr
        amplitude = np.abs(hole_field(m, rr, R=1.0, R_out=R_out, nu=nu, plane=plane)).max()
        for th in (0.3, 2.2):
            x0, y0 = rr * math.cos(th), rr * math.sin(th)
            offsets = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)]
            xs = np.array([x0 + a * h for a, b in offsets])
            ys = np.array([y0 + b * h for a, b in offsets])
            for j in (0, 1):
                u = u_xy(xs, ys, j).reshape(2, 3, 3)  # [component, x offset, y offset]
                d_xx = (u[:, 2, 1] - 2 * u[:, 1, 1] + u[:, 0, 1]) / h**2
                d_yy = (u[:, 1, 2] - 2 * u[:, 1, 1] + u[:, 1, 0]) / h**2
                d_xy = (u[:, 2, 2] - u[:, 2, 0] - u[:, 0, 2] + u[:, 0, 0]) / (4 * h**2)
                grad_div = np.array([d_xx[0] + d_xy[1], d_xy[0] + d_yy[1]])
                lap = d_xx + d_yy
                scale = (lam + 2) * (m + 3) ** 2 * amplitude / rr**2
                tol = 10 * ((m + 3) * h / rr) ** 2 / 12 + 4 * ULP * (rr / ((m + 3) * h)) ** 2
                assert np.abs(lap + (lam + 1) * grad_div).max() <= tol * scale
                if m >= 1:
                    wrong = np.abs(lap + (lam / 2 + 1) * grad_div).max()
                    assert wrong > 10 * tol * scale


# --- transmission spectrum and projection --------------------------------------------------


@pytest.mark.parametrize(("nu", "plane"), MEDIA)
def test_transmission_spectrum(nu, plane):
    R, R_out, m_max = 1.0, 20.0, 6
    r = np.geomspace(R, R_out, 200)
    tr = hole_transmission(r, R=R, m_max=m_max, R_out=R_out, nu=nu, plane=plane)
    assert isinstance(tr, HoleTransmission)
    assert tr.sigma.shape == (len(r), m_max + 1, 2)
    assert list(tr.multiplicity) == [1] + [2] * m_max
    # unit at the rim (G = I), ordered, and falling outwards for every m
    assert np.allclose(tr.sigma[0], 1.0, rtol=0, atol=8 * ULP)
    assert np.all(tr.sigma[:, :, 0] >= tr.sigma[:, :, 1])
    assert np.all(np.diff(tr.sigma, axis=0) <= 8 * ULP)
    assert np.allclose(tr.sigma[-1], 0.0, atol=8 * ULP)
    values, labels = tr.spectrum()
    assert values.shape == labels.shape == (len(r), 2 + 4 * m_max) == (len(r), tr.n_total)
    assert np.all(np.diff(values, axis=1) <= 0)
    for row in labels[[0, 50, 150]]:
        assert np.bincount(row).tolist() == [2] + [4] * m_max
    # the flattened spectrum holds the same numbers as sigma
    k = 100
    assert np.allclose(
        np.sort(values[k]), np.sort(np.repeat(tr.sigma[k], [1] + [2] * m_max, 0).ravel())
    )


@pytest.mark.parametrize("m", [2, 3, 6, 10])
def test_far_field_power_of_the_largest_singular_value(m):
    """Infinite plane: the leading term ``r^-(m-1)`` has a correction ``(R/r)^2``
    relative, so the log-log slope over ``[1e3, 1e4] R`` is within ``~4 (R/r)^2``."""
    r = np.geomspace(1e3, 1e4, 5)
    sigma = np.linalg.svd(hole_field(m, r, R=1.0, nu=0.4), compute_uv=False)[:, 0]
    slope = np.polyfit(np.log(r), np.log(sigma), 1)[0]
    assert abs(-slope - hole_decay_exponent(m)) < 4 * (m + 1) * (1.0 / r[0]) ** 2
    r_all = np.geomspace(1.0, 1e3, 300)
    sigma_all = np.linalg.svd(hole_field(m, r_all, R=1.0, nu=0.4), compute_uv=False)
    assert np.all(np.diff(sigma_all, axis=0) <= 0)


def test_decay_exponents():
    assert [hole_decay_exponent(m) for m in (0, 2, 3, 9)] == [1, 1, 2, 8]
    with pytest.raises(ValueError, match="m = 1"):
        hole_decay_exponent(1)


@pytest.mark.parametrize("m_max", [0, 1, 3, 20])
@pytest.mark.parametrize("ratio", [1.05, 3.0, 1e4])
def test_projection_integrates_to_one(m_max, ratio):
    """Integrated by a rule unlike the module's (uniform panels in ``ln r`` of width
    ``1/(4 (m_max + 1))``, half an e-fold of the fastest exponential, with 30 Gauss
    nodes each): both are exact to rounding, so the integral is 1 to ``1e-12``."""
    R = 0.5
    R_out = ratio * R
    T = math.log(ratio)
    n_panels = math.ceil(4 * (m_max + 1) * T)
    x, w = np.polynomial.legendre.leggauss(30)
    edges = np.linspace(0.0, T, n_panels + 1)
    half = 0.5 * np.diff(edges)[:, None]
    t = (edges[:-1, None] + half * (x + 1)).ravel()
    weights = (half * w).ravel()
    rv = R * np.exp(t)
    f = hole_projection(rv, R=R, m_max=m_max, R_out=R_out, nu=0.9, plane="stress")
    assert abs(np.sum(weights * f * 2 * math.pi * rv**2) - 1.0) < 1e-12
    f = hole_projection(
        np.geomspace(R, R_out, 50), R=R, m_max=m_max, R_out=R_out, nu=0.9, plane="stress"
    )
    assert np.all(f[:-1] > 0) and f[-1] < 1e-12 * f[0]


def test_package_import_stays_light():
    code = "import sys, theory; theory.hole_projection; assert 'sympy' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# --- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: hole_field(-1, 1.0, R=1.0, nu=0.3), "m must be an integer"),
        (lambda: hole_field(2.5, 1.0, R=1.0, nu=0.3), "m must be an integer"),
        (lambda: hole_field(True, 1.0, R=1.0, nu=0.3), "m must be an integer"),
        (lambda: hole_field(2, 1.0, R=0.0, nu=0.3), "R must be positive"),
        (lambda: hole_field(2, 1.0, R=1.0, R_out=1.0, nu=0.3), "R_out must be"),
        (lambda: hole_field(2, 0.5, R=1.0, nu=0.3), "r must lie in"),
        (lambda: hole_field(2, 3.0, R=1.0, R_out=2.0, nu=0.3), "r must lie in"),
        (lambda: hole_field(2, [np.nan], R=1.0, nu=0.3), "r must lie in"),
        (lambda: hole_field(2, 1.0, R=1.0, nu=0.5), "nu must lie in"),
        (lambda: hole_field(2, 1.0, R=1.0, nu=1.0, plane="stress"), "nu must lie in"),
        (lambda: hole_field(2, 1.0, R=1.0, nu=0.3, plane="shell"), "plane must be"),
        (lambda: hole_field(1, 1.0, R=1.0, nu=0.3), "m = 1 needs a finite R_out"),
        (lambda: hole_transmission(1.0, R=1.0, m_max=-1, R_out=2.0, nu=0.3), "m_max must"),
        (lambda: hole_transmission(1.0, R=1.0, m_max=2, nu=0.3), "m_max >= 1 needs"),
        (lambda: hole_projection(1.0, R=1.0, m_max=2, R_out=None, nu=0.3), "R_out must be"),
        (lambda: sym.hole_field_mp(1, [1.0], R=1.0, nu=0.3), "m = 1 needs"),
    ],
)
def test_bad_input_is_refused(call, message):
    with pytest.raises(ValueError, match=message) as err:
        call()
    assert "\n" not in str(err.value)


def test_kappa_is_one_over_gamma():
    """The symbolic ``kappa`` is the strip module's ``1/gamma`` (both planes)."""
    nu = sp.Symbol("nu")
    assert sp.simplify(1 / elastic_gamma(nu, plane="strain") - (3 - 4 * nu)) == 0
    assert sp.simplify(1 / elastic_gamma(nu, plane="stress") - (3 - nu) / (1 + nu)) == 0
    lam = (3 - sym.kappa) / (sym.kappa - 1)
    for plane in ("strain", "stress"):
        kappa = 1 / elastic_gamma(nu, plane=plane)
        assert sp.simplify(lam.subs(sym.kappa, kappa) - _lam(nu, plane)) == 0


# --- the conformal medium (theory.conformal): a twisted kagome lattice's continuum ---


@pytest.mark.parametrize("power", [sym.m, 2, 3, 5])
def test_a_conformal_mode_has_no_shear_and_falls_as_r_to_the_minus_m(power):
    """z^-m: zero shear strain, harmonic m + 1 on a circle, amplitude r^-m, and no stress
    in the medium without bulk modulus (lambda = -mu, the limit kappa -> oo)."""
    u_r, u_t = sym.conformal_hole_expr(power)
    assert all(sp.simplify(e) == 0 for e in sym.polar_shear_strain(u_r, u_t))
    assert sp.simplify(u_r**2 + u_t**2 - sym.r ** (-2 * power)) == 0
    assert sp.simplify(u_r - sp.cos((power + 1) * sym.theta) / sym.r**power) == 0
    for f in sym.polar_stress_divergence(u_r, u_t):
        assert sp.limit(sp.simplify(f), sym.kappa, sp.oo) == 0


def test_a_field_that_is_not_conformal_has_shear():
    """The check can fail: the anti-analytic conj(z)^-2 and the isotropic medium's
    decaying m = 3 field both have shear strain."""
    u_r, u_t = sym.conformal_hole_expr(2)
    assert any(sp.simplify(e) != 0 for e in sym.polar_shear_strain(u_r, -u_t))
    elastic = sym.hole_solutions_expr(3)[2]  # s = 1 - m
    assert any(sp.simplify(e) != 0 for e in sym.polar_shear_strain(*elastic))


def test_the_conformal_hole_has_two_modes_per_power_from_two():
    from theory import conformal_hole

    c = conformal_hole(7)
    np.testing.assert_array_equal(c.power, [2, 2, 3, 3, 4, 4, 5])
    np.testing.assert_array_equal(c.harmonic, c.power + 1)
    t = c.transmission(np.array([2.0, 4.0]), R=2.0)
    np.testing.assert_array_equal(t[1], 0.5**c.power)
    with pytest.raises(ValueError, match="n_modes"):
        conformal_hole(0)
    with pytest.raises(ValueError, match="at least R"):
        c.transmission([1.0], R=2.0)
