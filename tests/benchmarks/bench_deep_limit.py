"""The deep limit's tables: channels against depth, the laws, g(0), from the deep_channels study.

Runs (or resumes) the study and the width trend's (``deep_widths``: W = 15 to 128 at
D/W = 1 and 2) on two workers, reduces it with
:func:`transmissibility.study.deep.deep_summary`, prints Markdown tables, and with
``--page`` fills docs/deep_limit.md's generated blocks, with ``--export`` and
``--export-widths`` writes the summaries the notebook reads
(notebooks/data/deep_channels.nc, deep_widths.nc), with ``--figures`` its figures.

    python tests/benchmarks/bench_deep_limit.py [--out DIR] [--page docs/deep_limit.md]
        [--export notebooks/data/deep_channels.nc]
        [--export-widths notebooks/data/deep_widths.nc] [--figures DIR] [--read]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from transmissibility.study import load_spec, open_study, run_study
from transmissibility.study.deep import CHANNEL_LAWS, deep_summary, fit_channel_law

CACHE = Path(__file__).parent / ".cache" / "shipped"
STUDY = "deep_channels"
# the width trend: W = 15 to 128 at D/W = 1 and 2
WIDTHS_STUDY = "deep_widths"
# the channel law the figures draw and the width trend tests (docs/deep_limit.md)
TREND_LAW = "log_aspect_offset"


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


# the translation quotient keeps each face's uniform motion relative to the other face:
# x and y, on either face, rates near zero (transfer.spectrum's module docstring)
SLIDINGS = 4


def sliding_table(ds) -> str:
    """Per shape: the channels, the channels' rates with |kappa W| < G0_HALF_WIDTH in
    the convention and in the layer quotient, and min(channels, SLIDINGS), the near-zero
    rates the convention's relative slidings of the faces alone would give."""
    from transmissibility.study.deep import G0_HALF_WIDTH

    rows = [
        "| W | D/W | channels | near zero, convention | min(channels, 4) "
        "| near zero, layer quotient |",
        "|---|---|---|---|---|---|",
    ]
    for w in ds["width"].values:
        for a in ds["aspect"].values:
            c = ds.sel(width=w, aspect=a)
            done = (c["status"] == 1).values
            if not done.any():
                continue
            W = c["box_width"].values[done][:, None]
            n = c["n_channels"].values[done].astype(float)
            near = {
                q: np.sum(np.abs(c[name].values[done] * W) < G0_HALF_WIDTH, axis=1)
                for q, name in (("conv", "channel_kappa_finite"), ("layers", "channel_kappa"))
            }
            sem = {q: v.std(ddof=1) / np.sqrt(len(v)) for q, v in near.items()}
            rows.append(
                f"| {w:g} | {a:g} | {n.mean():.1f} | {_pm(near['conv'].mean(), sem['conv'], 1)} "
                f"| {np.minimum(n, SLIDINGS).mean():.1f} "
                f"| {_pm(near['layers'].mean(), sem['layers'], 1)} |"
            )
    return "\n".join(rows)


def widths_table(w, law) -> str:
    """The width trend (deep_widths): channels against the law fitted on deep_channels'
    two narrowest widths (a prediction for every other width), and g(0) in both
    quotients, at each D/W the study has."""
    aspects = [float(a) for a in w["aspect"].values]
    head = ["| W | N at D/W = 1 | realisations"]
    for a in aspects:
        head.append(f" | channels, D/W = {a:g} | law, D/W = {a:g} | channels / W, D/W = {a:g}")
    for a in aspects:
        head.append(f" | g(0) layers, D/W = {a:g} | g(0) convention, D/W = {a:g}")
    n_cols = 2 + 3 * len(aspects) + 2 * len(aspects)
    rows = ["".join(head) + " |", "|---" * (n_cols + 1) + "|"]
    for width in w["width"].values:
        cells = w.sel(width=width)
        n = [int(cells["n_realisations"].sel(aspect=a)) for a in aspects]
        if not any(n):
            continue
        first = cells.sel(aspect=aspects[0])
        row = [f"{width:g}", f"{round(float(first['n_particles']))}", "/".join(map(str, n))]
        for a in aspects:
            c = cells.sel(aspect=a)
            W, D = float(c["box_width"]), float(c["box_depth"])
            ch, che = float(c["n_channels"]), float(c["n_channels_stderr"])
            row += [_pm(ch, che), f"{float(law.predict(W, D)[0]):.2f}", _pm(ch / W, che / W, 3)]
        for a in aspects:
            c = cells.sel(aspect=a)
            row += [
                _pm(float(c[name]), float(c[f"{name}_stderr"])) for name in ("g0", "g0_finite")
            ]
        rows.append("| " + " | ".join(row) + " |")
    rows += ["", "| D/W | n_c = a W - c: a | c | chi² / dof |", "|---|---|---|---|"]
    for a in aspects:
        rows.append(_linear_row(w.sel(aspect=a), a))
    return "\n".join(rows)


