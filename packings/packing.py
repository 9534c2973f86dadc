"""The packing file: a netCDF-4 schema every stage reads, with validation and atomic writes.

One schema for disks (2D) and spheres (3D): the ``dim`` dimension has size 2 or 3.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._support.validation import (
    check_box,
    check_box_size,
    check_finite,
    check_indices,
    check_inside,
    check_listed_once,
    check_radii,
    require_variables,
)
from .geometry import near_pairs, packing_fraction, pair_geometry
from .io.files import read_file_dataset, write_dataset

__all__ = ["Packing", "PackingFileError", "read_packing", "write_dataset", "write_packing"]

# A listed contact whose |gap| exceeds this contradicts the positions (the
# protocols converge contact gaps to ~1e-12; the paper convention's opened
# contact has gap ~1e-9 and is not listed).
CONTACT_GAP_LIMIT = 1e-8
# Overlaps beyond this make a file "overlapping disks", not a packing.
OVERLAP_LIMIT = 1e-8

_REQUIRED = {
    "position": ("particle", "dim"),
    "radius": ("particle",),
    "box_length": ("dim",),
    "rattler": ("particle",),
    "contact_i": ("contact",),
    "contact_j": ("contact",),
}


class PackingFileError(ValueError):
    """A file is not a valid packing; the message names the problem."""


@dataclass
class Packing:
    """A disk (2D) or sphere (3D) packing with its backbone contact network.

    Attributes
    ----------
    position : ndarray, shape (N, d)
        Centres, wrapped into ``[0, box_length)``; d = 2 or 3.
    radius : ndarray, shape (N,)
    box_length : ndarray, shape (d,)
    rattler : ndarray of bool, shape (N,)
    contact_i, contact_j : ndarray of int64, shape (Nc,)
        Backbone contacts, ``i < j``.
    attrs : dict
        ``protocol``, ``convention``, ``seed``, provenance and diagnostics.
    """

    position: np.ndarray
    radius: np.ndarray
    box_length: np.ndarray
    rattler: np.ndarray
    contact_i: np.ndarray
    contact_j: np.ndarray
    attrs: dict = field(default_factory=dict)

    @property
    def n_particles(self) -> int:
        return len(self.radius)

    @property
    def dim(self) -> int:
        """d: 2 for disks, 3 for spheres."""
        return int(self.position.shape[1])

    @property
    def n_backbone(self) -> int:
        """M, the number of non-rattler particles."""
        return int(np.count_nonzero(~self.rattler))

    @property
    def n_contacts(self) -> int:
        return len(self.contact_i)

    @property
    def packing_fraction(self) -> float:
        return packing_fraction(self.radius, self.box_length)

    @property
    def backbone(self) -> np.ndarray:
        """Indices of the M backbone particles, shape (M,)."""
        return np.flatnonzero(~self.rattler)

    def to_dataset(self):
        """The packing as an ``xarray.Dataset`` in the file schema."""
        import xarray as xr

        ds = xr.Dataset(
            {
                "position": (("particle", "dim"), self.position.astype(np.float64)),
                "radius": (("particle",), self.radius.astype(np.float64)),
                "box_length": (("dim",), self.box_length.astype(np.float64)),
                "rattler": (("particle",), self.rattler.astype(np.int8)),
                "contact_i": (("contact",), self.contact_i.astype(np.int64)),
                "contact_j": (("contact",), self.contact_j.astype(np.int64)),
            },
            coords={"dim": list("xyz"[: self.dim])},
        )
        what = "disk" if self.dim == 2 else "sphere"
        ds["position"].attrs = {"units": "largest radius", "long_name": f"{what} centre"}
        ds["radius"].attrs = {"units": "largest radius", "long_name": f"{what} radius"}
        ds["box_length"].attrs = {"units": "largest radius", "long_name": "periodic box side"}
        ds["rattler"].attrs = {
            "long_name": f"1 for a rattler (fewer than {self.dim + 1} contacts, iterated)"
        }
        ds["contact_i"].attrs = {"long_name": "first particle of a backbone contact (i < j)"}
        ds["contact_j"].attrs = {"long_name": "second particle of a backbone contact"}
        attrs = {
            k: (int(v) if isinstance(v, bool | np.bool_) else v) for k, v in self.attrs.items()
        }
        attrs["packing_fraction"] = float(self.packing_fraction)
        attrs["n_backbone"] = self.n_backbone
        ds.attrs = attrs
        return ds

    @classmethod
    def from_dataset(cls, ds, *, source: str = "dataset") -> Packing:
        """Validate a dataset in the file schema and build a Packing from it."""
        _validate(ds, source)
        return cls(
            position=ds["position"].values.astype(float),
            radius=ds["radius"].values.astype(float),
            box_length=ds["box_length"].values.astype(float),
            rattler=ds["rattler"].values.astype(bool),
            contact_i=ds["contact_i"].values.astype(np.int64),
            contact_j=ds["contact_j"].values.astype(np.int64),
            attrs=dict(ds.attrs),
        )


def _fail(source: str, message: str):
    raise PackingFileError(f"{source}: {message}")


def _validate(ds, source: str) -> None:
    def fail(message: str):
        _fail(source, message)

    require_variables(ds, _REQUIRED, fail, accepted=("packing",))
    item = "disk" if ds.sizes["dim"] == 2 else "sphere"

    def label(k: int) -> str:
        return f"{item} {k}"

    pos = ds["position"].values
    rad = ds["radius"].values
    box = ds["box_length"].values
    check_box(box, fail)
    check_finite("position", pos, fail, label)
    check_radii(rad, fail, label)
    check_inside(pos, box, fail, label)
    n = len(rad)
    ci, cj = ds["contact_i"].values, ds["contact_j"].values
    check_indices(ci, cj, n, fail, what="contact", item=item)
    if np.any(ci >= cj):
        fail("contact indices must satisfy contact_i < contact_j")
    check_listed_once(np.stack([ci, cj], axis=1), fail, what="contact")
    rattler_values = ds["rattler"].values
    if rattler_values.dtype.kind not in "biu" or not np.all(np.isin(rattler_values, (0, 1))):
        fail("variable 'rattler' must hold 0 or 1")
    rattler = rattler_values.astype(bool)
    if np.any(rattler[ci]) or np.any(rattler[cj]):
        fail("a contact involves a particle marked as a rattler")
    if len(ci):
        geo = pair_geometry(pos, rad, box, ci, cj)
        worst = int(np.argmax(np.abs(geo.gap)))
        if abs(geo.gap[worst]) > CONTACT_GAP_LIMIT:
            fail(
                f"contact ({ci[worst]}, {cj[worst]}) contradicts the positions: "
                f"gap {geo.gap[worst]:.3g}"
            )
    check_box_size(rad, box, fail)
    overlapping = near_pairs(pos, rad, box, -OVERLAP_LIMIT)
    if len(overlapping.gap):
        k = int(np.argmin(overlapping.gap))
        fail(
            f"{item}s {overlapping.i[k]} and {overlapping.j[k]} overlap by "
            f"{-overlapping.gap[k]:.3g}: not a packing of hard {item}s"
        )


def write_packing(packing: Packing, path: str | os.PathLike) -> Path:
    """Write a packing file atomically (netCDF-4 through h5netcdf).

    Parameters
    ----------
    packing : Packing
    path : path-like
        The file; an earlier one is replaced only once the new one is complete.

    Returns
    -------
    Path
    """
    return write_dataset(packing.to_dataset(), path)


def read_packing(path: str | os.PathLike) -> Packing:
    """Read and validate a packing file.

    Parameters
    ----------
    path : path-like
        A netCDF-4 file in the packing schema (:class:`Packing`).

    Returns
    -------
    Packing

    Raises
    ------
    PackingFileError
        With a one-line message naming the problem.
    """
    ds = read_file_dataset(path, PackingFileError)
    return Packing.from_dataset(ds, source=str(path))
