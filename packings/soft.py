"""The soft jamming point by decompression bisection.

The protocol of O'Hern, Silbert, Liu & Nagel (PRE 68, 011306, 2003), used here
to start the growth LPs close to the hard-disk jamming point.

Harmonic soft disks relaxed above jamming keep a finite energy; below it FIRE
drives the energy to zero. Starting from a relaxed over-compressed packing, the
box is dilated by a strain ``s``; the relaxed state is kept while it is still
jammed and ``s`` is halved whenever it is not, until ``s`` is below a
tolerance. The result sits just above the soft jamming point with overlaps of
order ``s``: its contact network is the nearly isostatic network of the hard
jamming point nearby, which the growth LPs of :func:`packings.slp.jam_slp` then
reach in a few tens of steps, where starting from a strongly compressed packing
they wander through a long phase of small rearrangements ("creep").

"Still jammed" means an energy per particle above ``(JAMMED_OVERLAP * s)^2``:
a state jammed at strain ``s`` above the soft jamming point keeps overlaps
comparable to ``s``, while an unjammed one relaxes to zero energy (to
``~1e-20`` here, far below the threshold).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .harmonic import minimize_harmonic

__all__ = ["SoftJammingPoint", "soft_jamming_point"]

# A state is still jammed if its overlaps are at least this fraction of the strain.
JAMMED_OVERLAP = 1e-3


@dataclass(frozen=True)
class SoftJammingPoint:
    """Outcome of :func:`soft_jamming_point`.

    Attributes
    ----------
    position : ndarray, shape (N, 2)
    box : ndarray, shape (2,)
    energy_per_particle : float
        Of the last jammed state (0 if the start was not jammed).
    strain : float
        The last strain tried; the state is within about this of the soft jamming point.
    n_minimisations, n_steps : int
        FIRE minimisations and their steps.
    converged : bool
        True if the strain fell below ``strain_tol`` within ``max_minimisations``.
    """

    position: np.ndarray
    box: np.ndarray
    energy_per_particle: float
    strain: float
    n_minimisations: int
    n_steps: int
    converged: bool


def soft_jamming_point(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    energy_per_particle: float,
    strain0: float = 2e-3,
    strain_tol: float = 1e-8,
    max_minimisations: int = 200,
) -> SoftJammingPoint:
    """Decompress a relaxed soft-disk packing to just above its jamming point.

    Parameters
    ----------
    position : ndarray, shape (N, 2)
        A relaxed (FIRE) packing of harmonic soft disks.
    radius : ndarray, shape (N,)
    box : ndarray, shape (2,)
    energy_per_particle : float
        Its energy; zero means it is not jammed and is returned as it is.
    strain0, strain_tol : float
        First and smallest dilation strain.
    max_minimisations : int

    Returns
    -------
    SoftJammingPoint
    """
    pos = np.array(position, dtype=float)
    box = np.array(box, dtype=float)
    energy = float(energy_per_particle)
    s, n_min, n_steps = float(strain0), 0, 0
    if energy <= 0.0:
        return SoftJammingPoint(pos, box, 0.0, 0.0, 0, 0, True)
    while s >= strain_tol and n_min < max_minimisations:
        trial_box = box * (1.0 + s)
        # relax to forces well below the current overlaps (~sqrt(E)): enough to
        # tell a jammed state from one relaxing to zero energy
        res = minimize_harmonic(
            pos * (1.0 + s),
            radius,
            trial_box,
            force_tol=max(1e-3 * np.sqrt(energy), 1e-12),
            step_tol=0.0,
        )
        n_min += 1
        n_steps += res.n_steps
        if res.energy_per_particle > (JAMMED_OVERLAP * s) ** 2:
            pos, box, energy = res.position, trial_box, res.energy_per_particle
        else:
            s /= 2.0
    return SoftJammingPoint(pos, box, energy, s, n_min, n_steps, s < strain_tol)
