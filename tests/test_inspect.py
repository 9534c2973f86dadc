"""``inspect_packing`` and ``transmissibility inspect``: cheap by default, SVDs on request."""

import argparse
import json
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import packings.inspect as inspect_module
from packings import compatibility_matrix, inspect_packing, write_packing
from packings.geometry import minimum_image
from packings.rigidity import rigidity_report
from transmissibility.cli import build_parser, main

EPS = np.finfo(float).eps


def _C(p):
    return compatibility_matrix(
        p.position, p.box_length, p.contact_i, p.contact_j, particles=p.backbone
    )


def _refuse(*args, **kwargs):
    raise AssertionError("the default inspect computed a dense SVD")


@pytest.fixture
def no_dense_svd(monkeypatch):
    """Make the rank and conditioning (dense SVDs of C) fail if anything computes them."""
    monkeypatch.setattr(inspect_module, "rigidity_report", _refuse)
    monkeypatch.setattr(scipy.linalg, "svdvals", _refuse)
    monkeypatch.setattr(scipy.linalg, "svd", _refuse)


@pytest.mark.parametrize(("convention", "maxwell"), [("jammed", 1), ("paper", 2)])
def test_default_inspect_computes_no_dense_svd(
    packings_by_kind, no_dense_svd, convention, maxwell
):
    p = packings_by_kind("slp", convention)
    info = inspect_packing(p)
    assert {"rank", "n_self_stress", "n_zero_modes", "condition_number"}.isdisjoint(info)
    assert info["n_particles"] == p.n_particles
    assert info["n_backbone"] == p.n_backbone
    assert info["n_contacts"] == p.n_contacts
    assert info["n_rattlers"] == int(p.rattler.sum())
    assert info["maxwell"] == 2 * p.n_backbone - p.n_contacts == maxwell
    assert info["maxwell_count"] == convention
    if convention == "jammed":
        assert 0 < info["min_stress"] <= info["max_stress"] <= 1  # a unit, positive self-stress
    else:
        assert info["min_stress"] is None and info["max_stress"] is None


@pytest.mark.parametrize("convention", ["jammed", "paper"])
def test_conditioning_gives_the_numbers_of_rigidity_report(packings_by_kind, convention):
    p = packings_by_kind("slp", convention)
    full = inspect_packing(p, conditioning=True)
    rep = rigidity_report(_C(p))
    # the same deterministic computation: the same bits
    assert full["rank"] == rep.rank == p.n_contacts - (convention == "jammed")
    assert full["n_self_stress"] == rep.n_self_stress
    assert full["n_zero_modes"] == rep.n_zero_modes == 2
    assert full["condition_number"] == rep.condition_number
    assert full["min_stress"] == rep.min_stress and full["max_stress"] == rep.max_stress
    # and the cheap default reports the same self-stress and everything else alike
    cheap = inspect_packing(p)
    assert {k: v for k, v in full.items() if k in cheap} == cheap


def test_gaps_and_overlaps_match_all_pairs(packings_by_kind):
    p = packings_by_kind("slp", "jammed")
    info = inspect_packing(p)
    i, j = np.triu_indices(p.n_particles, k=1)
    d = minimum_image(p.position[j] - p.position[i], p.box_length)
    gap = np.linalg.norm(d, axis=1) - p.radius[i] - p.radius[j]
    contact = np.zeros((p.n_particles, p.n_particles), dtype=bool)
    contact[p.contact_i, p.contact_j] = contact[p.contact_j, p.contact_i] = True
    is_open = ~contact[i, j]
    # a gap is a difference of coordinates of order the box length L: exact to a few eps L
    tol = 8 * EPS * float(p.box_length.max())
    assert info["smallest_open_gap"] == pytest.approx(gap[is_open].min(), abs=tol)
    assert info["largest_overlap"] == pytest.approx(max(0.0, -gap.min()), abs=tol)
    assert info["smallest_open_gap"] > tol  # jammed: the open pairs are clearly open


def test_progress_bar_only_on_request(packings_by_kind, capsys):
    p = packings_by_kind("slp", "jammed")
    inspect_packing(p, conditioning=True)  # stderr is not a terminal here: no bar
    assert capsys.readouterr().err == ""
    inspect_packing(p, conditioning=True, progress=True)
    assert "inspect" in capsys.readouterr().err


@pytest.fixture
def packing_file(packings_by_kind, tmp_path):
    path = tmp_path / "p.nc"
    write_packing(packings_by_kind("slp", "jammed"), path)
    return path


def test_inspect_json_uses_the_api_names(packing_file, packings_by_kind, capsys):
    p = packings_by_kind("slp", "jammed")
    assert main(["inspect", str(packing_file), "--json"]) == 0
    out = capsys.readouterr()
    info = json.loads(out.out)
    assert out.err == ""  # no progress bar off a terminal
    for name in ("n_particles", "n_backbone", "n_contacts"):
        assert info[name] == getattr(p, name)
    assert info["maxwell"] == 1 and info["maxwell_count"] == "jammed"
    assert "rank" not in info
    assert isinstance(info["provenance"]["seed"], int)  # a number, not its repr
    assert main(["inspect", str(packing_file), "--json", "--conditioning"]) == 0
    full = json.loads(capsys.readouterr().out)
    assert full["rank"] == 2 * p.n_backbone - 2 and full["condition_number"] > 1


def test_inspect_text_is_aligned_and_flat(packing_file, capsys):
    assert main(["inspect", str(packing_file)]) == 0
    lines = capsys.readouterr().out.splitlines()
    columns = {line.index(": ") for line in lines}
    assert len(columns) == 1, "the values do not start in one column"
    keys = [line.split(": ", 1)[0].strip() for line in lines]
    assert keys[:3] == ["n_particles", "n_backbone", "n_contacts"]
    assert "provenance" not in keys and "protocol" in keys  # its entries, each on a line


def test_diagnose_figures_help_names_the_files_it_writes(
    packings_by_kind, tmp_path, capsys, monkeypatch
):
    import matplotlib.pyplot as plt

    import transmissibility.figures

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    text = " ".join(sub.choices["diagnose"].format_help().split())
    written = []

    def record(fig, path, **kwargs):  # the names, without the seconds of writing PNGs
        written.append(Path(path).name)
        plt.close("all")
        return Path(path)

    monkeypatch.setattr(transmissibility.figures, "save_figure", record)
    path = tmp_path / "p.nc"
    write_packing(packings_by_kind("slp", "jammed"), path)
    assert main(["diagnose", str(path), "--out-dir", str(tmp_path / "figures")]) == 0
    assert capsys.readouterr().err == ""  # no progress bar off a terminal
    assert len(written) == 3 and all(name in text for name in written)


@pytest.mark.parametrize("dim", [2, 3])
def test_inspect_counts_in_the_packings_dimension(packings_by_kind, dim):
    """dM - Nc = d - 1 at the jamming point; C has rank dM - d (the d translations)."""
    from packings import inspect_packing

    p = packings_by_kind("soft", "jammed", dim=dim)
    info = inspect_packing(p, conditioning=True, progress=False)
    assert (info["dim"], info["maxwell"], info["maxwell_count"]) == (dim, dim - 1, "jammed")
    assert info["rank"] == dim * p.n_backbone - dim
    assert (info["n_zero_modes"], info["n_self_stress"]) == (dim, 1)
    assert info["min_stress"] > 0
