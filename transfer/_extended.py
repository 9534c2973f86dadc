"""Dense linear algebra in extended precision, on numpy object arrays of gmpy2 floats.

The strip product's end problem needs a few decompositions of matrices of a
hundred or so rows whose columns span many decades. mpmath's matrices do this
with Python-level indexing per element; here every operation is a numpy
vectorised loop over gmpy2 ``mpfr`` numbers (GNU MPFR, C arithmetic), about an
order of magnitude faster for the same precision. Only what the end problem
and the extended pessimistic basis need: Householder QR (optionally
column-pivoted, with the full Q), singular values by bisection, right singular
vectors by one-sided Jacobi, Cholesky with its triangular solves, and
conversions.

All functions work at the precision of the gmpy2 context that is current when
they are called; :func:`precision` sets it for a block.
"""

from __future__ import annotations

import contextlib
import math

import gmpy2
import numpy as np

__all__ = [
    "bidiagonal",
    "cholesky",
    "exact_gram",
    "from_float",
    "householder_qr",
    "identity",
    "log_singular_values",
    "precision",
    "right_singular",
    "solve_lower",
    "solve_upper",
    "to_float",
]

# One-sided Jacobi sweeps before giving up (quadratic convergence: a handful suffice
# from a double-precision start, about log2 of the digits from scratch).
_MAX_SWEEPS = 40


@contextlib.contextmanager
def precision(digits: int):
    """Work at ``digits`` decimal digits inside the block (gmpy2's context is per thread)."""
    with gmpy2.context(gmpy2.get_context(), precision=math.ceil(digits * 3.3219) + 8):
        yield


def from_float(a) -> np.ndarray:
    """A float array as an object array of exact ``mpfr`` copies (same shape).

    ``mpfr(0) + v`` rounds the double v to the working precision (at least its 53
    bits: exactly); numpy's object loop makes that seven times faster than calling
    ``mpfr(v)`` element by element.
    """
    a = np.asarray(a, dtype=float)
    return np.asarray(np.full(a.shape, gmpy2.mpfr(0), dtype=object) + a, dtype=object)


def to_float(a) -> np.ndarray:
    """An object array of ``mpfr`` as float64 (rounded)."""
    return np.array([float(v) for v in np.asarray(a).reshape(-1)]).reshape(np.shape(a))


def _zero():
    return gmpy2.mpfr(0)


def identity(m: int, n: int | None = None) -> np.ndarray:
    """The first n columns of the m x m identity, as an object array."""
    n = m if n is None else n
    out = np.empty((m, n), dtype=object)
    out[:] = _zero()
    for i in range(min(m, n)):
        out[i, i] = gmpy2.mpfr(1)
    return out


def householder_qr(A: np.ndarray, *, pivot: bool = False, steps: int | None = None, full=False):
    """Householder QR of an (m, n) object array, m >= n.

    Parameters
    ----------
    A : ndarray of object, shape (m, n)
    pivot : bool
        Column pivoting: each step takes the remaining column of largest residual
        norm (rank-revealing: for a matrix of rank r, the first r columns of Q
        span its columns).
    steps : int, optional
        Reflectors to apply (default n; the rank, to stop a pivoted QR there).
    full : bool
        Return the full m x m Q (its last columns span the orthogonal
        complement), instead of its first ``steps`` columns.

    Returns
    -------
    Q : ndarray of object, shape (m, steps) or (m, m)
    R : ndarray of object, shape (m, n)
        Upper triangular in its first ``steps`` rows, in the pivoted column order.
    perm : ndarray of int, shape (n,)
        Column order.
    """
    R = np.array(A, dtype=object, copy=True)
    m, n = R.shape
    steps = n if steps is None else steps
    perm = np.arange(n)
    reflectors = []
    for k in range(steps):
        if pivot:
            norms = [np.dot(R[k:, j], R[k:, j]) for j in range(k, n)]
            j = k + max(range(len(norms)), key=norms.__getitem__)
            if j != k:
                R[:, [k, j]] = R[:, [j, k]]
                perm[[k, j]] = perm[[j, k]]
        x = R[k:, k]
        alpha = gmpy2.sqrt(np.dot(x, x))
        v = x.copy()
        v[0] = v[0] + (alpha if x[0] >= 0 else -alpha)
        vv = np.dot(v, v)
        if vv == 0:  # an exactly zero column: nothing to reflect
            reflectors.append(None)
            continue
        beta = 2 / vv
        R[k:, k:] = R[k:, k:] - np.outer(v, (v @ R[k:, k:]) * beta)
        reflectors.append((v, beta))
    Q = identity(m, m if full else steps)
    for k in range(len(reflectors) - 1, -1, -1):
        if reflectors[k] is not None:
            v, beta = reflectors[k]
            Q[k:, :] = Q[k:, :] - np.outer(v, (v @ Q[k:, :]) * beta)
    return Q, R, perm


