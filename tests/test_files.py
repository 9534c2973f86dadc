"""The packing file: determinism, round trip, and one-line errors for bad files."""

import numpy as np
import pytest
import xarray as xr

from packings import PackingFileError, generate_packing, read_packing, write_packing
from packings.protocols.lp import LPError, LPSolver


@pytest.mark.parametrize(("dim", "n"), [(2, 64), (3, 192)])
def test_same_seed_bit_identical_and_seeds_differ(tmp_path, dim, n):
    a = generate_packing(n=n, dim=dim, protocol="soft", rng=5, call="t")
    b = generate_packing(n=n, dim=dim, protocol="soft", rng=5, call="t")
    c = generate_packing(n=n, dim=dim, protocol="soft", rng=6, call="t")
    write_packing(a, tmp_path / "a.nc")
    write_packing(b, tmp_path / "b.nc")
    write_packing(c, tmp_path / "c.nc")
    assert (tmp_path / "a.nc").read_bytes() == (tmp_path / "b.nc").read_bytes()
    assert not np.array_equal(a.position, c.position)


@pytest.mark.parametrize("dim", [2, 3])
def test_round_trip_identical(tmp_path, packings_by_kind, dim):
    p = packings_by_kind("slp", "jammed", dim=dim)
    write_packing(p, tmp_path / "p.nc")
    q = read_packing(tmp_path / "p.nc")
    xr.testing.assert_identical(p.to_dataset(), q.to_dataset())
    assert q.dim == dim and list(q.to_dataset()["dim"].values) == list("xyz"[:dim])
    keys = ("protocol", "convention", "seed", "radii", "n_backbone", "version_highspy", "call")
    assert all(key in q.attrs for key in keys)


def _corrupt(ds, kind):
    ds = ds.copy(deep=True)
    if kind == "missing":
        return ds.drop_vars("radius"), "missing variable 'radius'"
    if kind == "misshaped":
        ds["radius"] = (("contact",), np.ones(ds.sizes["contact"]))
        return ds, "has dims"
    if kind == "nan":
        ds["position"][0, 0] = np.nan
        item = "disk" if ds.sizes["dim"] == 2 else "sphere"
        return ds, f"position of {item} 0 is not finite"
    if kind == "radius":
        ds["radius"][3] = -1.0
        return ds, "radii must be positive"
    if kind == "outside":
        ds["position"][2, -1] = ds["box_length"].values[-1] + 1
        return ds, "outside the box"
    if kind == "index":
        ds["contact_j"][0] = ds.sizes["particle"] + 5
        return ds, "out of range"
    if kind == "contradicts":
        k = int(ds["contact_i"][0])
        ds["position"][k, 0] = (ds["position"][k, 0] + 0.3) % ds["box_length"].values[0]
        return ds, "contradicts the positions"
    raise AssertionError(kind)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize(
    "kind", ["missing", "misshaped", "nan", "radius", "outside", "index", "contradicts"]
)
def test_bad_files_are_refused_with_their_message(tmp_path, packings_by_kind, kind, dim):
    ds, message = _corrupt(packings_by_kind("slp", "jammed", dim=dim).to_dataset(), kind)
    path = tmp_path / f"{kind}.nc"
    ds.to_netcdf(path, engine="h5netcdf")
    with pytest.raises(PackingFileError, match=message) as info:
        read_packing(path)
    assert "\n" not in str(info.value)


def test_not_a_netcdf_file(tmp_path):
    path = tmp_path / "notes.nc"
    path.write_text("this is not a packing\n")
    with pytest.raises(PackingFileError, match="not a netCDF-4 file"):
        read_packing(path)


def test_failed_write_keeps_the_earlier_file(tmp_path, packings_by_kind):
    p = packings_by_kind("slp", "jammed")
    path = tmp_path / "p.nc"
    write_packing(p, path)
    before = path.read_bytes()
    bad = p.to_dataset()
    bad.attrs["unserialisable"] = object()
    from packings import write_dataset

    with pytest.raises(Exception):  # noqa: B017 - whatever the backend raises
        write_dataset(bad, path)
    assert path.read_bytes() == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["p.nc"]


def test_lp_failure_names_the_highs_status():
    import scipy.sparse as sp

    solver = LPSolver()
    A = sp.csr_matrix(np.array([[1.0], [1.0]]))
    with pytest.raises(LPError, match="Infeasible"):
        solver.solve(
            A,
            cost=[0.0],
            col_lower=[-1.0],
            col_upper=[1.0],
            row_lower=[0.5, -np.inf],
            row_upper=[np.inf, 0.0],
        )


