"""Regenerate the high-precision reference for the strip product's stability test.

The reference is the *direct* method (PHYSICS.md section 3) in 120-digit
arithmetic, an algorithm independent of the strip product: all zero modes of
the cut system as the columns of S^-1 for the cut contacts (S = C plus the two
centre-of-mass rows, the paper convention), solved with python-flint's ball
arithmetic (``arb_mat``) at 400 bits; then the end layers' restrictions, the
two uniform-pair directions removed and the CS decomposition, in mpmath at 100
digits. Run from the repository root:

    python tests/data/make_strip_reference.py

It writes ``deep_packing.nc`` (generated once by the toolkit, kept so that the
test does not depend on regenerating bit-identical packings) and
``deep_reference.json``. python-flint is needed only here (``pip install
python-flint``), not by the toolkit.
"""

from __future__ import annotations

import json
from pathlib import Path

import mpmath as mp

from packings import generate_packing, read_packing, write_packing
from packings.rigidity import _square
from transfer import cut_packing
from transfer.spectrum import layer_rows, uniform_pair_basis
from transfer.zero_modes import translations

HERE = Path(__file__).parent
N, ASPECT, SEED, LAYER = 300, 6.0, 0, 3.0
DIGITS = 100


def reference_rates(cut, layer: float = LAYER) -> list[mp.mpf]:
    import flint

    C = cut.compatibility(which="all").tocsr()
    S = _square(C, None).toarray()
    m2 = S.shape[0]
    flint.ctx.prec = 400
    Sa = flint.arb_mat([[flint.arb(float(v)) for v in row] for row in S])
    E = flint.arb_mat(m2, cut.m)
    for k, a in enumerate(cut.cut):
        E[int(a), k] = 1
    X = Sa.solve(E)
    mp.mp.dps = DIGITS
    Z = mp.matrix(m2, cut.m + 2)
    for i in range(m2):
        for k in range(cut.m):
            Z[i, k] = mp.mpf(X[i, k].mid().str(110, radius=False))
    t = translations(m2 // 2)
    for i in range(m2):
        Z[i, cut.m] = mp.mpf(float(t[i, 0]))
        Z[i, cut.m + 1] = mp.mpf(float(t[i, 1]))
    rl, rr = layer_rows(cut, layer)
    rows = list(rl) + list(rr)
    Y = mp.matrix(len(rows), cut.m + 2)
    for a, i in enumerate(rows):
        for k in range(cut.m + 2):
            Y[a, k] = Z[int(i), k]
    U = mp.matrix(uniform_pair_basis(len(rl), len(rr)).tolist())
    # exact uniform pair: normalise in high precision
    for c in range(2):
        nrm = mp.sqrt(sum(U[i, c] ** 2 for i in range(U.rows)))
        for i in range(U.rows):
            U[i, c] = U[i, c] / nrm
    Y = Y - U * (U.T * Y)
    Q, _, _ = mp.svd_r(Y, full_matrices=False)
    n = cut.m
    Q = Q[:, :n]
    c = mp.svd_r(Q[: len(rl), :], compute_uv=False)
    s = mp.svd_r(Q[len(rl) :, :], compute_uv=False)
    c = sorted([c[i] for i in range(len(c))], reverse=True)
    s = sorted([s[i] for i in range(len(s))], reverse=True)
    c = (c + [mp.mpf(0)] * n)[:n][::-1]
    s = (s + [mp.mpf(0)] * n)[:n]
    d = cut.depth - layer
    tiny = mp.mpf(10) ** (-(DIGITS - 5))
    out = []
    for ci, si in zip(c, s, strict=True):
        if ci <= si:
            cc, ss = ci, mp.sqrt(1 - ci**2)
        else:
            cc, ss = mp.sqrt(1 - si**2), si
        out.append((mp.log(max(ss, tiny)) - mp.log(max(cc, tiny))) / d)
    return sorted(out, reverse=True)


def main() -> None:
    path = HERE / "deep_packing.nc"
    if not path.exists():
        p = generate_packing(n=N, aspect=ASPECT, rng=SEED, convention="paper", strict=True)
        write_packing(p, path)
    cut = cut_packing(read_packing(path))
    rates = reference_rates(cut)
    out = {
        "source": "tests/data/make_strip_reference.py: direct method, flint arb 400 bits + "
        "mpmath 100 digits",
        "packing": path.name,
        "layer": LAYER,
        "digits": DIGITS,
        "width": cut.width,
        "depth": cut.depth,
        "exponent": [mp.nstr(r, 30) for r in rates],
    }
    (HERE / "deep_reference.json").write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
