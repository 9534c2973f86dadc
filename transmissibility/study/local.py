"""A study's local cuts: the holes and cut bonds of its ``[geometry]`` table, per realisation.

One task cuts every hole (at the box centre) and every set of cut bonds (on a line along x
through the centre) out of its packing and runs :func:`transfer.analyze_local` on each.
The store keeps them on axes of their own (``hole_radius``; ``bonds_k`` and
``bonds_separation``) and on one common grid of annuli, ``r_bin``, the multiples of the
annulus width from 0 to the largest half box of the grid, so that profiles of different
holes, sizes and realisations line up (annuli a realisation does not reach are NaN).
"""

from __future__ import annotations

import math

import numpy as np

from .spec import LocalCuts, StudySpec

__all__ = ["LOCAL_VARIABLES", "analyse_local_cuts", "local_coords", "local_layout"]

# name: (extra dims, dtype, fill, long_name, units)
_PER_AREA = "1 / largest radius^2"
LOCAL_VARIABLES = {
    "hole_f": (("hole_radius", "r_bin"), "float64", np.nan, "f(r), per unit area", _PER_AREA),
    "hole_particles": (("hole_radius", "r_bin"), "int32", -1, "particles per annulus", ""),
    "hole_sigma": (
        ("hole_radius", "r_bin", "hole_rank"),
        "float64",
        np.nan,
        "radial transmission spectrum, rim to annulus (RMS per particle), descending",
        "1",
    ),
    "hole_intensity": (
        ("hole_radius", "r_bin", "hole_rank"),
        "float64",
        np.nan,
        "intensity of each localised-basis mode (most localised first)",
        _PER_AREA,
    ),
    "hole_far_intensity": (
        ("hole_radius", "hole_rank"),
        "float64",
        np.nan,
        "a localised-basis mode's intensity beyond hole_r_far",
        "1",
    ),
    "hole_harmonic": (
        ("hole_radius", "hole_rank"),
        "int16",
        -1,
        "dominant rim harmonic m of a localised-basis mode",
        "",
    ),
    "hole_count_free": (
        ("hole_radius", "count_bin"),
        "int32",
        -1,
        "free modes of an annulus cut out on its own (2M - N - 3)",
        "",
    ),
    "hole_count_r": (
        ("hole_radius", "count_bin"),
        "float64",
        np.nan,
        "mid-radius of the counted annulus",
        "largest radius",
    ),
    "hole_n_free_modes": (("hole_radius",), "int32", -1, "free modes of the cut system", ""),
    "hole_maxwell_free": (("hole_radius",), "int32", -1, "2M - N_kept - 2 (Maxwell)", ""),
    "hole_n_removed": (("hole_radius",), "int32", -1, "particles removed (hole and rim)", ""),
    "hole_n_pruned": (("hole_radius",), "int32", -1, "rim particles with < 2 bonds removed", ""),
    "hole_n_local_modes": (("hole_radius",), "int32", -1, "free modes the rim took", ""),
    "hole_n_cut": (("hole_radius",), "int32", -1, "bonds cut", ""),
    "hole_n_rim": (("hole_radius",), "int32", -1, "particles that lost a bond", ""),
    "hole_rim_cond": (("hole_radius",), "float64", np.nan, "condition of the rim map", "1"),
    "hole_gap": (("hole_radius",), "float64", np.nan, "singular-value gap of the count", "1"),
    "hole_r_far": (
        ("hole_radius",),
        "float64",
        np.nan,
        "radius beyond which the localised basis minimises intensity",
        "largest radius",
    ),
    "bonds_f": (
        ("bonds_k", "bonds_separation", "r_bin"),
        "float64",
        np.nan,
        "f(r) about the cut bonds, per unit area",
        _PER_AREA,
    ),
    "bonds_intensity": (
        ("bonds_k", "bonds_separation", "r_bin"),
        "float64",
        np.nan,
        "intensity of the most localised free mode about the cut bonds",
        _PER_AREA,
    ),
    "bonds_far_intensity": (
        ("bonds_k", "bonds_separation"),
        "float64",
        np.nan,
        "the most localised mode's intensity beyond its r_far",
        "1",
    ),
    "bonds_n_free_modes": (("bonds_k", "bonds_separation"), "int32", -1, "free modes", ""),
    "bonds_spacing": (
        ("bonds_k", "bonds_separation"),
        "float64",
        np.nan,
        "mean distance between neighbouring cut bonds' midpoints",
        "largest radius",
    ),
    "bonds_refused": (
        ("bonds_k", "bonds_separation"),
        "int8",
        -1,
        "1 if the bonds nearest the points would free a particle (refused), else 0",
        "",
    ),
}


def _half_box(spec: StudySpec) -> float:
    return max(0.5 * min(spec.box(w, d)) for w in spec.width for d in spec.depth)


def local_sizes(spec: StudySpec) -> dict[str, int]:
    """Lengths of the local axes: the r grid, counted annuli and the modes' rank.

    A hole of radius R leaves about 2.7 R free modes (measured at N = 4096 to 16384,
    R = 4 to 16); the rank axis allows 4 R + 20.
    """
    from transfer import COUNT_WIDTH

    g = spec.geometry
    half = _half_box(spec)
    return {
        "r_bin": math.floor(half / g.annulus_width),
        "count_bin": math.ceil(half / COUNT_WIDTH),
        "hole_rank": int(4 * max(g.hole_radius, default=0.0) + 20),
    }


def local_layout(spec: StudySpec) -> dict:
    """The local variables of a spec's store (its analyses' only): name -> layout."""
    on = {a for a, v in spec.analyses.items() if v}
    prefix = {"hole": "hole_", "cut_bonds": "bonds_"}
    return {
        name: layout
        for name, layout in LOCAL_VARIABLES.items()
        if any(name.startswith(prefix[a]) for a in on & set(prefix))
    }


