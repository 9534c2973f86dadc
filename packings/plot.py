"""Figures of a packing: disks, contact network, rattlers."""

from __future__ import annotations

import numpy as np

from .geometry import minimum_image
from .packing import Packing

__all__ = ["plot_packing"]


def plot_packing(packing: Packing, ax=None):
    """Draw the disks (rattlers in grey, marked x) and the backbone contacts.

    Parameters
    ----------
    packing : Packing
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure sized to the box).

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.collections import EllipseCollection, LineCollection

    lx, ly = packing.box_length
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6 * lx / max(lx, ly) + 1, 6 * ly / max(lx, ly)))
    pos, rad = packing.position, packing.radius
    colors = np.where(packing.rattler, "0.8", "tab:blue")
    # periodic images near the edges so disks crossing the box are drawn whole
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            ax.add_collection(
                EllipseCollection(
                    2 * rad,
                    2 * rad,
                    0,
                    units="xy",
                    offsets=pos + np.array([sx * lx, sy * ly]),
                    offset_transform=ax.transData,
                    facecolors=colors,
                    edgecolors="k",
                    linewidths=0.3,
                    alpha=0.6,
                )
            )
    d = minimum_image(pos[packing.contact_j] - pos[packing.contact_i], packing.box_length)
    seg = np.stack([pos[packing.contact_i], pos[packing.contact_i] + d], axis=1)
    ax.add_collection(LineCollection(seg, colors="tab:red", linewidths=0.8))
    ax.scatter(*pos[packing.rattler].T, marker="x", color="k", s=12, label="rattler")
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    ax.set_title(
        f"N = {packing.n_particles}, M = {packing.n_backbone}, Nc = {packing.n_contacts}, "
        f"phi = {packing.packing_fraction:.4f} ({packing.attrs.get('convention', '?')})",
        fontsize=9,
    )
    ax.legend(loc="upper right", fontsize=7)
    return ax
