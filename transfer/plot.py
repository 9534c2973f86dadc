"""Figures of the direct method (the paper's figures 4, 5 and 6) and of the spectra,
drawn on matplotlib axes."""

from __future__ import annotations

import numpy as np

from .analysis import ModeAnalysis
from .fits import rank_labels

__all__ = [
    "plot_basis_modes",
    "plot_cut_mode",
    "plot_decay_rates",
    "plot_spectrum",
    "spectrum_table",
]


def _amplitude(mode: np.ndarray) -> np.ndarray:
    return np.hypot(mode[0::2], mode[1::2])


def _cut_contact_mode(res: ModeAnalysis) -> tuple[np.ndarray, int]:
    """The free mode that stretches one cut contact by one and no other (figure 4)."""
    cut = res.cut
    Ccut = cut.compatibility(which="all")[cut.cut]
    coeff, *_ = np.linalg.lstsq(Ccut @ res.zero.Z, np.eye(cut.n_cut)[:, 0], rcond=None)
    return res.zero.Z @ coeff, int(cut.cut[0])


def _subplots(axes, n: int, figsize):
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(1, n, figsize=figsize)
    return np.atleast_1d(axes)


def _positions(res: ModeAnalysis) -> np.ndarray:
    """Backbone positions with x unwrapped into the cut system's frame, shape (M, 2)."""
    cut = res.cut
    pos = cut.network.position[cut.particles].copy()
    pos[:, 0] = cut.x[cut.particles]
    return pos


def plot_cut_mode(res: ModeAnalysis, *, axes=None):
    """The paper's figure 4: the free mode of one cut contact, as arrows and as |dr_i| against x.

    Parameters
    ----------
    res : ModeAnalysis
    axes : sequence of 2 matplotlib.axes.Axes, optional

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (2,)
    """
    ax, bx = _subplots(axes, 2, (11, 4.5))
    cut = res.cut
    net = cut.network
    pos = _positions(res)
    mode, a = _cut_contact_mode(res)
    u = mode.reshape(-1, 2)
    scale = 0.8 * np.median(np.hypot(*net.box_length)) / (np.abs(u).max() * np.sqrt(len(u)))
    ax.quiver(*pos.T, *(u * scale).T, angles="xy", scale_units="xy", scale=1, width=0.002)
    i, j = net.bond_i[a], net.bond_j[a]
    d = net.bond_vectors([a])[0]
    xi = cut.x[i]
    ax.plot([xi, xi + d[0]], [net.position[i, 1], net.position[i, 1] + d[1]], "r-", lw=2)
    ax.set_aspect("equal")
    ax.set_title(f"free mode of cut contact ({i}, {j}); n_cut = {cut.n_cut}", fontsize=9)
    bx.semilogy(pos[:, 0], _amplitude(mode), ".", ms=3)
    bx.set_xlabel("x")
    bx.set_ylabel("|dr_i|")
    return np.array([ax, bx])


def _require_basis(res: ModeAnalysis, what: str) -> None:
    if res.basis is None:
        raise ValueError(f"{what} needs the pessimistic basis: run analyze_modes(basis=True)")


def plot_basis_modes(res: ModeAnalysis, *, axes=None):
    """The paper's figure 5: a finite mode, an exponential mode, the two slowest modes.

    Parameters
    ----------
    res : ModeAnalysis
        With the pessimistic basis.
    axes : sequence of 3 matplotlib.axes.Axes, optional

    Returns
    -------
    ndarray of matplotlib.axes.Axes, shape (3,)
    """
    _require_basis(res, "plot_basis_modes")
    axes = _subplots(axes, 3, (14, 4))
    b, dec = res.basis, res.decay
    pos = _positions(res)
    xb = pos[:, 0]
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
    return axes


def plot_decay_rates(res: ModeAnalysis, *, ax=None):
    """The paper's figure 6 for one packing: kappa_p W against p, the chi fit, the elastic line.

    Parameters
    ----------
    res : ModeAnalysis
        With the pessimistic basis.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    _require_basis(res, "plot_decay_rates")
    (ax,) = _subplots(ax, 1, (6, 4.5))
    b, dec, cut = res.basis, res.decay, res.cut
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
    ax.set_title(f"W = {W:.1f}, D = {cut.depth:.1f}, n_cut = {cut.n_cut}", fontsize=9)
    return ax


def _spectrum_points(cut, results: dict, modes: ModeAnalysis) -> dict:
    """{name: (p, kappa W, error W)} for the basis and each spectrum (trusted values)."""
    W = cut.width
    ok = ~modes.decay.finite
    points = {"basis": (modes.basis.p[ok], modes.decay.kappa[ok] * W, None)}
    for name, spec in results.items():
        err = np.nan_to_num(spec.kappa_stderr)
        points[name] = (rank_labels(spec.kappa), spec.kappa * W, err * W)
    return points


def spectrum_table(cut, results: dict, *, modes: ModeAnalysis) -> str:
    """CSV of kappa W against p for the basis, each spectrum and the elastic medium.

    Columns ``p, kappa_W_basis, kappa_W_<method>..., kappa_W_elastic``; empty
    where a method has no value at that p.
    """
    points = _spectrum_points(cut, results, modes)
    table = {n: dict(zip(p.tolist(), k.tolist(), strict=True)) for n, (p, k, _) in points.items()}
    allp = sorted(set().union(*[set(t) for t in table.values()]))
    lines = ["p," + ",".join(f"kappa_W_{n}" for n in table) + ",kappa_W_elastic"]
    for p in allp:
        vals = [f"{t[p]:.6g}" if p in t else "" for t in table.values()]
        lines.append(f"{p}," + ",".join(vals) + f",{np.pi * p / 2:.6g}")
    return "\n".join(lines) + "\n"


def plot_spectrum(cut, results: dict, *, modes: ModeAnalysis | None = None, ax=None):
    """The decay spectrum by each method beside the pessimistic-basis kappa_p and
    the elastic pi p / (2W).

    All are decay rates kappa (> 0 for left-concentrated modes), against labels
    p (construction labels for the basis, rank labels centred on the slowest
    rate for the spectra).

    Parameters
    ----------
    cut : CutSystem
    results : dict of str to DecaySpectrum
        Spectra by method name (``"strips"``, ``"direct"``).
    modes : ModeAnalysis, optional
        The direct analysis of the same cut with its pessimistic basis
        (computed if not given).
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    from .analysis import analyze_modes

    if modes is None:
        modes = analyze_modes(cut.source, cut_x=cut.cut_x, spectrum=False)
    _require_basis(modes, "plot_spectrum")
    (ax,) = _subplots(ax, 1, (6.5, 4.8))
    W = cut.width
    allp = []
    for name, (p, kW, errW) in _spectrum_points(cut, results, modes).items():
        if errW is None:
            ax.plot(p, kW, "s", mfc="none", label="pessimistic basis")
        else:
            ax.errorbar(p, kW, yerr=errW, fmt="o" if name == "strips" else "x", ms=4, label=name)
        allp.extend(p.tolist())
    pp = np.array([min(allp), max(allp)]) if allp else np.array([-1, 1])
    ax.plot(pp, np.pi * pp / 2, "k--", label="elastic, pi p / (2W)")
    ax.set_xlabel("p")
    ax.set_ylabel("kappa W (decay rate x width)")
    ax.set_title(f"W = {W:.1f}, D = {cut.depth:.1f}, n_cut = {cut.n_cut}", fontsize=9)
    ax.legend(fontsize=8)
    return ax
