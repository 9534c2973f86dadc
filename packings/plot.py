"""Figures of a packing: disks, contact network, rattlers."""

from __future__ import annotations

import numpy as np

from ._support.style import COLORS, length_label, place_legend, styled, subplots
from ._support.validation import require_2d
from .geometry import minimum_image
from .packing import Packing

__all__ = ["plot_packing"]

# the long side of a new packing picture, inches
_PICTURE_SIZE = 5.5


@styled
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
    require_2d(packing.dim, "plot_packing")
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.lines import Line2D

    lx, ly = packing.box_length
    scale = _PICTURE_SIZE / max(lx, ly)
    (ax,) = subplots(ax, legend_outside=True, panel=(lx * scale + 0.8, ly * scale + 0.6))
    pos, rad = packing.position, packing.radius
    colors = np.where(packing.rattler, "0.85", COLORS[5])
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
                    edgecolors="0.3",
                    linewidths=0.4,
                )
            )
    d = minimum_image(pos[packing.contact_j] - pos[packing.contact_i], packing.box_length)
    seg = np.stack([pos[packing.contact_i], pos[packing.contact_i] + d], axis=1)
    ax.add_collection(LineCollection(seg, colors=COLORS[1], linewidths=1.0))
    ax.scatter(*pos[packing.rattler].T, marker="x", color="k", s=18, linewidths=1.0)
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("$x$"))
    ax.set_ylabel(length_label("$y$"))
    ax.set_title(
        rf"$N = {packing.n_particles}$, $M = {packing.n_backbone}$, "
        rf"$N_c = {packing.n_contacts}$, $\phi = {packing.packing_fraction:.4f}$",
        loc="left",
    )
    # proxies: a legend of the collections themselves would show one ellipse each
    handles = [
        Line2D([], [], color=COLORS[1], lw=1.0, label="contact"),
        Line2D([], [], ls="", marker="o", mfc=COLORS[5], mec="0.3", ms=9, label="backbone disk"),
        Line2D([], [], ls="", marker="X", mfc="0.85", mec="k", ms=9, label="rattler"),
    ]
    convention = packing.attrs.get("convention", "?")
    place_legend(ax, outside=True, handles=handles, title=f"{convention} convention")
    return ax
