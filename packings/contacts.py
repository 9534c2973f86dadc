"""Contacts, rattlers and Maxwell counting of a disk (2D) or sphere (3D) packing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import near_pairs

__all__ = [
    "ContactDetectionError",
    "ContactNetwork",
    "backbone",
    "coordination",
    "find_contacts",
    "gap_separation",
    "isostatic_contacts",
    "maxwell_count",
    "widest_gap_splits",
]

# Contact gaps are searched below this (in units of the largest radius). The
# protocols converge the contact gaps to ~1e-13, while a packing that is truly
# jammed has no reason for a pair to sit within 1e-6 of touching.
_GAP_SEARCH = 1e-6
# The split between contacts and open pairs must be at least this wide (the
# separation: smallest open gap over largest contact gap); below it the contact set
# is not determined by the data and a clear error is better than a guess. Packings
# jammed here have contact gaps at roundoff (~1e-13) and open gaps beyond 1e-10, so
# a factor 1e3 is a margin no converged LP comes near; files written by other codes
# are rounded to their own precision and are held to 100 instead
# (packings.io.importing.MIN_SEPARATION).
MIN_SEPARATION_GENERATED = 1e3
# Gaps below this are treated as exact contacts whatever the split (roundoff on
# distances of order 1).
_ROUNDOFF_GAP = 1e-14


class ContactDetectionError(ValueError):
    """The gaps do not separate into contacts and open pairs."""


@dataclass(frozen=True)
class ContactNetwork:
    """Contacts of a packing, backbone and rattlers.

    Attributes
    ----------
    contact_i, contact_j : ndarray of int64, shape (Nc,)
        Backbone contacts, ``i < j``, sorted.
    rattler : ndarray of bool, shape (N,)
        Particles removed iteratively for having fewer than d + 1 contacts (3 in 2D,
        4 in 3D).
    gap_tolerance : float
        Gaps (absolute value) up to this count as contacts.
    largest_contact_gap : float
        Largest ``abs(gap)`` among contacts.
    smallest_open_gap : float
        Smallest gap among pairs that are not contacts.
    """

    contact_i: np.ndarray
    contact_j: np.ndarray
    rattler: np.ndarray
    gap_tolerance: float
    largest_contact_gap: float
    smallest_open_gap: float

    @property
    def n_backbone(self) -> int:
        """Number M of particles in the rigid backbone."""
        return int(np.count_nonzero(~self.rattler))

    @property
    def n_contacts(self) -> int:
        return len(self.contact_i)

    @property
    def separation(self) -> float:
        """Smallest open gap over largest contact gap (floored at roundoff, 1e-14): how
        clearly contacts are defined (:func:`gap_separation`)."""
        return gap_separation(
            self.largest_contact_gap, self.smallest_open_gap, floor=_ROUNDOFF_GAP
        )


def coordination(n_particles: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Number of contacts of each particle, shape (N,), for contacts ``(i, j)``."""
    return np.bincount(i, minlength=n_particles) + np.bincount(j, minlength=n_particles)


def backbone(
    n_particles: int, i: np.ndarray, j: np.ndarray, *, min_contacts: int = 3
) -> tuple[np.ndarray, np.ndarray]:
    """Remove rattlers iteratively (the ``min_contacts``-core of the contact graph).

    A particle needs ``d + 1`` contacts to be held in d dimensions (``min_contacts``
    3 in 2D, 4 in 3D).

    Returns
    -------
    rattler : ndarray of bool, shape (N,)
    kept : ndarray of bool, shape (Nc,)
        Which of the given contacts join two backbone particles.
    """
    alive = np.ones(n_particles, dtype=bool)
    while True:
        kept = alive[i] & alive[j]
        z = coordination(n_particles, i[kept], j[kept])
        new = alive & (z >= min_contacts)
        if np.array_equal(new, alive):
            return ~alive, kept
        alive = new


def widest_gap_splits(sorted_gaps: np.ndarray, *, n_candidates: int, floor: float) -> np.ndarray:
    """Candidate splits of the near pairs into contacts and open pairs, widest first.

    Splitting after the k-th smallest ``|gap|`` is scored by the ratio of the
    (k+1)-th to the k-th value, each floored at the gap precision (gaps below it
    are not resolved, so neither is their ratio).

    Parameters
    ----------
    sorted_gaps : ndarray, shape (m,)
        ``|gap|`` of the near pairs, ascending, then a bound on the next open gap
        (``m > n_candidates``).
    n_candidates : int
        The splits after k = 1 .. n_candidates pairs are candidates.
    floor : float
        The gap precision.

    Returns
    -------
    ndarray of int, shape (n_candidates,)
        k, the number of contacts, of each candidate, by decreasing ratio (ties:
        fewer contacts first).
    """
    floored = np.maximum(sorted_gaps[: n_candidates + 1], floor)
    ratios = floored[1:] / floored[:-1]
    return np.argsort(-ratios, kind="stable") + 1


