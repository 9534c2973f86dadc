"""Regenerate the high-precision references of the spectrum tests.

The reference is the *direct* method (``transfer.spectrum``) in extended
arithmetic, an algorithm independent of the strip product: all free modes of the
cut system as columns of S^-1 for the cut contacts (S = C plus the two
centre-of-mass rows; at the jamming point with one cut row dropped, the row
``transfer.free_modes`` drops), solved with python-flint's ball arithmetic
(``arb_mat``) at 400 bits; then, in mpmath at 100 digits, the end layers'
restrictions, the partition of the free modes (ranks of the layer restrictions
with and without the uniform motions, zero below 1e-80) and the decay rates with
the translations removed and with every vanishing mode removed as well. Run from
the repository root:

    pip install python-flint   # needed here only, not by the toolkit
    python tests/data/make_strip_reference.py

It writes the packings (generated once by the toolkit and kept, so that the tests
do not depend on regenerating bit-identical packings) and ``references.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import mpmath as mp
import numpy as np

from packings import generate_packing, read_packing, write_packing
from packings.rigidity import _square, self_stress
from transfer import END_LAYER, cut_packing
from transfer.free_modes import translations
from transfer.spectrum import layer_rows, uniform_pair_basis

HERE = Path(__file__).parent
DIGITS = 100
RANK_ZERO = mp.mpf(10) ** -80
# name: (N, aspect, seed, convention); deep_packing.nc is the stability test's
PACKINGS = {
    "deep_packing.nc": (300, 6.0, 0, "paper"),
    "aspect3_jammed.nc": (300, 3.0, 0, "jammed"),
    "aspect3_paper.nc": (300, 3.0, 0, "paper"),
    "square_jammed.nc": (256, 1.0, 1, "jammed"),
}


def _free_modes(cut) -> mp.matrix:
    """Every zero mode of the cut system (free modes and the two translations), 100 digits."""
    import flint

    C = cut.compatibility(which="all").tocsr()
    nc, m2 = C.shape
    rows = list(cut.cut)
    if nc == m2 - 2:
        S, cols = _square(C, None), rows
    else:
        s = self_stress(C)
        r = rows[int(np.argmax(np.abs(s[rows])))]
        S = _square(C, r)
        cols = [a - (a > r) for a in rows if a != r]
    S = S.toarray()
    flint.ctx.prec = 400
    Sa = flint.arb_mat([[flint.arb(float(v)) for v in row] for row in S])
    E = flint.arb_mat(m2, len(cols))
    for k, a in enumerate(cols):
        E[int(a), k] = 1
    X = Sa.solve(E)
    n = len(cols)
    Z = mp.matrix(m2, n + 2)
    for i in range(m2):
        for k in range(n):
            Z[i, k] = mp.mpf(X[i, k].mid().str(110, radius=False))
    t = translations(m2 // 2)
    for i in range(m2):
        Z[i, n] = mp.mpf(float(t[i, 0]))
        Z[i, n + 1] = mp.mpf(float(t[i, 1]))
    return Z


def _rows(Z, rows) -> mp.matrix:
    Y = mp.matrix(len(rows), Z.cols)
    for a, i in enumerate(rows):
        for k in range(Z.cols):
            Y[a, k] = Z[int(i), k]
    return Y


def _unit_columns(M) -> mp.matrix:
    for c in range(M.cols):
        nrm = mp.sqrt(sum(M[i, c] ** 2 for i in range(M.rows)))
        for i in range(M.rows):
            M[i, c] = M[i, c] / nrm
    return M


def _null(M) -> mp.matrix:
    """Orthonormal null-space basis (columns) of M at the reference's rank tolerance."""
    _, s, V = mp.svd_r(M, full_matrices=True)
    k = sum(1 for i in range(len(s)) if s[i] > RANK_ZERO)
    return V[k:, :].T if k < M.cols else mp.matrix(M.cols, 0)


def _stack(*blocks) -> mp.matrix:
    """Blocks side by side (same row count)."""
    blocks = [b for b in blocks if b.cols]
    out = mp.matrix(blocks[0].rows, sum(b.cols for b in blocks))
    c = 0
    for b in blocks:
        for j in range(b.cols):
            for i in range(b.rows):
                out[i, c] = b[i, j]
            c += 1
    return out


