"""Generate marginally jammed disk (2D) and sphere (3D) packings: protocols, conventions."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from .._support.progress import progress_bar
from ..compatibility import compatibility_matrix
from ..contacts import ContactNetwork, find_contacts, maxwell_count
from ..conventions import (
    CONVENTIONS,
    DEFAULT_LP_SOLVER,
    DEFAULT_RADII,
    LP_SOLVERS,
    PROTOCOLS,
    RADII,
)
from ..geometry import near_pairs, pair_geometry, particle_volume
from ..harmonic import minimize_harmonic
from ..packing import Packing
from ..provenance import provenance
from ..rigidity import _square, self_stress, weakest_contact
from .lp import LPSolver
from .paper import jam_paper
from .refine import separate_rattlers
from .slp import JammingResult, jam_slp
from .soft import soft_jamming_point

__all__ = [
    "CONVENTIONS",
    "PROTOCOLS",
    "MaxwellCountError",
    "generate_packing",
    "random_start",
    "to_paper_convention",
]

# The start density of the random placement and, for slp and soft, the density at
# which it is relaxed as soft particles, just above jamming (2D ~0.84, 3D ~0.64),
# so that the first LP starts from a nearly rigid network. Per dimension.
PHI_START = {2: 0.82, 3: 0.60}
PHI_SOFT = {2: 0.85, 3: 0.67}
# the large-to-small radius ratio of the "bidisperse" mixture (conventions.RADII)
BIDISPERSE_RATIO = 1.4
# First and largest trust region of the soft protocol's LPs.
SOFT_DELTA0 = 2e-4
SOFT_DELTA_MAX = 4e-3
# Opening the weakest contact for the paper convention: the gap it is given.
OPEN_GAP = 1e-9


class MaxwellCountError(RuntimeError):
    """The packing's contact count does not match the requested convention."""


@dataclass(frozen=True)
class _Start:
    position: np.ndarray
    radius: np.ndarray
    box: np.ndarray


def random_start(
    n: int,
    aspect: float,
    rng: np.random.Generator,
    phi: float | None = None,
    *,
    dim: int = 2,
    radii: str | None = None,
) -> _Start:
    """N particles placed uniformly at packing fraction ``phi`` (default ``PHI_START``).

    The box is ``aspect`` times longer along x (the depth) than across: ``(aspect L, L)``
    in 2D, ``(aspect L, L, L)`` in 3D, a W x W cross-section. Radii are drawn first,
    then positions, from ``rng``.
    """
    phi = PHI_START[dim] if phi is None else phi
    radius = _draw_radii(n, rng, DEFAULT_RADII[dim] if radii is None else radii)
    volume = particle_volume(radius, dim) / phi
    side = (volume / aspect) ** (1.0 / dim) if dim == 3 else np.sqrt(volume / aspect)
    box = np.array([aspect * side] + [side] * (dim - 1))
    return _Start(position=rng.uniform(0.0, 1.0, (n, dim)) * box, radius=radius, box=box)


def _draw_radii(n: int, rng: np.random.Generator, radii: str) -> np.ndarray:
    if radii == "uniform":
        return rng.uniform(0.5, 1.0, n)
    if radii == "bidisperse":
        # exactly half small (n odd: one more large), in random order
        large = np.arange(n) >= n // 2
        return np.where(rng.permutation(large), 1.0, 1.0 / BIDISPERSE_RATIO)
    raise ValueError(f"unknown radii {radii!r}; choose from {RADII}")


def _dilate_away_overlaps(position, radius, box):
    """Remove the solver-tolerance overlaps (~1e-11) by a uniform dilation."""
    geo = near_pairs(position, radius, box, 0.0)
    if len(geo.gap) == 0:
        return position, box
    worst = float(np.max(-geo.gap / (radius[geo.i] + radius[geo.j])))
    if worst <= 0:
        return position, box
    scale = 1.0 + 2.0 * worst
    return position * scale, box * scale


def _settle(result: JammingResult, radius: np.ndarray):
    """Final positions of a protocol: rattlers pushed clear of their cages (an
    SLP result's contacts are its refined force-bearing rows), then any
    remaining solver-tolerance overlap dilated away."""
    position, box = result.position, result.box
    if result.rattler is not None:
        position = separate_rattlers(position, radius, box, result.rattler)
    return _dilate_away_overlaps(position, radius, box)


