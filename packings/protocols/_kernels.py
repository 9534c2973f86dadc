"""Compiled (numba) kernels of the harmonic soft-disk (2D) and soft-sphere (3D) minimiser.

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
    """``a`` (shape (size, d)) copied into an array twice its length."""
    b = np.empty((2 * size, a.shape[1]), dtype=a.dtype)
    b[:size] = a[:size]
    return b


@njit(cache=True, nogil=True)
def _cells(position, box, reach):
    """The cell list: cells at least ``reach`` wide along every axis.

    Returns ``(n_cells, start, member, cell)``: cells per axis (shape (d,)), the
    offsets of each cell's members in ``member`` (particles ascending within a
    cell), and each particle's cell index per axis (shape (N, d)). ``n_cells`` is
    returned with a 0 when some axis has fewer than 3 cells: a 3^d stencil would
    then visit a cell twice.
    """
    n, d = position.shape
    n_cells = np.empty(d, dtype=np.int64)
    for c in range(d):
        n_cells[c] = int(box[c] // reach)
    cell = np.empty((n, d), dtype=np.int64)
    if n_cells.min() < 3:
        n_cells[0] = 0
        return n_cells, np.zeros(1, dtype=np.int64), np.empty(0, dtype=np.int64), cell
    for a in range(n):
        for c in range(d):
            w = position[a, c] - box[c] * np.floor(position[a, c] / box[c])
            cell[a, c] = min(max(int(w * n_cells[c] / box[c]), 0), n_cells[c] - 1)
    total = 1
    for c in range(d):
        total *= n_cells[c]
    linear = np.empty(n, dtype=np.int64)
    for a in range(n):
        q = 0
        for c in range(d):
            q = q * n_cells[c] + cell[a, c]
        linear[a] = q
    start = np.zeros(total + 1, dtype=np.int64)
    for a in range(n):
        start[linear[a] + 1] += 1
    for q in range(total):
        start[q + 1] += start[q]
    fill = start[:-1].copy()
    member = np.empty(n, dtype=np.int64)
    for a in range(n):  # particles ascend within each cell
        member[fill[linear[a]]] = a
        fill[linear[a]] += 1
    return n_cells, start, member, cell


@njit(cache=True, nogil=True)
def build_pairs(position, radius, box, skin):
    """Pairs closer than ``a_i + a_j + skin`` (minimum image), with their image shifts.

    Parameters
    ----------
    position : ndarray, shape (N, d)
        Unwrapped positions (the shifts refer to them); d = 2 or 3.
    radius : ndarray, shape (N,)
    box : ndarray, shape (d,)
    skin : float

    Returns
    -------
    i, j : ndarray of int64, shape (P,)
        ``i < j``; sorted by ``i``, and by ``j`` within each ``i``.
    sigma : ndarray, shape (P,)
        ``a_i + a_j``.
    shift : ndarray, shape (P, d)
        ``-box * round((r_j - r_i) / box)``: ``r_j - r_i + shift`` is the
        minimum-image separation (the arithmetic of ``minimum_image``).
    """
    n, d = position.shape
    reach = 2.0 * radius.max() + skin
    n_cells, start, member, cell = _cells(position, box, reach)
    cells = n_cells[0] > 0  # otherwise too few cells for the stencil: all pairs
    n_stencil = 3**d
    cap = 8 * n + 16
    pi = np.empty(cap, dtype=np.int64)
    pj = np.empty(cap, dtype=np.int64)
    ps = np.empty((cap, d))
    count = 0
    # candidates of particle a, collected and sorted so that j ascends within i
    cand = np.empty(max(n, 1), dtype=np.int64)
    for a in range(n):
        m = 0
        if cells:
            for s in range(n_stencil):
                t = s
                q = 0
                for c in range(d):
                    g = (cell[a, c] + t % 3 - 1) % n_cells[c]
                    t //= 3
                    q = q * n_cells[c] + g
                for k in range(start[q], start[q + 1]):
                    b = member[k]
                    if b > a:
                        # insertion sort: a few dozen candidates
                        r = m
                        while r > 0 and cand[r - 1] > b:
                            cand[r] = cand[r - 1]
                            r -= 1
                        cand[r] = b
                        m += 1
        else:
            for b in range(a + 1, n):
                cand[m] = b
                m += 1
        for k in range(m):
            b = cand[k]
            r2 = 0.0
            for c in range(d):
                d0 = position[b, c] - position[a, c]
                dd = d0 + -box[c] * np.rint(d0 / box[c])
                r2 += dd * dd
            cut = radius[a] + radius[b] + skin
            if r2 < cut * cut:
                if count == cap:
                    pi = _grow(pi, cap)
                    pj = _grow(pj, cap)
                    ps = _grow2(ps, cap)
                    cap *= 2
                pi[count] = a
                pj[count] = b
                for c in range(d):
                    ps[count, c] = -box[c] * np.rint((position[b, c] - position[a, c]) / box[c])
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
    pair order, as ``np.bincount`` does); return the sum of squared overlaps.

    Written out for x, y and, in 3D, z rather than as a loop over components: a
    loop whose length numba does not know made the 2D kernel 1.5 times slower.
    """
    three = position.shape[1] == 3
    fplus[:] = 0.0
    fminus[:] = 0.0
    e = 0.0
    dz = 0.0
    for k in range(i.shape[0]):
        a = i[k]
        b = j[k]
        dx = position[b, 0] - position[a, 0] + shift[k, 0]
        dy = position[b, 1] - position[a, 1] + shift[k, 1]
        r2 = dx * dx + dy * dy
        if three:
            dz = position[b, 2] - position[a, 2] + shift[k, 2]
            r2 += dz * dz
        dist = np.sqrt(r2)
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
        if three:
            fz = s * dz
            fplus[b, 2] += fz
            fminus[a, 2] += fz
        e += overlap * overlap
    return e


