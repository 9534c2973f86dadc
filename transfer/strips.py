"""The strip argument: exact, stable decay spectra from overlapping strips (PHYSICS.md section 4).

Slicing
    The cut system (depth D) is sliced into K strips ``S_k = [s_k, e_k)`` whose
    consecutive overlaps ``I_k = S_{k-1} ∩ S_k`` (the shared layers) are thicker
    than the longest contact, so every contact lies inside some strip and strip
    zero modes that agree on the shared layers glue to a zero mode of the whole.
    The end layers ``I_0 = L = [0, b)`` and ``I_K = R = [D - b, D)`` are where
    displacements are imposed and measured; they are defined on their own, as in
    :func:`transfer.spectrum.transmission_spectrum`.

Exact composition (no pseudo-inverse products)
    Each strip's zero modes, restricted to its two layers, form a linear
    relation ``{(a, b)}``. The values of the *global* zero modes on layer I_k
    are ``W_k = A_k^left ∩ A_k^right``: the values of the zero modes of the
    left part ``[0, e_{k-1})`` and of the right part ``[s_k, D)``, which share
    I_k and together hold every contact. ``A^left`` is built by a sweep from L
    (continue the admissible subspace through each strip's relation) and
    ``A^right`` by a sweep from R; both carry orthonormal bases of subspaces
    only, never magnitudes, so they suffer no dynamic range. The strip's pairs
    restricted to ``(W_k, W_{k+1})`` are then exactly the global modes' values
    on its two layers.

Stable product
    A frame (orthonormal, in W_k coordinates) is carried from layer to layer as
    in Benettin's method: each column is continued through the strip, the images
    are Householder-QR'd (:func:`transfer.lyapunov.qr_positive`), and the
    triangular factors' logs accumulate. The L-values that produce the frame are
    kept as unit columns times ``exp(log_scale)``; they change by right division
    with the triangular factor (a triangular solve, which only adds faster
    columns, of smaller L-values, into slower ones). No explicit inverse is
    formed and every QR acts on O(1) columns.

Finite modes, recognised and deflated
    * born: pairs ``(0, b)`` of a strip (global modes vanishing on I_k but not
      on I_{k+1}); they carry zero L-values and are put first in the frame, so
      that the other columns are taken modulo them (the quotient the GSVD takes);
    * dying: a frame column whose image depends on the earlier ones (its QR
      diagonal below ``RANK_TOL`` times its norm): a mode vanishing on I_{k+1};
      its L-values are kept (it is a pair ``(u_L, 0)`` of the end relation);
    * interior: born columns that die never reach either face and are dropped.
    All three are counted.

End relation and exponents
    At R the columns give the end relation ``{(u_L, u_R)}`` in graded form.
    Exactly as the direct method (PHYSICS.md section 3) the two directions in
    which both layers move uniformly are removed and the generalized singular
    values of what remains are taken. When the columns' scales (regular and
    dying alike) span more than 1e8, or when double precision cannot resolve
    every dimension of the relation, this small problem (about n x n) is solved
    in extended precision with mpmath, at ``log10(range) + 30`` digits;
    otherwise in double. Exponents are
    ``ln(s/c) / d``: positive for modes that grow from left to right
    (right-concentrated), the negatives of the direct method's decay rates.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la

from packings import compatibility_matrix
from packings.compatibility import dof_indices

from .cut import CutSystem
from .lyapunov import qr_positive
from .spectrum import cs_rates, uniform_pair_basis
from .zero_modes import ZeroModeError, _convention

__all__ = [
    "RANK_TOL",
    "StripError",
    "StripSlicing",
    "StripSpectrum",
    "longest_contact",
    "slice_strips",
    "strip_relation",
    "strip_spectrum",
]

_EPS = np.finfo(float).eps
# Rank decisions on O(1) matrices built from orthonormal bases: singular values
# below this are zero. Roundoff there is ~1e-14 and a strip's genuine singular
# values (its transmission over a few layers) are far above 1e-6.
RANK_TOL = 1e-8
# Strips per block in the error bars of the exponents (see _block_error).
BLOCK = 5


class StripError(ValueError):
    """The slicing asked for cannot represent the cut system exactly."""


@dataclass(frozen=True)
class StripSlicing:
    """Strips, shared layers and end layers along the depth.

    Attributes
    ----------
    strips : ndarray, shape (K, 2)
        ``[s_k, e_k)`` measured from the cut line.
    layers : ndarray, shape (K + 1, 2)
        ``I_0 = L``, the shared layers ``I_k = [s_k, e_{k-1})``, ``I_K = R``.
    layer : float
        End-layer thickness b.
    overlap : float
        Shared-layer thickness t.
    strip_width : float
        Width of each strip.
    """

    strips: np.ndarray
    layers: np.ndarray
    layer: float
    overlap: float
    strip_width: float

    @property
    def n_strips(self) -> int:
        return len(self.strips)


def longest_contact(cut: CutSystem) -> float:
    """Largest |x_j - x_i| over the cut system's contacts (the layer must be thicker)."""
    p = cut.packing
    i, j = p.contact_i[cut.kept], p.contact_j[cut.kept]
    return float(np.max(np.abs(cut.x[j] - cut.x[i]))) if len(i) else 0.0