def gap_separation(largest_contact_gap: float, smallest_open_gap: float, *, floor: float) -> float:
    """The separation of a split: smallest open gap over largest contact gap, the latter
    floored at the gap precision ``floor``."""
    return smallest_open_gap / max(largest_contact_gap, floor)


def find_contacts(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray, *, search: float = _GAP_SEARCH
) -> ContactNetwork:
    """Contacts from the final gaps, with a tolerance read off the data.

    The gaps of near pairs are sorted by absolute value; the tolerance sits at
    the widest gap (largest ratio of consecutive values, :func:`widest_gap_splits`)
    below ``search`` (default ``1e-6``). That split is accepted only if its
    separation (:func:`gap_separation`) is at least ``MIN_SEPARATION_GENERATED``.
    A caller that has just opened a contact by a known gap passes a smaller
    ``search``, so that the opened gap is not mistaken for a contact when the
    next open gap is still farther off.

    Parameters
    ----------
    position : ndarray, shape (N, d)
        Particle centres (d = 2 or 3, read off the shape).
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
        Sides of the periodic box.
    search : float
        Largest gap that can be a contact.

    Returns
    -------
    ContactNetwork
        The backbone contacts, the rattlers and the gap diagnostics.

    Raises
    ------
    ContactDetectionError
        If no such split exists, or disks overlap by more than ``search``.
    """
    reach = _GAP_SEARCH * 10
    geo = near_pairs(position, radius, box, reach)
    if len(geo.gap) and geo.gap.min() < -_GAP_SEARCH:
        raise ContactDetectionError(
            f"disks overlap by up to {-geo.gap.min():.3g}: not a packing of hard disks"
        )
    absgap = np.abs(geo.gap)
    order = np.argsort(absgap)
    g = np.append(absgap[order], reach)  # the search reach bounds the next open gap
    n_small = int(np.count_nonzero(g < search))
    if n_small == 0:
        raise ContactDetectionError(f"no pair is within {search:g} of touching: not a packing")
    # split after the k-th smallest gap, k = 1 .. n_small, where the jump is widest
    k = int(widest_gap_splits(g, n_candidates=n_small, floor=_ROUNDOFF_GAP)[0])
    largest_contact, smallest_open = float(g[k - 1]), float(g[k])
    if gap_separation(largest_contact, smallest_open, floor=_ROUNDOFF_GAP) < (
        MIN_SEPARATION_GENERATED
    ):
        raise ContactDetectionError(
            f"contacts are not separated from open pairs: largest contact gap "
            f"{largest_contact:.3g} vs smallest open gap {smallest_open:.3g} "
            f"(separation below {MIN_SEPARATION_GENERATED:g})"
        )
    tol = float(np.sqrt(max(largest_contact, _ROUNDOFF_GAP) * smallest_open))
    is_contact = np.zeros(len(geo.i), dtype=bool)
    is_contact[order[:k]] = True
    ci, cj = geo.i[is_contact], geo.j[is_contact]
    rattler, kept = backbone(len(position), ci, cj, min_contacts=np.shape(position)[1] + 1)
    return ContactNetwork(
        contact_i=ci[kept],
        contact_j=cj[kept],
        rattler=rattler,
        gap_tolerance=tol,
        largest_contact_gap=largest_contact,
        smallest_open_gap=smallest_open,
    )


def maxwell_count(n_contacts: int, n_backbone: int, *, dim: int = 2) -> str:
    """Name the Maxwell count of a periodic packing in ``dim`` dimensions.

    Parameters
    ----------
    n_contacts : int
        Nc, backbone contacts.
    n_backbone : int
        M, backbone particles.
    dim : int
        2 (disks) or 3 (spheres).

    Returns
    -------
    str
        ``"jammed"`` for ``Nc = d(M - 1) + 1`` (isostatic at the jamming point: one
        state of self-stress; ``2M - 1`` in 2D), ``"paper"`` for ``Nc = d(M - 1)``
        (C plus the d centre-of-mass rows square), and otherwise a description such
        as ``"hyperstatic (+2)"`` or ``"hypostatic (-3)"`` relative to ``d(M - 1) + 1``.
    """
    excess = n_contacts - isostatic_contacts(n_backbone, dim=dim)
    if excess == 0:
        return "jammed"
    if excess == -1:
        return "paper"
    return f"hyperstatic (+{excess})" if excess > 0 else f"hypostatic ({excess})"


def isostatic_contacts(n_backbone: int, *, dim: int = 2) -> int:
    """``d(M - 1) + 1``: the contacts of M backbone particles at their jamming point in a
    periodic box (every degree of freedom but the d translations held, plus the one
    contact of the state of self-stress)."""
    if dim not in (2, 3):
        raise ValueError(f"packings are 2D or 3D, got dimension {dim}")
    return dim * (n_backbone - 1) + 1
