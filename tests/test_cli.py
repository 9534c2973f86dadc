import json

from packings.cli import main


def test_generate_and_inspect(tmp_path, capsys):
    out = tmp_path / "p.nc"
    assert main(["generate", "--n", "64", "--seed", "1", "--out", str(out)]) == 0
    assert "N=64" in capsys.readouterr().out
    assert main(["inspect", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["contacts"] == info["2M-1"]
    assert info["largest_overlap"] <= 1e-10
    assert info["provenance"]["protocol"] == "slp"


def test_bad_file_is_a_one_line_error(tmp_path, capsys):
    bad = tmp_path / "bad.nc"
    bad.write_text("nope")
    assert main(["inspect", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "not a netCDF-4 file" in err


def test_demo_writes_packing_figure_and_summary(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--n", "64"]) == 0
    for name in ("packing.nc", "packing.png", "summary.json"):
        assert (tmp_path / name).stat().st_size > 0
    assert (tmp_path / "packing.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
