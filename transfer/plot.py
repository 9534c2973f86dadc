"""Figures of the direct method: the paper's figures 4, 5 and 6."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from packings.geometry import minimum_image
from packings.plot import save_figure

from .analysis import ModeAnalysis

__all__ = ["plot_modes"]


def _amplitude(mode: np.ndarray) -> np.ndarray:
    return np.hypot(mode[0::2], mode[1::2])


def _cut_contact_mode(res: ModeAnalysis) -> tuple[np.ndarray, int]:
    """The free mode that stretches one cut contact by one and no other (figure 4)."""
    cut = res.cut
    Ccut = cut.compatibility(which="all")[cut.cut]
    coeff, *_ = np.linalg.lstsq(Ccut @ res.zero.Z, np.eye(cut.m)[:, 0], rcond=None)
    return res.zero.Z @ coeff, int(cut.cut[0])


def plot_modes(res: ModeAnalysis, out_dir: str | os.PathLike, *, dpi: int = 130) -> list[Path]:
    """Write ``fig4_cut_mode.png``, ``fig5_basis_modes.png`` and ``fig6_decay_rates.png``.

    Figure 5 and 6 need the pessimistic basis; they are skipped without it.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    cut = res.cut
    p = cut.packing
    pos = p.position[cut.particles].copy()
    pos[:, 0] = cut.x[cut.particles]
    xb = pos[:, 0]
    paths = []

    mode, a = _cut_contact_mode(res)
    u = mode.reshape(-1, 2)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
    scale = 0.8 * np.median(np.hypot(*p.box_length)) / (np.abs(u).max() * np.sqrt(len(u)))
    ax.quiver(*pos.T, *(u * scale).T, angles="xy", scale_units="xy", scale=1, width=0.002)
    i, j = p.contact_i[a], p.contact_j[a]
    d = minimum_image(p.position[j] - p.position[i], p.box_length)
    xi = cut.x[i]
    ax.plot([xi, xi + d[0]], [p.position[i, 1], p.position[i, 1] + d[1]], "r-", lw=2)
    ax.set_aspect("equal")
    ax.set_title(f"free mode of cut contact ({i}, {j}); m = {cut.m}", fontsize=9)
    bx.semilogy(xb, _amplitude(mode), ".", ms=3)
    bx.set_xlabel("x")
    bx.set_ylabel("|dr_i|")
    paths.append(save_figure(fig, out / "fig4_cut_mode.png", dpi=dpi))

    if res.basis is not None:
        b, dec = res.basis, res.decay
        fig, axes = plt.subplots(1, 3, figsize=(14, 4))
        fin = np.flatnonzero(dec.finite)
        expo = np.flatnonzero(~dec.finite)
        if len(fin):
            k = fin[np.argmin(np.abs(b.p[fin]))]
            axes[0].semilogy(xb, _amplitude(b.modes[:, k]), ".", ms=3)
            axes[0].set_title(f"finite mode p = {b.p[k]}", fontsize=9)
        if len(expo):
            k = expo[np.argmax(np.abs(b.p[expo]))]
            axes[1].semilogy(xb, _amplitude(b.modes[:, k]), ".", ms=3)
            axes[1].set_title(f"exponential mode p = {b.p[k]}", fontsize=9)
        slow = np.argsort(np.abs(np.where(dec.finite, np.inf, dec.kappa)))[:2]
        for k, c in zip(slow, ("tab:blue", "tab:red"), strict=False):
            v = b.modes[:, k].reshape(-1, 2)
            axes[2].quiver(*pos.T, *v.T, color=c, angles="xy", width=0.002, label=f"p={b.p[k]}")
        axes[2].set_aspect("equal")
        axes[2].legend(fontsize=7)
        axes[2].set_title("the two slowest modes", fontsize=9)
        for axx in axes[:2]:
            axx.set_xlabel("x")
            axx.set_ylabel("|dr_i|")
        paths.append(save_figure(fig, out / "fig5_basis_modes.png", dpi=dpi))

        fig, ax = plt.subplots(figsize=(6, 4.5))
        W = cut.width
        ok = ~dec.finite
        ax.errorbar(
            b.p[ok],
            dec.kappa[ok] * W,
            yerr=dec.kappa_stderr[ok] * W,
            fmt="s",
            ms=4,
            label="pessimistic basis",
        )
        pp = np.linspace(b.p.min(), b.p.max(), 2)
        ax.plot(pp, np.pi * pp / 2, "k--", label="elastic, pi p / (2W)")
        if res.chi is not None:
            c = res.chi
            ax.plot(
                pp,
                (c.slope * pp + c.intercept) * W,
                "r-",
                label=f"fit |p| <= {res.p_max}: chi W = {c.slope * W:.2f}",
            )
        ax.set_xlabel("p")
        ax.set_ylabel("kappa W")
        ax.legend(fontsize=8)
        ax.set_title(f"W = {W:.1f}, D = {cut.depth:.1f}, m = {cut.m}", fontsize=9)
        paths.append(save_figure(fig, out / "fig6_decay_rates.png", dpi=dpi))
    return paths