def _linear_row(c, aspect: float) -> str:
    """The channels at one D/W against W: n_c = a W - c, weighted by the standard errors."""
    W, n, e = (c[k].values for k in ("box_width", "n_channels", "n_channels_stderr"))
    ok = np.isfinite(W) & np.isfinite(n) & np.isfinite(e) & (e > 0)
    if ok.sum() < 3:
        return f"| {aspect:g} | - | - | - |"
    X = np.stack([W[ok], -np.ones(ok.sum())], axis=1) / e[ok, None]
    coef, *_ = np.linalg.lstsq(X, n[ok] / e[ok], rcond=None)
    cov = np.linalg.inv(X.T @ X)
    chi2 = float(np.sum((X @ coef - n[ok] / e[ok]) ** 2))
    se = np.sqrt(np.diag(cov))
    return (
        f"| {aspect:g} | {_pm(coef[0], se[0], 3)} | {_pm(coef[1], se[1])} "
        f"| {chi2:.1f} / {ok.sum() - 2} |"
    )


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
    parser.add_argument(
        "--export-widths", type=Path, default=None, help="the width trend's summary"
    )
    parser.add_argument("--figures", type=Path, default=None)
    parser.add_argument("--read", action="store_true", help="read the store as it is")
    args = parser.parse_args()
    stores = {name: args.out / f"{name}.zarr" for name in (STUDY, WIDTHS_STUDY)}
    for name, store in stores.items():
        if not args.read:
            cache = args.out / "packings.cache"
            summary = run_study(load_spec(name), store, cache=cache, workers=2)
            print(f"<!-- {summary.line()} -->")
    ds = open_study(stores[STUDY])
    s = deep_summary(ds)
    blocks = {"deep-channels": channels_table(s)}
    blocks["deep-laws"], fits = laws_table(s)
    widths = open_study(stores[WIDTHS_STUDY])
    w = deep_summary(widths)
    blocks["deep-widths"] = widths_table(w, fits[(TREND_LAW, 2)])
    blocks["deep-g0"] = g0_table(s)
    blocks["deep-sliding"] = sliding_table(ds)
    blocks["deep-trapped"] = trapped_table(s)
    blocks["deep-paper"] = paper_table()
    for name, body in blocks.items():
        print(f"\n# {name}\n\n{body}")
    for summary, path in ((s, args.export), (w, args.export_widths)):
        if path is not None:
            from packings import write_dataset

            for name in summary.data_vars:
                summary[name].encoding = {"zlib": True}
            print(f"\nexported {write_dataset(summary, path)}")
    if args.figures is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from transmissibility.study.deep_plot import plot_width_trend, save_deep_figures

        law = fits.get((TREND_LAW, 2))
        print("\n".join(str(p) for p in save_deep_figures(s, args.figures, law=law)))
        fig = plot_width_trend(w, law=law)[0].figure
        fig.savefig(args.figures / "width_trend.png")
        plt.close(fig)
        print(args.figures / "width_trend.png")
    if args.page is not None:
        from bench_answer import _provenance_block, fill_page

        blocks["deep-provenance"] = _provenance_block(
            {STUDY: ds, WIDTHS_STUDY: widths}, script="bench_deep_limit.py"
        )
        fill_page(args.page, blocks)


if __name__ == "__main__":
    main()
