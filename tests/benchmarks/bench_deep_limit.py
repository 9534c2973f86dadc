"""The deep limit's tables: channels against depth, the laws, g(0), from the deep_channels study.

Runs (or resumes) the study on two workers, reduces it with
:func:`transmissibility.study.deep.deep_summary`, prints Markdown tables, and with
``--page`` fills docs/deep_limit.md's generated blocks, with ``--export`` writes the
summary the notebook reads (notebooks/data/deep_channels.nc), with ``--figures`` its
figures.

    python tests/benchmarks/bench_deep_limit.py [--out DIR] [--page docs/deep_limit.md]
        [--export notebooks/data/deep_channels.nc] [--figures DIR] [--read]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from transmissibility.study import load_spec, open_study, run_study
from transmissibility.study.deep import CHANNEL_LAWS, deep_summary, fit_channel_law

CACHE = Path(__file__).parent / ".cache" / "shipped"
STUDY = "deep_channels"


def _pm(v, e, digits=2) -> str:
    if not np.isfinite(v):
        return "-"
    return f"{v:.{digits}f} ± {e:.{digits}f}" if np.isfinite(e) else f"{v:.{digits}f}"


def channels_table(s) -> str:
    rows = [
        "| W | D/W | N | realisations | free | channels | Maxwell walk | walk - channels "
        "| channels / W |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for w in s["width"].values:
        for a in s["aspect"].values:
            c = s.sel(width=w, aspect=a)
            n = int(c["n_realisations"])
            if n == 0:
                continue
            W = float(c["box_width"])
            N = round(float(c["n_particles"]))
            ch, che = float(c["n_channels"]), float(c["n_channels_stderr"])
            wk, wke = float(c["n_channels_walk"]), float(c["n_channels_walk_stderr"])
            rows.append(
                f"| {w:g} | {a:g} | {N} | {n} | {float(c['n_free_modes']):.1f} "
                f"| {_pm(ch, che)} | {_pm(wk, wke)} | {wk - ch:.2f} | {_pm(ch / W, che / W, 3)} |"
            )
    return "\n".join(rows)


def laws_table(s) -> tuple[str, dict]:
    widths = [float(w) for w in s["width"].values]
    rows = [
        "| law | fitted on W | parameters | chi² / dof (fit) | chi² / n (the other widths) |",
        "|---|---|---|---|---|",
    ]
    fits = {}
    for law, (_, _, what) in CHANNEL_LAWS.items():
        for k in (1, 2):
            train = widths[:k]
            try:
                f = fit_channel_law(s, law=law, train=train)
            except ValueError:
                continue
            fits[(law, k)] = f
            pars = ", ".join(f"{n} = {_pm(v, f.stderr[n], 3)}" for n, v in f.params.items())
            test = f"{f.chi2_test:.1f} / {f.n_test}" if f.n_test else "-"
            rows.append(
                f"| {what} | {', '.join(f'{w:g}' for w in train)} | {pars} "
                f"| {f.chi2_fit:.1f} / {f.dof_fit} | {test} |"
            )
    return "\n".join(rows), fits


def g0_table(s) -> str:
    aspects = [float(a) for a in s["aspect"].values]
    rows = [
        "| W | quotient | " + " | ".join(f"D/W = {a:g}" for a in aspects) + " |",
        "|---|---" + "|---" * len(aspects) + "|",
    ]
    for w in s["width"].values:
        for name, what in (("g0", "layers"), ("g0_finite", "convention")):
            cells = [
                _pm(
                    float(s[name].sel(width=w, aspect=a)),
                    float(s[f"{name}_stderr"].sel(width=w, aspect=a)),
                )
                for a in aspects
            ]
            rows.append(f"| {w:g} | {what} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def trapped_table(s) -> str:
    aspects = [float(a) for a in s["aspect"].values]
    rows = [
        "| W | " + " | ".join(f"D/W = {a:g}" for a in aspects) + " |",
        "|---" * (len(aspects) + 1) + "|",
    ]
    for w in s["width"].values:
        cells = [
            _pm(
                float(s["trapped_slope"].sel(width=w, aspect=a)),
                float(s["trapped_slope_stderr"].sel(width=w, aspect=a)),
            )
            for a in aspects
        ]
        rows.append(f"| {w:g} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


PAPER_STUDY = Path(__file__).parents[2] / "notebooks" / "data" / "paper_study.nc"


def paper_table(path: Path = PAPER_STUDY) -> str:
    """g(0) of the paper's shapes from the shipped paper study: the strips' spectrum
    modulo every mode that vanishes on a face (the channels' rates), and 1 / (chi W)
    of the same spectrum's slope at zero (estimator strips_finite)."""
    import xarray as xr

    from transmissibility.study.deep import G0_HALF_WIDTH

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    kw = ds["spectrum_kappa_W"].sel(spectrum="strips", quotient="finite")
    chi = ds["chi_W"].sel(estimator="strips_finite")
    rows = [
        "| W | D | D/W | realisations | g(0) | 1 / (chi W), strips_finite |",
        "|---|---|---|---|---|---|",
    ]
    for w in ds["width"].values:
        for d in ds["depth"].values:
            done = (ds["status"].sel(width=w, depth=d) == 1).values
            cell = kw.sel(width=w, depth=d).transpose("seed", "rank").values[done]
            near = np.array([np.sum(np.abs(r[np.isfinite(r)]) < G0_HALF_WIDTH) for r in cell])
            g0 = near / (2 * G0_HALF_WIDTH)
            c = chi.sel(width=w, depth=d).values[done]
            inv = 1.0 / np.nanmean(c)
            inv_e = np.nanstd(c, ddof=1) / np.sqrt(np.isfinite(c).sum()) * inv**2
            rows.append(
                f"| {w:g} | {d:g} | {d / w:.1f} | {done.sum()} "
                f"| {_pm(g0.mean(), g0.std(ddof=1) / np.sqrt(len(g0)))} | {_pm(inv, inv_e)} |"
            )
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CACHE)
    parser.add_argument("--page", type=Path, default=None)
    parser.add_argument("--export", type=Path, default=None)
    parser.add_argument("--figures", type=Path, default=None)
    parser.add_argument("--read", action="store_true", help="read the store as it is")
    args = parser.parse_args()
    store = args.out / f"{STUDY}.zarr"
    if not args.read:
        summary = run_study(load_spec(STUDY), store, cache=args.out / "packings.cache", workers=2)
        print(f"<!-- {summary.line()} -->")
    ds = open_study(store)
    s = deep_summary(ds)
    blocks = {"deep-channels": channels_table(s)}
    blocks["deep-laws"], fits = laws_table(s)
    blocks["deep-g0"] = g0_table(s)
    blocks["deep-trapped"] = trapped_table(s)
    blocks["deep-paper"] = paper_table()
    for name, body in blocks.items():
        print(f"\n# {name}\n\n{body}")
    if args.export is not None:
        from packings import write_dataset

        for name in s.data_vars:
            s[name].encoding = {"zlib": True}
        print(f"\nexported {write_dataset(s, args.export)}")
    if args.figures is not None:
        import matplotlib

        matplotlib.use("Agg")
        from transmissibility.study.deep_plot import save_deep_figures

        law = fits.get(("log_aspect_offset", 2))
        print("\n".join(str(p) for p in save_deep_figures(s, args.figures, law=law)))
    if args.page is not None:
        from bench_answer import _provenance_block, fill_page

        blocks["deep-provenance"] = _provenance_block({STUDY: ds}, script="bench_deep_limit.py")
        fill_page(args.page, blocks)


if __name__ == "__main__":
    main()
