"""The notebook runs from top to bottom with the installed toolkit (its code cells, in order)."""

import json
from pathlib import Path

NOTEBOOK = Path(__file__).parents[1] / "notebooks" / "strip_argument.ipynb"


def test_strip_argument_notebook_runs(tmp_path, monkeypatch, capsys):
    nb = json.loads(NOTEBOOK.read_text())
    code = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    assert code, "the notebook has no code cells"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for cell in code:
        exec(compile(cell, str(NOTEBOOK), "exec"), namespace)
    # the notebook's own check: strips and direct agree below the direct floor,
    # to rounding (eps times the condition of the modes, ~1e-12 here)
    assert abs(namespace["diff"]).max() < 1e-9
    assert (tmp_path / "strip_spectrum.png").stat().st_size > 0
    assert "exponents below the direct floor" in capsys.readouterr().out
