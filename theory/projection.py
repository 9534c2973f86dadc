"""The theory's projection function f(x), fast and accurate (PHYSICS.md section 5).

For ``m`` modes in a square system of width ``W``, with ``x`` measured from the
mid-line and mode ``p`` decaying over ``W / (p a)``::

    f(x) = (1/m) sum_{p = -(m-1)/2}^{(m-1)/2} [p a / (W sinh(p a))] exp(2 p a x / W),

the ``p = 0`` term read as its limit ``1/W``; ``p`` runs over half-integers when
``m`` is even. The exact expression lives in :mod:`theory.symbolic`; this module
evaluates it on arrays.

Algorithm
---------
With ``t = 2x/W`` the terms ``p`` and ``-p`` (``q = |p| > 0``) are
``2 q a e^{-q a u} / (1 - e^{-2 q a})`` with ``u = 1 - t`` and ``u = 1 + t``
(``u`` in [0, 2]), which never overflow. Write
``1 / (1 - e^{-2qa}) = 1 + r(q)``, ``r(q) = 1 / (e^{2qa} - 1)``, so that::

    m W f = [m odd] + 2a sum_{u = 1 -+ t} [ T(a u) + C(u) ],
    T(c)  = sum_{q = q0}^{Q} q e^{-q c}          (closed form, all m terms)
    C(u)  = sum_{q} q r(q) e^{-q a u}            (a smooth correction)

* ``T`` is an arithmetic-geometric series, summed in closed form:
  ``T = e^{-q0 c} G0 (q0 + mean)`` with ``G0 = (1 - e^{-nc}) / (1 - e^{-c})``
  (a ratio of two ``expm1``) and ``mean = 1/(e^c - 1) - n/(e^{nc} - 1)``, the mean
  of ``j`` under the truncated geometric weights. That difference cancels when
  ``n c`` is small; there it is rewritten as ``(n-1)/2 + phi(c) - n phi(nc)``
  with ``phi(y) = 1/(e^y - 1) - 1/y + 1/2``, an odd Bernoulli series summed
  directly (no cancellation for ``y <= 1``). Every factor is positive and is
  formed with a relative error of an ulp or two, so ``T`` is accurate to a few
  ulps; its relative condition number in ``c`` is ``c |T'|/T = <q c>``, of order
  one, so the relative rounding of ``u`` costs a few ulps more and no more.
* ``u = (W -+ 2x)/W`` is formed from ``W - 2x`` (exact near the edges by
  Sterbenz's lemma), never as ``1 - 2x/W``: near ``x = W/2`` every one of the
  ``Q`` terms matters and an absolute error ``d`` in ``u`` would cost a relative
  ``Q a d`` (3e4 ulps at m = 1e5).
* ``C`` keeps only ``q < 21/a`` (``r(q) < 2^-60`` beyond, a relative truncation
  of ``T``'s own terms below 1e-18). It depends on ``u`` through at most ~20/a
  decay rates weighted by ``r(q) ~ e^{-2qa}``; its Chebyshev coefficients on
  ``u = 1 + y`` decay at least like ``e^{-2k}``, and the two sides together need
  only its even part, a series in ``T_j(2 t^2 - 1)`` of at most ~12 terms,
  cut at the first coefficient below ``2^-55`` of ``m W f(0) / (2a)`` (``m W f``
  is smallest at the mid-line), a quarter of an ulp of ``f``. The
  coefficients are computed once per (m, a) from a direct sum at Chebyshev
  nodes and cached.

The cost per point is therefore independent of ``m`` (and bounded in ``a``):
about 20 array passes for ``T`` and one Clenshaw recurrence for ``C``. The
reference this is checked against is :func:`theory.symbolic.projection_function_mp`
(mpmath, 50 digits, at the exact binary values of ``x``, ``W`` and ``a``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np
from scipy.fft import dct

__all__ = [
    "A_PAPER",
    "M_PAPER",
    "midline_local_exponent",
    "midline_secant_exponent",
    "projection_function",
    "projection_midline",
    "projection_midline_limit",
]

A_PAPER = 0.6
"""The paper's empirical decay constant: mode p decays over W / (0.6 p)."""
M_PAPER = (9, 17, 33, 91)
"""The mode counts of the paper's figure 8 (left)."""

