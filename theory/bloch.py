"""Exact Bloch analysis of the free modes of a deformed kagome strip.

The free modes are, as for the packings, the zero-energy modes of the cut system
besides the two uniform translations; the lattice literature (Kane & Lubensky,
Nature Physics 10, 39, 2014) calls them the edge (or boundary) zero modes of the
cut lattice. Independent of the transfer code: everything follows from the unit
cell of :mod:`packings.networks.lattices` (``docs/lattices.md`` has the derivation).

Bloch compatibility matrix
--------------------------
A displacement ``u(c, r) = u_0 e^{i q c} lambda^r`` of the cells ``(c, r)``
(``c`` along the periodic edge, ``r`` the row, stacked along x) stretches bond
``b = (i, j, n_edge, n_row)`` of every cell by ``(C(q, lambda) u_0)_b e^{iqc}
lambda^r`` with::

    C(q, lambda)_b = u_b^T [site j] e^{i q n_edge} lambda^{n_row} - u_b^T [site i]

(``u_b`` the unit bond vector, columns ``2 s + d``). The kagome rows have
``n_row`` in {-1, 0, 1}, so ``C = C_{-1}/lambda + C_0 + C_1 lambda`` and the zero
modes of the bulk are the roots of ``det C(q, lambda) = 0``: the eigenvalues of
the quadratic pencil ``P(lambda) = C_{-1} + lambda C_0 + lambda^2 C_1``, found by
the companion linearisation (:func:`bloch_eigenvalues`). ``C_{+-1}`` have rank 1
(one bond per cell reaches each neighbouring row), so 5 of the 12 eigenvalues
are zero and 5 infinite; ``lambda det C`` is a quadratic and two roots remain.

Free modes
----------
A strip cut between rows only *loses* bonds, so every bulk solution restricted
to rows ``0 .. R-1`` is an exact zero mode of the strip (no boundary
correction). Per ``q`` the strip has ``6R`` degrees of freedom and ``6R - 2``
bonds, so at least two zero modes: the two Bloch solutions. ``|lambda| < 1``
decays from the left edge (row 0) into the strip: ``kappa = -ln|lambda| / h > 0``
with ``h`` the row spacing. At ``q = 0`` the two roots are ``lambda = 1``, the
uniform translations; every other root is a free mode, localised at one edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from packings.networks.lattices import KagomeCell
from packings.regression import P_FIT

__all__ = [
    "BlochRoots",
    "ChiPrediction",
    "FreeModeRates",
    "bloch_coefficients",
    "bloch_eigenvalues",
    "bloch_matrix",
    "bloch_rate_counting",
    "bloch_rate_density",
    "bloch_roots",
    "continuum_limit",
    "free_mode_counts",
    "free_mode_rates",
    "pessimistic_chi_prediction",
]

_EPS = np.finfo(float).eps
# An eigenvalue (alpha, beta) of the pencil, scaled to |alpha|^2 + |beta|^2 = 1,
# is zero (infinite) when |alpha| (|beta|) is below this many eps times the
# pencil's norm: QZ is backward stable, the structural zeros come out at
# <= 1e-16 (observed) and genuine roots of the kagome family at >= 0.1.
_DISCARD_EPS = 1000.0
# A root is on the unit circle (a bulk mode, not a free mode) when
# |ln |lambda|| is below this. The only such roots of a gapped lattice are the
# q = 0 translations, a semisimple double root computed to ~1e-15.
BULK_TOL = 1e-9


def _unit_bonds(cell: KagomeCell) -> np.ndarray:
    v = cell.bond_vectors()
    return v / np.linalg.norm(v, axis=1)[:, None]


def bloch_coefficients(cell: KagomeCell, q: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coefficients of ``C(q, lambda) = C_m1 / lambda + C_0 + C_1 lambda``.

    Parameters
    ----------
    cell : KagomeCell
        The unit cell (bonds reach at most one row away).
    q : float
        Wavenumber along the edge (phase per cell along ``cell.edge``).

    Returns
    -------
    C_m1, C_0, C_1 : ndarray, complex, shape (6, 6)
        Rows are the cell's bonds, columns ``2 s + d`` (site s, component d).
    """
    nb = len(cell.bonds)
    n = 2 * len(cell.basis)
    if np.any(np.abs(cell.bonds[:, 3]) > 1):
        raise ValueError("bonds must reach at most one row away")
    u = _unit_bonds(cell)
    C = np.zeros((3, nb, n), dtype=complex)  # index n_row + 1
    for b, (i, j, ne, nr) in enumerate(cell.bonds):
        C[nr + 1, b, 2 * j : 2 * j + 2] += u[b] * np.exp(1j * q * ne)
        C[1, b, 2 * i : 2 * i + 2] -= u[b]
    return C[0], C[1], C[2]


