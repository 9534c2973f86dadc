"""Rigidity of a contact network: rank of C, the state of self-stress, single-bond modes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .compatibility import com_matrix
from .contacts import coordination, isostatic_contacts

__all__ = [
    "RigidityReport",
    "SingularNetworkError",
    "rigidity_report",
    "self_stress",
    "single_bond_mode",
]

# Dense SVDs are used up to this many degrees of freedom (seconds, not minutes).
DENSE_LIMIT = 2500


class SingularNetworkError(ValueError):
    """The network's square compatibility matrix is singular: it has a floppy mode."""


def _square(C: sp.spmatrix, drop: int | None, *, dim: int = 2) -> sp.csc_matrix:
    """C without row ``drop`` plus the d centre-of-mass rows: square when
    Nc = d(M - 1) + 1 (or, with ``drop=None``, when Nc = d(M - 1), the paper convention)."""
    m2 = C.shape[1]
    keep = np.ones(C.shape[0], dtype=bool)
    if drop is not None:
        keep[drop] = False
    return sp.vstack([C[keep], com_matrix(m2 // dim, dim=dim)], format="csc")


def condition_1norm(A: sp.spmatrix, lu) -> float:
    """1-norm condition number of a square sparse ``A`` from its LU, estimated.

    Higham's block estimator (``scipy.sparse.linalg.onenormest``) for ``|A|_1``
    and ``|A^-1|_1``. It draws random sign vectors from numpy's *global* random
    state; that state is seeded here and restored afterwards, so the estimate,
    and every precision floor derived from it, is the same on every run.
    """
    inv = spla.LinearOperator(
        A.shape, matvec=lu.solve, rmatvec=lambda b: lu.solve(b, trans="T"), dtype=float
    )
    state = np.random.get_state()  # noqa: NPY002 - onenormest draws from the legacy state
    try:
        np.random.seed(0)  # noqa: NPY002
        return float(spla.onenormest(A) * spla.onenormest(inv))
    finally:
        np.random.set_state(state)  # noqa: NPY002


def _splu(A: sp.spmatrix, what: str):
    try:
        return spla.splu(sp.csc_matrix(A))
    except RuntimeError as exc:  # "Factor is exactly singular"
        raise SingularNetworkError(f"{what} is singular: the network has a floppy mode") from exc


def _numerical_rank(s: np.ndarray, shape: tuple[int, int]) -> tuple[int, float, float, float]:
    """Rank of a matrix of ``shape`` from its singular values ``s`` (descending).

    The rank is where they drop below ``eps max(shape) s_max``. Returns the rank,
    the smallest value kept, the largest value dropped (0 when the zeros are
    implicit, fewer values than columns) and that roundoff floor.
    """
    floor = np.finfo(float).eps * max(shape) * float(s[0])
    rank = int(np.count_nonzero(s > floor))
    kept = float(s[rank - 1]) if rank else 0.0
    dropped = float(s[rank]) if rank < len(s) else 0.0
    return rank, kept, dropped, floor


def self_stress(C: sp.spmatrix, *, dim: int = 2) -> np.ndarray:
    """The state of self-stress of a network with ``Nc = d(M - 1) + 1`` contacts.

    Solves ``C^T sigma = 0`` with one sparse LU: fixing ``sigma_0 = 1``, the
    other components solve the square system of C without row 0 plus the d
    centre-of-mass rows. The result is normalised to unit Euclidean norm with a
    positive sum.

    Parameters
    ----------
    C : sparse matrix, shape (d(M - 1) + 1, d M)
    dim : int
        d, 2 or 3.

    Returns
    -------
    sigma : ndarray, shape (d(M - 1) + 1,)
    """
    C = sp.csr_matrix(C)
    nc, m2 = C.shape
    if m2 % dim or nc != isostatic_contacts(m2 // dim, dim=dim):
        raise ValueError(
            f"self_stress needs Nc = d(M - 1) + 1 contacts in {dim}D; got Nc = {nc} "
            f"with {m2} degrees of freedom"
        )
    lu = _splu(_square(C, 0, dim=dim).T, "C without its first contact")
    rhs = -C[0].toarray().ravel()
    sol = lu.solve(rhs)
    sigma = np.concatenate([[1.0], sol[: nc - 1]])
    sigma /= np.linalg.norm(sigma)
    return sigma if sigma.sum() >= 0 else -sigma


def weakest_contact(
    C: sp.spmatrix, contact_i: np.ndarray, contact_j: np.ndarray, n_particles: int, *, dim: int = 2
) -> int:
    """The contact to open for the paper convention from a jammed network.

    The one with the smallest self-stress force among contacts whose removal
    leaves both particles with d + 1 or more contacts (so that no new rattler
    appears). ``C`` is the network's (d(M - 1) + 1) x dM compatibility matrix.
    """
    sigma = self_stress(C, dim=dim)
    z = coordination(n_particles, contact_i, contact_j)
    held = dim + 1
    eligible = (z[contact_i] > held) & (z[contact_j] > held)
    if not eligible.any():
        raise ValueError(
            f"no contact can be opened without leaving a particle below {held} contacts"
        )
    return int(np.flatnonzero(eligible)[np.argmin(sigma[eligible])])


def single_bond_mode(C_square: sp.spmatrix, bond: int) -> np.ndarray:
    """Column ``bond`` of ``C^-1`` for a square (invertible) C: the mode that stretches
    bond ``bond`` by one and leaves every other bond (and the centre of mass) unchanged."""
    lu = _splu(C_square, "the square compatibility matrix")
    e = np.zeros(C_square.shape[0])
    e[bond] = 1.0
    return lu.solve(e)


@dataclass(frozen=True)
class RigidityReport:
    """Linear rigidity of a contact network.

    Attributes
    ----------
    n_dof : int
        dM.
    n_contacts : int
    rank : int or None
        Rank of C (dense SVD; None above ``DENSE_LIMIT`` degrees of freedom).
    n_self_stress : int or None
        ``Nc - rank``.
    n_zero_modes : int or None
        ``dM - rank``, including the d uniform translations.
    singular_value_gap : tuple of float or None
        The singular values of C on either side of the rank cut.
    condition_number : float or None
        2-norm condition number of C plus the d centre-of-mass rows when that is
        square (paper convention), else of C without its weakest contact plus
        those rows (jammed convention).
    min_stress, max_stress : float or None
        Extreme components of the normalised self-stress (jammed convention).
    """

    n_dof: int
    n_contacts: int
    rank: int | None
    n_self_stress: int | None
    n_zero_modes: int | None
    singular_value_gap: tuple[float, float] | None
    condition_number: float | None
    min_stress: float | None
    max_stress: float | None


def rigidity_report(C: sp.spmatrix, *, dim: int = 2) -> RigidityReport:
    """Rank, self-stress and conditioning of a compatibility matrix (no COM rows).

    The rank is where the singular values drop below ``eps max(shape) s_max``
    (dense SVD, up to ``DENSE_LIMIT`` degrees of freedom); both sides of that
    cut are reported.

    Parameters
    ----------
    C : sparse matrix, shape (Nc, dM)
        The compatibility matrix of the backbone.
    dim : int
        d, 2 or 3.

    Returns
    -------
    RigidityReport
    """
    C = sp.csr_matrix(C)
    nc, m2 = C.shape
    rank = n_ss = n_zero = gap = None
    if m2 <= DENSE_LIMIT:
        s = la.svdvals(C.toarray())  # descending, min(nc, m2) values
        rank, kept, dropped, _ = _numerical_rank(s, (nc, m2))
        gap = (kept, dropped)
        n_ss = nc - rank
        n_zero = m2 - rank
    cond = min_s = max_s = None
    square = None
    jammed = isostatic_contacts(m2 // dim, dim=dim)
    if nc == jammed - 1:
        square = _square(sp.vstack([C, sp.csr_matrix((1, m2))]), nc, dim=dim)
    elif nc == jammed:
        sigma = self_stress(C, dim=dim)
        min_s, max_s = float(sigma.min()), float(sigma.max())
        square = _square(C, int(np.argmin(sigma)), dim=dim)
    if square is not None:
        if m2 <= DENSE_LIMIT:
            sv = la.svdvals(square.toarray())
            cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
        else:
            lu = _splu(square, "C plus the centre-of-mass rows")
            cond = condition_1norm(square, lu)
    return RigidityReport(
        n_dof=m2,
        n_contacts=nc,
        rank=rank,
        n_self_stress=n_ss,
        n_zero_modes=n_zero,
        singular_value_gap=gap,
        condition_number=cond,
        min_stress=min_s,
        max_stress=max_s,
    )
