"""The benchmarks page (docs/benchmarks.md) and the script that writes it (run_all.py)."""

import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "tests" / "benchmarks"


def _run_all():
    spec = importlib.util.spec_from_file_location("run_all", BENCH / "run_all.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["run_all"] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


def test_page_has_a_section_for_every_benchmark_script():
    run_all = _run_all()
    page = (ROOT / "docs" / "benchmarks.md").read_text()
    headings = {line[3:].split(":", 1)[0] for line in page.splitlines() if line.startswith("## ")}
    for script in sorted(BENCH.glob("bench_*.py")):
        names = [n for n, (argv, _) in run_all.BENCHMARKS.items() if argv[0] == script.name]
        assert names, f"run_all.py does not run {script.name}"
        for name in names:
            assert name in headings, f"docs/benchmarks.md has no section {name!r} ({script.name})"


def _fake(tmp_path, name: str, body: str) -> str:
    path = tmp_path / f"fake_{name}.py"
    path.write_text(body)
    return str(path)  # absolute: run_all joins it to its own folder, which keeps it as is


def _page(run_all, text_b: str) -> str:
    """A page of three sections in the current format, b's output being ``text_b``."""
    begin, end = run_all.BEGIN, run_all.END
    return "\n".join(
        [
            "# Benchmarks",
            "",
            "The page's introduction.",
            "",
            "## a: first",
            "",
            "Why a is measured.",
            "",
            begin,
            "| a |",
            "|---|",
            "| a1 |",
            end,
            "",
            "What a's numbers mean.",
            "",
            "## b: second",
            "",
            "Why b is measured.",
            "",
            begin,
            text_b,
            end,
            "",
            "What b's numbers mean.",
            "",
            "## c: third",
            "",
            "Why c is measured.",
            "",
            begin,
            "| c1 |",
            end,
            "",
            "## hand-written: no markers",
            "",
            "Kept as it is.",
            "",
        ]
    )


@pytest.fixture
def three(tmp_path, monkeypatch):
    """run_all with three cheap fake benchmarks a, b, c and a page holding all three."""
    run_all = _run_all()
    benchmarks = {
        name: ([_fake(tmp_path, name, f"print('| {name}2 |')\n")], what)
        for name, what in (("a", "first"), ("b", "second"), ("c", "third"))
    }
    monkeypatch.setattr(run_all, "BENCHMARKS", benchmarks)
    page = tmp_path / "benchmarks.md"
    page.write_text(_page(run_all, "| b1 |"))
    return run_all, page


def _rerun(run_all, page, monkeypatch, *names) -> int:
    # argv through sys.argv: main() reads it when called without arguments
    monkeypatch.setattr(sys, "argv", ["run_all.py", "--out", str(page), "--only", *names])
    return run_all.main()


def test_only_keeps_the_other_sections_and_the_prose(three, monkeypatch):
    run_all, page = three
    before = page.read_text()
    assert _rerun(run_all, page, monkeypatch, "b") == 0
    after = page.read_text()
    # every line of the page but b's output survives, in order
    kept = [line for line in before.splitlines() if line and line != "| b1 |"]
    assert [line for line in after.splitlines() if line in kept] == kept
    assert "| b2 |" in after and "| b1 |" not in after
    # the others were not rerun
    assert "| a2 |" not in after and "| c2 |" not in after
    # b's new output sits between b's markers, with its date
    b = after.split("## b: second", 1)[1].split("## c: third", 1)[0]
    output = b.split(run_all.BEGIN, 1)[1].split(run_all.END, 1)[0]
    assert "| b2 |" in output and re.search(r"run on \d{4}-\d\d-\d\d", output)


def test_rerun_is_stable_and_own_headings_stay_inside(tmp_path, three, monkeypatch):
    run_all, page = three
    run_all.BENCHMARKS["b"] = (
        [_fake(tmp_path, "b_heading", "print('## a heading of its own')\nprint('| b2 |')\n")],
        "second",
    )
    assert _rerun(run_all, page, monkeypatch, "b") == 0
    first = page.read_text()
    assert _rerun(run_all, page, monkeypatch, "b") == 0
    second = page.read_text()

    def undated(text):  # the seconds of the run differ from run to run
        return re.sub(r"\(\d+ s on .*\)", "(time)", text)

    assert undated(second) == undated(first)
    assert "#### a heading of its own" in second
    _, sections = run_all.parse_page(second)
    assert [s.name for s in sections] == ["a", "b", "c", "hand-written"]


def test_failed_benchmark_is_reported_and_keeps_the_others(tmp_path, three, monkeypatch):
    run_all, page = three
    run_all.BENCHMARKS["b"] = (
        [_fake(tmp_path, "b_fails", "raise SystemExit('b broke')\n")],
        "second",
    )
    assert _rerun(run_all, page, monkeypatch, "b") == 1
    after = page.read_text()
    assert "**failed** (exit 1): b broke" in after
    assert "| a1 |" in after and "| c1 |" in after and "Kept as it is." in after


def test_a_new_benchmark_gets_a_section_in_order(tmp_path, three, monkeypatch):
    run_all, page = three
    benchmarks = dict(run_all.BENCHMARKS)
    new = {"a": benchmarks["a"], "new": ([_fake(tmp_path, "new", "print('| n |')\n")], "fresh")}
    monkeypatch.setattr(run_all, "BENCHMARKS", {**new, "b": benchmarks["b"], "c": benchmarks["c"]})
    assert _rerun(run_all, page, monkeypatch, "new") == 0
    _, sections = run_all.parse_page(page.read_text())
    assert [s.name for s in sections] == ["a", "new", "b", "c", "hand-written"]
    assert "`python tests/benchmarks/" in "\n".join(sections[1].intro)