def bloch_matrix(cell: KagomeCell, q: float, lam: complex) -> np.ndarray:
    """The Bloch compatibility matrix ``C(q, lambda)``.

    Row b is ``u_b^T`` on site j's columns times ``e^{i q n_edge} lambda^{n_row}``
    minus ``u_b^T`` on site i's columns: the bond stretches of the displacement
    ``u(c, r) = u_0 e^{iqc} lambda^r`` are ``C u_0 e^{iqc} lambda^r``.

    Parameters
    ----------
    cell : KagomeCell
        The unit cell.
    q : float
        Wavenumber along the edge (per cell).
    lam : complex
        Row-to-row multiplier, non-zero.

    Returns
    -------
    ndarray, complex, shape (6, 6)
    """
    lam = complex(lam)
    if lam == 0:
        raise ValueError("lambda must be non-zero")
    C_m1, C_0, C_1 = bloch_coefficients(cell, q)
    return C_m1 / lam + C_0 + C_1 * lam


@dataclass(frozen=True)
class BlochRoots:
    """Eigenvalues of the quadratic pencil ``C_m1 + lambda C_0 + lambda^2 C_1``.

    Attributes
    ----------
    q : float
    roots : ndarray, complex, shape (k,)
        The finite non-zero roots, by ascending ``|lambda|`` (``k = 2`` for the
        kagome family).
    n_zero, n_infinite : int
        Eigenvalues discarded as zero and infinite (5 and 5 for the kagome family:
        ``6 - rank C_m1`` and ``6 - rank C_1``).
    separation : float
        Smallest ``min(|alpha|, |beta|)`` kept over the largest discarded
        (homogeneous eigenvalues scaled to unit norm): how clearly the discarded
        eigenvalues were told apart (``inf`` if they are exact zeros).
    residual : ndarray, shape (k,)
        ``sigma_min / sigma_max`` of ``C(q, lambda)`` at each root (~eps at a root).
    """

    q: float
    roots: np.ndarray
    n_zero: int
    n_infinite: int
    separation: float
    residual: np.ndarray