# r(q) = 1/(e^{2qa} - 1) < 2^-60 once 2 q a > 60 ln 2 = 41.6
_R_CUTOFF = 21.0
# Chebyshev nodes for C(u); its even part needs ~12 terms at most (see module doc)
_N_NODES = 128
# points per chunk: the ~40 temporaries of a chunk stay in the L2 cache
_CHUNK = 1 << 15
# phi(y) = sum_k B_2k y^(2k-1) / (2k)!; for y <= 1 the 13th term is below 1e-20
# (exact rationals: scipy.special.bernoulli is off by 1e-12 relative already at B_4)


def _bernoulli(n_max: int) -> list[Fraction]:
    """``B_0 .. B_n_max`` exactly, from ``sum_{j<=n} C(n+1, j) B_j = 0``."""
    b = [Fraction(1)]
    for n in range(1, n_max + 1):
        b.append(-sum(math.comb(n + 1, j) * b[j] for j in range(n)) / (n + 1))
    return b


_PHI_COEF = np.array([float(_bernoulli(26)[2 * k] / math.factorial(2 * k)) for k in range(1, 14)])


@dataclass(frozen=True)
class _Evaluator:
    """Everything about (m, a) that does not depend on x."""

    m: int
    a: float
    n: int  # number of q = |p| > 0
    q0: float  # smallest q: 1 (m odd) or 1/2 (m even)
    p0: float  # the p = 0 term of m W f: 1 if m is odd, else 0
    even_coef: np.ndarray  # C(1 - t) + C(1 + t) = sum_j even_coef[j] T_j(2 t^2 - 1)


@lru_cache(maxsize=256)
def _evaluator(m: int, a: float) -> _Evaluator:
    n = (m - 1) // 2 if m % 2 else m // 2
    q0 = 1.0 if m % 2 else 0.5
    p0 = 1.0 if m % 2 else 0.0
    if n == 0:
        return _Evaluator(m, a, 0, q0, p0, np.zeros(1))
    k = min(n, math.ceil(_R_CUTOFF / a) + 2)
    q = q0 + np.arange(k)
    b = q / np.expm1(2.0 * a * q)  # q r(q), shape (k,)
    y = np.cos(np.pi * (np.arange(_N_NODES) + 0.5) / _N_NODES)
    vals = np.exp(-a * np.outer(1.0 + y, q)) @ b  # C at the nodes, shape (N,)
    coef = dct(vals, type=2) / _N_NODES
    coef[0] /= 2.0
    # C(-y) = sum (-1)^k c_k T_k(y): the two sides keep 2 c_{2j}, T_{2j}(t) = T_j(2t^2 - 1)
    even = 2.0 * coef[0::2]
    mid = p0 + 2.0 * a * 2.0 * (_t_sum(np.array([a]), n, q0)[0] + _c_mid(a, q, b))
    # the coefficients fall geometrically to the rounding noise of the node sums
    # (~1e-17 of the largest); cut at the first one below 2^-55 of the scale of
    # m W f / (2a), whose smallest value is at the mid-line: what is dropped is
    # then below a quarter of an ulp of f anywhere
    small = np.flatnonzero(np.abs(even) < 2.0**-55 * max(mid / (2.0 * a), abs(even[0])))
    even = even[: max(int(small[0]), 1)] if small.size else even
    return _Evaluator(m, a, n, q0, p0, even)


def _c_mid(a: float, q: np.ndarray, b: np.ndarray) -> float:
    """C(u = 1), the correction at the mid-line (used to set the truncation)."""
    return float(np.exp(-a * q) @ b)


