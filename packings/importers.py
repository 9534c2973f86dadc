"""Import packings made by other codes: text, NumPy, extended XYZ, GSD and LAMMPS files.

:func:`import_packing` reads the centres, radii and periodic box of one frame,
rescales lengths to the toolkit's unit (the largest radius), reads the contacts
off the gap distribution, removes rattlers and returns a validated
:class:`~packings.packing.Packing` with a report of the gaps
(:class:`ImportResult`). Every refusal is a one-line :class:`PackingImportError`
that names the file and the problem.

Contacts are the near pairs whose ``|gap|`` lies below the widest jump (largest
ratio of consecutive values) in the sorted ``|gaps|``, and that jump must be at
least :data:`MIN_SEPARATION`; or, with ``gap_tol``, the pairs with
``|gap| <= gap_tol``. Gaps are only as good as the numbers in the file: a
file's *gap precision* (from the float type, or the digits a text file was
written with) floors the gaps in every ratio. Contacts known only to a precision
coarser than the packing file's contact limit (1e-8, e.g. a single-precision GSD
file) are refined onto the exact jamming point of their network (isostatic
networks only); anything else that is not closed or overlaps is refused.
"""

from __future__ import annotations

import io
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._validation import check_box, check_box_size, check_finite, check_radii
from .contacts import backbone, gap_separation, maxwell_count, widest_gap_splits
from .conventions import CONVENTIONS
from .geometry import minimum_image, near_pairs
from .packing import CONTACT_GAP_LIMIT, Packing, PackingFileError, _validate
from .provenance import provenance

if TYPE_CHECKING:
    from .rejam import NearbyJammingPoint

__all__ = ["FORMATS", "MIN_SEPARATION", "ImportResult", "PackingImportError", "import_packing"]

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

# The separation (smallest open gap over largest contact gap, floored at the gap
# precision) must be at least this, or the contact set is not determined by the
# data. A file is rounded to its own precision (float32, %g text), so its contact
# gaps sit at that floor rather than at roundoff: 100 rather than the 1e3 held
# to packings jammed here (packings.contacts.MIN_SEPARATION_GENERATED).
MIN_SEPARATION = 100.0
# Near pairs are searched within this many mean diameters for contacts ...
_CUTOFF_DIAMETERS = 1e-3
# ... and within this (largest radii) for the smallest open gap of the report.
_OPEN_REACH = 1.0
_EPS64 = float(np.finfo(np.float64).eps)
# half an ulp, relative: the rounding error of a value stored in each float type
_HALF_ULP = {np.dtype(np.float64): 2.0**-53, np.dtype(np.float32): 2.0**-24}
# gsd.hoomd casts the box to float32 whatever the write precision
_GSD_BOX_HALF_ULP = 2.0**-24


class PackingImportError(PackingFileError):
    """A file cannot be imported as a packing; the one-line message names the problem.

    A :class:`~packings.packing.PackingFileError` (and so a ``ValueError``).
    """


@dataclass(frozen=True)
class ImportResult:
    """An imported packing and the gap distribution its contacts were read from.

    Lengths are in units of the largest radius (the packing's unit); the gaps are
    those of the file, before any refinement.

    Attributes
    ----------
    packing : Packing
        The validated packing (largest radius 1; ``attrs["length_unit"]`` is the
        file's largest radius).
    format : str
        The format read (a key of :data:`FORMATS`).
    contact_gap_max : float
        Largest ``|gap|`` among the accepted contacts (rattlers' included).
    open_gap_min : float
        Smallest gap among the other pairs (``inf`` if none is within one
        largest radius).
    separation : float
        ``open_gap_min / max(contact_gap_max, gap_precision)``.
    overlap_max : float
        Largest overlap ``max(0, -gap)`` among all pairs.
    n_contacts : int
        Backbone contacts Nc of the packing.
    n_rattlers : int
    gap_tol : float
        The gap tolerance used: the one given, or the geometric mean of the two
        gaps either side of the split.
    gap_precision : float
        How well the file's numbers determine a gap (rounding of the stored
        values, plus double-precision roundoff).
    refined : bool
        Whether the contacts were refined onto their exact jamming point.
    displacement_max : float
        Largest displacement of a particle by that refinement (0 if none).
    jam : NearbyJammingPoint, optional
        With ``jam=True``: how the file's packing was taken to its jamming point
        (displacements, contact changes, radius scale; see
        :func:`~packings.rejam.nearby_jamming_point`). The gap fields above then
        describe the jammed packing, whose numbers are exact doubles, and
        ``overlap_max`` the file.
    """

    packing: Packing
    format: str
    contact_gap_max: float
    open_gap_min: float
    separation: float
    overlap_max: float
    n_contacts: int
    n_rattlers: int
    gap_tol: float
    gap_precision: float
    refined: bool = False
    displacement_max: float = 0.0
    jam: NearbyJammingPoint | None = None

    def summary(self) -> str:
        """One line: counts, convention and the gap distribution."""
        p = self.packing
        line = (
            f"N={p.n_particles} M={p.n_backbone} Nc={p.n_contacts} "
            f"({p.attrs.get('convention')}) phi={p.packing_fraction:.6f} from {self.format}: "
            f"contact |gap| <= {self.contact_gap_max:.2g}, open gap >= {self.open_gap_min:.2g} "
            f"(separation {self.separation:.2g}), overlap {self.overlap_max:.2g}, "
            f"{self.n_rattlers} rattlers, length unit {p.attrs.get('length_unit', 1.0):.6g}"
        )
        if self.refined:
            line += f", refined (moved <= {self.displacement_max:.2g})"
        if self.jam is not None:
            line += f", jammed: {self.jam.summary()}"
        return line


@dataclass
class _Raw:
    """One frame as read: file units, box origin at 0 (positions not yet wrapped)."""

    position: np.ndarray
    radius: np.ndarray
    box: np.ndarray | None
    # rounding error of the stored values (file units): positions, radii, box
    resolution: tuple[float, float, float]
    frame: int = 0
    ids: np.ndarray | None = None


def _fail(path, message: str):
    raise PackingImportError(f"{path}: {' '.join(str(message).split())}")


# ---------------------------------------------------------------------------
# helpers shared by the text parsers


def _read_text(path) -> list[str]:
    try:
        return Path(path).read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError:
        _fail(path, "not a text file (it does not decode as UTF-8)")
    except OSError as exc:
        _fail(path, f"cannot be read ({exc.strerror or type(exc).__name__})")


