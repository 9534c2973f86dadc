"""Free modes about a local cut (a hole, a few bonds), measured against the distance r.

The strip's measures read the free modes against the depth x; a local cut has a centre
instead, and each measure here is its radial analogue (docs/local_cuts.md):

:func:`radial_profile`
    f(r), the radial projection function: ``f_i = (1/n) sum_k |u_i^k|^2`` over an
    orthonormal basis of the n free modes (basis-free, sums to 1 over the particles),
    summed over the annuli and divided by their areas, so that
    ``sum_annuli f(r) * area + (what lies outside the annuli) = 1``; and the same
    density for each mode of a given basis.
:func:`radial_spectrum`
    The radial transmission spectrum: the singular values of the map from the free
    modes' displacements on the rim (the particles that lost a bond) to those on the
    annulus at r, each layer's displacement taken as its root mean square per particle.
    It is the generalised singular value decomposition of the pair of restrictions, so it
    does not depend on the basis. An elastic medium's values fall as powers of r
    (:func:`theory.hole_transmission`), an exponentially localising medium's as
    exponentials.
:func:`localised_basis`
    The hole's analogue of the pessimistic basis: the direction of least intensity beyond
    radius ``r_far`` first, then the least in its orthogonal complement, and so on. The
    greedy minimum of one quadratic form over nested orthogonal complements is the
    form's eigenvectors in ascending order (Courant-Fischer), so the basis is exact: the
    right singular vectors of the modes' restriction to ``r >= r_far``. Each mode's
    angular content on the rim (its dominant Fourier harmonic m) goes with it.
:func:`annulus_counts`
    The strip argument's units: annuli cut out on their own (both circles free) have
    ``2 M_a - N_a - 3`` free modes besides their two translations and rotation (their
    bonds carry no state of self-stress when the packing's bonds have at most one, the
    pressure, which needs every bond), many more than the whole cut system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cut import CutSystem

__all__ = [
    "ANNULUS_WIDTH",
    "AnnulusCounts",
    "LocalisedBasis",
    "RadialProfile",
    "RadialSpectrum",
    "annuli",
    "annulus_counts",
    "localised_basis",
    "radial_profile",
    "radial_spectrum",
    "rim_harmonics",
]

# Annuli one large-disk diameter wide by default: about one layer of particles, so a
# profile resolves a layer's worth of decay and each annulus at r > 4 holds tens of
# particles (bench_local prints the time-against-error trade of this choice).
ANNULUS_WIDTH = 2.0
# a radius within this fraction of a width of a grid edge is on it (rounding of R / w)
_GRID_SLACK = 1e-9


def annuli(cut: CutSystem, *, width: float = ANNULUS_WIDTH, r_max: float | None = None):
    """Annulus edges from the local cut's inner radius to ``r_max``.

    Parameters
    ----------
    cut : CutSystem
        A hole or cut bonds.
    width : float
        Annulus width, in largest radii.
    r_max : float, optional
        The outer edge (default: half the box's shorter side, where the annuli start
        to meet their periodic images).

    Returns
    -------
    ndarray, shape (n_annuli + 1,)
        Edges, the multiples of ``width`` from the hole's radius (0 for cut bonds) to
        ``r_max``: one r grid for every hole.
    """
    cut.require_local("annuli")
    half = 0.5 * float(cut.network.box_length.min())
    r_max = half if r_max is None else float(r_max)
    r0 = float(getattr(cut.geometry, "radius", 0.0))
    if not (np.isfinite(width) and width > 0):
        raise ValueError(f"the annulus width must be positive, got {width!r}")
    if not r0 < r_max <= half:
        raise ValueError(f"r_max = {r_max:g} must lie in ({r0:g}, {half:.4g}] (half the box)")
    # edges on the multiples of the width, so that holes of any radius share one r grid
    first = int(np.ceil(r0 / width - _GRID_SLACK))
    last = int(np.floor(r_max / width + _GRID_SLACK))
    if last <= first:
        raise ValueError(
            f"no annulus {width:g} wide fits between r = {r0:g} and r_max = {r_max:g}"
        )
    return width * np.arange(first, last + 1)


def _bins(cut: CutSystem, edges: np.ndarray) -> np.ndarray:
    """Annulus index of each remaining particle (-1 inside, n_annuli beyond)."""
    return np.searchsorted(edges, cut.radius, side="right") - 1


def _intensity(Z: np.ndarray) -> np.ndarray:
    """|u_i|^2 per particle and mode, shape (M, n), from Z of shape (2M, n)."""
    return Z[0::2] ** 2 + Z[1::2] ** 2


@dataclass(frozen=True)
class RadialProfile:
    """Intensities per unit area on annuli about a local cut.

    Attributes
    ----------
    edges : ndarray, shape (n_annuli + 1,)
    r : ndarray, shape (n_annuli,)
        Annulus mid-radii.
    area : ndarray, shape (n_annuli,)
        ``pi (r_out^2 - r_in^2)``.
    n_particles : ndarray of int, shape (n_annuli,)
    f : ndarray, shape (n_annuli,)
        The radial projection function, per unit area.
    outside : float
        The part of ``sum_i f_i = 1`` on particles in no annulus (between the hole's
        rim and the first edge, or beyond the last).
    mode : ndarray, shape (n_annuli, n_modes)
        Each basis mode's intensity per unit area (the modes are unit vectors).
    """

    edges: np.ndarray
    r: np.ndarray
    area: np.ndarray
    n_particles: np.ndarray
    f: np.ndarray
    outside: float
    mode: np.ndarray


def radial_profile(cut: CutSystem, Z: np.ndarray, *, edges: np.ndarray) -> RadialProfile:
    """f(r) and each mode's intensity on the annuli ``edges``.

    Parameters
    ----------
    cut : CutSystem
        A hole or cut bonds.
    Z : ndarray, shape (2M, n)
        Orthonormal free modes (any basis; f does not depend on it).
    edges : ndarray, shape (n_annuli + 1,)
        From :func:`annuli`.

    Returns
    -------
    RadialProfile
    """
    n_ann = len(edges) - 1
    b = _bins(cut, edges)
    inside = (b >= 0) & (b < n_ann)
    u2 = _intensity(Z)
    per = np.zeros((n_ann, Z.shape[1]))
    np.add.at(per, b[inside], u2[inside])
    area = np.pi * np.diff(edges**2)
    n_modes = max(Z.shape[1], 1)
    f_i = u2.sum(axis=1) / n_modes
    return RadialProfile(
        edges=edges,
        r=0.5 * (edges[1:] + edges[:-1]),
        area=area,
        n_particles=np.bincount(b[inside], minlength=n_ann),
        f=per.sum(axis=1) / n_modes / area,
        outside=float(f_i[~inside].sum()),
        mode=per / area[:, None],
    )


@dataclass(frozen=True)
class RadialSpectrum:
    """Singular values of the map from the rim to the annulus at r.

    Attributes
    ----------
    r : ndarray, shape (n_annuli,)
        Annulus mid-radii.
    sigma : ndarray, shape (n_annuli, n_modes)
        Descending per annulus; NaN where the annulus has fewer degrees of freedom
        than there are modes. Each is a ratio of root-mean-square displacements per
        particle, annulus over rim.
    n_rim : int
        Particles on the rim.
    rim_cond : float
        Condition number of the modes' restriction to the rim (the map's accuracy is
        about ``eps * rim_cond`` relative to the largest value).
    """

    r: np.ndarray
    sigma: np.ndarray
    n_rim: int
    rim_cond: float


def _rows(particles: np.ndarray) -> np.ndarray:
    return np.column_stack([2 * particles, 2 * particles + 1]).ravel()


def radial_spectrum(cut: CutSystem, Z: np.ndarray, *, edges: np.ndarray) -> RadialSpectrum:
    """The radial transmission spectrum (module docstring).

    Parameters
    ----------
    cut : CutSystem
        A hole or cut bonds.
    Z : ndarray, shape (2M, n)
        Orthonormal free modes.
    edges : ndarray, shape (n_annuli + 1,)

    Returns
    -------
    RadialSpectrum
    """
    rim = cut.rim
    n_modes = Z.shape[1]
    n_ann = len(edges) - 1
    sigma = np.full((n_ann, n_modes), np.nan)
    ZA = Z[_rows(rim)] / np.sqrt(max(len(rim), 1))
    _, RA = np.linalg.qr(ZA)
    sv_rim = np.linalg.svd(RA, compute_uv=False) if n_modes else np.ones(1)
    rim_cond = float(sv_rim[0] / sv_rim[-1]) if sv_rim[-1] > 0 else np.inf
    if n_modes == 0 or len(rim) * 2 < n_modes or not np.isfinite(rim_cond):
        return RadialSpectrum(
            r=0.5 * (edges[1:] + edges[:-1]), sigma=sigma, n_rim=len(rim), rim_cond=rim_cond
        )
    b = _bins(cut, edges)
    for k in range(n_ann):
        members = np.flatnonzero(b == k)
        if len(members) == 0:
            continue
        ZB = Z[_rows(members)] / np.sqrt(len(members))
        # ZB RA^-1 by a triangular solve from the right: (RA^-T ZB^T)^T
        M = np.linalg.solve(RA.T, ZB.T).T
        s = np.linalg.svd(M, compute_uv=False)
        sigma[k, : len(s)] = s
    return RadialSpectrum(
        r=0.5 * (edges[1:] + edges[:-1]), sigma=sigma, n_rim=len(rim), rim_cond=rim_cond
    )


def rim_harmonics(cut: CutSystem, Z: np.ndarray, *, m_max: int | None = None) -> np.ndarray:
    """Each mode's angular power on the rim by Fourier harmonic m.

    The rim displacements are resolved into radial and tangential parts at each rim
    particle's angle theta_i, and ``P_m = |sum_i u_r e^{-i m theta_i}|^2 +
    |sum_i u_theta e^{-i m theta_i}|^2``, normalised to sum 1 over m = 0..m_max.

    Parameters
    ----------
    cut : CutSystem
        A hole or cut bonds.
    Z : ndarray, shape (2M, n)
    m_max : int, optional
        Largest harmonic (default: half the rim's particles, the most they resolve).

    Returns
    -------
    ndarray, shape (m_max + 1, n)
    """
    rim = cut.rim
    d = cut.position[cut.particles[rim]] - cut.centre
    theta = np.arctan2(d[:, 1], d[:, 0])
    m_max = len(rim) // 2 if m_max is None else int(m_max)
    ux, uy = Z[2 * rim], Z[2 * rim + 1]
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    ur, ut = c * ux + s * uy, -s * ux + c * uy
    phase = np.exp(-1j * np.outer(np.arange(m_max + 1), theta))  # (m, rim)
    P = np.abs(phase @ ur) ** 2 + np.abs(phase @ ut) ** 2
    return P / np.maximum(P.sum(axis=0), np.finfo(float).tiny)


@dataclass(frozen=True)
class LocalisedBasis:
    """The most localised free modes first (module docstring).

    Attributes
    ----------
    Z : ndarray, shape (2M, n)
        Orthonormal modes, in the order found.
    r_far : float
        The radius beyond which intensity is minimised.
    far_intensity : ndarray, shape (n,)
        Each mode's intensity at ``r >= r_far``, ascending; trustworthy down to about
        ``(eps * n)^2`` (they are squared singular values).
    harmonic : ndarray of int, shape (n,)
        Each mode's dominant rim harmonic m (:func:`rim_harmonics`).
    """

    Z: np.ndarray
    r_far: float
    far_intensity: np.ndarray
    harmonic: np.ndarray


def localised_basis(cut: CutSystem, Z: np.ndarray, *, r_far: float) -> LocalisedBasis:
    """The free modes ordered by least intensity beyond ``r_far``.

    Parameters
    ----------
    cut : CutSystem
        A hole or cut bonds.
    Z : ndarray, shape (2M, n)
        Orthonormal free modes.
    r_far : float
        Radius from the centre, inside the box.

    Returns
    -------
    LocalisedBasis
    """
    far = np.flatnonzero(cut.radius >= r_far)
    if len(far) == 0:
        raise ValueError(f"no particle lies beyond r_far = {r_far:g}")
    Zf = Z[_rows(far)]
    # the full V is needed only when fewer far degrees of freedom than modes
    _, s, Vt = np.linalg.svd(Zf, full_matrices=Zf.shape[0] < Zf.shape[1])
    s_full = np.zeros(Z.shape[1])
    s_full[: len(s)] = s
    order = np.argsort(s_full, kind="stable")
    B = Z @ Vt.T[:, order]
    P = rim_harmonics(cut, B)
    return LocalisedBasis(
        Z=B, r_far=float(r_far), far_intensity=s_full[order] ** 2, harmonic=P.argmax(axis=0)
    )


@dataclass(frozen=True)
class AnnulusCounts:
    """Free modes of annuli cut out on their own, against the whole cut system's.

    Attributes
    ----------
    edges : ndarray, shape (n_annuli + 1,)
    n_particles, n_bonds : ndarray of int, shape (n_annuli,)
        M_a and N_a: remaining particles in each annulus, bonds with both ends in it.
    free : ndarray of int, shape (n_annuli,)
        ``2 M_a - N_a - 3``: each annulus's free modes besides its rigid motions.
    whole : int
        The whole cut system's free modes.
    """

    edges: np.ndarray
    n_particles: np.ndarray
    n_bonds: np.ndarray
    free: np.ndarray
    whole: int


def annulus_counts(cut: CutSystem, *, edges: np.ndarray, whole: int) -> AnnulusCounts:
    """Free-mode counts of the annuli ``edges``, each cut out on its own.

    Parameters
    ----------
    cut : CutSystem
        A hole or cut bonds of a packing (a network with at most one state of
        self-stress, non-zero on every bond: module docstring).
    edges : ndarray, shape (n_annuli + 1,)
    whole : int
        The cut system's own free modes (for the comparison).

    Returns
    -------
    AnnulusCounts
    """
    n_ann = len(edges) - 1
    b_particle = np.full(cut.network.n_nodes, -1)
    b_particle[cut.particles] = _bins(cut, edges)
    net = cut.network
    bi, bj = b_particle[net.bond_i[cut.kept]], b_particle[net.bond_j[cut.kept]]
    same = (bi == bj) & (bi >= 0) & (bi < n_ann)
    n_bonds = np.bincount(bi[same], minlength=n_ann)
    bp = b_particle[cut.particles]
    n_particles = np.bincount(bp[(bp >= 0) & (bp < n_ann)], minlength=n_ann)
    return AnnulusCounts(
        edges=edges,
        n_particles=n_particles,
        n_bonds=n_bonds,
        free=2 * n_particles - n_bonds - 3,
        whole=int(whole),
    )
