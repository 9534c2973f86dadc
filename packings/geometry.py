"""Periodic-box geometry of disk and sphere packings: minimum images, near pairs, packing fraction.

Everything here works in any dimension d (positions of shape (N, d), a box of shape (d,)):
the toolkit uses d = 2 (disks) and d = 3 (spheres).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "PairGeometry",
    "minimum_image",
    "near_pairs",
    "packing_fraction",
    "pair_geometry",
    "particle_volume",
    "vector_length",
]


@dataclass(frozen=True)
class PairGeometry:
    """Separation data of a list of particle pairs.

    Attributes
    ----------
    i, j : ndarray of int64, shape (P,)
        Particle indices with ``i < j``.
    separation : ndarray, shape (P, d)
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
        """Unit vectors ``u_ij`` from ``i`` to ``j``, shape (P, d)."""
        return self.separation / self.distance[:, None]


def minimum_image(d: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Wrap separation vectors ``d`` (shape (..., d)) to their minimum image in ``box``."""
    return d - box * np.round(d / box)


def vector_length(d: np.ndarray) -> np.ndarray:
    """Euclidean lengths of the rows of ``d`` (shape (P, dim)), shape (P,).

    The squares are summed component by component, in order, as the compiled
    minimiser does (:mod:`packings.protocols._kernels`), so that both give the same
    bits in every dimension (``np.einsum`` does so for two components, not for three).
    """
    r2 = d[:, 0] * d[:, 0]
    for c in range(1, d.shape[1]):
        r2 = r2 + d[:, c] * d[:, c]
    return np.sqrt(r2)


def packing_fraction(radius: np.ndarray, box: np.ndarray) -> float:
    """Area (2D) or volume (3D) fraction of particles with radii ``radius`` (shape (N,))
    in a box of sides ``box`` (shape (d,), d = 2 or 3)."""
    return float(particle_volume(radius, len(box)) / np.prod(box))


def particle_volume(radius: np.ndarray, dim: int) -> float:
    """Total area of disks (``dim = 2``) or volume of spheres (``dim = 3``) of radii ``radius``."""
    if dim == 2:
        return float(np.pi * np.sum(radius**2))
    if dim == 3:
        return float(4.0 / 3.0 * np.pi * np.sum(radius**3))
    raise ValueError(f"packings are 2D or 3D, got dimension {dim}")


def pair_geometry(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray, i: np.ndarray, j: np.ndarray
) -> PairGeometry:
    """Separations, distances and gaps of the given pairs (minimum image)."""
    d = minimum_image(position[j] - position[i], box)
    dist = vector_length(d)
    return PairGeometry(i=i, j=j, separation=d, distance=dist, gap=dist - radius[i] - radius[j])


def near_pairs(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray, gap_cutoff: float
) -> PairGeometry:
    """All pairs whose surface gap is below ``gap_cutoff``.

    Parameters
    ----------
    position : ndarray, shape (N, d)
        Particle centres (any real values; they are wrapped into the box).
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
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
