"""Shipped results reproduce: each was made by the protocol code that is here.

The repository ships numbers a reader can regenerate (`make shipped`): the notebooks'
study, the README's figure and the answer page's tables. Each records the protocol
fingerprint of the code that made its packings (:func:`packings.provenance.
protocol_fingerprint`); when the code here would make other packings, these tests fail
and say how to rebuild. A fingerprint that ``packings/fingerprints.toml`` records as making
the same packings bit for bit (:func:`packings.provenance.same_packings`, checked by
tests/benchmarks/bench_reproduce.py) counts as this code's. tests/data/ holds frozen
fixtures instead, made once so that the spectrum tests never depend on regenerating
packings (tests/data/README.md); they are not checked here.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import xarray as xr

from packings.provenance import protocol_fingerprint, provenance, same_packings

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "notebooks" / "data" / "paper_study.nc"
OVERVIEW = ROOT / "docs" / "images" / "overview.png"
ANSWER = ROOT / "docs" / "answer.md"
REBUILD = "rebuild with `make shipped` (about 45 minutes)"
# what besides the toolkit's code enters the fingerprint: a different environment makes
# a different fingerprint without any code having changed
_ENVIRONMENT = ("numpy", "scipy", "highspy", "highspy_extras", "numba", "python")


def _study_attrs() -> dict:
    with xr.open_dataset(STUDY, engine="h5netcdf") as ds:
        return dict(ds.attrs)


def _require_same_environment(attrs: dict, what: str) -> None:
    here = provenance("")
    differ = [
        f"{name} {attrs.get(f'version_{name}')} (here {here[f'version_{name}']})"
        for name in _ENVIRONMENT
        if str(attrs.get(f"version_{name}")) != here[f"version_{name}"]
    ]
    if differ:
        pytest.skip(f"{what} was made in another environment: {', '.join(differ)}")


def test_the_study_was_made_by_this_code():
    attrs = _study_attrs()
    assert "protocol_fingerprint" in attrs, f"{STUDY.name} records no fingerprint: {REBUILD}"
    _require_same_environment(attrs, STUDY.name)
    assert same_packings(attrs["protocol_fingerprint"]), (
        f"{STUDY.name} was made by other protocol code "
        f"({attrs['protocol_fingerprint']}, here {protocol_fingerprint()}): {REBUILD}"
    )
    assert attrs["version_transmissibility"] == provenance("")["version_transmissibility"]


def test_the_readme_figure_was_drawn_from_the_shipped_study():
    from PIL import Image

    with Image.open(OVERVIEW) as image:
        text = dict(image.text)
    attrs = _study_attrs()
    assert text.get("protocol_fingerprint"), f"{OVERVIEW.name} records no fingerprint: {REBUILD}"
    assert text.get("protocol_fingerprint") == attrs.get("protocol_fingerprint"), (
        f"{OVERVIEW.name} was not drawn from {STUDY.name}: {REBUILD}"
    )
    # its packing panel is regenerated, by the same code as the study's packings
    assert text.get("packing_protocol_fingerprint") == attrs.get("protocol_fingerprint")


def test_the_answer_page_names_the_study_fingerprint():
    page = ANSWER.read_text(encoding="utf-8")
    pattern = r"<!-- answer:provenance -->\n(.*?)\n<!-- /answer:provenance -->"
    block = re.search(pattern, page, re.S)
    assert block is not None, f"{ANSWER.name} has no generated provenance block: {REBUILD}"
    named = set(re.findall(r"protocol fingerprint `([0-9a-f ]+)`", block.group(1)))
    assert named == {_study_attrs()["protocol_fingerprint"]}, (
        f"{ANSWER.name}'s tables were made by other code than {STUDY.name}: {REBUILD}"
    )


LOCAL = ROOT / "notebooks" / "data" / "local_cuts.nc"
LOCAL_PAGE = ROOT / "docs" / "local_cuts.md"
LOCAL_REBUILD = (
    "rebuild with `python tests/benchmarks/bench_local_cuts.py --page ... --export ...`"
)


def test_the_local_cuts_data_and_page_were_made_by_this_code():
    with xr.open_dataset(LOCAL, engine="h5netcdf") as ds:
        attrs = dict(ds.attrs)
    fingerprint = attrs.get("protocol_fingerprint")
    assert fingerprint, f"{LOCAL.name} records no fingerprint: {LOCAL_REBUILD}"
    page = LOCAL_PAGE.read_text(encoding="utf-8")
    pattern = r"<!-- answer:local-provenance -->\n(.*?)\n<!-- /answer:local-provenance -->"
    block = re.search(pattern, page, re.S)
    assert block is not None, f"{LOCAL_PAGE.name} has no provenance block: {LOCAL_REBUILD}"
    named = set(re.findall(r"protocol fingerprint `([0-9a-f ]+)`", block.group(1)))
    assert named == {fingerprint}, f"{LOCAL_PAGE.name} and {LOCAL.name} differ: {LOCAL_REBUILD}"
    _require_same_environment(attrs, LOCAL.name)
    assert same_packings(fingerprint), (
        f"{LOCAL.name} was made by other protocol code: {LOCAL_REBUILD}"
    )


@pytest.mark.parametrize("path", [ANSWER, LOCAL_PAGE], ids=lambda p: p.name)
def test_every_page_block_was_generated(path):
    """A block the page opens is closed, and no table was pasted outside a block."""
    page = path.read_text(encoding="utf-8")
    opened = re.findall(r"<!-- answer:([\w-]+) -->", page)
    closed = re.findall(r"<!-- /answer:([\w-]+) -->", page)
    assert opened and sorted(opened) == sorted(closed)
    outside = re.sub(r"<!-- answer:([\w-]+) -->.*?<!-- /answer:\1 -->", "", page, flags=re.S)
    tables = [line for line in outside.splitlines() if re.match(r"\|\s*-?\d[\d.]*\s*\|", line)]
    assert not tables, f"numeric table rows outside generated blocks: {tables[:2]}"
