"""The cut system: a periodic packing opened along the line x = X (PHYSICS.md section 2).

Every contact whose minimum-image bond crosses x = X (mod Lx) is deleted. What
remains is periodic in y only (width W = Ly) with two free faces, at x = X and
x = X + Lx (depth D = Lx). Positions are unwrapped in x into [X, X + Lx) so that
"left" and "right" mean small and large x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from packings import Packing, compatibility_matrix
from packings.geometry import minimum_image

__all__ = ["CutError", "CutSystem", "cut_packing"]


class CutError(ValueError):
    """The packing cannot be cut as asked (no contact crosses the line, bad line)."""


@dataclass(frozen=True)
class CutSystem:
    """A packing cut open along x = ``cut_x``.

    Attributes
    ----------
    packing : Packing
        The uncut network (positions, box, contacts).
    cut_x : float
        Position of the cut line.
    x : ndarray, shape (N,)
        Unwrapped x coordinate of every particle, in ``[cut_x, cut_x + Lx)``.
    particles : ndarray of int, shape (M,)
        Backbone particles, the column order of :attr:`C` (``2 * k + dim``).
    cut : ndarray of int, shape (n_cut,)
        Indices (into the packing's contact list) of the deleted contacts.
    kept : ndarray of int, shape (Nc - n_cut,)
        Indices of the contacts that remain.
    """

    packing: Packing
    cut_x: float
    x: np.ndarray
    particles: np.ndarray
    cut: np.ndarray
    kept: np.ndarray

    @property
    def n_cut(self) -> int:
        """Number of cut contacts (the paper's m; the free modes number ``n_cut``
        in the paper convention, ``n_cut - 1`` at the jamming point)."""
        return len(self.cut)

    @property
    def width(self) -> float:
        """W = Ly, the periodic direction."""
        return float(self.packing.box_length[1])

    @property
    def depth(self) -> float:
        """D = Lx, the distance between the free faces."""
        return float(self.packing.box_length[0])

    @property
    def n_backbone(self) -> int:
        return len(self.particles)

    def compatibility(self, *, which: str = "kept") -> sp.csr_matrix:
        """C of the uncut network (``"all"``) or of the cut system (``"kept"``),
        shape (rows, 2M), columns ordered as :attr:`particles`."""
        p = self.packing
        rows = {"kept": self.kept, "all": np.arange(p.n_contacts)}[which]
        return compatibility_matrix(
            p.position,
            p.box_length,
            p.contact_i[rows],
            p.contact_j[rows],
            particles=self.particles,
        )

    def side_particles(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Column-order indices (into :attr:`particles`) of the ``n`` backbone
        particles farthest to the left and to the right."""
        xb = self.x[self.particles]
        order = np.argsort(xb, kind="stable")
        n = min(n, len(order))
        return np.sort(order[:n]), np.sort(order[-n:])


def cut_packing(packing: Packing, *, cut_x: float | None = None) -> CutSystem:
    """Delete every contact crossing x = ``cut_x`` (mod Lx).

    Parameters
    ----------
    packing : Packing
        A rigid (jammed or paper-convention) network.
    cut_x : float, optional
        The cut line; default 0 (the box edge), so that ``x`` is the stored x.

    Returns
    -------
    CutSystem

    Raises
    ------
    CutError
        If the line is not finite or crosses no contact.
    """
    lx = float(packing.box_length[0])
    cut_x = 0.0 if cut_x is None else float(cut_x)
    if not np.isfinite(cut_x):
        raise CutError(f"cut line x = {cut_x} is not finite")
    x = cut_x + np.mod(packing.position[:, 0] - cut_x, lx)
    i, j = packing.contact_i, packing.contact_j
    dx = minimum_image(packing.position[j] - packing.position[i], packing.box_length)[:, 0]
    # the bond crosses the line exactly when following it from i leaves [X, X + Lx)
    end = x[i] + dx
    crosses = (end < cut_x) | (end >= cut_x + lx)
    cut = np.flatnonzero(crosses)
    if len(cut) == 0:
        raise CutError(f"the line x = {cut_x:g} crosses no contact: nothing to cut")
    return CutSystem(
        packing=packing,
        cut_x=cut_x,
        x=x,
        particles=packing.backbone,
        cut=cut,
        kept=np.flatnonzero(~crosses),
    )
