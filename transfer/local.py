"""A local cut's whole analysis: cut, free modes, radial measures, counts, and their file.

:func:`analyze_local` runs, for a hole or a few cut bonds (:mod:`transfer.cut`), the
sparse free modes (:mod:`transfer.free_modes`) and every radial measure of
:mod:`transfer.radial`; :func:`local_dataset` is the ``cut.nc`` file of the CLI's
``cut`` command and of a study's local task. Nothing is dense over the whole system:
the modes are one sparse LU and a thin QR, the measures are per annulus.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from packings import Packing
from packings.networks.network import Network
from packings.provenance import provenance

from .cut import CutBonds, CutSystem, Hole, cut_system
from .free_modes import FreeModes, free_modes
from .radial import (
    ANNULUS_WIDTH,
    AnnulusCounts,
    LocalisedBasis,
    RadialProfile,
    RadialSpectrum,
    annuli,
    annulus_counts,
    localised_basis,
    radial_profile,
    radial_spectrum,
    rim_harmonics,
)

__all__ = ["COUNT_WIDTH", "LocalAnalysis", "analyze_local", "local_dataset"]

# The annuli of the free-mode count are as wide as the strip product's strips by
# default (three shared layers, 3 x (longest contact + 1) ~ 9): the strip argument's units.
COUNT_WIDTH = 9.0


@dataclass(frozen=True)
class LocalAnalysis:
    """Everything :func:`analyze_local` computed.

    Attributes
    ----------
    cut : CutSystem
    free : FreeModes
    edges : ndarray, shape (n_annuli + 1,)
        The measures' annuli.
    profile : RadialProfile
        f(r), and the intensity of each mode of ``basis`` (``profile.mode``).
    spectrum : RadialSpectrum
    basis : LocalisedBasis
    rim_power : ndarray, shape (m_max + 1, n_modes)
        The basis modes' angular power on the rim by harmonic m.
    counts : AnnulusCounts
    """

    cut: CutSystem
    free: FreeModes
    edges: np.ndarray
    profile: RadialProfile
    spectrum: RadialSpectrum
    basis: LocalisedBasis
    rim_power: np.ndarray
    counts: AnnulusCounts

    @property
    def n_modes(self) -> int:
        return self.free.n_modes

    def summary(self) -> str:
        """One line: the cut, the counts, the decay of f(r) over the annuli."""
        c = self.cut
        f = self.profile.f
        far = f[-1] / f[0] if len(f) > 1 and f[0] > 0 else float("nan")
        return (
            f"{c.geometry.describe()}: {c.n_removed} particles removed ({c.n_pruned} from "
            f"the rim, {c.n_local_modes} local modes), {c.n_cut} bonds cut, "
            f"{self.n_modes} free modes; f(r) falls by {far:.3g} from r = "
            f"{self.profile.r[0]:.3g} to {self.profile.r[-1]:.3g}"
        )


def analyze_local(
    packing: Packing | Network | CutSystem,
    geometry: Hole | CutBonds | None = None,
    *,
    solver: str = "sparse",
    annulus_width: float = ANNULUS_WIDTH,
    count_width: float = COUNT_WIDTH,
    r_far: float | None = None,
    r_max: float | None = None,
) -> LocalAnalysis:
    """Cut a hole or a few bonds and measure the free modes against r.

    Parameters
    ----------
    packing : Packing, Network or CutSystem
        What to cut, or a local cut already made (then ``geometry`` is ignored).
    geometry : Hole or CutBonds
    solver : {"sparse", "dense"}
        The free modes' linear algebra (:func:`transfer.free_modes`).
    annulus_width : float
        Width of the measures' annuli, in largest radii.
    count_width : float
        Width of the annuli whose own free modes are counted.
    r_far : float, optional
        The localised basis minimises intensity beyond this radius (default: halfway
        from the inner radius to ``r_max``).
    r_max : float, optional
        The annuli's outer edge (default: half the box's shorter side).

    Returns
    -------
    LocalAnalysis
    """
    cut = packing if isinstance(packing, CutSystem) else cut_system(packing, geometry)
    cut.require_local("the radial analysis")
    free = free_modes(cut, solver=solver)
    edges = annuli(cut, width=annulus_width, r_max=r_max)
    if r_far is None:
        r_far = 0.5 * (edges[0] + edges[-1])
    basis = localised_basis(cut, free.Z, r_far=r_far)
    profile = radial_profile(cut, basis.Z, edges=edges)
    return LocalAnalysis(
        cut=cut,
        free=free,
        edges=edges,
        profile=profile,
        spectrum=radial_spectrum(cut, free.Z, edges=edges),
        basis=basis,
        rim_power=rim_harmonics(cut, basis.Z),
        counts=annulus_counts(cut, edges=_count_edges(edges, count_width), whole=free.n_modes),
    )


def _count_edges(edges: np.ndarray, width: float) -> np.ndarray:
    """The counted annuli: ``width`` wide from the measures' first edge (none if too wide)."""
    n = int(np.floor((edges[-1] - edges[0]) / width + 1e-9))
    return edges[0] + width * np.arange(n + 1)


