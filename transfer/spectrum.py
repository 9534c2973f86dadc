"""The transmission spectrum of the cut system (PHYSICS.md section 3), basis-free.

All zero modes, the two uniform translations included, are restricted to the
left layer (x < X + b) and the right layer (x >= X + D - b). From the span of
these restrictions the two directions in which both layers move by the same
uniform displacement are removed: they are the rigid translations of the
whole system, which transmit perfectly and say nothing about the packing.
(Removing each layer's own mean instead would also delete the relative sliding
of the two faces, one of the most transmissive motions.) With an orthonormal
basis ``Q = [Q_L; Q_R]`` of what remains, ``Q_L^T Q_L + Q_R^T Q_R = I``, so the
singular values ``c_k`` of ``Q_L`` and ``s_k`` of ``Q_R`` pair up as cosines and
sines (the CS decomposition); the generalized singular values are ``s_k / c_k``
and the rates ``ln(c_k / s_k) / d`` with ``d = D - b`` the distance between the
layer centres: positive for motions that decay from left to right.

Each small member of a pair is taken from its own SVD (absolute error ~eps),
the large one from ``sqrt(1 - small^2)``, so that rates are accurate until the
small member nears the error of the modes themselves, ``eps * cond`` (see
:class:`~transfer.zero_modes.ZeroModes`). That is the precision floor: rates with
``|rate| > ln(1 / (sqrt(n) eps cond)) / d`` are noise (or finite modes, which
are exactly zero on one layer). On an N = 1024 packing (cond ~ 1e4) the sparse
and dense paths agree on every rate below the floor and scatter above it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from packings.compatibility import dof_indices

from .cut import CutSystem
from .zero_modes import ZeroModes, translations

__all__ = [
    "TransmissionSpectrum",
    "cs_pairs",
    "cs_rates",
    "layer_rows",
    "transmission_spectrum",
    "uniform_pair_basis",
]

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class TransmissionSpectrum:
    """Decay rates from the generalized singular values of the end layers.

    Attributes
    ----------
    rate : ndarray, shape (n,)
        Decay rates (1/length), sorted descending; +-inf where one layer does not move.
    precision_floor : float
        ``|rate|`` above which rates are set by rounding.
    layer : float
        Layer thickness b.
    distance : float
        Distance d between the layer centres.
    """

    rate: np.ndarray
    precision_floor: float
    layer: float
    distance: float


def layer_rows(cut: CutSystem, layer: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (``2 * k + dim``) of the backbone particles in the left and right layers."""
    xb = cut.x[cut.particles] - cut.cut_x
    left = np.flatnonzero(xb < layer)
    right = np.flatnonzero(xb >= cut.depth - layer)
    if len(left) == 0 or len(right) == 0:
        raise ValueError(f"a layer of thickness {layer} holds no particle")
    return dof_indices(left), dof_indices(right)


def uniform_pair_basis(n_left: int, n_right: int) -> np.ndarray:
    """Orthonormal (n_left + n_right, 2): both layers moving by one uniform x (y) step.

    ``n_left`` and ``n_right`` count rows (two per particle)."""
    u = np.zeros((n_left + n_right, 2))
    u[0::2, 0] = u[1::2, 1] = 1.0
    return u / np.linalg.norm(u, axis=0)


def cs_pairs(c: np.ndarray, s: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Pair the singular values of the two blocks of an n-column orthonormal basis.

    ``c`` and ``s`` (any order, possibly fewer than n: a block with fewer rows
    than n has zeros) are cosines and sines of the same angles (the CS
    decomposition): sorted, c ascending pairs with s descending. The small
    member of each pair is kept as computed (absolute error ~eps), the large
    one recomputed as ``sqrt(1 - small^2)``.

    Returns
    -------
    c, s : ndarray, shape (n,)
        Paired, c ascending.
    """

    def padded(v):  # descending, with the zeros a short block cannot carry
        v = np.sort(np.asarray(v, dtype=float))[::-1]
        return np.concatenate([v, np.zeros(max(n - len(v), 0))])[:n]

    c = padded(c)[::-1]
    s = padded(s)
    small_c = c <= s
    cc = np.where(small_c, c, np.sqrt(np.clip(1.0 - s**2, 0.0, 1.0)))
    ss = np.where(small_c, np.sqrt(np.clip(1.0 - c**2, 0.0, 1.0)), s)
    return cc, ss


def cs_rates(QL: np.ndarray, QR: np.ndarray, distance: float) -> np.ndarray:
    """Rates ``ln(c_k / s_k) / distance`` for ``Q = [QL; QR]`` with orthonormal columns,
    sorted descending."""
    c, s = cs_pairs(la.svdvals(QL), la.svdvals(QR), QL.shape[1])
    with np.errstate(divide="ignore"):
        rate = (np.log(c) - np.log(s)) / distance
    return np.sort(rate)[::-1]


def transmission_spectrum(
    cut: CutSystem, zero: ZeroModes, *, layer: float = 3.0
) -> TransmissionSpectrum:
    """Transmission spectrum of the cut system, translations of the whole removed.

    Parameters
    ----------
    cut : CutSystem
    zero : ZeroModes
    layer : float
        Layer thickness b (default 3, thicker than the longest contact, 2).

    Returns
    -------
    TransmissionSpectrum
    """
    Zall = np.hstack([zero.Z, translations(cut.n_backbone)])
    rl, rr = layer_rows(cut, layer)
    Y = np.vstack([Zall[rl], Zall[rr]])
    U = uniform_pair_basis(len(rl), len(rr))
    Y = Y - U @ (U.T @ Y)
    Q, sv, _ = la.svd(Y, full_matrices=False)
    n = zero.n_modes
    if n and sv[n - 1] <= _EPS * max(Y.shape) * sv[0]:
        raise ValueError(
            f"the layers of thickness {layer} do not resolve the {n} free modes; "
            "use thicker layers"
        )
    Q = Q[:, :n]
    distance = cut.depth - layer
    rate = cs_rates(Q[: len(rl)], Q[len(rl) :], distance)
    floor = float(np.log(1.0 / (np.sqrt(max(n, 1)) * _EPS * zero.cond)) / distance)
    return TransmissionSpectrum(rate=rate, precision_floor=floor, layer=layer, distance=distance)
