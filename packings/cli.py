"""The ``transmissibility`` command line."""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

import numpy as np

from .compatibility import compatibility_matrix
from .contacts import ContactDetectionError
from .generate import CONVENTIONS, PROTOCOLS, MaxwellCountError, generate_packing
from .geometry import near_pairs
from .lp import LPError
from .packing import PackingFileError, read_packing, write_dataset, write_packing
from .rigidity import SingularNetworkError, rigidity_report

_EXPECTED = (
    PackingFileError,
    MaxwellCountError,
    LPError,
    ContactDetectionError,
    SingularNetworkError,
    ValueError,
    RuntimeError,
)


def _call() -> str:
    """The command line, for the provenance of what a command writes."""
    return shlex.join(["transmissibility", *sys.argv[1:]])


def _summary(p) -> str:
    return (
        f"N={p.n_particles} M={p.n_backbone} Nc={p.n_contacts} "
        f"({p.attrs.get('convention')}) phi={p.packing_fraction:.6f} "
        f"LPs={p.attrs.get('n_lp')} time={getattr(p, 'wall_seconds', float('nan')):.2f}s"
    )


def _cmd_generate(args) -> int:
    packing = generate_packing(
        n=args.n,
        aspect=args.aspect,
        rng=args.seed,
        protocol=args.protocol,
        convention=args.convention,
        strict=args.strict,
        solver=args.solver,
        call=_call(),
    )
    write_packing(packing, args.out)
    print(f"wrote {args.out}: {_summary(packing)}")
    return 0


def inspect_packing(packing) -> dict:
    """The quantities ``transmissibility inspect`` prints, as a dict."""
    geo = near_pairs(packing.position, packing.radius, packing.box_length, 1.0)
    listed = set(zip(packing.contact_i.tolist(), packing.contact_j.tolist(), strict=True))
    open_mask = np.array(
        [(i, j) not in listed for i, j in zip(geo.i.tolist(), geo.j.tolist(), strict=True)],
        dtype=bool,
    )
    info = {
        "N": packing.n_particles,
        "M": packing.n_backbone,
        "contacts": packing.n_contacts,
        "2M-1": 2 * packing.n_backbone - 1,
        "convention": packing.attrs.get("convention"),
        "packing_fraction": packing.packing_fraction,
        "smallest_gap": float(geo.gap[open_mask].min()) if open_mask.any() else None,
        "largest_overlap": float(max(0.0, -geo.gap.min())) if len(geo.gap) else 0.0,
        "rattlers": int(packing.rattler.sum()),
    }
    C = compatibility_matrix(
        packing.position,
        packing.box_length,
        packing.contact_i,
        packing.contact_j,
        particles=packing.backbone,
    )
    rep = rigidity_report(C)  # rank only where a dense SVD is cheap (DENSE_LIMIT)
    info.update(
        rank_C=rep.rank,
        self_stress_states=rep.n_self_stress,
        condition_number=rep.condition_number,
        min_self_stress=rep.min_stress,
    )
    info["provenance"] = {
        k: v
        for k, v in packing.attrs.items()
        if k.startswith(("version_", "call", "seed", "protocol"))
    }
    return info


def _cmd_inspect(args) -> int:
    info = inspect_packing(read_packing(args.file))
    if args.json:
        print(json.dumps(info, indent=2, default=str))
        return 0
    prov = info.pop("provenance")
    for key, value in info.items():
        print(f"{key:>20}: {value}")
    for key, value in prov.items():
        print(f"{key:>20}: {value}")
    return 0


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text + "\n")
    os.replace(tmp, path)


def _modes_summary(ds) -> str:
    a = ds.attrs
    W = a["width"]
    return (
        f"m={a['n_cut']} free modes={a['n_free_modes']} "
        f"chi W={a['chi'] * W:.3f}+-{a['chi_stderr'] * W:.3f} "
        f"kappa_0 W={a['kappa0'] * W:.3f}+-{a['kappa0_stderr'] * W:.3f} "
        f"f(0) W={a['f_mid'] * W:.3f}"
    )


def _run_modes(packing, *, out: Path, cut_x, method: str, plot_dir, call: str):
    """The direct method, modes.nc and its figures; returns (summary line, analysis)."""
    from transfer import analyze_modes, modes_dataset
    from transfer.plot import plot_modes

    res = analyze_modes(packing, cut_x=cut_x, method=method)
    ds = modes_dataset(res, call=call)
    write_dataset(ds, out)
    if plot_dir is not None:
        plot_modes(res, plot_dir)
    return _modes_summary(ds), res