def _geometry_attrs(cut: CutSystem) -> dict:
    g = cut.geometry
    attrs = {
        "geometry": g.kind,
        "geometry_description": g.describe(),
        "centre_x": float(cut.centre[0]),
        "centre_y": float(cut.centre[1]),
    }
    if isinstance(g, Hole):
        attrs["hole_radius"] = float(g.radius)
    else:
        attrs["cut_bonds"] = np.asarray(cut.cut, dtype=np.int64)
    return attrs


def local_dataset(result: LocalAnalysis, *, call: str | None = None):
    """The ``cut.nc`` dataset of a local cut.

    Dims ``annulus`` (coord ``r``), ``rank`` (the radial spectrum's index), ``mode``
    (the localised basis, most localised first), ``harmonic`` (m) and
    ``count_annulus`` (coord ``count_r``). The counts are attributes: the Maxwell count
    ``2M - N_kept - 2`` of the cut system against the free modes found
    (``n_free_modes``), the removed, pruned and local modes.

    Parameters
    ----------
    result : LocalAnalysis
    call : str, optional
        The command line or call, for the provenance.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    cut, free, prof, spec, basis = (
        result.cut,
        result.free,
        result.profile,
        result.spectrum,
        result.basis,
    )
    cnt = result.counts
    length = {"units": "largest radius"}
    per_area = {"units": "1 / largest radius^2"}
    ds = xr.Dataset(
        {
            "f": ("annulus", prof.f, {"long_name": "radial projection function f(r)", **per_area}),
            "n_particles": ("annulus", prof.n_particles, {"long_name": "particles per annulus"}),
            "area": (
                "annulus",
                prof.area,
                {"long_name": "annulus area", "units": "largest radius^2"},
            ),
            "sigma": (
                ("annulus", "rank"),
                spec.sigma,
                {
                    "long_name": "radial transmission spectrum: singular values of the map "
                    "from the rim's displacements to the annulus' (RMS per particle)",
                    "units": "1",
                },
            ),
            "intensity": (
                ("annulus", "mode"),
                prof.mode,
                {"long_name": "intensity of each localised-basis mode", **per_area},
            ),
            "far_intensity": (
                "mode",
                basis.far_intensity,
                {"long_name": f"intensity beyond r = {basis.r_far:.4g}"},
            ),
            "harmonic_of_mode": (
                "mode",
                basis.harmonic,
                {"long_name": "dominant angular harmonic m on the rim"},
            ),
            "rim_power": (
                ("harmonic", "mode"),
                result.rim_power,
                {"long_name": "angular power on the rim by harmonic m (sums to 1)"},
            ),
            "count_particles": ("count_annulus", cnt.n_particles),
            "count_bonds": ("count_annulus", cnt.n_bonds),
            "count_free": (
                "count_annulus",
                cnt.free,
                {"long_name": "free modes of the annulus cut out on its own (2M - N - 3)"},
            ),
        },
        coords={
            "r": ("annulus", prof.r, {"long_name": "annulus mid-radius", **length}),
            "rank": np.arange(spec.sigma.shape[1]),
            "mode": np.arange(basis.Z.shape[1]),
            "harmonic": np.arange(result.rim_power.shape[0]),
            "count_r": (
                "count_annulus",
                0.5 * (cnt.edges[1:] + cnt.edges[:-1]),
                {"long_name": "count annulus mid-radius", **length},
            ),
        },
    )
    ds.attrs = {
        **_geometry_attrs(cut),
        "n_cut": cut.n_cut,
        "n_particles_kept": cut.n_backbone,
        "n_bonds_kept": len(cut.kept),
        "maxwell_free": 2 * cut.n_backbone - len(cut.kept) - 2,
        "n_free_modes": free.n_modes,
        "n_self_stress": free.n_self_stress,
        "n_removed": cut.n_removed,
        "n_pruned": cut.n_pruned,
        "n_local_modes": cut.n_local_modes,
        "n_rim": spec.n_rim,
        "rim_cond": spec.rim_cond,
        "annulus_width": float(np.diff(result.edges[:2])[0]),
        "count_width": float(cnt.edges[1] - cnt.edges[0]) if len(cnt.edges) > 1 else np.nan,
        "r_far": basis.r_far,
        "f_outside": prof.outside,
        "free_mode_solver": free.solver,
        "free_mode_gap": free.gap,
        "free_mode_cond": free.cond,
        "box_x": float(cut.network.box_length[0]),
        "box_y": float(cut.network.box_length[1]),
        "packing_seed": int(cut.network.attrs.get("seed", -1)),
        "packing_protocol": str(cut.network.attrs.get("protocol", "")),
        "packing_convention": str(cut.network.attrs.get("convention", "")),
        **provenance(call),
    }
    return ds
