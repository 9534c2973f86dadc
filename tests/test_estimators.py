"""One registry of analyses and chi estimators, read by the API, the study, its store, the
table and the figures: an estimator registered there (the documentation's worked example,
chi over |p| <= 3) reaches all of them with no other change."""

import importlib
import inspect
import json
from pathlib import Path

import numpy as np
import pytest

import transfer
from packings.regression import fit_line
from transfer import CHI_ESTIMATORS, Estimator, analyze_modes, chi_estimates, chi_fit
from transfer.estimators import ANALYSES, QUOTIENTS, SPECTRUM_METHODS, AnalysisResults
from transfer.plot import SPECTRUM_LABELS

SPEC = """
[grid]
width = [14.0]
depth = [14.0]
seeds = 2
protocol = "slp"
convention = "jammed"

[analyses]
basis = true
direct_spectrum = true
strips = true
basis_extended = true
"""
SHIPPED_STUDY = Path(__file__).parents[1] / "notebooks" / "data" / "paper_study.nc"
# the worked example of docs/estimators.md
WINDOW = 3


def _fit_window3(res):
    return chi_fit(res.basis.p, res.decay, p_max=WINDOW)


EXAMPLE = Estimator(
    label=rf"basis fit, $|p| \leq {WINDOW}$",
    description=f"least-squares kappa_p of the pessimistic basis, |p| <= {WINDOW}",
    needs="basis",
    compute=_fit_window3,
)


@pytest.fixture(scope="module")
def registered():
    """The registry with the worked example added, for the module's tests."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(CHI_ESTIMATORS, "fit_window3", EXAMPLE)
        yield CHI_ESTIMATORS


@pytest.fixture(scope="module")
def study(registered, tmp_path_factory):
    """A two-realisation study run in this process with the example registered, and what
    ``study plot`` made of it: (store, dataset, chi_table.md, {file name: Figure})."""
    import matplotlib

    matplotlib.use("Agg")  # the test writes nothing to a screen
    import matplotlib.pyplot as plt

    import transmissibility.figures as saving
    from transmissibility.study import open_study, parse_spec, run_study, save_study_figures

    root = tmp_path_factory.mktemp("estimators")
    summary = run_study(parse_spec(SPEC), root / "s.zarr", cache=root / "cache", workers=0)
    assert summary.n_done == 2
    kept = {}

    def keep(fig, out, **_):  # save_figure takes a Figure, an Axes or an array of Axes
        kept[Path(out).name] = fig if hasattr(fig, "savefig") else np.ravel(fig)[0].figure
        return Path(out)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(saving, "save_figure", keep)
        save_study_figures(root / "s.zarr", root / "figures")
    yield root, open_study(root / "s.zarr"), (root / "figures" / "chi_table.md").read_text(), kept
    for fig in kept.values():
        plt.close(fig)


def _legend_texts(fig) -> set[str]:
    shown = {t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().texts}
    return shown | {t.get_text() for leg in fig.legends for t in leg.texts}


def test_the_study_and_the_api_read_one_registry():
    from transmissibility.study import ESTIMATORS
    from transmissibility.study.spec import ANALYSES as SPEC_ANALYSES
    from transmissibility.study.tasks import METHODS
    from transmissibility.study.tasks import QUOTIENTS as STUDY_QUOTIENTS

    assert ESTIMATORS is CHI_ESTIMATORS
    assert {name: a.needs for name, a in ANALYSES.items()} == SPEC_ANALYSES
    assert METHODS is SPECTRUM_METHODS and STUDY_QUOTIENTS is QUOTIENTS
    assert transfer.QUOTIENTS is QUOTIENTS and transfer.SPECTRUM_METHODS is SPECTRUM_METHODS
    # the modules that compute the spectra read the registry's tuples, not copies of them
    for name in ("decay", "spectrum", "strips"):
        assert importlib.import_module(f"transfer.{name}").QUOTIENTS is QUOTIENTS, name
    methods = inspect.signature(transfer.decay_spectra).parameters["methods"].default
    assert methods is SPECTRUM_METHODS

    assert SPECTRUM_LABELS == {a.method: a.label for a in ANALYSES.values() if a.method}


def test_the_registry_keeps_the_order_of_the_stores_written_so_far():
    """The store's coordinates follow the registry: the shipped study must still line up
    (its estimator axis is the registry's first entries: estimators are appended, and a
    store written before the last ones were added resumes with its own axis)."""
    from transmissibility.study import open_study

    ds = open_study(SHIPPED_STUDY)
    assert [str(m) for m in ds["spectrum"].values] == list(SPECTRUM_METHODS)
    assert list(SPECTRUM_METHODS) == ["direct", "strips"]
    assert [str(q) for q in ds["quotient"].values] == list(QUOTIENTS)
    # the built-in estimators (this module registers its example for a while)
    builtin = [name for name, est in CHI_ESTIMATORS.items() if est is not EXAMPLE]
    stored = [str(e) for e in ds["estimator"].values]
    assert len(stored) >= 7 and stored == builtin[: len(stored)]


def test_every_registered_estimator_reaches_the_store_the_table_and_the_legend(study):
    _, ds, chi_table, figures = study
    assert "fit_window3" in CHI_ESTIMATORS
    assert [str(e) for e in ds["estimator"].values] == list(CHI_ESTIMATORS)
    described = json.loads(ds["estimator"].attrs["description"])
    head = next(line for line in chi_table.splitlines() if line.startswith("| W |"))
    shown = _legend_texts(figures["chi_estimators.png"])
    for name, est in CHI_ESTIMATORS.items():
        chi = ds["chi"].sel(estimator=name).values
        assert np.isfinite(chi).all(), name
        assert described[name] == est.description
        assert f" {name} |" in head, name
        assert f"- `{name}` (in the figures: {est.label}): {est.description}" in chi_table
        assert est.label in shown, name
    # display names, never the store's code names, in the legend
    assert not shown & set(CHI_ESTIMATORS)


def test_the_registered_example_is_chi_over_its_window(study):
    """The stored chi of the example against a fit by hand of the stored basis rates."""
    _, ds, _, _ = study
    p = ds["p"].values
    for seed in range(ds.sizes["seed"]):
        at = dict(width=0, depth=0, seed=seed)
        kappa = ds["kappa"].isel(at).values
        ok = (ds["mode_kind"].isel(at).values == 0) & (np.abs(p) <= WINDOW)
        line = fit_line(p[ok], kappa[ok])
        stored = ds.isel(at).sel(estimator="fit_window3")
        # the same points in the same order (labels ascending): the same bits
        assert float(stored["chi"]) == line.slope
        assert float(stored["kappa_0"]) == line.intercept
        assert int(stored["chi_points"]) == line.n_points == np.count_nonzero(ok)


def test_the_api_gives_the_studys_numbers(study):
    """analyze_modes and chi_estimates on a study's packing: every stored estimator."""
    from transmissibility.study import parse_spec
    from transmissibility.study.engine import study_tasks
    from transmissibility.study.tasks import cached_packing

    root, ds, _, _ = study
    task = study_tasks(parse_spec(SPEC), cache=root / "cache")[0]
    packing, _, cached = cached_packing(task)
    assert cached
    spectra = [(m, q) for m in SPECTRUM_METHODS for q in QUOTIENTS]
    res = analyze_modes(
        packing, spectrum=False, projection=False, spectra=spectra, basis_extended=True
    )
    # the analysis holds all that the registry reads of it (by name: a renamed field fails)
    read = [name for name in vars(AnalysisResults) if not name.startswith("_")]
    assert read and all(hasattr(res, name) for name in read), read
    est = chi_estimates(res)
    assert list(est) == list(CHI_ESTIMATORS)
    stored = ds.isel(width=0, depth=0, seed=0)
    for name, fit in est.items():
        assert float(stored["chi"].sel(estimator=name)) == fit.slope, name
        assert float(stored["chi_stderr"].sel(estimator=name)) == fit.slope_stderr, name


