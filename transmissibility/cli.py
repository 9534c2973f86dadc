"""The ``transmissibility`` command line: parse, call the library, print one line.

Every command that draws figures renders them with matplotlib's Agg backend
(chosen here, never in the library) and writes every file atomically.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import signal
import sys
import threading
from contextlib import contextmanager
from pathlib import Path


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
    from packings import generate_packing, write_packing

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


def _cmd_inspect(args) -> int:
    from packings import inspect_packing, read_packing

    info = inspect_packing(read_packing(args.file), conditioning=args.conditioning)
    if args.json:
        print(json.dumps(info, indent=2, default=str))
        return 0
    provenance = info.pop("provenance")
    rows = {**info, **provenance}
    width = max(map(len, rows))
    for key, value in rows.items():
        print(f"{key:>{width}}: {value}")
    return 0


def _modes_summary(ds) -> str:
    """One line of a ``modes.nc`` dataset: counts and its stored chi W, kappa_0 W, f(0) W."""
    names = ("chi_W", "chi_W_stderr", "kappa_0_W", "kappa_0_W_stderr", "f_mid_W")
    v = {name: float(ds[name]) for name in names}
    return (
        f"m={ds.attrs['n_cut']} free modes={ds.attrs['n_free_modes']} "
        f"chi W={v['chi_W']:.3f}+-{v['chi_W_stderr']:.3f} "
        f"kappa_0 W={v['kappa_0_W']:.3f}+-{v['kappa_0_W_stderr']:.3f} "
        f"f(0) W={v['f_mid_W']:.3f}"
    )


def save_mode_figures(res, out_dir) -> list[Path]:
    """Figures 4, 5 and 6 of the direct analysis ``res`` into ``out_dir``."""
    from transfer.plot import plot_basis_modes, plot_cut_mode, plot_decay_rates

    from .figures import save_figure

    out = Path(out_dir)
    paths = [save_figure(plot_cut_mode(res), out / "fig4_cut_mode.png")]
    if res.basis is not None:
        paths.append(save_figure(plot_basis_modes(res), out / "fig5_basis_modes.png"))
        paths.append(save_figure(plot_decay_rates(res), out / "fig6_decay_rates.png"))
    return paths


def run_modes(packing, *, out: Path, cut_x, method: str, plot_dir, call: str):
    """The direct method, modes.nc and its figures; returns (summary line, analysis)."""
    from packings import write_dataset
    from transfer import analyze_modes, modes_dataset

    res = analyze_modes(packing, cut_x=cut_x, method=method)
    ds = modes_dataset(res, call=call)
    write_dataset(ds, out)
    if plot_dir is not None:
        save_mode_figures(res, plot_dir)
    return _modes_summary(ds), res


def _created(dirs: list[Path]) -> str:
    """The note a command's line ends with when it created a directory output."""
    return f"; created directory {dirs[-1]}" if dirs else ""


def _cmd_modes(args) -> int:
    from packings import read_packing_or_network
    from packings.io.files import make_output_directory, require_output_directory

    out = require_output_directory(args.out)
    packing = read_packing_or_network(args.file)
    summary, res = run_modes(
        packing, out=out, cut_x=args.cut_x, method=args.method, plot_dir=None, call=_call()
    )
    created = []
    if args.figures is not None:
        created = make_output_directory(args.figures)
        save_mode_figures(res, args.figures)
    print(f"wrote {args.out}: {summary}{_created(created)}")
    return 0


def _cmd_import(args) -> int:
    from packings import import_packing, write_packing
    from packings.io.files import require_output_directory

    require_output_directory(args.out)
    box = None if args.box is None else (args.box if len(args.box) == 2 else args.box[0])
    res = import_packing(
        args.file,
        format=args.format,
        box=box,
        gap_tol=args.gap_tol,
        overlap_tol=args.overlap_tol,
        frame=args.frame,
        convention=args.convention,
        jam=args.jam,
        call=_call(),
    )
    write_packing(res.packing, args.out)
    print(f"wrote {args.out}: {res.summary()}")
    return 0


