"""Atomic output files: every file the toolkit writes goes through :func:`atomic_path`.

A result is written to a temporary name in its target directory and renamed into
place only once it is complete (``os.replace`` is atomic on POSIX), so a run that
fails or is killed mid-write leaves any earlier file untouched and no partial
file behind. This module lives in the bottom layer so that every layer (and the
application package) shares the one implementation.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_path", "read_dataset", "write_dataset", "write_text"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed onto it when the block succeeds.

    Parameters
    ----------
    path : path-like
        The file to write; its directory is created if missing.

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
    import h5netcdf
    import numpy as np
    import xarray as xr

    def attrs_of(obj):
        out = {}
        for key, value in obj.attrs.items():
            if key.startswith("_") or key in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"):
                continue  # HDF5 and netCDF bookkeeping
            if isinstance(value, bytes):
                value = value.decode()
            elif isinstance(value, np.ndarray) and value.size == 1:
                value = value.reshape(()).item() if value.dtype.kind != "O" else value.item()
            out[key] = value
        return out

    with h5netcdf.File(path, "r") as f:
        coords, data = {}, {}
        for name, var in f.variables.items():
            values = var[...]
            if values.dtype.kind == "O":
                values = np.array(
                    [v.decode() if isinstance(v, bytes) else v for v in values.ravel()],
                    dtype=object,
                ).reshape(values.shape)
            entry = (var.dimensions, values, attrs_of(var))
            (coords if var.dimensions == (name,) else data)[name] = entry
        return xr.Dataset(data, coords=coords, attrs=attrs_of(f))


def read_file_dataset(path: str | os.PathLike, error: type[Exception]):
    """:func:`read_dataset`, with one-line ``error``s for a missing or non-netCDF file.

    Parameters
    ----------
    path : path-like
    error : exception class
        Raised (with the path in its message) when the file does not exist or
        is not netCDF-4.

    Returns
    -------
    xarray.Dataset
    """
    path = Path(path)
    if not path.exists():
        raise error(f"{path}: no such file")
    try:
        return read_dataset(path)
    except Exception as exc:
        raise error(f"{path}: not a netCDF-4 file ({type(exc).__name__})") from exc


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
