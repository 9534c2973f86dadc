"""The paper's "pessimistic" basis of the free modes.

In equations: docs/physics.md, section "The pessimistic basis and its decay rates".

Intensity of a mode on a side: the sum of squared displacements of the ``2 n_cut``
backbone particles farthest to that side. Mode 1L is the unit mode with the
least intensity on the right, mode 1R the one orthogonal to it with the least
intensity on the left; every next mode is orthogonal to all found and has the
least intensity on the side where the last mode had the smaller intensity.
The last mode found is p = 0; left-concentrated modes (found by minimising the
right side) get p = 1, 2, ... in the inverse order of construction,
right-concentrated ones p = -1, -2, ...

Everything runs in the coefficient space of an orthonormal free-mode basis Z:
with ``H_s = Z_s^T Z_s`` (``Z_s`` the rows of side s), the remaining space is
``Z B`` with B orthonormal (n x r), the next mode is ``Z B a`` for the lowest
eigenvector a of ``B^T H_s B``, and the other eigenvectors are exactly the
orthogonal complement that remains. The cost is O(n^4), independent of N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from packings.compatibility import dof_indices

from .cut import CutSystem
from .free_modes import FreeModes

__all__ = ["PessimisticBasis", "pessimistic_basis", "side_decay_rates", "side_intensity"]

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class PessimisticBasis:
    """The pessimistic basis.

    Attributes
    ----------
    p : ndarray of int, shape (n,)
        Labels, ascending (most right-concentrated first).
    modes : ndarray, shape (2M, n)
        Orthonormal modes, column k carries label ``p[k]``.
    intensity_left, intensity_right : ndarray, shape (n,)
    order : ndarray of int, shape (n,)
        Construction step (0-based) of each mode.
    minimised : ndarray of str, shape (n,)
        The side ("L" or "R") whose intensity each mode minimises.
    n_side : int
        Particles per side used for the intensities (``2 n_cut`` by default).
    """

    p: np.ndarray
    modes: np.ndarray
    intensity_left: np.ndarray
    intensity_right: np.ndarray
    order: np.ndarray
    minimised: np.ndarray
    n_side: int


def side_intensity(
    cut: CutSystem, modes: np.ndarray, *, n_side: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Intensities of modes on the two sides: sums of squared displacements of the
    ``n_side`` backbone particles farthest to each side.

    Parameters
    ----------
    cut : CutSystem
    modes : ndarray, shape (2M, k)
    n_side : int, optional
        Particles per side (default ``2 n_cut``, the paper's 2m).

    Returns
    -------
    left, right : ndarray, shape (k,)
    """
    left, right = cut.side_particles(n_side or 2 * cut.n_cut)
    lr, rr = dof_indices(left), dof_indices(right)
    return np.sum(modes[lr] ** 2, axis=0), np.sum(modes[rr] ** 2, axis=0)


def _least_on(B: np.ndarray, H: np.ndarray, H_other: np.ndarray) -> np.ndarray:
    """Orthonormal eigenvectors (r, r) of ``B^T H B``, least intensity first.

    Finite modes make the smallest intensity degenerate (several modes exactly
    zero on a side); eigenvalues within ``100 eps ||G||`` of the smallest cannot
    be told apart, and among them the mode with the *largest* intensity on the
    other side comes first, so that the basis does not depend on the input basis.
    """
    G = B.T @ H @ B
    w, A = np.linalg.eigh(0.5 * (G + G.T))
    tied = np.flatnonzero(w <= w[0] + 100 * _EPS * max(abs(w[-1]), 1e-300))
    if len(tied) > 1:
        At = A[:, tied]
        Go = At.T @ (B.T @ H_other @ B) @ At
        _, V = np.linalg.eigh(0.5 * (Go + Go.T))
        A = np.hstack([At @ V[:, ::-1], A[:, len(tied) :]])
    return A


def pessimistic_basis(
    cut: CutSystem, free: FreeModes, *, n_side: int | None = None
) -> PessimisticBasis:
    """Build the pessimistic basis from orthonormal free modes.

    Parameters
    ----------
    cut : CutSystem
    free : FreeModes
        Orthonormal free modes (any basis of the space; the result does not depend on it).
    n_side : int, optional
        Particles per side in the intensity (default ``2 n_cut``, the paper's 2m).

    Returns
    -------
    PessimisticBasis
    """
    cut.require_strip("the pessimistic basis")
    n_side = n_side or 2 * cut.n_cut
    Z = free.Z
    n = Z.shape[1]
    left, right = cut.side_particles(n_side)
    H = {
        "L": Z[dof_indices(left)].T @ Z[dof_indices(left)],
        "R": Z[dof_indices(right)].T @ Z[dof_indices(right)],
    }
    B = np.eye(n)
    coeffs, minimised = [], []
    side = "R"  # mode 1L minimises the right side
    for k in range(n):
        A = _least_on(B, H[side], H["L" if side == "R" else "R"])
        a = B @ A[:, 0]
        coeffs.append(a)
        minimised.append(side)
        B = B @ A[:, 1:]
        if k == 0:
            side = "L"  # mode 1R: least intensity on the left
        else:
            il, ir = a @ H["L"] @ a, a @ H["R"] @ a
            side = "L" if il < ir else "R"
    A = np.stack(coeffs, axis=1)
    # labels: the last mode is p = 0; the modes found by minimising the right
    # side are left-concentrated and count up from the end of construction
    p = np.zeros(n, dtype=int)
    n_left = n_right = 0
    for k in range(n - 2, -1, -1):
        if minimised[k] == "R":
            n_left += 1
            p[k] = n_left
        else:
            n_right += 1
            p[k] = -n_right
    order = np.argsort(p, kind="stable")
    modes = Z @ A[:, order]
    il, ir = side_intensity(cut, modes, n_side=n_side)
    return PessimisticBasis(
        p=p[order],
        modes=modes,
        intensity_left=il,
        intensity_right=ir,
        order=order,
        minimised=np.array(minimised)[order],
        n_side=n_side,
    )


def side_decay_rates(cut: CutSystem, basis: PessimisticBasis) -> np.ndarray:
    """Decay rates from the side intensities alone, shape (n,).

    For a mode ``|dr| ~ e^{-kappa x}`` the intensities of the two side groups
    differ by ``e^{2 kappa Delta}``, ``Delta`` the distance between the groups'
    mean positions, so ``kappa = ln(I_L / I_R) / (2 Delta)``: positive for
    left-concentrated modes, as the least-squares rates. Unlike those it uses
    only the two ends (what the basis construction itself minimises), not every
    particle of a mode that is a sum of exponentials.

    Parameters
    ----------
    cut : CutSystem
    basis : PessimisticBasis
        Its side intensities and ``n_side``.

    Returns
    -------
    ndarray, shape (n,)
        ``+-inf`` where a side intensity is exactly zero; finite modes should be
        excluded by the caller.
    """
    left, right = cut.side_particles(basis.n_side)
    xb = cut.x[cut.particles]
    delta = float(xb[right].mean() - xb[left].mean())
    with np.errstate(divide="ignore"):
        return (np.log(basis.intensity_left) - np.log(basis.intensity_right)) / (2.0 * delta)
