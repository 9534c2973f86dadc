"""The README's overview figure, drawn from a study by the code `study plot` runs.

Three panels: realisation 0 of the study's first shape, cut at its cut line; the
decay rates of the pessimistic basis at every shape (the paper's figure 6); the
slope chi against 1 / W (figure 7). The packing is regenerated from the study's own
spec and seed (or read from its cache), so the picture shows a packing of the study.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

__all__ = ["plot_overview", "save_overview"]


def _first_packing(ds, cache: Path | None):
    """Realisation 0 of the study's first shape, from ``cache`` or regenerated."""
    from .engine import study_tasks
    from .spec import parse_spec
    from .tasks import cached_packing

    spec = parse_spec(ds.attrs["spec"], source="the study's spec")
    with tempfile.TemporaryDirectory() as tmp:
        task = study_tasks(spec, cache=cache if cache is not None else tmp)[0]
        packing, _, _ = cached_packing(task)
    return packing


def plot_overview(ds, packing, *, axes=None):
    """Draw the overview's three panels.

    Parameters
    ----------
    ds : xarray.Dataset
        A study with the ``basis`` analysis (:func:`~transmissibility.study.open_study`).
    packing : Packing
        The packing of the first panel.
    axes : sequence of 3 matplotlib.axes.Axes, optional
        Where to draw (default: a new figure of three panels).

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (3,)
    """
    from packings import plot_packing
    from packings._support.style import subplots

    from .plot import plot_chi_against_inverse_width, plot_decay_rates_by_shape

    if axes is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(17.0, 4.4), layout="constrained")
        grid = fig.add_gridspec(1, 3, width_ratios=[1.25, 1.0, 1.0])
        axes = [fig.add_subplot(grid[0, k]) for k in range(3)]
    axes = subplots(axes)
    plot_packing(packing, ax=axes[0])
    # the cut line of every analysis: x = 0, the box's periodic edge
    axes[0].axvline(0.0, color="k", lw=4, zorder=5)
    title = axes[0].get_title(loc="left")
    axes[0].set_title(f"realisation 0, cut at $x = 0$ (black)\n{title}", loc="left")
    plot_decay_rates_by_shape(ds, ax=axes[1])
    plot_chi_against_inverse_width(ds, ax=axes[2])
    return axes


def save_overview(store, path, *, cache=None) -> Path:
    """Write the overview figure of a study, with its provenance in the PNG's metadata.

    Parameters
    ----------
    store : str or path-like
        The study (a zarr store or an exported netCDF file).
    path : str or path-like
        The PNG to write (atomically).
    cache : str or path-like, optional
        A packing cache that holds realisation 0 of the first shape; default: the
        packing is regenerated (about a second at N = 300).

    Returns
    -------
    Path
    """
    from ..figures import save_figure
    from .store import open_study

    ds = open_study(store)
    packing = _first_packing(ds, None if cache is None else Path(cache))
    axes = plot_overview(ds, packing)
    fig = axes[0].figure
    metadata = {
        "Title": "transmissibility overview",
        "Description": f"drawn from the study {ds.attrs.get('study', '')!s} ({Path(store).name})",
        "Software": f"transmissibility {packing.attrs.get('version_transmissibility', '')}",
        # what decided the packings of the study and of the first panel
        "protocol_fingerprint": str(ds.attrs.get("protocol_fingerprint", "")),
        "packing_protocol_fingerprint": str(packing.attrs.get("protocol_fingerprint", "")),
    }
    return save_figure(fig, path, dpi=150, metadata=metadata)