def _to_float(path, token: str, where: str) -> float:
    try:
        return float(token)
    except ValueError:
        _fail(path, f"{where}: {token!r} is not a number")


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _significant_digits(token: str) -> int:
    """Significant digits written in a decimal token ("0.0125" -> 3, "12.50" -> 4)."""
    mantissa = token.strip().lower().lstrip("+-").partition("e")[0]
    return len(mantissa.replace(".", "").lstrip("0"))


def _text_resolution(tokens, values: np.ndarray) -> float:
    """Largest rounding error of decimal numbers as written, never below double precision.

    A writer of N significant digits (``%.Ng``, ``repr``) or of fixed decimals
    (``%.Df``) rounds each value by at most half a unit of its N-th significant
    digit, and N is at least the most digits any token shows (``%g`` drops
    trailing zeros, so single tokens may show fewer). The bound is taken at the
    largest value: ``0.5 * 10**(floor(log10(max|v|)) - N + 1)``.
    """
    finite = values[np.isfinite(values)]
    scale = float(np.max(np.abs(finite))) if len(finite) else 0.0
    digits = max((_significant_digits(t) for t in tokens), default=0)
    written = 0.0
    if scale > 0 and digits > 0:
        written = 0.5 * 10.0 ** (math.floor(math.log10(scale)) - digits + 1)
    return max(written, 2.0**-53 * scale)


def _binary_resolution(values: np.ndarray, dtype) -> float:
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    scale = float(np.max(np.abs(finite))) if len(finite) else 0.0
    return _HALF_ULP.get(np.dtype(dtype), 2.0**-53) * scale


def _pick_frame(path, frame: int, n_frames: int) -> int:
    if not isinstance(frame, int | np.integer):
        raise TypeError(f"frame must be an integer, got {frame!r}")
    if n_frames == 0:
        _fail(path, "the file holds no frame")
    if not -n_frames <= frame < n_frames:
        plural = "frame" if n_frames == 1 else "frames"
        _fail(path, f"frame {frame} is out of range: the file holds {n_frames} {plural}")
    return int(frame) % n_frames


def _flat_z(path, z: np.ndarray) -> None:
    z = z[np.isfinite(z)]
    if len(z) and np.ptp(z) > 0:
        _fail(path, f"z coordinates vary (range {np.ptp(z):.3g}): not a 2D packing")


_RADIUS_NAMES = ("radius", "radii", "r", "rad")
_DIAMETER_NAMES = ("diameter", "diameters", "d", "diam")


def _size_column(names: list[str]):
    """(index, factor to a radius) of the radius or diameter column, or None."""
    lower = [n.lower() for n in names]
    for candidates, factor in ((_RADIUS_NAMES, 1.0), (_DIAMETER_NAMES, 0.5)):
        for name in candidates:
            if name in lower:
                return lower.index(name), factor
    return None


# ---------------------------------------------------------------------------
# CSV / whitespace text

_SPLIT = re.compile(r"[,;\s]+")
_BOX_LINE = re.compile(r"^box\s*[:=]?\s*(.*)$", re.IGNORECASE)


def _split(line: str) -> list[str]:
    return [t for t in _SPLIT.split(line.strip()) if t]


