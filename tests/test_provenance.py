"""Provenance: versions, and the fingerprint of the code that decides a packing bit for bit."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from packings.provenance import (
    _fingerprint,
    _same_as,
    protocol_fingerprint,
    provenance,
    same_packings,
)

PACKINGS = Path(__file__).resolve().parents[1] / "packings"


@pytest.fixture
def package_copy(tmp_path) -> Path:
    copy = tmp_path / "packings"
    shutil.copytree(PACKINGS, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text, f"{old!r} not in {path.name}"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def test_provenance_names_the_compiled_kernel_and_the_fingerprint():
    attrs = provenance("a call")
    assert attrs["version_numba"] not in ("", "not installed")
    assert attrs["protocol_fingerprint"] == protocol_fingerprint()
    assert attrs["call"] == "a call"


def test_fingerprint_does_not_depend_on_string_hashing():
    code = "from packings.provenance import protocol_fingerprint; print(protocol_fingerprint())"
    seen = set()
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        assert run.returncode == 0, run.stderr
        seen.add(run.stdout.strip())
    assert seen == {protocol_fingerprint()}


def test_documentation_and_comments_leave_the_fingerprint(package_copy):
    before = _fingerprint(package_copy)
    slp = package_copy / "protocols" / "slp.py"
    text = slp.read_text(encoding="utf-8")
    # a module docstring, a comment and blank lines: nothing that runs
    slp.write_text('"""Reworded."""\n# a comment\n\n' + text.split('"""', 2)[2], encoding="utf-8")
    assert _fingerprint(package_copy) == before


@pytest.mark.parametrize(
    ("module", "old", "new"),
    [
        # the entry point, a module reached only through others, and one outside
        # protocols/ reached through a parent-relative import
        ("protocols/generate.py", "import numpy as np", "import numpy as np\n_CHANGED = 1"),
        ("protocols/_kernels.py", "import numpy as np", "import numpy as np\n_CHANGED = 1"),
        ("geometry.py", "import numpy as np", "import numpy as np\n_CHANGED = 1"),
    ],
)
def test_a_change_of_code_changes_the_fingerprint(package_copy, module, old, new):
    before = _fingerprint(package_copy)
    _edit(package_copy / module, old, new)
    assert _fingerprint(package_copy) != before


def test_file_writing_leaves_the_fingerprint(package_copy):
    """A module the protocols import only to write files computes nothing a packing is
    made of: rewording its messages keeps the fingerprint (and the shipped data valid)."""
    before = _fingerprint(package_copy)
    _edit(package_copy / "io" / "files.py", "import uuid", "import uuid\n_CHANGED = 1")
    assert _fingerprint(package_copy) == before


def test_a_certified_fingerprint_makes_the_same_packings(package_copy):
    """The lineage links a fingerprint to older ones, through chains, and to nothing else."""
    (package_copy / "fingerprints.toml").write_text(
        '[[same]]\nfingerprint = "c"\nsame_as = "b"\n\n'
        '[[same]]\nfingerprint = "b"\nsame_as = "a"\n\n'
        '[[same]]\nfingerprint = "x"\nsame_as = "c"\n',
        encoding="utf-8",
    )
    assert _same_as(package_copy, "c") == {"a", "b", "c"}
    # a record says the newer code makes the older packings, not the reverse
    assert _same_as(package_copy, "a") == {"a"}
    assert _same_as(package_copy, "x") == {"a", "b", "c", "x"}
    (package_copy / "fingerprints.toml").unlink()
    assert _same_as(package_copy, "c") == {"c"}


def test_this_codes_fingerprint_is_its_own_and_no_other():
    assert same_packings(protocol_fingerprint())
    assert not same_packings("0000000000000000")
