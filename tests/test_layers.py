"""The layers import downwards only: packings <- transfer, theory <- transmissibility."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
# what each layer may import of the toolkit
ALLOWED = {
    "packings": {"packings"},
    "theory": {"theory", "packings"},
    "transfer": {"transfer", "packings"},
    "transmissibility": {"transmissibility", "packings", "transfer", "theory"},
}


def _toolkit_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names & set(ALLOWED)


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layer_imports_only_downwards(layer):
    offending = {
        str(path.relative_to(ROOT)): sorted(_toolkit_imports(path) - ALLOWED[layer])
        for path in (ROOT / layer).rglob("*.py")
    }
    assert not {k: v for k, v in offending.items() if v}


def _application_imports(path: Path) -> set[str]:
    """The modules of the application package that ``path`` imports."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = "transmissibility." * node.level + (node.module or "")
            names |= {f"{base}.{a.name}".replace("..", ".") for a in node.names}
    return {n.split(".")[1] for n in names if n.startswith("transmissibility.")}


@pytest.mark.parametrize(
    ("module", "forbidden"), [("demo", {"cli"}), ("runs", {"cli", "demo"}), ("figures", {"cli"})]
)
def test_the_command_line_sits_on_top_of_the_application(module, forbidden):
    """The CLI may call the demo and the runs; they never import the CLI (nor the runs
    the demo): what a command computes is callable without its argument parsing."""
    path = ROOT / "transmissibility" / f"{module}.py"
    assert not _application_imports(path) & forbidden


def _sibling_imports(path: Path) -> set[str]:
    """The sibling modules that ``path`` imports relatively, anywhere in it (a function's
    import and a type checker's count too: a reader follows them all the same)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            names |= {node.module.split(".")[0]} if node.module else {a.name for a in node.names}
    return names


def test_transfer_has_no_import_circle():
    """No module of transfer imports, however indirectly, one that imports it: the shared
    constants and the registry sit below the modules that read them."""
    from graphlib import CycleError, TopologicalSorter

    modules = {p.stem: p for p in (ROOT / "transfer").glob("*.py") if p.stem != "__init__"}
    graph = {name: _sibling_imports(path) & set(modules) for name, path in modules.items()}
    try:
        tuple(TopologicalSorter(graph).static_order())
    except CycleError as exc:
        pytest.fail(f"an import circle in transfer: {' -> '.join(exc.args[1])}")


HEAVY = ("scipy.stats", "matplotlib", "sympy", "mpmath")


@pytest.mark.parametrize(
    "code",
    [
        "import packings",
        "import transfer, theory, transmissibility.cli",
        "from packings import generate_packing, read_packing, write_packing, find_contacts",
        "from transfer import analyze_modes, strip_decay_rates, cut_packing",
    ],
)
def test_imports_stay_light(code):
    """Importing a layer (or what a command needs of it) loads neither scipy.stats,
    matplotlib, sympy nor mpmath: each is imported where it is used."""
    import subprocess
    import sys

    probe = f"{code}; import sys; print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_every_package_is_in_the_distribution():
    """A sub-package left out of pyproject's package list imports in an editable install
    and is missing from a wheel; the discovery rule must find every one."""
    import tomllib

    from setuptools import find_packages

    root = Path(__file__).resolve().parents[1]
    rule = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    find = rule["packages"]["find"]
    found = set(find_packages(str(root), include=find["include"]))
    packages = {
        ".".join(init.parent.relative_to(root).parts)
        for top in ("packings", "transfer", "theory", "transmissibility")
        for init in (root / top).rglob("__init__.py")
    }
    assert packages, "no package found"
    assert packages <= found, f"left out of the distribution: {sorted(packages - found)}"
    assert "transmissibility.study.specs" in found  # the shipped specs, as package data