def _cmd_modes(args) -> int:
    packing = read_packing(args.file)
    summary, _ = _run_modes(
        packing,
        out=Path(args.out),
        cut_x=args.cut_x,
        method=args.method,
        plot_dir=args.plot,
        call=_call(),
    )
    print(f"wrote {args.out}: {summary}")
    return 0


def _cmd_diagnose(args) -> int:
    from .diagnostics import (
        compression_scaling,
        mode_frequencies,
        plot_diagnostics,
        single_bond_ipr,
    )

    packing = read_packing(args.file)
    omega = mode_frequencies(packing)
    ipr = single_bond_ipr(packing)
    comp = compression_scaling(packing)
    low = float(np.mean(omega < 0.1 * omega.max()))
    if args.plot is not None:
        plot_diagnostics(out_dir=args.plot, frequencies=omega, ipr=ipr, compression=comp)
    print(
        f"{args.file}: {len(omega)} frequencies ({100 * low:.1f}% below max/10), "
        f"median IPR*M = {np.median(ipr.scaled):.2f}, "
        f"z - z_c ~ (phi - phi_c)^{comp.exponent:.3f}+-{comp.exponent_stderr:.3f} "
        "(O'Hern et al.: 0.5)"
    )
    return 0


def _cmd_spectrum(args) -> int:
    from transfer import cut_packing
    from transfer.exponents import direct_exponents, spectrum_dataset, strip_exponents

    packing = read_packing(args.file)
    cut = cut_packing(packing, cut_x=args.cut_x)
    call = _call()
    W = cut.width
    results = {}
    if args.method in ("strips", "both"):
        results["strips"] = strip_exponents(cut, strip_width=args.strip_width, overlap=args.layer)
    if args.method in ("direct", "both"):
        results["direct"] = direct_exponents(cut)
    main_spec = results.get("strips") or results["direct"]
    ds = spectrum_dataset(main_spec, cut, call=call)
    if args.method == "both":
        d = results["direct"]
        good = d.exponent[d.trusted]
        n = len(main_spec.exponent)
        direct = np.full(n, np.nan)
        direct[: min(n, len(good))] = good[:n]
        ds["direct_exponent"] = (("exponent_index",), direct)
        ds["difference"] = (("exponent_index",), main_spec.exponent - direct)
        ds["direct_exponent"].attrs = {
            "long_name": "direct exponents below their precision floor, by rank",
            "precision_floor": d.precision_floor,
        }
        ds["difference"].attrs = {"long_name": "strips minus direct"}
        ds.attrs["method"] = "both"
    write_dataset(ds, args.out)
    for name, spec in results.items():
        vals = " ".join(f"{v * W:.3f}" for v in spec.exponent)
        print(f"{name}: {len(spec.exponent)} exponents (x 1/W): {vals}")
    if args.plot is not None:
        from transfer.plot import plot_spectrum

        plot_spectrum(cut, results, args.plot)
    print(f"wrote {args.out}")
    return 0


def _cmd_theory(args) -> int:
    from theory.cli import run_theory_cli

    print(
        run_theory_cli(
            m_values=args.m, a=args.a, plot_dir=args.plot, reference_csv=args.reference or None
        )
    )
    return 0


def _demo_theory(res, out: Path) -> str:
    """The theory figure with the demo's measured profile, and a fitted against chi W
    (``res``: the demo's direct analysis)."""
    from theory import compare_a_chi, fit_projection, plot_theory
    from theory.reference import profile_data

    cut = res.cut
    prof = res.profile
    fit = fit_projection(
        prof.x, prof.f, m=res.zero.n_modes, W=cut.width, depth=cut.depth, edges=prof.edges
    )
    measured = profile_data(prof.x, prof.f, W=cut.width, label="this packing")
    plot_theory(out / "fig_theory.png", profiles=[measured])
    if res.chi is None:
        return f"a = {fit.a:.3f} +- {fit.a_stderr:.3f} (no chi fit)"
    cmp_ = compare_a_chi(fit, chi=res.chi.slope, chi_stderr=res.chi.slope_stderr)
    return cmp_.summary()