def _rates(Y, removed, n_out, n_left, d):
    """Decay rates ln(c/s)/d of span(Y) minus span(removed), descending; +-inf finite."""
    Y = Y - removed * (removed.T * Y)
    Q, _, _ = mp.svd_r(Y, full_matrices=False)
    Q = Q[:, :n_out]
    c = mp.svd_r(Q[:n_left, :], compute_uv=False)
    s = mp.svd_r(Q[n_left:, :], compute_uv=False)
    c = sorted([c[i] for i in range(len(c))], reverse=True)
    s = sorted([s[i] for i in range(len(s))], reverse=True)
    c = (c + [mp.mpf(0)] * n_out)[:n_out][::-1]
    s = (s + [mp.mpf(0)] * n_out)[:n_out]
    out = []
    for ci, si in zip(c, s, strict=True):
        cc, ss = (ci, mp.sqrt(1 - ci**2)) if ci <= si else (mp.sqrt(1 - si**2), si)
        if cc <= RANK_ZERO or ss <= RANK_ZERO:
            out.append(mp.inf if ss <= RANK_ZERO else -mp.inf)
        else:
            out.append((mp.log(cc) - mp.log(ss)) / d)
    return sorted(out, reverse=True)


def reference(cut, end_layer: float = END_LAYER) -> dict:
    mp.mp.dps = DIGITS
    Z = _free_modes(cut)
    n = Z.cols - 2
    rl, rr = layer_rows(cut, end_layer)
    YL, YR = _rows(Z, rl), _rows(Z, rr)
    Y = mp.matrix(len(rl) + len(rr), Z.cols)
    for i in range(len(rl)):
        for k in range(Z.cols):
            Y[i, k] = YL[i, k]
    for i in range(len(rr)):
        for k in range(Z.cols):
            Y[len(rl) + i, k] = YR[i, k]
    U = _unit_columns(mp.matrix(uniform_pair_basis(len(rl), len(rr)).tolist()))
    UL = _unit_columns(mp.matrix(uniform_pair_basis(len(rl), 0).tolist()))
    UR = _unit_columns(mp.matrix(uniform_pair_basis(len(rr), 0).tolist()))
    aL, aR = _null(YL), _null(YR)
    # modes uniform on both layers: [YL -UL 0; YR 0 -UR] a = 0, translations included
    both = mp.matrix(len(rl) + len(rr), Z.cols + 4)
    for i in range(len(rl)):
        for k in range(Z.cols):
            both[i, k] = YL[i, k]
        both[i, Z.cols], both[i, Z.cols + 1] = -UL[i, 0], -UL[i, 1]
    for i in range(len(rr)):
        for k in range(Z.cols):
            both[len(rl) + i, k] = YR[i, k]
        both[len(rl) + i, Z.cols + 2], both[len(rl) + i, Z.cols + 3] = -UR[i, 0], -UR[i, 1]
    n_sliding = _null(both).cols - 2
    d = cut.depth - end_layer
    kappa = _rates(Y, U, n, len(rl), d)
    vanish = _stack(U, Y * aL, Y * aR)
    Qv, sv, _ = mp.svd_r(vanish, full_matrices=False)
    k = sum(1 for i in range(len(sv)) if sv[i] > RANK_ZERO)
    kappa_finite = _rates(Y, Qv[:, :k], n + 2 - k, len(rl), d)
    finite = [v for v in kappa if not mp.isfinite(v)]
    return {
        "n_free_modes": n,
        "n_finite": len(finite),
        "n_vanishing_left": aL.cols,
        "n_vanishing_right": aR.cols,
        "n_sliding": n_sliding,
        "kappa": [mp.nstr(v, 30) for v in kappa if mp.isfinite(v)],
        "kappa_quotient_finite": [mp.nstr(v, 30) for v in kappa_finite if mp.isfinite(v)],
    }


def main() -> None:
    out = {
        "source": "tests/data/make_strip_reference.py: direct method, flint arb 400 bits + "
        f"mpmath {DIGITS} digits; ranks zero below 1e-80",
        "end_layer": END_LAYER,
        "digits": DIGITS,
        "packings": {},
    }
    for name, (n, aspect, seed, convention) in PACKINGS.items():
        path = HERE / name
        if not path.exists():
            p = generate_packing(n=n, aspect=aspect, rng=seed, convention=convention, strict=True)
            write_packing(p, path)
        cut = cut_packing(read_packing(path))
        t0 = time.perf_counter()
        ref = reference(cut)
        ref.update(width=cut.width, depth=cut.depth)
        out["packings"][name] = ref
        print(f"{name}: {time.perf_counter() - t0:.0f} s", json.dumps(ref))
    (HERE / "references.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