def _cmd_lattice(args) -> int:
    from packings import kagome_cell, kagome_lattice, network_counts, write_network

    cell = kagome_cell(*args.kagome)
    net = kagome_lattice(
        cell, width=args.width, rows=args.rows, disorder=args.disorder, rng=args.seed
    )
    net.attrs.update(seed=args.seed, call=_call())
    write_network(net, args.out)
    c = network_counts(net)
    extra = "" if c.n_floppy is None else f", floppy {c.n_floppy}, self-stress {c.n_self_stress}"
    print(
        f"wrote {args.out}: kagome {cell.params} {args.width} cells x {args.rows} rows, "
        f"{net.n_nodes} nodes, {net.n_bonds} bonds (2M - B = {c.maxwell}{extra})"
    )
    return 0


def _cmd_diagnose(args) -> int:
    from packings import (
        diagnose_packing,
        plot_compression_scaling,
        plot_frequency_density,
        plot_single_bond_ipr,
        read_packing,
    )

    from .figures import save_figure

    d = diagnose_packing(read_packing(args.file))
    if args.figures is not None:
        out = Path(args.figures)  # the names the --figures help gives
        save_figure(plot_frequency_density(d.frequencies), out / "frequency_density.png")
        save_figure(plot_single_bond_ipr(d.ipr), out / "single_bond_ipr.png")
        save_figure(plot_compression_scaling(d.compression), out / "compression_scaling.png")
    print(f"{args.file}: {d.summary()}")
    return 0


def save_spectrum_figures(cut, results: dict, out_dir, *, modes=None) -> list[Path]:
    """``fig_spectrum.png`` and ``spectrum_table.csv`` of the spectra ``results``."""
    from packings import write_text
    from transfer import analyze_modes
    from transfer.plot import plot_spectrum, spectrum_table

    from .figures import save_figure

    out = Path(out_dir)
    if modes is None:
        modes = analyze_modes(cut.source, cut_x=cut.cut_x, spectrum=False)
    fig = save_figure(plot_spectrum(cut, results, modes=modes), out / "fig_spectrum.png")
    table = write_text(out / "spectrum_table.csv", spectrum_table(cut, results, modes=modes))
    return [fig, table]


def _layers_line(spec) -> str:
    """The layers a spectrum used, and which were defaults and from what."""
    a = spec.attrs
    used = f"end layer {a['end_layer']:.4g}"
    if "strip_width" in a:
        used += (
            f", shared layer {a['shared_layer']:.4g}, strip width {a['strip_width']:.4g} "
            f"({a['n_strips']} strips)"
        )
    return f"{spec.method} layers: {used}" + (
        f" ({a['layer_defaults']})" if a["layer_defaults"] else ""
    )


def _cmd_spectrum(args) -> int:
    from packings import read_packing_or_network, write_dataset
    from packings.io.files import make_output_directory, require_output_directory
    from transfer import cut_packing, direct_decay_rates, spectrum_dataset, strip_decay_rates

    require_output_directory(args.out)
    packing = read_packing_or_network(args.file)
    cut = cut_packing(packing, cut_x=args.cut_x)
    W = cut.width
    results = {}
    if args.method in ("strips", "both"):
        results["strips"] = strip_decay_rates(
            cut,
            end_layer=args.end_layer,
            strip_width=args.strip_width,
            shared_layer=args.shared_layer,
            quotient=args.quotient,
        )
    if args.method in ("direct", "both"):
        results["direct"] = direct_decay_rates(
            cut, end_layer=args.end_layer, quotient=args.quotient
        )
    main_spec = results.get("strips") or results["direct"]
    ds = spectrum_dataset(main_spec, cut, call=_call(), direct=results.get("direct"))
    write_dataset(ds, args.out)
    for name, spec in results.items():
        vals = " ".join(f"{v * W:.3f}" for v in spec.kappa)
        print(
            f"{name}: {spec.n_transmitting} transmitting + {spec.n_finite} finite of "
            f"{spec.n_free_modes} free modes; kappa W = {vals}"
        )
        print(_layers_line(spec))
        if spec.warning:
            print(f"warning: {spec.warning}", file=sys.stderr)
    if "pairing" in ds.attrs and ds.attrs["pairing"].startswith("failed"):
        print(f"warning: strips and direct not paired: {ds.attrs['pairing']}", file=sys.stderr)
    created = []
    if args.figures is not None:
        created = make_output_directory(args.figures)
        save_spectrum_figures(cut, results, args.figures)
    print(f"wrote {args.out}{_created(created)}")
    return 0


