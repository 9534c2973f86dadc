"""Studies of local cuts: the [geometry] table, the store's local variables, resumption,
the exact counts per realisation, and the ensemble summary against a hand computation."""

from pathlib import Path

import numpy as np
import pytest

from transfer import CutBonds, Hole, analyze_local, default_fit_range, fit_decay_laws
from transmissibility.study import load_spec, open_study, parse_spec, run_study
from transmissibility.study.local_summary import local_summary
from transmissibility.study.spec import SpecError
from transmissibility.study.tasks import cached_packing

LOCAL = """
[grid]
width = [24.0]
aspect = [1.0]
seeds = 3
protocol = "slp"
convention = "jammed"

[geometry]
hole_radius = [2.0, 4.0]
bonds_k = [2, 3]
bonds_separation = [2.0, 4.0]

[analyses]
hole = true
cut_bonds = true
"""


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("local")
    summary = run_study(parse_spec(LOCAL), root / "l.zarr", cache=root / "cache", workers=0)
    assert summary.n_done == 3
    return root / "l.zarr", root / "cache"


def test_every_realisation_has_its_exact_counts(store):
    ds = open_study(store[0])
    assert (ds["status"] == 1).all()
    # the Maxwell count of each cut system is the number of free modes found
    assert (ds["hole_maxwell_free"] == ds["hole_n_free_modes"]).all()
    assert (ds["hole_n_free_modes"] > 0).all()
    # k cut bonds of a jammed packing leave k - 1 free modes (none was refused here)
    refused = ds["bonds_refused"] == 1
    k = ds["bonds_k"].broadcast_like(ds["bonds_n_free_modes"])
    assert ((ds["bonds_n_free_modes"] == k - 1) | refused).all()


def test_the_store_holds_what_one_analysis_computes(store):
    """A realisation's stored profile is analyze_local's, on the common r grid."""
    path, cache = store
    ds = open_study(path)
    from transmissibility.study.engine import study_tasks

    task = study_tasks(parse_spec(LOCAL), cache=cache)[1]
    packing, _, cached = cached_packing(task)
    assert cached
    w = 2.0
    r_max = w * np.floor(0.5 * packing.box_length.min() / w)
    res = analyze_local(packing, Hole(4.0), annulus_width=w, r_max=r_max)
    f = ds["hole_f"].isel(width=0, aspect=0, seed=1).sel(hole_radius=4.0).values
    first = round(res.edges[0] / w)
    assert np.array_equal(f[first : first + len(res.profile.f)], res.profile.f)
    assert np.isnan(f[:first]).all()
    res_b = analyze_local(
        packing,
        CutBonds.along_line(3, separation=4.0, centre=tuple(0.5 * packing.box_length)),
        annulus_width=w,
        r_max=r_max,
    )
    stored = ds["bonds_far_intensity"].isel(width=0, aspect=0, seed=1)
    assert stored.sel(bonds_k=3, bonds_separation=4.0) == res_b.basis.far_intensity[0]


def test_a_rerun_computes_nothing(store):
    path, cache = store
    again = run_study(parse_spec(LOCAL), path, cache=cache, workers=0)
    assert again.n_done == 0 and again.n_already == 3


def test_the_summary_fits_are_the_hand_computed_ones(store):
    ds = open_study(store[0])
    s = local_summary(ds).isel(width=0, aspect=0)
    f = ds["hole_f"].isel(width=0, aspect=0).sel(hole_radius=2.0).transpose("seed", "r_bin")
    logs = np.log(f.values)
    every = np.isfinite(logs).all(axis=0)
    mean = logs.mean(axis=0)
    err = logs.std(axis=0, ddof=1) / np.sqrt(logs.shape[0])
    got = s["hole_log_f"].sel(hole_radius=2.0).values
    assert np.allclose(got[every], mean[every], rtol=0, atol=1e-12)
    assert np.isnan(got[~every]).all()
    assert np.allclose(s["hole_log_f_err"].sel(hole_radius=2.0).values[every], err[every])
    # the fit over the default range, done by hand
    r = ds["r_bin"].values
    half = 0.5 * float(np.minimum(ds["box_width"], ds["box_depth"]).min())
    lo, hi = 2.0 + 6.0, 0.8 * half
    inside = every & (r >= lo) & (r <= hi)
    if inside.sum() >= 3:
        laws = fit_decay_laws(r[inside], np.exp(mean[inside]), log_err=err[inside])
        assert s["hole_f_alpha"].sel(hole_radius=2.0) == pytest.approx(laws.alpha, rel=1e-12)
        assert str(s["hole_f_verdict"].sel(hole_radius=2.0).values) == laws.verdict
    else:
        assert str(s["hole_f_verdict"].sel(hole_radius=2.0).values) == "no fit"


