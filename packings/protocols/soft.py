"""The soft jamming point by decompression, to start the growth LPs next to it.

After O'Hern, Silbert, Liu & Nagel (PRE 68, 011306, 2003): harmonic soft disks
relaxed above jamming keep a finite energy; below it FIRE drives it to zero.
Starting from a relaxed over-compressed packing, the box is dilated by a strain
``s`` and the packing relaxed again; the state is kept while it is still jammed
and the strain is reduced when it is not.

Two choices make this both correct and fast:

* **"Still jammed" means the energy follows the linear law** below, on an
  overlap network whose backbone (particles with d + 1 or more contacts, after
  rattlers are removed) holds at least half the disks, with
  FIRE relaxed to forces 1e-5 of the overlaps the law predicts. An unjammed
  packing then collapses to a far smaller energy. The earlier test, an energy
  per particle above ``(1e-3 s)^2`` after FIRE stopped at forces 1e-3 of the
  *previous* overlaps, is fooled near jamming, where an unjammed packing is
  slow to relax: at N = 4096 seed 0 it accepted a packing whose overlap
  network had no backbone at all (5625 overlapping pairs), and the LPs then
  had to jam it from scratch (50 LPs; at N = 16384, over a hundred).
* **The strain is aimed, not bisected**: for harmonic disks just above jamming
  ``sqrt(E / N)`` falls linearly with the strain to the jamming point, with a
  slope ``c ~ 1.2`` measured between successive jammed states. Each dilation
  aims at ``AIM`` of the estimated distance ``sqrt(E / N) / c``, so the
  distance falls ~10x per minimisation (and the aim is halved after an
  overshoot). FIRE's relaxation time grows towards jamming, so fewer, well
  aimed minimisations are what saves time.

The growth LPs of :func:`packings.protocols.slp.jam_slp` started at a distance below
1e-6 converge in a handful of steps (N = 4096 seed 0: 4 LPs from 6e-7, against
50 from the energy-threshold start). Going on to 1e-7 gives the same packing
after the same number of LPs, and its relaxation is the slowest of all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import backbone, isostatic_contacts
from ..geometry import near_pairs
from ..harmonic import minimize_harmonic

__all__ = ["SoftJammingPoint", "soft_jamming_point", "soft_network_excess"]

# Fraction of the estimated distance to the jamming point that one dilation aims
# at. N = 4096 seed 0: 0.75 took 7 minimisations, 0.9 took 4 and 0.97 took 3, in
# 2.4, 1 and 3 times the time of 0.9: the closer a dilation lands to jamming, the
# slower FIRE.
AIM = 0.9
# FIRE steps per aimed decompression. Jammed states near the jamming point relax
# slowly (up to ~1e6 steps at N = 16384); cut off earlier, the LPs start from a
# network too far from the jammed one and wander (N = 16384, seed 0: 42 LPs and
# 17 min with 2e5 steps, 7 LPs and 7.6 min with 1e6). Unjammed states relax in
# a few hundred steps, so the cap costs nothing where it is not needed.
_MAX_STEPS = 1_000_000
# FIRE's residual forces, in units of the overlaps expected after the dilation.
# The last state's contact network is where the LPs start: at 1e-3 the N = 4096
# seed 0 network missed 24 contacts and took 29 LPs, at 1e-5 it was isostatic
# and took 4. Relaxing loosely on the way and tightly only at the end is slower:
# the last relaxation then did not converge in 200000 steps.
_FORCE_TOL = 1e-5
# A relaxed state is jammed if sqrt(E / N) is at least this fraction of the
# linear law's prediction; unjammed ones fall to ~_FORCE_TOL of it.
_JAMMED_FRACTION = 0.1
# Give up approaching once the aim has been halved this far (6 overshoots in a row).
_MIN_AIM = AIM / 64
# Pairs closer than this fraction of the median overlap count as contacts of a
# relaxed soft packing (its weakest contacts sit within FIRE's residual of zero).
_RESOLVED = 0.05
# Verlet skin of the decompressions' FIRE. Near jamming the disks move far less
# than it between rebuilds, and pairs beyond the overlap add exactly zero, so a
# thinner skin changes no bit of the result and spares pair evaluations:
# 10 to 20 % faster per step than the default 0.3 at N = 16384.
_SKIN = 0.1


def _spatial_order(position: np.ndarray, radius: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Particles sorted by column of cells (one pair reach wide), then by the last
    coordinate (in 3D, columns along x and y).

    FIRE's pair loop reads and writes both disks of each pair; with the disks in
    random order those are random memory accesses. In this order neighbours sit
    close in memory too (N = 16384: 10 to 15 % faster per step).
    """
    wrapped = np.mod(position, box)
    column = np.floor(wrapped[:, :-1] / (2.0 * float(radius.max()) + _SKIN)).astype(np.int64)
    return np.lexsort((wrapped[:, -1], *column.T[::-1]))