def bloch_eigenvalues(cell: KagomeCell, q: float) -> BlochRoots:
    """Roots of ``det C(q, lambda) = 0`` by the companion linearisation.

    ``P(lambda) x = 0`` with ``P = C_m1 + lambda C_0 + lambda^2 C_1`` is the
    generalized eigenproblem ``A v = lambda B v`` for ``v = (x, lambda x)``::

        A = [[0, I], [-C_m1, -C_0]],   B = [[I, 0], [0, C_1]],

    solved by QZ (``scipy.linalg.eig``) in homogeneous form ``beta A v = alpha B v``.
    Eigenvalues with ``|alpha|`` (``|beta|``) below ``1000 eps max(||A||, ||B||)``
    (unit-normalised pairs) are zero (infinite) and discarded; they come from the
    rank deficiency of ``C_m1`` (``C_1``).

    Parameters
    ----------
    cell : KagomeCell
        The unit cell.
    q : float
        Wavenumber along the edge (per cell).

    Returns
    -------
    BlochRoots
    """
    C_m1, C_0, C_1 = bloch_coefficients(cell, q)
    n = C_0.shape[1]
    if C_0.shape[0] != n:
        raise ValueError(f"the Bloch matrix must be square, got {C_0.shape}")
    eye, zero = np.eye(n), np.zeros((n, n))
    A = np.block([[zero, eye], [-C_m1, -C_0]])
    B = np.block([[eye, zero], [zero, C_1]])
    alpha, beta = la.eig(A, B, right=False, homogeneous_eigvals=True)
    norm = np.hypot(np.abs(alpha), np.abs(beta))
    a, b = np.abs(alpha) / norm, np.abs(beta) / norm
    tol = _DISCARD_EPS * _EPS * max(np.linalg.norm(A, 2), np.linalg.norm(B, 2))
    is_zero, is_inf = a <= tol, b <= tol
    keep = ~(is_zero | is_inf)
    kept = np.minimum(a, b)[keep]
    dropped = np.minimum(a, b)[~keep]
    largest_dropped = dropped.max() if dropped.size else 0.0
    if kept.size == 0:
        separation = np.nan
    elif largest_dropped == 0:
        separation = np.inf
    else:
        separation = float(kept.min() / largest_dropped)
    roots = alpha[keep] / beta[keep]
    roots = roots[np.argsort(np.abs(roots), kind="stable")]
    residual = np.empty(len(roots))
    for k, lam in enumerate(roots):
        s = np.linalg.svd(C_m1 / lam + C_0 + C_1 * lam, compute_uv=False)
        residual[k] = s[-1] / s[0]
    return BlochRoots(
        q=float(q),
        roots=roots,
        n_zero=int(is_zero.sum()),
        n_infinite=int(is_inf.sum()),
        separation=separation,
        residual=residual,
    )


def bloch_roots(cell: KagomeCell, q: float) -> np.ndarray:
    """The finite non-zero roots ``lambda`` of ``det C(q, lambda) = 0``.

    Parameters
    ----------
    cell : KagomeCell
        The unit cell.
    q : float
        Wavenumber along the edge (per cell).

    Returns
    -------
    ndarray, complex, shape (k,)
        By ascending ``|lambda|`` (``k = 2`` for the kagome family); see
        :func:`bloch_eigenvalues` for what was discarded.
    """
    return bloch_eigenvalues(cell, q).roots


@dataclass(frozen=True)
class FreeModeRates:
    """Bloch roots and decay rates of the zero modes of a strip W cells wide.

    Every root is there: the free modes (``side`` +-1) and, at ``q = 0``, the two
    translations (``side`` 0).

    Attributes
    ----------
    width : int
        W; the wavenumbers are ``q_n = 2 pi n / W``, ``n = 0 .. W-1``.
    q : ndarray, shape (W,)
    lam : ndarray, complex, shape (W, k)
        Roots per wavenumber, by ascending ``|lambda|`` (NaN-padded if a
        wavenumber has fewer than ``k``).
    kappa : ndarray, shape (W, k)
        ``-ln|lambda| / h`` (1/length, h the row spacing): positive for a mode
        decaying from the left edge (x increasing).
    side : ndarray of int, shape (W, k)
        +1 left edge (``|lambda| < 1``), -1 right edge, 0 on the unit circle (the
        q = 0 translations), ``|ln |lambda|| <= BULK_TOL``.
    """

    width: int
    q: np.ndarray
    lam: np.ndarray
    kappa: np.ndarray
    side: np.ndarray

    @property
    def n_left(self) -> int:
        """Modes decaying from the left edge."""
        return int(np.sum(self.side == 1))

    @property
    def n_right(self) -> int:
        """Modes decaying from the right edge."""
        return int(np.sum(self.side == -1))

    def free_rates(self) -> np.ndarray:
        """The decay rates of the free modes (every root but the translations), shape (n,)."""
        return self.kappa[self.side != 0]


