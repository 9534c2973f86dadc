"""Checks of a jammed packing against the jamming literature.

O'Hern, Silbert, Liu & Nagel (PRE 68, 011306, 2003) and Wyart, Nagel & Witten
(EPL 72, 486, 2005) describe a packing at its jamming point by three
measurements, computed here from a :class:`~packings.packing.Packing`:

``mode_frequencies``, ``frequency_density``
    The normal-mode frequencies of the contact network with unit springs, which
    are the singular values of the compatibility matrix C; their density is
    flat down to low frequency.
``single_bond_ipr``, ``inverse_participation_ratio``
    Inverse participation ratios of the single-bond modes (columns of C^-1 for
    the square matrix of the paper convention); they are extended, IPR ~ 1/M.
``compression_scaling``
    Compressed above jamming, the excess coordination grows as
    ``z - z_c ~ (phi - phi_c)^(1/2)``.

``plot_frequency_density``, ``plot_single_bond_ipr`` and
``plot_compression_scaling`` draw them on matplotlib axes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp

from ._support.progress import progress_bar
from .compatibility import compatibility_matrix
from .contacts import backbone, maxwell_count
from .geometry import near_pairs
from .harmonic import minimize_harmonic
from .packing import Packing
from .regression import fit_line
from .rigidity import DENSE_LIMIT, SingularNetworkError, _splu, self_stress, weakest_contact

__all__ = [
    "DEFAULT_STRAINS",
    "MAX_DENSE_DOF",
    "CompressionScaling",
    "SingleBondIPR",
    "compression_scaling",
    "frequency_density",
    "inverse_participation_ratio",
    "mode_frequencies",
    "plot_compression_scaling",
    "plot_frequency_density",
    "plot_single_bond_ipr",
    "single_bond_ipr",
]

# Largest dM of mode_frequencies: a dense dM x dM float matrix of 2 GB.
MAX_DENSE_DOF = 16_000
# Compression strains of `compression_scaling`: three decades above jamming,
# from where a few contacts have formed (N ~ 128) to phi ~ 1.04.
DEFAULT_STRAINS = tuple(float(s) for s in np.logspace(-4, -1, 8))
# Force components cannot be balanced below roundoff: a force is a sum of ~4
# overlaps, each the difference of two coordinates of order the box length L,
# so exact only to ~eps * L. FIRE stalls at ~5e-15 at N = 128 (L ~ 17) and at
# 7.5e-14 at N = 4096 (L ~ 94); the force tolerance is floored at 16 eps L.
_FORCE_FLOOR_PER_LENGTH = 16 * np.finfo(float).eps
# Open pairs are searched up to this gap for `CompressionScaling.smallest_open_gap`.
_GAP_REACH = 1e-3
# Amplitude (relative to the strain) of the random start displacements when an
# rng is given; the contact overlaps are of order the strain, so this moves the
# start without unjamming it.
_JITTER = 0.1


def _backbone_matrix(
    packing: Packing,
    contact_i: np.ndarray | None = None,
    contact_j: np.ndarray | None = None,
    *,
    com_rows: bool = False,
) -> sp.csr_matrix:
    """C of the backbone particles (columns ``d m + component`` over backbone order)."""
    ci = packing.contact_i if contact_i is None else contact_i
    cj = packing.contact_j if contact_j is None else contact_j
    return compatibility_matrix(
        packing.position,
        packing.box_length,
        ci,
        cj,
        particles=packing.backbone,
        com_rows=com_rows,
    )


def _floppy_message(packing: Packing, what: str) -> str:
    nc, m, d = packing.n_contacts, packing.n_backbone, packing.dim
    return (
        f"{what}: Nc = {nc} contacts on M = {m} backbone particles is "
        f"{maxwell_count(nc, m, dim=d)}; needs Nc = {d}(M - 1) + 1 (jammed) or {d}(M - 1) "
        "(paper)" + (" and the network has floppy modes" if nc < d * (m - 1) else "")
    )


# ---------------------------------------------------------------- frequencies


def mode_frequencies(packing: Packing) -> np.ndarray:
    """Normal-mode frequencies of the backbone network with unit springs.

    The dynamical matrix of harmonic springs of unit stiffness is ``C^T C``, so
    its frequencies are the singular values of C. Up to ``DENSE_LIMIT`` degrees
    of freedom they come from a dense SVD of C (accurate to ``eps ||C||``; the
    ``dM - min(Nc, dM)`` values the SVD does not give are exact zeros, padded
    in). Above it, from the eigenvalues of the dense ``C^T C``, about three
    times cheaper: frequencies accurate to ``sqrt(eps) ||C||``, far below the
    smallest non-zero one of a rigid packing (about ``||C|| / dM``), which is
    ample for their density. Both are O((dM)^3) in time and hold a dense
    dM x dM matrix (0.5 GB at N = 4096 in 2D), and are refused beyond
    ``MAX_DENSE_DOF`` (2 GB). A rigid periodic network in d dimensions has exactly d
    zero modes, the uniform translations; they are dropped after checking that
    exactly d values lie below the roundoff floor (``eps max(Nc, dM) s_max``
    for the SVD, ``sqrt`` of ``eps dM s_max^2`` for the eigenvalues).

    Parameters
    ----------
    packing : Packing
        Any contact count with a rigid backbone (jammed, paper, hyperstatic).

    Returns
    -------
    omega : ndarray, shape (dM - d,)
        Frequencies in ascending order, all above the roundoff floor.

    Raises
    ------
    ValueError
        If dM exceeds ``MAX_DENSE_DOF``, or there is no network.
    SingularNetworkError
        If the network has floppy modes beyond the d translations.
    """
    m, nc, d = packing.n_backbone, packing.n_contacts, packing.dim
    dof = d * m
    if dof > MAX_DENSE_DOF:
        raise ValueError(
            f"mode_frequencies: dM = {dof} degrees of freedom need a dense "
            f"{dof} x {dof} matrix ({8 * dof**2 / 1e9:.1f} GB); the limit is "
            f"{MAX_DENSE_DOF} (N of about {MAX_DENSE_DOF // d})"
        )
    if m < 2 or nc == 0:
        raise ValueError(f"mode_frequencies: no network (M = {m}, Nc = {nc})")
    C = _backbone_matrix(packing)
    eps = np.finfo(float).eps
    full = np.zeros(dof)
    if dof <= DENSE_LIMIT:
        s = la.svdvals(C.toarray())
        full[: len(s)] = s
        full.sort()
        floor = eps * max(nc, dof) * full[-1]
    else:
        lam = la.eigvalsh((C.T @ C).toarray(), overwrite_a=True, check_finite=False)
        full = np.sqrt(np.clip(lam, 0.0, None))
        floor = np.sqrt(eps * dof) * full[-1]
    n_zero = int(np.count_nonzero(full <= floor))
    if n_zero != d:
        raise SingularNetworkError(
            f"mode_frequencies: {n_zero} frequencies are below the roundoff floor "
            f"{floor:.2g}, {n_zero - d} more than the {d} uniform translations: the network "
            f"(Nc = {nc}, M = {m}, {maxwell_count(nc, m, dim=d)}) has floppy modes"
        )
    return full[d:]


def frequency_density(
    omega: np.ndarray, bins: int | np.ndarray = 30
) -> tuple[np.ndarray, np.ndarray]:
    """Histogram density of frequencies, normalised to integrate to 1.

    Parameters
    ----------
    omega : ndarray, shape (K,)
    bins : int or ndarray, shape (B + 1,)
        Number of equal bins on ``[0, max(omega)]`` (starting at zero so that a
        flat density reaching down to low frequency shows), or the bin edges.

    Returns
    -------
    centres : ndarray, shape (B,)
    density : ndarray, shape (B,)
        ``sum(density * widths) == 1`` over the bins.
    """
    omega = np.asarray(omega, dtype=float)
    if omega.ndim != 1 or len(omega) == 0:
        raise ValueError(f"omega must be a non-empty 1-D array, got shape {omega.shape}")
    if np.isscalar(bins) or np.ndim(bins) == 0:
        edges = np.linspace(0.0, float(omega.max()), int(bins) + 1)
    else:
        edges = np.asarray(bins, dtype=float)
    density, edges = np.histogram(omega, bins=edges, density=True)
    return 0.5 * (edges[1:] + edges[:-1]), density


# ------------------------------------------------------- single-bond modes


@dataclass(frozen=True)
class SingleBondIPR:
    """Inverse participation ratios of the single-bond modes.

    Attributes
    ----------
    ipr : ndarray, shape (d(M - 1),)
        IPR of the mode stretching bond ``contact[b]`` by one and no other.
    contact : ndarray of int64, shape (d(M - 1),)
        Indices of the bonds into the packing's contact list.
    n_backbone : int
        M; extended modes have ``ipr * M`` of order one.
    convention : str
        ``"jammed"`` or ``"paper"``: the packing's Maxwell count.
    dropped_contact : int
        Index of the contact dropped from a jammed packing, else -1.
    soft_mode_overlap : float
        Median over bonds of ``|cos|`` between the single-bond mode and the
        softest mode of the square matrix (its smallest right singular vector).
        Near 1 the columns are all one mode, and the IPRs measure that mode,
        not the single-bond responses (see :func:`single_bond_ipr`).
    """

    ipr: np.ndarray
    contact: np.ndarray
    n_backbone: int
    convention: str
    dropped_contact: int
    soft_mode_overlap: float

    @property
    def scaled(self) -> np.ndarray:
        """``ipr * M``, shape (d(M - 1),): 1 for a uniform-amplitude field, M for one particle."""
        return self.ipr * self.n_backbone


def inverse_participation_ratio(u: np.ndarray) -> np.ndarray:
    """IPR ``sum_i |u_i|^4 / (sum_i |u_i|^2)^2`` of displacement fields.

    Parameters
    ----------
    u : ndarray, shape (..., M, d)
        Displacement of each of M particles (d = 2 or 3).

    Returns
    -------
    ndarray, shape (...)
        In ``[1/M, 1]``: 1/M for equal amplitudes, 1 for a single particle.
    """
    u = np.asarray(u, dtype=float)
    if u.ndim < 2 or u.shape[-1] not in (2, 3):
        raise ValueError(f"displacements must have shape (..., M, 2 or 3), got {u.shape}")
    a = np.einsum("...k,...k->...", u, u)  # |u_i|^2, shape (..., M)
    total = a.sum(axis=-1)
    if np.any(total == 0):
        raise ValueError("the IPR of a zero displacement field is undefined")
    return np.einsum("...i,...i->...", a, a) / total**2


def single_bond_ipr(
    packing: Packing,
    *,
    drop: str = "strongest",
    chunk: int = 256,
    progress: bool | None = None,
) -> SingleBondIPR:
    """IPRs of the single-bond modes, the columns of ``C^-1`` (paper convention).

    With ``Nc = d(M - 1)`` contacts, C plus the d centre-of-mass rows is square
    and invertible; column b of its inverse (b a contact row) stretches bond b by
    one, leaves every other bond unchanged and does not move the centre of mass.
    A jammed packing (``Nc = d(M - 1) + 1``) first loses one contact, chosen by
    ``drop``. One sparse LU serves all columns, solved in slabs of ``chunk``
    identity columns to bound memory at ``dM * chunk`` floats.

    Which contact is dropped matters. With sigma the unit self-stress of the
    jammed network, ``C'^T sigma' = -sigma_k c_k`` after dropping contact k, so
    the square matrix has a singular value at most ``sqrt(2) |sigma_k|``.
    Dropping the weakest contact (as the paper convention does) leaves a mode
    a hundred times softer than the next, and every column of the inverse is
    that one mode (``soft_mode_overlap`` near 1), whatever bond is stretched.
    Dropping the strongest contact keeps the matrix as well conditioned as the
    network allows, and the columns are the extended single-bond responses of
    the literature (O'Hern et al. 2003; Wyart 2005).

    Parameters
    ----------
    packing : Packing
        Jammed or paper convention.
    drop : {"strongest", "weakest"}
        For a jammed packing, the contact to drop: the largest or the smallest
        self-stress force. Ignored for a paper-convention packing.
    chunk : int
        Columns per block solve.
    progress : bool, optional
        Show a progress bar over the block solves (default: when stderr is a
        terminal; seconds at N = 1024, ten at N = 4096).

    Returns
    -------
    SingleBondIPR

    Raises
    ------
    ValueError
        For any other contact count (a hypostatic network has floppy modes), or
        an unknown ``drop``.
    SingularNetworkError
        If the square matrix is singular.
    """
    d = packing.dim
    count = maxwell_count(packing.n_contacts, packing.n_backbone, dim=d)
    if count not in ("jammed", "paper"):
        raise ValueError(_floppy_message(packing, "single_bond_ipr"))
    if chunk < 1:
        raise ValueError(f"chunk must be a positive integer, got {chunk}")
    if drop not in ("strongest", "weakest"):
        raise ValueError(f"drop must be 'strongest' or 'weakest', got {drop!r}")
    contact = np.arange(packing.n_contacts)
    dropped = -1
    if count == "jammed":
        C = _backbone_matrix(packing)
        if drop == "weakest":
            dropped = weakest_contact(
                C, packing.contact_i, packing.contact_j, packing.n_particles, dim=d
            )
        else:
            dropped = int(np.argmax(self_stress(C, dim=d)))
        contact = np.delete(contact, dropped)
    m = packing.n_backbone
    # compatibility_matrix(com_rows=True) appends the d COM rows after the
    # contact rows, so rows 0 .. Nc'-1 are the bonds in `contact` order
    A = _backbone_matrix(
        packing, packing.contact_i[contact], packing.contact_j[contact], com_rows=True
    )
    lu = _splu(A, "C plus the centre-of-mass rows")
    soft = _softest_mode(lu, d * m)
    nb = len(contact)
    ipr = np.empty(nb)
    overlap = np.empty(nb)
    bar = progress_bar(progress=progress, total=nb, desc="single-bond modes", unit="bond")
    for start in range(0, nb, chunk):
        k = min(chunk, nb - start)
        rhs = np.zeros((d * m, k))
        rhs[start + np.arange(k), np.arange(k)] = 1.0
        cols = lu.solve(rhs)  # shape (dM, k)
        if not np.all(np.isfinite(cols)):
            raise SingularNetworkError(
                "single_bond_ipr: C plus the centre-of-mass rows is numerically singular"
            )
        ipr[start : start + k] = inverse_participation_ratio(cols.T.reshape(k, m, d))
        overlap[start : start + k] = np.abs(soft @ cols) / np.linalg.norm(cols, axis=0)
        bar.update(k)
    bar.close()
    return SingleBondIPR(
        ipr=ipr,
        contact=contact,
        n_backbone=m,
        convention=count,
        dropped_contact=dropped,
        soft_mode_overlap=float(np.median(overlap)),
    )


def _softest_mode(lu, n: int, *, iterations: int = 30) -> np.ndarray:
    """Smallest right singular vector of the factored square A, shape (n,).

    Inverse iteration on ``A^T A`` with the LU already at hand; the start vector
    is fixed so that the result is deterministic.
    """
    x = np.cos(np.arange(n) * 0.7548776662466927)  # deterministic, not aligned with any mode
    x /= np.linalg.norm(x)
    for _ in range(iterations):
        x = lu.solve(lu.solve(x, trans="T"))
        x /= np.linalg.norm(x)
    return x


# ---------------------------------------------------------------- compression


@dataclass(frozen=True)
class CompressionScaling:
    """Excess coordination of a packing compressed above its jamming point.

    Attributes
    ----------
    strain : ndarray, shape (K,)
        Positions and box scaled by ``1 - strain``.
    delta_phi : ndarray, shape (K,)
        ``phi - phi_c``.
    delta_z : ndarray, shape (K,)
        ``z - z_c(M)`` with ``z = 2 Nc / M`` and ``z_c(M) = 2 (d(M - 1) + 1) / M`` (at
        jamming a periodic backbone has ``Nc = d(M - 1) + 1``: z_c is 4 in 2D and 6 in
        3D for large M), on the backbone of the relaxed configuration.
    n_backbone, n_contacts : ndarray of int, shape (K,)
        M and Nc of that backbone.
    energy_per_particle : ndarray, shape (K,)
    smallest_overlap : ndarray, shape (K,)
        Smallest overlap among contacts: with ``smallest_open_gap`` (inf if no
        open pair within 1e-3), how clearly the contacts are defined.
    smallest_open_gap : ndarray, shape (K,)
    n_steps : ndarray of int, shape (K,)
        FIRE steps of each minimisation.
    fitted : ndarray of bool, shape (K,)
        Points in the fit (those with ``delta_z > 0``).
    phi_c : float
        Packing fraction of the input packing.
    exponent, exponent_stderr : float
        Least-squares slope of ``log delta_z`` against ``log delta_phi``, with its
        standard error; O'Hern et al. find 1/2.
    prefactor : float
        ``delta_z ~ prefactor * delta_phi ** exponent``.
    """

    strain: np.ndarray
    delta_phi: np.ndarray
    delta_z: np.ndarray
    n_backbone: np.ndarray
    n_contacts: np.ndarray
    energy_per_particle: np.ndarray
    smallest_overlap: np.ndarray
    smallest_open_gap: np.ndarray
    n_steps: np.ndarray
    fitted: np.ndarray
    phi_c: float
    exponent: float
    exponent_stderr: float
    prefactor: float


def compression_scaling(
    packing: Packing,
    *,
    strains: Sequence[float] = DEFAULT_STRAINS,
    rel_force_tol: float = 1e-12,
    max_steps: int = 100_000,
    rng: np.random.Generator | int | None = None,
    progress: bool | None = None,
) -> CompressionScaling:
    """Compress a jammed packing, relax it, and fit ``z - z_c ~ (phi - phi_c)^beta``.

    For each strain, independently, positions and box are scaled by
    ``1 - strain`` and the harmonic energy is minimised (FIRE) until the largest
    force component is below ``rel_force_tol * strain`` (overlaps, hence forces,
    scale with the strain), floored at the roundoff level ``16 eps L`` of a box
    of length L (3.6e-15 per unit length). Contacts are
    the overlapping pairs (gap < 0); rattlers are removed iteratively.

    Parameters
    ----------
    packing : Packing
        At its jamming point (jammed or paper convention; the paper's opened gap
        of 1e-9 is far below the smallest strain).
    strains : sequence of float, shape (K,)
        In ``(0, 1)``, at least 3.
    rel_force_tol : float
    max_steps : int
        FIRE step limit per strain; not converging raises.
    rng : numpy Generator, int or None
        None starts each minimisation from the affine compression
        (deterministic); otherwise each start gets Gaussian displacements of
        ``0.1 * strain`` per component, to sample nearby minima.
    progress : bool, optional
        Show a progress bar over the strains (default: when stderr is a
        terminal; a few seconds per strain at N ~ 1000).

    Returns
    -------
    CompressionScaling

    Raises
    ------
    ValueError
        If the packing is not at a jamming point, or fewer than 3 strains give
        ``z > z_c``.
    RuntimeError
        If a minimisation does not converge.
    """
    d = packing.dim
    count = maxwell_count(packing.n_contacts, packing.n_backbone, dim=d)
    if count not in ("jammed", "paper"):
        raise ValueError(_floppy_message(packing, "compression_scaling"))
    strain = np.asarray(strains, dtype=float)
    if strain.ndim != 1 or len(strain) < 3 or np.any(strain <= 0) or np.any(strain >= 1):
        raise ValueError(f"strains must be at least 3 values in (0, 1), got {strains!r}")
    gen = None if rng is None else np.random.default_rng(rng)
    n = packing.n_particles
    phi_c = packing.packing_fraction
    k_pts = len(strain)
    nbb = np.zeros(k_pts, dtype=np.int64)
    ncon = np.zeros(k_pts, dtype=np.int64)
    steps = np.zeros(k_pts, dtype=np.int64)
    energy, overlap, open_gap = np.zeros(k_pts), np.zeros(k_pts), np.zeros(k_pts)
    bar = progress_bar(progress=progress, total=k_pts, desc="compressing", unit="strain")
    for k, s in enumerate(strain):
        box = packing.box_length * (1.0 - s)
        start = packing.position * (1.0 - s)
        if gen is not None:
            start = start + _JITTER * s * gen.standard_normal(start.shape)
        res = minimize_harmonic(
            start,
            packing.radius,
            box,
            method="fire",
            step_tol=0.0,  # stop on forces only: steps shrink long before forces balance
            force_tol=max(rel_force_tol * s, _FORCE_FLOOR_PER_LENGTH * box.max()),
            max_steps=max_steps,
        )
        if not res.converged:
            raise RuntimeError(
                f"compression_scaling: FIRE did not converge at strain {s:.3g} in "
                f"{max_steps} steps (largest force {res.max_force:.3g})"
            )
        geo = near_pairs(res.position, packing.radius, box, _GAP_REACH)
        touching = geo.gap < 0
        rattler, kept = backbone(n, geo.i[touching], geo.j[touching], min_contacts=d + 1)
        nbb[k] = np.count_nonzero(~rattler)
        ncon[k] = np.count_nonzero(kept)
        steps[k] = res.n_steps
        energy[k] = res.energy_per_particle
        overlap[k] = -geo.gap[touching].max() if touching.any() else np.nan
        open_gaps = geo.gap[~touching]
        open_gap[k] = open_gaps.min() if len(open_gaps) else np.inf
        bar.update()
    bar.close()
    delta_phi = phi_c / (1.0 - strain) ** d - phi_c  # radii fixed, volume scales (1 - s)^d
    m = np.maximum(nbb, 1)
    delta_z = 2.0 * ncon / m - 2.0 * (d * (nbb - 1) + 1) / m
    fitted = delta_z > 0
    if np.count_nonzero(fitted) < 3:
        raise ValueError(
            f"compression_scaling: only {np.count_nonzero(fitted)} of {k_pts} strains give "
            "z > z_c; use larger strains"
        )
    fit = fit_line(np.log(delta_phi[fitted]), np.log(delta_z[fitted]))
    return CompressionScaling(
        strain=strain,
        delta_phi=delta_phi,
        delta_z=delta_z,
        n_backbone=nbb,
        n_contacts=ncon,
        energy_per_particle=energy,
        smallest_overlap=overlap,
        smallest_open_gap=open_gap,
        n_steps=steps,
        fitted=fitted,
        phi_c=float(phi_c),
        exponent=float(fit.slope),
        exponent_stderr=float(fit.slope_stderr),
        prefactor=float(np.exp(fit.intercept)),
    )


# ---------------------------------------------------------------- figures


# the house style lives with the figures (matplotlib itself is imported only to draw)
@dataclass(frozen=True)
class Diagnosis:
    """The three checks of :func:`diagnose_packing`.

    Attributes
    ----------
    frequencies : ndarray, shape (n_modes,)
        :func:`mode_frequencies`.
    ipr : SingleBondIPR
        :func:`single_bond_ipr`.
    compression : CompressionScaling
        :func:`compression_scaling`.
    """

    frequencies: np.ndarray
    ipr: SingleBondIPR
    compression: CompressionScaling

    @property
    def low_fraction(self) -> float:
        """The fraction of frequencies below a tenth of the largest (flat density: ~0.1)."""
        return float(np.mean(self.frequencies < 0.1 * self.frequencies.max()))

    def summary(self) -> str:
        """One line: the frequencies, the median IPR times M and the compression exponent."""
        c = self.compression
        return (
            f"{len(self.frequencies)} frequencies ({100 * self.low_fraction:.1f}% below "
            f"max/10), median IPR*M = {np.median(self.ipr.scaled):.2f} (overlap with the "
            f"softest mode {self.ipr.soft_mode_overlap:.2f}), z - z_c ~ (phi - phi_c)^"
            f"{c.exponent:.3f}+-{c.exponent_stderr:.3f} (O'Hern et al.: 0.5)"
        )


def diagnose_packing(packing: Packing, *, progress: bool | None = None) -> Diagnosis:
    """Every check of the uncut packing against the jamming literature, with progress.

    Seconds each at N = 1024, up to half a minute at N = 4096, so a bar on stderr
    (``progress``; None: when stderr is a terminal) says which check runs.

    Parameters
    ----------
    packing : Packing
        A jammed packing.
    progress : bool, optional
        Show progress bars.

    Returns
    -------
    Diagnosis
    """
    checks = progress_bar(progress=progress, total=3, desc="diagnose", unit="check")
    checks.set_postfix_str("frequencies (dense SVD)")
    omega = mode_frequencies(packing)
    checks.update()
    checks.set_postfix_str("single-bond IPRs")
    ipr = single_bond_ipr(packing, progress=progress)
    checks.update()
    checks.set_postfix_str("compression")
    comp = compression_scaling(packing, progress=progress)
    checks.update()
    checks.close()
    return Diagnosis(frequencies=omega, ipr=ipr, compression=comp)


from ._support.style import COLORS, place_legend, styled, subplots  # noqa: E402

# frequencies of unit springs between unit masses are in units of sqrt(k / m)
_OMEGA_UNIT = r"$\sqrt{k/m}$"


def _axes(ax):
    (ax,) = subplots(ax)
    return ax


@styled
def plot_frequency_density(frequencies: np.ndarray, *, bins: int = 30, ax=None):
    """The density of normal-mode frequencies D(omega) as a step histogram.

    Parameters
    ----------
    frequencies : ndarray, shape (d(M - 1),)
        From :func:`mode_frequencies`.
    bins : int
        Equal bins on ``[0, max(omega)]``.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    _, density = frequency_density(frequencies, bins)
    # frequency_density's int bins are equal on [0, max(omega)]: rebuild the edges
    edges = np.linspace(0.0, float(np.max(frequencies)), bins + 1)
    ax.stairs(density, edges, color=COLORS[0], lw=1.8)
    ax.set_xlim(0, None)
    ax.set_ylim(0, None)
    ax.set_xlabel(rf"frequency $\omega$ ({_OMEGA_UNIT})")
    ax.set_ylabel(rf"density $D(\omega)$ (per {_OMEGA_UNIT})")
    ax.set_title(f"normal modes of the backbone ({len(frequencies)} modes)", loc="left")
    return ax


@styled
def plot_single_bond_ipr(ipr: SingleBondIPR, *, bins: int = 30, ax=None):
    """Histogram of ``IPR * M`` of the single-bond modes, median marked.

    Parameters
    ----------
    ipr : SingleBondIPR
        From :func:`single_bond_ipr`.
    bins : int
        Logarithmic bins between the smallest and largest value.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    scaled = ipr.scaled
    lo, hi = float(scaled.min()), float(scaled.max())
    ax.hist(scaled, bins=np.geomspace(lo, max(hi, 1.01 * lo), bins + 1), color=COLORS[2])
    ax.set_xscale("log")
    median = float(np.median(scaled))
    ax.axvline(median, color="k", ls="--", lw=1.2, label=rf"median ${median:.2f}$")
    ax.set_xlabel(r"inverse participation ratio $\times\, M$")
    ax.set_ylabel("single-bond modes")
    ax.set_title(
        rf"$M = {ipr.n_backbone}$ ({ipr.convention}); overlap with the softest mode "
        rf"${ipr.soft_mode_overlap:.2f}$",
        loc="left",
    )
    place_legend(ax)
    return ax


@styled
def plot_compression_scaling(compression: CompressionScaling, *, ax=None):
    """``z - z_c`` against ``phi - phi_c`` on log-log axes, the fit and a slope-1/2 line.

    Parameters
    ----------
    compression : CompressionScaling
        From :func:`compression_scaling`.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    c = compression
    f = c.fitted
    ax.loglog(c.delta_phi[f], c.delta_z[f], "o", color=COLORS[1], label="relaxed packings")
    x = np.geomspace(c.delta_phi[f].min(), c.delta_phi[f].max(), 50)
    ax.loglog(
        x,
        c.prefactor * x**c.exponent,
        "-",
        color=COLORS[1],
        label=rf"fit: slope ${c.exponent:.3f} \pm {c.exponent_stderr:.3f}$",
    )
    # the reference passes through the geometric centre of the fitted points
    x0 = np.exp(np.mean(np.log(c.delta_phi[f])))
    y0 = np.exp(np.mean(np.log(c.delta_z[f])))
    ax.loglog(x, y0 * (x / x0) ** 0.5, "--", color="k", lw=1.2, label="slope 1/2 (O'Hern et al.)")
    ax.set_xlabel(r"packing fraction above jamming $\phi - \phi_c$")
    ax.set_ylabel(r"excess contacts $z - z_c$")
    ax.set_title(rf"compression above jamming, $\phi_c = {c.phi_c:.5f}$", loc="left")
    place_legend(ax)
    return ax
