"""External reference data (e.g. digitised from Sussman et al.): a small CSV format.

The toolkit ships no numbers it cannot source: it reads and writes this format,
and the user supplies the data.

Format
------
UTF-8 text, comma-separated::

    # source: Sussman, Stenull & Lubensky, Soft Matter 12, 6079 (2016), inset; digitised
    # label: Sussman et al. (2016)
    N,f0_times_W
    256,0.21
    1024,0.12

* Lines starting with ``#`` are header lines, ``# key: value``. ``source`` is
  required (where the numbers come from, precisely enough to check them);
  ``label`` (the legend entry; default: the source) and any other keys are
  optional and kept.
* The first other non-blank line names the two columns, either
  ``x_over_W,f_times_W`` (a profile: distance from the mid-line over the width,
  and the projection function times the width) or ``N,f0_times_W`` (the
  mid-line value against the particle number).
* Then one row per point: two finite numbers. A profile needs
  ``|x_over_W| <= 0.5``; every ``f`` and ``N`` must be positive. At least one row.

Any violation raises :class:`ReferenceDataError` with a one-line message
``path:line: what is wrong``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "MidlineData",
    "ProfileData",
    "ReferenceDataError",
    "load_reference_csv",
    "profile_data",
    "write_reference_csv",
]

_PROFILE_COLUMNS = ("x_over_W", "f_times_W")
_MIDLINE_COLUMNS = ("N", "f0_times_W")


class ReferenceDataError(ValueError):
    """A reference CSV file that does not follow the format (one-line message)."""


@dataclass(frozen=True)
class ProfileData:
    """A projection profile in the theory's units.

    Attributes
    ----------
    x_over_W : ndarray, shape (n,)
        Distance from the mid-line over the width.
    f_times_W : ndarray, shape (n,)
    label : str
    source : str
    meta : dict of str
        Other header keys.
    """

    x_over_W: np.ndarray
    f_times_W: np.ndarray
    label: str
    source: str
    meta: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class MidlineData:
    """Mid-line values ``f(0) W`` against the particle number ``N``.

    Attributes
    ----------
    N : ndarray, shape (n,)
    f0_times_W : ndarray, shape (n,)
    label : str
    source : str
    meta : dict of str
    """

    N: np.ndarray
    f0_times_W: np.ndarray
    label: str
    source: str
    meta: dict[str, str] = field(default_factory=dict)


def profile_data(
    x: np.ndarray, f: np.ndarray, *, W: float, label: str, source: str = "measured"
) -> ProfileData:
    """A measured profile (``x`` from the mid-line, ``f`` in 1/length) in the theory's units.

    Parameters
    ----------
    x : array_like, shape (n,)
        Distance from the mid-line (length).
    f : array_like, shape (n,)
        Projection profile at ``x`` (1/length), e.g. ``transfer.ProjectionProfile.f``.
    W : float
        Width of the system: ``x`` is divided by it, ``f`` multiplied.
    label : str
        Legend entry.
    source : str, optional
        Where the numbers come from. Default "measured".

    Returns
    -------
    ProfileData
        ``x / W`` and ``f W``.
    """
    return ProfileData(
        np.asarray(x, float) / W, np.asarray(f, float) * W, label=label, source=source
    )


def _fail(path: Path, line: int, msg: str) -> ReferenceDataError:
    return ReferenceDataError(f"{path}:{line}: {msg}")


def load_reference_csv(path: str | os.PathLike) -> ProfileData | MidlineData:
    """Read and validate a reference CSV file (format in the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The file to read (UTF-8).

    Returns
    -------
    ProfileData or MidlineData
        As the column header says; ``source`` and ``label`` from the header lines,
        the other header keys in ``meta``.

    Raises
    ------
    ReferenceDataError
        ``path:line: message`` for the first problem found.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise _fail(path, 0, f"cannot read: {err}") from None
    meta: dict[str, str] = {}
    columns: tuple[str, ...] | None = None
    rows: list[tuple[float, float]] = []
    for num, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line[1:].strip()
            if ":" in body:
                key, value = body.split(":", 1)
                meta[key.strip().lower()] = value.strip()
            continue
        cells = [c.strip() for c in line.split(",")]
        if columns is None:
            columns = tuple(cells)
            if columns not in (_PROFILE_COLUMNS, _MIDLINE_COLUMNS):
                raise _fail(
                    path,
                    num,
                    f"columns must be {','.join(_PROFILE_COLUMNS)} or "
                    f"{','.join(_MIDLINE_COLUMNS)}, got {line!r}",
                )
            continue
        if len(cells) != 2:
            raise _fail(path, num, f"expected 2 values, got {len(cells)}: {line!r}")
        try:
            u, v = float(cells[0]), float(cells[1])
        except ValueError:
            raise _fail(path, num, f"not a number: {line!r}") from None
        if not (math.isfinite(u) and math.isfinite(v)):
            raise _fail(path, num, f"values must be finite: {line!r}")
        if columns == _PROFILE_COLUMNS and abs(u) > 0.5:
            raise _fail(path, num, f"x_over_W must lie in [-0.5, 0.5], got {u:g}")
        if columns == _MIDLINE_COLUMNS and u <= 0:
            raise _fail(path, num, f"N must be positive, got {u:g}")
        if v <= 0:
            raise _fail(path, num, f"{columns[1]} must be positive, got {v:g}")
        rows.append((u, v))
    if not meta.get("source"):
        raise _fail(path, 1, "missing '# source: ...' header naming where the numbers come from")
    if columns is None:
        raise _fail(path, len(lines), "no column header (x_over_W,f_times_W or N,f0_times_W)")
    if not rows:
        raise _fail(path, len(lines), "no data rows")
    source = meta.pop("source")
    label = meta.pop("label", "") or source
    u, v = np.array(rows).T
    if columns == _PROFILE_COLUMNS:
        return ProfileData(u, v, label=label, source=source, meta=meta)
    return MidlineData(u, v, label=label, source=source, meta=meta)


def write_reference_csv(path: str | os.PathLike, data: ProfileData | MidlineData) -> Path:
    """Write ``data`` in the reference format, atomically (temporary file renamed).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; missing parent directories are created, an existing file
        is replaced.
    data : ProfileData or MidlineData
        The data and its header (``source``, ``label`` and ``meta``).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    if isinstance(data, ProfileData):
        columns, u, v = _PROFILE_COLUMNS, data.x_over_W, data.f_times_W
    else:
        columns, u, v = _MIDLINE_COLUMNS, data.N, data.f0_times_W
    head = [f"# source: {data.source}", f"# label: {data.label}"]
    head += [f"# {k}: {val}" for k, val in data.meta.items()]
    body = [f"{a!r},{b!r}" for a, b in zip(map(float, u), map(float, v), strict=True)]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text("\n".join([*head, ",".join(columns), *body]) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
