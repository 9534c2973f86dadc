"""Orthonormal bases of a matrix's range, with one rank rule for the transfer package."""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

__all__ = ["orth"]


def orth(M: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis of the range of M: its left singular vectors whose singular
    values exceed ``tol * max(1, s_max)``.

    One rule for both kinds of matrix the transfer code takes ranges of: a product of
    orthonormal bases and their row blocks has ``s_max <= 1`` and singular values that
    are cosines, judged on the absolute scale; a matrix with a larger norm (orthonormal
    columns beside others) is judged relative to its norm.

    Parameters
    ----------
    M : ndarray, shape (m, n)
    tol : float

    Returns
    -------
    ndarray, shape (m, r)
    """
    if M.shape[1] == 0:
        return M
    U, s, _ = la.svd(M, full_matrices=False)
    return U[:, s > tol * max(1.0, s[0])] if len(s) else U
