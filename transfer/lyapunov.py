"""Benettin's QR method for the exponents of a long matrix product.

For a product ``T_K ... T_2 T_1`` an orthonormal frame is carried from factor
to factor: ``T_k Q_{k-1} = Q_k R_k`` (Householder QR with a positive diagonal),
and ``log R_k,ii`` accumulates. No product and no inverse is ever formed, so
the dynamic range of the product does not matter; the frame is
re-orthonormalised at every factor, long before any ratio of column norms nears
machine precision. The same kernel, :func:`qr_positive`, carries the strip
frames of :mod:`transfer.strips`: there the product runs along the depth instead of
time, and its exponents are the decay rates of the cut system (the paper's
"Lyapunov-like exponents").
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg as la

__all__ = ["lyapunov_spectrum", "qr_positive"]


def qr_positive(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Householder QR ``M = Q R`` (economic) with ``R_ii >= 0``.

    Parameters
    ----------
    M : ndarray, shape (n, k)

    Returns
    -------
    Q : ndarray, shape (n, k)
    R : ndarray, shape (k, k)
    """
    Q, R = la.qr(M, mode="economic")
    sign = np.where(np.diag(R) < 0, -1.0, 1.0)
    return Q * sign, R * sign[:, None]


def lyapunov_spectrum(
    step: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    state: np.ndarray,
    *,
    n_steps: int,
    time_step: float,
    n_exponents: int | None = None,
    transient: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Lyapunov exponents of a map or a discretised flow by Benettin's method.

    Parameters
    ----------
    step : callable
        ``step(state, frame) -> (new_state, J @ frame)``: advances the state by
        one step and applies the step's Jacobian ``J`` to the frame.
    state : ndarray, shape (d,)
    n_steps : int
    time_step : float
        Time (or length) per step; exponents are per unit of it.
    n_exponents : int, optional
        Size of the frame (default: all d).
    transient : int
        Steps run first and not counted (to reach the attractor and to let
        the frame align with the Oseledets directions).

    Returns
    -------
    exponents : ndarray, shape (n_exponents,)
        Descending.
    stderr : ndarray, shape (n_exponents,)
        Standard error from the spread of the per-step growth rates over
        blocks of the run (it falls as one over the square root of the length).
    """
    d = len(state)
    k = n_exponents or d
    frame = np.eye(d)[:, :k]
    for _ in range(transient):
        state, image = step(state, frame)
        frame, _ = qr_positive(image)
    logs = np.zeros((n_steps, k))
    for s in range(n_steps):
        state, image = step(state, frame)
        frame, R = qr_positive(image)
        logs[s] = np.log(np.diag(R))
    rates = logs / time_step
    exponents = rates.mean(axis=0)
    n_blocks = min(20, n_steps)
    blocks = np.array_split(rates, n_blocks)
    means = np.array([b.mean(axis=0) for b in blocks])
    stderr = means.std(axis=0, ddof=1) / np.sqrt(n_blocks) if n_blocks > 1 else np.full(k, np.nan)
    return exponents, stderr
