"""Isostatic lattices: the deformed kagome family of Kane & Lubensky.

Kane & Lubensky (Nature Physics 10, 39, 2014) parametrise the deformed kagome
lattice by four numbers (x1, x2, x3, z). With the triangular Bravais lattice
``e0 = (1, 0)``, ``e1 = (1/2, sqrt 3/2)`` and the three unit vectors
``a_p = (cos 2 pi (p-1)/3, sin 2 pi (p-1)/3)``, the displacements

    ``y1 = z/3 + x3 - x2``, ``y2 = z/3 + x1 - x3``,
    ``s1 = x1 (a3 - a2) + y1 a1``, ``s2 = x2 (a1 - a3) + y2 a2``

put the three sites of a cell at ``e0/2 + s2``, ``(e0 + e1)/2 - s1`` and
``e1/2`` (the undeformed kagome, with bonds of length 1/2, at x = z = 0). Six
bonds per cell join them, each site having four. ``x1 = x2 = x3``, ``z = 0``
is the twisted kagome (every bond the same length, triangles rotated); mixed
signs of the x's with ``z`` small give a topologically polarized lattice whose
polarization ``R_T = (1/2) sum_p a_p sign(x_p)`` moves edge modes from one edge
to the other.

Orientation as for packings: the lattice is rotated so that ``e0`` runs along
y (the periodic width, W cells of length 1) and the rows, spaced ``sqrt 3/2``,
are stacked along x (the depth). A box of ``rows`` rows is periodic in x when
``rows`` is even (``rows e1 - (rows/2) e0`` is then the x side). The cut line
``x = 0`` falls between two rows and crosses two bonds per cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .network import Network

__all__ = ["TWISTED", "KagomeCell", "kagome_cell", "kagome_lattice"]

ROW_SPACING = np.sqrt(3.0) / 2.0
# (site i, site j, cells along the edge, cells across rows): the kagome bonds
_BONDS = np.array(
    [
        [0, 1, 0, 0],
        [1, 2, 0, 0],
        [2, 0, 0, 0],
        [1, 2, 1, 0],
        [2, 0, -1, 1],
        [0, 1, 0, -1],
    ],
    dtype=np.int64,
)


def _rotate(v: np.ndarray) -> np.ndarray:
    """(x, y) -> (y, -x): e0 to -y (the width), the row normal to +x (the depth)."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 1], -v[..., 0]], axis=-1)


@dataclass(frozen=True)
class KagomeCell:
    """Unit cell of a deformed kagome lattice, in the toolkit's orientation.

    Attributes
    ----------
    params : tuple of float
        Kane & Lubensky's (x1, x2, x3, z).
    edge : ndarray, shape (2,)
        Lattice vector along the width (length 1, along -y).
    row : ndarray, shape (2,)
        Lattice vector from one row to the next (x component ``sqrt 3/2``).
    basis : ndarray, shape (3, 2)
        Site positions within the cell.
    bonds : ndarray of int64, shape (6, 4)
        ``(i, j, n_edge, n_row)``: site i of cell (0, 0) to site j of cell
        ``(n_edge, n_row)``.
    """

    params: tuple
    edge: np.ndarray
    row: np.ndarray
    basis: np.ndarray
    bonds: np.ndarray

    @property
    def row_spacing(self) -> float:
        return float(self.row[0])

    @property
    def polarization(self) -> np.ndarray:
        """Kane & Lubensky's ``R_T = (1/2) sum_p a_p sign(x_p)`` (toolkit orientation), shape (2,).

        Meaningful for ``z`` small against the x's (the gapped phases)."""
        a = np.array([[np.cos(2 * np.pi * p / 3), np.sin(2 * np.pi * p / 3)] for p in range(3)])
        return _rotate(0.5 * (np.sign(np.asarray(self.params[:3]))[:, None] * a).sum(axis=0))

    def bond_vectors(self) -> np.ndarray:
        """Vectors of the six bonds, shape (6, 2)."""
        i, j, ne, nr = self.bonds.T
        return self.basis[j] + ne[:, None] * self.edge + nr[:, None] * self.row - self.basis[i]