def _reflect(x):
    """Householder vector v and beta (I - beta v v^T maps x to a multiple of e1)."""
    alpha = gmpy2.sqrt(np.dot(x, x))
    v = x.copy()
    v[0] = v[0] + (alpha if x[0] >= 0 else -alpha)
    vv = np.dot(v, v)
    return (v, 2 / vv) if vv != 0 else (None, None)


def bidiagonal(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Golub-Kahan bidiagonalisation of an (m, n) object array, m >= n.

    Returns
    -------
    d : ndarray of object, shape (n,)
        The diagonal of the upper bidiagonal B (A = U B V^T).
    e : ndarray of object, shape (n - 1,)
        Its superdiagonal.
    """
    B = np.array(A, dtype=object, copy=True)
    n = B.shape[1]
    for k in range(n):
        v, beta = _reflect(B[k:, k])
        if v is not None:
            B[k:, k:] = B[k:, k:] - np.outer(v, (v @ B[k:, k:]) * beta)
        if k < n - 2:
            v, beta = _reflect(B[k, k + 1 :])
            if v is not None:
                B[k:, k + 1 :] = B[k:, k + 1 :] - np.outer((B[k:, k + 1 :] @ v) * beta, v)
    d = np.array([B[k, k] for k in range(n)], dtype=object)
    e = np.array([B[k, k + 1] for k in range(n - 1)], dtype=object)
    return d, e


def log_singular_values(A: np.ndarray) -> np.ndarray:
    """Natural logs of the singular values of an (m, n) object array, ascending, as floats.

    Golub-Kahan bidiagonalisation in the working precision, then bisection on
    ``log sigma`` with Sturm counts of the Golub-Kahan tridiagonal (zero
    diagonal, off-diagonal d_1, e_1, d_2, ...), whose eigenvalues are
    ``+-sigma``; all min(m, n) values are bisected at once, to a relative
    precision of 1e-16 (63 halvings over any number of decades). Bisection on
    that tridiagonal gives the singular values of the bidiagonal to high
    relative accuracy (Demmel & Kahan), so a small singular value is as
    accurate as the bidiagonal: an absolute error of about the working
    precision times the largest. Values below that resolution are ``-inf``
    (zero to the working precision). Logs rather than values, because the
    spread of a deep system's values exceeds double's exponent range.
    """
    A = np.asarray(A, dtype=object)
    m, n = A.shape
    if m < n:
        A, (m, n) = A.T, (n, m)
    if n == 0:
        return np.zeros(0)
    d, e = bidiagonal(A)
    offdiag = np.empty(2 * n - 1, dtype=object)
    offdiag[0::2], offdiag[1::2] = d, e
    squares = [b * b for b in offdiag]
    upper = gmpy2.sqrt(sum(squares, gmpy2.mpfr(0)))  # Frobenius norm >= sigma_max
    if upper == 0:
        return np.full(n, -np.inf)
    bits = gmpy2.get_context().precision
    log_hi = float(gmpy2.log(upper)) + 1e-12
    log_lo = log_hi - (bits - 8) * math.log(2.0)  # below: zero to the working precision
    tiny = gmpy2.mpfr(2) ** (-2 * bits) * upper

    def below(log_x: np.ndarray) -> np.ndarray:
        """How many singular values lie below exp(log_x), for each entry."""
        x = np.array([gmpy2.exp(gmpy2.mpfr(v)) for v in log_x], dtype=object)
        q = -x
        count = (q < 0).astype(int)
        for b2 in squares:
            q = np.where(q == 0, tiny, q)
            q = -x - b2 / q
            count += q < 0
        return count - n  # the n negative eigenvalues -sigma lie below any x > 0

    target = np.arange(n)  # the k-th smallest value
    lo, hi = np.full(n, log_lo), np.full(n, log_hi)
    zero = below(lo) > target
    for _ in range(63 + int(math.log2(max(log_hi - log_lo, 1.0)))):
        mid = 0.5 * (lo + hi)
        more = below(mid) > target  # the k-th value lies below mid
        hi = np.where(more, mid, hi)
        lo = np.where(more, lo, mid)
    return np.where(zero, -np.inf, 0.5 * (lo + hi))


def cholesky(G: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor L of a symmetric positive definite object array, G = L L^T."""
    G = np.asarray(G, dtype=object)
    n = G.shape[0]
    L = np.empty((n, n), dtype=object)
    L[:] = _zero()
    for j in range(n):
        d = G[j, j] - np.dot(L[j, :j], L[j, :j])
        if d <= 0:
            raise np.linalg.LinAlgError("the Gram matrix is not positive definite")
        L[j, j] = gmpy2.sqrt(d)
        if j + 1 < n:
            L[j + 1 :, j] = (G[j + 1 :, j] - L[j + 1 :, :j] @ L[j, :j]) / L[j, j]
    return L


def solve_lower(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """X with L X = B, L lower triangular (n, n), B (n, k): forward substitution."""
    B = np.asarray(B, dtype=object)
    X = np.empty(B.shape, dtype=object)
    for i in range(L.shape[0]):
        X[i] = (B[i] - L[i, :i] @ X[:i]) / L[i, i]
    return X


def solve_upper(U: np.ndarray, B: np.ndarray) -> np.ndarray:
    """X with U X = B, U upper triangular (n, n), B (n, k): back substitution."""
    B = np.asarray(B, dtype=object)
    X = np.empty(B.shape, dtype=object)
    for i in range(U.shape[0] - 1, -1, -1):
        X[i] = (B[i] - U[i, i + 1 :] @ X[i + 1 :]) / U[i, i]
    return X


def right_singular(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Singular values (ascending) and right singular vectors of an (m, r) object array.

    One-sided Jacobi (Hestenes) on the columns of ``A V0``, where V0 is the double
    SVD's right vectors made exactly orthogonal in the working precision: columns
    that double already separates need one sweep to confirm, and the rotations go
    where double cannot see (values below ``eps`` times the largest). Column pairs
    are rotated until their cosine is below the working precision, so every value,
    however small against the largest, comes with its own relative accuracy when the
    columns are well scaled (Demmel & Veselic 1992).

    Returns
    -------
    sigma : ndarray of object, shape (r,)
        Ascending.
    V : ndarray of object, shape (r, r)
        Orthonormal to the working precision; column k belongs to ``sigma[k]``.
    converged : bool
        Whether the sweeps converged within the limit.
    """
    A = np.asarray(A, dtype=object)
    r = A.shape[1]
    if r == 0:
        return np.zeros(0, dtype=object), np.empty((0, 0), dtype=object), True
    _, _, vt = np.linalg.svd(to_float(A), full_matrices=False)
    V, _, _ = householder_qr(from_float(vt.T))
    U = A @ V
    tol = gmpy2.mpfr(2) ** (8 - gmpy2.get_context().precision)
    converged = False
    for _ in range(_MAX_SWEEPS):
        rotated = False
        norms = [np.dot(U[:, j], U[:, j]) for j in range(r)]
        for i in range(r - 1):
            for j in range(i + 1, r):
                g = np.dot(U[:, i], U[:, j])
                if g == 0 or abs(g) <= tol * gmpy2.sqrt(norms[i] * norms[j]):
                    continue
                rotated = True
                zeta = (norms[j] - norms[i]) / (2 * g)
                t = (1 if zeta >= 0 else -1) / (abs(zeta) + gmpy2.sqrt(1 + zeta * zeta))
                c = 1 / gmpy2.sqrt(1 + t * t)
                sn = c * t
                ui, uj = U[:, i].copy(), U[:, j].copy()
                U[:, i], U[:, j] = c * ui - sn * uj, sn * ui + c * uj
                vi, vj = V[:, i].copy(), V[:, j].copy()
                V[:, i], V[:, j] = c * vi - sn * vj, sn * vi + c * vj
                norms[i], norms[j] = norms[i] - t * g, norms[j] + t * g
        if not rotated:
            converged = True
            break
    sigma = np.array([gmpy2.sqrt(np.dot(U[:, j], U[:, j])) for j in range(r)], dtype=object)
    order = sorted(range(r), key=sigma.__getitem__)
    return sigma[order], V[:, order], converged


def _expansion(A: np.ndarray) -> list[np.ndarray]:
    """Doubles whose sum is A to the working precision: ``A = a_1 + a_2 + ...`` with
    each ``a_k`` the rounding of what the previous ones leave (non-overlapping)."""
    bits = gmpy2.get_context().precision
    parts, rest = [], np.asarray(A, dtype=object)
    for _ in range(math.ceil(bits / 53) + 1):
        a = to_float(rest)
        parts.append(a)
        if not np.any(a):
            break
        rest = rest - a
    return parts


def _column_slices(parts: list[np.ndarray], beta: int) -> list[np.ndarray]:
    """Split a sum of doubles into slices ``S_t`` (Ozaki, Ogita, Oishi & Rump 2012):
    ``sum_t S_t`` equals the sum to the working precision, and column j of ``S_t`` is an
    integer multiple of ``2^(e_j - t beta)`` below ``2^(e_j - (t-1) beta + 2)`` (e_j the
    exponent of the column's largest entry), so that products of slices summed over a
    column of up to ``2^(49 - 2 beta)`` terms are exact in double."""
    bits = gmpy2.get_context().precision
    top = np.max(np.abs(parts[0]), axis=0)
    e = np.frexp(np.where(top > 0, top, 1.0))[1].astype(float)
    rest = [p.copy() for p in parts]
    slices = []
    for t in range(1, bits // beta + 3):
        # adding then removing 0.75 2^(53 + e - t beta) rounds to a multiple of 2^(e - t beta + 1)
        sigma = 0.75 * np.exp2(53.0 + e - t * beta)
        s = np.zeros_like(parts[0])
        for r in rest:
            h = (r + sigma) - sigma
            r -= h
            s += h
        slices.append(s)
    return slices


def exact_gram(A: np.ndarray) -> np.ndarray:
    """``A^T A`` of an (m, n) object array, to the working precision, by BLAS.

    A is written as a sum of doubles and split into slices of ``beta`` bits per column
    (``2 beta + 4 + log2 m <= 53``): every product of two slices is exact in double,
    and the products whose size lies above the working precision are summed in it.
    Some 50 double matrix products replace ``m n^2`` products of ``mpfr`` numbers (a
    hundred times faster at m = 4000, n = 60, 40 digits).
    """
    m = A.shape[0]
    beta = (49 - math.ceil(math.log2(max(m, 2)))) // 2
    if beta < 4:
        return A.T @ A
    slices = _column_slices(_expansion(A), beta)
    bits = gmpy2.get_context().precision
    levels = len(slices)
    G = np.full((A.shape[1], A.shape[1]), gmpy2.mpfr(0), dtype=object)
    for a in range(levels):
        for b in range(levels):
            # slice a's entries fall as 2^(-a beta) of the column's largest: pairs whose
            # product lies below the working precision are left out
            if (a + b) * beta > bits + 2 * beta:
                continue
            G = G + slices[a].T @ slices[b]
    return G