LARGE_STORE = Path(__file__).parent / "benchmarks" / "large" / "local_cuts.zarr"


@pytest.mark.skipif(not LARGE_STORE.exists(), reason="the shipped N = 16384 store is absent")
def test_the_floor_fit_and_its_modes_are_the_hand_computed_ones():
    """On the shipped N = 16384 ensemble (its box leaves room for the floor's range):
    both laws refitted with a floor by hand, and the floor counted in modes, floor x
    free modes x (box area less the hole), since f sums to 1 over the cut system."""
    ds = open_study(LARGE_STORE)
    done = ds["status"].isel(width=0, aspect=0) == 1
    sub = ds.isel(width=0, aspect=0).isel(seed=np.flatnonzero(done.values))
    s = local_summary(ds).isel(width=0, aspect=0)
    r = ds["r_bin"].values
    half = 0.5 * float(np.minimum(sub["box_width"], sub["box_depth"]).min())
    for R in s["hole_radius"].values:
        logs = np.log(sub["hole_f"].sel(hole_radius=R).transpose("seed", "r_bin").values)
        every = np.isfinite(logs).all(axis=0)
        mean = logs.mean(axis=0)
        err = logs.std(axis=0, ddof=1) / np.sqrt(logs.shape[0])
        lo, hi = default_fit_range(float(R), half)
        inside = every & (r >= lo) & (r <= hi)
        laws = fit_decay_laws(r[inside], np.exp(mean[inside]), log_err=err[inside], floor=True)
        at = s.sel(hole_radius=R)
        assert float(at["hole_f_floor_alpha"]) == pytest.approx(laws.alpha, rel=1e-9)
        assert float(at["hole_f_floor_p_pow"]) == pytest.approx(laws.power.p_value, rel=1e-6)
        assert str(at["hole_f_floor_verdict"].values) == laws.verdict
        n = float(sub["hole_n_free_modes"].sel(hole_radius=R).mean())
        area = float((sub["box_width"] * sub["box_depth"]).mean()) - np.pi * R**2
        modes = laws.power.floor * n * area
        assert float(at["hole_f_extended_modes"]) == pytest.approx(modes, rel=1e-9)
        # fewer modes fill the box evenly than there are free modes
        assert 0.0 <= modes < n


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("[geometry]\n", "[nothing]\n"), r"unknown table \[nothing\]"),
        (("hole_radius = [2.0, 4.0]\n", ""), r"analyses.hole needs geometry.hole_radius"),
        (("hole = true", "hole = false"), r"geometry.hole_radius is given but analyses.hole"),
        (("[2.0, 4.0]\nbonds_k", "[2.0, 14.0]\nbonds_k"), r"hole_radius 14 does not fit"),
        (("bonds_k = [2, 3]", "bonds_k = [2, 9]"), r"bonds_k must be a list of integers"),
        (("bonds_separation = [2.0, 4.0]", "bonds_separation = [2.0, 9.0]"), r"span more than"),
        (("hole_radius = [2.0, 4.0]", "hole_radius = [-2.0]"), r"geometry.hole_radius must be"),
    ],
)
def test_bad_geometry_is_a_one_line_error(edit, message):
    with pytest.raises(SpecError, match=message) as err:
        parse_spec(LOCAL.replace(*edit))
    assert "\n" not in str(err.value)


def test_a_geometry_table_needs_a_local_analysis():
    text = LOCAL.replace("hole = true\ncut_bonds = true", "basis = true")
    with pytest.raises(SpecError, match=r"a \[geometry\] table needs analyses.hole"):
        parse_spec(text)
    with pytest.raises(SpecError, match=r"analyses.hole needs a \[geometry\] table"):
        parse_spec(LOCAL.split("[geometry]")[0] + "[analyses]\nhole = true\n")