def _read_csv(path, frame: int) -> _Raw:
    _pick_frame(path, frame, 1)
    lines = _read_text(path)
    header, box_tokens, rows = None, None, []
    for lineno, line in enumerate(lines, 1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            body = s.lstrip("#").strip()
            match = _BOX_LINE.match(body)
            if match:
                box_tokens = (lineno, _split(match.group(1)))
            elif header is None and not rows and body:
                tokens = _split(body)
                if not any(_is_number(t) for t in tokens) and {"x", "y"} <= {
                    t.lower() for t in tokens
                }:
                    header = tokens
            continue
        tokens = _split(s)
        if header is None and not rows and not all(_is_number(t) for t in tokens):
            header = tokens
            continue
        rows.append((lineno, tokens))
    if not rows:
        _fail(path, "no data rows (columns x, y, radius)")
    if header is not None:
        lower = [h.lower() for h in header]
        if "x" not in lower or "y" not in lower:
            _fail(path, f"the header {header} names no 'x' and 'y' columns")
        size = _size_column(header)
        if size is None:
            _fail(path, f"the header {header} names no radius (or diameter) column")
        ix, iy, (ir, factor) = lower.index("x"), lower.index("y"), size
        iz = lower.index("z") if "z" in lower else None
        width = len(header)
    else:
        width = len(rows[0][1])
        if width != 3:
            _fail(
                path,
                f"line {rows[0][0]} has {width} columns: expected x, y, radius "
                "(or a header line naming the columns)",
            )
        ix, iy, ir, factor, iz = 0, 1, 2, 1.0, None
    data = np.empty((len(rows), width))
    for k, (lineno, tokens) in enumerate(rows):
        if len(tokens) != width:
            _fail(
                path,
                f"line {lineno} has {len(tokens)} columns, expected {width} (truncated file?)",
            )
        data[k] = [_to_float(path, t, f"line {lineno}") for t in tokens]
    if iz is not None:
        _flat_z(path, data[:, iz])
    position = data[:, [ix, iy]]
    radius = factor * data[:, ir]
    res = _text_resolution([t for _, tokens in rows for t in (tokens[ix], tokens[iy])], position)
    box = None
    if box_tokens is not None:
        lineno, tokens = box_tokens
        values = [_to_float(path, t, f"line {lineno} (box)") for t in tokens]
        if len(values) not in (1, 2):
            _fail(path, f"line {lineno}: the box line needs 'Lx Ly' (or one L), got {tokens}")
        box = np.array(values * (2 // len(values)), dtype=float)
    return _Raw(position, radius, box, (res, res, res))


# ---------------------------------------------------------------------------
# NumPy


def _load_numpy(path):
    # read into memory first: np.load leaves its own file handle open when a damaged
    # .npz archive fails to parse
    try:
        return np.load(io.BytesIO(Path(path).read_bytes()), allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        kind = "NumPy .npz archive" if Path(path).suffix == ".npz" else "NumPy array"
        _fail(path, f"not a readable {kind} ({type(exc).__name__}: {exc})")
    except Exception as exc:  # zipfile.BadZipFile and the like from a damaged archive
        _fail(path, f"not a readable NumPy file ({type(exc).__name__}: {exc})")


def _float_array(path, name: str, value) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        _fail(path, f"array '{name}' has dtype {arr.dtype}, expected floating point")
    return arr


def _read_npy(path, frame: int) -> _Raw:
    _pick_frame(path, frame, 1)
    arr = _float_array(path, "array", _load_numpy(path))
    if arr.ndim != 2 or arr.shape[1] != 3:
        _fail(path, f"array of shape {arr.shape}: expected (N, 3) columns x, y, radius")
    res_pos = _binary_resolution(arr[:, :2], arr.dtype)
    res_r = _binary_resolution(arr[:, 2], arr.dtype)
    data = arr.astype(float)
    return _Raw(data[:, :2], data[:, 2], None, (res_pos, res_r, 0.0))


def _read_npz(path, frame: int) -> _Raw:
    _pick_frame(path, frame, 1)
    archive = _load_numpy(path)
    try:
        names = list(archive.files)

        def get(*keys, required=True):
            for key in keys:
                if key in names:
                    try:
                        return key, _float_array(path, key, archive[key])
                    except PackingImportError:
                        raise
                    except Exception as exc:  # a damaged member
                        _fail(path, f"array '{key}' cannot be read ({type(exc).__name__})")
            if required:
                _fail(path, f"no array {' or '.join(map(repr, keys))} (found: {names})")
            return None, None

        _, pos = get("position", "positions", "pos")
        _, rad = get("radius", "radii")
        box_name, box = get("box_length", "box", required=False)
    finally:
        archive.close()
    if pos.ndim != 2 or pos.shape[1] not in (2, 3):
        _fail(path, f"array 'position' has shape {pos.shape}, expected (N, 2)")
    if rad.shape != (len(pos),):
        _fail(path, f"array 'radius' has shape {rad.shape}, expected ({len(pos)},)")
    if pos.shape[1] == 3:
        _flat_z(path, pos[:, 2].astype(float))
    res = [_binary_resolution(pos[:, :2], pos.dtype), _binary_resolution(rad, rad.dtype), 0.0]
    if box is not None:
        if box.size not in (1, 2):
            _fail(path, f"array '{box_name}' has shape {box.shape}, expected (2,)")
        res[2] = _binary_resolution(box, box.dtype)
        box = np.resize(box.astype(float).ravel(), 2)
    return _Raw(pos[:, :2].astype(float), rad.astype(float), box, tuple(res))


# ---------------------------------------------------------------------------
# extended XYZ

_KEY_VALUE = re.compile(r"""([A-Za-z_][\w-]*)\s*(?:=\s*("(?:[^"\\]|\\.)*"|\{[^}]*\}|\S+))?""")


def _xyz_comment(line: str) -> dict[str, str]:
    out = {}
    for key, value in _KEY_VALUE.findall(line):
        if value[:1] in ('"', "{"):
            value = value[1:-1]
        out[key.lower()] = value if value else "T"
    return out


def _read_xyz(path, frame: int) -> _Raw:
    lines = _read_text(path)
    frames, i = [], 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        try:
            n = int(lines[i].strip())
        except ValueError:
            _fail(path, f"line {i + 1}: expected the atom count of a frame, got {lines[i]!r}")
        if n < 0 or i + 2 + n > len(lines):
            found = max(len(lines) - i - 2, 0)
            _fail(
                path,
                f"frame {len(frames)} announces {n} atoms but only {found} lines follow "
                "(truncated file?)",
            )
        frames.append((i, n))
        i += 2 + n
    index = _pick_frame(path, frame, len(frames))
    start, n = frames[index]
    info = _xyz_comment(lines[start + 1])
    where = f"frame {index} (line {start + 2})"
    if "lattice" not in info:
        _fail(path, f'{where}: no Lattice="Lx 0 0 0 Ly 0 0 0 Lz" in the comment line')
    lattice = [_to_float(path, t, f"{where} Lattice") for t in info["lattice"].split()]
    if len(lattice) != 9:
        _fail(path, f"{where}: Lattice has {len(lattice)} numbers, expected 9")
    cell = np.array(lattice).reshape(3, 3)
    if cell[0, 1] or cell[0, 2] or cell[1, 0] or cell[1, 2]:
        _fail(path, f"{where}: the lattice {lattice} is tilted; only rectangular boxes import")
    if "pbc" in info:
        flags = [f.upper() in ("T", "TRUE", "1") for f in info["pbc"].split()]
        if len(flags) < 2 or not (flags[0] and flags[1]):
            _fail(path, f'{where}: pbc="{info["pbc"]}" is not periodic in x and y')
    spec = info.get("properties", "species:S:1:pos:R:3").split(":")
    if len(spec) % 3:
        _fail(path, f"{where}: Properties={info.get('properties')} is not name:type:count triples")
    columns, offset = {}, 0
    for name, kind, count in zip(spec[0::3], spec[1::3], spec[2::3], strict=True):
        try:
            width = int(count)
        except ValueError:
            _fail(path, f"{where}: Properties column count {count!r} is not an integer")
        columns[name.lower()] = (offset, width, kind.upper())
        offset += width
    if "pos" not in columns or columns["pos"][1] not in (2, 3):
        _fail(path, f"{where}: Properties has no pos:R:3 (or pos:R:2) columns")
    size = next(
        (
            (columns[k], f)
            for ks, f in ((_RADIUS_NAMES, 1.0), (_DIAMETER_NAMES, 0.5))
            for k in ks
            if k in columns and columns[k][1] == 1
        ),
        None,
    )
    if size is None:
        _fail(path, f"{where}: Properties has no radius (or radii) column")
    (ir, _, _), factor = size
    ip, wp, _ = columns["pos"]
    data = np.empty((n, wp + 1))
    tokens_xy = []
    for k in range(n):
        lineno = start + 3 + k
        tokens = lines[lineno - 1].split()
        if len(tokens) != offset:
            _fail(path, f"line {lineno}: {len(tokens)} columns, Properties names {offset}")
        row = [*tokens[ip : ip + wp], tokens[ir]]
        data[k] = [_to_float(path, t, f"line {lineno}") for t in row]
        tokens_xy += tokens[ip : ip + 2]
    if wp == 3:
        _flat_z(path, data[:, 2])
    position, radius = data[:, :2], factor * data[:, wp]
    res = _text_resolution(tokens_xy, position)
    box = np.array([cell[0, 0], cell[1, 1]])
    return _Raw(position, radius, box, (res, res, res), frame=index)


# ---------------------------------------------------------------------------
# GSD (HOOMD-blue)


def _read_gsd(path, frame: int) -> _Raw:
    try:
        import gsd.hoomd
    except ImportError as exc:
        raise PackingImportError(
            f"{path}: reading GSD files needs the gsd package (pip install gsd)"
        ) from exc
    try:
        traj = gsd.hoomd.open(str(path), "r")
    except Exception as exc:  # gsd raises RuntimeError for damaged files, OSError, ...
        _fail(path, f"not a readable GSD file ({type(exc).__name__}: {exc})")
    try:
        index = _pick_frame(path, frame, len(traj))
        try:
            snap = traj[index]
            has_diameter = any(
                traj.file.chunk_exists(frame=f, name="particles/diameter") for f in (index, 0)
            )
            position = np.asarray(snap.particles.position)
            diameter = np.asarray(snap.particles.diameter)
            box6 = np.asarray(snap.configuration.box, dtype=float)
            types = list(snap.particles.types or [])
            typeid = np.asarray(snap.particles.typeid)
            shapes = list(snap.particles.type_shapes or [])
        except Exception as exc:
            _fail(path, f"frame {index} cannot be read ({type(exc).__name__}: {exc})")
    finally:
        traj.close()
    if position.ndim != 2 or position.shape[1] != 3:
        _fail(path, f"frame {index}: particles/position has shape {position.shape}")
    if box6[3] != 0:
        _fail(path, f"frame {index}: tilted box (xy = {box6[3]:g}); only rectangular boxes import")
    if not has_diameter:
        # HOOMD-blue's visualisation shapes give per-type diameters
        sizes = [s.get("diameter") if s.get("type") == "Sphere" else None for s in shapes]
        if len(sizes) != len(types) or any(d is None for d in sizes) or not len(typeid):
            _fail(path, f"frame {index}: no particle diameters (particles/diameter)")
        diameter = np.asarray(sizes, dtype=np.float64)[typeid]
    _flat_z(path, position[:, 2].astype(float))
    res_pos = _binary_resolution(position[:, :2], position.dtype)
    res_r = 0.5 * _binary_resolution(diameter, diameter.dtype)
    box = box6[:2].copy()
    res_box = _GSD_BOX_HALF_ULP * float(np.max(np.abs(box)))
    # HOOMD centres the box at the origin: [-L/2, L/2)
    pos = position[:, :2].astype(float) + 0.5 * box
    return _Raw(pos, 0.5 * diameter.astype(float), box, (res_pos, res_r, res_box), frame=index)


# ---------------------------------------------------------------------------
# LAMMPS data file (atom_style sphere)


def _strip_comment(line: str) -> tuple[str, str]:
    body, _, comment = line.partition("#")
    return body.strip(), comment.strip()


def _read_lammps_data(path, frame: int) -> _Raw:
    _pick_frame(path, frame, 1)
    lines = _read_text(path)
    if not lines:
        _fail(path, "empty file")
    header, sections, current = {}, {}, None
    for lineno, line in enumerate(lines[1:], 2):  # the first line is the title
        body, comment = _strip_comment(line)
        if not body:
            continue
        if body[0].isalpha():
            current = body.split()[0]
            sections[current] = {"line": lineno, "style": comment, "rows": []}
            continue
        if current is None:
            words = body.split()
            if body.endswith("xlo xhi") or body.endswith("ylo yhi") or body.endswith("zlo zhi"):
                header[" ".join(words[-2:])] = (lineno, words[:2])
            elif body.endswith("xy xz yz"):
                header["xy xz yz"] = (lineno, words[:3])
            elif len(words) == 2 and words[1] == "atoms":
                header["atoms"] = (lineno, words[:1])
        else:
            sections[current]["rows"].append((lineno, body.split()))

    def numbers(key):
        if key not in header:
            _fail(path, f"no '{key}' line in the header")
        lineno, tokens = header[key]
        return [_to_float(path, t, f"line {lineno}") for t in tokens], tokens

    (n_atoms,), _ = numbers("atoms")
    (xlo, xhi), xtok = numbers("xlo xhi")
    (ylo, yhi), ytok = numbers("ylo yhi")
    if "xy xz yz" in header:
        tilt, _ = numbers("xy xz yz")
        if any(tilt):
            _fail(path, f"tilted box (xy xz yz = {tilt}); only rectangular boxes import")
    if "Atoms" not in sections:
        _fail(path, "no Atoms section")
    atoms = sections["Atoms"]
    style = atoms["style"].split()[0].lower() if atoms["style"] else "sphere"
    if style != "sphere":
        _fail(path, f"atom style '{style}' carries no diameter; write it with atom_style sphere")
    rows = atoms["rows"]
    if len(rows) != int(n_atoms):
        _fail(
            path,
            f"the Atoms section has {len(rows)} lines but the header announces "
            f"{int(n_atoms)} atoms (truncated file?)",
        )
    # atom-ID atom-type diameter density x y z [ix iy iz]
    data = np.empty((len(rows), 5))
    for k, (lineno, tokens) in enumerate(rows):
        if len(tokens) not in (7, 10):
            _fail(
                path,
                f"line {lineno}: {len(tokens)} columns; atom_style sphere has "
                "id type diameter density x y z [ix iy iz]",
            )
        data[k] = [_to_float(path, t, f"line {lineno}") for t in (*tokens[:3], *tokens[4:6])]
        if not data[k, 0].is_integer():
            _fail(path, f"line {lineno}: atom id {tokens[0]!r} is not an integer")
    _flat_z(path, np.array([_to_float(path, t[6], f"line {ln}") for ln, t in rows]))
    tokens_xy = [t for _, tokens in rows for t in tokens[4:6]] + xtok + ytok
    return _lammps_raw(
        path,
        data[:, 0],
        data[:, 3:5],
        0.5 * data[:, 2],
        xlo,
        xhi,
        ylo,
        yhi,
        _text_resolution(tokens_xy, data[:, 3:5]),
    )


def _lammps_raw(path, ids, position, radius, xlo, xhi, ylo, yhi, res, frame=0) -> _Raw:
    ids = np.asarray(ids)
    order = np.argsort(ids, kind="stable")
    ids = ids[order]
    dup = np.flatnonzero(ids[1:] == ids[:-1])
    if len(dup):
        _fail(path, f"atom id {int(ids[dup[0]])} appears twice")
    box = np.array([xhi - xlo, yhi - ylo], dtype=float)
    if not np.all(box > 0):
        _fail(path, f"box bounds x [{xlo}, {xhi}], y [{ylo}, {yhi}] are empty")
    pos = position[order] - np.array([xlo, ylo])
    return _Raw(pos, radius[order], box, (res, res, res), frame=frame, ids=ids.astype(np.int64))


# ---------------------------------------------------------------------------
# LAMMPS dump


def _read_lammps_dump(path, frame: int) -> _Raw:
    lines = _read_text(path)
    frames, current, i = [], None, 0
    while i < len(lines):
        line = lines[i].strip()
        if not line:
            i += 1
            continue
        if not line.startswith("ITEM:"):
            _fail(path, f"line {i + 1}: expected an 'ITEM:' line, got {line[:40]!r}")
        item = line[5:].strip()
        if item.startswith("TIMESTEP"):
            current = {"line": i + 1}
            frames.append(current)
            i += 2
        elif current is None:
            _fail(path, f"line {i + 1}: {item!r} before the first 'ITEM: TIMESTEP'")
        elif item.startswith("NUMBER OF ATOMS"):
            if i + 1 >= len(lines):
                _fail(path, f"line {i + 1}: the atom count is missing (truncated file?)")
            try:
                current["n"] = int(lines[i + 1].strip())
            except ValueError:
                _fail(path, f"line {i + 2}: {lines[i + 1].strip()!r} is not an atom count")
            i += 2
        elif item.startswith("BOX BOUNDS"):
            current["box"] = (i + 2, item.split()[2:], [ln.split() for ln in lines[i + 1 : i + 4]])
            i += 4
        elif item.startswith("ATOMS"):
            n = current.get("n")
            if n is None:
                _fail(path, f"line {i + 1}: ATOMS before NUMBER OF ATOMS")
            if i + 1 + n > len(lines):
                _fail(
                    path,
                    f"frame {len(frames) - 1} announces {n} atoms but only "
                    f"{len(lines) - i - 1} lines follow (truncated file?)",
                )
            current["atoms"] = (i + 2, item.split()[1:])
            i += 1 + n
        else:  # ITEM: UNITS, ITEM: TIME, ...: skip to the next item
            i += 1
            while i < len(lines) and not lines[i].lstrip().startswith("ITEM:"):
                i += 1
    index = _pick_frame(path, frame, len(frames))
    fr = frames[index]
    where = f"frame {index} (line {fr['line']})"
    if "box" not in fr or "atoms" not in fr:
        missing = "BOX BOUNDS" if "box" not in fr else "ATOMS"
        _fail(path, f"{where}: no 'ITEM: {missing}' (truncated file?)")
    box_line, flags, bounds = fr["box"]
    tilted = flags[:3] == ["xy", "xz", "yz"]
    if tilted:
        flags = flags[3:]
    if len(flags) >= 2 and not (flags[0] == "pp" and flags[1] == "pp"):
        _fail(path, f"{where}: boundary '{' '.join(flags)}' is not periodic in x and y")
    if len(bounds) < 3 or any(len(b) < (3 if tilted else 2) for b in bounds):
        _fail(path, f"{where}: BOX BOUNDS needs three lines of bounds (truncated file?)")
    (xlo, xhi), (ylo, yhi) = (
        [_to_float(path, t, f"line {box_line + k}") for t in bounds[k][:2]] for k in (0, 1)
    )
    if tilted:
        tilt = [_to_float(path, bounds[k][2], f"line {box_line + k}") for k in range(3)]
        if any(tilt):
            _fail(path, f"{where}: tilted box (xy xz yz = {tilt}); only rectangular boxes import")
    atom_line, names = fr["atoms"]
    lower = [c.lower() for c in names]
    pairs = (("x", "y"), ("xu", "yu"), ("xs", "ys"), ("xsu", "ysu"))
    found = [(x, y) for x, y in pairs if x in lower and y in lower]
    if not found:
        _fail(path, f"{where}: ATOMS has no x y (or xs ys, xu yu) columns: {names}")
    ix, iy = lower.index(found[0][0]), lower.index(found[0][1])
    scaled = found[0][0].startswith("xs")
    size = _size_column(names)
    if size is None or lower[size[0]] not in ("radius", "diameter"):
        _fail(path, f"{where}: ATOMS has no radius (or diameter) column: {names}")
    ir, factor = size
    iz = next((lower.index(z) for z in ("z", "zu", "zs", "zsu") if z in lower), None)
    iid = lower.index("id") if "id" in lower else None
    n = fr["n"]
    data = np.empty((n, 4))
    tokens_xy = []
    for k in range(n):
        lineno = atom_line + k
        tokens = lines[lineno - 1].split()
        if len(tokens) != len(names):
            _fail(path, f"line {lineno}: {len(tokens)} columns, ATOMS names {len(names)}")
        cols = (ix, iy, ir, iz if iz is not None else ix)
        data[k] = [_to_float(path, tokens[c], f"line {lineno}") for c in cols]
        tokens_xy += [tokens[ix], tokens[iy]]
    if iz is not None:
        _flat_z(path, data[:, 3])
    ids = np.arange(1, n + 1)
    if iid is not None:
        raw_ids = [lines[atom_line + k - 1].split()[iid] for k in range(n)]
        try:
            ids = np.array([int(t) for t in raw_ids])
        except ValueError:
            _fail(path, f"{where}: atom ids are not integers")
    position = data[:, :2].copy()
    res = _text_resolution(tokens_xy, position)
    if scaled:  # fractional coordinates: x = xlo + xs (xhi - xlo)
        length = np.array([xhi - xlo, yhi - ylo])
        position = np.array([xlo, ylo]) + position * length
        res = res * float(np.max(np.abs(length))) + 2.0**-53 * float(np.max(np.abs(position)))
    return _lammps_raw(path, ids, position, factor * data[:, 2], xlo, xhi, ylo, yhi, res, index)


_READERS = {
    "csv": _read_csv,
    "npy": _read_npy,
    "npz": _read_npz,
    "xyz": _read_xyz,
    "gsd": _read_gsd,
    "lammps-data": _read_lammps_data,
    "lammps-dump": _read_lammps_dump,
}


# ---------------------------------------------------------------------------
# the import


def _resolve_format(path: Path, format: str | None) -> str:
    if format is not None:
        name = str(format).lower().lstrip(".")
        name = _ALIASES.get(name, name)
        if name not in FORMATS:
            raise ValueError(
                f"unknown format= (--format) {format!r}; choose from {', '.join(FORMATS)}"
            )
        return name
    suffix = path.suffix.lower()
    if suffix not in _SUFFIX:
        known = " ".join(sorted(_SUFFIX))
        _fail(
            path,
            f"unknown file suffix {suffix or '(none)'!r}: pass format= (--format) "
            f"(suffixes: {known})",
        )
    return _SUFFIX[suffix]


def _resolve_box(path, file_box, box, resolution):
    if box is None:
        if file_box is None:
            hint = {
                ".npy": "an .npy array holds no box",
                ".npz": "the archive has no 'box_length' (or 'box') array",
            }.get(Path(path).suffix.lower(), "the file has no '# box: Lx Ly' line")
            _fail(path, f"no box: {hint}; pass box=(Lx, Ly) (--box Lx Ly)")
        return np.asarray(file_box, dtype=float), resolution
    arg = np.asarray(box, dtype=float).ravel()
    if arg.size not in (1, 2):
        raise ValueError(f"box= (--box) must be (Lx, Ly) or one L, got {box!r}")
    arg = np.resize(arg, 2)
    if not np.all(np.isfinite(arg)) or np.any(arg <= 0):
        raise ValueError(f"box lengths must be positive and finite, got {arg.tolist()}")
    if file_box is not None:
        file_box = np.asarray(file_box, dtype=float)
        if np.any(np.abs(file_box - arg) > 2.0 * resolution + 1e-12 * np.abs(arg)):
            _fail(
                path,
                f"the box argument {arg.tolist()} disagrees with the file's box "
                f"{file_box.tolist()}",
            )
    return arg, 2.0**-53 * float(np.max(arg))


def _check_values(path, position, radius, box, ids) -> None:
    def fail(message: str):
        _fail(path, message)

    def label(k: int) -> str:
        return _label(k, ids)

    if len(radius) == 0:
        fail("no particles")
    check_box(box, fail)
    check_finite("position", position, fail, label)
    check_radii(radius, fail, label)
    check_box_size(radius, box, fail)


def _label(k, ids) -> str:
    return f"disk {k}" if ids is None else f"disk {k} (atom id {ids[k]})"


def _pair(i, j, ids) -> str:
    if ids is None:
        return f"disks {i} and {j}"
    return f"disks {i} and {j} (atom ids {ids[i]} and {ids[j]})"


def _wrap(position: np.ndarray, box: np.ndarray) -> np.ndarray:
    wrapped = np.mod(position, box)
    # a value just below 0 wraps onto box itself after rounding: it is 0
    return np.where(wrapped >= box, wrapped - box, wrapped)


@dataclass(frozen=True)
class _Split:
    contact: np.ndarray  # mask over the near pairs
    contact_gap_max: float
    open_gap_min: float
    separation: float
    tolerance: float


def _splits(gap: np.ndarray, cutoff: float, floor: float):
    """Candidate splits of the near pairs into contacts and open pairs, widest first.

    The pairs with ``gap < cutoff`` are sorted by ``|gap|``; splitting after the
    k-th is scored by the ratio of the (k+1)-th to the k-th value, each floored
    at the gap precision. An overlapping pair is a contact candidate, never an
    open pair: only splits with every overlapping pair below them are yielded.
    Yields :class:`_Split` objects, built on demand.
    """
    absgap = np.abs(gap)
    near = np.flatnonzero(gap < cutoff)
    order = near[np.argsort(absgap[near], kind="stable")]
    beyond = gap[gap >= cutoff]
    following = float(beyond.min()) if len(beyond) else math.inf
    sorted_gaps = np.append(absgap[order], following)
    overlapping = np.flatnonzero(gap[order] < 0)
    fewest = int(overlapping[-1]) + 1 if len(overlapping) else 1
    for k in widest_gap_splits(sorted_gaps, n_candidates=len(order), floor=floor):
        # k contacts: order[:k]
        if k < fewest:
            continue
        contact = np.zeros(len(gap), dtype=bool)
        contact[order[:k]] = True
        yield _split_of(gap, contact, floor)


def _split_of(gap: np.ndarray, contact: np.ndarray, floor: float) -> _Split:
    cmax = float(np.abs(gap[contact]).max()) if contact.any() else 0.0
    omin = float(gap[~contact].min()) if (~contact).any() else math.inf
    separation = gap_separation(cmax, omin, floor=floor)
    if not math.isfinite(omin):
        tolerance = 10.0 * max(cmax, floor)
    else:
        tolerance = math.sqrt(max(cmax, floor) * max(omin, cmax, floor))
    return _Split(contact, cmax, omin, separation, tolerance)


def _call_string(path, **kwargs) -> str:
    args = [repr(str(path))] + [f"{k}={v!r}" for k, v in kwargs.items() if v is not None]
    return f"import_packing({', '.join(args)})"


def import_packing(
    path: str | os.PathLike,
    *,
    format: str | None = None,
    box=None,
    gap_tol: float | None = None,
    overlap_tol: float = 1e-8,
    frame: int = -1,
    convention: str | None = None,
    jam: bool = False,
    call: str | None = None,
) -> ImportResult:
    """Import a packing written by another code, with its contacts read off the gaps.

    Parameters
    ----------
    path : path-like
        The file: CSV or whitespace text (``.csv .txt .dat``: columns x, y,
        radius, an optional header line, the box from a ``# box: Lx Ly``
        comment), NumPy (``.npy`` (N, 3) array; ``.npz`` with ``position``,
        ``radius`` and ``box_length`` or ``box``), extended XYZ (``.xyz
        .extxyz``), GSD (``.gsd``, HOOMD-blue), a LAMMPS data file (``.data
        .lmp``, atom_style sphere) or dump (``.dump .lammpstrj``).
    format : str, optional
        One of :data:`FORMATS` (``"csv"``, ``"npy"``, ``"npz"``, ``"xyz"``,
        ``"gsd"``, ``"lammps-data"``, ``"lammps-dump"``); by default from the suffix.
    box : float or (float, float), optional
        The periodic box ``(Lx, Ly)`` in the file's units, for files that hold
        none (``.npy``, text without a box line); checked against the file's
        box where it has one, and then used (it may be more precise).
    gap_tol : float, optional
        Pairs with ``gap <= gap_tol`` (in largest radii; every overlapping pair)
        are contacts. By default the tolerance sits at the widest jump in the
        sorted ``|gaps|`` that has every overlapping pair below it, which must be
        at least ``MIN_SEPARATION`` (100) wide.
    overlap_tol : float
        Largest overlap accepted (in largest radii; the packing file allows 1e-8).
    frame : int
        Frame of a trajectory (XYZ, GSD, LAMMPS dump); the last by default.
    convention : {"jammed", "paper"}, optional
        The contact convention wanted. ``None`` keeps whatever the Maxwell count
        is (recorded in ``attrs["convention"]``, whatever it says). Otherwise,
        among the clean splits of the gaps, the widest with that count is
        chosen (a paper-convention file's opened contact, gap ~1e-9, is a
        contact by the widest split); a jammed packing asked for as ``"paper"``
        has its weakest contact opened (:func:`~packings.to_paper_convention`);
        any other mismatch is refused.
    jam : bool
        Take a packing of soft disks at a small positive pressure (overlapping,
        as LAMMPS, HOOMD-blue and jax-md jam) to a nearby exact jamming point
        first (:func:`~packings.rejam.nearby_jamming_point`): the file's order,
        box and radius ratios are kept, the radii scaled by one common factor;
        the contacts are then those of the jamming point. ``overlap_tol`` does
        not apply, and ``gap_tol`` cannot be given.
    call : str, optional
        The command or call recorded in the provenance (default: this call).

    Returns
    -------
    ImportResult
        The packing (largest radius 1, positions wrapped into ``[0, L)``) and the
        gap report.

    Raises
    ------
    PackingImportError
        With a one-line message naming the file and the problem: an unknown
        suffix, no box, unreadable or truncated data, non-finite positions,
        radii that are not positive, a box smaller than four largest diameters,
        overlaps beyond ``overlap_tol``, contacts not separated from open
        pairs, contacts that are not closed.
    ValueError
        For bad arguments (``format``, ``box``, ``convention``, tolerances).
    """
    path = Path(path)
    fmt = _resolve_format(path, format)
    if convention is not None and convention not in CONVENTIONS:
        raise ValueError(
            f"unknown convention= (--convention) {convention!r}; choose from {CONVENTIONS}"
        )
    if gap_tol is not None and not 0 <= gap_tol < _OPEN_REACH:
        raise ValueError(f"gap_tol = {gap_tol} (--gap-tol) must lie in [0, {_OPEN_REACH:g})")
    if not overlap_tol >= 0:
        raise ValueError(f"overlap_tol = {overlap_tol} (--overlap-tol) must be non-negative")
    if jam and gap_tol is not None:
        raise ValueError(
            "gap_tol (--gap-tol) does not apply with jam=True (--jam): the contacts are "
            "those of the jamming point"
        )
    if not path.is_file():
        _fail(path, "no such file")
    raw = _READERS[fmt](path, frame)
    res_pos, res_r, res_box = raw.resolution
    box_file_units, res_box = _resolve_box(path, raw.box, box, res_box)
    _check_values(path, raw.position, raw.radius, box_file_units, raw.ids)

    # the toolkit's unit: the largest radius
    unit = float(raw.radius.max())
    radius = raw.radius / unit
    box_length = box_file_units / unit
    position = _wrap(raw.position / unit, box_length)
    # a gap is off by at most |d(x_j - x_i)| + |d(a_i + a_j)| + |d(L)| (a pair
    # across the boundary), <= 2 sqrt(2) res_pos + 2 res_r + res_box, plus the
    # double roundoff of gaps computed at coordinates up to L (refine.py's floor)
    precision = (3.0 * res_pos + 2.0 * res_r + res_box) / unit
    precision += 32.0 * _EPS64 * max(float(box_length.max()), 1.0)
    n = len(radius)
    ids = raw.ids
    jammed = None
    if jam:
        jammed = _jam(path, position, radius, box_length, precision)
        # the file's box and order; its radii times the scale; exact doubles now
        position, box_length = _wrap(jammed.position, jammed.box), jammed.box
        unit *= jammed.radius_scale
        precision = 32.0 * _EPS64 * max(float(box_length.max()), 1.0)

    geo = near_pairs(position, radius, box_length, _OPEN_REACH)
    overlap_max = float(max(0.0, -geo.gap.min())) if len(geo.gap) else 0.0
    if jammed is not None:
        overlap_max = jammed.overlap_max
    limit = max(overlap_tol, precision)
    if len(geo.gap) and -geo.gap.min() > limit:
        k = int(np.argmin(geo.gap))
        beyond = f"overlap_tol {overlap_tol:g} (--overlap-tol)"
        if precision > overlap_tol:
            beyond += f" and the file's precision {precision:.2g}"
        _fail(
            path,
            f"{_pair(geo.i[k], geo.j[k], ids)} overlap by {-geo.gap[k]:.3g} "
            f"(beyond {beyond}, in largest radii): not a packing of hard disks",
        )
    cutoff = _CUTOFF_DIAMETERS * 2.0 * float(np.mean(radius))

    def count_of(split):
        ci, cj = geo.i[split.contact], geo.j[split.contact]
        rattler, kept = backbone(n, ci, cj)
        return ci, cj, rattler, kept, maxwell_count(int(kept.sum()), int((~rattler).sum()))

    if jammed is not None:
        # the jamming point's force-bearing contacts, not a split of its gaps
        split = _jammed_split(geo, jammed, n, precision)
        ci, cj, rattler, kept, count = count_of(split)
    elif gap_tol is not None:
        # an overlapping pair is a contact candidate, whatever its overlap
        split = _split_of(geo.gap, geo.gap <= gap_tol, precision)
        split = _Split(
            split.contact,
            split.contact_gap_max,
            split.open_gap_min,
            split.separation,
            float(gap_tol),
        )
        if not split.contact.any():
            _fail(path, f"no pair has |gap| <= gap_tol {gap_tol:g} (--gap-tol): no contacts")
        ci, cj, rattler, kept, count = count_of(split)
    else:
        if not np.any(geo.gap < cutoff):
            _fail(path, f"no pair is within {cutoff:.3g} of touching: not a jammed packing")
        splits = _splits(geo.gap, cutoff, precision)
        split = next(splits)
        if split.separation < MIN_SEPARATION:
            _fail(
                path,
                "contacts are not separated from open pairs: at the widest split the "
                f"largest contact gap is {split.contact_gap_max:.3g} and the smallest open gap "
                f"{split.open_gap_min:.3g} (ratio {split.separation:.3g}, at least "
                f"{MIN_SEPARATION:g} needed; the file's gap precision is {precision:.2g}); "
                "pass gap_tol (--gap-tol) to choose the contacts",
            )
        ci, cj, rattler, kept, count = count_of(split)
        if convention is not None and count != convention:
            for other in splits:
                if other.separation < MIN_SEPARATION:
                    break
                found = count_of(other)
                if found[-1] == convention:
                    split, (ci, cj, rattler, kept, count) = other, found
                    break

    if not kept.any():
        _fail(
            path,
            f"the {int(split.contact.sum())} contacts (|gap| <= {split.contact_gap_max:.3g}) "
            "leave no rigid backbone: every disk is a rattler",
        )
    # contacts must be closed to the packing file's limit; contacts known only
    # to a coarser precision are refined onto their exact jamming point
    cgap = geo.gap[split.contact]
    refined, displacement = False, 0.0
    residual = float(np.abs(cgap[kept]).max(initial=0.0))
    worst_overlap = float(-cgap.min())
    if residual > CONTACT_GAP_LIMIT or worst_overlap > overlap_tol:
        k = int(np.argmax(np.abs(cgap)))
        if split.contact_gap_max > precision:
            what = (
                f"overlap by {-cgap[k]:.3g} (beyond overlap_tol {overlap_tol:g} (--overlap-tol))"
                if cgap[k] < 0
                else f"have gap {cgap[k]:.3g}"
            )
            _fail(
                path,
                f"{_pair(ci[k], cj[k], ids)}, a contact, {what}, while the packing file needs "
                f"contacts closed to {CONTACT_GAP_LIMIT:g} and the file's numbers are good to "
                f"{precision:.2g}: the contacts are not closed",
            )
        from .refine import refine_jamming_point

        ref = refine_jamming_point(position, radius, box_length, ci, cj)
        if not ref.converged:
            _fail(
                path,
                f"the contacts are closed only to the file's precision ({precision:.2g}) and "
                f"could not be refined onto an exact jamming point: {ref.reason}",
            )
        new_box = ref.box
        new = _wrap(
            _settle_rattlers(ref.position, radius, new_box, rattler, precision, overlap_tol),
            new_box,
        )
        displacement = float(
            np.max(np.linalg.norm(minimum_image(new - position, new_box), axis=1))
        )
        position, box_length, refined = new, new_box, True
    final = near_pairs(position, radius, box_length, -overlap_tol)
    if len(final.gap):
        k = int(np.argmin(final.gap))
        _fail(
            path,
            f"{_pair(final.i[k], final.j[k], ids)} overlap by {-final.gap[k]:.3g} "
            f"(beyond overlap_tol {overlap_tol:g} (--overlap-tol)): not a packing of hard disks",
        )

    call = (
        call
        if call is not None
        else _call_string(
            path,
            format=format,
            box=None if box is None else np.asarray(box, dtype=float).ravel().tolist(),
            gap_tol=gap_tol,
            frame=frame,
            convention=convention,
            jam=jam or None,
        )
    )
    attrs = {
        "protocol": "imported",
        "convention": count,
        "seed": -1,
        "source": str(path),
        "format": fmt,
        "frame": int(raw.frame),
        "length_unit": unit,
        "contact_gap_tolerance": float(split.tolerance),
        "largest_contact_gap": float(split.contact_gap_max),
        "smallest_open_gap": float(split.open_gap_min),
        "gap_separation": float(split.separation),
        "largest_overlap": overlap_max,
        "gap_precision": float(precision),
        "refined": int(refined),
        "refined_displacement": displacement,
        "opened_contact_gap": 0.0,
        **(_jam_attrs(jammed) if jammed is not None else {}),
        **provenance(call),
    }
    packing = Packing(
        position=position,
        radius=radius,
        box_length=np.asarray(box_length, dtype=float),
        rattler=rattler,
        contact_i=ci[kept].astype(np.int64),
        contact_j=cj[kept].astype(np.int64),
        attrs=attrs,
    )
    if convention is not None and count != convention:
        if convention == "paper" and count == "jammed":
            from .generate import MaxwellCountError, to_paper_convention

            try:
                packing = to_paper_convention(packing)
            except (MaxwellCountError, ValueError, RuntimeError) as exc:
                _fail(path, f"opening the weakest contact for the paper convention failed: {exc}")
        else:
            _fail(
                path,
                f"Nc = {packing.n_contacts} with M = {packing.n_backbone} is {count}, "
                f"not the {convention} convention",
            )
    try:
        _validate(packing.to_dataset(), str(path))
    except PackingImportError:
        raise
    except PackingFileError as exc:
        raise PackingImportError(str(exc)) from exc
    return ImportResult(
        packing=packing,
        format=fmt,
        contact_gap_max=float(split.contact_gap_max),
        open_gap_min=float(split.open_gap_min),
        separation=float(split.separation),
        overlap_max=overlap_max,
        n_contacts=packing.n_contacts,
        n_rattlers=int(packing.rattler.sum()),
        gap_tol=float(split.tolerance),
        gap_precision=float(precision),
        refined=refined,
        displacement_max=displacement,
        jam=jammed,
    )


def _settle_rattlers(position, radius, box, rattler, precision, overlap_tol):
    """After a refinement: push rattlers off the cage they overlap, by at most 10 precisions.

    The overlap left is at most the file's precision plus the refinement's
    displacement (of the same order), so a trust region ten times the precision
    clears it; :func:`~packings.refine.separate_rattlers` maximises the smallest
    gap of every pair that involves a rattler within it.
    """
    geo = near_pairs(position, radius, box, 0.0)
    touching = (rattler[geo.i] | rattler[geo.j]) & (geo.gap < -overlap_tol)
    if not touching.any():
        return position
    from .refine import separate_rattlers

    return separate_rattlers(position, radius, box, rattler, delta=max(10.0 * precision, 1e-6))


def _jam(path, position, radius, box, precision) -> NearbyJammingPoint:
    """The file's soft packing at a nearby jamming point, or a one-line refusal."""
    from .lp import LPError
    from .rejam import JammingPointError, nearby_jamming_point

    try:
        return nearby_jamming_point(position, radius, box, touch_tol=precision)
    except (JammingPointError, LPError) as exc:
        _fail(path, f"cannot be taken to a jamming point (jam=True, --jam): {exc}")


def _jammed_split(geo, jammed: NearbyJammingPoint, n: int, precision: float) -> _Split:
    """The near pairs split into the jamming point's contacts and open pairs; the
    pairs that touch at zero force are neither (see :mod:`packings.rejam`)."""
    key = geo.i * n + geo.j
    net = jammed.contacts
    contact = np.isin(key, net.contact_i * n + net.contact_j)
    zero = np.isin(key, jammed.zero_force_i * n + jammed.zero_force_j)
    return _split_of(np.where(zero, np.inf, geo.gap), contact, precision)


def _jam_attrs(jammed: NearbyJammingPoint) -> dict:
    """The packing attributes that record how the file was taken to its jamming point."""
    attrs = {
        "jam": 1,
        "jam_radius_scale": jammed.radius_scale,
        "jam_displacement_max": jammed.displacement_max,
        "jam_displacement_rms": jammed.displacement_rms,
        "jam_contacts_kept": jammed.contacts_kept,
        "jam_contacts_gained": jammed.contacts_gained,
        "jam_contacts_lost": jammed.contacts_lost,
        "jam_touch_tol": jammed.touch_tol,
        "jam_n_lp": jammed.n_lp,
        "jam_zero_force_pairs": len(jammed.zero_force_i),
    }
    if len(jammed.zero_force_i):
        attrs["jam_zero_force_i"] = jammed.zero_force_i
        attrs["jam_zero_force_j"] = jammed.zero_force_j
    return attrs
