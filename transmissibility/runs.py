"""What each command computes and writes, callable from Python.

The ``transmissibility`` command line parses its arguments, calls one of these and
prints what it returns; the demo calls them too. Each writes its files
atomically (:func:`packings.io.files.atomic_path`); figures go through
:func:`transmissibility.figures.save_figure`, on whatever matplotlib backend the
caller chose (the command line chooses Agg)::

    run_modes, save_mode_figures         -- ``modes``: modes.nc, figures 4 to 6
    run_spectrum, save_spectrum_figures  -- ``spectrum``: spectrum.nc, its figure and table
    save_diagnosis_figures               -- ``diagnose``: the paper's figures 2 and 3
    run_theory                           -- ``theory``: fig_theory.png, theory_table.csv
    run_local, save_local_figures        -- ``cut``: cut.nc and the radial figures
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import xarray as xr

    from packings import Diagnosis, Network, Packing
    from transfer import CutSystem, DecaySpectrum, LocalAnalysis, ModeAnalysis

__all__ = [
    "DIAGNOSIS_FIGURES",
    "LOCAL_FIGURES",
    "MODE_FIGURES",
    "SPECTRUM_FILES",
    "THEORY_FILES",
    "SpectrumRun",
    "elastic_hole_reference",
    "run_local",
    "run_modes",
    "run_spectrum",
    "run_theory",
    "save_diagnosis_figures",
    "save_local_figures",
    "save_mode_figures",
    "save_spectrum_figures",
]

# the names of the files each writes into its directory (the CLI's help names them)
MODE_FIGURES = ("fig4_cut_mode.png", "fig5_basis_modes.png", "fig6_decay_rates.png")
SPECTRUM_FILES = ("fig_spectrum.png", "spectrum_table.csv")
DIAGNOSIS_FIGURES = ("frequency_density.png", "single_bond_ipr.png", "compression_scaling.png")
THEORY_FILES = ("fig_theory.png", "theory_table.csv")
LOCAL_FIGURES = (
    "local_cut.png",
    "radial_projection.png",
    "radial_spectrum.png",
    "localised_modes.png",
    "mode_decay.png",
    "annulus_counts.png",
)


def _modes_summary(ds: xr.Dataset) -> str:
    """One line of a ``modes.nc`` dataset: counts and its stored chi W, kappa_0 W, f(0) W."""
    names = ("chi_W", "chi_W_stderr", "kappa_0_W", "kappa_0_W_stderr", "f_mid_W")
    v = {name: float(ds[name]) for name in names}
    digits = int(ds["basis"].attrs.get("digits", 16)) if "basis" in ds else 16
    return (
        f"n_cut={ds.attrs['n_cut']} free modes={ds.attrs['n_free_modes']} "
        f"chi W={v['chi_W']:.3f}+-{v['chi_W_stderr']:.3f} "
        f"kappa_0 W={v['kappa_0_W']:.3f}+-{v['kappa_0_W_stderr']:.3f} "
        f"f(0) W={v['f_mid_W']:.3f}" + (f" (basis in {digits} digits)" if digits != 16 else "")
    )


def save_mode_figures(res: ModeAnalysis, *, out_dir: str | os.PathLike) -> list[Path]:
    """The paper's figures 4, 5 and 6 of a direct analysis, into a directory.

    Parameters
    ----------
    res : ModeAnalysis
        A direct analysis (:func:`transfer.analyze_modes`).
    out_dir : path-like
        The directory (created if missing).

    Returns
    -------
    list of Path
        The files written: ``fig4_cut_mode.png``, and, when ``res`` has a
        pessimistic basis, ``fig5_basis_modes.png`` and ``fig6_decay_rates.png``
        (:data:`MODE_FIGURES`).
    """
    from transfer.plot import plot_basis_modes, plot_cut_mode, plot_decay_rates

    from .figures import save_figure

    out = Path(out_dir)
    cut_mode, basis_modes, decay_rates = MODE_FIGURES
    paths = [save_figure(plot_cut_mode(res), out / cut_mode)]
    if res.basis is not None:
        paths.append(save_figure(plot_basis_modes(res), out / basis_modes))
        paths.append(save_figure(plot_decay_rates(res), out / decay_rates))
    return paths


def run_modes(
    packing: Packing | Network,
    *,
    out: str | os.PathLike,
    cut_x: float | None = None,
    solver: str = "sparse",
    precision: str | int = "double",
    out_dir: str | os.PathLike | None = None,
    call: str | None = None,
) -> tuple[str, ModeAnalysis]:
    """The direct method: analyse the cut packing, write ``modes.nc`` (and figures).

    Parameters
    ----------
    packing : Packing or Network
    out : path-like
        The modes file to write (netCDF-4).
    cut_x : float, optional
        The cut line x, in ``[0, Lx)`` (default 0).
    solver : {"sparse", "dense"}
        The free modes' linear algebra: one sparse LU or a dense SVD
        (:func:`transfer.free_modes`).
    precision : {"double", "auto"} or int
        The pessimistic basis's precision (:func:`transfer.basis_fits`).
    out_dir : path-like, optional
        Also write :func:`save_mode_figures` into this directory.
    call : str, optional
        The command line, for the file's provenance.

    Returns
    -------
    summary : str
        One line: the cut contacts n_cut, the free modes, the file's chi W, kappa_0 W
        and f(0) W.
    analysis : ModeAnalysis
        The analysis the file holds.
    """
    from packings import write_dataset
    from transfer import analyze_modes, modes_dataset

    res = analyze_modes(packing, cut_x=cut_x, solver=solver, precision=precision)
    ds = modes_dataset(res, call=call)
    write_dataset(ds, out)
    if out_dir is not None:
        save_mode_figures(res, out_dir=out_dir)
    return _modes_summary(ds), res


def run_local(
    packing: Packing | Network,
    geometry,
    *,
    out: str | os.PathLike,
    solver: str = "sparse",
    annulus_width: float | None = None,
    out_dir: str | os.PathLike | None = None,
    call: str | None = None,
) -> tuple[str, LocalAnalysis]:
    """A local cut's radial analysis: write ``cut.nc`` (and figures).

    Parameters
    ----------
    packing : Packing or Network
    geometry : transfer.Hole or transfer.CutBonds
        The cut.
    out : path-like
        The cut file to write (netCDF-4).
    solver : {"sparse", "dense"}
        The free modes' linear algebra (:func:`transfer.free_modes`).
    annulus_width : float, optional
        Width of the measures' annuli (default :data:`transfer.ANNULUS_WIDTH`).
    out_dir : path-like, optional
        Also write :func:`save_local_figures` into this directory.
    call : str, optional
        The command line, for the file's provenance.

    Returns
    -------
    summary : str
        One line (:meth:`transfer.LocalAnalysis.summary`).
    analysis : LocalAnalysis
    """
    from packings import write_dataset
    from transfer import ANNULUS_WIDTH, analyze_local, local_dataset

    width = ANNULUS_WIDTH if annulus_width is None else annulus_width
    res = analyze_local(packing, geometry, solver=solver, annulus_width=width)
    write_dataset(local_dataset(res, call=call), out)
    if out_dir is not None:
        save_local_figures(res, out_dir=out_dir)
    return res.summary(), res


# The elastic reference of a hole is a 2D medium (plane stress in the 2D Poisson ratio):
# near jamming the shear modulus vanishes against the bulk modulus and nu -> 1; the
# decay exponents, r^-(m-1) and r^-(m+1), do not depend on it, the mixing of the two does.
ELASTIC_NU = 0.9


def elastic_hole_reference(res: LocalAnalysis, *, nu: float = ELASTIC_NU) -> dict | None:
    """The elastic medium beside a measured hole: f(r) and the radial spectrum.

    Harmonics m = 0 .. m_max with ``2 + 4 m_max`` at least the measured free modes, the
    hole's radius R, the displacement clamped at half the box (the periodic far field's
    stand-in, :mod:`theory.hole`).

    Parameters
    ----------
    res : LocalAnalysis
    nu : float
        The 2D Poisson ratio (plane stress).

    Returns
    -------
    dict or None
        ``r`` (the measured annuli's mid-radii), ``f`` (per unit area) and ``sigma``
        (shape ``(n_annuli, 2 + 4 m_max)``, descending); None for cut bonds.
    """
    import numpy as np

    from theory import hole_projection, hole_transmission
    from transfer import Hole

    g = res.cut.geometry
    if not isinstance(g, Hole) or g.radius <= 0:
        return None
    r = res.profile.r
    R_out = 0.5 * float(res.cut.network.box_length.min())
    m_max = max(1, int(np.ceil((res.n_modes - 2) / 4)))
    common = dict(R=float(g.radius), m_max=m_max, R_out=R_out, nu=nu, plane="stress")
    sigma, _ = hole_transmission(r, **common).spectrum()
    return {"r": r, "f": hole_projection(r, **common), "sigma": sigma, "m_max": m_max}


def save_local_figures(res: LocalAnalysis, *, out_dir: str | os.PathLike) -> list[Path]:
    """The figures of a local cut (:data:`LOCAL_FIGURES`), into a directory.

    Parameters
    ----------
    res : LocalAnalysis
        From :func:`transfer.analyze_local`.
    out_dir : path-like
        The directory (created if missing).

    Returns
    -------
    list of Path
        The files written.
    """
    from transfer import radial_plot

    from .figures import save_figure

    out = Path(out_dir)
    elastic = elastic_hole_reference(res)
    draw = {
        "local_cut.png": radial_plot.plot_local_cut,
        "radial_projection.png": lambda r: radial_plot.plot_radial_projection(
            r, elastic=None if elastic is None else (elastic["r"], elastic["f"])
        ),
        "radial_spectrum.png": lambda r: radial_plot.plot_radial_spectrum(
            r, elastic=None if elastic is None else (elastic["r"], elastic["sigma"])
        ),
        "localised_modes.png": radial_plot.plot_localised_modes,
        "mode_decay.png": radial_plot.plot_mode_decay,
        "annulus_counts.png": radial_plot.plot_annulus_counts,
    }
    return [save_figure(draw[name](res), out / name) for name in LOCAL_FIGURES]


def _layers_line(spec: DecaySpectrum) -> str:
    """The layers a spectrum used, and which were defaults and from what."""
    a = spec.attrs
    used = f"end layer {a['end_layer']:.4g}"
    if "strip_width" in a:
        used += (
            f", shared layer {a['shared_layer']:.4g}, strip width {a['strip_width']:.4g} "
            f"({a['n_strips']} strips)"
        )
    return f"{spec.method} layers: {used}" + (
        f" ({a['layer_defaults']})" if a["layer_defaults"] else ""
    )


@dataclass(frozen=True)
class SpectrumRun:
    """What :func:`run_spectrum` computed and wrote.

    Attributes
    ----------
    cut : CutSystem
        The cut system the spectra are of.
    spectra : dict of str to DecaySpectrum
        By method, ``"strips"`` and/or ``"direct"``; each ``kappa`` has shape
        ``(n_transmitting,)``.
    dataset : xarray.Dataset
        The ``spectrum.nc`` dataset written (dim ``rank``).
    """

    cut: CutSystem
    spectra: dict[str, DecaySpectrum]
    dataset: xr.Dataset

    def lines(self) -> list[str]:
        """Per method: the partition of the free modes with kappa W, then the layers used."""
        W = self.cut.width
        text = []
        for name, spec in self.spectra.items():
            values = " ".join(f"{v * W:.3f}" for v in spec.kappa)
            text.append(
                f"{name}: {spec.n_transmitting} transmitting + {spec.n_finite} finite of "
                f"{spec.n_free_modes} free modes; kappa W = {values}"
            )
            text.append(_layers_line(spec))
        return text

    def warnings(self) -> list[str]:
        """Why some rates may be wrong (each method's own warning, a failed pairing)."""
        found = [spec.warning for spec in self.spectra.values() if spec.warning]
        pairing = self.dataset.attrs.get("pairing", "")
        if pairing.startswith("failed"):
            found.append(f"strips and direct not paired: {pairing}")
        return found


def run_spectrum(
    cut: CutSystem,
    *,
    out: str | os.PathLike,
    method: str = "strips",
    end_layer: float | None = None,
    shared_layer: float | None = None,
    strip_width: float | None = None,
    quotient: str = "translations",
    modes: ModeAnalysis | None = None,
    call: str | None = None,
) -> SpectrumRun:
    """Decay rates by the strip product, directly, or both; write ``spectrum.nc``.

    Parameters
    ----------
    cut : CutSystem
        The cut system (:func:`transfer.cut_packing`).
    out : path-like
        The spectrum file to write (netCDF-4). With both methods it holds the
        strips' rates beside the direct ones.
    method : {"strips", "direct", "both"}
    end_layer, shared_layer, strip_width : float, optional
        The layers (:func:`transfer.strip_decay_rates`; the direct method reads
        ``end_layer`` only); default from the cut system.
    quotient : {"translations", "finite", "layers"}
        What the end relation is taken modulo (``"layers"``: strips only).
    modes : ModeAnalysis, optional
        A direct analysis of the same cut, whose free modes the direct method
        reuses instead of computing them again.
    call : str, optional
        The command line, for the file's provenance.

    Returns
    -------
    SpectrumRun
    """
    from packings import write_dataset
    from transfer import direct_decay_rates, spectrum_dataset, strip_decay_rates

    if method not in ("strips", "direct", "both"):
        raise ValueError(f"method must be 'strips', 'direct' or 'both', got {method!r}")
    spectra = {}
    if method in ("strips", "both"):
        spectra["strips"] = strip_decay_rates(
            cut,
            end_layer=end_layer,
            strip_width=strip_width,
            shared_layer=shared_layer,
            quotient=quotient,
        )
    if method in ("direct", "both"):
        spectra["direct"] = direct_decay_rates(
            cut,
            end_layer=end_layer,
            quotient=quotient,
            free=None if modes is None else modes.free,
        )
    main_spec = spectra.get("strips") or spectra["direct"]
    ds = spectrum_dataset(main_spec, cut, call=call, direct=spectra.get("direct"))
    write_dataset(ds, out)
    return SpectrumRun(cut=cut, spectra=spectra, dataset=ds)


def save_spectrum_figures(
    cut: CutSystem,
    spectra: dict[str, DecaySpectrum],
    *,
    out_dir: str | os.PathLike,
    modes: ModeAnalysis | None = None,
) -> list[Path]:
    """The spectrum figure and table of decay spectra, into a directory.

    Parameters
    ----------
    cut : CutSystem
    spectra : dict of str to DecaySpectrum
        By method (:attr:`SpectrumRun.spectra`).
    out_dir : path-like
        The directory (created if missing).
    modes : ModeAnalysis, optional
        The direct analysis of ``cut``, whose basis rates the figure shows beside
        the spectra (default: computed, without its spectrum).

    Returns
    -------
    list of Path
        ``fig_spectrum.png`` and ``spectrum_table.csv`` (:data:`SPECTRUM_FILES`).
    """
    from packings import write_text
    from transfer import analyze_modes
    from transfer.plot import plot_spectrum, spectrum_table

    from .figures import save_figure

    out = Path(out_dir)
    figure, table = SPECTRUM_FILES
    if modes is None:
        modes = analyze_modes(cut.source, cut_x=cut.cut_x, spectrum=False)
    fig = save_figure(plot_spectrum(cut, spectra, modes=modes), out / figure)
    csv = write_text(out / table, spectrum_table(cut, spectra, modes=modes))
    return [fig, csv]


def save_diagnosis_figures(diagnosis: Diagnosis, *, out_dir: str | os.PathLike) -> list[Path]:
    """The paper's figures 2 and 3 of the uncut packing's checks, into a directory.

    Parameters
    ----------
    diagnosis : Diagnosis
        :func:`packings.diagnose_packing`.
    out_dir : path-like
        The directory (created if missing).

    Returns
    -------
    list of Path
        ``frequency_density.png``, ``single_bond_ipr.png`` and
        ``compression_scaling.png`` (:data:`DIAGNOSIS_FIGURES`).
    """
    from packings import plot_compression_scaling, plot_frequency_density, plot_single_bond_ipr

    from .figures import save_figure

    out = Path(out_dir)
    density, ipr, compression = DIAGNOSIS_FIGURES
    return [
        save_figure(plot_frequency_density(diagnosis.frequencies), out / density),
        save_figure(plot_single_bond_ipr(diagnosis.ipr), out / ipr),
        save_figure(plot_compression_scaling(diagnosis.compression), out / compression),
    ]


def run_theory(
    *,
    n_modes: Sequence[int],
    a: float,
    out_dir: str | os.PathLike,
    reference_csv: Sequence[str | os.PathLike] = (),
) -> str:
    """The projection-function theory's figure and table, with reference data overlaid.

    Parameters
    ----------
    n_modes : sequence of int
        The numbers of free modes of the curves and of the table's rows, each ``>= 1``.
    a : float
        The decay constant: mode p decays over ``W / (p a)``.
    out_dir : path-like
        The directory (created if missing) for ``fig_theory.png`` and
        ``theory_table.csv`` (:data:`THEORY_FILES`).
    reference_csv : sequence of path-like
        Reference CSV files (:mod:`theory.reference`): profiles are drawn on the
        profile panel, f(0) W against N on the mid-line panel.

    Returns
    -------
    str
        The table as aligned text, a line per reference file and the files written.

    Raises
    ------
    ValueError
        If ``n_modes`` is empty; :class:`theory.reference.ReferenceDataError` for
        a bad reference file.
    """
    from packings import write_text
    from theory import (
        MidlineData,
        ProfileData,
        format_theory_table,
        load_reference_csv,
        plot_theory,
        theory_table,
        theory_table_csv,
    )

    from .figures import save_figure

    if not n_modes:
        raise ValueError("need at least one number of modes")
    out = Path(out_dir)
    figure, table = THEORY_FILES
    refs = [load_reference_csv(p) for p in reference_csv]
    profiles = [r for r in refs if isinstance(r, ProfileData)]
    midlines = [r for r in refs if isinstance(r, MidlineData)]
    rows = theory_table(n_modes, a=a)
    ax = plot_theory(n_modes=n_modes, a=a, profiles=profiles, midlines=midlines)
    fig = save_figure(ax, out / figure)
    csv = write_text(out / table, theory_table_csv(rows, a=a))
    text = [format_theory_table(rows, a=a)]
    for r in refs:
        kind = "profile" if isinstance(r, ProfileData) else "f(0) W against N"
        text.append(f"reference: {r.label} ({kind}; source: {r.source})")
    text.append(f"wrote {fig} and {csv}")
    return "\n".join(text)
