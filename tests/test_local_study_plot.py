"""The figures of a study of local cuts (transmissibility.study.local_plot): each draws what
the summary holds, on new axes or the caller's, with the checks every figure of the CLI
passes (labelled axes, lengths with their unit, symbols not code names, legends off the
data); the fitted laws are the fits' own lines, the elastic references the theory's for
the study's holes and boxes, and ``study plot`` writes them."""

import math
import re

import numpy as np
import pytest
import xarray as xr
from test_figures import assert_reads_like_the_clis

from theory import hole_projection, hole_transmission
from transfer import default_fit_range, fit_decay_laws
from transmissibility.runs import ELASTIC_NU
from transmissibility.study import local_plot as lp
from transmissibility.study import open_study, parse_spec, run_study, save_study_figures
from transmissibility.study.local_summary import local_summary, merge_local_summaries

TEXT = """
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
PLOTS = (
    "plot_hole_projection",
    "plot_hole_spectrum",
    "plot_hole_counts",
    "plot_hole_harmonics",
    "plot_bonds_decay",
)
LENGTH_SYMBOLS = ("$r$", "$x$", "$y$", r"$\xi$", "spacing")
GREY = (0.55, 0.55, 0.55, 1.0)  # the elastic references' colour, "0.55"


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("local_study")
    summary = run_study(parse_spec(TEXT), root / "s.zarr", cache=root / "cache", workers=0)
    assert summary.n_done == 3
    return root / "s.zarr"


@pytest.fixture(scope="module")
def measured(store):
    """The tiny study's summary."""
    return local_summary(open_study(store))


# the synthetic study: one shape, box side 2 HALF, annuli of width 2 up to HALF
HALF = 40.0
WIDTH = 2.0
R_GRID = WIDTH * (np.arange(int(HALF / WIDTH)) + 0.5)
ALPHA, RATE = 1.7, 0.08
# the standard error of ln f grows outwards (fewer particles per mode there): unequal
# weights, so that a fit line weighted wrongly shows
LOG_ERR = 0.02 * (1.0 + R_GRID / 10.0)
N_RANKS, N_FREE = 12, 11.0
HARMONICS = np.arange(7)


def _fit_fields(r, log_y, err, r_rim, floor=False):
    """What local_summary stores of both laws over the default range."""
    lo, hi = default_fit_range(r_rim, HALF)
    inside = np.isfinite(log_y) & (r >= lo) & (r <= hi)
    laws = fit_decay_laws(r[inside], np.exp(log_y[inside]), log_err=err[inside], floor=floor)
    return laws, {
        "rate": laws.rate,
        "rate_stderr": laws.rate_stderr,
        "alpha": laws.alpha,
        "alpha_stderr": laws.alpha_stderr,
        "p_exp": laws.exponential.p_value,
        "p_pow": laws.power.p_value,
        "verdict": laws.verdict,
    }