def _open_weakest_contact(position, radius, box, net: ContactNetwork):
    """Paper convention from a jammed packing: open the weakest contact by ``OPEN_GAP``.

    A jammed network is rigid at fixed box, so the box is dilated by a strain
    ``eps`` (every gap opens by ``eps l_a``) and every contact but the weakest is
    closed again by the unique ``dr`` with ``C_-k dr = -eps l_-k`` and no
    centre-of-mass motion (C without row k plus the d COM rows is square and
    invertible). Contracting with the self-stress gives the opened gap,
    ``eps sum_a sigma_a l_a / sigma_k`` > 0, and ``eps`` is chosen to make it
    ``OPEN_GAP``: the configuration just short of that contact forming. The
    weakest contact is the one with the smallest self-stress force whose
    removal leaves both particles at d + 1 or more contacts.
    """
    d = position.shape[1]
    bb = np.flatnonzero(~net.rattler)
    C = compatibility_matrix(position, box, net.contact_i, net.contact_j, particles=bb)
    sigma = self_stress(C, dim=d)
    k = weakest_contact(C, net.contact_i, net.contact_j, len(radius), dim=d)
    length = pair_geometry(position, radius, box, net.contact_i, net.contact_j).distance
    eps = OPEN_GAP * sigma[k] / float(sigma @ length)
    rhs = np.concatenate([-eps * np.delete(length, k), np.zeros(d)])
    lu = spla.splu(_square(C, k, dim=d))
    dr = np.zeros_like(position)
    dr[bb] = lu.solve(rhs).reshape(-1, d)
    box = box * (1.0 + eps)
    return np.mod(position * (1.0 + eps) + dr, box), box, k


def _gap_attrs(net: ContactNetwork, *, opened: bool) -> dict:
    return {
        "contact_gap_tolerance": net.gap_tolerance,
        "largest_contact_gap": net.largest_contact_gap,
        "smallest_open_gap": net.smallest_open_gap,
        "opened_contact_gap": OPEN_GAP if opened else 0.0,
    }


def to_paper_convention(packing: Packing) -> Packing:
    """The paper convention (Nc = d(M - 1)) of a jammed packing: its weakest contact opened.

    The configuration just short of the weakest contact forming (see
    :func:`_open_weakest_contact`), with the contacts found again. The same
    realisation can so be analysed in both conventions.

    Parameters
    ----------
    packing : Packing
        At its jamming point (Nc = d(M - 1) + 1), in 2D or 3D.

    Returns
    -------
    Packing
        With ``convention = "paper"`` and ``opened_contact_gap`` set; the other
        attributes (seed, protocol, provenance) are kept.

    Raises
    ------
    MaxwellCountError
        If the packing is not at its jamming point, or the opened packing does
        not count Nc = d(M - 1).
    """
    dim = packing.dim
    count = maxwell_count(packing.n_contacts, packing.n_backbone, dim=dim)
    if count != "jammed":
        raise MaxwellCountError(
            f"Nc = {packing.n_contacts} with M = {packing.n_backbone} is {count}: only a "
            "packing at its jamming point (d(M - 1) + 1) can be opened to the paper convention"
        )
    net = ContactNetwork(
        contact_i=packing.contact_i,
        contact_j=packing.contact_j,
        rattler=packing.rattler,
        gap_tolerance=np.nan,
        largest_contact_gap=np.nan,
        smallest_open_gap=np.nan,
    )
    radius = packing.radius
    position, box, _ = _open_weakest_contact(packing.position, radius, packing.box_length, net)
    # the opened gap is OPEN_GAP and every other contact is at roundoff: the
    # split lies below OPEN_GAP, whatever the open gaps beyond it
    net = find_contacts(position, radius, box, search=0.1 * OPEN_GAP)
    count = maxwell_count(net.n_contacts, net.n_backbone, dim=dim)
    if count != "paper":
        raise MaxwellCountError(
            f"opening the weakest contact left Nc = {net.n_contacts} with "
            f"M = {net.n_backbone} ({count}), not the paper convention"
        )
    attrs = {**packing.attrs, "convention": "paper", **_gap_attrs(net, opened=True)}
    return Packing(
        position=np.mod(position, box),
        radius=radius,
        box_length=box,
        rattler=net.rattler,
        contact_i=net.contact_i,
        contact_j=net.contact_j,
        attrs=attrs,
    )