def local_coords(spec: StudySpec) -> dict:
    """Coordinates of the local axes."""
    g = spec.geometry
    sizes = local_sizes(spec)
    w = g.annulus_width
    length = {"units": "largest radius"}
    return {
        "hole_radius": ("hole_radius", np.array(g.hole_radius), {"long_name": "R", **length}),
        "bonds_k": ("bonds_k", np.array(g.bonds_k, dtype=np.int64), {"long_name": "bonds cut"}),
        "bonds_separation": (
            "bonds_separation",
            np.array(g.bonds_separation),
            {"long_name": "distance s between the cut points", **length},
        ),
        "r_bin": (
            "r_bin",
            w * (np.arange(sizes["r_bin"]) + 0.5),
            {"long_name": "annulus mid-radius", "annulus_width": w, **length},
        ),
        "count_bin": ("count_bin", np.arange(sizes["count_bin"])),
        "hole_rank": ("hole_rank", np.arange(sizes["hole_rank"])),
    }


def _on_grid(values: np.ndarray, res, width: float) -> tuple[np.ndarray, slice]:
    """Where a result's annuli sit on the common r grid."""
    first = round(res.edges[0] / width)
    n = len(res.edges) - 1
    if first + n > values.shape[-1]:
        raise ValueError(f"{first + n} annuli exceed the store's r grid of {values.shape[-1]}")
    return slice(first, first + n)


def _put_hole(values: dict, i: int, res, width: float) -> None:
    at = _on_grid(values["hole_f"], res, width)
    n = res.n_modes
    if n > values["hole_far_intensity"].shape[-1]:
        raise ValueError(f"{n} free modes exceed the store's rank axis")
    values["hole_f"][i, at] = res.profile.f
    values["hole_particles"][i, at] = res.profile.n_particles
    values["hole_sigma"][i, at, :n] = res.spectrum.sigma
    values["hole_intensity"][i, at, :n] = res.profile.mode
    values["hole_far_intensity"][i, :n] = res.basis.far_intensity
    values["hole_harmonic"][i, :n] = res.basis.harmonic
    c = res.counts
    k = min(len(c.free), values["hole_count_free"].shape[-1])
    values["hole_count_free"][i, :k] = c.free[:k]
    values["hole_count_r"][i, :k] = 0.5 * (c.edges[1:] + c.edges[:-1])[:k]
    cut = res.cut
    values["hole_n_free_modes"][i] = n
    values["hole_maxwell_free"][i] = 2 * cut.n_backbone - len(cut.kept) - 2
    values["hole_n_removed"][i] = cut.n_removed
    values["hole_n_pruned"][i] = cut.n_pruned
    values["hole_n_local_modes"][i] = cut.n_local_modes
    values["hole_n_cut"][i] = cut.n_cut
    values["hole_n_rim"][i] = res.spectrum.n_rim
    values["hole_rim_cond"][i] = res.spectrum.rim_cond
    values["hole_gap"][i] = res.free.gap
    values["hole_r_far"][i] = res.basis.r_far


def _put_bonds(values: dict, at: tuple, res, width: float) -> None:
    r = _on_grid(values["bonds_f"], res, width)
    values["bonds_f"][(*at, r)] = res.profile.f
    values["bonds_intensity"][(*at, r)] = res.profile.mode[:, 0]
    values["bonds_far_intensity"][at] = res.basis.far_intensity[0]
    values["bonds_n_free_modes"][at] = res.n_modes
    net, cut = res.cut.network, res.cut
    mid = net.position[net.bond_i[cut.cut]] + 0.5 * net.bond_vectors(cut.cut)
    d = np.diff(mid[np.argsort(mid[:, 0])], axis=0)
    d -= net.box_length * np.round(d / net.box_length)
    values["bonds_spacing"][at] = float(np.hypot(*d.T).mean()) if len(d) else np.nan
    values["bonds_refused"][at] = 0


def analyse_local_cuts(geometry: LocalCuts | None, todo: set, packing, values: dict) -> None:
    """Every hole and cut-bond set of ``geometry`` that ``todo`` switches on, into ``values``.

    Parameters
    ----------
    geometry : LocalCuts or None
    todo : set of str
        The analyses switched on.
    packing : Packing or Network
    values : dict of str to ndarray
        One realisation's record, filled in place.
    """
    from packings.networks.network import as_network
    from transfer import CutBonds, CutError, Hole, analyze_local

    if geometry is None:
        return
    w = geometry.annulus_width
    net = as_network(packing)
    centre = tuple(0.5 * net.box_length)
    r_max = w * values["hole_f" if "hole" in todo else "bonds_f"].shape[-1]
    r_max = min(r_max, w * math.floor(0.5 * float(net.box_length.min()) / w))
    if "hole" in todo:
        for i, R in enumerate(geometry.hole_radius):
            res = analyze_local(packing, Hole(R), annulus_width=w, r_max=r_max)
            _put_hole(values, i, res, w)
    if "cut_bonds" in todo:
        for i, k in enumerate(geometry.bonds_k):
            for j, s in enumerate(geometry.bonds_separation):
                cut = CutBonds.along_line(k, separation=s, centre=centre)
                try:
                    res = analyze_local(packing, cut, annulus_width=w, r_max=r_max)
                except CutError:
                    # the bonds nearest the points would free a particle: recorded, and
                    # the other sets go on (the count of refusals is in the store)
                    values["bonds_refused"][i, j] = 1
                    continue
                _put_bonds(values, (i, j), res, w)