def _synthetic():
    """A summary by hand: f(r) a power law, the cut bonds' mode an exponential, each with
    Gaussian noise of its standard error in ln; returns it and the fits it holds."""
    rng = np.random.default_rng(22)
    radii = np.array([3.0, 6.0])
    ks, ss = np.array([2, 3]), np.array([2.0, 4.0, 8.0])
    r = R_GRID
    n_r = len(r)
    log_f = np.full((2, n_r), np.nan)
    log_s = np.full((2, n_r, N_RANKS + 4), np.nan)
    fits_f, laws_f, floor_f = [], [], []
    for i, R in enumerate(radii):
        out = r > R
        log_f[i, out] = (
            np.log(0.02) - ALPHA * np.log(r[out]) + LOG_ERR[out] * rng.normal(size=out.sum())
        )
        # rank k falls as r^-(k/2): descending at every r
        log_s[i][np.ix_(out, np.arange(N_RANKS))] = -0.5 * np.outer(
            np.log(r[out] / R), np.arange(N_RANKS)
        )
        laws, fields = _fit_fields(r, log_f[i], LOG_ERR, R)
        laws_f.append(laws)
        fits_f.append(fields)
        floor_f.append(_fit_fields(r, log_f[i], LOG_ERR, R, floor=True))
    log_i = np.full((len(ks), len(ss), n_r), np.nan)
    fits_b = np.empty((len(ks), len(ss)), dtype=object)
    for ik, k in enumerate(ks):
        for js, s in enumerate(ss):
            noise = LOG_ERR * rng.normal(size=n_r)
            log_i[ik, js] = np.log(1e-3) - RATE * k * r + noise
            fits_b[ik, js] = _fit_fields(r, log_i[ik, js], LOG_ERR, 0.5 * (k - 1) * s)
    shape = ("width", "aspect")

    def field(fits, name):
        return np.array([f[1][name] if isinstance(f, tuple) else f[name] for f in fits.ravel()])

    data = {
        "n_realisations": (shape, [[5]]),
        "half_box": (shape, [[HALF]]),
        "hole_log_f": ((*shape, "hole_radius", "r_bin"), log_f[None, None]),
        "hole_log_f_err": (
            (*shape, "hole_radius", "r_bin"),
            np.where(np.isfinite(log_f), LOG_ERR, np.nan)[None, None],
        ),
        "hole_log_sigma": ((*shape, "hole_radius", "r_bin", "hole_rank"), log_s[None, None]),
        "hole_n_free_modes": ((*shape, "hole_radius"), np.full((1, 1, 2), N_FREE)),
        "hole_count_free": (
            (*shape, "hole_radius", "count_bin"),
            np.array([[[[40.0, 80.0, 120.0], [60.0, 100.0, np.nan]]]]),
        ),
        "hole_count_r": (
            (*shape, "hole_radius", "count_bin"),
            np.array([[[[7.5, 16.5, 25.5], [10.5, 19.5, np.nan]]]]),
        ),
        "bonds_log_intensity": (
            (*shape, "bonds_k", "bonds_separation", "r_bin"),
            log_i[None, None],
        ),
        "bonds_log_intensity_err": (
            (*shape, "bonds_k", "bonds_separation", "r_bin"),
            np.broadcast_to(LOG_ERR, (1, 1, *log_i.shape)).copy(),
        ),
        "bonds_spacing": (
            (*shape, "bonds_k", "bonds_separation"),
            1.02 * ss * np.ones((1, 1, 2, 1)),
        ),
        "bonds_refused": ((*shape, "bonds_k", "bonds_separation"), np.zeros((1, 1, 2, 3))),
        # alpha = m + 1 (and 2 + m at the larger hole); harmonic 6 in two realisations only
        "hole_harmonic_alpha": (
            (*shape, "hole_radius", "harmonic"),
            (HARMONICS[None, :] + 1.0 + np.arange(2)[:, None])[None, None],
        ),
        "hole_harmonic_alpha_stderr": (
            (*shape, "hole_radius", "harmonic"),
            np.full((1, 1, 2, len(HARMONICS)), 0.2),
        ),
        "hole_harmonic_realisations": (
            (*shape, "hole_radius", "harmonic"),
            np.where(HARMONICS == 6, 2, 5)[None, None, None].repeat(2, axis=2),
        ),
    }
    fits_f = np.array(fits_f, dtype=object)
    for name in ("rate", "rate_stderr", "alpha", "alpha_stderr", "p_exp", "p_pow", "verdict"):
        data[f"hole_f_{name}"] = ((*shape, "hole_radius"), field(fits_f, name).reshape(1, 1, 2))
        bonds = field(fits_b, name).reshape(1, 1, 2, 3)
        data["bonds_verdict" if name == "verdict" else f"bonds_{name}"] = (
            (*shape, "bonds_k", "bonds_separation"),
            bonds.astype(str) if name == "verdict" else bonds.astype(float),
        )
    data["hole_f_verdict"] = (data["hole_f_verdict"][0], data["hole_f_verdict"][1].astype(str))
    for name in ("rate", "rate_stderr", "alpha", "alpha_stderr", "p_exp", "p_pow", "verdict"):
        values = np.array([fields[name] for _, fields in floor_f]).reshape(1, 1, 2)
        data[f"hole_f_floor_{name}"] = (
            (*shape, "hole_radius"),
            values.astype(str if name == "verdict" else float),
        )
    data["hole_f_extended_modes"] = (
        (*shape, "hole_radius"),
        np.array([[[N_FREE * laws.power.floor * (2 * HALF) ** 2 for laws, _ in floor_f]]]),
    )
    coords = {
        "width": [2 * HALF],
        "aspect": [1.0],
        "hole_radius": radii,
        "r_bin": ("r_bin", r, {"annulus_width": WIDTH}),
        "hole_rank": np.arange(N_RANKS + 4),
        "count_bin": np.arange(3),
        "bonds_k": ks,
        "bonds_separation": ss,
        "harmonic": HARMONICS,
    }
    summary = xr.Dataset(data, coords=coords)
    return summary, laws_f, fits_b, [laws for laws, _ in floor_f]