def test_chi_estimates_follow_what_was_computed(packings_by_kind, registered):
    packing = packings_by_kind("slp", "jammed")
    default = analyze_modes(packing)
    # the basis estimators and the direct spectrum modulo the translations
    assert set(chi_estimates(default)) == {"fit", "fit_scaled", "side", "direct_spectrum"} | {
        "fit_window3"
    }
    assert chi_estimates(default)["fit"] == default.chi
    strips_only = analyze_modes(
        packing, basis=False, spectrum=False, projection=False, spectra=[("strips", "finite")]
    )
    # the strips need no free modes of the whole system
    assert strips_only.free is None and strips_only.analyses == {"strips"}
    assert list(chi_estimates(strips_only)) == ["strips_finite"]
    # the direct method's rates from the full spectrum and from the decay spectrum: one set
    both = analyze_modes(packing, basis=False, spectra=[("direct", "translations")])
    np.testing.assert_array_equal(
        both.spectrum.kappa[both.spectrum.trusted], both.spectra["direct", "translations"].kappa
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(needs="bassis", quotient=None), "needs one of the analyses basis, projection"),
        (dict(needs="strips", quotient=None), "on 'strips' names the quotient of its spectrum"),
        (dict(needs="basis", quotient="finite"), "on 'basis' takes no quotient"),
    ],
)
def test_a_bad_registry_entry_is_a_one_line_error(kwargs, message):
    with pytest.raises(ValueError, match=message) as err:
        Estimator(label="x", description="x", compute=_fit_window3, **kwargs)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("spectra", "message"),
    [
        ([("strip", "translations")], "unknown spectrum method 'strip'"),
        ([("direct", "layers")], "unknown quotient 'layers'"),
    ],
)
def test_an_unknown_spectrum_is_refused_before_any_work(packings_by_kind, spectra, message):
    with pytest.raises(ValueError, match=message):
        analyze_modes(packings_by_kind("slp", "jammed"), spectra=spectra)


def test_modes_file_needs_the_projection(packings_by_kind):
    res = analyze_modes(packings_by_kind("slp", "jammed"), projection=False, spectrum=False)
    with pytest.raises(ValueError, match=r"modes.nc holds the projection"):
        transfer.modes_dataset(res)


def test_the_estimators_page_lists_the_registry():
    """docs/estimators.md names every analysis and built-in estimator as the registry does."""
    page = (Path(__file__).parents[1] / "docs" / "estimators.md").read_text()
    for name, a in ANALYSES.items():
        needs = f" (needs {', '.join(a.needs)})" if a.needs else ""
        assert f"- `{name}`{needs}: {a.description}\n" in page, name
    for name, est in CHI_ESTIMATORS.items():
        if est is EXAMPLE:
            continue
        quotient = f", quotient {est.quotient}" if est.quotient else ""
        assert f"- `{name}` ({est.needs}{quotient}): {est.description}\n" in page, name