def kagome_cell(x1: float, x2: float, x3: float, z: float = 0.0) -> KagomeCell:
    """The deformed kagome cell with Kane & Lubensky's parameters.

    Parameters
    ----------
    x1, x2, x3, z : float
        ``x1 = x2 = x3 = x``, ``z = 0`` is the twisted kagome of twist x.

    Returns
    -------
    KagomeCell
    """
    params = tuple(float(v) for v in (x1, x2, x3, z))
    if not all(np.isfinite(params)):
        raise ValueError(f"kagome parameters must be finite, got {params}")
    a1, a2, a3 = (
        np.array([np.cos(2 * np.pi * p / 3), np.sin(2 * np.pi * p / 3)]) for p in range(3)
    )
    y1 = z / 3.0 + x3 - x2
    y2 = z / 3.0 + x1 - x3
    s1 = x1 * (a3 - a2) + y1 * a1
    s2 = x2 * (a1 - a3) + y2 * a2
    e0 = np.array([1.0, 0.0])
    e1 = np.array([0.5, np.sqrt(3.0) / 2.0])
    basis = np.array([e0 / 2 + s2, (e0 + e1) / 2 - s1, e1 / 2])
    cell = KagomeCell(
        params=params,
        edge=_rotate(e0),
        row=_rotate(e1),
        basis=_rotate(basis),
        bonds=_BONDS.copy(),
    )
    length = np.linalg.norm(cell.bond_vectors(), axis=1)
    if length.min() < 1e-3:
        raise ValueError(f"kagome parameters {params} make a bond of length {length.min():.3g}")
    return cell


TWISTED = kagome_cell(0.1, 0.1, 0.1, 0.0)


def kagome_lattice(
    cell: KagomeCell,
    *,
    width: int,
    rows: int,
    disorder: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> Network:
    """A periodic deformed-kagome network, ``width`` cells across and ``rows`` deep.

    Node ``3 (r * width + c) + s`` is site s of cell c (along the width) in row r,
    so rows are contiguous along the depth. Sites of row 0 sit at
    ``x = sqrt 3/8 + O(x)`` and the cut line ``x = 0`` crosses two bonds per cell.

    Parameters
    ----------
    cell : KagomeCell
        From :func:`kagome_cell`.
    width : int
        Cells along the periodic width W (the box is W wide).
    rows : int
        Rows along the depth, even (the box is ``rows * sqrt 3/2`` deep).
    disorder : float
        Standard deviation of independent Gaussian node displacements (same
        bonds), in units of the cell; 0 for the perfect lattice.
    rng : Generator, int or None
        For the displacements.

    Returns
    -------
    Network
        ``kind = "kagome"`` with the parameters in attrs.
    """
    width, rows = int(width), int(rows)
    if width < 1:
        raise ValueError(f"width must be at least one cell, got {width}")
    if rows < 2 or rows % 2:
        raise ValueError(f"rows must be even and at least 2 (periodic box), got {rows}")
    if not (np.isfinite(disorder) and 0 <= disorder < 0.1):
        raise ValueError(f"disorder must be in [0, 0.1) cells, got {disorder}")
    box = np.array([rows * ROW_SPACING, float(width)])
    c, r = np.meshgrid(np.arange(width), np.arange(rows))  # shape (rows, width)
    c, r = c.ravel(), r.ravel()
    origin = np.array([np.sqrt(3.0) / 8.0, 0.0])
    lattice = c[:, None] * cell.edge + r[:, None] * cell.row + origin  # (cells, 2)
    perfect = (lattice[:, None, :] + cell.basis[None]).reshape(-1, 2)
    delta = np.zeros_like(perfect)
    if disorder > 0:
        delta = np.random.default_rng(rng).normal(0.0, disorder, perfect.shape)
    position = np.mod(perfect + delta, box)
    position[position >= box] = 0.0  # mod can round up to the box side
    si, sj, ne, nr = cell.bonds.T
    n_cells = width * rows
    ci = np.repeat(np.arange(n_cells), len(si))
    i = 3 * ci + np.tile(si, n_cells)
    # the target cell (c + ne, r + nr), brought back into the box: crossing the
    # x side moves it by rows/2 cells along the edge (rows e1 - (rows/2) e0 = (Lx, 0))
    cc = c[ci] + np.tile(ne, n_cells)
    rr = r[ci] + np.tile(nr, n_cells)
    k = np.floor_divide(rr, rows)
    cc = np.mod(cc + k * (rows // 2), width)
    rr = rr - k * rows
    j = 3 * (rr * width + cc) + np.tile(sj, n_cells)
    # the image of j the bond reaches: the perfect bond plus the two displacements
    vector = np.tile(cell.bond_vectors(), (n_cells, 1)) + delta[j] - delta[i]
    shift = np.round((position[i] + vector - position[j]) / box).astype(np.int64)
    return Network(
        position=position,
        box_length=box,
        bond_i=i,
        bond_j=j,
        bond_shift=shift,
        attrs={
            "kind": "kagome",
            "kagome_x1": cell.params[0],
            "kagome_x2": cell.params[1],
            "kagome_x3": cell.params[2],
            "kagome_z": cell.params[3],
            "width_cells": width,
            "rows": rows,
            "row_spacing": ROW_SPACING,
            "disorder": float(disorder),
        },
    )
