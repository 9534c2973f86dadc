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
