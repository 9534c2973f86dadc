"""The answer for local cuts: how free modes fall off about a hole and about a few cut bonds.

Runs (or resumes) the local-cuts studies on two local workers with one packing cache,
reduces each to its ensemble summary (:func:`transmissibility.study.local_summary`) and
prints Markdown tables: the counts; the law of f(r) against the elastic medium's; the
radial spectrum's laws by rank; the annuli's own free modes against the whole system's;
the most localised mode about k cut bonds against their separation; and a twisted kagome
lattice with a hole against the conformal medium its continuum is (``--kagome``).

    python tests/benchmarks/bench_local_cuts.py [--out DIR] [--cache DIR]
        [--only local_cuts_4096] [--page docs/local_cuts.md]
        [--export notebooks/data/local_cuts.nc] [--kagome 26] [--large DIR]

With ``--page`` the tables fill the page's ``<!-- answer:NAME -->`` blocks (as
bench_answer.py fills docs/answer.md); ``--export`` writes the summaries the notebook
reads (one netCDF group-free file: the studies' summaries concatenated along ``width``).
"""

from __future__ import annotations

import argparse
import contextlib
import io
from pathlib import Path

import numpy as np

from transmissibility.study import load_spec, open_study, run_study
from transmissibility.study.local_summary import local_summary

HERE = Path(__file__).parent
CACHE = HERE / ".cache" / "local"
STUDIES = ("local_cuts_4096",)
# hours on two workers (make local-large): read as they are (--large), never run here
LARGE_STUDIES = ("local_cuts", "local_cuts_65536")


def _run(name: str, out: Path, cache: Path):
    store = out / f"{name}.zarr"
    summary = run_study(load_spec(name), store, cache=cache, workers=2)
    print(f"<!-- {summary.line()} -->")
    return open_study(store)


def _read(store: Path):
    """A store as it is, computing nothing: the realisations done so far."""
    ds = open_study(store)
    done = int((ds["status"] == 1).sum())
    print(f"<!-- {store}: {done} of {ds['status'].size} realisations done (read as is) -->")
    return ds


def _pm(v, e, digits=2) -> str:
    if not np.isfinite(v):
        return "-"
    return f"{v:.{digits}f} +- {e:.{digits}f}" if np.isfinite(e) else f"{v:.{digits}f}"


def _shapes(s):
    for iw in range(s.sizes["width"]):
        sub = s.isel(width=iw, aspect=0)
        if int(sub["n_realisations"]) > 0:
            yield sub


def _n(sub, ds) -> int:
    w = float(sub["width"])
    return int(ds["n_particles"].sel(width=w).where(ds["status"].sel(width=w) == 1).max())


# the elastic medium's far boundary: clamped at half the box (the periodic far field's
# stand-in) and four times farther (close to the infinite plane over the fitted range)
_FAR = (1.0, 4.0)


def _elastic_alpha(sub, i: int, far: float = 1.0, floor: bool = False) -> float:
    """The elastic medium's power of f(r) over the measured fit range, clamped at far x
    the shape's half box (the summary's ``half_box``), with a floor beneath it if
    ``floor``, as the packings' are fitted in that table."""
    from theory import hole_projection
    from transfer import default_fit_range, fit_decay_laws
    from transmissibility.runs import ELASTIC_NU

    R = float(sub["hole_radius"][i])
    half = float(sub["half_box"])
    r = sub["r_bin"].values
    try:
        lo, hi = default_fit_range(R, half)
    except ValueError:
        return np.nan
    r = r[(r >= lo) & (r <= hi)]
    if len(r) < 3:
        return np.nan
    m_max = max(1, int(np.ceil((float(sub["hole_n_free_modes"][i]) - 2) / 4)))
    f = hole_projection(r, R=R, m_max=m_max, R_out=far * half, nu=ELASTIC_NU, plane="stress")
    return fit_decay_laws(r, f, floor=floor).alpha


