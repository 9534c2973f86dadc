"""Bond-orientational order: is a packing amorphous, or has it begun to crystallise?

The global order parameter of Steinhardt, Nelson & Ronchetti (PRB 28, 784, 1983) over
the contact bonds. In 3D,

    Q_l = sqrt( 4 pi / (2l + 1) sum_m |<Y_lm(u_b)>|^2 ),

the average over the bonds' unit vectors ``u_b``; in 2D its analogue
``psi_l = |<exp(i l theta_b)>|``. Both are 1 for a perfect triangular lattice (2D,
l = 6) and 0.5745 for face-centred cubic (3D, l = 6; hcp 0.4848, bcc 0.5106), while for
``B`` bonds of independent random directions ``<Q_l^2> = <psi_l^2> = 1/B``: an
amorphous packing has ``Q_6`` of order ``1/sqrt(B)``.
"""

from __future__ import annotations

import numpy as np

from .geometry import pair_geometry
from .packing import Packing

__all__ = ["bond_order"]


def bond_order(packing: Packing, *, l: int = 6) -> float:
    """Global bond-orientational order ``Q_l`` (3D) or ``psi_l`` (2D) of the contacts.

    Parameters
    ----------
    packing : Packing
        Disks or spheres with their backbone contacts.
    l : int
        Angular order, ``l >= 1`` (6: hexagonal, fcc, hcp, icosahedral order).

    Returns
    -------
    float
        In ``[0, 1]``; of order ``1/sqrt(Nc)`` for an amorphous packing.
    """
    if not (isinstance(l, int | np.integer) and l >= 1):
        raise ValueError(f"l must be a positive integer, got {l!r}")
    if packing.n_contacts == 0:
        raise ValueError("the packing has no contacts: its bond order is undefined")
    u = pair_geometry(
        packing.position, packing.radius, packing.box_length, packing.contact_i, packing.contact_j
    ).unit
    if packing.dim == 2:
        return float(abs(np.mean(np.exp(1j * l * np.arctan2(u[:, 1], u[:, 0])))))
    from scipy.special import sph_harm_y

    theta = np.arccos(np.clip(u[:, 2], -1.0, 1.0))
    phi = np.arctan2(u[:, 1], u[:, 0])
    m = np.arange(-l, l + 1)[:, None]
    q = np.mean(sph_harm_y(l, m, theta[None], phi[None]), axis=1)
    return float(np.sqrt(4.0 * np.pi / (2 * l + 1) * np.sum(np.abs(q) ** 2)))