def run_theory(*, m_values, a: float, out_dir, reference_csv=()) -> str:
    """``fig_theory.png`` and ``theory_table.csv`` into ``out_dir``; returns the printable text."""
    from packings import write_text
    from theory import (
        MidlineData,
        ProfileData,
        format_theory_table,
        load_reference_csv,
        plot_theory,
        theory_table,
        theory_table_csv,
    )

    from .figures import save_figure

    if not m_values:
        raise ValueError("need at least one m")
    out = Path(out_dir)
    refs = [load_reference_csv(p) for p in reference_csv]
    profiles = [r for r in refs if isinstance(r, ProfileData)]
    midlines = [r for r in refs if isinstance(r, MidlineData)]
    rows = theory_table(m_values, a=a)
    ax = plot_theory(m_values=m_values, a=a, profiles=profiles, midlines=midlines)
    fig = save_figure(ax, out / "fig_theory.png")
    table = write_text(out / "theory_table.csv", theory_table_csv(rows, a=a))
    text = [format_theory_table(rows, a=a)]
    for r in refs:
        kind = "profile" if isinstance(r, ProfileData) else "f(0) W against N"
        text.append(f"reference: {r.label} ({kind}; source: {r.source})")
    text.append(f"wrote {fig} and {table}")
    return "\n".join(text)


def _cmd_theory(args) -> int:
    print(
        run_theory(m_values=args.m, a=args.a, out_dir=args.out_dir, reference_csv=args.reference)
    )
    return 0


def _cmd_demo(args) -> int:
    from .demo import run_demo

    return run_demo(
        out=Path(args.out_dir), n=args.n, seed=args.seed, call=_call(), study=not args.no_study
    )


