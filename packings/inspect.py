"""A packing's vital signs: counts, gaps, overlaps, rigidity, provenance."""

from __future__ import annotations

import sys

import numpy as np

from ._support.progress import progress_bar
from .compatibility import compatibility_matrix
from .contacts import maxwell_count
from .geometry import near_pairs
from .packing import Packing
from .rigidity import rigidity_report, self_stress

__all__ = ["inspect_packing"]

# Pairs within this gap of touching are searched for the smallest open gap and the
# largest overlap (in units of the radii, which lie in [0.5, 1]).
_GAP_REACH = 1.0
# What the progress bar names: the cheap stages, then the dense SVDs of `conditioning`.
_STAGES = ("counts and gaps", "rank and conditioning (dense SVDs)")


def inspect_packing(
    packing: Packing, *, conditioning: bool = False, progress: bool | None = None
) -> dict:
    """The quantities ``transmissibility inspect`` prints, as a dict.

    By default only what is cheap at any size: the counts, the Maxwell count,
    the gaps and overlaps, and the self-stress of a jammed packing (one sparse
    LU; a hundredth of a second at N = 1024). The rank of C and the condition
    number need dense SVDs of C (dM x dM) up to ``DENSE_LIMIT`` degrees of
    freedom, seconds at N = 1024, and are computed with ``conditioning=True``.

    Parameters
    ----------
    packing : Packing
    conditioning : bool
        Also the rank of C, its states of self-stress and zero modes (its null space,
        the translations included), and the condition number
        (:func:`~packings.rigidity.rigidity_report`).
    progress : bool, optional
        Show a progress bar over the stages (default: when stderr is a terminal
        and ``conditioning`` is set; the default stages take well under a second).

    Returns
    -------
    dict
        ``n_particles``, ``n_backbone`` (M), ``n_contacts`` (Nc), ``n_rattlers`` and
        ``dim`` (d, 2 or 3); ``maxwell`` (``dM - Nc``: d - 1 at the jamming point) and
        ``maxwell_count`` (its name, :func:`~packings.contacts.maxwell_count`);
        the ``convention`` the file was made in; ``packing_fraction``;
        ``smallest_open_gap`` and ``largest_overlap`` among the pairs within 1
        of touching; ``min_stress`` and ``max_stress``, the extreme components
        of the unit self-stress (None unless ``Nc = d(M - 1) + 1``). With
        ``conditioning``: ``rank``, ``n_self_stress`` and ``n_zero_modes``
        (None above ``DENSE_LIMIT``) and ``condition_number``. Then
        ``provenance``, a dict of the file's version, call, seed and protocol
        attributes.
    """
    if progress is None:
        progress = conditioning and sys.stderr.isatty()
    bar = _stage_bar(conditioning) if progress else None
    info = {**_counts(packing), **_gaps(packing)}
    C = compatibility_matrix(
        packing.position,
        packing.box_length,
        packing.contact_i,
        packing.contact_j,
        particles=packing.backbone,
    )
    if conditioning:
        if bar is not None:
            bar.update()
            bar.set_postfix_str(_STAGES[1])
        rep = rigidity_report(C, dim=packing.dim)
        info.update(
            min_stress=rep.min_stress,
            max_stress=rep.max_stress,
            rank=rep.rank,
            n_self_stress=rep.n_self_stress,
            n_zero_modes=rep.n_zero_modes,
            condition_number=rep.condition_number,
        )
    elif maxwell_count(packing.n_contacts, packing.n_backbone, dim=packing.dim) == "jammed":
        sigma = self_stress(C, dim=packing.dim)  # the same solve as rigidity_report's
        info.update(min_stress=float(sigma.min()), max_stress=float(sigma.max()))
    else:
        info.update(min_stress=None, max_stress=None)
    if bar is not None:
        bar.update()
        bar.close()
    info["provenance"] = {
        k: v.item() if isinstance(v, np.generic) else v  # numpy scalars as JSON numbers
        for k, v in packing.attrs.items()
        if k.startswith(("version_", "call", "seed", "protocol"))
    }
    return info


def _counts(packing: Packing) -> dict:
    """Counts and the Maxwell count, by the names of :class:`Packing`."""
    nc, m, d = packing.n_contacts, packing.n_backbone, packing.dim
    return {
        "n_particles": packing.n_particles,
        "n_backbone": m,
        "n_contacts": nc,
        "n_rattlers": int(packing.rattler.sum()),
        "dim": d,
        "maxwell": d * m - nc,
        "maxwell_count": maxwell_count(nc, m, dim=d),
        "convention": packing.attrs.get("convention"),
        "packing_fraction": packing.packing_fraction,
    }


def _gaps(packing: Packing) -> dict:
    """Smallest gap among pairs that are not contacts, largest overlap among all pairs."""
    geo = near_pairs(packing.position, packing.radius, packing.box_length, _GAP_REACH)
    n = packing.n_particles
    # each pair as one integer, smaller index first, to find the open ones at once
    listed = np.minimum(packing.contact_i, packing.contact_j) * n + np.maximum(
        packing.contact_i, packing.contact_j
    )
    near = np.minimum(geo.i, geo.j) * n + np.maximum(geo.i, geo.j)
    open_mask = ~np.isin(near, listed)
    return {
        "smallest_open_gap": float(geo.gap[open_mask].min()) if open_mask.any() else None,
        "largest_overlap": float(max(0.0, -geo.gap.min())) if len(geo.gap) else 0.0,
    }


def _stage_bar(conditioning: bool):
    """A progress bar over the stages, on stderr (tqdm)."""
    bar = progress_bar(progress=True, total=1 + conditioning, desc="inspect", unit="stage")
    bar.set_postfix_str(_STAGES[0])
    return bar