def _cmd_demo(args) -> int:
    from .plot import plot_packing

    out = Path(args.out)
    call = _call()
    packing = generate_packing(
        n=args.n, aspect=1.0, rng=args.seed, protocol="slp", convention="jammed", call=call
    )
    write_packing(packing, out / "packing.nc")
    plot_packing(packing, out / "packing.png")
    modes, res = _run_modes(
        packing, out=out / "modes.nc", cut_x=None, method="sparse", plot_dir=out, call=call
    )
    from transfer import direct_exponents, spectrum_dataset, strip_exponents
    from transfer.plot import plot_spectrum

    # the strips and the figures reuse the direct analysis of the same cut
    cut = res.cut
    spectra = {"strips": strip_exponents(cut), "direct": direct_exponents(cut, zero=res.zero)}
    write_dataset(spectrum_dataset(spectra["strips"], cut, call=call), out / "spectrum.nc")
    plot_spectrum(cut, spectra, out, modes=res)
    theory = _demo_theory(res, out)
    _write_text(out / "summary.json", json.dumps(inspect_packing(packing), indent=2, default=str))
    W = cut.width
    print(f"packing: {_summary(packing)}")
    print(f"modes: {modes}")
    print("strip exponents x W: " + " ".join(f"{v * W:.3f}" for v in spectra["strips"].exponent))
    print(f"theory: {theory}")
    written = sorted(x.name for x in out.iterdir() if not x.name.startswith("."))
    print(f"wrote {out}/: {', '.join(written)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="transmissibility",
        description="Signal transmissibility in marginally jammed disk packings.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="generate a marginally jammed packing")
    g.add_argument("--n", type=int, required=True, help="number of disks")
    g.add_argument("--aspect", type=float, default=1.0, help="box aspect Lx/Ly")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--protocol", choices=PROTOCOLS, default="slp")
    g.add_argument("--convention", choices=CONVENTIONS, default="jammed")
    g.add_argument("--strict", action="store_true", help="retry with the next seed on a bad count")
    g.add_argument("--solver", choices=("ipm", "simplex"), default="ipm", help="HiGHS solver")
    g.add_argument("--out", required=True, help="output netCDF file")
    g.set_defaults(func=_cmd_generate)

    i = sub.add_parser("inspect", help="summarise a packing file")
    i.add_argument("file")
    i.add_argument("--json", action="store_true")
    i.set_defaults(func=_cmd_inspect)

    md = sub.add_parser("modes", help="free modes of the cut packing (direct method)")
    md.add_argument("file", help="packing netCDF file")
    md.add_argument("--out", required=True, help="output modes netCDF file")
    md.add_argument("--cut-x", type=float, default=None, help="cut line x (default 0)")
    md.add_argument("--method", choices=("sparse", "dense"), default="sparse")
    md.add_argument("--plot", default=None, help="directory for figures 4, 5 and 6")
    md.set_defaults(func=_cmd_modes)

    sp = sub.add_parser("spectrum", help="decay exponents by the strip product or directly")
    sp.add_argument("file", help="packing netCDF file")
    sp.add_argument("--method", choices=("strips", "direct", "both"), default="strips")
    sp.add_argument("--out", required=True, help="output spectrum netCDF file")
    sp.add_argument("--cut-x", type=float, default=None)
    sp.add_argument("--strip-width", type=float, default=None, help="default: 3 x layer")
    sp.add_argument(
        "--layer",
        type=float,
        default=None,
        help="shared-layer thickness (default: longest contact + 1)",
    )
    sp.add_argument("--plot", default=None, help="directory for the spectrum figure and table")
    sp.set_defaults(func=_cmd_spectrum)

    th = sub.add_parser("theory", help="the projection-function theory: figure and table")
    th.add_argument("--m", type=int, nargs="+", default=[9, 17, 33, 91], help="mode counts")
    th.add_argument("--a", type=float, default=0.6, help="decay constant a (paper: 0.6)")
    th.add_argument("--plot", default=".", help="directory for fig_theory.png and the table")
    th.add_argument(
        "--reference", nargs="*", default=[], help="reference CSV files to overlay (see README)"
    )
    th.set_defaults(func=_cmd_theory)

    dg = sub.add_parser("diagnose", help="the uncut packing's checks against the literature")
    dg.add_argument("file", help="packing netCDF file")
    dg.add_argument("--plot", default=None, help="directory for figures 2 and 3")
    dg.set_defaults(func=_cmd_diagnose)

    d = sub.add_parser("demo", help="the end-to-end demo: packing, file and figure")
    d.add_argument("--out", default="results")
    d.add_argument("--n", type=int, default=256)
    d.add_argument("--seed", type=int, default=0)
    d.set_defaults(func=_cmd_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except _EXPECTED as exc:
        print(f"transmissibility {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