@pytest.fixture(scope="module")
def synthetic():
    return _synthetic()


@pytest.fixture(scope="module")
def merged(measured):
    """The tiny study merged with a second one of twice its width that has only one
    hole radius and one separation: the outer join pads the rest."""
    other = measured.sel(hole_radius=[4.0], bonds_separation=[2.0])
    other = other.assign_coords(width=2 * measured["width"].values)
    other["n_particles"] = 4 * other["n_particles"]
    other.attrs["study"] = "wider"
    return merge_local_summaries([measured, other])


@pytest.fixture(scope="module", params=["measured", "synthetic"])
def summary(request):
    """A summary of one shape."""
    if request.param == "synthetic":
        return request.getfixturevalue("synthetic")[0]
    return request.getfixturevalue(request.param)


@pytest.fixture(scope="module", params=["measured", "synthetic", "merged"])
def any_summary(request):
    """A summary of one shape, or two merged."""
    if request.param == "synthetic":
        return request.getfixturevalue("synthetic")[0]
    return request.getfixturevalue(request.param)


def _figure(out):
    return np.ravel(out)[0].figure


@pytest.mark.parametrize("name", PLOTS)
def test_every_figure_reads_like_the_clis(plt, any_summary, name):
    from matplotlib.axes import Axes

    out = getattr(lp, name)(any_summary)
    fig = _figure(out)
    axes = np.ravel(out)
    assert all(isinstance(a, Axes) for a in axes), f"{name} returned {type(out).__name__}"
    assert len(axes) == (2 if name == "plot_bonds_decay" else 1)
    assert_reads_like_the_clis(fig, name, LENGTH_SYMBOLS, titled=True)
    plt.close(fig)
    assert not plt.fignum_exists(fig.number)


@pytest.mark.parametrize("name", PLOTS)
def test_draws_on_the_callers_axes(plt, summary, name):
    two = name == "plot_bonds_decay"
    fig, given = plt.subplots(1, 2 if two else 1)
    before = set(plt.get_fignums())
    out = getattr(lp, name)(summary, **({"axes": given} if two else {"ax": given}))
    assert list(np.ravel(out)) == list(np.ravel(given))
    assert set(plt.get_fignums()) == before, f"{name} made a figure of its own"
    plt.close(fig)


def _grey(ax, ls="-"):
    from matplotlib.colors import to_rgba

    return [ln for ln in ax.lines if to_rgba(ln.get_color()) == GREY and ln.get_linestyle() == ls]


def _elastic_args(summary, ir):
    half = float(summary["half_box"].squeeze())
    n_free = float(summary["hole_n_free_modes"].isel(width=0, aspect=0, hole_radius=ir))
    m_max = max(1, math.ceil((n_free - 2) / 4))
    R = float(summary["hole_radius"][ir])
    return dict(R=R, m_max=m_max, R_out=half, nu=ELASTIC_NU, plane="stress")


def test_the_elastic_projection_is_the_theorys_for_each_hole(plt, summary):
    ax = lp.plot_hole_projection(summary)
    lines = _grey(ax)
    radii = summary["hole_radius"].values
    assert len(lines) == len(radii)
    for ir, line in enumerate(lines):
        args = _elastic_args(summary, ir)
        r = np.asarray(line.get_xdata())
        # from the rim, within half the box
        assert r[0] == args["R"] and r[-1] <= args["R_out"]
        f = hole_projection(r, **args)
        np.testing.assert_allclose(line.get_ydata(), np.where(f > 0, f, np.nan), rtol=1e-12)
    plt.close(ax.figure)


