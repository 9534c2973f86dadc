"""Periodic-box geometry of disk packings: minimum images, near pairs, packing fraction."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PairGeometry", "minimum_image", "near_pairs", "packing_fraction", "pair_geometry"]


@dataclass(frozen=True)
class PairGeometry:
    """Separation data of a list of particle pairs.

    Attributes
    ----------
    i, j : ndarray of int64, shape (P,)
        Particle indices with ``i < j``.
    separation : ndarray, shape (P, 2)
        Minimum-image vector from particle ``i`` to particle ``j``.
    distance : ndarray, shape (P,)
        Centre-to-centre distance ``l``.
    gap : ndarray, shape (P,)
        Surface gap ``l - (a_i + a_j)``; negative for an overlap.
    """

    i: np.ndarray
    j: np.ndarray
    separation: np.ndarray
    distance: np.ndarray
    gap: np.ndarray

    @property
    def unit(self) -> np.ndarray:
        """Unit vectors ``u_ij`` from ``i`` to ``j``, shape (P, 2)."""
        return self.separation / self.distance[:, None]


def minimum_image(d: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Wrap separation vectors ``d`` (shape (..., 2)) to their minimum image in ``box``."""
    return d - box * np.round(d / box)


def packing_fraction(radius: np.ndarray, box: np.ndarray) -> float:
    """Area fraction of disks with radii ``radius`` (shape (N,)) in a box of sides ``box``."""
    return float(np.pi * np.sum(radius**2) / np.prod(box))


def pair_geometry(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray, i: np.ndarray, j: np.ndarray
) -> PairGeometry:
    """Separations, distances and gaps of the given pairs (minimum image)."""
    d = minimum_image(position[j] - position[i], box)
    dist = np.sqrt(np.einsum("ij,ij->i", d, d))
    return PairGeometry(i=i, j=j, separation=d, distance=dist, gap=dist - radius[i] - radius[j])


def near_pairs(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray, gap_cutoff: float
) -> PairGeometry:
    """All pairs whose surface gap is below ``gap_cutoff``.

    Parameters
    ----------
    position : ndarray, shape (N, 2)
        Disk centres (any real values; they are wrapped into the box).
    radius : ndarray, shape (N,)
    box : ndarray, shape (2,)
        Side lengths of the periodic box.
    gap_cutoff : float
        Largest surface gap ``l - a_i - a_j`` kept.

    Returns
    -------
    PairGeometry
        Pairs sorted by ``(i, j)`` with ``i < j``.
    """
    from scipy.spatial import cKDTree

    box = np.asarray(box, dtype=float)
    reach = 2.0 * float(radius.max()) + float(gap_cutoff)
    if reach >= 0.5 * float(box.min()):
        raise ValueError(
            f"box {box.tolist()} is too small for the minimum-image convention at a pair "
            f"reach of {reach:.3g}; use more particles"
        )
    tree = cKDTree(np.mod(position, box), boxsize=box)
    pairs = tree.query_pairs(reach, output_type="ndarray").astype(np.int64)
    if len(pairs) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return pair_geometry(position, radius, box, empty, empty)
    pairs.sort(axis=1)
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    pairs = pairs[order]
    geo = pair_geometry(position, radius, box, pairs[:, 0], pairs[:, 1])
    keep = geo.gap < gap_cutoff
    return PairGeometry(
        i=geo.i[keep],
        j=geo.j[keep],
        separation=geo.separation[keep],
        distance=geo.distance[keep],
        gap=geo.gap[keep],
    )