def _jam(start: _Start, protocol: str, solver: str, callback, max_lps: int) -> JammingResult:
    dim = len(start.box)
    if protocol in ("slp", "soft"):
        ratio = PHI_START[dim] / PHI_SOFT[dim]
        scale = np.sqrt(ratio) if dim == 2 else np.cbrt(ratio)
        box = start.box * scale
        soft = minimize_harmonic(
            start.position * scale, start.radius, box, force_tol=1e-6, step_tol=0.0
        )
        position, delta0, delta_max = soft.position, 0.1, 0.2
        if protocol == "soft":
            point = soft_jamming_point(
                position, start.radius, box, energy_per_particle=soft.energy_per_particle
            )
            position, box = point.position, point.box
            # the LPs start from overlaps ~ the distance to jamming (< 1e-6), but
            # the first steps are set by the network's floppy modes, not by them:
            # a trust region of 4 times the largest overlap (~1e-5) was the bound
            # on the first five LPs at N = 16384 seed 0, doubling each time; from
            # SOFT_DELTA0 the second LP is already free of it (6 LPs instead of 7)
            delta0 = SOFT_DELTA0
            # the network is already nearly the jammed one: steps beyond a few
            # 1e-3 would only start the wandering the soft start is meant to skip
            delta_max = SOFT_DELTA_MAX
        return jam_slp(
            position,
            start.radius,
            box,
            delta0=delta0,
            delta_max=delta_max,
            solver=LPSolver(solver=solver),
            callback=callback,
            max_lps=max_lps,
            scaled_lps=protocol == "soft",
        )
    init = minimize_harmonic(
        start.position, start.radius, start.box, method="gradient", step_tol=1e-5
    )
    return jam_paper(init.position, start.radius, start.box, callback=callback)


def generate_packing(
    *,
    n: int,
    aspect: float = 1.0,
    dim: int = 2,
    radii: str | None = None,
    rng: np.random.Generator | int | None = None,
    protocol: str = "slp",
    convention: str = "jammed",
    strict: bool = False,
    max_tries: int = 10,
    solver: str | None = None,
    max_lps: int = 2000,
    progress: bool | None = None,
    call: str | None = None,
) -> Packing:
    """Generate a marginally jammed packing of N disks (2D) or spheres (3D).

    Parameters
    ----------
    n : int
        Number of particles.
    aspect : float
        Box aspect ratio: depth (x) over the width of the cross-section.
    dim : {2, 3}
        Disks in a periodic ``(aspect L, L)`` box, or spheres in ``(aspect L, L, L)``.
    radii : {"uniform", "bidisperse"}, optional
        Uniform in [0.5, 1] (the paper's, the 2D default) or the 50:50 mixture of
        radii 1 and 1/1.4 (O'Hern et al.'s, the 3D default: the standard 3D jamming
        mixture, amorphous, with phi_J = 0.64).
    rng : numpy.random.Generator or int or None
        Randomness; an int is the seed recorded in the file (and, with
        ``strict``, the first of the seeds tried).
    protocol : {"slp", "soft", "paper"}
        ``"slp"``: soft pre-jamming then sequential growth LPs to the jamming
        point. ``"soft"``: the same, with the soft packing first decompressed
        to just above its jamming point (:mod:`packings.protocols.soft`), which spares
        the LPs most of their steps at N >= 4096. ``"paper"``: the paper's
        gradient-descent start, feasibility LPs and step-halving compression.
    convention : {"jammed", "paper"}
        ``"jammed"``: Nc = d(M - 1) + 1 at the jamming point (2M - 1 in 2D), one
        positive state of self-stress. ``"paper"``: Nc = d(M - 1); from the jamming
        point the weakest contact is opened along its single-bond mode.
    strict : bool
        Discard packings whose count does not match and retry with the next seed
        (at most ``max_tries``), as the paper does. Otherwise such a packing
        raises :class:`MaxwellCountError` naming its count.
    max_tries : int
        Seeds tried with ``strict`` before giving up.
    solver : {"ipm", "hipo", "simplex"}, optional
        HiGHS solver of the growth LPs (:class:`packings.protocols.lp.LPSolver`); by
        default ``"hipo"`` for the soft protocol and ``"ipm"`` for the others.
    max_lps : int
        Largest number of LPs of one protocol run.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal).
    call : str, optional
        Recorded in the provenance.

    Returns
    -------
    Packing
    """
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}; choose from {PROTOCOLS}")
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown convention {convention!r}; choose from {CONVENTIONS}")
    solver = DEFAULT_LP_SOLVER[protocol] if solver is None else solver
    if solver not in LP_SOLVERS:
        raise ValueError(f"unknown LP solver {solver!r}; choose from {LP_SOLVERS}")
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 (disks) or 3 (spheres), got {dim!r}")
    radii = DEFAULT_RADII[dim] if radii is None else radii
    if radii not in RADII:
        raise ValueError(f"unknown radii {radii!r}; choose from {RADII}")
    if n < 16:
        raise ValueError(f"n = {n} is too small for a periodic packing; use n >= 16")
    if not aspect > 0:
        raise ValueError(f"aspect must be positive, got {aspect}")
    _check_box_room(n, aspect, dim, radii)
    seed = rng if isinstance(rng, int | np.integer) else None
    gen = np.random.default_rng(rng)
    if progress is None:
        progress = sys.stderr.isatty()
    last_error = None
    for attempt in range(max_tries if strict else 1):
        if attempt and seed is not None:
            gen = np.random.default_rng(int(seed) + attempt)
        try:
            return _generate_once(
                n=n,
                aspect=aspect,
                dim=dim,
                radii=radii,
                gen=gen,
                seed=None if seed is None else int(seed) + attempt,
                protocol=protocol,
                convention=convention,
                solver=solver,
                max_lps=max_lps,
                progress=progress,
                call=call,
            )
        except MaxwellCountError as exc:
            last_error = exc
            if progress:
                print(f"discarded: {exc}", file=sys.stderr)
    if not strict:
        raise last_error
    raise MaxwellCountError(f"no packing in {max_tries} tries: {last_error}")


