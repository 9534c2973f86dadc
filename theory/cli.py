"""``transmissibility theory``: the theory figure and table (called from the main CLI)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from .compare import TheoryRow, theory_table
from .plot import plot_theory
from .projection import (
    A_PAPER,
    M_PAPER,
    midline_secant_exponent,
    projection_midline_limit,
)
from .reference import MidlineData, ProfileData, load_reference_csv

__all__ = ["format_theory_table", "run_theory_cli"]

FIGURE_NAME = "fig_theory.png"
TABLE_NAME = "theory_table.csv"


def format_theory_table(rows: Sequence[TheoryRow], *, a: float) -> str:
    """The rows as aligned text, with the large-m limit and the mean exponent."""
    lines = [f"projection function at the mid-line, a = {a:g}"]
    lines.append(f"{'m':>6} {'N':>9} {'f(0) W':>12} {'m f(0) W':>12} {'dlnf0/dlnN':>11}")
    for r in rows:
        lines.append(
            f"{r.m:>6d} {r.N:>9d} {r.f0_W:>12.6f} {r.m_f0_W:>12.6f} {r.local_exponent:>11.4f}"
        )
    lines.append(
        f"m f(0) W -> {projection_midline_limit(a=a):.10g} (odd m), "
        f"{projection_midline_limit(a=a, parity='even'):.10g} (even m); "
        f"continuum pi^2/(2a) = {math.pi**2 / (2 * a):.10g}"
    )
    ms = sorted(r.m for r in rows)
    if len(ms) >= 2 and ms[0] < ms[-1]:
        lines.append(
            f"mean exponent over N = {ms[0] ** 2}..{ms[-1] ** 2}: "
            f"{midline_secant_exponent(ms[0], ms[-1], a=a):.4f} (asymptote -0.5)"
        )
    return "\n".join(lines)


def _write_table(path: Path, rows: Sequence[TheoryRow], *, a: float) -> None:
    text = "m,N,f0_times_W,m_f0_times_W,local_exponent,a\n" + "".join(
        f"{r.m},{r.N},{r.f0_W!r},{r.m_f0_W!r},{r.local_exponent!r},{a!r}\n" for r in rows
    )
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def run_theory_cli(
    m_values: Sequence[int] = M_PAPER,
    a: float = A_PAPER,
    plot_dir: str | os.PathLike = ".",
    reference_csv: str | os.PathLike | Sequence[str | os.PathLike] | None = None,
) -> str:
    """Write ``fig_theory.png`` and ``theory_table.csv`` into ``plot_dir``; return the table.

    Parameters
    ----------
    m_values : sequence of int
        Mode counts (``--m 9 17 33 91``).
    a : float
    plot_dir : path-like
        Created if missing.
    reference_csv : path-like or sequence of them, optional
        Reference data files (format in :mod:`theory.reference`) overlaid on the
        figure; a malformed file raises ``ReferenceDataError`` (a ``ValueError``)
        with a one-line ``path:line: message``.

    Returns
    -------
    str
        The printable table, the limits, the files written and the references used.
    """
    if not m_values:
        raise ValueError("need at least one m")
    out = Path(plot_dir)
    out.mkdir(parents=True, exist_ok=True)
    if reference_csv is None:
        paths = []
    elif isinstance(reference_csv, str | os.PathLike):
        paths = [reference_csv]
    else:
        paths = list(reference_csv)
    refs = [load_reference_csv(p) for p in paths]
    profiles = [r for r in refs if isinstance(r, ProfileData)]
    midlines = [r for r in refs if isinstance(r, MidlineData)]
    rows = theory_table(m_values, a=a)
    fig = plot_theory(
        out / FIGURE_NAME, m_values=m_values, a=a, profiles=profiles, midlines=midlines
    )
    table = out / TABLE_NAME
    _write_table(table, rows, a=a)
    text = [format_theory_table(rows, a=a)]
    for r in refs:
        kind = "profile" if isinstance(r, ProfileData) else "f(0) W against N"
        text.append(f"reference: {r.label} ({kind}; source: {r.source})")
    text.append(f"wrote {fig} and {table}")
    return "\n".join(text)