def counts(s, ds) -> None:
    print("| N | R | realisations | free modes | removed | pruned (local modes) | rim |")
    print("|---|---|---|---|---|---|---|")
    for sub in _shapes(s):
        for i, R in enumerate(sub["hole_radius"].values):
            print(
                f"| {_n(sub, ds)} | {R:g} | {int(sub['n_realisations'])} "
                f"| {float(sub['hole_n_free_modes'][i]):.1f} "
                f"| {float(sub['hole_n_removed'][i]):.1f} "
                f"| {float(sub['hole_n_pruned'][i]):.1f} "
                f"({float(sub['hole_n_local_modes'][i]):.1f}) "
                f"| {float(sub['hole_n_rim'][i]):.1f} |"
            )


def projection(s, ds) -> None:
    print(
        "| N | R | alpha (power) | rate (exponential) | p power | p exponential | verdict "
        "| elastic alpha (clamped at L/2; at 2L) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for sub in _shapes(s):
        for i, R in enumerate(sub["hole_radius"].values):
            print(
                f"| {_n(sub, ds)} | {R:g} "
                f"| {_pm(float(sub['hole_f_alpha'][i]), float(sub['hole_f_alpha_stderr'][i]))} "
                f"| {_pm(float(sub['hole_f_rate'][i]), float(sub['hole_f_rate_stderr'][i]), 4)} "
                f"| {float(sub['hole_f_p_pow'][i]):.2g} | {float(sub['hole_f_p_exp'][i]):.2g} "
                f"| {sub['hole_f_verdict'].values[i]} "
                f"| {'; '.join(f'{_elastic_alpha(sub, i, far):.2f}' for far in _FAR)} |"
            )


def floor(s, ds) -> None:
    print(
        "| N | R | free modes | alpha (power + floor) | floor in modes | p power + floor "
        "| xi (exponential + floor) | p exponential + floor | verdict "
        "| elastic alpha, + floor (clamped at L/2; at 2L) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for sub in _shapes(s):
        for i, R in enumerate(sub["hole_radius"].values):
            at = {
                k: float(v[i])
                for k, v in sub.data_vars.items()
                if v.dims == ("hole_radius",) and v.dtype.kind == "f"
            }
            rate, rate_err = at["hole_f_floor_rate"], at["hole_f_floor_rate_stderr"]
            xi = _pm(1 / rate, rate_err / rate**2, 1) if rate > 0 else "-"
            alpha = _pm(at["hole_f_floor_alpha"], at["hole_f_floor_alpha_stderr"])
            modes = _pm(at["hole_f_extended_modes"], at["hole_f_extended_modes_stderr"], 1)
            elastic = "; ".join(f"{_elastic_alpha(sub, i, far, True):.2f}" for far in _FAR)
            print(
                f"| {_n(sub, ds)} | {R:g} | {at['hole_n_free_modes']:.1f} | {alpha} | {modes} "
                f"| {at['hole_f_floor_p_pow']:.2g} | {xi} | {at['hole_f_floor_p_exp']:.2g} "
                f"| {sub['hole_f_floor_verdict'].values[i]} "
                f"| {elastic} |"
            )


def spectrum(s, ds) -> None:
    print(
        "| N | R | ranks fitted | alpha at k = 0, n/4, n/2, 3n/4 | verdicts (power / exp / "
        "both / neither / finite) |"
    )
    print("|---|---|---|---|---|")
    for sub in _shapes(s):
        for i, R in enumerate(sub["hole_radius"].values):
            v = sub["hole_sigma_verdict"].values[i]
            a = sub["hole_sigma_alpha"].values[i]
            e = sub["hole_sigma_alpha_stderr"].values[i]
            fitted = np.flatnonzero(np.isfinite(a))
            if len(fitted) == 0:
                continue
            n = len(fitted)
            picks = [fitted[int(q * (n - 1))] for q in (0, 0.25, 0.5, 0.75)]
            alphas = ", ".join(_pm(a[k], e[k]) for k in picks)
            tally = " / ".join(
                str(int(np.sum(v == w)))
                for w in ("power", "exponential", "both", "neither", "finite")
            )
            print(f"| {_n(sub, ds)} | {R:g} | {n} | {alphas} | {tally} |")


def annuli(s, ds) -> None:
    print("| N | R | whole system | annuli cut out on their own: free modes at r |")
    print("|---|---|---|---|")
    for sub in _shapes(s):
        for i, R in enumerate(sub["hole_radius"].values):
            c = sub["hole_count_free"].values[i]
            r = sub["hole_count_r"].values[i]
            ok = np.isfinite(c)
            pairs = ", ".join(f"{cc:.0f} ({rr:.1f})" for cc, rr in zip(c[ok], r[ok], strict=True))
            print(
                f"| {_n(sub, ds)} | {R:g} | {float(sub['hole_n_free_modes'][i]):.1f} | {pairs} |"
            )


# the harmonics the table shows (the summary has 0 to 24)
_HARMONICS = (0, 1, 2, 3, 4, 6, 8, 12)


def harmonics(s, ds) -> None:
    cells = " | ".join(f"m = {m}" for m in _HARMONICS)
    print(f"| N | R | {cells} |")
    print("|---|---|" + "---|" * len(_HARMONICS))
    for sub in _shapes(s):
        for i, R in enumerate(sub["hole_radius"].values):
            at = sub.isel(hole_radius=i).sel(harmonic=list(_HARMONICS))
            a, e = at["hole_harmonic_alpha"].values, at["hole_harmonic_alpha_stderr"].values
            n = at["hole_harmonic_modes"].values
            row = " | ".join(
                f"{_pm(a[j], e[j], 1)} ({n[j]:.1f})" if np.isfinite(e[j]) else "-"
                for j in range(len(_HARMONICS))
            )
            print(f"| {_n(sub, ds)} | {R:g} | {row} |")
    elastic = " | ".join(
        "2" if m == 0 else "-" if m == 1 else f"{2 * (m - 1)}" for m in _HARMONICS
    )
    print(f"| elastic | any | {elastic} |")


def bonds(s, ds) -> None:
    print("| N | k | s | spacing | free modes | alpha (power) | xi = 1/rate | verdict | refused |")
    print("|---|---|---|---|---|---|---|---|---|")
    for sub in _shapes(s):
        for ik, k in enumerate(sub["bonds_k"].values):
            for js, sep in enumerate(sub["bonds_separation"].values):
                at = dict(bonds_k=ik, bonds_separation=js)
                rate, err = float(sub["bonds_rate"][at]), float(sub["bonds_rate_stderr"][at])
                xi = _pm(1 / rate, err / rate**2, 1) if rate > 0 else "-"
                print(
                    f"| {_n(sub, ds)} | {k} | {sep:g} | {float(sub['bonds_spacing'][at]):.2f} "
                    f"| {float(sub['bonds_n_free_modes'][at]):.0f} "
                    f"| {_pm(float(sub['bonds_alpha'][at]), float(sub['bonds_alpha_stderr'][at]))}"
                    " "
                    f"| {xi} | {sub['bonds_verdict'].values[ik, js]} "
                    f"| {int(sub['bonds_refused'][at])} |"
                )


# the twisted kagome reference: its twist, hole radius and annulus width (lattice spacings)
_KAGOME_TWIST = 0.1
_KAGOME_R = 4.0
_KAGOME_ANNULUS = 1.0
_KAGOME_RANKS = 10


def kagome(width: int) -> None:
    """The twisted kagome lattice with a hole against the conformal medium (theory.conformal).

    One lattice, no ensemble: it has no disorder. The fitted power of each rank of the
    radial spectrum over the annuli beyond the rim's first and short of the box's last,
    the range of the local powers between neighbouring annuli, and the prediction."""
    import time

    from packings import kagome_cell, kagome_lattice
    from theory import conformal_hole
    from transfer import Hole, cut_system, free_modes
    from transfer.radial import annuli, radial_spectrum

    x = _KAGOME_TWIST
    net = kagome_lattice(kagome_cell(x, x, x), width=width, rows=2 * round(width / np.sqrt(3)))
    t0 = time.perf_counter()
    cut = cut_system(net, Hole(_KAGOME_R))
    free = free_modes(cut, solver="dense")
    spec = radial_spectrum(cut, free.Z, edges=annuli(cut, width=_KAGOME_ANNULUS))
    seconds = time.perf_counter() - t0
    half = 0.5 * float(net.box_length.min())
    far = (spec.r > _KAGOME_R + _KAGOME_ANNULUS) & (spec.r < half - _KAGOME_ANNULUS)
    ranks = min(_KAGOME_RANKS, free.n_modes)
    log_r, log_s = np.log(spec.r[far]), np.log(spec.sigma[far, :ranks])
    power = -np.polyfit(log_r, log_s, 1)[0]
    local = -np.diff(log_s, axis=0) / np.diff(log_r)[:, None]
    predicted = conformal_hole(ranks).power
    print(
        f"<!-- twist x = {x}, {len(net.position)} sites ({width} cells wide), hole R = "
        f"{_KAGOME_R:g}: {free.n_modes} free modes, r = {spec.r[far].min():.1f} to "
        f"{spec.r[far].max():.1f}, {seconds:.0f} s (dense SVD) -->"
    )
    print("| rank k | fitted power | local powers | conformal prediction |")
    print("|---|---|---|---|")
    for k in range(ranks):
        print(
            f"| {k} | {power[k]:.2f} | {local[:, k].min():.2f} to {local[:, k].max():.2f} "
            f"| {predicted[k]} |"
        )


def _sections(ds: dict) -> dict[str, str]:
    blocks = {}
    summaries = {name: local_summary(study) for name, study in ds.items()}
    for name, table in (
        ("local-counts", counts),
        ("local-projection", projection),
        ("local-floor", floor),
        ("local-spectrum", spectrum),
        ("local-annuli", annuli),
        ("local-harmonics", harmonics),
        ("local-bonds", bonds),
    ):
        rows, footer = [], []
        for key, study in ds.items():
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                table(summaries[key], study)
            lines = buf.getvalue().splitlines()
            # a reference row (the elastic medium's) closes the table once, after
            # every study's rows
            footer = [line for line in lines if line.startswith("| elastic")] or footer
            lines = [line for line in lines if not line.startswith("| elastic")]
            rows += lines if not rows else lines[2:]
        text = "\n".join(rows + footer)
        print(f"\n# {name}\n\n{text}")
        blocks[name] = text
    return blocks


def _export(ds: dict, path: Path) -> Path:
    from packings import write_dataset
    from transmissibility.study import merge_local_summaries

    summaries = [local_summary(d) for d in ds.values()]
    # a large study not yet started has nothing to show
    merged = merge_local_summaries(s for s in summaries if int(s["n_realisations"].sum()))
    for name in merged.data_vars:
        merged[name].encoding = {"zlib": True}
    return write_dataset(merged, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CACHE)
    parser.add_argument("--cache", type=Path, default=None, help="packing cache (default OUT)")
    parser.add_argument("--only", nargs="*", default=list(STUDIES))
    parser.add_argument("--page", type=Path, default=None)
    parser.add_argument("--export", type=Path, default=None)
    parser.add_argument(
        "--large",
        type=Path,
        default=None,
        help="the directory of the large studies' stores (local_cuts.zarr, "
        "local_cuts_65536.zarr: make local-large), read as they are after the others; "
        "a store absent leaves its rows out",
    )
    parser.add_argument(
        "--kagome", type=int, default=26, help="twisted kagome cells across (0: skip it)"
    )
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    cache = args.cache or args.out / "packings.cache"
    ds = {name: _run(name, args.out, cache) for name in STUDIES if name in args.only}
    for name in LARGE_STUDIES if args.large is not None else ():
        store = args.large / f"{name}.zarr"
        if store.exists():
            ds[name] = _read(store)
        else:
            print(f"<!-- {store} does not exist: its rows are left out -->")
    blocks = _sections(ds)
    if args.kagome:
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            kagome(args.kagome)
        blocks["local-kagome"] = buf.getvalue().rstrip("\n")
        print(f"\n# local-kagome\n\n{blocks['local-kagome']}")
    if args.export is not None:
        print(f"\nexported {_export(ds, args.export)}")
    if args.page is not None:
        from bench_answer import _provenance_block, fill_page

        blocks["local-provenance"] = _provenance_block(ds, script="bench_local_cuts.py")
        fill_page(args.page, blocks)


if __name__ == "__main__":
    main()
