"""Exact expressions of the projection-function theory (sympy), and an mpmath reference.

Everything here is exact or arbitrary-precision and never in a hot path; the
fast evaluators are in :mod:`theory.projection`.

The results derived, with the symbols ``x`` (from the mid-line), ``W``, ``a``,
``n_modes`` (the number of free modes) and ``N = n_modes^2``:

* The term of mode ``p``, ``p a / (W sinh(p a)) exp(2 p a x / W)``, integrates to
  exactly 1 over ``[-W/2, W/2]`` for every ``p != 0`` (and ``p = 0``, whose term is
  the limit ``1/W``), so ``int f = 1`` (:func:`term_integral`,
  :func:`projection_integral`).
* ``n_modes f(0) W = sum_p g(p a)`` with ``g(s) = s / sinh(s)``. As
  ``n_modes -> oo`` it tends to the lattice sum over all (half-)integers, which is
  the continuum value ``(1/a) int g = pi^2/(2a)`` (:func:`midline_continuum_limit`,
  derived from ``1/sinh s = 2 sum_k e^{-(2k+1)s}`` and ``sum 1/(2k+1)^2 = pi^2/8``)
  up to the Poisson-summation corrections of :func:`midline_lattice_limit`, which are
  ``2 sech^2(pi^2/a)`` relative (4e-14 at a = 0.6).
* Reading the sum over the ``n_modes`` cells ``[p - 1/2, p + 1/2]`` as an integral
  (the midpoint rule) extends ``n_modes f(0) W`` to real ``n_modes``:
  ``F(n_modes) = (2/a) int_0^{n_modes a/2} g(s) ds``; then, with ``F' = dF/dn_modes``,
  the local exponent is ::

      d ln f(0) / d ln N = (n_modes F'(n_modes) / F(n_modes) - 1) / 2
                         = (n_modes g(n_modes a/2) / F(n_modes) - 1) / 2

  (:func:`local_exponent_expr`), which tends to ``-1/2`` as ``n_modes -> oo``
  (:func:`local_exponent_limit`) and is near 0 for ``n_modes a << 1``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable

import mpmath
import sympy as sp

__all__ = [
    "W",
    "a",
    "continuum_midline_expr",
    "local_exponent_expr",
    "local_exponent_limit",
    "midline_continuum_limit",
    "midline_lattice_limit",
    "n_modes",
    "p_values",
    "projection_expr",
    "projection_function_mp",
    "projection_integral",
    "projection_term",
    "term_integral",
    "x",
]

x = sp.Symbol("x", real=True)
W = sp.Symbol("W", positive=True)
a = sp.Symbol("a", positive=True)
# the number of free modes, read as a real variable in the continuum extension
n_modes = sp.Symbol("n_modes", positive=True)
_s = sp.Symbol("s", positive=True)
_k = sp.Symbol("k", integer=True, nonnegative=True)


def p_values(n_modes: int) -> list[sp.Rational]:
    """The labels ``p = -(n_modes - 1)/2 .. (n_modes - 1)/2`` (half-integers for even n_modes)."""
    return [sp.Rational(2 * j - (n_modes - 1), 2) for j in range(n_modes)]


def projection_term(p: sp.Expr | int) -> sp.Expr:
    """``p a / (W sinh(p a)) exp(2 p a x / W)``; for ``p = 0`` its limit ``1/W``."""
    p = sp.sympify(p)
    if p == 0:
        return 1 / W
    return p * a / (W * sp.sinh(p * a)) * sp.exp(2 * p * a * x / W)


def projection_expr(n_modes: int) -> sp.Expr:
    """``f(x)`` for ``n_modes`` modes, as an explicit sum of exact terms."""
    return sp.Add(*(projection_term(p) for p in p_values(n_modes))) / n_modes


def term_integral(sign: int = 1) -> sp.Expr:
    """``int_{-W/2}^{W/2}`` of the term of a symbolic ``p`` of the given sign, simplified.

    Returns ``1``: ``(p a / (W sinh(p a))) (W / (2 p a)) (e^{p a} - e^{-p a}) = 1``.
    """
    q = sp.Symbol("q", positive=True)
    term = projection_term(sign * q)
    return sp.simplify(sp.integrate(term, (x, -W / 2, W / 2)).rewrite(sp.exp))


def projection_integral(n_modes: int) -> sp.Expr:
    """The exact integral of :func:`projection_expr` over ``[-W/2, W/2]`` (it is 1)."""
    total = sum(
        (sp.integrate(projection_term(p), (x, -W / 2, W / 2)) for p in p_values(n_modes)),
        sp.Integer(0),
    )
    return sp.simplify((total / n_modes).rewrite(sp.exp))


def midline_continuum_limit() -> sp.Expr:
    """``lim n_modes f(0) W`` in the continuum, ``(1/a) int_{-oo}^{oo} s/sinh(s) ds``, derived.

    ``n_modes f(0) W = sum_p g(p a)`` is a Riemann sum of step ``a`` for ``(1/a) int g``.
    With ``1/sinh s = 2 sum_k e^{-(2k+1) s}`` (``s > 0``) and ``g`` even::

        int g = 2 int_0^oo s/sinh(s) ds = 4 sum_k int_0^oo s e^{-(2k+1)s} ds
              = 4 sum_k 1/(2k+1)^2 = 4 pi^2/8,

    each step done by sympy. Returns ``pi**2/(2*a)``.
    """
    moment = sp.integrate(_s * sp.exp(-(2 * _k + 1) * _s), (_s, 0, sp.oo), conds="none")
    full_line = 4 * sp.summation(moment, (_k, 0, sp.oo))
    return sp.simplify(full_line / a)


def midline_lattice_limit(parity: str = "odd", terms: int = 3) -> sp.Expr:
    """The exact ``n_modes -> oo`` limit of ``n_modes f(0) W`` by Poisson summation (first terms).

    ``sum_p g(p a) = (1/a) sum_k (+-1)^k ghat(2 pi k / a)`` with
    ``ghat(w) = (pi^2/2) sech^2(pi w/2)`` (the sign for half-integer ``p``)::

        (pi^2/(2a)) [1 + 2 sum_{k=1}^{terms} (+-1)^k sech^2(pi^2 k / a)].

    The transform ``ghat`` is checked numerically in the tests, not derived here.
    """
    sign = {"odd": 1, "even": -1}[parity]
    series = sum(sign**k * sp.sech(sp.pi**2 * k / a) ** 2 for k in range(1, terms + 1))
    return sp.pi**2 / (2 * a) * (1 + 2 * series)


def continuum_midline_expr() -> sp.Expr:
    """``n_modes f(0) W`` for real ``n_modes``: ``F = (2/a) int_0^{n_modes a/2} s/sinh(s) ds``."""
    return 2 / a * sp.Integral(_s / sp.sinh(_s), (_s, 0, n_modes * a / 2))


def local_exponent_expr() -> sp.Expr:
    """``d ln f(0) / d ln N`` with ``N = n_modes^2`` and ``f(0) = F(n_modes) / (n_modes W)``.

    ``ln f(0) = ln F - ln n_modes - ln W`` and ``d/d ln N = (n_modes/2) d/dn_modes``, so
    ``nu = (n_modes F'(n_modes)/F(n_modes) - 1)/2``; sympy differentiates the integral
    (Leibniz).
    """
    F = continuum_midline_expr()
    return (n_modes * sp.diff(F, n_modes) / F - 1) / 2


def local_exponent_limit() -> sp.Expr:
    """``lim_{n_modes -> oo}`` of :func:`local_exponent_expr`: ``-1/2``, derived.

    ``n_modes F'(n_modes) = n_modes g(n_modes a/2) = n_modes^2 a / (2 sinh(n_modes a/2))``
    tends to 0 (sympy's limit) while ``F(n_modes) -> pi^2/(2a) > 0``
    (:func:`midline_continuum_limit`), so the ratio vanishes and ``nu -> -1/2``.
    """
    F = continuum_midline_expr()
    numerator = sp.limit(sp.simplify(n_modes * sp.diff(F, n_modes)), n_modes, sp.oo)
    denominator = midline_continuum_limit()
    return sp.simplify((numerator / denominator - 1) / 2)


# ---------------------------------------------------------------------------
# mpmath reference for the fast evaluator


def _side_direct(u, n: int, q0, av, r: list) -> mpmath.mpf:
    """``sum_j q e^{-q a u} / (1 - e^{-2 q a})``, term by term (``r[j] = 1/(1-e^{-2qa})``)."""
    z = mpmath.exp(-av * u)
    zq = z**q0
    acc = mpmath.mpf(0)
    for j in range(n):
        acc += (q0 + j) * zq * r[j]
        zq *= z
    return acc


def _side_closed(u, n: int, q0, av, dps: int) -> mpmath.mpf:
    """The same sum as ``_side_direct``: closed-form ``sum q e^{-qc}`` plus the correction
    ``sum q e^{-qc} / (e^{2qa} - 1)`` until it is below ``10^-dps`` relative."""
    c = av * u
    if c == 0:
        t_sum = n * q0 + mpmath.mpf(n) * (n - 1) / 2
    else:
        # the closed form cancels ~2 log10(1/c) + log10(n) digits: add them
        extra = int(2 * max(0.0, -math.log10(float(c))) + math.log10(n + 1)) + 20
        with mpmath.extradps(extra):
            z, zn = mpmath.exp(-c), mpmath.exp(-n * c)
            g0 = (1 - zn) / (1 - z)
            g1 = (z - n * zn + (n - 1) * zn * z) / (1 - z) ** 2
            t_sum = mpmath.exp(-q0 * c) * (q0 * g0 + g1)
    corr = mpmath.mpf(0)
    tol = mpmath.mpf(10) ** (-dps - 5) * t_sum
    for j in range(n):
        q = q0 + j
        term = q * mpmath.exp(-q * c) / mpmath.expm1(2 * q * av)
        corr += term
        if q * mpmath.exp(-2 * q * av) < tol:
            break
    return t_sum + corr


def projection_function_mp(
    xs: Iterable[float],
    *,
    n_modes: int,
    W: float = 1.0,
    a: float = 0.6,
    dps: int = 50,
    method: str = "auto",
) -> list[mpmath.mpf]:
    """``f(x)`` in ``dps``-digit arithmetic at the exact binary values of ``x``, ``W``, ``a``.

    Parameters
    ----------
    xs : iterable of float
        Distances from the mid-line, ``|x| <= W/2``.
    n_modes, W, a : as in :func:`theory.projection.projection_function`
    dps : int
        Decimal digits of the result.
    method : {"auto", "direct", "closed"}
        ``"direct"`` sums all ``n_modes`` terms (``O(n_modes)`` per point, the plain
        reference); ``"closed"`` sums ``q e^{-qc}`` in closed form at raised precision
        plus the short correction (``O(1/a)`` per point, for large ``n_modes``); ``"auto"`` takes
        ``"direct"`` for ``n_modes <= 6000``.

    Returns
    -------
    list of mpmath.mpf, one per ``x``
    """
    n = (n_modes - 1) // 2 if n_modes % 2 else n_modes // 2
    q0 = mpmath.mpf(1) if n_modes % 2 else mpmath.mpf(1) / 2
    if method == "auto":
        method = "direct" if n_modes <= 6000 else "closed"
    if method not in ("direct", "closed"):
        raise ValueError(f"method must be 'auto', 'direct' or 'closed', got {method!r}")
    out = []
    with mpmath.workdps(dps + 10):
        Wv, av = mpmath.mpf(W), mpmath.mpf(a)
        if method == "direct":
            r = [1 / -mpmath.expm1(-2 * (q0 + j) * av) for j in range(n)]
        for xv in xs:
            xm = mpmath.mpf(float(xv))
            total = mpmath.mpf(n_modes % 2)
            for u in ((Wv - 2 * xm) / Wv, (Wv + 2 * xm) / Wv):
                if method == "direct":
                    total += 2 * av * _side_direct(u, n, q0, av, r)
                else:
                    total += 2 * av * _side_closed(u, n, q0, av, dps)
            out.append(+(total / (n_modes * Wv)))
    return out


# ---------------------------------------------------------------------------
# the elastic reference for a circular hole (numeric side: theory.hole)
#
# Polar coordinates ``(r, theta)``, displacement ``(u_r, u_theta)``, shear modulus 1
# and ``lambda/mu = (3 - kappa)/(kappa - 1)`` with the Kolosov constant
# ``kappa = 1/gamma`` (:func:`theory.elastic.elastic_gamma`: ``3 - 4 nu`` in plane
# strain, ``(3 - nu)/(1 + nu)`` in plane stress); one symbol covers both.

r = sp.Symbol("r", positive=True)
theta = sp.Symbol("theta", real=True)
kappa = sp.Symbol("kappa", positive=True)
# the angular harmonic, symbolic (the results for symbolic m hold for m >= 2)
m = sp.Symbol("m", integer=True, positive=True)
_exponent = sp.Symbol("s")
_log_r = sp.Symbol("log_r")


def _polar_strains(u_r: sp.Expr, u_theta: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``e_rr, e_tt, e_rt`` of a displacement field in polar coordinates."""
    e_rr = sp.diff(u_r, r)
    e_tt = (u_r + sp.diff(u_theta, theta)) / r
    e_rt = (sp.diff(u_r, theta) / r + sp.diff(u_theta, r) - u_theta / r) / 2
    return e_rr, e_tt, e_rt


def polar_stress_divergence(u_r: sp.Expr, u_theta: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``(div sigma)_r`` and ``(div sigma)_theta`` of a displacement field, per unit ``mu``.

    Strains ``e_rr = d_r u_r``, ``e_tt = (u_r + d_theta u_theta)/r``,
    ``2 e_rt = d_theta u_r / r + d_r u_theta - u_theta/r``; stress
    ``sigma = lambda tr(e) I + 2 e`` with ``lambda = (3 - kappa)/(kappa - 1)``; then
    ``d_r s_rr + d_theta s_rt / r + (s_rr - s_tt)/r`` and
    ``d_r s_rt + d_theta s_tt / r + 2 s_rt / r``. Zero for both is equilibrium, i.e. the
    Navier equations ``mu lap u + (lambda + mu) grad div u = 0``.

    Parameters
    ----------
    u_r, u_theta : sympy.Expr
        The displacement components as functions of :data:`r` and :data:`theta`.

    Returns
    -------
    (sympy.Expr, sympy.Expr)
        Not simplified.
    """
    lam = (3 - kappa) / (kappa - 1)
    e_rr, e_tt, e_rt = _polar_strains(u_r, u_theta)
    s_rr = lam * (e_rr + e_tt) + 2 * e_rr
    s_tt = lam * (e_rr + e_tt) + 2 * e_tt
    s_rt = 2 * e_rt
    f_r = sp.diff(s_rr, r) + sp.diff(s_rt, theta) / r + (s_rr - s_tt) / r
    f_theta = sp.diff(s_rt, r) + sp.diff(s_tt, theta) / r + 2 * s_rt / r
    return f_r, f_theta


def _angular(m_value) -> tuple[sp.Expr, sp.Expr]:
    """``(cos m theta, sin m theta)``; for ``m = 0`` ``(1, 1)`` (constant ``u_r``, ``u_theta``)."""
    if m_value == 0:
        return sp.Integer(1), sp.Integer(1)
    return sp.cos(m_value * theta), sp.sin(m_value * theta)


def _reduce(expr: sp.Expr, factor: sp.Expr) -> sp.Expr:
    """``expr / factor`` with the common power of ``r`` and angular factor cancelled.

    Every term of a stress divergence of ``r^s (cos, sin)`` carries the same power and
    the same ``cos`` or ``sin`` literally, so expanding and combining powers suffices
    (``simplify`` would be several times slower).
    """
    return sp.factor(sp.powsimp(sp.expand(expr / factor), force=True))


def hole_exponent_matrix(m: int | sp.Expr = m) -> sp.Matrix:
    """``M(s)``: equilibrium of ``u_r = a r^s cos m theta``, ``u_theta = b r^s sin m theta``.

    Substituting the field into :func:`polar_stress_divergence` gives
    ``r^(s-2) (cos m theta, sin m theta) * M(s) (a, b)``; solutions need
    ``det M(s) = 0``. The symbol ``s`` is the matrix's only free symbol besides
    :data:`kappa` and ``m``.

    Parameters
    ----------
    m : int or sympy.Expr, optional
        The angular harmonic (default the symbol :data:`m`); for ``m = 0`` the angular
        factors are 1.

    Returns
    -------
    sympy.Matrix, shape (2, 2)
    """
    a_, b_ = sp.symbols("a b")
    c, s_ = _angular(m)
    f_r, f_theta = polar_stress_divergence(a_ * r**_exponent * c, b_ * r**_exponent * s_)
    rows = [_reduce(f, r ** (_exponent - 2) * ang) for f, ang in ((f_r, c), (f_theta, s_))]
    return sp.Matrix([[sp.diff(row, a_), sp.diff(row, b_)] for row in rows]).applyfunc(sp.factor)


def hole_exponents(m: int | sp.Expr = m) -> list[sp.Expr]:
    """The roots ``s`` of ``det M(s)`` (:func:`hole_exponent_matrix`), with multiplicity.

    ``det M = (kappa + 1)(s - m - 1)(s - m + 1)(s + m - 1)(s + m + 1)/(kappa - 1)``: for
    ``m >= 2`` the four powers ``m + 1, m - 1, 1 - m, -(m + 1)`` (Michell); ``m = 1``
    gives ``2, 0, 0, -2``; ``m = 0`` gives ``1, 1, -1, -1``.

    Parameters
    ----------
    m : int or sympy.Expr, optional
        The angular harmonic (default the symbol :data:`m`).

    Returns
    -------
    list of sympy.Expr
        Descending (for symbolic ``m``: as for large ``m``).
    """
    det = sp.factor(hole_exponent_matrix(m).det())
    roots: list[sp.Expr] = []
    for factor, power in sp.factor_list(sp.numer(sp.together(det)))[1]:
        if factor.has(_exponent):
            (root,) = sp.solve(factor, _exponent)
            roots += [root] * power
    return sorted(roots, key=lambda s: -float(sp.sympify(s).subs(m, 1000)))


def _primitive(vector: list[sp.Expr]) -> tuple[sp.Expr, ...]:
    """``vector`` times a scalar: polynomial entries without common factor, first one positive."""
    vector = [sp.factor(sp.together(c)) for c in vector]
    denominator = sp.lcm_list([sp.denom(c) for c in vector])
    vector = [sp.factor(sp.cancel(c * denominator)) for c in vector]
    nonzero = [c for c in vector if c != 0]
    common = sp.gcd_list(nonzero)
    if nonzero[0].could_extract_minus_sign():
        common = -common  # first nonzero entry with a positive sign
    return tuple(sp.factor(sp.cancel(c / common)) for c in vector)


def hole_radial_expr(m: int | sp.Expr = m) -> list[tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """The four independent solutions of harmonic ``m``, as exponent and radial functions.

    For each distinct root ``s`` of :func:`hole_exponents`, the null space of ``M(s)``
    gives ``(a, b) r^s`` (entries cleared to polynomials in ``kappa`` and ``m``). Where
    it is smaller than the root's multiplicity (``m = 1``, ``s = 0``: only the rigid
    translation ``(1, -1)``) the missing solution comes from the ansatz
    ``r^s ((A log r + C), (B log r + D))``, solved by sympy; for ``m = 1`` it is
    Kelvin's point-force field ``(1 - kappa log r, kappa log r)``.

    Parameters
    ----------
    m : int or sympy.Expr, optional
        The angular harmonic (default the symbol :data:`m`, valid for ``m >= 2``).

    Returns
    -------
    list of (s, f_r, f_theta)
        ``u_r = f_r(r) cos m theta``, ``u_theta = f_theta(r) sin m theta`` (``m = 0``:
        constants instead of ``cos``, ``sin``), ordered by descending ``s``; for ``m >= 2``
        ``s = m + 1, m - 1, 1 - m, -(m + 1)``, the last two decaying.
    """
    return list(_hole_radial(m))


@functools.cache
def _hole_radial(m: int | sp.Expr) -> tuple[tuple[sp.Expr, sp.Expr, sp.Expr], ...]:
    """:func:`hole_radial_expr`, derived once per ``m`` (a few seconds of sympy each)."""
    M = hole_exponent_matrix(m)
    roots = hole_exponents(m)
    out: list[tuple[sp.Expr, sp.Expr, sp.Expr]] = []
    for root in dict.fromkeys(roots):  # distinct, in order
        multiplicity = roots.count(root)
        found = [_primitive(list(v)) for v in M.subs(_exponent, root).nullspace()]
        out += [(root, *(c * r**root for c in v)) for v in found]
        if len(found) < multiplicity:
            coef = sp.symbols("A B C D")
            A, B, C, D = coef
            c, s_ = _angular(m)
            f_r, f_theta = polar_stress_divergence(
                r**root * (A * sp.log(r) + C) * c, r**root * (B * sp.log(r) + D) * s_
            )
            equations = []
            for f, ang in ((f_r, c), (f_theta, s_)):
                reduced = _reduce(f, r ** (root - 2) * ang).subs(sp.log(r), _log_r)
                equations += sp.Poly(sp.numer(reduced), _log_r).coeffs()
            (general,) = sp.linsolve(equations, coef)
            free = set().union(*(sp.sympify(g).free_symbols for g in general)) & set(coef)
            for symbol in sorted(free, key=str):
                vec = [sp.diff(g, symbol) for g in general]
                if vec[0] == 0 and vec[1] == 0:
                    continue  # the power solution already found
                a_, b_, c_, d_ = vec
                out.append(
                    (root, r**root * (a_ * sp.log(r) + c_), r**root * (b_ * sp.log(r) + d_))
                )
                break
    return tuple(out)


def hole_solutions_expr(m: int | sp.Expr = m) -> list[tuple[sp.Expr, sp.Expr]]:
    """The four independent equilibrium fields ``(u_r, u_theta)`` of angular harmonic ``m``.

    :func:`hole_radial_expr` times ``(cos m theta, sin m theta)`` (``m = 0``: times 1).
    Each makes :func:`polar_stress_divergence` vanish.

    Parameters
    ----------
    m : int or sympy.Expr, optional
        The angular harmonic (default the symbol :data:`m`, valid for ``m >= 2``).

    Returns
    -------
    list of (sympy.Expr, sympy.Expr)
        Ordered as :func:`hole_radial_expr`.
    """
    c, s_ = _angular(m)
    return [(f_r * c, f_theta * s_) for _, f_r, f_theta in hole_radial_expr(m)]


def polar_shear_strain(u_r: sp.Expr, u_theta: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """The two shear strains ``e_rr - e_tt`` and ``2 e_rt`` of a displacement field.

    The strains of :func:`polar_stress_divergence`; a medium without bulk modulus
    stores energy in these alone (:mod:`theory.conformal`).

    Parameters
    ----------
    u_r, u_theta : sympy.Expr
        The displacement components as functions of :data:`r` and :data:`theta`.

    Returns
    -------
    (sympy.Expr, sympy.Expr)
        Not simplified.
    """
    e_rr, e_tt, e_rt = _polar_strains(u_r, u_theta)
    return e_rr - e_tt, 2 * e_rt


def conformal_hole_expr(m: int | sp.Expr = m) -> tuple[sp.Expr, sp.Expr]:
    """``(u_r, u_theta)`` of the conformal free mode ``u_x + i u_y = z^-m``.

    ``u_r + i u_theta = e^{-i theta} z^-m = r^-m e^{-i (m + 1) theta}``: harmonic
    ``m + 1`` on a circle, falling as ``r^-m``; :func:`polar_shear_strain` of it
    vanishes identically (:mod:`theory.conformal`).

    Parameters
    ----------
    m : int or sympy.Expr, optional
        The power (default the symbol :data:`m`).

    Returns
    -------
    (sympy.Expr, sympy.Expr)
    """
    z = (r * sp.exp(sp.I * theta)) ** -m
    polar = sp.expand_complex(sp.exp(-sp.I * theta) * z)
    return sp.simplify(sp.re(polar)), sp.simplify(sp.im(polar))


def hole_field_mp(
    m: int,
    rs: Iterable[float],
    *,
    R: float,
    R_out: float | None = None,
    nu: float,
    plane: str = "strain",
    dps: int = 40,
) -> list[mpmath.matrix]:
    """``G_m(r)`` of :func:`theory.hole.hole_field` in ``dps``-digit arithmetic.

    The plain solutions of :func:`hole_radial_expr` (no scaling: the working precision
    is raised by the ``2 (m + 1) log10(R_out/R)`` digits their range costs), combined
    so that the rim displacement is the unit matrix and, for finite ``R_out``, the
    displacement on ``r = R_out`` vanishes; for ``R_out = None`` only the decaying
    solutions (``s < 0``) are kept.

    Parameters
    ----------
    m : int
        The angular harmonic, ``m >= 0`` (``m = 1`` needs ``R_out``).
    rs : iterable of float
        Radii, taken at their exact binary values.
    R, R_out : float
        Hole radius and clamped outer radius (``None``: infinite plane).
    nu : float
        Poisson ratio.
    plane : {"strain", "stress"}, optional
        Fixes ``kappa`` (``3 - 4 nu`` or ``(3 - nu)/(1 + nu)``). Default "strain".
    dps : int, optional
        Decimal digits of the result.

    Returns
    -------
    list of mpmath.matrix, shape (2, 2) each, one per radius
    """
    solutions = hole_radial_expr(int(m))
    if R_out is None:
        if m == 1:
            raise ValueError("m = 1 needs a finite R_out (its far field grows like log r)")
        solutions = [sol for sol in solutions if sol[0] < 0]
    fields = [sp.lambdify((r, kappa), (f_r, f_t), modules="mpmath") for _, f_r, f_t in solutions]
    # evaluated at r/R (a rescaling of each solution; for Kelvin's field plus a
    # translation), the plain powers on the two circles span (R_out/R)^(2(m+1)): the
    # solve cancels that many digits
    spread = 0 if R_out is None else 2 * (int(m) + 1) * math.log10(R_out / R)
    with mpmath.workdps(dps + 10 + math.ceil(spread)):
        nu_mp = mpmath.mpf(nu)
        if plane == "strain":
            kappa_mp = 3 - 4 * nu_mp
        elif plane == "stress":
            kappa_mp = (3 - nu_mp) / (1 + nu_mp)
        else:
            raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")

        def basis(radius):
            x = radius / mpmath.mpf(R)
            return mpmath.matrix([list(f(x, kappa_mp)) for f in fields]).T

        rim = [mpmath.mpf(R)] + ([] if R_out is None else [mpmath.mpf(R_out)])
        rows = [list(row) for radius in rim for row in basis(radius).tolist()]
        system = mpmath.matrix(rows)
        coefficients = mpmath.matrix(len(fields), 2)
        for j in range(2):
            rhs = mpmath.matrix([int(i == j) for i in range(len(rows))])
            column = mpmath.lu_solve(system, rhs)
            for i in range(len(fields)):
                coefficients[i, j] = column[i]
        return [basis(mpmath.mpf(float(rv))) * coefficients for rv in rs]


__all__ += [
    "conformal_hole_expr",
    "hole_exponent_matrix",
    "hole_exponents",
    "hole_field_mp",
    "hole_radial_expr",
    "hole_solutions_expr",
    "kappa",
    "m",
    "polar_shear_strain",
    "polar_stress_divergence",
    "r",
    "theta",
]
