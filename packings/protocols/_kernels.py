"""Compiled (numba) kernels of the harmonic soft-disk minimiser.

The NumPy reference is :func:`packings.harmonic.harmonic_forces`; the kernels
here do the same arithmetic in the same order, so that the forces agree with it
bit for bit (the energy is summed sequentially rather than pairwise, and agrees
to rounding): tests/test_kernels.py checks both on random configurations with
periodic images and very unequal radii.

Everything is sequential, with a fixed summation order (pairs in the order the
cell list finds them, particles in index order), so the same input gives a
bit-identical result on every run and every machine with IEEE doubles; no
``parallel=True``, no ``fastmath`` (which would let LLVM reassociate sums or
contract them into fused multiply-adds).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["build_pairs", "fire_minimize", "pair_forces"]


@njit(cache=True, nogil=True)
def _grow(a, size):
    """``a`` (1-D) copied into an array twice its length."""
    b = np.empty(2 * size, dtype=a.dtype)
    b[:size] = a[:size]
    return b


@njit(cache=True, nogil=True)
def _grow2(a, size):
    """``a`` (shape (size, 2)) copied into an array twice its length."""
    b = np.empty((2 * size, 2), dtype=a.dtype)
    b[:size] = a[:size]
    return b


@njit(cache=True, nogil=True)
def build_pairs(position, radius, box, skin):
    """Pairs closer than ``a_i + a_j + skin`` (minimum image), with their image shifts.

    Parameters
    ----------
    position : ndarray, shape (N, 2)
        Unwrapped positions (the shifts refer to them).
    radius : ndarray, shape (N,)
    box : ndarray, shape (2,)
    skin : float

    Returns
    -------
    i, j : ndarray of int64, shape (P,)
        ``i < j``; sorted by ``i``, and by ``j`` within each ``i``.
    sigma : ndarray, shape (P,)
        ``a_i + a_j``.
    shift : ndarray, shape (P, 2)
        ``-box * round((r_j - r_i) / box)``: ``r_j - r_i + shift`` is the
        minimum-image separation (the arithmetic of ``minimum_image``).
    """
    n = position.shape[0]
    reach = 2.0 * radius.max() + skin
    nx = int(box[0] // reach)
    ny = int(box[1] // reach)
    cap = 8 * n + 16
    pi = np.empty(cap, dtype=np.int64)
    pj = np.empty(cap, dtype=np.int64)
    ps = np.empty((cap, 2))
    count = 0
    # candidates of particle a, collected and sorted so that j ascends within i
    cand = np.empty(max(n, 1), dtype=np.int64)
    if nx < 3 or ny < 3:
        # too few cells for a 3x3 stencil without duplicates: all pairs
        cells = False
    else:
        cells = True
        cx = np.empty(n, dtype=np.int64)
        cy = np.empty(n, dtype=np.int64)
        for a in range(n):
            wx = position[a, 0] - box[0] * np.floor(position[a, 0] / box[0])
            wy = position[a, 1] - box[1] * np.floor(position[a, 1] / box[1])
            ix = int(wx * nx / box[0])
            iy = int(wy * ny / box[1])
            cx[a] = min(max(ix, 0), nx - 1)
            cy[a] = min(max(iy, 0), ny - 1)
        ncell = nx * ny
        start = np.zeros(ncell + 1, dtype=np.int64)
        for a in range(n):
            start[cx[a] * ny + cy[a] + 1] += 1
        for c in range(ncell):
            start[c + 1] += start[c]
        fill = start[:-1].copy()
        member = np.empty(n, dtype=np.int64)
        for a in range(n):  # particles ascend within each cell
            c = cx[a] * ny + cy[a]
            member[fill[c]] = a
            fill[c] += 1
    for a in range(n):
        m = 0
        if cells:
            for dx in range(-1, 2):
                gx = (cx[a] + dx) % nx
                for dy in range(-1, 2):
                    gy = (cy[a] + dy) % ny
                    c = gx * ny + gy
                    for k in range(start[c], start[c + 1]):
                        b = member[k]
                        if b > a:
                            # insertion sort: a dozen candidates
                            q = m
                            while q > 0 and cand[q - 1] > b:
                                cand[q] = cand[q - 1]
                                q -= 1
                            cand[q] = b
                            m += 1
        else:
            for b in range(a + 1, n):
                cand[m] = b
                m += 1
        for k in range(m):
            b = cand[k]
            dx0 = position[b, 0] - position[a, 0]
            dy0 = position[b, 1] - position[a, 1]
            sx = -box[0] * np.rint(dx0 / box[0])
            sy = -box[1] * np.rint(dy0 / box[1])
            ddx = dx0 + sx
            ddy = dy0 + sy
            cut = radius[a] + radius[b] + skin
            if ddx * ddx + ddy * ddy < cut * cut:
                if count == cap:
                    pi = _grow(pi, cap)
                    pj = _grow(pj, cap)
                    ps = _grow2(ps, cap)
                    cap *= 2
                pi[count] = a
                pj[count] = b
                ps[count, 0] = sx
                ps[count, 1] = sy
                count += 1
    i = pi[:count].copy()
    j = pj[:count].copy()
    shift = ps[:count].copy()
    sigma = np.empty(count)
    for k in range(count):
        sigma[k] = radius[i[k]] + radius[j[k]]
    return i, j, sigma, shift


@njit(cache=True, nogil=True)
def _accumulate(position, i, j, sigma, shift, fplus, fminus):
    """Add each overlapping pair's force to ``fplus[j]`` and ``fminus[i]`` (in
    pair order, as ``np.bincount`` does); return the sum of squared overlaps."""
    fplus[:] = 0.0
    fminus[:] = 0.0
    e = 0.0
    for k in range(i.shape[0]):
        a = i[k]
        b = j[k]
        dx = position[b, 0] - position[a, 0] + shift[k, 0]
        dy = position[b, 1] - position[a, 1] + shift[k, 1]
        dist = np.sqrt(dx * dx + dy * dy)
        # branch-free (the overlap sign is unpredictable); a non-overlapping
        # pair adds +-0.0, exactly as in np.bincount
        overlap = max(sigma[k] - dist, 0.0)
        s = overlap / dist
        fx = s * dx
        fy = s * dy
        fplus[b, 0] += fx
        fplus[b, 1] += fy
        fminus[a, 0] += fx
        fminus[a, 1] += fy
        e += overlap * overlap
    return e


@njit(cache=True, nogil=True)
def pair_forces(position, i, j, sigma, shift):
    """Forces (N, 2) and energy of harmonic repulsion over the pairs (see module doc)."""
    n = position.shape[0]
    fplus = np.empty((n, 2))
    fminus = np.empty((n, 2))
    e = _accumulate(position, i, j, sigma, shift, fplus, fminus)
    return fplus - fminus, 0.5 * e


@njit(cache=True, nogil=True)
def fire_minimize(position, radius, box, gradient, step_tol, force_tol, dt, max_steps, skin):
    """The loop of :func:`packings.harmonic.minimize_harmonic`, compiled.

    Returns ``(position, energy, max_force, last_step, n_steps, converged)``;
    the position is not wrapped.
    """
    pos = position.copy()
    n = pos.shape[0]
    v = np.zeros((n, 2))
    force = np.empty((n, 2))
    fplus = np.empty((n, 2))
    fminus = np.empty((n, 2))
    ref = pos.copy()
    i, j, sigma, shift = build_pairs(pos, radius, box, skin)
    half_skin2 = (0.5 * skin) ** 2
    dt_max = 10.0 * dt
    alpha = 0.1
    n_pos = 0
    step = np.inf
    converged = False
    energy = 0.0
    fmax = 0.0
    k = 0
    moved = 0.0  # largest squared displacement since the last build
    while k < max_steps:
        k += 1
        # rebuild once a particle has moved by half the skin since the last build
        if moved > half_skin2:
            i, j, sigma, shift = build_pairs(pos, radius, box, skin)
            ref[:] = pos
        energy = 0.5 * _accumulate(pos, i, j, sigma, shift, fplus, fminus)
        fmax = 0.0
        power = 0.0
        fnorm2 = 0.0
        vnorm2 = 0.0
        for a in range(n):
            for c in range(2):
                f = fplus[a, c] - fminus[a, c]
                force[a, c] = f
                af = abs(f)
                if af > fmax:
                    fmax = af
                power += f * v[a, c]
                fnorm2 += f * f
                vnorm2 += v[a, c] * v[a, c]
        if fmax <= force_tol or step < step_tol:
            converged = True
            break
        # one pass updates velocities, positions, the largest step and the
        # displacement since the last build (the same arithmetic as separate
        # passes: FIRE's scalars are all set before it)
        mix = 0.0
        keep = 1.0 - alpha
        reset = False
        alpha_mix = alpha
        if not gradient:
            if power > 0.0:
                mix = np.sqrt(vnorm2) / np.sqrt(fnorm2)
                n_pos += 1
                if n_pos > 5:
                    dt = min(1.1 * dt, dt_max)
                    alpha *= 0.99
            else:
                n_pos = 0
                alpha = 0.1
                dt *= 0.5
                reset = True
        step = 0.0
        moved = 0.0
        for a in range(n):
            for c in range(2):
                if gradient:
                    dx = dt * force[a, c]
                else:
                    if reset:
                        v[a, c] = 0.0
                    else:
                        v[a, c] = keep * v[a, c] + alpha_mix * force[a, c] * mix
                    v[a, c] += dt * force[a, c]
                    dx = dt * v[a, c]
                pos[a, c] += dx
                if abs(dx) > step:
                    step = abs(dx)
            ddx = pos[a, 0] - ref[a, 0]
            ddy = pos[a, 1] - ref[a, 1]
            d2 = ddx * ddx + ddy * ddy
            if d2 > moved:
                moved = d2
    return pos, energy, fmax, step, k, converged