@njit(cache=True, nogil=True)
def pair_forces(position, i, j, sigma, shift):
    """Forces (N, d) and energy of harmonic repulsion over the pairs (see module doc)."""
    n, d = position.shape
    fplus = np.empty((n, d))
    fminus = np.empty((n, d))
    e = _accumulate(position, i, j, sigma, shift, fplus, fminus)
    return fplus - fminus, 0.5 * e


@njit(cache=True, nogil=True)
def _largest_move(pos, ref):
    """Largest squared displacement of a particle from ``ref`` (shape (N, d))."""
    n, d = pos.shape
    moved = 0.0
    for a in range(n):
        dx = pos[a, 0] - ref[a, 0]
        dy = pos[a, 1] - ref[a, 1]
        d2 = dx * dx + dy * dy
        if d == 3:
            dz = pos[a, 2] - ref[a, 2]
            d2 += dz * dz
        if d2 > moved:
            moved = d2
    return moved


@njit(cache=True, nogil=True)
def fire_minimize(position, radius, box, gradient, step_tol, force_tol, dt, max_steps, skin):
    """The loop of :func:`packings.harmonic.minimize_harmonic`, compiled.

    Returns ``(position, energy, max_force, last_step, n_steps, converged)``;
    the position is not wrapped.
    """
    pos = position.copy()
    n, d = pos.shape
    v = np.zeros((n, d))
    force = np.empty((n, d))
    fplus = np.empty((n, d))
    fminus = np.empty((n, d))
    pos_flat, v_flat, force_flat = pos.reshape(-1), v.reshape(-1), force.reshape(-1)
    fplus_flat, fminus_flat = fplus.reshape(-1), fminus.reshape(-1)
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
        # the components as one flat array in memory order (particle, then
        # component): the sums of a double loop, without an inner loop of a length
        # numba does not know (which made the 2D loop 20 % slower)
        for q in range(n * d):
            f = fplus_flat[q] - fminus_flat[q]
            force_flat[q] = f
            af = abs(f)
            if af > fmax:
                fmax = af
            power += f * v_flat[q]
            fnorm2 += f * f
            vnorm2 += v_flat[q] * v_flat[q]
        if fmax <= force_tol or step < step_tol:
            converged = True
            break
        # one pass updates velocities, positions and the largest step (FIRE's
        # scalars are all set before it)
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
        for q in range(n * d):
            if gradient:
                dx = dt * force_flat[q]
            else:
                if reset:
                    v_flat[q] = 0.0
                else:
                    v_flat[q] = keep * v_flat[q] + alpha_mix * force_flat[q] * mix
                v_flat[q] += dt * force_flat[q]
                dx = dt * v_flat[q]
            pos_flat[q] += dx
            if abs(dx) > step:
                step = abs(dx)
        moved = _largest_move(pos, ref)
    return pos, energy, fmax, step, k, converged