@pytest.mark.parametrize("writer", ["text", "figure", "store export"])
def test_every_writer_leaves_the_earlier_file_when_it_fails(tmp_path, writer, monkeypatch):
    """The one atomic helper behind every output: a write that fails mid-way leaves
    the earlier file byte for byte and no temporary file behind."""
    from packings import atomic_path, write_text

    path = tmp_path / "out.txt"
    write_text(path, "earlier")
    before = path.read_bytes()

    class Boom(RuntimeError):
        pass

    with pytest.raises(Boom):
        if writer == "text":
            with atomic_path(path) as tmp:
                tmp.write_text("half a result")
                raise Boom
        elif writer == "figure":
            import matplotlib.figure

            from transmissibility.figures import save_figure

            fig = matplotlib.figure.Figure()

            def fail(*args, **kwargs):
                raise Boom

            monkeypatch.setattr(fig, "savefig", fail)
            save_figure(fig, path)
        else:
            import xarray as xr

            from packings import write_dataset

            ds = xr.Dataset({"a": ("x", np.arange(3.0))})
            monkeypatch.setattr(
                "h5netcdf.File.create_variable", lambda *a, **k: (_ for _ in ()).throw(Boom())
            )
            write_dataset(ds, path)
    assert path.read_bytes() == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out.txt"]


def test_no_highs_banner_on_stdout():
    """Creating HiGHS instances (and solving with them) prints nothing on stdout:
    the banner HiGHS writes from C++ on the first instance is silenced."""
    import subprocess
    import sys

    code = (
        "from packings.protocols.lp import LPSolver; import scipy.sparse as sp, numpy as np;"
        "s = LPSolver(); LPSolver();"
        "s.solve(sp.csr_matrix(np.ones((1, 1))), cost=[1.0], col_lower=[0.0], col_upper=[1.0],"
        " row_lower=[0.5], row_upper=[np.inf])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == ""


# ---------------------------------------------------------------------------
# a file that is not what the command reads says what it is


def test_a_truncated_file_says_truncated_with_its_size(tmp_path, packings_by_kind):
    path = tmp_path / "p.nc"
    write_packing(packings_by_kind("slp", "jammed"), path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    half = len(data) // 2
    with pytest.raises(
        PackingFileError, match=rf"truncated or corrupt netCDF-4 file \({half} bytes\)"
    ):
        read_packing(path)
    path.write_bytes(b"")
    with pytest.raises(PackingFileError, match=r"an empty file \(0 bytes\)"):
        read_packing(path)


def test_a_modes_file_passed_as_a_packing_says_what_it_is(tmp_path, capsys):
    from transmissibility.cli import main

    packing = tmp_path / "p.nc"
    write_packing(generate_packing(n=64, rng=5, call="t"), packing)
    modes = tmp_path / "modes.nc"
    assert main(["modes", str(packing), "--out", str(modes)]) == 0
    spectrum = tmp_path / "spectrum.nc"
    assert main(["spectrum", str(packing), "--out", str(spectrum)]) == 0
    capsys.readouterr()
    for path, kind in ((modes, "modes"), (spectrum, "spectrum")):
        for command in ("modes", "spectrum", "inspect"):
            argv = [command, str(path)] + (
                ["--out", str(tmp_path / "x.nc")] * (command != "inspect")
            )
            assert main(argv) == 2
            err = capsys.readouterr().err.strip()
            assert err.count("\n") == 0
            assert f"{path}: a {kind} file (written by `transmissibility {kind}`)" in err, err
            assert "not a packing" in err


def test_a_csv_passed_as_a_packing_points_at_import(tmp_path, capsys):
    from transmissibility.cli import main

    path = tmp_path / "packing.csv"
    path.write_text("x,y,radius\n1,2,1\n")
    assert main(["modes", str(path), "--out", str(tmp_path / "m.nc")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert f"{path}: a csv file, not netCDF-4: convert it with `transmissibility import`" in err


def test_an_output_file_needs_its_directory_and_a_directory_is_created(tmp_path, packings_by_kind):
    from packings.io.files import make_output_directory, require_output_directory

    p = packings_by_kind("slp", "jammed")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        require_output_directory(tmp_path / "nodir" / "p.nc")
    assert require_output_directory(tmp_path / "p.nc") == tmp_path / "p.nc"
    created = make_output_directory(tmp_path / "a" / "b")
    assert created == [tmp_path / "a", tmp_path / "a" / "b"]
    assert make_output_directory(tmp_path / "a" / "b") == []
    write_packing(p, tmp_path / "a" / "b" / "p.nc")
    with pytest.raises(FileExistsError, match="not a directory"):
        make_output_directory(tmp_path / "a" / "b" / "p.nc")


def test_a_file_of_another_dimension_is_a_one_line_error(tmp_path, packings_by_kind):
    """A 4-component position is neither disks nor spheres: refused by name."""
    ds = packings_by_kind("slp", "jammed").to_dataset()
    wide = xr.Dataset(
        {
            **{k: v for k, v in ds.data_vars.items() if "dim" not in v.dims},
            "position": (("particle", "dim"), np.pad(ds["position"].values, ((0, 0), (0, 2)))),
            "box_length": (("dim",), np.pad(ds["box_length"].values, (0, 2), constant_values=9)),
        },
        attrs=ds.attrs,
    )
    wide.to_netcdf(tmp_path / "4d.nc", engine="h5netcdf")
    with pytest.raises(PackingFileError, match=r"expected 2 \(disks\) or 3 \(spheres\)") as info:
        read_packing(tmp_path / "4d.nc")
    assert "\n" not in str(info.value)