def slice_strips(
    cut: CutSystem,
    *,
    strip_width: float | None = None,
    overlap: float | None = None,
    layer: float = 3.0,
) -> StripSlicing:
    """Slice the cut system into K equal overlapping strips.

    Parameters
    ----------
    cut : CutSystem
    strip_width : float, optional
        Requested width (default ``3 * overlap``, about the fastest here; it is
        adjusted so that K strips fit the depth exactly).
    overlap : float, optional
        Shared-layer thickness (default: the longest contact plus 1).
    layer : float
        End-layer thickness b (default 3, as the direct transmission spectrum).

    Raises
    ------
    StripError
        If the shared layer is not thicker than the longest contact, the strip
        is wider than the depth, or the end layers do not fit.
    """
    D = cut.depth
    ell = longest_contact(cut)
    t = ell + 1.0 if overlap is None else float(overlap)
    if not t > ell:
        raise StripError(
            f"shared layer {t:g} is not thicker than the longest contact ({ell:.3f}): "
            "contacts would fall between strips"
        )
    if not ell < layer:
        raise StripError(f"end layer {layer:g} is thinner than the longest contact ({ell:.3f})")
    w = 3.0 * t if strip_width is None else float(strip_width)
    if w > D:
        raise StripError(f"strip width {w:g} is larger than the depth {D:.3f}")
    if w < t + layer:
        raise StripError(f"strip width {w:g} must exceed overlap + layer = {t + layer:g}")
    K = max(1, round((D - t) / (w - t)))
    step = (D - t) / K
    if step < layer:
        raise StripError(f"strips of {step + t:.3f} leave no room for end layers of {layer:g}")
    s = step * np.arange(K)
    e = s + step + t
    e[-1] = D
    layers = [(0.0, layer)] + [(s[k], e[k - 1]) for k in range(1, K)] + [(D - layer, D)]
    return StripSlicing(
        strips=np.stack([s, e], axis=1),
        layers=np.array(layers),
        layer=float(layer),
        overlap=float(t),
        strip_width=float(step + t),
    )


def _null(M: np.ndarray, tol: float = RANK_TOL) -> np.ndarray:
    """Orthonormal basis of the null space of an O(1) matrix (absolute tolerance)."""
    if M.shape[0] == 0:
        return np.eye(M.shape[1])
    _, s, Vt = la.svd(M, full_matrices=True)
    return Vt[int(np.count_nonzero(s > tol)) :].T


def _orth(M: np.ndarray, tol: float = RANK_TOL) -> np.ndarray:
    if M.shape[1] == 0:
        return M
    U, s, _ = la.svd(M, full_matrices=False)
    return U[:, s > tol]


class _Geometry:
    """Backbone positions along the depth and the cut system's contacts."""

    def __init__(self, cut: CutSystem):
        p = cut.packing
        self.cut = cut
        self.x = cut.x[cut.particles] - cut.cut_x
        local = np.full(p.n_particles, -1)
        local[cut.particles] = np.arange(len(cut.particles))
        self.ci = local[p.contact_i[cut.kept]]
        self.cj = local[p.contact_j[cut.kept]]

    def particles(self, lo: float, hi: float) -> np.ndarray:
        return np.flatnonzero((self.x >= lo) & (self.x < hi))

    def modes(self, idx: np.ndarray) -> np.ndarray:
        """Orthonormal zero modes (2 len(idx), r) of the sub-network on particles ``idx``."""
        inside = np.zeros(len(self.x), dtype=bool)
        inside[idx] = True
        keep = inside[self.ci] & inside[self.cj]
        if not keep.any():
            return np.eye(2 * len(idx))
        p = self.cut.packing
        C = compatibility_matrix(
            p.position,
            p.box_length,
            self.cut.particles[self.ci[keep]],
            self.cut.particles[self.cj[keep]],
            particles=self.cut.particles[idx],
        ).toarray()
        # singular values of C are O(1) (its rows are unit bond vectors) and a
        # strip's smallest non-zero one is far above roundoff
        return _null(C, tol=RANK_TOL * max(1.0, float(np.abs(C).max())))