def _rank_labels(kappa: np.ndarray) -> np.ndarray:
    """Labels p for a sorted-ascending rate list: p = 0 at the smallest |kappa|."""
    order = np.argsort(kappa)
    p = np.empty(len(kappa), dtype=int)
    zero = int(np.argmin(np.abs(kappa[order]))) if len(kappa) else 0
    p[order] = np.arange(len(kappa)) - zero
    return p


def plot_spectrum(
    cut,
    results: dict,
    out_dir: str | os.PathLike,
    *,
    modes: ModeAnalysis | None = None,
    dpi: int = 130,
) -> list[Path]:
    """The decay spectrum by each method beside the pessimistic-basis kappa_p and
    the elastic pi p / (2W): ``fig_spectrum.png`` and ``spectrum_table.csv``.

    All are shown as decay rates kappa = -exponent (> 0 for left-concentrated
    modes), against labels p (construction labels for the basis, rank labels
    centred on the slowest rate for the spectra). ``modes`` is the direct
    analysis of the same cut (with its pessimistic basis), computed if not given.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .analysis import analyze_modes

    out = Path(out_dir)
    W = cut.width
    basis = (
        modes if modes is not None else analyze_modes(cut.packing, cut_x=cut.cut_x, spectrum=False)
    )
    ok = ~basis.decay.finite
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    ax.plot(
        basis.basis.p[ok], basis.decay.kappa[ok] * W, "s", mfc="none", label="pessimistic basis"
    )
    table = {
        "basis": dict(
            zip(basis.basis.p[ok].tolist(), (basis.decay.kappa[ok] * W).tolist(), strict=True)
        )
    }
    for name, spec in results.items():
        kappa = -spec.exponent[spec.trusted]
        err = spec.exponent_error[spec.trusted]
        p = _rank_labels(kappa)
        ax.errorbar(
            p,
            kappa * W,
            yerr=np.nan_to_num(err) * W,
            fmt="o" if name == "strips" else "x",
            ms=4,
            label=f"{name}",
        )
        table[name] = dict(zip(p.tolist(), (kappa * W).tolist(), strict=True))
    allp = sorted(set().union(*[set(t) for t in table.values()]))
    pp = np.array([min(allp), max(allp)]) if allp else np.array([-1, 1])
    ax.plot(pp, np.pi * pp / 2, "k--", label="elastic, pi p / (2W)")
    ax.set_xlabel("p")
    ax.set_ylabel("kappa W (decay rate x width)")
    ax.set_title(f"W = {W:.1f}, D = {cut.depth:.1f}, m = {cut.m}", fontsize=9)
    ax.legend(fontsize=8)
    paths = [save_figure(fig, out / "fig_spectrum.png", dpi=dpi)]
    names = list(table)
    lines = ["p," + ",".join(f"kappa_W_{n}" for n in names) + ",kappa_W_elastic"]
    for p in allp:
        vals = [f"{table[n][p]:.6g}" if p in table[n] else "" for n in names]
        lines.append(f"{p}," + ",".join(vals) + f",{np.pi * p / 2:.6g}")
    csv = out / "spectrum_table.csv"
    tmp = csv.with_name(f".{csv.name}.{os.getpid()}.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, csv)
    paths.append(csv)
    return paths
