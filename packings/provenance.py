"""Provenance attributes carried by every file the toolkit writes."""

from __future__ import annotations

import ast
import hashlib
import platform
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path

__all__ = ["protocol_fingerprint", "provenance", "same_packings"]

_PACKAGES = (
    "transmissibility",
    "numpy",
    "scipy",
    "highspy",
    "highspy-extras",
    # the compiled FIRE kernel: files are bit-identical only for the same compiled code
    "numba",
    "xarray",
    "h5netcdf",
)
# what decides a packing bit for bit besides the toolkit's own code
_PROTOCOL_PACKAGES = ("numpy", "scipy", "highspy", "highspy-extras", "numba")
# the entry point of every jamming protocol; the modules it imports are followed from it
_PROTOCOL_ROOT = "protocols/generate.py"
# modules the protocols import that compute nothing a packing is made of (file I/O,
# checks that refuse, progress bars, this module): their changes keep the fingerprint
_NOT_ARITHMETIC = frozenset(
    {
        "_support/progress.py",
        "_support/validation.py",
        "io/files.py",
        "io/formats.py",
        "provenance.py",
    }
)


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def _statements(body: list[ast.stmt]):
    """Every statement of a block, at any depth (statements only: a fraction of the nodes)."""
    for stmt in body:
        yield stmt
        for field in ("body", "orelse", "finalbody"):
            yield from _statements(getattr(stmt, field, []))
        for handler in getattr(stmt, "handlers", []):
            yield from _statements(handler.body)


def _is_docstring(stmt: ast.stmt) -> bool:
    return (
        isinstance(stmt, ast.Expr)
        and isinstance(stmt.value, ast.Constant)
        and isinstance(stmt.value.value, str)
    )


def _module_file(base: Path, dotted: str) -> Path | None:
    path = base.joinpath(*dotted.split("."))
    for candidate in (path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _normalised(path: Path, root: Path) -> tuple[str, set[Path]]:
    """A module's syntax without docstrings, and the files of ``root`` it imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    imports = set()
    for block in [tree, *_statements(tree.body)]:
        body = getattr(block, "body", None)
        if isinstance(body, list) and body and _is_docstring(body[0]):
            body[0] = ast.Pass()
        if isinstance(block, ast.ImportFrom) and block.level > 0:
            base = path.parents[block.level - 1]
            names = [block.module] if block.module else [a.name for a in block.names]
            found = (_module_file(base, n) for n in names)
            imports.update(f for f in found if f is not None and root in f.parents)
    return ast.dump(tree), imports


@lru_cache(maxsize=1)
def protocol_fingerprint() -> str:
    """A hash of everything that decides a generated packing bit for bit.

    The code of every module the jamming protocols run (``packings.protocols.generate`` and what it
    imports inside ``packings``, compared as syntax trees without docstrings, so comments,
    formatting and documentation do not change it), and the versions of NumPy, SciPy,
    HiGHS and numba and of Python. Two installations with the same fingerprint give the
    same packing for the same seed; a shipped dataset whose fingerprint differs from the
    running code's was made by other code.

    Returns
    -------
    str
        16 hexadecimal digits (the start of a SHA-256 digest).
    """
    return _fingerprint(Path(__file__).resolve().parent)


def _fingerprint(root: Path) -> str:
    code: dict[Path, str] = {}
    todo = [root / _PROTOCOL_ROOT]
    while todo:
        path = todo.pop()
        if path not in code and path.relative_to(root).as_posix() not in _NOT_ARITHMETIC:
            code[path], imports = _normalised(path, root)
            todo.extend(imports)
    digest = hashlib.sha256()
    for path in sorted(code):  # an order that does not depend on string hashing
        digest.update(f"{path.relative_to(root).as_posix()}\n{code[path]}\n".encode())
    for name in _PROTOCOL_PACKAGES:
        digest.update(f"{name}=={_version(name)}\n".encode())
    digest.update(f"python=={platform.python_version()}\n".encode())
    return digest.hexdigest()[:16]


# Pairs of fingerprints shown by experiment to make the same packings bit for bit
# (tests/benchmarks/bench_reproduce.py --certify writes them): a data file, not code
_LINEAGE = "fingerprints.toml"


def same_packings(fingerprint: str) -> bool:
    """Whether data whose packings were made under ``fingerprint`` is what this code makes.

    True for this code's own fingerprint, and for an older one that
    ``packings/fingerprints.toml`` records as making the same packings bit for bit,
    directly or through a chain of such records. Each record is written by
    ``tests/benchmarks/bench_reproduce.py --certify`` only when every one of its cases
    (every protocol and convention, N from 64 to 4096) came out identical under both codes;
    a code change that alters a packing never gets one.

    Parameters
    ----------
    fingerprint : str
        A ``protocol_fingerprint`` attribute read from a file or store.

    Returns
    -------
    bool
    """
    return fingerprint in _same_as(Path(__file__).resolve().parent, protocol_fingerprint())


def _same_as(root: Path, current: str) -> set[str]:
    """``current`` and every fingerprint the lineage file under ``root`` links to it."""
    import tomllib

    path = root / _LINEAGE
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    records = tomllib.loads(text).get("same", [])
    known, todo = set(), [current]
    while todo:
        here = todo.pop()
        if here not in known:
            known.add(here)
            todo.extend(r["same_as"] for r in records if r["fingerprint"] == here)
    return known


def provenance(call: str | None = None) -> dict[str, str]:
    """Versions of the toolkit and its numerical dependencies, and the command or call.

    Parameters
    ----------
    call : str, optional
        The command line or Python call that produced the result; defaults to ``sys.argv``.

    Returns
    -------
    dict of str to str
        ``version_<package>`` for the toolkit and each numerical dependency,
        ``version_python``, ``protocol_fingerprint`` (:func:`protocol_fingerprint`) and
        ``call``.
    """
    attrs = {f"version_{name.replace('-', '_')}": _version(name) for name in _PACKAGES}
    attrs["version_python"] = platform.python_version()
    attrs["protocol_fingerprint"] = protocol_fingerprint()
    attrs["call"] = call if call is not None else " ".join(sys.argv)
    return attrs
