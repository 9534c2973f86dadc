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
