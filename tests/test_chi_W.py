"""chi W in a study: stored per realisation as chi times the packing's own width, and its
ensemble statistics (the numbers of chi_table.md and the notebooks)."""

import numpy as np
import pytest

from transmissibility.study import chi_W, estimator_table, open_study, parse_spec, run_study
from transmissibility.study.engine import study_tasks
from transmissibility.study.tasks import WIDTH_SCALED, cached_packing

EPS = np.finfo(float).eps
SPEC = """
[grid]
width = [14.0]
depth = [14.0, 18.0]
seeds = 3
protocol = "slp"
convention = "jammed"

[analyses]
basis = true
direct_spectrum = true
strips = true
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A small study run in this process, and the cache of its packings."""
    root = tmp_path_factory.mktemp("chi_W")
    spec = parse_spec(SPEC)
    summary = run_study(spec, root / "s.zarr", cache=root / "cache", workers=0)
    assert summary.n_done == 6
    return open_study(root / "s.zarr"), root


def test_store_holds_the_rates_times_the_packings_own_width(study):
    ds, root = study
    tasks = study_tasks(parse_spec(SPEC), cache=root / "cache")
    for task in tasks:
        at = dict(zip(("width", "depth", "seed"), task.index, strict=True))
        packing, _, cached = cached_packing(task)
        assert cached
        # the width of the packing file, not the grid's
        assert float(ds["box_width"].isel(at)) == float(packing.box_length[1])
    box = ds["box_width"]
    nominal = ds["width"]
    # the jammed box is not the nominal one: far beyond rounding apart
    assert np.all(np.abs(box - nominal) > 1e-6 * nominal)
    for name, (rate, _) in WIDTH_SCALED.items():
        assert ds[name].attrs["units"] == "1", name
        assert ds[name].dims == ds[rate].dims, name
        stored, expect = ds[name].values, (ds[rate] * box).values
        np.testing.assert_array_equal(np.isnan(stored), np.isnan(expect))
        ok = ~np.isnan(expect)
        assert ok.any(), name
        # one rounding each way: 2 eps relative
        assert np.all(np.abs(stored[ok] - expect[ok]) <= 2 * EPS * np.abs(expect[ok])), name
    chi, chi_w = ds["chi"].values, ds["chi_W"].values
    ok = np.isfinite(chi)
    nominal_product = (ds["chi"] * nominal).values[ok]
    assert np.all(np.abs(chi_w[ok] - nominal_product) > 1e-7 * np.abs(chi_w[ok]))


def _numpy_stats(x):
    x = x[np.isfinite(x)]
    return x.mean(), x.std(ddof=1) / np.sqrt(len(x)), len(x)


@pytest.mark.parametrize("estimator", ["fit", "strips"])
def test_chi_W_statistics_against_numpy(study, estimator):
    ds, root = study
    k = list(ds["estimator"].values).index(estimator)
    # chi times box_width of the finished realisations, by hand: (width, depth, seed)
    values = np.where(ds["status"].values == 1, ds["chi"].values[..., k], np.nan)
    values = values * ds["box_width"].values
    per, pooled = chi_W(ds, estimator), chi_W(root / "s.zarr", estimator, pooled=True)
    # means of at most six values: a few eps of summation order
    tol = dict(rel=1e-13)
    for iw in range(ds.sizes["width"]):
        for idp in range(ds.sizes["depth"]):
            mean, err, n = _numpy_stats(values[iw, idp])
            st = per.isel(width=iw, depth=idp)
            assert float(st["mean"]) == pytest.approx(mean, **tol)
            assert float(st["stderr"]) == pytest.approx(err, **tol)
            assert int(st["count"]) == n
        mean, err, n = _numpy_stats(values[iw].ravel())
        st = pooled.isel(width=iw)
        assert float(st["mean"]) == pytest.approx(mean, **tol)
        assert float(st["stderr"]) == pytest.approx(err, **tol)
        assert int(st["count"]) == n
    np.testing.assert_array_equal(per["chi_W"].values, values)


def test_estimator_table_prints_the_chi_W_numbers(study):
    ds, _ = study
    table = estimator_table(ds, ["fit"]).splitlines()
    per, pooled = chi_W(ds, "fit"), chi_W(ds, "fit", pooled=True)
    rows = [per.isel(width=0, depth=0), per.isel(width=0, depth=1), pooled.isel(width=0)]
    for line, st in zip(table[2:], rows, strict=True):
        cell = f"{float(st['mean']):.3f} ± {float(st['stderr']):.3f} ({int(st['count'])})"
        assert line.rstrip(" |").endswith(cell), line


def test_a_store_without_chi_W_gives_the_same_numbers(study):
    """Stores written before chi W was stored: chi times box_width, the same product."""
    ds, _ = study
    old = ds.drop_vars(list(WIDTH_SCALED))
    for pooled in (False, True):
        new_st, old_st = chi_W(ds, "fit", pooled=pooled), chi_W(old, "fit", pooled=pooled)
        for name in ("mean", "stderr", "count", "chi_W"):
            np.testing.assert_allclose(old_st[name], new_st[name], rtol=4 * EPS)


def test_unknown_estimator_is_a_one_line_error(study):
    ds, _ = study
    with pytest.raises(ValueError, match=r"unknown estimator 'fitt'; the study holds fit, "):
        chi_W(ds, "fitt")