def test_the_spectrum_draws_every_rank_and_the_elastic_ranks(plt, summary):
    radii = summary["hole_radius"].values
    ax = lp.plot_hole_spectrum(summary, hole_radius=float(radii[0]))
    log_s = summary["hole_log_sigma"].isel(width=0, aspect=0, hole_radius=0).values
    ranks = np.flatnonzero(np.isfinite(log_s).any(axis=0))
    drawn = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(drawn) == len(ranks) > 0
    np.testing.assert_array_equal(drawn[-1].get_ydata(), np.exp(log_s[:, ranks[-1]]))
    elastic = _grey(ax, "--")
    args = _elastic_args(summary, 0)
    assert len(elastic) == min(len(ranks), 2 + 4 * args["m_max"])
    r = np.asarray(elastic[0].get_xdata())
    top, _ = hole_transmission(r, **args).spectrum()
    np.testing.assert_allclose(elastic[0].get_ydata(), top[:, 0], rtol=1e-12)
    assert f"$R = {radii[0]:g}$" in ax.get_title(loc="left")
    plt.close(ax.figure)
    # by default the largest hole
    ax = lp.plot_hole_spectrum(summary)
    assert f"$R = {radii.max():g}$" in ax.get_title(loc="left")
    plt.close(ax.figure)


def test_the_counts_are_the_summarys(plt, summary):
    ax = lp.plot_hole_counts(summary)
    # the tiny study's box leaves no room for an annulus of the counts: the title says so
    counted = bool(np.isfinite(summary["hole_count_free"]).any())
    assert ax.get_title(loc="left").startswith("no count") != counted
    for ir, R in enumerate(summary["hole_radius"].values):
        at = dict(width=0, aspect=0, hole_radius=ir)
        free = summary["hole_count_free"].isel(**at).values
        if not np.isfinite(free).any():
            assert not [ln for ln in ax.lines if ln.get_label().startswith("annuli")]
            continue
        (line,) = [ln for ln in ax.lines if ln.get_label() == f"annuli on their own, $R = {R:g}$"]
        np.testing.assert_array_equal(line.get_ydata(), free[np.isfinite(free)])
        (whole,) = [
            ln for ln in ax.lines if ln.get_label().startswith(f"whole cut system, $R = {R:g}$")
        ]
        assert set(whole.get_ydata()) == {float(summary["hole_n_free_modes"].isel(**at))}
    plt.close(ax.figure)


def test_the_harmonics_drawn_are_the_summarys_with_the_elastic_line(plt, synthetic):
    """Harmonics with three realisations or more, at the summary's alpha; the elastic
    medium's 2(m - 1) from m = 2 to the largest drawn."""
    ax = lp.plot_hole_harmonics(synthetic[0])
    drawn = [c.lines[0] for c in ax.containers]  # each errorbar's data line
    assert len(drawn) == 2  # one per hole radius
    for ir, line in enumerate(drawn):
        np.testing.assert_array_equal(line.get_xdata(), HARMONICS[HARMONICS != 6])
        np.testing.assert_array_equal(line.get_ydata(), HARMONICS[HARMONICS != 6] + 1.0 + ir)
    (elastic,) = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    np.testing.assert_array_equal(elastic.get_xdata(), [2, 3, 4, 5])
    np.testing.assert_array_equal(elastic.get_ydata(), [2.0, 4.0, 6.0, 8.0])
    plt.close(ax.figure)


