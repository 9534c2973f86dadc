"""Provenance attributes carried by every file the toolkit writes."""

from __future__ import annotations

import platform
import sys
from importlib import metadata

__all__ = ["provenance"]

_PACKAGES = (
    "transmissibility",
    "numpy",
    "scipy",
    "highspy",
    "highspy-extras",
    "xarray",
    "h5netcdf",
)


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def provenance(call: str | None = None) -> dict[str, str]:
    """Versions of the toolkit and its numerical dependencies, and the command or call.

    Parameters
    ----------
    call : str, optional
        The command line or Python call that produced the result; defaults to ``sys.argv``.
    """
    attrs = {f"version_{name.replace('-', '_')}": _version(name) for name in _PACKAGES}
    attrs["version_python"] = platform.python_version()
    attrs["call"] = call if call is not None else " ".join(sys.argv)
    return attrs
