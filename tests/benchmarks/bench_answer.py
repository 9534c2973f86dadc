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
        [--page docs/answer.md] [--overview docs/images/overview.png]

With ``--page`` the tables fill the page's ``<!-- answer:NAME -->`` blocks, with the
code's protocol fingerprint; ``make shipped`` runs it with every option, which rebuilds
every number, table, figure and dataset the repository ships.

The paper store comes from bench_study.py when it has run (same DIR).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import io
import re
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
    "paper_extended": "paper_extended",
    "deep_extended": "deep_extended",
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
                digits = 0 if da.name == "n_particles" else 1
                cells.append(f"{np.nanmean(v):.{digits}f}" if np.isfinite(v).any() else "-")
            print(f"| {w:g} | {d:g} | " + " | ".join(cells) + f" |  <!-- {method} -->")


def precision(ds) -> None:
    """The basis in double against extended precision, paired on each realisation:
    what the extended basis classifies differently and what it does to chi W."""
    depth = depth_dim(ds)
    print(
        f"| W | {depth} | N | digits | finite (double, extended) | realisations with a "
        "mode reclassified | fastest abs(kappa W) (double, extended) | chi W, fit "
        "(extended minus double) | chi W, side (extended minus double) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")

    def paired_chi(a, b, at):
        diff = (chi_W(ds, b)["chi_W"] - chi_W(ds, a)["chi_W"]).sel(at)
        st = ensemble(diff.expand_dims({k: [v] for k, v in at.items()}))
        return _fmt(float(st["mean"].item()), float(st["stderr"].item()), st["count"].item())

    for w in ds["width"].values:
        for d in ds[depth].values:
            at = {"width": w, depth: d}
            s = ds.sel(at).isel(seed=np.flatnonzero(ds["status"].sel(at).values == 1))
            if s.sizes["seed"] == 0:
                continue
            fastest = [
                float(np.nanmean(np.nanmax(np.abs(s[k] * s["box_width"]).values, axis=-1)))
                for k in ("kappa", "kappa_extended")
            ]
            changed = int(((s["mode_kind_extended"] != s["mode_kind"]).sum("p") > 0).sum())
            digits = sorted({int(v) for v in s["digits_extended"].values})
            print(
                f"| {w:g} | {d:g} | {float(s['n_particles'].mean()):.0f} "
                f"| {', '.join(map(str, digits))} "
                f"| {float(s['n_finite_basis'].mean()):.2f}, "
                f"{float(s['n_finite_extended'].mean()):.2f} "
                f"| {changed} of {s.sizes['seed']} | {fastest[0]:.2f}, {fastest[1]:.2f} "
                f"| {paired_chi('fit', 'fit_extended', at)} "
                f"| {paired_chi('side', 'side_extended', at)} |"
            )


def _sections(ds: dict) -> dict[str, str]:
    """Every table, as Markdown, by the name of the page block it fills."""
    blocks = {}

    def block(name, fn, *args):
        text = io.StringIO()
        with contextlib.redirect_stdout(text):
            fn(*args)
        blocks[name] = text.getvalue().strip("\n")
        print(text.getvalue())

    if "paper" in ds:
        block("paper", lambda: print(estimator_table(ds["paper"])))
        block("paper-depth-width", depth_and_width, ds["paper"])
        block("paper-a", _midline_a, ds["paper"])
        block("paper-counts", counts, ds["paper"], "paper shapes")
    if "paper_convention" in ds:
        block("paper-convention", lambda: print(estimator_table(ds["paper_convention"])))
        if "paper" in ds:
            block(
                "paper-convention-paired",
                paired,
                ds["paper"],
                ds["paper_convention"],
                "Paper convention minus jammed",
            )
    for name in ("protocol_slp", "protocol_paper"):
        if name in ds:
            block(name.replace("_", "-"), lambda n=name: print(estimator_table(ds[n])))
    if "deep" in ds:
        block("deep", lambda: print(estimator_table(ds["deep"])))
        block("deep-counts", counts, ds["deep"], "eight widths deep")
    if "widths_local" in ds:
        block("widths", lambda: print(estimator_table(ds["widths_local"])))
        block("widths-depth-width", depth_and_width, ds["widths_local"])
        block("widths-counts", counts, ds["widths_local"], "widths 20 to 56")
        block("widths-a", _midline_a, ds["widths_local"])
    for name in ("paper_extended", "deep_extended"):
        if name in ds:
            key = name.replace("_", "-")
            block(key, lambda n=name: print(estimator_table(ds[n])))
            block(f"{key}-paired", precision, ds[name])
    if "paper_extended" in ds:
        block("paper-extended-depth-width", depth_and_width, ds["paper_extended"])
    block("paired-tally", paired_tally, ds)
    return blocks