def free_mode_rates(cell: KagomeCell, width: int) -> FreeModeRates:
    """Decay rates of every zero mode of the cut strip, wavenumber by wavenumber.

    Parameters
    ----------
    cell : KagomeCell
        The unit cell.
    width : int
        Cells along the periodic edge, ``W >= 1``.

    Returns
    -------
    FreeModeRates
    """
    width = int(width)
    if width < 1:
        raise ValueError(f"width must be at least one cell, got {width}")
    q = 2.0 * np.pi * np.arange(width) / width
    found = [bloch_roots(cell, qn) for qn in q]
    k = max(len(r) for r in found)
    lam = np.full((width, k), np.nan, dtype=complex)
    for n, r in enumerate(found):
        lam[n, : len(r)] = r
    log_mod = np.log(np.abs(lam))  # NaN stays NaN
    kappa = -log_mod / cell.row_spacing
    side = np.zeros(lam.shape, dtype=int)
    side[log_mod < -BULK_TOL] = 1
    side[log_mod > BULK_TOL] = -1
    return FreeModeRates(width=width, q=q, lam=lam, kappa=kappa, side=side)


# Wavenumbers of the Riemann sum that stands in for the Bloch integral over q: the
# counting function is exact to (monotone pieces of kappa(q)) / BLOCH_Q, below 1e-3
# per unit width for the deformed kagome lattices (at most a dozen pieces).
BLOCH_Q = 8192


def bloch_rate_counting(cell: KagomeCell, kappa: np.ndarray, *, n_q: int = BLOCH_Q) -> np.ndarray:
    """Free-mode rates above each ``kappa`` per unit width, for an infinitely wide strip.

    ``N(>kappa) / W = (1 / 2 pi |edge|) integral dq  sum_b [kappa_b(q) > kappa]`` over
    the Bloch roots ``b`` off the unit circle: the integrated density of decay rates
    that :func:`transfer.rate_counting` measures from strips.

    Parameters
    ----------
    cell : KagomeCell
    kappa : ndarray, shape (n,)
        Rates (1/length).
    n_q : int
        Wavenumbers of the Riemann sum over q (its error: the number of monotone
        pieces of ``kappa_b(q)`` over ``n_q``, per unit width).

    Returns
    -------
    ndarray, shape (n,)
    """
    rates = free_mode_rates(cell, int(n_q)).free_rates()
    kappa = np.asarray(kappa, dtype=float)
    length = float(n_q * np.linalg.norm(cell.edge))
    return np.count_nonzero(rates[:, None] > kappa[None, :], axis=0) / length


def bloch_rate_density(cell: KagomeCell, edges: np.ndarray, *, n_q: int = BLOCH_Q) -> np.ndarray:
    """g(kappa) per unit width, averaged over each bin, for an infinitely wide strip.

    Parameters
    ----------
    cell : KagomeCell
    edges : ndarray, shape (n_bins + 1,)
        Ascending bin edges in kappa (1/length).
    n_q : int
        See :func:`bloch_rate_counting`.

    Returns
    -------
    ndarray, shape (n_bins,)
    """
    edges = np.asarray(edges, dtype=float)
    above = bloch_rate_counting(cell, edges, n_q=n_q)
    return (above[:-1] - above[1:]) / np.diff(edges)


def free_mode_counts(cell: KagomeCell, width: int) -> tuple[int, int]:
    """Free modes localised on the left and on the right edge of a strip W cells wide.

    The translations (``q = 0``, ``lambda = 1``) are on neither. The twisted
    kagome gives ``(W - 1, W - 1)``; a lattice polarized towards one edge gives
    ``(2W - 2, 0)`` or ``(0, 2W - 2)``.

    Parameters
    ----------
    cell : KagomeCell
        The unit cell.
    width : int
        Cells along the periodic edge.

    Returns
    -------
    n_left, n_right : int
    """
    rates = free_mode_rates(cell, width)
    return rates.n_left, rates.n_right


def _stress_quadratic(cell: KagomeCell) -> np.ndarray:
    """Coefficients ``(A, B, D)`` of ``det[sigma_1 k, sigma_2 k] = A t^2 + B t + D`` at
    ``k = (t, -1)``, sigma_1,2 the macroscopic stresses of the two q = 0 self-stresses."""
    C_m1, C_0, C_1 = bloch_coefficients(cell, 0.0)
    C = (C_m1 + C_0 + C_1).real
    U, s, _ = np.linalg.svd(C)
    if not (s[-2] <= 1e3 * _EPS * s[0] < s[-3]):
        raise ValueError(
            "the q = 0 compatibility matrix must have exactly two states of self-stress, "
            f"singular values {s}"
        )
    r = cell.bond_vectors()
    u = r / np.linalg.norm(r, axis=1)[:, None]
    sigma = [np.einsum("b,bi,bj->ij", U[:, j], u, r) for j in (-2, -1)]
    # det[s1 k, s2 k] with k = (t, -1): each s k = t s[:, 0] - s[:, 1]
    a1, b1 = sigma[0][:, 0], -sigma[0][:, 1]
    a2, b2 = sigma[1][:, 0], -sigma[1][:, 1]

    def cross(x, y):
        return x[0] * y[1] - x[1] * y[0]

    return np.array([cross(a1, a2), cross(a1, b2) + cross(b1, a2), cross(b1, b2)])


