"""The formats :func:`~packings.io.import_packing` reads, and the suffixes that name them."""

from __future__ import annotations

from pathlib import Path

__all__ = ["FORMATS", "format_of"]

# format name -> file suffixes it is detected by
FORMATS = {
    "csv": (".csv", ".txt", ".dat"),
    "npy": (".npy",),
    "npz": (".npz",),
    "xyz": (".xyz", ".extxyz"),
    "gsd": (".gsd",),
    "lammps-data": (".data", ".lmp"),
    "lammps-dump": (".dump", ".lammpstrj"),
}
_SUFFIX = {suffix: name for name, suffixes in FORMATS.items() for suffix in suffixes}
_ALIASES = {"text": "csv", "txt": "csv", "dat": "csv", "extxyz": "xyz", "data": "lammps-data"}
_ALIASES |= {"lmp": "lammps-data", "dump": "lammps-dump", "lammpstrj": "lammps-dump"}


def format_of(path: str | Path) -> str | None:
    """The format a file's suffix names, or None."""
    return _SUFFIX.get(Path(path).suffix.lower())
