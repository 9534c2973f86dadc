"""Atomic output files: every file the toolkit writes goes through :func:`atomic_path`.

A result is written to a temporary name in its target directory and renamed into
place only once it is complete (``os.replace`` is atomic on POSIX), so a run that
fails or is killed mid-write leaves any earlier file untouched and no partial
file behind. This module lives in the bottom layer so that every layer (and the
application package) shares the one implementation.

Output paths, as a command treats them: a single output file (``--out FILE``)
needs its directory to exist, as ``xarray``'s ``to_netcdf`` and ``numpy.save``
do, so that a typo in a path is refused before any work instead of creating a
tree (:func:`require_output_directory`); a directory output
(``--out-dir DIR``) is created with its parents, and the directories created are
returned for the command to announce (:func:`make_output_directory`).

Reading: :func:`read_file_dataset` says what a file that cannot be read is
(empty, truncated, netCDF-3, a format ``transmissibility import`` converts), and
:func:`file_kind` what a toolkit file holds, for the message when a command
gets the wrong kind.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .formats import format_of

__all__ = [
    "FileContents",
    "FileVariable",
    "atomic_path",
    "describe_file",
    "file_kind",
    "make_output_directory",
    "read_contents",
    "read_dataset",
    "read_file_dataset",
    "require_output_directory",
    "write_dataset",
    "write_text",
]

# the first bytes of an HDF5 file (netCDF-4 is HDF5) and of a netCDF-3 (classic) one
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_NETCDF3_SIGNATURE = b"CDF"


def require_output_directory(path: str | os.PathLike) -> Path:
    """The path of a single output file, refused when its directory does not exist.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    Path

    Raises
    ------
    FileNotFoundError
        If the directory is missing (a one-line message naming it).
    IsADirectoryError
        If ``path`` is a directory.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"cannot write {path}: it is a directory")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"cannot write {path}: the directory {path.parent} does not exist")
    return path


def make_output_directory(path: str | os.PathLike) -> list[Path]:
    """Create a directory output and its missing parents.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    list of Path
        The directories created, outermost first (empty if it existed).

    Raises
    ------
    FileExistsError
        If ``path`` exists and is not a directory.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise FileExistsError(f"cannot write into {path}: it exists and is not a directory")
    created = [p for p in (path, *path.parents) if not p.exists()][::-1]
    path.mkdir(parents=True, exist_ok=True)
    return created


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed onto it when the block succeeds.

    Parameters
    ----------
    path : path-like
        The file to write; its directory is created if missing (a command
        checks a single output file's directory first, see the module docstring).

    Yields
    ------
    Path
        Where to write. It keeps ``path``'s suffix (some writers choose a format
        by suffix). On any exception the temporary file is removed and ``path``
        is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _h5_dtype(values):
    """An array's data as h5netcdf writes it: strings as variable-length UTF-8."""
    import h5py
    import numpy as np

    values = np.asarray(values)
    if values.dtype.kind in "OUT":
        strings = np.array(values.tolist(), dtype=object).reshape(values.shape)
        return strings, h5py.string_dtype()
    if values.dtype.kind == "b":
        return values.astype(np.int8), np.int8
    return values, values.dtype


def write_dataset(ds, path: str | os.PathLike) -> Path:
    """Write an ``xarray.Dataset`` as a netCDF-4 file atomically.

    Parameters
    ----------
    ds : xarray.Dataset
    path : path-like
        The file; an earlier one is replaced only once the new one is complete.

    Returns
    -------
    Path

    Notes
    -----
    Written with h5netcdf (the engine the toolkit names for netCDF everywhere),
    directly rather than through ``Dataset.to_netcdf``, whose scheduler lookup
    imports dask and distributed (a third of a second per command). Dimensions, coordinates,
    variables and attributes are written as they are (no CF encoding: the
    toolkit's files hold no times); a variable whose ``encoding`` asks for
    ``zlib`` is compressed. The file reads back with
    ``xarray.open_dataset(path, engine="h5netcdf")`` or :func:`read_dataset`.
    """
    import h5netcdf

    with atomic_path(path) as tmp:
        with h5netcdf.File(tmp, "w") as f:
            f.dimensions = {str(k): int(v) for k, v in ds.sizes.items()}
            names = list(ds.coords) + [v for v in ds.data_vars if v not in ds.coords]
            for name in names:
                var = ds[name].variable
                data, dtype = _h5_dtype(var.values)
                kwargs = {}
                if ds[name].encoding.get("zlib") and data.dtype.kind != "O" and data.ndim:
                    kwargs = {"compression": "gzip", "compression_opts": 4}
                h5 = f.create_variable(str(name), tuple(map(str, var.dims)), dtype, **kwargs)
                h5[...] = data
                for key, value in var.attrs.items():
                    h5.attrs[str(key)] = value
            for key, value in ds.attrs.items():
                f.attrs[str(key)] = value
    return Path(path)


@dataclass(frozen=True)
class FileVariable:
    """One variable of a file as read: its dims, values and attributes."""

    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict

    @property
    def dtype(self) -> np.dtype:
        return self.values.dtype


@dataclass(frozen=True)
class FileContents:
    """A netCDF-4 file's variables and attributes, in memory, read without xarray.

    The part of ``xarray.Dataset``'s interface that the file readers use
    (``name in contents``, ``contents[name].values`` and ``.dims``, ``.attrs``,
    ``.sizes``): reading a packing this way skips importing xarray, pandas and
    dask, most of the time `transmissibility inspect` would otherwise take.
    """

    variables: dict[str, FileVariable]
    attrs: dict

    def __contains__(self, name: str) -> bool:
        return name in self.variables

    def __getitem__(self, name: str) -> FileVariable:
        return self.variables[name]

    @property
    def sizes(self) -> dict[str, int]:
        sizes = {}
        for var in self.variables.values():
            sizes.update(zip(var.dims, var.values.shape, strict=True))
        return sizes