def continuum_limit(cell: KagomeCell) -> float:
    """``c = lim kappa(q) / |q|`` as ``q -> 0`` (q per unit length along the edge).

    At ``q = 0`` the two roots sit at ``lambda = 1`` (the translations) and
    ``C(0, 1)`` has two states of self-stress ``s_1, s_2``. With the complex
    wavevector ``k`` of the mode (``e^{ik.edge} = e^{iq}``, ``e^{ik.row} = lambda``)
    the 2 x 2 block of ``C`` between self-stresses and translations is, to first
    order, ``i T . sigma_j k`` with ``sigma_j = sum_b s_{j,b} u_b r_b^T`` the
    macroscopic stress of ``s_j``. The small-q roots solve
    ``det[sigma_1 k, sigma_2 k] = 0``, a real quadratic in ``t = k_x / q``
    (``k_y = -q``), and ``kappa = Im k_x``. Complex-conjugate roots give
    ``kappa = +- c q`` with ``c = |Im t|`` (one mode per edge); real roots give
    ``c = 0`` (the rates are O(q^2), as in the polarized lattices). For the
    twisted kagome the self-stresses are the two traceless stresses and ``c = 1``
    (conformal elasticity).

    Parameters
    ----------
    cell : KagomeCell
        The unit cell (exactly two self-stresses at q = 0).

    Returns
    -------
    float
        ``c >= 0``, in (1/length) per (1/length), ``|edge| = 1``.
    """
    A, B, D = _stress_quadratic(cell)
    if abs(A) <= 1e3 * _EPS * max(abs(B), abs(D)):
        raise ValueError("the small-q quadratic is degenerate (a root escapes to infinity)")
    disc = B * B - 4.0 * A * D
    scale = np.linalg.norm(cell.edge)
    return float(np.sqrt(max(-disc, 0.0)) / (2.0 * abs(A)) / scale)


@dataclass(frozen=True)
class ChiPrediction:
    """The slope chi of the sorted exact decay rates against the basis label p.

    Attributes
    ----------
    width : int
    chi : float
        Least-squares slope of ``kappa = chi p + kappa_0`` over ``|p| <= p_max``.
    chi_W : float
        ``chi * W`` (W in units of length, ``|edge| = 1``).
    kappa_0 : float
        The intercept.
    p : ndarray of int, shape (2 p_max + 1,)
        The labels in the window, ascending.
    kappa : ndarray, shape (2 p_max + 1,)
        Their exact decay rates.
    staircase_chi_W : float
        The same fit through the ideal staircase ``kappa = +- c |q|``:
        ``2 pi c S(p_max)`` (see :func:`pessimistic_chi_prediction`); NaN if c
        cannot be computed.
    """

    width: int
    chi: float
    chi_W: float
    kappa_0: float
    p: np.ndarray
    kappa: np.ndarray
    staircase_chi_W: float


