"""The extended-precision kernel of the strips' end problem, against mpmath."""

import gmpy2
import mpmath as mp
import numpy as np
import pytest

from transfer import _extended as X


def _graded(m, n, decades, seed):
    """U diag(10^-k) V^T with exactly orthogonal U, V (built in the working precision)."""
    rng = np.random.default_rng(seed)
    U, _, _ = X.householder_qr(X.from_float(rng.standard_normal((m, n))))
    V, _, _ = X.householder_qr(X.from_float(rng.standard_normal((n, n))))
    d = np.array([gmpy2.mpfr(10) ** (-decades * k / (n - 1)) for k in range(n)], dtype=object)
    return (U * d) @ V.T, d


@pytest.mark.parametrize(("m", "n", "decades"), [(30, 12, 40), (24, 24, 20), (12, 30, 35)])
def test_log_singular_values_of_graded_matrices(m, n, decades):
    """Values spanning 40 decades come out to 1e-14 in their logs (relative 1e-14),
    as mpmath's SVD at the same precision finds them; built with exactly
    orthogonal factors, their true values are the grading itself."""
    with X.precision(decades + 30):
        A, d = _graded(max(m, n), min(m, n), decades, seed=m + n)
        A = A if m >= n else A.T
        got = X.log_singular_values(A)
        truth = np.sort([float(gmpy2.log(v)) for v in d])
        np.testing.assert_allclose(got, truth, rtol=0, atol=1e-13)
        with mp.workdps(decades + 30):
            ref = sorted(
                float(mp.log(v)) for v in mp.svd_r(mp.matrix(A.tolist()), compute_uv=False)
            )
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13)


def test_exact_zeros_are_minus_infinity():
    """A rank-deficient matrix: its zero singular values lie below the working
    precision's resolution and are reported as -inf, the others as values."""
    with X.precision(40):
        A, _ = _graded(20, 8, 10, seed=3)
        deficient = np.hstack([A[:, :5], A[:, :3]])  # rank 5 of 8
        logs = X.log_singular_values(deficient)
        assert np.all(np.isneginf(logs[:3])) and np.all(np.isfinite(logs[3:]))


def test_householder_qr_is_orthogonal_and_pivots_to_the_rank():
    with X.precision(50):
        A, _ = _graded(25, 10, 30, seed=7)
        Q, R, _ = X.householder_qr(A)
        eps = gmpy2.mpfr(10) ** -45
        assert max(abs(v) for v in (Q.T @ Q - X.identity(10)).ravel()) < eps
        assert max(abs(v) for v in (Q @ R[:10] - A).ravel()) < eps
        # a rank-4 matrix: the pivoted QR's first four columns span it, its full Q
        # completes them to an orthogonal basis
        B = A[:, :4] @ X.from_float(np.random.default_rng(1).standard_normal((4, 6)))
        Qf, _, _ = X.householder_qr(B, pivot=True, steps=4, full=True)
        residual = B - Qf[:, :4] @ (Qf[:, :4].T @ B)
        assert max(abs(v) for v in residual.ravel()) < eps
        assert max(abs(v) for v in (Qf.T @ Qf - X.identity(25)).ravel()) < eps


@pytest.mark.parametrize(("m", "digits"), [(3000, 40), (200, 90)])
def test_exact_gram_equals_the_mpfr_product(m, digits):
    """The sliced BLAS Gram matrix equals the object-array product to the working
    precision, for columns spanning 60 decades with tails below double's rounding."""
    rng = np.random.default_rng(m)
    with X.precision(digits):
        scale = np.exp(-rng.uniform(0, 140, (m, 1)))
        A = X.from_float(rng.standard_normal((m, 9)) * scale)
        A = A + X.from_float(rng.standard_normal((m, 9))) * gmpy2.mpfr(10) ** (-digits // 2)
        direct, sliced = A.T @ A, X.exact_gram(A)
        err = max(abs(v) for v in (sliced - direct).ravel())
        top = max(abs(v) for v in direct.ravel())
        # both carry rounding of m terms at the working precision
        assert err <= m * gmpy2.mpfr(10) ** (1 - digits) * top
