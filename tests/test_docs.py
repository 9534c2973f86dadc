"""The documentation as a reader gets it: built by Sphinx, equations rendered, figures drawn.

One build (``sphinx-build -W``, warnings as errors, as ``make docs`` runs it) serves every
test here; the pages are then read as HTML.
"""

from __future__ import annotations

import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
# pages that describe figures and must show them
RESULTS_PAGES = ("answer", "studies")
# ASCII spellings of equations that the physics page once used; rendered math replaces them
ASCII_EQUATIONS = ("(1/2) sum", "u_ij . (dr_j", "kappa_k = ln(", "sqrt(1 - small^2)")


class _Page(HTMLParser):
    """The images, scripts and math spans of one built page."""

    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.scripts: list[str] = []
        self.n_math = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "script" and a.get("src"):
            self.scripts.append(a["src"])
        elif "math" in (a.get("class") or "").split():
            self.n_math += 1


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    pytest.importorskip("sphinx")
    out = tmp_path_factory.mktemp("html")
    doctrees = tmp_path_factory.mktemp("doctrees")
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html"]
    cmd += ["-d", str(doctrees), str(DOCS), str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-3000:]
    return out


def _page(built: Path, name: str) -> _Page:
    page = _Page()
    page.feed((built / f"{name}.html").read_text(encoding="utf-8"))
    return page


def test_physics_page_renders_its_equations(built):
    page = _page(built, "physics")
    # every stage of the page has at least one equation; the count is a floor, not a value
    assert page.n_math >= 50
    mathjax = [s for s in page.scripts if "mathjax" in s.lower()]
    assert mathjax, "no MathJax script on the physics page"
    for src in mathjax:
        # shipped with the pages, so the equations render without a network
        assert not re.match(r"^(https?:)?//", src), src
        assert (built / src).is_file(), src
    source = (DOCS / "physics.md").read_text(encoding="utf-8")
    assert not [e for e in ASCII_EQUATIONS if e in source]


def test_every_image_a_page_shows_was_built(built):
    missing = []
    for html in built.glob("*.html"):
        for src in _page(built, html.stem).images:
            if not re.match(r"^(https?:)?//|^data:", src) and not (built / src).is_file():
                missing.append(f"{html.name}: {src}")
    assert not missing


@pytest.mark.parametrize("name", RESULTS_PAGES)
def test_results_pages_show_their_figures(built, name):
    images = [s for s in _page(built, name).images if s.endswith(".png")]
    assert images, f"{name}.md describes figures but shows none"
    source = (DOCS / f"{name}.md").read_text(encoding="utf-8")
    named = set(re.findall(r"_generated/[\w/]+\.png", source))
    built_names = {Path(s).name for s in images}
    assert {Path(n).name for n in named} <= built_names