def _cmd_study(args) -> int:
    from . import study

    if args.study_command == "run":
        spec = study.load_spec(args.spec)
        summary = study.run_study(
            spec,
            args.out,
            cache=args.cache,
            scheduler=args.scheduler,
            workers=args.workers,
            retry_failed=args.retry_failed,
            call=_call(),
        )
        print(summary.line())
    elif args.study_command == "status":
        print(study.study_status(args.store))
    else:
        partial = study.partial_note(study.open_study(args.store, load=False)["status"].values)
        if partial:
            print(f"{args.store}: {partial}; the figures show the realisations done")
        for path in study.save_study_figures(args.store, args.out_dir):
            print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from packings.conventions import CONVENTIONS, DEFAULT_LP_SOLVER, LP_SOLVERS, PROTOCOLS

    from . import __version__

    parser = argparse.ArgumentParser(
        prog="transmissibility",
        description="Signal transmissibility in marginally jammed disk packings.",
        epilog=f"Set {DEBUG_ENV}=1 (or pass --debug) to see the traceback behind an error.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback of an error")
    sub = parser.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="generate a marginally jammed packing")
    g.add_argument(
        "--n-particles", "--n", dest="n", type=int, required=True, help="number of disks N"
    )
    g.add_argument(
        "--aspect",
        type=float,
        default=1.0,
        help="box aspect Lx / Ly, depth over width (default 1)",
    )
    g.add_argument("--seed", type=int, default=0, help="random seed, recorded in the file")
    g.add_argument(
        "--protocol", choices=PROTOCOLS, default="slp", help="jamming protocol (default slp)"
    )
    g.add_argument(
        "--convention",
        choices=CONVENTIONS,
        default="jammed",
        help="jammed: Nc = 2M - 1; paper: Nc = 2M - 2, weakest contact opened (default jammed)",
    )
    g.add_argument(
        "--strict", action="store_true", help="retry with the next seed on a wrong count"
    )
    g.add_argument(
        "--solver",
        choices=LP_SOLVERS,
        default=None,
        help="HiGHS solver of the growth LPs (default: "
        + ", ".join(f"{v} for {k}" for k, v in DEFAULT_LP_SOLVER.items())
        + ")",
    )
    g.add_argument("--out", required=True, help="the packing file to write (netCDF-4)")
    g.set_defaults(func=_cmd_generate)

    i = sub.add_parser("inspect", help="summarise a packing file")
    i.add_argument("file", help="a packing file")
    i.add_argument("--json", action="store_true", help="print JSON instead of aligned text")
    i.add_argument(
        "--conditioning",
        action="store_true",
        help="also the rank of C, its states of self-stress and free (zero-energy) modes, and the condition "
        "number (dense SVDs: seconds at N = 1024)",
    )
    i.set_defaults(func=_cmd_inspect)

    md = sub.add_parser("modes", help="free modes of the cut packing (direct method)")
    md.add_argument("file", help="a packing file or a network file")
    md.add_argument(
        "--out", required=True, help="the modes file to write (netCDF-4; its directory must exist)"
    )
    md.add_argument(
        "--cut-x",
        type=float,
        default=None,
        help="the cut line x, in [0, Lx) (the file's length unit; default 0)",
    )
    md.add_argument(
        "--method",
        choices=("sparse", "dense"),
        default="sparse",
        help="free modes by one sparse LU (default) or a dense SVD",
    )
    md.add_argument(
        "--figures",
        metavar="DIR",
        default=None,
        help="directory for the paper's figures 4 to 6 (created if missing)",
    )
    md.set_defaults(func=_cmd_modes)

    sp = sub.add_parser("spectrum", help="decay exponents by the strip product or directly")
    sp.add_argument("file", help="a packing file or a network file")
    sp.add_argument(
        "--method",
        choices=("strips", "direct", "both"),
        default="strips",
        help="the strip product (default), the whole-system modes, or both side by side",
    )
    sp.add_argument(
        "--out",
        required=True,
        help="the spectrum file to write (netCDF-4; its directory must exist)",
    )
    sp.add_argument(
        "--cut-x",
        type=float,
        default=None,
        help="the cut line x, in [0, Lx) (the file's length unit; default 0)",
    )
    sp.add_argument(
        "--end-layer",
        type=float,
        default=None,
        help="thickness b of the end layers where displacements are imposed and measured, "
        "in (longest contact, depth/2] (default: 3 for a packing, one row of a lattice, "
        "1.5 longest bonds for another network)",
    )
    sp.add_argument(
        "--shared-layer",
        type=float,
        default=None,
        help="thickness t of the layers neighbouring strips share, thicker than the "
        "longest contact (default: the longest contact + 1 for a packing, one row of a "
        "lattice, the longest contact + half the longest bond for another network)",
    )
    sp.add_argument(
        "--strip-width",
        type=float,
        default=None,
        help="strip width, at least shared + end layer (default: 3 shared layers; two rows "
        "of a lattice)",
    )
    sp.add_argument(
        "--quotient",
        choices=("translations", "finite", "layers"),
        default="translations",
        help="remove the translations of the whole from the end relation (default), "
        "also every mode that vanishes on a face, or (strips only) take each end layer "
        "modulo its own uniform motion (well conditioned for zero-mean modes: lattices)",
    )
    sp.add_argument(
        "--figures",
        metavar="DIR",
        default=None,
        help="directory for the spectrum figure and table (created if missing)",
    )
    sp.set_defaults(func=_cmd_spectrum)

    th = sub.add_parser("theory", help="the projection-function theory: figure and table")
    th.add_argument(
        "--modes",
        "--m",
        dest="m",
        type=int,
        nargs="+",
        default=[9, 17, 33, 91],
        help="numbers of free modes m of the curves (default: the paper's 9 17 33 91)",
    )
    th.add_argument(
        "--decay-constant",
        "--a",
        dest="a",
        type=float,
        default=0.6,
        help="a: mode p decays over W / (p a) (default: the paper's 0.6)",
    )
    th.add_argument(
        "--out-dir", default=".", help="directory for fig_theory.png and theory_table.csv"
    )
    th.add_argument(
        "--reference", nargs="*", default=[], help="reference CSV files to overlay (see README)"
    )
    th.set_defaults(func=_cmd_theory)

    im = sub.add_parser("import", help="a packing made by another code, as a packing file")
    im.add_argument("file", help="CSV/text, .npy/.npz, extended XYZ, GSD or LAMMPS data/dump file")
    im.add_argument(
        "--out",
        required=True,
        help="the packing file to write (netCDF-4; its directory must exist)",
    )
    im.add_argument(
        "--format",
        choices=("csv", "npy", "npz", "xyz", "gsd", "lammps-data", "lammps-dump"),
        default=None,
        help="file format (default: from the suffix)",
    )
    im.add_argument(
        "--box",
        type=float,
        nargs="+",
        default=None,
        metavar="L",
        help="periodic box Lx [Ly] in the file's units, for files that hold none",
    )
    im.add_argument(
        "--gap-tol",
        type=float,
        default=None,
        help="pairs with |gap| at most this are contacts (largest radii; default: the "
        "widest jump in the gaps, which must span a factor 100)",
    )
    im.add_argument(
        "--overlap-tol",
        type=float,
        default=1e-8,
        help="largest overlap accepted (largest radii; default 1e-8)",
    )
    im.add_argument("--frame", type=int, default=-1, help="trajectory frame (default: the last)")
    im.add_argument(
        "--convention",
        choices=CONVENTIONS,
        default=None,
        help="the contact count wanted (default: whatever the file's count is)",
    )
    im.add_argument(
        "--jam",
        action="store_true",
        help="take a soft-disk packing at a small positive pressure (overlapping, as "
        "LAMMPS, HOOMD-blue or jax-md leave it) to a nearby exact jamming point; "
        "keeps the order, box and radius ratios, and reports the displacements",
    )
    im.set_defaults(func=_cmd_import)

    la = sub.add_parser("lattice", help="a deformed kagome lattice, as a network file")
    la.add_argument(
        "--kagome",
        type=float,
        nargs=4,
        default=[0.1, 0.1, 0.1, 0.0],
        metavar=("X1", "X2", "X3", "Z"),
        help="Kane & Lubensky's parameters (default: the twisted kagome 0.1 0.1 0.1 0)",
    )
    la.add_argument("--width", type=int, required=True, help="cells along the periodic width")
    la.add_argument("--rows", type=int, required=True, help="rows along the depth (even)")
    la.add_argument(
        "--disorder",
        type=float,
        default=0.0,
        help="standard deviation of random node displacements (cells; default 0)",
    )
    la.add_argument("--seed", type=int, default=0, help="random seed of the displacements")
    la.add_argument("--out", required=True, help="the network file to write (netCDF-4)")
    la.set_defaults(func=_cmd_lattice)

    dg = sub.add_parser("diagnose", help="the uncut packing's checks against the literature")
    dg.add_argument("file", help="a packing file")
    dg.add_argument(
        "--figures",
        metavar="DIR",
        default=None,
        help="write frequency_density.png, single_bond_ipr.png and compression_scaling.png "
        "into DIR (the paper's figures 2 and 3)",
    )
    dg.set_defaults(func=_cmd_diagnose)

    d = sub.add_parser("demo", help="the end-to-end demo: packing, file and figure")
    d.add_argument(
        "--out-dir", default="results", help="directory for everything (default results)"
    )
    d.add_argument(
        "--n-particles", "--n", dest="n", type=int, default=256, help="disks (default 256)"
    )
    d.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    d.add_argument(
        "--no-study", action="store_true", help="skip the small ensemble study at the end"
    )
    d.set_defaults(func=_cmd_demo)

    st = sub.add_parser("study", help="ensemble studies over widths, depths and realisations")
    ss = st.add_subparsers(dest="study_command", required=True)
    r = ss.add_parser("run", help="run (or resume) a study into a zarr store")
    r.add_argument("spec", help="a spec TOML file, or the name of a shipped spec (paper, ...)")
    r.add_argument("--out", required=True, help="the study's zarr store (a directory)")
    r.add_argument(
        "--cache",
        default=None,
        help="directory of cached packing files (default: the store's path + '.cache', "
        "e.g. paper.zarr.cache beside paper.zarr; share one between studies to generate "
        "no packing twice)",
    )
    r.add_argument(
        "--scheduler",
        default=None,
        help="address of a running dask scheduler (tcp:// or tls://HOST:PORT; TLS "
        "credentials from dask's configuration, distributed.comm.tls.*: see "
        "docs/studies.md); whoever runs that scheduler can run code in this process",
    )
    r.add_argument(
        "--workers",
        type=int,
        default=None,
        help="local worker processes, listening on 127.0.0.1 only (default: the cores)",
    )
    r.add_argument(
        "--retry-failed",
        action="store_true",
        help="compute the failed realisations again (by default they keep their error)",
    )
    r.set_defaults(func=_cmd_study)
    s2 = ss.add_parser("status", help="what a study store holds: done, failed, missing")
    s2.add_argument("store", help="a study's zarr store")
    s2.set_defaults(func=_cmd_study)
    pl = ss.add_parser("plot", help="figures 6, 7, 8 (inset) and the mode counts of a study")
    pl.add_argument("store", help="a study's zarr store (or its exported netCDF file)")
    pl.add_argument("--out-dir", required=True, help="directory for the figures and chi_table.md")
    pl.set_defaults(func=_cmd_study)
    return parser