def _check_box_room(n: int, aspect: float, dim: int, radii: str) -> None:
    """Refuse a box that would be narrower than four largest diameters at jamming
    (minimum images are then not unique), before any work is done."""
    mean = {"uniform": {2: 7.0 / 12.0, 3: 15.0 / 32.0}, "bidisperse": {}}[radii].get(dim)
    if mean is None:  # the mean of a^d over the 50:50 mixture
        mean = 0.5 * (1.0 + BIDISPERSE_RATIO**-dim)
    ball = np.pi if dim == 2 else 4.0 / 3.0 * np.pi
    volume = n * ball * mean / PHI_SOFT[dim]
    side = (volume / aspect) ** (1.0 / dim)
    if side < 8.0:
        raise ValueError(
            f"n = {n} is too small for a periodic {dim}D packing at aspect {aspect:g}: its "
            f"cross-section would be {side:.3g} wide, under four largest diameters (8)"
        )


def _generate_once(
    *, n, aspect, dim, radii, gen, seed, protocol, convention, solver, max_lps, progress, call
):
    t0 = time.perf_counter()
    start = random_start(n, aspect, gen, dim=dim, radii=radii)
    bar = progress_bar(progress=progress, desc=f"jamming ({protocol})", unit="LP")

    def callback(entry):
        bar.update(max(entry["lp"] - bar.n, 0))
        bar.set_postfix(phi=f"{entry['phi']:.6f}", overlap=f"{entry['max_overlap']:.1e}")

    try:
        result = _jam(start, protocol, solver, callback, max_lps)
    finally:
        bar.close()
    if not result.converged:
        raise RuntimeError(
            f"the {protocol} protocol did not converge in {result.n_lp} LPs; "
            "raise max_lps or report this seed"
        )
    n_lp = result.n_lp
    if protocol == "paper":
        # the paper protocol stops within ~1e-7 of jamming, where contacts and
        # near-contacts are not separated: finish it at its exact jamming point
        result = jam_slp(
            result.position, start.radius, result.box, delta0=1e-6, solver=LPSolver(solver=solver)
        )
        n_lp += result.n_lp
        if not result.converged:
            raise MaxwellCountError(
                f"seed {seed}: the paper protocol's packing could not be brought to "
                f"its jamming point in {result.n_lp} LPs"
            )
    position, box = _settle(result, start.radius)
    net = find_contacts(position, start.radius, box)
    count = maxwell_count(net.n_contacts, net.n_backbone, dim=dim)
    attrs = {
        "protocol": protocol,
        "convention": count,
        "seed": -1 if seed is None else int(seed),
        "aspect": float(aspect),
        "radii": radii,
        "phi_start": PHI_START[dim],
        "phi_soft": PHI_SOFT[dim] if protocol != "paper" else float("nan"),
        "n_lp": int(n_lp),
        "lp_solver": solver,
        **_gap_attrs(net, opened=False),
        **provenance(call),
    }
    packing = Packing(
        position=np.mod(position, box),
        radius=start.radius,
        box_length=box,
        rattler=net.rattler,
        contact_i=net.contact_i,
        contact_j=net.contact_j,
        attrs=attrs,
    )
    if convention == "paper" and count == "jammed":
        packing = to_paper_convention(packing)
    count = maxwell_count(packing.n_contacts, packing.n_backbone, dim=dim)
    if count != convention:
        raise MaxwellCountError(
            f"seed {seed}: Nc = {packing.n_contacts} with M = {packing.n_backbone} is {count}, "
            f"not the {convention} convention"
        )
    # timing is a measurement, not provenance: kept off the file so that the
    # same seed gives a bit-identical file
    packing.wall_seconds = time.perf_counter() - t0
    return packing
