"""The channels analysis in a study: the store holds what channel_profile computes, the
summary's means and densities are the hand-computed ones, the law fit recovers a known
law, and old stores without the analysis still resume."""

import numpy as np
import pytest

from transmissibility.study import open_study, parse_spec, run_study
from transmissibility.study.deep import (
    G0_HALF_WIDTH,
    KAPPA_W_EDGES,
    deep_summary,
    fit_channel_law,
)

DEEP = """
[study]
name = "deep_test"
[grid]
width = [10.0]
aspect = [2.0, 4.0]
seeds = 3
protocol = "soft"
convention = "jammed"
[analyses]
channels = true
"""


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("deep")
    summary = run_study(parse_spec(DEEP), root / "d.zarr", cache=root / "cache", workers=0)
    assert summary.n_failed == 0, summary.line()
    return root


def test_the_store_holds_what_channel_profile_computes(store):
    from transfer import channel_profile, cut_packing, strip_spectrum
    from transmissibility.study.engine import study_tasks
    from transmissibility.study.tasks import cached_packing

    ds = open_study(store / "d.zarr")
    task = study_tasks(parse_spec(DEEP), cache=store / "cache")[4]
    packing, _, cached = cached_packing(task)
    assert cached
    cut = cut_packing(packing)
    prof = channel_profile(cut)
    at = dict(zip(("width", "aspect", "seed"), task.index, strict=True))
    cell = ds.isel(at)
    assert int(cell["n_channels"]) == prof.n_channels
    assert int(cell["n_channels_walk"]) == prof.walk_channels
    assert int(cell["n_free_modes"]) == prof.n_zero_modes - 2
    kappa = cell["channel_kappa"].values
    np.testing.assert_array_equal(
        kappa[np.isfinite(kappa)], strip_spectrum(cut, quotient="layers").kappa
    )
    # the trapped modes at the deepest distance inside the box are the end layers' counts
    d = ds["face_distance"].values
    last = np.flatnonzero(d <= cut.depth)[-1]
    assert cell["trapped_left"].values[last] == prof.trapped_left[-1]
    assert cell["trapped_right"].values[last] == prof.trapped_right[0]
    assert np.all(np.isnan(cell["trapped_left"].values[d > cut.depth]))


def test_the_summary_is_the_hand_computed_one(store):
    ds = open_study(store / "d.zarr")
    s = deep_summary(ds)
    ch = ds["n_channels"].isel(width=0, aspect=1).values.astype(float)
    assert float(s["n_channels"].isel(width=0, aspect=1)) == pytest.approx(ch.mean())
    assert float(s["n_channels_stderr"].isel(width=0, aspect=1)) == pytest.approx(
        ch.std(ddof=1) / np.sqrt(len(ch))
    )
    kw = (ds["channel_kappa"] * ds["box_width"]).isel(width=0, aspect=1).values
    rows = [r[np.isfinite(r)] for r in kw]
    near = [np.sum(np.abs(r) < G0_HALF_WIDTH) / (2 * G0_HALF_WIDTH) for r in rows]
    assert float(s["g0"].isel(width=0, aspect=1)) == pytest.approx(np.mean(near))
    # g integrates to the mean number of rates inside the bins, per realisation
    inside = np.mean([np.sum((r >= KAPPA_W_EDGES[0]) & (r < KAPPA_W_EDGES[-1])) for r in rows])
    g = s["g"].isel(width=0, aspect=1).values
    assert np.sum(g * np.diff(KAPPA_W_EDGES)) == pytest.approx(inside)


def test_the_law_fit_recovers_a_known_law():
    import xarray as xr

    W = np.array([15.0, 22.0, 30.0])
    a = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    Wg, ag = np.meshgrid(W, a, indexing="ij")
    n = 0.3 * Wg - 1.1 * np.log(ag)
    s = xr.Dataset(
        {
            "n_channels": (("width", "aspect"), n),
            "n_channels_stderr": (("width", "aspect"), np.full(n.shape, 0.2)),
            "box_width": (("width", "aspect"), Wg),
            "box_depth": (("width", "aspect"), Wg * ag),
        },
        coords={"width": W, "aspect": a},
    )
    law = fit_channel_law(s, law="log_aspect_offset", train=[15.0])
    assert law.params["a"] == pytest.approx(0.3) and law.params["b"] == pytest.approx(1.1)
    assert law.chi2_fit == pytest.approx(0.0, abs=1e-18) and law.chi2_test < 1e-18
    assert law.tested_on == (22.0, 30.0) and law.n_test == 10
    # the wrong law misses the widths it was not fitted on
    wrong = fit_channel_law(s, law="log_aspect", train=[15.0])
    assert wrong.chi2_test > 100.0
    with pytest.raises(ValueError, match="unknown channel law"):
        fit_channel_law(s, law="cubic", train=[15.0])


def test_a_store_without_channels_is_refused_by_the_summary(store):
    ds = open_study(store / "d.zarr").drop_vars("n_channels")
    with pytest.raises(ValueError, match="no channels analysis"):
        deep_summary(ds)


def test_the_channels_analysis_leaves_older_spec_keys_alone():
    """A spec that does not switch channels on keeps the key it had before the analysis
    existed, so that its stores still resume."""
    from transmissibility.study.engine import _spec_key

    spec = parse_spec(DEEP.replace("channels = true", "strips = true"))
    assert '"channels"' not in _spec_key(spec)