def _expected_errors() -> tuple[type[BaseException], ...]:
    """The errors a command reports as one line: every layer's own, and bad values."""
    from packings import (
        ContactDetectionError,
        LPError,
        MaxwellCountError,
        NetworkError,
        PackingFileError,
        SingularNetworkError,
    )

    return (
        PackingFileError,
        NetworkError,
        MaxwellCountError,
        LPError,
        ContactDetectionError,
        SingularNetworkError,
        ValueError,
        RuntimeError,
        OSError,
    )


# commands that always draw figures (the others only with --figures)
_DRAWING = ("theory", "demo", "study")
# commands that run on dask; the others never import it (see console)
_DASK = ("demo", "study")
DEBUG_ENV = "TRANSMISSIBILITY_DEBUG"


# the exit status of a command stopped by Ctrl-C (128 + SIGINT, as shells report it)
INTERRUPTED = 130


@contextmanager
def _noting_interrupts():
    """Note every SIGINT while a command runs (and raise KeyboardInterrupt, as Python
    does): numba and C extensions can turn the KeyboardInterrupt into another
    error, which must still read as the interrupt. Off the main thread, or with
    SIGINT ignored, nothing changes."""
    noted = []
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not callable(previous):
        yield noted
        return

    def note(signum, frame):
        noted.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, note)
    try:
        yield noted
    finally:
        signal.signal(signal.SIGINT, previous)


