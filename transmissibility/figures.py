"""Saving figures: atomically, and closing them (the application layer's job, not the plots')."""

from __future__ import annotations

import os
from pathlib import Path

from packings._support.style import DPI
from packings.io.files import atomic_path

__all__ = ["save_figure"]


def save_figure(
    fig, path: str | os.PathLike, *, dpi: int = DPI, metadata: dict | None = None
) -> Path:
    """Save a matplotlib figure (or the figure of an Axes, or of an array of Axes)
    atomically and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure or matplotlib.axes.Axes or array of Axes
    path : path-like
        The format follows the suffix (``.png``, ``.pdf``, ``.svg``).
    dpi : int
        Resolution of a raster format; default the house style's
        (:data:`packings._support.style.DPI`).
    metadata : dict, optional
        Text stored in the file (``savefig``'s ``metadata``: PNG text chunks, e.g. the
        provenance of what the figure shows).

    Returns
    -------
    Path
    """
    import matplotlib.pyplot as plt
    import numpy as np

    if not hasattr(fig, "savefig"):
        fig = np.ravel(fig)[0].figure
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight", metadata=metadata)
    finally:
        plt.close(fig)
    return Path(path)
