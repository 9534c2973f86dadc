"""A packing's vital signs: counts, gaps, overlaps, rigidity, provenance."""

from __future__ import annotations

import numpy as np

from .compatibility import compatibility_matrix
from .geometry import near_pairs
from .packing import Packing
from .rigidity import rigidity_report

__all__ = ["inspect_packing"]


def inspect_packing(packing: Packing) -> dict:
    """The quantities ``transmissibility inspect`` prints, as a dict.

    Parameters
    ----------
    packing : Packing

    Returns
    -------
    dict
        ``N``, ``M``, ``contacts`` and ``2M-1`` (the Maxwell count), the
        convention, the packing fraction, the smallest open gap and largest
        overlap among pairs within 1 of touching, the rattler count, the rank of
        C and its states of self-stress (where a dense SVD is cheap), the
        condition number, the smallest self-stress force, and the provenance
        attributes.
    """
    geo = near_pairs(packing.position, packing.radius, packing.box_length, 1.0)
    listed = set(zip(packing.contact_i.tolist(), packing.contact_j.tolist(), strict=True))
    open_mask = np.array(
        [(i, j) not in listed for i, j in zip(geo.i.tolist(), geo.j.tolist(), strict=True)],
        dtype=bool,
    )
    info = {
        "N": packing.n_particles,
        "M": packing.n_backbone,
        "contacts": packing.n_contacts,
        "2M-1": 2 * packing.n_backbone - 1,
        "convention": packing.attrs.get("convention"),
        "packing_fraction": packing.packing_fraction,
        "smallest_gap": float(geo.gap[open_mask].min()) if open_mask.any() else None,
        "largest_overlap": float(max(0.0, -geo.gap.min())) if len(geo.gap) else 0.0,
        "rattlers": int(packing.rattler.sum()),
    }
    C = compatibility_matrix(
        packing.position,
        packing.box_length,
        packing.contact_i,
        packing.contact_j,
        particles=packing.backbone,
    )
    rep = rigidity_report(C)  # rank only where a dense SVD is cheap (DENSE_LIMIT)
    info.update(
        rank_C=rep.rank,
        self_stress_states=rep.n_self_stress,
        condition_number=rep.condition_number,
        min_self_stress=rep.min_stress,
    )
    info["provenance"] = {
        k: v
        for k, v in packing.attrs.items()
        if k.startswith(("version_", "call", "seed", "protocol"))
    }
    return info
