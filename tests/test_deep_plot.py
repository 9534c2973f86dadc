"""The deep limit's figures (transmissibility.study.deep_plot): each reads like the CLI's
(labelled axes, lengths with their unit, symbols not code names, legends off the data),
draws what the summary holds and a law's own prediction, on new axes or the caller's."""

import numpy as np
import pytest
from test_deep_study import DEEP
from test_figures import assert_reads_like_the_clis

from transmissibility.study import deep_plot as dp
from transmissibility.study import open_study, parse_spec, run_study
from transmissibility.study.deep import deep_summary, fit_channel_law

PLOTS = ("plot_channels", "plot_trapped", "plot_rate_density", "plot_g0", "plot_width_trend")
LENGTH_SYMBOLS = ("$W$", "$D$", "$x$")


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    """The tiny deep study (one width, two depths) at a second width, so that the width
    trend has a line to draw."""
    root = tmp_path_factory.mktemp("deep_plot")
    spec = parse_spec(DEEP.replace("width = [10.0]", "width = [10.0, 14.0]"))
    done = run_study(spec, root / "d.zarr", cache=root / "cache", workers=0)
    assert done.n_failed == 0, done.line()
    return deep_summary(open_study(root / "d.zarr"))


@pytest.fixture(scope="module")
def law(summary):
    return fit_channel_law(summary, law="log_aspect_offset", train=[10.0, 14.0])


def _draw(name, summary, law, **kwargs):
    if name in ("plot_channels", "plot_width_trend"):
        kwargs["law"] = law
    return getattr(dp, name)(summary, **kwargs)


@pytest.mark.parametrize("name", PLOTS)
def test_every_figure_reads_like_the_clis(plt, summary, law, name):
    out = _draw(name, summary, law)
    axes = np.ravel(out)
    fig = axes[0].figure
    assert len(axes) == (2 if name == "plot_width_trend" else 1)
    assert_reads_like_the_clis(fig, name, LENGTH_SYMBOLS)
    plt.close(fig)


def _errorbars(ax):
    from matplotlib.container import ErrorbarContainer

    return [c for c in ax.containers if isinstance(c, ErrorbarContainer)]


def test_the_channels_are_the_summarys_and_the_lines_the_laws(plt, summary, law):
    ax = dp.plot_channels(summary, law=law)
    bars = _errorbars(ax)
    widths = summary["width"].values
    # per width: the channels (filled), then the Maxwell walk (open)
    assert len(bars) == 2 * len(widths)
    for i, w in enumerate(widths):
        x, y = bars[2 * i].lines[0].get_data()
        np.testing.assert_array_equal(x, summary["aspect"].values)
        np.testing.assert_array_equal(y, summary["n_channels"].sel(width=w).values)
    lines = [ln for ln in ax.lines if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 10]
    assert len(lines) == len(widths)
    for ln, w in zip(lines, widths, strict=True):
        W = float(summary["box_width"].sel(width=w).mean())
        a = np.asarray(ln.get_xdata())
        np.testing.assert_allclose(ln.get_ydata(), law.predict(np.full_like(a, W), a * W))
    plt.close(ax.figure)


def test_the_width_trend_draws_channels_per_width_and_g0(plt, summary, law):
    left, right = dp.plot_width_trend(summary, law=law)
    aspects = summary["aspect"].values
    bars = _errorbars(left)
    assert len(bars) == len(aspects)
    for bar, a in zip(bars, aspects, strict=True):
        s = summary.sel(aspect=a)
        x, y = bar.lines[0].get_data()
        np.testing.assert_array_equal(x, s["box_width"].values)
        np.testing.assert_allclose(y, s["n_channels"].values / s["box_width"].values)
    for ln, a in zip([ln for ln in left.lines if len(ln.get_xdata()) > 10], aspects, strict=True):
        W = np.asarray(ln.get_xdata())
        np.testing.assert_allclose(ln.get_ydata(), law.predict(W, a * W) / W)
    # g(0): the layer quotient's, then the convention's, per D/W
    g = _errorbars(right)
    assert len(g) == 2 * len(aspects)
    for i, a in enumerate(aspects):
        for k, name in enumerate(("g0", "g0_finite")):
            y = g[2 * i + k].lines[0].get_ydata()
            np.testing.assert_array_equal(y, summary[name].sel(aspect=a).values)
    plt.close(left.figure)


def test_the_width_trend_draws_on_the_callers_axes_and_needs_two(plt, summary):
    fig, given = plt.subplots(1, 2)
    out = dp.plot_width_trend(summary, axes=given)
    assert list(np.ravel(out)) == list(np.ravel(given))
    plt.close(fig)
    fig, one = plt.subplots()
    with pytest.raises(ValueError, match="two panels"):
        dp.plot_width_trend(summary, axes=[one])
    plt.close(fig)


def test_save_deep_figures_writes_them_and_closes_them(plt, summary, law, tmp_path):
    before = set(plt.get_fignums())
    paths = dp.save_deep_figures(summary, tmp_path, law=law)
    assert [p.name for p in paths] == list(dp.DEEP_FIGURES)
    assert all(p.stat().st_size > 0 for p in paths)
    assert set(plt.get_fignums()) == before
