"""The figures of a local cut (transfer.radial_plot): each draws what it says, on new
axes or the caller's, with the checks every figure of the CLI passes (labelled axes,
lengths with their unit, symbols not code names, legends off the data)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_figures import LENGTH_UNIT, assert_reads_like_the_clis

from packings import read_packing
from transfer import CutBonds, Hole, analyze_local, default_fit_range, fit_decay_laws
from transfer import radial_plot as rp

PACKING = Path(__file__).parent / "data" / "square_jammed.nc"
PLOTS = (
    "plot_local_cut",
    "plot_radial_projection",
    "plot_radial_spectrum",
    "plot_localised_modes",
    "plot_mode_decay",
    "plot_annulus_counts",
)
# the symbols of lengths on these figures' axes
LENGTH_SYMBOLS = ("$r$", "$x$", "$y$")


@pytest.fixture(scope="module")
def packing():
    return read_packing(PACKING)


@pytest.fixture(scope="module", params=["hole", "bonds"])
def result(request, packing):
    if request.param == "hole":
        geometry = Hole(3.0)
    else:
        centre = tuple(0.5 * np.asarray(packing.box_length))
        geometry = CutBonds.along_line(3, separation=3.0, centre=centre)
    return analyze_local(packing, geometry)


def _figure(out):
    return np.ravel(out)[0].figure


def _drawn(plt, name, result, **kwargs):
    out = getattr(rp, name)(result, **kwargs)
    fig = _figure(out)
    fig.canvas.draw()
    return out, fig


@pytest.mark.parametrize("name", PLOTS)
def test_every_figure_reads_like_the_clis(plt, result, name):
    out, fig = _drawn(plt, name, result)
    from matplotlib.axes import Axes

    axes = np.ravel(out)
    assert all(isinstance(a, Axes) for a in axes), f"{name} returned {type(out).__name__}"
    assert_reads_like_the_clis(fig, name, LENGTH_SYMBOLS)
    plt.close(fig)
    assert not plt.fignum_exists(fig.number)


@pytest.mark.parametrize("name", PLOTS)
def test_draws_on_the_callers_axes(plt, result, name):
    two = name == "plot_local_cut"
    fig, given = plt.subplots(1, 2 if two else 1)
    before = set(plt.get_fignums())
    out = getattr(rp, name)(result, **({"axes": given} if two else {"ax": given}))
    assert list(np.ravel(out)) == list(np.ravel(given))
    assert set(plt.get_fignums()) == before, f"{name} made a figure of its own"
    plt.close(fig)


def test_the_elastic_projection_adds_its_line(plt, result):
    bare = rp.plot_radial_projection(result)
    r = np.geomspace(result.profile.r[0], result.profile.r[-1], 20)
    ax = rp.plot_radial_projection(result, elastic=(r, 1e-3 * r**-2.0))
    assert len(ax.lines) == len(bare.lines) + 1
    (line,) = [ln for ln in ax.lines if ln.get_label() == "elastic medium"]
    np.testing.assert_array_equal(line.get_xdata(), r)
    plt.close(bare.figure)
    plt.close(ax.figure)


def test_the_spectrum_draws_each_rank_and_the_elastic_lines(plt, result):
    n = result.n_modes
    bare = rp.plot_radial_spectrum(result)
    ranks = [ln for ln in bare.lines if ln.get_marker() == "o"]
    assert len(ranks) == n
    np.testing.assert_array_equal(ranks[-1].get_ydata(), result.spectrum.sigma[:, -1])
    r = np.geomspace(1.0, 10.0, 15)
    sigma = np.column_stack([r**-1.0, r**-2.0, r**-3.0])
    ax = rp.plot_radial_spectrum(result, elastic=(r, sigma), n_show=1)
    assert len([ln for ln in ax.lines if ln.get_marker() == "o"]) == 1
    assert len([ln for ln in ax.lines if ln.get_linestyle() == "--"]) == sigma.shape[1]
    plt.close(bare.figure)
    plt.close(ax.figure)


def test_a_lattice_is_drawn_in_lattice_spacings_with_its_reference_named(plt, result):
    """A kagome lattice's lengths are lattice spacings, not disk radii; another
    reference than the elastic medium carries its own name."""
    from packings import kagome_cell, kagome_lattice

    lattice = kagome_lattice(kagome_cell(0.1, 0.1, 0.1), width=8, rows=8)
    res = analyze_local(lattice, Hole(2.0), annulus_width=1.0, solver="dense")
    r = res.spectrum.r
    ax = rp.plot_radial_spectrum(res, elastic=(r, r**-2.0), reference_label="conformal")
    assert "lattice spacings" in ax.get_xlabel()
    assert [ln.get_label() for ln in ax.lines if ln.get_linestyle() == "--"] == ["conformal"]
    assert LENGTH_UNIT in rp.plot_radial_spectrum(result).get_xlabel()
    plt.close("all")


def test_localised_modes_are_labelled_by_their_harmonic(plt, result):
    ax = rp.plot_localised_modes(result, modes=[result.n_modes - 1, 0])
    drawn = [ln for ln in ax.lines if ln.get_label().startswith("mode ")]
    assert [ln.get_label() for ln in drawn] == [
        f"mode {k}: $m = {result.basis.harmonic[k]}$" for k in (result.n_modes - 1, 0)
    ]
    np.testing.assert_array_equal(drawn[1].get_ydata(), result.profile.mode[:, 0])
    plt.close(ax.figure)


def _exponents(ax):
    from matplotlib.container import ErrorbarContainer

    (bars,) = [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    line = bars.lines[0]
    x, y = (np.asarray(v, dtype=float) for v in (line.get_xdata(), line.get_ydata()))
    return x, y, bars.get_label()


def test_mode_decay_fits_every_mode_over_the_range(plt, result):
    r = result.profile.r
    ax = rp.plot_mode_decay(result, fit_range=(r[0], r[-1]))
    m, alpha, label = _exponents(ax)
    # no mode of this packing vanishes to rounding over an annulus: all are fitted
    expected = [fit_decay_laws(r, y).alpha for y in result.profile.mode.T]
    np.testing.assert_array_equal(m, result.basis.harmonic)
    np.testing.assert_allclose(alpha, expected, rtol=1e-12)
    assert "left out" not in label
    (elastic,) = [ln for ln in ax.lines if "2(m - 1)" in ln.get_label()]
    x = np.asarray(elastic.get_xdata())
    assert x[0] == 1 and np.all(np.asarray(elastic.get_ydata()) == 2 * (x - 1))
    plt.close(ax.figure)


def test_mode_decay_leaves_out_a_finite_mode(plt, result):
    """A mode zero to rounding beyond the first annulus has no exponent."""
    mode = result.profile.mode.copy()
    mode[1:, 0] = np.finfo(float).eps ** 2 * mode[0, 0]
    cut_off = replace(result, profile=replace(result.profile, mode=mode))
    r = result.profile.r
    ax = rp.plot_mode_decay(cut_off, fit_range=(r[0], r[-1]))
    m, _, label = _exponents(ax)
    assert len(m) == result.n_modes - 1
    assert "(1 finite left out)" in label
    plt.close(ax.figure)


def test_mode_decay_says_when_the_range_is_too_short(plt, result):
    lo, hi = default_fit_range(
        float(getattr(result.cut.geometry, "radius", 0.0)),
        0.5 * float(result.cut.network.box_length.min()),
    )
    r = result.profile.r
    n = int(np.count_nonzero((r >= lo) & (r <= hi)))
    ax = rp.plot_mode_decay(result)
    if n < 3:
        assert ax.get_title(loc="left").startswith(
            "no fit"
        ) and f"holds {n} annul" in ax.get_title(loc="left")
        assert not ax.containers
    else:
        assert ax.get_title(loc="left").startswith("fit over")
    plt.close(ax.figure)


def test_annulus_counts_against_the_whole(plt, result):
    ax = rp.plot_annulus_counts(result)
    c = result.counts
    if len(c.edges) > 1:
        m, free, _ = _exponents(ax)
        np.testing.assert_array_equal(free, c.free)
        np.testing.assert_allclose(m, 0.5 * (c.edges[1:] + c.edges[:-1]))
    else:  # the packing is too small for one counted annulus: the title says so
        assert "no counted annulus" in ax.get_title(loc="left")
    (whole,) = [ln for ln in ax.lines if ln.get_label().startswith("whole")]
    assert set(whole.get_ydata()) == {c.whole}
    plt.close(ax.figure)


def test_the_picture_shows_the_cut(plt, result):
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.patches import Circle

    ax, bx = rp.plot_local_cut(result, mode=result.n_modes - 1)
    cut = result.cut
    disks = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    coloured = [c for c in disks if c.get_array() is not None]
    assert len(coloured) == 1 and len(coloured[0].get_offsets()) == cut.n_backbone
    assert len(disks[-1].get_offsets()) == len(cut.rim)  # the rim's outlines, on top
    if cut.kind == "hole":
        (circle,) = [p for p in ax.patches if isinstance(p, Circle)]
        assert circle.get_radius() == cut.geometry.radius
    else:
        (bonds,) = [c for c in ax.collections if isinstance(c, LineCollection)]
        assert len(bonds.get_segments()) == cut.n_cut
    assert ax.get_aspect() == 1.0
    # the colour scale: the same magnitudes in the same colours, against r
    (scale,) = bx.collections
    np.testing.assert_allclose(scale.get_offsets()[:, 0], cut.radius)
    assert scale.norm is coloured[0].norm
    plt.close(ax.figure)


@pytest.mark.parametrize(
    ("name", "kwargs", "message"),
    [
        ("plot_local_cut", {"mode": 99}, "not a localised mode"),
        ("plot_localised_modes", {"modes": [-1]}, "not a localised mode"),
        ("plot_localised_modes", {"modes": []}, "modes is empty"),
        ("plot_radial_spectrum", {"n_show": 0}, "n_show must be"),
        ("plot_radial_spectrum", {"elastic": (np.ones(3), np.ones((4, 2)))}, "elastic"),
        ("plot_radial_projection", {"elastic": (np.ones(3), np.ones((3, 2)))}, "elastic f"),
        ("plot_radial_projection", {"elastic": np.ones(3)}, "a pair"),
        ("plot_mode_decay", {"fit_range": (5.0, 2.0)}, "r_min < r_max"),
    ],
)
def test_bad_input_gets_one_line(plt, result, name, kwargs, message):
    with pytest.raises(ValueError, match=message) as err:
        getattr(rp, name)(result, **kwargs)
    assert "\n" not in str(err.value)
    plt.close("all")


@pytest.mark.parametrize("name", PLOTS)
def test_only_a_local_analysis_is_drawn(plt, name):
    with pytest.raises(TypeError, match="LocalAnalysis"):
        getattr(rp, name)("modes.nc")
