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

__all__ = ["atomic_path", "write_dataset", "write_text"]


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


def write_dataset(ds, path: str | os.PathLike) -> Path:
    """Write an ``xarray.Dataset`` to netCDF-4 (``engine="h5netcdf"``) atomically."""
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return Path(path)


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write a text file atomically (a trailing newline is added if missing)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text if text.endswith("\n") else text + "\n")
    return Path(path)
