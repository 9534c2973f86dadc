"""The answer to "what is chi W?": every estimator, convention and protocol, widths, depths.

Runs (or resumes) the studies behind the README's answer on two local workers,
sharing one packing cache, and prints Markdown tables:

* the ``paper`` spec (four shapes x 20): chi W by estimator per shape and
  averaged over depths; the depth dependence (deepest minus shallowest, z);
  the width dependence between W = 22.2 and 73.5;
* ``paper_convention``: the same realisations with the weakest contact opened,
  paired differences against the jammed convention;
* ``protocol_paper`` / ``protocol_slp``: the paper's protocol against slp at N = 128;
* ``deep`` (eight widths deep): the basis-free strip estimators;
* ``specs/widths_local.toml``: chi W against W from 20 to 56, square and twice as deep;
* the mode counts against depth, and f(0) W against N with the fitted a.

    python tests/benchmarks/bench_answer.py [--out DIR] [--export notebooks/data/paper_study.nc]

The paper store comes from bench_study.py when it has run (same DIR).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from transmissibility.study import (
    chi_W,
    depth_dependence,
    ensemble,
    estimator_table,
    export_study,
    fit_midline_a,
    load_spec,
    open_study,
    run_study,
)
from transmissibility.study.aggregate import depth_dim, done

HERE = Path(__file__).parent
CACHE = HERE / ".cache" / "study"
STUDIES = {
    "paper": "paper",
    "paper_convention": "paper_convention",
    "protocol_slp": "protocol_slp",
    "protocol_paper": "protocol_paper",
    "deep": "deep",
    "widths_local": HERE / "specs" / "widths_local.toml",
}


def _run(name: str, out: Path):
    store = out / f"{name}.zarr"
    s = run_study(load_spec(STUDIES[name]), store, cache=out / "packings.cache", workers=2)
    print(f"<!-- {s.line()} -->")
    return open_study(store)


def _fmt(mean, err, n=None) -> str:
    if not np.isfinite(mean):
        return "-"
    tail = f" ({int(n)})" if n is not None else ""
    return f"{mean:.3f} ± {err:.3f}{tail}"


def _estimators(ds) -> list[str]:
    return [e for e in ds["estimator"].values if int(chi_W(ds, e)["count"].sum()) > 0]


def depth_and_width(ds) -> None:
    print("\nDepth dependence (deepest minus shallowest depth, chi W; z = difference / stderr):\n")
    names = _estimators(ds)
    print("| W | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for w in ds["width"].values:
        cells = []
        for e in names:
            dep = depth_dependence(chi_W(ds, e)["chi_W"]).sel(width=w)
            cells.append(f"{float(dep['difference']):+.3f} (z {float(dep['z']):+.1f})")
        print(f"| {w:g} | " + " | ".join(cells) + " |")
    print("\nWidth dependence (averaged over depths: widest minus narrowest, chi W):\n")
    print("| estimator | narrowest | widest | difference (z) |")
    print("|---|---|---|---|")
    for e in names:
        st = chi_W(ds, e, pooled=True)
        a, b = st.isel(width=0), st.isel(width=-1)
        diff = float(b["mean"] - a["mean"])
        err = float(np.sqrt(a["stderr"] ** 2 + b["stderr"] ** 2))
        print(
            f"| {e} | {_fmt(float(a['mean']), float(a['stderr']))} | "
            f"{_fmt(float(b['mean']), float(b['stderr']))} | {diff:+.3f} (z {diff / err:+.1f}) |"
        )


def paired(ds_a, ds_b, label: str) -> None:
    """Per-realisation differences of chi W between two stores of the same realisations."""
    print(f"\n{label} (paired over the same realisations, b minus a):\n")
    names = [e for e in _estimators(ds_a) if e in _estimators(ds_b)]
    depth = depth_dim(ds_a)
    print(f"| W | {depth} | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for w in ds_a["width"].values:
        for d in ds_a[depth].values:
            cells = []
            for e in names:
                diff = (chi_W(ds_b, e)["chi_W"] - chi_W(ds_a, e)["chi_W"]).sel(
                    width=w, **{depth: d}
                )
                st = ensemble(diff.expand_dims(width=[w], **{depth: [d]}))
                cells.append(
                    _fmt(float(st["mean"].item()), float(st["stderr"].item()), st["count"].item())
                )
            print(f"| {w:g} | {d:g} | " + " | ".join(cells) + " |")


def counts(ds, name: str) -> None:
    print(f"\nMode counts, {name} (mean over realisations):\n")
    depth = depth_dim(ds)
    cols = [
        "N",
        "free",
        "finite (basis)",
        "transmitting",
        "finite",
        "vanishing",
        "paired",
        "sliding",
    ]
    print(f"| W | {depth} | " + " | ".join(cols) + " |")
    print("|---|---|" + "---|" * len(cols))
    method = "strips" if np.any(ds["n_transmitting"].sel(spectrum="strips") >= 0) else "direct"
    sel = {"spectrum": method, "quotient": "translations"}
    vanish = (ds["n_vanishing_left"] + ds["n_vanishing_right"] - ds["n_sliding"]).sel(
        spectrum=method
    )
    series = [
        ds["n_particles"],
        ds["n_free_modes"],
        ds["n_finite_basis"],
        ds["n_transmitting"].sel(sel),
        ds["n_finite"].sel(sel),
        vanish,
        vanish - ds["n_finite"].sel(sel),
        ds["n_sliding"].sel(spectrum=method),
    ]
    for w in ds["width"].values:
        for d in ds[depth].values:
            cells = []
            for da in series:
                v = done(ds, da.where(da >= 0).astype(float)).sel(width=w, **{depth: d}).values
                cells.append(f"{np.nanmean(v):.1f}" if np.isfinite(v).any() else "-")
            print(f"| {w:g} | {d:g} | " + " | ".join(cells) + f" |  <!-- {method} -->")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CACHE)
    parser.add_argument("--export", type=Path, default=None)
    parser.add_argument("--only", nargs="*", default=list(STUDIES))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    ds = {name: _run(name, args.out) for name in STUDIES if name in args.only}
    if "paper" in ds:
        print("\n## chi W at the paper's four shapes, by estimator\n")
        print(estimator_table(ds["paper"]))
        depth_and_width(ds["paper"])
        a, err, n = fit_midline_a(ds["paper"])
        print(
            f"\nf(0) W: the projection theory's a fitted to {n} realisations: {a:.3f} ± {err:.3f}"
        )
        counts(ds["paper"], "paper shapes")
        if args.export is not None:
            print(f"\nexported {export_study(args.out / 'paper.zarr', args.export)}")
    if "paper_convention" in ds:
        print("\n## The paper convention (Nc = 2M - 2)\n")
        print(estimator_table(ds["paper_convention"]))
        if "paper" in ds:
            paired(ds["paper"], ds["paper_convention"], "Paper convention minus jammed")
    for name in ("protocol_slp", "protocol_paper"):
        if name in ds:
            print(f"\n## {name}\n")
            print(estimator_table(ds[name]))
    if "deep" in ds:
        print("\n## Eight widths deep\n")
        print(estimator_table(ds["deep"]))
        counts(ds["deep"], "eight widths deep")
    if "widths_local" in ds:
        print("\n## Widths 20 to 56\n")
        print(estimator_table(ds["widths_local"]))
        depth_and_width(ds["widths_local"])
        counts(ds["widths_local"], "widths 20 to 56")
        a, err, n = fit_midline_a(ds["widths_local"])
        print(f"\nf(0) W: a fitted to {n} realisations: {a:.3f} ± {err:.3f}")


if __name__ == "__main__":
    main()