def paired_tally(ds: dict) -> None:
    """How many translation-paired modes each method finds, over every realisation of
    every study: the paired modes vanish on one face and are not finite."""
    for method in ("strips", "direct"):
        tally: dict[int, int] = {}
        for d in ds.values():
            if not np.any(d["n_transmitting"].sel(spectrum=method) >= 0):
                continue  # a study without this method
            vanish = (d["n_vanishing_left"] + d["n_vanishing_right"] - d["n_sliding"]).sel(
                spectrum=method
            )
            finite = d["n_finite"].sel(spectrum=method, quotient="translations")
            paired = done(d, (vanish - finite).where(finite >= 0).astype(float)).values
            for value in paired[np.isfinite(paired)].astype(int).ravel():
                tally[int(value)] = tally.get(int(value), 0) + 1
        total = sum(tally.values())
        counts = ", ".join(f"{k} in {v}" for k, v in sorted(tally.items(), key=lambda kv: -kv[1]))
        print(f"- {method}: translation-paired modes {counts} (of {total} realisations)")


def _midline_a(ds) -> None:
    a, err, n = fit_midline_a(ds)
    print(f"f(0) W: the projection theory's a fitted to {n} realisations: {a:.3f} ± {err:.3f}")


def _provenance_block(ds: dict, *, script: str = "bench_answer.py") -> str:
    """What made the page's numbers: the code, its protocol fingerprint, the date."""
    attrs = next(iter(ds.values())).attrs
    fingerprints = {str(d.attrs.get("protocol_fingerprint", "")) for d in ds.values()}
    return (
        f"Tables generated {datetime.date.today().isoformat()} by "
        f"`tests/benchmarks/{script}` (`make shipped`) from studies made by "
        f"transmissibility {attrs.get('version_transmissibility')}, protocol fingerprint "
        f"`{' '.join(sorted(fingerprints))}` (numpy {attrs.get('version_numpy')}, scipy "
        f"{attrs.get('version_scipy')}, highspy {attrs.get('version_highspy')}, numba "
        f"{attrs.get('version_numba')}, Python {attrs.get('version_python')})."
    )


def fill_page(page: Path, blocks: dict[str, str]) -> None:
    """Replace each ``<!-- answer:NAME -->`` ... ``<!-- /answer:NAME -->`` block of
    ``page`` with the table of that name; a block the page names and the run did not
    make, or a table no block names, is an error (the page would show stale numbers)."""
    from packings import write_text

    text = page.read_text(encoding="utf-8")
    named = set(re.findall(r"<!-- answer:([\w-]+) -->", text))
    if named - set(blocks) or set(blocks) - named:
        raise SystemExit(
            f"{page}: blocks without tables {sorted(named - set(blocks))}, "
            f"tables without blocks {sorted(set(blocks) - named)} (run every study: no --only)"
        )
    for name, body in blocks.items():
        pattern = re.compile(
            rf"(<!-- answer:{re.escape(name)} -->\n).*?(<!-- /answer:{re.escape(name)} -->)",
            re.S,
        )
        text, n = pattern.subn(lambda m, b=body: m.group(1) + b + "\n" + m.group(2), text)
        if n != 1:
            raise SystemExit(f"{page}: block {name!r} is not closed once")
    write_text(page, text)
    print(f"\nfilled {len(blocks)} blocks of {page}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CACHE)
    parser.add_argument("--export", type=Path, default=None)
    parser.add_argument("--page", type=Path, default=None, help="fill this page's blocks")
    parser.add_argument("--overview", type=Path, default=None, help="draw the README figure")
    parser.add_argument("--only", nargs="*", default=list(STUDIES))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    ds = {name: _run(name, args.out) for name in STUDIES if name in args.only}
    blocks = _sections(ds)
    if "paper" in ds and args.export is not None:
        print(f"\nexported {export_study(args.out / 'paper.zarr', args.export)}")
    if args.page is not None:
        blocks["provenance"] = _provenance_block(ds)
        fill_page(args.page, blocks)
    if args.overview is not None:
        import matplotlib

        matplotlib.use("Agg")  # a script that writes files
        from transmissibility.study.overview import save_overview

        paper = args.export if args.export is not None else args.out / "paper.zarr"
        print(f"drew {save_overview(paper, args.overview, cache=args.out / 'packings.cache')}")


if __name__ == "__main__":
    main()