# HDF5 and netCDF bookkeeping attributes, not the file's own
_BOOKKEEPING = frozenset({"DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"})


def _attrs_of(obj) -> dict:
    out = {}
    for key, value in obj.attrs.items():
        if key.startswith("_") or key in _BOOKKEEPING:
            continue
        if isinstance(value, bytes):
            value = value.decode()
        elif isinstance(value, np.ndarray) and value.size == 1:
            value = value.reshape(()).item() if value.dtype.kind != "O" else value.item()
        out[key] = value
    return out


def read_contents(path: str | os.PathLike) -> FileContents:
    """Read a netCDF-4 file's variables and attributes with h5netcdf (no xarray).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    FileContents

    Raises
    ------
    OSError
        If the file cannot be opened as HDF5 (not a netCDF-4 file).
    """
    import h5netcdf

    variables = {}
    with h5netcdf.File(path, "r") as f:
        for name, var in f.variables.items():
            values = var[...]
            if values.dtype.kind == "O":
                values = np.array(
                    [v.decode() if isinstance(v, bytes) else v for v in values.ravel()],
                    dtype=object,
                ).reshape(values.shape)
            variables[name] = FileVariable(tuple(var.dimensions), values, _attrs_of(var))
        return FileContents(variables, _attrs_of(f))


def read_dataset(path: str | os.PathLike):
    """Read a netCDF-4 file into an ``xarray.Dataset`` (in memory) with h5netcdf.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    OSError
        If the file cannot be opened as HDF5 (not a netCDF-4 file).

    Notes
    -----
    Dimension coordinates become coordinates, every other variable a data
    variable; attributes as stored. The counterpart of :func:`write_dataset`,
    and like it free of the dask machinery ``xarray.open_dataset`` loads.
    """
    import xarray as xr

    contents = read_contents(path)
    coords, data = {}, {}
    for name, var in contents.variables.items():
        (coords if var.dims == (name,) else data)[name] = (var.dims, var.values, var.attrs)
    return xr.Dataset(data, coords=coords, attrs=contents.attrs)


def read_file_dataset(path: str | os.PathLike, error: type[Exception]):
    """:func:`read_contents`, with one-line ``error``s for a missing or non-netCDF file.

    Parameters
    ----------
    path : path-like
    error : exception class
        Raised (with the path in its message) when the file does not exist or
        is not netCDF-4.

    Returns
    -------
    FileContents
        What a reader needs of the file, without importing xarray.
    """
    path = Path(path)
    if not path.exists():
        raise error(f"{path}: no such file")
    if path.is_dir():
        raise error(f"{path}: a directory, not a netCDF-4 file")
    try:
        return read_contents(path)
    except Exception as exc:
        raise error(f"{path}: {_unreadable(path, exc)}") from exc


def _unreadable(path: Path, exc: Exception) -> str:
    """What a file that h5netcdf cannot open is, from its size, first bytes and suffix."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(len(_HDF5_SIGNATURE))
    if size == 0:
        return "an empty file (0 bytes), not a netCDF-4 file"
    if head == _HDF5_SIGNATURE:
        return (
            f"a truncated or corrupt netCDF-4 file ({size} bytes): HDF5 cannot read it "
            f"({type(exc).__name__})"
        )
    if head.startswith(_NETCDF3_SIGNATURE):
        return "a netCDF-3 (classic) file: the toolkit reads netCDF-4 files (nccopy -k nc4)"
    fmt = format_of(path)
    if fmt is not None:
        return (
            f"a {fmt} file, not netCDF-4: convert it with `transmissibility import` "
            "(packings.import_packing)"
        )
    return f"not a netCDF-4 file ({type(exc).__name__})"


def file_kind(ds) -> str | None:
    """What a toolkit file holds, from its variables and attributes.

    Parameters
    ----------
    ds : xarray.Dataset

    Returns
    -------
    str or None
        ``"network"``, ``"packing"``, ``"modes"``, ``"spectrum"``, ``"study"``, or
        None for a file the toolkit did not write.
    """
    if ds.attrs.get("schema") == "transmissibility network" or "bond_i" in ds:
        return "network"
    if "free_mode" in ds or "zero_mode" in ds:  # "zero_mode": earlier modes files
        return "modes"
    if "kappa" in ds and ds["kappa"].dims == ("rank",):
        return "spectrum"
    if "spectrum_kappa" in ds and "status" in ds:
        return "study"
    if "contact_i" in ds or "rattler" in ds:
        return "packing"
    return None


# the command that writes each kind of file
_WRITTEN_BY = {
    "network": "`transmissibility lattice`",
    "packing": "`transmissibility generate` or `import`",
    "modes": "`transmissibility modes`",
    "spectrum": "`transmissibility spectrum`",
    "study": "`transmissibility study run`",
}


def describe_file(ds) -> str | None:
    """What a toolkit file is, in words (``"a modes file (written by `transmissibility
    modes`)"``); None for a file the toolkit did not write (see :func:`file_kind`)."""
    kind = file_kind(ds)
    return None if kind is None else f"a {kind} file (written by {_WRITTEN_BY[kind]})"


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write a text file atomically (a trailing newline is added if missing).

    Parameters
    ----------
    path : path-like
    text : str

    Returns
    -------
    Path
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text if text.endswith("\n") else text + "\n")
    return Path(path)