def _basis_labels(kappa: np.ndarray) -> np.ndarray:
    """The pessimistic basis's labels for exact rates: ``p = 0`` at the slowest
    mode, ``p = 1, 2, ...`` for the other left modes (kappa > 0) by increasing
    kappa, ``p = -1, -2, ...`` for the right modes by increasing ``|kappa|``."""
    kappa = np.asarray(kappa, dtype=float)
    pos = np.flatnonzero(kappa > 0)
    neg = np.flatnonzero(kappa < 0)
    if len(pos) + len(neg) != len(kappa):
        raise ValueError("rates must be non-zero (the translations excluded)")
    pos = pos[np.argsort(kappa[pos], kind="stable")]
    neg = neg[np.argsort(-kappa[neg], kind="stable")]
    p = np.empty(len(kappa), dtype=int)
    left_first = len(neg) == 0 or (len(pos) > 0 and kappa[pos[0]] <= -kappa[neg[0]])
    if left_first:
        p[pos] = np.arange(len(pos))
        p[neg] = -np.arange(1, len(neg) + 1)
    else:
        p[neg] = -np.arange(len(neg))
        p[pos] = np.arange(1, len(pos) + 1)
    return p


def _staircase_sum(p_max: int) -> float:
    """``S = sum p k(p) / sum p^2`` over ``|p| <= p_max`` for the ideal staircase
    ``k(p) = floor(p/2) + 1`` (p >= 0), ``-ceil(|p|/2)`` (p < 0)."""
    p = np.arange(-p_max, p_max + 1)
    k = np.where(p >= 0, p // 2 + 1, -((-p + 1) // 2))
    return float(p @ k) / float(p @ p)


def pessimistic_chi_prediction(
    cell: KagomeCell, width: int, *, p_max: int = P_FIT
) -> ChiPrediction:
    """chi W of the pessimistic basis predicted from the exact Bloch rates.

    The free modes of the strip (all its zero modes but the two translations) are
    the Bloch roots off the unit circle; the pessimistic basis orders them by
    decay, ``p = 0`` the last (slowest) mode, left modes ``p = 1, 2, ...`` and
    right modes ``-1, -2, ...`` (transfer.basis). As in transfer's estimator
    ``fit`` (``chi_fit``), chi and kappa_0 are the ordinary least-squares line
    through ``(p, kappa_p)``, ``|p| <= p_max``.

    For a lattice with one mode per edge per q and ``kappa = +- c |q|``, each
    ``|n| = 1, 2, ...`` gives two left and two right modes of rate
    ``+- s |n|``, ``s = 2 pi c / W``, and no mode near 0: with the slowest left
    mode at ``p = 0`` the labels read ``kappa_p = s (floor(p/2) + 1)`` for
    ``p >= 0`` and ``-s ceil(|p|/2)`` for ``p < 0``. The window is symmetric, so
    ``chi = s sum p k(p) / sum p^2 = s S``; ``S(5) = 70/110 = 7/11``, i.e.
    ``chi W = (14/11) pi c``, not the naive ``pi c`` of the asymptotic two modes
    per step (``S -> 1/2`` for large windows): the gap of ``2s`` between the
    slowest right and left modes sits inside the window.

    Parameters
    ----------
    cell : KagomeCell
        The unit cell.
    width : int
        Cells along the periodic edge (the fit needs at least ``p_max + 1``
        modes on each side).
    p_max : int
        The window ``|p| <= p_max`` (default the toolkit's ``P_FIT``, 5, the paper's).

    Returns
    -------
    ChiPrediction
    """
    rates = free_mode_rates(cell, width)
    kappa = rates.free_rates()
    p = _basis_labels(kappa)
    ok = np.abs(p) <= p_max
    if np.count_nonzero(ok) < 2 * p_max + 1:
        raise ValueError(
            f"the window |p| <= {p_max} needs {2 * p_max + 1} modes around p = 0; "
            f"width {width} has {np.count_nonzero(ok)}"
        )
    order = np.argsort(p[ok], kind="stable")
    pw, kw = p[ok][order], kappa[ok][order]
    X = np.stack([pw.astype(float), np.ones(len(pw))], axis=1)
    (chi, kappa_0), *_ = np.linalg.lstsq(X, kw, rcond=None)
    length = float(width * np.linalg.norm(cell.edge))
    try:
        stair = 2.0 * np.pi * continuum_limit(cell) * _staircase_sum(p_max)
    except ValueError:
        stair = np.nan
    return ChiPrediction(
        width=width,
        chi=float(chi),
        chi_W=float(chi * length),
        kappa_0=float(kappa_0),
        p=pw,
        kappa=kw,
        staircase_chi_W=float(stair),
    )