def test_the_drawn_power_law_is_the_fits_line(plt, synthetic):
    summary, laws_f, *_ = synthetic
    ax = lp.plot_hole_projection(summary)
    for ir, R in enumerate(summary["hole_radius"].values):
        laws = laws_f[ir]
        assert laws.verdict != "no fit"
        (line,) = [
            ln
            for ln in ax.lines
            if ln.get_label().startswith(f"$R = {R:g}$,") and "power law" in ln.get_label()
        ]
        r = np.asarray(line.get_xdata())
        # over the annuli fitted, and the fit's own line
        assert r[0] == laws.r[0] and r[-1] == pytest.approx(laws.r[-1], rel=1e-12)
        expected = np.exp(laws.power.line.intercept + laws.power.line.slope * np.log(r))
        np.testing.assert_allclose(line.get_ydata(), expected, rtol=1e-10)
        # the law drawn is the one the noise was made around, within its error
        assert abs(laws.alpha - ALPHA) < 5 * laws.alpha_stderr
        assert r"\alpha = " in line.get_label()
    plt.close(ax.figure)


def test_the_drawn_law_with_a_floor_is_the_floor_fits_curve(plt, synthetic):
    summary, *_, floor_laws = synthetic
    ax = lp.plot_hole_projection(summary, floor=True)
    for ir, R in enumerate(summary["hole_radius"].values):
        laws = floor_laws[ir]
        (line,) = [
            ln
            for ln in ax.lines
            if ln.get_label().startswith(f"$R = {R:g}$,") and "power law + floor" in ln.get_label()
        ]
        r = np.asarray(line.get_xdata())
        assert r[0] == laws.r[0] and r[-1] == pytest.approx(laws.r[-1], rel=1e-12)
        np.testing.assert_allclose(line.get_ydata(), laws.power(r), rtol=1e-10)
        modes = float(summary["hole_f_extended_modes"].isel(width=0, aspect=0, hole_radius=ir))
        assert f"floor {modes:.1f} modes" in line.get_label()
    plt.close(ax.figure)
    without = summary.drop_vars([v for v in summary.data_vars if "floor" in v])
    with pytest.raises(ValueError, match="no fits with a floor"):
        lp.plot_hole_projection(without, floor=True)


def test_the_decay_lengths_are_the_fits(plt, synthetic):
    from matplotlib.container import ErrorbarContainer

    summary, _, fits_b, _ = synthetic
    left, right = lp.plot_bonds_decay(summary, law="exponential")
    bars = [c for c in right.containers if isinstance(c, ErrorbarContainer)]
    xs = np.concatenate([np.asarray(c.lines[0].get_xdata()) for c in bars])
    ys = np.concatenate([np.asarray(c.lines[0].get_ydata()) for c in bars])
    spacing = summary["bonds_spacing"].isel(width=0, aspect=0).values
    for ik in range(2):
        for js in range(3):
            laws = fits_b[ik, js][0]
            hit = np.isclose(xs, spacing[ik, js]) & np.isclose(ys, 1 / laws.rate, rtol=1e-12)
            assert hit.sum() == 1
            # the rate is resolved (far from 0): the error bar spans 1/(rate -+ err)
            assert laws.rate > 3 * laws.rate_stderr
    (first,) = [c for c in bars if c.get_label() == "2 cut bonds"]
    segs = first.lines[2][0].get_segments()
    laws = fits_b[0, 0][0]
    np.testing.assert_allclose(
        sorted(segs[0][:, 1]),
        [1 / (laws.rate + laws.rate_stderr), 1 / (laws.rate - laws.rate_stderr)],
        rtol=1e-12,
    )
    # the left panel: k = 2, one series per separation, and the exponentials fitted
    assert left.get_title(loc="left").startswith("$k = 2$ cut bonds")
    assert len([c for c in left.containers if isinstance(c, ErrorbarContainer)]) == 3
    assert len([ln for ln in left.lines if ln.get_linestyle() == "--"]) == 3
    plt.close(left.figure)


def test_the_measured_study_says_where_there_is_no_fit(plt, measured):
    ax = lp.plot_hole_projection(measured)
    none = bool(np.all(measured["hole_f_verdict"].values == "no fit"))
    assert ("no fit" in ax.get_title(loc="left")) == none
    assert ("fits over" in ax.get_title(loc="left")) != none
    plt.close(ax.figure)
    left, right = lp.plot_bonds_decay(measured)
    none = bool(np.all(measured["bonds_verdict"].values == "no fit"))
    assert ("no fit" in right.get_title(loc="left")) == none
    assert ("no fit" in left.get_title(loc="left")) == none
    plt.close(left.figure)


