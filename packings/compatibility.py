"""The compatibility matrix C of a central-force network: ``delta l = C delta r``."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .geometry import minimum_image

__all__ = ["bond_rows", "compatibility_matrix", "dof_indices"]


def dof_indices(particles: np.ndarray) -> np.ndarray:
    """Column (degree-of-freedom) indices ``2 * particle + dim`` of ``particles``,
    sorted, shape (2 len(particles),)."""
    particles = np.asarray(particles)
    return np.sort(np.concatenate([2 * particles, 2 * particles + 1]))


def bond_rows(unit: np.ndarray, i: np.ndarray, j: np.ndarray, n_particles: int) -> sp.csr_matrix:
    """Sparse rows ``u_ij . (dr_j - dr_i)`` for bonds with unit vectors ``unit``.

    Columns are ordered ``(x_0, y_0, x_1, y_1, ...)``: ``2 * particle + dim``.

    Parameters
    ----------
    unit : ndarray, shape (B, 2)
        Unit vectors from ``i`` to ``j``.
    i, j : ndarray of int, shape (B,)
    n_particles : int

    Returns
    -------
    scipy.sparse.csr_matrix, shape (B, 2 * n_particles)
    """
    nb = len(i)
    rows = np.repeat(np.arange(nb), 4)
    cols = np.stack([2 * i, 2 * i + 1, 2 * j, 2 * j + 1], axis=1).ravel()
    vals = np.stack([-unit[:, 0], -unit[:, 1], unit[:, 0], unit[:, 1]], axis=1).ravel()
    return sp.csr_matrix((vals, (rows, cols)), shape=(nb, 2 * n_particles))


def compatibility_matrix(
    position: np.ndarray,
    box: np.ndarray,
    contact_i: np.ndarray,
    contact_j: np.ndarray,
    *,
    shift: np.ndarray | None = None,
    particles: np.ndarray | None = None,
    com_rows: bool = False,
) -> sp.csr_matrix:
    """Compatibility matrix of a central-force network in a periodic box.

    Row ``a`` for bond ``(i, j)`` is ``u_ij . (dr_j - dr_i)`` with ``u_ij`` the
    unit vector from ``i`` to ``j``: to the periodic image ``shift`` of ``j`` when
    given (exact for bonds of any length), else to the minimum image. Nothing
    here assumes disks.

    Parameters
    ----------
    position : ndarray, shape (N, 2)
    box : ndarray, shape (2,)
        Periodic box side lengths (use ``inf`` for a non-periodic direction).
    contact_i, contact_j : ndarray of int, shape (Nc,)
        Bond end points, indices into ``position``.
    shift : ndarray of int, shape (Nc, 2), optional
        Periodic image of ``contact_j``: the bond vector is
        ``position[j] + shift * box - position[i]``.
    particles : ndarray of int, shape (M,), optional
        Particles that carry degrees of freedom, in column order (default: all).
        Bonds must join only these particles.
    com_rows : bool
        Append two rows with 1 in every x (resp. y) column, which remove the
        uniform translations (the paper's centre-of-mass rows).

    Returns
    -------
    scipy.sparse.csr_matrix, shape (Nc [+ 2], 2 M)
    """
    position = np.asarray(position, dtype=float)
    box = np.asarray(box, dtype=float)
    ci = np.asarray(contact_i, dtype=np.int64)
    cj = np.asarray(contact_j, dtype=np.int64)
    n = len(position)
    if particles is None:
        index = np.arange(n)
        m = n
    else:
        particles = np.asarray(particles, dtype=np.int64)
        m = len(particles)
        index = np.full(n, -1, dtype=np.int64)
        index[particles] = np.arange(m)
        if np.any(index[ci] < 0) or np.any(index[cj] < 0):
            raise ValueError("a bond joins a particle that carries no degrees of freedom")
    d = position[cj] - position[ci]
    if shift is not None:
        d = d + np.asarray(shift, dtype=float).reshape(-1, 2) * np.where(np.isfinite(box), box, 0)
    else:
        finite = np.isfinite(box)
        d[:, finite] = minimum_image(d[:, finite], box[finite])
    length = np.sqrt(np.einsum("ij,ij->i", d, d))
    if np.any(length == 0):
        raise ValueError("a bond joins two coincident particles; its direction is undefined")
    C = bond_rows(d / length[:, None], index[ci], index[cj], m)
    if com_rows:
        com = sp.csr_matrix(
            (np.ones(2 * m), (np.tile([0, 1], m), np.arange(2 * m))), shape=(2, 2 * m)
        )
        C = sp.vstack([C, com], format="csr")
    return C