@dataclass(frozen=True)
class SoftJammingPoint:
    """Outcome of :func:`soft_jamming_point`.

    Attributes
    ----------
    position : ndarray, shape (N, d)
    box : ndarray, shape (d,)
    energy_per_particle : float
        Of the last jammed state (0 if the start was not jammed).
    distance : float
        Its estimated strain above the soft jamming point, ``sqrt(E / N) / c``.
    slope : float
        The measured ``c = -d sqrt(E / N) / d strain``.
    excess : int
        Maxwell excess ``Nc - (d(M - 1) + 1)`` of its overlap network.
    n_minimisations, n_steps : int
        FIRE minimisations and their steps.
    converged : bool
        True if ``distance`` fell below ``distance_tol`` within ``max_minimisations``.
    """

    position: np.ndarray
    box: np.ndarray
    energy_per_particle: float
    distance: float
    slope: float
    excess: int
    n_minimisations: int
    n_steps: int
    converged: bool


def soft_network_excess(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray
) -> tuple[int, int, float]:
    """The contact network of a relaxed soft packing.

    Returns
    -------
    m : int
        Backbone size (0 if there is none).
    excess : int
        Its Maxwell excess ``Nc - (d(M - 1) + 1)`` (-1 without a backbone).
    overlap : float
        Median overlap of the overlapping pairs.
    """
    geo = near_pairs(position, radius, box, 0.0)
    if len(geo.gap) == 0:
        return 0, -1, 0.0
    overlap = float(np.median(-geo.gap))
    # the weakest contacts carry forces down to zero, and FIRE leaves them within
    # its residual force of touching, on either side: count pairs that close
    # within that residual
    near = near_pairs(position, radius, box, _RESOLVED * overlap)
    d = np.shape(position)[1]
    rattler, kept = backbone(len(radius), near.i, near.j, min_contacts=d + 1)
    m = int(np.count_nonzero(~rattler))
    if m == 0:
        return 0, -1, overlap
    return m, int(np.count_nonzero(kept)) - isostatic_contacts(m, dim=d), overlap


def soft_jamming_point(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    energy_per_particle: float,
    distance_tol: float = 1e-6,
    slope: float = 1.3,
    max_minimisations: int = 60,
) -> SoftJammingPoint:
    """Decompress a relaxed soft packing to just above its jamming point.

    Parameters
    ----------
    position : ndarray, shape (N, d)
        A relaxed (FIRE) packing of harmonic soft disks (d = 2) or spheres (d = 3).
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    energy_per_particle : float
        Its energy; zero means it is not jammed and is returned as it is.
    distance_tol : float
        Stop once the estimated strain above jamming is below this.
    slope : float
        Initial guess of ``c = -d sqrt(E / N) / d strain`` (measured afterwards).
    max_minimisations : int

    Returns
    -------
    SoftJammingPoint
    """
    n = len(radius)
    pos = np.array(position, dtype=float)
    box = np.array(box, dtype=float)
    energy = float(energy_per_particle)
    if energy <= 0.0:
        return SoftJammingPoint(pos, box, 0.0, 0.0, slope, -1, 0, 0, True)
    # the relaxations run on disks in spatial order; the result is returned in
    # the caller's order (every count here is invariant under the permutation)
    order = _spatial_order(pos, radius, box)
    unorder = np.empty_like(order)
    unorder[order] = np.arange(n)
    pos, radius = pos[order], np.asarray(radius)[order]
    _, excess, _ = soft_network_excess(pos, radius, box)
    aim, n_min, n_steps = AIM, 0, 0
    distance = np.sqrt(energy) / slope
    while distance >= distance_tol and n_min < max_minimisations and aim >= _MIN_AIM:
        s = aim * distance
        # sqrt(E / N) after the dilation if the packing stays jammed (the linear law)
        expected = slope * (distance - s)
        res = minimize_harmonic(
            pos * (1.0 + s),
            radius,
            box * (1.0 + s),
            force_tol=_FORCE_TOL * expected,
            step_tol=0.0,
            max_steps=_MAX_STEPS,
            skin=_SKIN,
        )
        n_min += 1
        n_steps += res.n_steps
        m, new_excess, _ = soft_network_excess(res.position, radius, box * (1.0 + s))
        # jammed: the energy follows the law (an unjammed packing relaxes to
        # forces below _FORCE_TOL of it) on a backbone of most of the disks.
        # FIRE need not have converged: unjammed packings relax within a few
        # hundred steps, while jammed ones at N = 16384 take up to 1.6e5.
        jammed = m >= n // 2 and np.sqrt(res.energy_per_particle) >= _JAMMED_FRACTION * expected
        if not jammed:
            aim *= 0.5
            continue
        measured = (np.sqrt(energy) - np.sqrt(res.energy_per_particle)) / s
        if measured > 0:
            slope = measured
        pos, box, excess = res.position, box * (1.0 + s), new_excess
        energy = res.energy_per_particle
        distance = np.sqrt(energy) / slope
        aim = min(AIM, 2.0 * aim)
    return SoftJammingPoint(
        pos[unorder], box, energy, distance, slope, excess, n_min, n_steps, distance < distance_tol
    )
