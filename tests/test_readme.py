"""The README's and the quickstart's commands as a new user runs them.

Each document's shell commands (its ```console blocks), then its Python snippets
(its ```python blocks, in order, as one script), run in ONE fresh directory, as
subprocesses of the installed ``transmissibility`` and ``python``: an output or a
cache that a command leaves in the working directory under the name of an
importable package would shadow that package for the snippet that follows.
Select these tests with ``pytest -m readme``.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
# the environment running the tests: its executables are the ones a user has
BIN = Path(sys.executable).parent

pytestmark = pytest.mark.readme

# `study run paper` takes 7.7 minutes on two workers; the shipped `small` spec goes
# through the same commands, store, packing cache and figures in seconds
PAPER, SMALL = "study run paper ", "study run small "
# one command's budget: the slowest (the study) takes about half a minute on two
# busy cores
TIMEOUT = 300


def _blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", text, flags=re.S | re.M)


def _shell_commands(doc: Path) -> list[str]:
    lines = [line for b in _blocks(doc.read_text(), "console") for line in b.splitlines()]
    commands = [line[2:] for line in lines if line.startswith("$ transmissibility ")]
    return [c.replace(PAPER, SMALL) for c in commands]


def _environment() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MPLBACKEND")}
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return env


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        args, cwd=cwd, env=_environment(), capture_output=True, text=True, timeout=TIMEOUT
    )


def _check_document(doc: Path, cwd: Path) -> str:
    """Run ``doc``'s shell commands, then its Python snippets; the snippets' output."""
    commands = _shell_commands(doc)
    assert commands, f"{doc.name} has no shell commands"
    for command in commands:
        done = _run(["bash", "-c", command], cwd)
        # a clean run prints what it wrote on stdout and nothing on stderr: no
        # traceback, no warning
        assert (done.returncode, done.stderr) == (0, ""), f"{command}\n{done.stderr}"
    script = "\n".join(_blocks(doc.read_text(), "python"))
    assert script, f"{doc.name} has no Python snippet"
    done = _run([str(BIN / "python"), "-c", script], cwd)
    assert (done.returncode, done.stderr) == (0, ""), done.stderr
    return done.stdout


def _ends_with_the_counts(out: str) -> bool:
    """The snippets end printing the strip rates, then the transmitting and finite counts."""
    *_, n_transmitting, n_finite = out.split()
    return n_transmitting.isdigit() and n_finite.isdigit()


def test_readme_quickstart_then_its_python_snippet(tmp_path):
    out = _check_document(ROOT / "README.md", tmp_path)
    assert np.isfinite(float(out.split()[0]))  # chi W, first
    assert _ends_with_the_counts(out)


def test_quickstart_commands_then_its_python_snippets(tmp_path):
    out = _check_document(ROOT / "docs" / "quickstart.md", tmp_path)
    assert _ends_with_the_counts(out)