def strip_relation(cut: CutSystem, slicing: StripSlicing, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Strip k's zero modes restricted to its left and right layers.

    Parameters
    ----------
    cut : CutSystem
    slicing : StripSlicing
        From :func:`slice_strips`.
    k : int
        Strip index, ``0 <= k < slicing.n_strips``.

    Returns
    -------
    A : ndarray, shape (2 n_left, r)
    B : ndarray, shape (2 n_right, r)
        Rows in the layers' particle order; the columns of ``[A; B]`` span the
        relation ``{(a, b)}`` (the strip's transmission, exactly).
    """
    return _strip_relation(_Geometry(cut), slicing, k)


def _strip_relation(geo: _Geometry, slicing: StripSlicing, k: int):
    s, e = slicing.strips[k]
    idx = geo.particles(s, e)
    N = geo.modes(idx)
    pos = np.full(len(geo.x), -1)
    pos[idx] = np.arange(len(idx))
    left = geo.particles(*slicing.layers[k])
    right = geo.particles(*slicing.layers[k + 1])
    return N[dof_indices(pos[left])], N[dof_indices(pos[right])]


@dataclass
class StripSpectrum:
    """Lyapunov-like decay spectrum of the cut system from the strip product.

    Attributes
    ----------
    exponent : ndarray, shape (n,)
        ``ln(s/c)/d`` in 1/length, descending; positive for right-concentrated modes.
    exponent_error : ndarray, shape (n,)
        Strip-to-strip standard error (falls as one over the square root of the depth).
    first_strip, last_strip : ndarray of int, shape (n,)
        The strips over which each exponent's frame column was carried.
    n_finite_modes : int
        Finite modes met and deflated (born + dying + interior).
    n_born, n_dying, n_interior : int
    precision_floor : float
        ``|exponent|`` above which values are not trustworthy (inf when the
        end problem was solved in extended precision at ample digits).
    slicing : StripSlicing
    distance : float
        d = D - b, distance between the end layers' centres.
    digits : int
        Decimal digits of the end problem (16 for double).
    layer_dims : list of int
        dim W_k on each layer.
    """

    exponent: np.ndarray
    exponent_error: np.ndarray
    first_strip: np.ndarray
    last_strip: np.ndarray
    n_finite_modes: int
    n_born: int
    n_dying: int
    n_interior: int
    precision_floor: float
    slicing: StripSlicing
    distance: float
    digits: int
    layer_dims: list = field(default_factory=list)


def _admissible(geo, slicing, relations):
    """Values of the global zero modes on every layer, W_k (orthonormal bases)."""
    K = slicing.n_strips
    left = [geo.modes(geo.particles(*slicing.layers[0]))]
    for k in range(K):
        A, B = relations[k]
        Q = left[k]
        left.append(_orth(B @ _null(A - Q @ (Q.T @ A))))
    right = [None] * (K + 1)
    right[K] = geo.modes(geo.particles(*slicing.layers[K]))
    for k in range(K - 1, -1, -1):
        A, B = relations[k]
        Q = right[k + 1]
        right[k] = _orth(A @ _null(B - Q @ (Q.T @ B)))
    W = []
    for Ql, Qr in zip(left, right, strict=True):
        if Ql.shape[1] == 0 or Qr.shape[1] == 0:
            W.append(np.zeros((Ql.shape[0], 0)))
            continue
        U, s, _ = la.svd(Ql.T @ Qr)
        # principal angles of an intersection are zero to roundoff
        W.append(Ql @ U[:, : int(np.count_nonzero(s > 1.0 - RANK_TOL))])
    return W


def _pairs(A, B, W0, W1):
    """Strip pairs restricted to the global values, in W coordinates: X (r0, g), Y (r1, g)."""
    M = np.vstack([A - W0 @ (W0.T @ A), B - W1 @ (W1.T @ B)])
    N = _null(M)
    X, Y = W0.T @ (A @ N), W1.T @ (B @ N)
    # drop interior modes (zero on both layers) and orthonormalise the pairs
    P = _orth(np.vstack([X, Y]))
    return P[: X.shape[0]], P[X.shape[0] :]


def _graded_sum(hat: np.ndarray, log_scale: np.ndarray, coef: np.ndarray):
    """``sum_i hat_i exp(log_scale_i) coef_i`` as (unit vector, log norm)."""
    if len(coef) == 0:
        return np.zeros(hat.shape[0]), -np.inf
    top = float(np.max(log_scale + np.log(np.abs(coef) + 1e-300)))
    v = hat @ (np.exp(log_scale - top) * coef)
    nv = np.linalg.norm(v)
    return (v / nv if nv > 0 else v), (top + np.log(nv) if nv > 0 else -np.inf)


def strip_spectrum(
    cut: CutSystem,
    *,
    strip_width: float | None = None,
    overlap: float | None = None,
    layer: float = 3.0,
    extended_precision: bool | None = None,
) -> StripSpectrum:
    """Decay spectrum of the cut system by the exact, stable strip product.

    Parameters
    ----------
    cut : CutSystem
    strip_width, overlap, layer : float, optional
        See :func:`slice_strips`.
    extended_precision : bool, optional
        Solve the end problem with mpmath (default: when the scales span > 1e8
        or double precision cannot resolve the end relation). ``False`` forces
        double.

    Returns
    -------
    StripSpectrum

    Raises
    ------
    StripError
        For a slicing that cannot be exact.
    ZeroModeError
        If the network is floppy before the cut (a strip relation then carries
        more modes than the cut system can have).
    """
    # a network floppy before the cut has too few contacts for either convention
    _convention(cut.packing.n_contacts, 2 * cut.n_backbone)
    slicing = slice_strips(cut, strip_width=strip_width, overlap=overlap, layer=layer)
    geo = _Geometry(cut)
    K = slicing.n_strips
    relations = [_strip_relation(geo, slicing, k) for k in range(K)]
    W = _admissible(geo, slicing, relations)
    n_max = cut.m + 2  # free modes + translations of a rigid network after a cut
    if W[0].shape[1] > n_max or W[-1].shape[1] > n_max:
        raise ZeroModeError(
            f"the end layers carry {max(W[0].shape[1], W[-1].shape[1])} zero modes, more than "
            f"m + 2 = {n_max}: the network is floppy before the cut"
        )
    r0 = W[0].shape[1]
    # frame columns: born first (zero L-values), then regular (graded L-values)
    frame = np.eye(r0)
    n_born_cols = 0
    Lhat = np.eye(r0)  # unit L-values (W_0 coordinates) of the regular columns
    Llog = np.zeros(r0)
    growth: list[list[float]] = [[] for _ in range(r0)]  # per-strip log R_jj
    dead_hat, dead_log = [], []
    n_born = n_dying = n_interior = 0
    for k in range(K):
        X, Y = _pairs(*relations[k], W[k], W[k + 1])
        z, *_ = la.lstsq(X, frame)
        images = Y @ z
        new_born = Y @ _null(X) if X.shape[1] else np.zeros((Y.shape[0], 0))
        n_born += new_born.shape[1]
        M = np.hstack([images[:, :n_born_cols], new_born, images[:, n_born_cols:]])
        # per column: -1 for born, else the index into the regular arrays
        ptr = [-1] * (n_born_cols + new_born.shape[1]) + list(range(len(Llog)))
        # deflate columns whose image depends on the earlier ones (modes dying here)
        while M.shape[1]:
            Q, R = qr_positive(M)
            norms = np.linalg.norm(M, axis=0)
            # residual of each column against the earlier ones (zero beyond the
            # row count: more columns than W_{k+1} has dimensions)
            resid = np.zeros(M.shape[1])
            resid[: min(M.shape)] = np.diag(R)[: min(M.shape)]
            bad = np.flatnonzero(resid <= RANK_TOL * np.maximum(norms, 1e-300))
            if len(bad) == 0:
                break
            j = int(bad[0])
            if ptr[j] < 0:
                n_interior += 1  # zero on L and now zero again: never reaches a face
            else:
                n_dying += 1
                v = np.ones(j + 1)
                if j:
                    v[:j] = -la.solve_triangular(R[:j, :j], R[:j, j])
                regs = [i for i in range(j + 1) if ptr[i] >= 0]
                idx = [ptr[i] for i in regs]
                hat, lg = _graded_sum(Lhat[:, idx], Llog[idx], v[regs])
                dead_hat.append(hat)
                dead_log.append(lg)
            M = np.delete(M, j, axis=1)
            del ptr[j]
        else:
            Q, R = M, np.zeros((0, 0))
        nb = sum(1 for q in ptr if q < 0)
        idx = ptr[nb:]
        Rrr = R[nb:, nb:]
        if len(idx):
            # regular L-values divided on the right by the regular block of R
            # (a triangular solve: faster columns, with smaller L-values, are
            # subtracted from slower ones)
            top = Llog[idx].max()
            Lsub = Lhat[:, idx] * np.exp(Llog[idx] - top)
            scaled = la.solve_triangular(Rrr, Lsub.T, trans="T", lower=False).T
            nrm = np.linalg.norm(scaled, axis=0)
            Lhat, Llog = scaled / nrm, top + np.log(nrm)
            diag = np.log(np.diag(Rrr))
            growth = [growth[i] + [float(diag[c])] for c, i in enumerate(idx)]
        else:
            Lhat, Llog, growth = np.zeros((r0, 0)), np.zeros(0), []
        frame = Q
        n_born_cols = nb
    return _end_problem(
        cut,
        slicing,
        W,
        frame=frame,
        n_born_cols=n_born_cols,
        Lhat=Lhat,
        Llog=Llog,
        dead_hat=dead_hat,
        dead_log=dead_log,
        growth=growth,
        counts=(n_born, n_dying, n_interior),
        extended_precision=extended_precision,
    )


def _end_problem(
    cut,
    slicing,
    W,
    *,
    frame,
    n_born_cols,
    Lhat,
    Llog,
    dead_hat,
    dead_log,
    growth,
    counts,
    extended_precision,
):
    """Generalized singular values of the end relation, translations of the whole removed."""
    WL, WR = W[0], W[-1]
    n_reg = Lhat.shape[1]
    born = frame[:, :n_born_cols]
    reg = frame[:, n_born_cols:]
    # columns (L part in W_0 coords, R part in W_K coords) and their log scales:
    # regular column j is (Lhat_j exp(Llog_j), reg_j); dead (dead_hat, 0); born (0, born)
    cols_L = [Lhat[:, j] for j in range(n_reg)]
    cols_R = [reg[:, j] for j in range(n_reg)]
    logL = list(Llog)
    logR = [0.0] * n_reg
    for h, lg in zip(dead_hat, dead_log, strict=True):
        cols_L.append(h)
        cols_R.append(np.zeros(WR.shape[1]))
        logL.append(lg)
        logR.append(-np.inf)
    for j in range(born.shape[1]):
        cols_L.append(np.zeros(WL.shape[1]))
        cols_R.append(born[:, j])
        logL.append(-np.inf)
        logR.append(0.0)
    logL, logR = np.array(logL), np.array(logR)
    top = np.maximum(logL, logR)
    # the scales of every column with an L part: regular and dying modes alike
    # (a mode that dies far from L can carry a much larger L-value than any
    # regular one)
    finite_logs = logL[np.isfinite(logL)]
    spread = float(np.max(np.abs(finite_logs))) if len(finite_logs) else 0.0
    use_mp = spread > np.log(1e8) if extended_precision is None else extended_precision
    # the uniform pair in W coordinates (the translations are global zero modes,
    # so their layer values lie in W_0 and W_K)
    nl = WL.shape[0]  # rows of the end layers (two per particle)
    U = uniform_pair_basis(nl, WR.shape[0])
    UW = np.vstack([WL.T @ U[:nl], WR.T @ U[nl:]])
    d = cut.depth - slicing.layer
    n_out = len(top) - 2
    if not use_mp:
        A = np.array(cols_L).T * np.exp(logL - top)
        B = np.array(cols_R).T * np.exp(logR - top)
        Y = np.vstack([A, B])
        Y = Y - UW @ (UW.T @ Y)
        Qy, sv, _ = la.svd(Y, full_matrices=False)
        # the relation has n_out dimensions; if double precision cannot resolve
        # all of them (singular values at roundoff of the largest), its basis
        # would take noise directions: solve it in extended precision instead
        resolved = n_out == 0 or sv[n_out - 1] > 1e3 * _EPS * len(top) * sv[0]
        if resolved or extended_precision is False:
            Qy = Qy[:, :n_out]
            # ln(s/c)/d: growth from left to right, the negative of the decay rates
            rates, digits = -cs_rates(Qy[: A.shape[0]], Qy[A.shape[0] :], d), 16
        else:
            use_mp = True
    if use_mp:
        rates, digits = _end_mp(cols_L, cols_R, logL, logR, top, UW, n_out, spread, d)
    n_born, n_dying, n_interior = counts
    # finite modes: pairs with c or s at roundoff of the end problem
    floor = np.log(10.0 ** (digits - 2)) / d
    finite_rate = np.abs(rates) >= floor
    exps = np.sort(rates[~finite_rate])[::-1]
    # error bars and strip ranges of the regular columns, matched by rank
    g = np.array([np.mean(x) if len(x) else np.nan for x in growth])
    order = np.argsort(-g)
    step = slicing.strip_width - slicing.overlap
    errs = np.array([_block_error(growth[i]) / step for i in order])
    n = len(exps)
    pad = max(0, n - len(order))
    err = np.concatenate([errs, np.full(pad, np.nan)])[:n]
    return StripSpectrum(
        exponent=exps,
        exponent_error=err,
        # every exponent belongs to a mode driven from L and carried through
        # all strips (born and dying modes are deflated, not exponents)
        first_strip=np.zeros(n, dtype=int),
        last_strip=np.full(n, slicing.n_strips - 1),
        n_finite_modes=int(n_born + n_dying + n_interior),
        n_born=int(n_born),
        n_dying=int(n_dying),
        n_interior=int(n_interior),
        precision_floor=float(floor) if not use_mp else float("inf"),
        slicing=slicing,
        distance=float(d),
        digits=int(digits),
        layer_dims=[w.shape[1] for w in W],
    )


def _block_error(logs: list[float], block: int = BLOCK) -> float:
    """Standard error of the mean per-strip growth from blocks of ``block`` strips.

    Consecutive Benettin diagonals are anti-correlated (a strip that overshoots
    a direction leaves less of it for the next), so single-strip scatter over
    sqrt(K) overstates the error; block means are nearly independent. The error
    falls as one over the square root of the number of blocks, i.e. of the depth.
    """
    x = np.asarray(logs, dtype=float)
    n_blocks = len(x) // block
    if n_blocks < 2:
        return float(np.std(x, ddof=1) / np.sqrt(len(x))) if len(x) > 1 else float("nan")
    means = x[: n_blocks * block].reshape(n_blocks, block).mean(axis=1)
    return float(np.std(means, ddof=1) / np.sqrt(n_blocks))


def _end_mp(cols_L, cols_R, logL, logR, top, UW, n_out, spread, d):
    import mpmath as mp

    digits = int(spread / np.log(10.0) + 30)
    with mp.workdps(digits):
        ncol = len(top)
        rows_L, rows_R = len(cols_L[0]), len(cols_R[0])
        Y = mp.matrix(rows_L + rows_R, ncol)
        for j in range(ncol):
            fl = mp.e ** (mp.mpf(float(logL[j] - top[j]))) if np.isfinite(logL[j]) else 0
            fr = mp.e ** (mp.mpf(float(logR[j] - top[j]))) if np.isfinite(logR[j]) else 0
            for i in range(rows_L):
                Y[i, j] = mp.mpf(float(cols_L[j][i])) * fl
            for i in range(rows_R):
                Y[rows_L + i, j] = mp.mpf(float(cols_R[j][i])) * fr
        Um = mp.matrix(UW.tolist())
        Y = Y - Um * (Um.T * Y)
        Uy, _, _ = mp.svd_r(Y, full_matrices=False)
        Q = Uy[:, :n_out]
        c = mp.svd_r(Q[:rows_L, :], compute_uv=False)
        s = mp.svd_r(Q[rows_L:, :], compute_uv=False)
        c = sorted([c[i] for i in range(len(c))], reverse=True)
        s = sorted([s[i] for i in range(len(s))], reverse=True)
        c = (c + [mp.mpf(0)] * n_out)[:n_out][::-1]
        s = (s + [mp.mpf(0)] * n_out)[:n_out]
        rates = []
        tiny = mp.mpf(10) ** (-(digits - 2))
        for ci, si in zip(c, s, strict=True):
            if ci <= si:
                cc, ss = ci, mp.sqrt(max(1 - ci**2, 0))
            else:
                cc, ss = mp.sqrt(max(1 - si**2, 0)), si
            cc, ss = max(cc, tiny), max(ss, tiny)
            rates.append(float((mp.log(ss) - mp.log(cc)) / d))
    return np.array(rates), digits