def test_a_merged_summary_pads_what_a_study_lacks_and_the_figures_leave_it_out(
    plt, measured, merged, tmp_path
):
    from packings import write_dataset

    n = int(measured["n_particles"].squeeze())
    assert merged["n_realisations"].values.ravel().tolist() == [3, 3]
    # the wider study has no R = 2 and no s = 4: NaN, and '' for a verdict
    assert np.isnan(merged["hole_log_f"].sel(hole_radius=2.0).isel(width=1)).all()
    assert (merged["bonds_verdict"].sel(bonds_separation=4.0).isel(width=1) == "").all()
    assert merged.attrs["studies"] == f"{measured.attrs['study']},wider"
    back = xr.open_dataset(write_dataset(merged, tmp_path / "m.nc"), engine="h5netcdf")
    assert (back["bonds_verdict"].values == merged["bonds_verdict"].values).all()
    left, right = lp.plot_bonds_decay(merged)
    labels = [c.get_label() for c in left.containers]
    # every separation of the first study, one of the second; each named by its N
    assert sum(f"$N = {n}$" in t for t in labels) == measured.sizes["bonds_separation"]
    assert sum(f"$N = {4 * n}$" in t for t in labels) == 1
    n_verdicts = int((merged["bonds_verdict"].values != "").sum())
    title = right.get_title(loc="left")
    if "verdicts" in title:
        said = sum(int(w) for w in re.findall(r"(\d+) ", title.split(":", 1)[1]))
        assert said == n_verdicts
    plt.close(left.figure)
    with pytest.raises(ValueError, match="share a width"):
        merge_local_summaries([measured, measured])


def test_without_the_half_box_it_is_read_off_the_annuli(measured):
    """The outer edge of the farthest annulus reached: at most half the box, short of
    it by less than one annulus."""
    half = float(measured["half_box"].squeeze())
    derived = lp._half_box(measured.drop_vars("half_box"), 0, 0)
    width = float(measured["r_bin"].attrs["annulus_width"])
    assert half - width < derived <= half


def test_study_plot_writes_the_local_figures_and_closes_them(plt, store, tmp_path):
    before = set(plt.get_fignums())
    paths = save_study_figures(store, tmp_path / "figs")
    names = sorted(p.name for p in paths)
    expected = sorted(n for names_ in lp.LOCAL_STUDY_FIGURES.values() for n in names_)
    assert names == expected
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(plt.get_fignums()) == before


def test_a_study_without_local_cuts_draws_none(tmp_path):
    ds = xr.Dataset(attrs={"analyses": "basis,projection"})
    assert lp.save_local_study_figures(ds, tmp_path) == []
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("name", "kwargs", "message"),
    [
        ("plot_hole_spectrum", {"hole_radius": 99.0}, "is not one of the study's"),
        ("plot_bonds_decay", {"k": 7}, "is not one of the study's"),
        ("plot_bonds_decay", {"law": "linear"}, "law must be"),
    ],
)
def test_bad_input_gets_one_line(plt, synthetic, name, kwargs, message):
    with pytest.raises(ValueError, match=message) as err:
        getattr(lp, name)(synthetic[0], **kwargs)
    assert "\n" not in str(err.value)
    plt.close("all")


@pytest.mark.parametrize("name", PLOTS)
def test_a_summary_without_the_analysis_is_refused(plt, synthetic, name):
    prefix = "bonds_" if name == "plot_bonds_decay" else "hole_"
    bare = synthetic[0].drop_vars([v for v in synthetic[0].data_vars if v.startswith(prefix)])
    with pytest.raises(ValueError, match="the summary has no") as err:
        getattr(lp, name)(bare)
    assert "\n" not in str(err.value)
    with pytest.raises(TypeError, match="local_summary"):
        getattr(lp, name)("summary.nc")


def test_two_panels_need_two_axes(plt, synthetic):
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="two axes"):
        lp.plot_bonds_decay(synthetic[0], axes=ax)
    plt.close(fig)
