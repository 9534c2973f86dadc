"""Every notebook runs top to bottom through a real Jupyter kernel and shows its figures inline."""

from pathlib import Path

import pytest

NOTEBOOKS = {p.stem: p for p in sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))}


@pytest.fixture(scope="module")
def executed():
    """Each notebook executed once, by a fresh ipykernel of this interpreter, in the
    notebooks directory (as a reader runs it: its data are in notebooks/data)."""
    import nbformat
    from nbclient import NotebookClient

    cache = {}

    def run(name):
        if name not in cache:
            path = NOTEBOOKS[name]
            nb = nbformat.read(path, as_version=4)
            # any cell error raises CellExecutionError, which fails the test
            NotebookClient(
                nb,
                timeout=600,
                kernel_name="python3",
                resources={"metadata": {"path": str(path.parent)}},
            ).execute()
            cache[name] = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
        return cache[name]

    return run


@pytest.mark.parametrize("name", sorted(NOTEBOOKS))
def test_notebook_runs_and_shows_figures(executed, name):
    outputs = executed(name)
    assert not [o for o in outputs if o.output_type == "error"]
    figures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert figures, f"{name} shows no figure inline"


def test_strip_argument_notebook_checks_itself(executed):
    """The notebook's own check: strips and direct agree below the direct floor, and
    print the same partition of the free modes."""
    text = "".join(
        o.get("text", "") for o in executed("strip_argument") if o.output_type == "stream"
    )
    assert "rates below the direct floor" in text
    line = next(x for x in text.splitlines() if x.startswith("partition:"))
    strips, direct = line.split("strips ")[1].split(", direct ")
    assert strips.strip() == direct.strip()


@pytest.mark.parametrize("name", sorted(NOTEBOOKS))
def test_notebook_prints_no_warning(executed, name):
    """A clean run warns of nothing (a progress bar that wants ipywidgets, a deprecation)."""
    warned = [
        o["text"]
        for o in executed(name)
        if o.output_type == "stream" and o.name == "stderr" and "Warning" in o["text"]
    ]
    assert not warned, f"{name} printed: {warned[0]}"