def _interrupted(name: str, exc: BaseException) -> int:
    """One line for a command stopped by Ctrl-C (a study says how far it got)."""
    text = str(exc) if isinstance(exc, KeyboardInterrupt) else ""
    print(f"{name}: interrupted{': ' + text if text else ''}", file=sys.stderr)
    return INTERRUPTED


def main(argv: list[str] | None = None) -> int:
    """Run one command; expected errors print one line on stderr and return 2
    (with ``--debug`` or ``TRANSMISSIBILITY_DEBUG=1`` they raise, traceback and all);
    Ctrl-C prints one line and returns 130."""
    with _noting_interrupts() as interrupts:
        try:
            args = build_parser().parse_args(argv)
        except KeyboardInterrupt as exc:
            return _interrupted("transmissibility", exc)
        name = " ".join(["transmissibility", args.command, getattr(args, "study_command", "")])
        debug = args.debug or os.environ.get(DEBUG_ENV, "") not in ("", "0")
        try:
            if args.command in _DRAWING or getattr(args, "figures", None) is not None:
                # figures are files here, never windows: the CLI alone chooses the backend
                import matplotlib

                matplotlib.use("Agg")
            return args.func(args)
        except BaseException as exc:
            if debug:
                raise
            if interrupts or isinstance(exc, KeyboardInterrupt):
                return _interrupted(name.rstrip(), exc)
            if isinstance(exc, _expected_errors()):
                print(f"{name.rstrip()}: error: {exc}", file=sys.stderr)
                return 2
            raise


def console() -> None:
    """The ``transmissibility`` executable.

    xarray (2026.9) imports dask.array the first time it builds a Variable, whenever
    dask is installed: ``as_compatible_data`` tests ``isinstance(data,
    array_type("dask"))`` for any data that is not a numpy masked array, and no
    xarray option turns that off. It is a quarter of the start-up of a command that
    reads a file (``inspect``: 2.9 s of CPU with it, 2.2 s without, at N = 64); a
    command that never builds a Variable (``modes --help``) is not affected. So the
    commands that never run on dask mark it absent in their own process, before
    anything imports it, the way the import system documents (a ``None`` in
    ``sys.modules`` makes ``import dask`` fail), and xarray takes dask for not
    installed. :func:`main` called from Python leaves the interpreter's modules
    alone. The command is the first word that is not an option: the only options
    before it (``--debug``, ``--version``) take no value.
    """
    command = next((w for w in sys.argv[1:] if not w.startswith("-")), None)
    if command is not None and command not in _DASK:
        sys.modules.setdefault("dask", None)
    sys.exit(main())


if __name__ == "__main__":
    console()
