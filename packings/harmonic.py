"""Energy minimisation of harmonic soft disks or spheres, E = 1/2 sum (a_i + a_j - l_ij)^2."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import minimum_image, near_pairs, vector_length

__all__ = ["MinimizeResult", "harmonic_forces", "minimize_harmonic"]


@dataclass(frozen=True)
class MinimizeResult:
    """Outcome of :func:`minimize_harmonic`.

    Attributes
    ----------
    position : ndarray, shape (N, d)
        Final positions wrapped into the box.
    energy_per_particle : float
    max_force : float
        Largest force component.
    last_step : float
        Largest displacement component of the last step.
    n_steps : int
    converged : bool
        Whether the stopping criterion was met within ``max_steps``.
    """

    position: np.ndarray
    energy_per_particle: float
    max_force: float
    last_step: float
    n_steps: int
    converged: bool


class _NeighbourList:
    """Verlet list with a skin, rebuilt when any particle has moved by half the skin.

    The minimiser never wraps positions, so each pair's periodic image is fixed
    between rebuilds: it is stored as a shift vector at the rebuild instead of
    being recomputed by a minimum-image rounding at every step.
    """

    def __init__(self, radius: np.ndarray, box: np.ndarray, skin: float):
        self.radius = radius
        self.box = box
        self.skin = skin
        self.reference: np.ndarray | None = None

    def pairs(self, position: np.ndarray) -> tuple[np.ndarray, ...]:
        if (
            self.reference is None
            or np.max(np.sum((position - self.reference) ** 2, axis=1)) > (0.5 * self.skin) ** 2
        ):
            geo = near_pairs(position, self.radius, self.box, self.skin)
            self.i, self.j = geo.i, geo.j
            self.sigma = self.radius[self.i] + self.radius[self.j]
            raw = position[self.j] - position[self.i]
            # the same arithmetic as minimum_image, so the forces are bit-identical
            self.shift = -self.box * np.round(raw / self.box)
            self.reference = position.copy()
        return self.i, self.j, self.sigma, self.shift


def harmonic_forces(
    position: np.ndarray,
    box: np.ndarray,
    i: np.ndarray,
    j: np.ndarray,
    sigma: np.ndarray,
    shift: np.ndarray | None = None,
) -> tuple[np.ndarray, float]:
    """Forces (shape (N, d)) and total energy of harmonic repulsion over candidate pairs.

    ``shift`` (shape (P, d)), if given, is each pair's periodic image offset, so
    that ``position[j] - position[i] + shift`` is the minimum-image separation.
    """
    n = len(position)
    d = position[j] - position[i]
    d = minimum_image(d, box) if shift is None else d + shift
    dist = vector_length(d)
    overlap = np.maximum(sigma - dist, 0.0)
    f = (overlap / dist)[:, None] * d
    force = np.empty_like(position)
    for k in range(position.shape[1]):
        force[:, k] = np.bincount(j, f[:, k], n) - np.bincount(i, f[:, k], n)
    return force, 0.5 * float(np.sum(overlap**2))


def minimize_harmonic(
    position: np.ndarray,
    radius: np.ndarray,
    box: np.ndarray,
    *,
    method: str = "fire",
    step_tol: float = 1e-5,
    force_tol: float = 0.0,
    dt: float = 0.05,
    max_steps: int = 200_000,
    skin: float = 0.3,
    backend: str = "compiled",
) -> MinimizeResult:
    """Minimise the harmonic soft-particle energy (disks in 2D, spheres in 3D).

    Parameters
    ----------
    position : ndarray, shape (N, d)
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    method : {"fire", "gradient"}
        ``"gradient"`` is plain gradient descent with a fixed step ``dt`` (the
        paper's initialisation); ``"fire"`` is the FIRE algorithm of Bitzek et al.
        (PRL 97, 170201, 2006), much faster on the same energy.
    step_tol : float
        Stop when the largest displacement component of a step falls below this.
    force_tol : float
        Also stop when the largest force component falls below this.
    dt : float
        Step (gradient) or initial time step (FIRE). The harmonic stiffness is 1,
        so the Hessian's largest eigenvalue is below ``2 z`` (~10 in 2D, ~16 in 3D) and
        0.1 is stable.
    max_steps : int
    skin : float
        Verlet-list skin.
    backend : {"compiled", "numpy"}
        ``"compiled"``: the whole loop in :func:`packings.protocols._kernels.fire_minimize`
        (numba, with a cell-list neighbour list; 4 to 7 times faster per step
        than the NumPy loop at N = 4096 to 16384).
        ``"numpy"``: the reference loop over :func:`harmonic_forces`. Both take
        the same steps on the same pairs and give bit-identical forces; the
        scalar sums of FIRE (power, norms) are sequential in the compiled loop
        and pairwise in NumPy, so long trajectories agree only to rounding.

    Returns
    -------
    MinimizeResult
    """
    if method not in ("fire", "gradient"):
        raise ValueError(f"unknown minimisation method {method!r}; use 'fire' or 'gradient'")
    if backend not in ("compiled", "numpy"):
        raise ValueError(f"unknown backend {backend!r}; use 'compiled' or 'numpy'")
    box = np.asarray(box, dtype=float)
    pos = np.array(position, dtype=float)
    n = len(pos)
    if backend == "compiled" and n:
        from .protocols._kernels import fire_minimize

        pos, energy, fmax, step, k, converged = fire_minimize(
            np.ascontiguousarray(pos),
            np.ascontiguousarray(radius, dtype=float),
            np.ascontiguousarray(box),
            method == "gradient",
            float(step_tol),
            float(force_tol),
            float(dt),
            int(max_steps),
            float(skin),
        )
        return MinimizeResult(
            position=np.mod(pos, box),
            energy_per_particle=energy / n,
            max_force=fmax,
            last_step=step,
            n_steps=int(k),
            converged=bool(converged),
        )
    nl = _NeighbourList(radius, box, skin)
    v = np.zeros_like(pos)
    dt_max, alpha, n_pos = 10.0 * dt, 0.1, 0
    step = np.inf
    converged = False
    for k in range(1, max_steps + 1):  # noqa: B007 - k is the step count reported
        force, energy = harmonic_forces(pos, box, *nl.pairs(pos))
        fmax = float(np.abs(force).max()) if n else 0.0
        if fmax <= force_tol or step < step_tol:
            converged = True
            break
        if method == "gradient":
            dx = dt * force
        else:
            power = float(np.sum(force * v))
            if power > 0:
                fnorm = np.linalg.norm(force)
                v = (1 - alpha) * v + alpha * force * (np.linalg.norm(v) / fnorm)
                n_pos += 1
                if n_pos > 5:
                    dt = min(1.1 * dt, dt_max)
                    alpha *= 0.99
            else:
                n_pos, alpha = 0, 0.1
                dt *= 0.5
                v[:] = 0.0
            v += dt * force
            dx = dt * v
        pos += dx
        step = float(np.abs(dx).max())
    else:
        k = max_steps
    return MinimizeResult(
        position=np.mod(pos, box),
        energy_per_particle=energy / n,
        max_force=fmax,
        last_step=step,
        n_steps=k,
        converged=converged,
    )