def _phi(y: np.ndarray) -> np.ndarray:
    """``1/(e^y - 1) - 1/y + 1/2`` for ``0 <= y <= 1`` by its Bernoulli series."""
    s = y * y
    acc = np.full_like(y, _PHI_COEF[-1])
    for c in _PHI_COEF[-2::-1]:
        acc *= s
        acc += c
    return acc * y


def _t_sum(c: np.ndarray, n: int, q0: float) -> np.ndarray:
    """``T(c) = sum_{j=0}^{n-1} (q0 + j) e^{-(q0 + j) c}`` for ``c >= 0``, shape of ``c``."""
    y = n * c
    with np.errstate(invalid="ignore", divide="ignore"):
        em_n = -np.expm1(-y)  # 1 - e^{-nc}
        em_1 = -np.expm1(-c)  # 1 - e^{-c}
        e_n = np.where(y > 0, em_n / y, 1.0)  # (1 - e^{-y})/y, -> 1 at y = 0
        e_1 = np.where(c > 0, em_1 / c, 1.0)
    g0 = n * (e_n / e_1)  # sum_j e^{-jc}
    small = y <= 1.0
    mean = np.empty_like(c)
    cs, ys = c[small], y[small]
    mean[small] = 0.5 * (n - 1) + (_phi(cs) - n * _phi(ys))
    big = ~small
    cb, yb = c[big], y[big]
    mean[big] = 1.0 / np.expm1(cb) - n * np.exp(-yb) / em_n[big]
    return np.exp(-q0 * c) * g0 * (q0 + mean)


