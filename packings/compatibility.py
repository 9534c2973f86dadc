"""The compatibility matrix C of a central-force network: ``delta l = C delta r``, in 2D or 3D."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .geometry import minimum_image, vector_length

__all__ = ["bond_rows", "com_matrix", "compatibility_matrix", "dof_indices"]


def dof_indices(particles: np.ndarray, *, dim: int = 2) -> np.ndarray:
    """Column (degree-of-freedom) indices ``dim * particle + c`` of ``particles``, sorted,
    shape (dim len(particles),), for components ``c = 0 .. dim - 1``."""
    particles = np.asarray(particles)
    return np.sort(np.concatenate([dim * particles + c for c in range(dim)]))


def bond_rows(unit: np.ndarray, i: np.ndarray, j: np.ndarray, n_particles: int) -> sp.csr_matrix:
    """Sparse rows ``u_ij . (dr_j - dr_i)`` for bonds with unit vectors ``unit``.

    Columns are ordered ``(x_0, y_0, [z_0,] x_1, ...)``: ``d * particle + component``,
    with the dimension d read off ``unit``.

    Parameters
    ----------
    unit : ndarray, shape (B, d)
        Unit vectors from ``i`` to ``j``.
    i, j : ndarray of int, shape (B,)
    n_particles : int

    Returns
    -------
    scipy.sparse.csr_matrix, shape (B, d * n_particles)
    """
    nb, d = unit.shape
    rows = np.repeat(np.arange(nb), 2 * d)
    cols = np.stack([d * i + c for c in range(d)] + [d * j + c for c in range(d)], axis=1)
    vals = np.concatenate([-unit, unit], axis=1)
    return sp.csr_matrix((vals.ravel(), (rows, cols.ravel())), shape=(nb, d * n_particles))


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
    here assumes disks, or a dimension: d is read off ``position``.

    Parameters
    ----------
    position : ndarray, shape (N, d)
    box : ndarray, shape (d,)
        Periodic box side lengths (use ``inf`` for a non-periodic direction).
    contact_i, contact_j : ndarray of int, shape (Nc,)
        Bond end points, indices into ``position``.
    shift : ndarray of int, shape (Nc, d), optional
        Periodic image of ``contact_j``: the bond vector is
        ``position[j] + shift * box - position[i]``.
    particles : ndarray of int, shape (M,), optional
        Particles that carry degrees of freedom, in column order (default: all).
        Bonds must join only these particles.
    com_rows : bool
        Append d rows with 1 in every x (resp. y, z) column, which remove the
        uniform translations (the paper's centre-of-mass rows).

    Returns
    -------
    scipy.sparse.csr_matrix, shape (Nc [+ d], d M)
    """
    position = np.asarray(position, dtype=float)
    box = np.asarray(box, dtype=float)
    ci = np.asarray(contact_i, dtype=np.int64)
    cj = np.asarray(contact_j, dtype=np.int64)
    n, dim = position.shape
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
        image = np.asarray(shift, dtype=float).reshape(-1, dim)
        d = d + image * np.where(np.isfinite(box), box, 0)
    else:
        finite = np.isfinite(box)
        d[:, finite] = minimum_image(d[:, finite], box[finite])
    length = vector_length(d)
    if np.any(length == 0):
        raise ValueError("a bond joins two coincident particles; its direction is undefined")
    C = bond_rows(d / length[:, None], index[ci], index[cj], m)
    if com_rows:
        C = sp.vstack([C, com_matrix(m, dim=dim)], format="csr")
    return C


def com_matrix(m: int, *, dim: int = 2) -> sp.csr_matrix:
    """The centre-of-mass rows of ``m`` particles: row ``c`` has 1 in every column of
    component ``c``, shape (dim, dim m)."""
    return sp.csr_matrix(
        (np.ones(dim * m), (np.tile(np.arange(dim), m), np.arange(dim * m))), shape=(dim, dim * m)
    )