def test_the_shipped_local_specs_hit_the_packing_sizes_they_name():
    for name, n in (("local_cuts", 16384), ("local_cuts_65536", 65536)):
        spec = load_spec(name)
        assert [spec.n_particles(w, 1.0) for w in spec.width] == [n]
    assert load_spec("local_cuts_4096").n_particles(94.42, 1.0) == 4096


def test_a_spectrum_rank_is_finite_exactly_when_it_falls_to_rounding_in_the_range():
    """A rank below transfer's FINITE_FLOOR in the fit range is 'finite' and unfitted;
    a power law beside it is fitted and recovered."""
    from transfer import FINITE_FLOOR
    from transmissibility.study.local_summary import spectrum_fits

    r = np.arange(1.0, 40.0, 2.0)
    rng = np.random.default_rng(5)
    err = np.full(len(r), 0.05)
    power = -1.5 * np.log(r) + rng.normal(0, 0.05, len(r))
    finite = np.where(r < 12, -np.log(r), np.log(FINITE_FLOOR) - 2.0)  # to rounding at 12
    missing = np.full(len(r), np.nan)
    m = np.column_stack([power, finite, missing])
    fits = spectrum_fits(r, m, np.column_stack([err, err, err]), 10.0, 35.0)
    assert fits[2] is None
    assert fits[1]["verdict"] == "finite" and np.isnan(fits[1]["alpha"])
    assert fits[0]["verdict"] in ("power", "both")
    # the injected noise is 0.05 in ln y: alpha to a few standard errors
    assert abs(fits[0]["alpha"] - 1.5) < 4 * fits[0]["alpha_stderr"]


def test_the_decay_by_harmonic_averages_modes_then_realisations():
    """Modes of one rim harmonic, each an exact power law, are fitted one by one, averaged
    within a realisation and then over realisations; a mode that falls to rounding in
    the range is counted but not fitted, and a harmonic no mode has stays NaN."""
    import xarray as xr

    from transmissibility.study.local_summary import _harmonic_decay

    r = 2.0 * (np.arange(20) + 0.5)
    lo, hi = 8.0, 30.0
    seeds = np.arange(3)
    harmonic = np.array([2, 2, 3, 3])
    power = np.array([3.0, 5.0, 4.0, 4.0])
    alpha = power[None, :] + 0.1 * seeds[:, None]  # (seed, mode)
    intensity = r[None, :, None] ** -alpha[:, None, :]
    intensity[:, (r >= lo) & (r <= hi), 3] = 1e-25  # the second m = 3 mode is finite
    ds = xr.Dataset(
        {
            "hole_intensity": (
                ("width", "aspect", "seed", "hole_radius", "r_bin", "hole_rank"),
                intensity[None, None, :, None],
            ),
            "hole_harmonic": (
                ("width", "aspect", "seed", "hole_radius", "hole_rank"),
                np.broadcast_to(harmonic, (1, 1, 3, 1, 4)).copy(),
            ),
        },
        coords={"hole_radius": [4.0], "r_bin": r},
    )
    done = xr.DataArray(np.ones((1, 1, 3), bool), dims=("width", "aspect", "seed"))
    out = _harmonic_decay(
        ds, done, "aspect", r, np.array([[40.0]]), (1, 1), lambda rim, half: (lo, hi)
    )
    a = out["hole_harmonic_alpha"][1][0, 0, 0]
    e = out["hole_harmonic_alpha_stderr"][1][0, 0, 0]
    per_m2 = 0.5 * (alpha[:, 0] + alpha[:, 1])
    # exact power laws: the fits recover them to rounding (polyfit in ln r, ~1e-14)
    assert a[2] == pytest.approx(per_m2.mean(), abs=1e-12)
    assert a[3] == pytest.approx(alpha[:, 2].mean(), abs=1e-12)
    assert e[2] == pytest.approx(per_m2.std(ddof=1) / np.sqrt(3), abs=1e-12)
    assert np.isnan(a[[0, 1, 4]]).all()
    np.testing.assert_array_equal(out["hole_harmonic_modes"][1][0, 0, 0, :5], [0, 0, 2, 2, 0])
    np.testing.assert_array_equal(
        out["hole_harmonic_realisations"][1][0, 0, 0, :5], [0, 0, 3, 3, 0]
    )