def _clenshaw(coef: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``sum_j coef[j] T_j(w)``."""
    if len(coef) == 1:
        return np.full_like(w, coef[0])
    b1 = np.zeros_like(w)
    b2 = np.zeros_like(w)
    w2 = 2.0 * w
    tmp = np.empty_like(w)
    for c in coef[:0:-1]:
        np.multiply(w2, b1, out=tmp)
        tmp -= b2
        tmp += c
        b1, b2, tmp = tmp, b1, b2
    return coef[0] + w * b1 - b2


def _mwf(ev: _Evaluator, x: np.ndarray, W: float) -> np.ndarray:
    """``m W f(x)`` for a 1-d chunk of ``x``."""
    out = np.full_like(x, ev.p0)
    if ev.n == 0:
        return out
    up = (W - 2.0 * x) / W  # 1 - t, relative accuracy (see module doc)
    um = (W + 2.0 * x) / W  # 1 + t
    np.clip(up, 0.0, 2.0, out=up)
    np.clip(um, 0.0, 2.0, out=um)
    t = 2.0 * x / W
    s = _t_sum(ev.a * up, ev.n, ev.q0)
    s += _t_sum(ev.a * um, ev.n, ev.q0)
    s += _clenshaw(ev.even_coef, 2.0 * t * t - 1.0)
    out += 2.0 * ev.a * s
    return out


def _check(m: int, a: float, W: float) -> tuple[int, float, float]:
    if int(m) != m or m < 1:
        raise ValueError(f"m must be a positive integer, got {m!r}")
    if not (0.0 < a <= 10.0):
        raise ValueError(f"a must lie in (0, 10], got {a!r}")
    if not (W > 0.0 and math.isfinite(W)):
        raise ValueError(f"W must be positive and finite, got {W!r}")
    return int(m), float(a), float(W)


def projection_function(
    x: np.ndarray | float, *, m: int, W: float = 1.0, a: float = A_PAPER
) -> np.ndarray:
    """The theory's projection function ``f(x)`` (1/length).

    Parameters
    ----------
    x : array_like, any shape
        Distance from the mid-line, ``|x| <= W/2`` (a relative excess of 1e-12 is
        clipped to the face; more raises).
    m : int
        Number of free modes (1 <= m; accurate for all m up to 1e5 and beyond).
    W : float, optional
        Width of the square system. Default 1.
    a : float, optional
        Decay constant, ``0 < a <= 10``: mode ``p`` decays over ``W / (p a)``. Default
        :data:`A_PAPER`.

    Returns
    -------
    ndarray, shape of ``x``
        ``f(x)``, positive, integrating to 1 over ``[-W/2, W/2]``; a relative error
        of a few ulps against an exact evaluation at the given binary ``x``
        (algorithm and error analysis in the module docstring). NaN in, NaN out.

    Raises
    ------
    ValueError
        For ``m``, ``a`` or ``W`` out of range, or ``|x| > W/2``.
    """
    m, a, W = _check(m, a, W)
    x = np.asarray(x, dtype=float)
    if np.any(np.abs(x) > 0.5 * W * (1.0 + 1e-12)):
        raise ValueError(f"|x| must be <= W/2 = {0.5 * W:g}; max |x| = {np.nanmax(abs(x)):g}")
    ev = _evaluator(m, a)
    flat = x.ravel()
    out = np.empty_like(flat)
    for i in range(0, flat.size, _CHUNK):
        out[i : i + _CHUNK] = _mwf(ev, flat[i : i + _CHUNK], W)
    return (out / (m * W)).reshape(x.shape)


def projection_midline(*, m: int, a: float = A_PAPER) -> float:
    """``f(0) W``: the mid-line value of the projection function (dimensionless).

    0.6906 at m = 10, a = 0.6 (PHYSICS.md section 5). For large m, ``m f(0) W`` falls
    short of :func:`projection_midline_limit` by the missing terms,
    ``~ 2 (m+1) a e^{-(m+1) a/2} / (1 - e^{-a})`` (2.5e-10 at m = 91).

    Parameters
    ----------
    m : int
        Number of free modes, ``m >= 1``.
    a : float, optional
        Decay constant, ``0 < a <= 10``: mode ``p`` decays over ``W / (p a)``. Default
        :data:`A_PAPER`.

    Returns
    -------
    float
        ``f(0) W``, to a few ulps (:func:`projection_function` at ``x = 0``).

    Raises
    ------
    ValueError
        For ``m`` or ``a`` out of range.
    """
    m, a, _ = _check(m, a, 1.0)
    return float(_mwf(_evaluator(m, a), np.zeros(1), 1.0)[0]) / m


def projection_midline_limit(*, a: float = A_PAPER, parity: str = "odd") -> float:
    """``lim_{m -> oo} m f(0) W``, the lattice sum ``sum_p p a / sinh(p a)``.

    Over all integers ``p`` (``parity="odd"``, odd m) or all half-integers
    (``"even"``). By Poisson summation, with the Fourier transform
    ``int s/sinh(s) e^{-i w s} ds = (pi^2/2) sech^2(pi w / 2)``::

        lim m f(0) W = (pi^2 / (2a)) [1 + 2 sum_{k>=1} (+-1)^k sech^2(pi^2 k / a)],

    the sign ``(-1)^k`` for half-integers. The continuum value ``pi^2/(2a)``
    (derived in :func:`theory.symbolic.midline_continuum_limit`) is exact up to
    ``2 sech^2(pi^2/a)``: 4e-14 relative at a = 0.6, but 0.8 at a = 10.

    Parameters
    ----------
    a : float, optional
        Decay constant, ``0 < a <= 10``: mode ``p`` decays over ``W / (p a)``. Default
        :data:`A_PAPER`.
    parity : {"odd", "even"}, optional
        Parity of ``m``: ``p`` over the integers (odd) or half-integers (even).
        Default "odd".

    Returns
    -------
    float
        ``lim m f(0) W`` (dimensionless).

    Raises
    ------
    ValueError
        For ``a`` out of range or an unknown ``parity``.
    """
    _check(1, a, 1.0)
    if parity not in ("odd", "even"):
        raise ValueError(f"parity must be 'odd' or 'even', got {parity!r}")
    sign = 1.0 if parity == "odd" else -1.0
    k = np.arange(1, 64)
    # sech^2(z) = 4 e^{-2z} / (1 + e^{-2z})^2, no overflow
    e = np.exp(-2.0 * np.pi**2 * k / a)
    corr = np.sum(sign**k * 4.0 * e / (1.0 + e) ** 2)
    return float(np.pi**2 / (2.0 * a) * (1.0 + 2.0 * corr))


def _g_integral(y: float) -> float:
    """``int_0^y s / sinh(s) ds`` (to ~1e-14 relative)."""
    from scipy.integrate import quad

    # beyond s = 60 the integrand adds < 1e-24 relative; s / sinh(s) is written
    # 2 s e^{-s} / (1 - e^{-2s}) so that it never overflows
    val, _ = quad(
        lambda s: 2.0 * s * math.exp(-s) / -math.expm1(-2.0 * s),
        0.0,
        min(y, 60.0),
        epsabs=0.0,
        epsrel=1e-13,
        limit=200,
    )
    return val


def midline_local_exponent(m: float, *, a: float = A_PAPER) -> float:
    """``d ln f(0) / d ln N`` with ``N = m^2``, for real ``m`` (the continuum extension).

    ``(m g(m a/2) / F(m) - 1) / 2`` with ``g(s) = s/sinh(s)`` and
    ``F(m) = (2/a) int_0^{m a/2} g`` (derived in
    :func:`theory.symbolic.local_exponent_expr`): about 0 for ``m a << 1``, -0.25 at
    m = 9, -0.40 at m = 15 (N = 225), -0.498 at m = 33, and -> -1/2. ``F(m)`` is the
    midpoint-rule reading of the sum over ``p``; it matches ``m f(0) W`` to 0.2 % at
    m = 9 and 5e-13 at m = 91, and this exponent matches the centred difference of
    the exact sums over ``m +- 1`` to about 1e-4.

    Parameters
    ----------
    m : float
        Number of free modes, ``m > 0``, read as a continuous variable.
    a : float, optional
        Decay constant, ``0 < a <= 10``: mode ``p`` decays over ``W / (p a)``. Default
        :data:`A_PAPER`.

    Returns
    -------
    float
        The local exponent, between -1/2 and 0, falling with ``m``.

    Raises
    ------
    ValueError
        For ``m <= 0`` or ``a`` out of range.
    """
    if not (m > 0):
        raise ValueError(f"m must be positive, got {m!r}")
    _check(1, a, 1.0)
    y = 0.5 * m * a
    # m g(y) with g(y) = 2 y e^{-y} / (1 - e^{-2y}), then / F(m)
    mg = m * (2.0 * y * math.exp(-y) / -math.expm1(-2.0 * y))
    return 0.5 * (mg / (2.0 / a * _g_integral(y)) - 1.0)


def midline_secant_exponent(m_lo: int, m_hi: int, *, a: float = A_PAPER) -> float:
    """The mean exponent ``ln(f0(m_hi)/f0(m_lo)) / ln(N_hi/N_lo)`` of the exact sums.

    At a = 0.6: -0.414 over N = 81 .. 1089 (m = 9 .. 33) and -0.452 over the paper's
    N = 81 .. 8281 (m = 9 .. 91).

    Parameters
    ----------
    m_lo, m_hi : int
        The two numbers of free modes, ``0 < m_lo < m_hi`` (``N = m^2``).
    a : float, optional
        Decay constant, ``0 < a <= 10``: mode ``p`` decays over ``W / (p a)``. Default
        :data:`A_PAPER`.

    Returns
    -------
    float
        The secant exponent of ``f(0)`` against ``N`` between ``m_lo`` and ``m_hi``.

    Raises
    ------
    ValueError
        For ``m_lo``, ``m_hi`` or ``a`` out of range.
    """
    if not (0 < m_lo < m_hi):
        raise ValueError(f"need 0 < m_lo < m_hi, got {m_lo!r}, {m_hi!r}")
    f_lo, f_hi = projection_midline(m=m_lo, a=a), projection_midline(m=m_hi, a=a)
    return math.log(f_hi / f_lo) / (2.0 * math.log(m_hi / m_lo))
