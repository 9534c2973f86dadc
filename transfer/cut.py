"""The cut system: a periodic network opened along the line x = X (docs/physics.md).

Any central-force network can be cut: a disk packing (its contact network, with
minimum-image bonds) or a :class:`packings.networks.network.Network` (bonds with explicit
periodic images, e.g. a lattice). Every bond that crosses x = X (mod Lx) is deleted. What
remains is periodic in y only (width W = Ly) with two free faces, at x = X and
x = X + Lx (depth D = Lx). Positions are unwrapped in x into [X, X + Lx) so that
"left" and "right" mean small and large x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from packings import Packing
from packings.networks.network import Network, as_network

__all__ = ["CutError", "CutSystem", "cut_network", "cut_packing"]


class CutError(ValueError):
    """The packing cannot be cut as asked (no contact crosses the line, bad line)."""


@dataclass(frozen=True)
class CutSystem:
    """A network cut open along x = ``cut_x``.

    Attributes
    ----------
    network : Network
        The uncut network (positions, box, bonds with their periodic images);
        bond indices below index its bonds (a packing's contacts, in order).
    source : Packing or Network
        What was cut (the packing itself when cut from one).
    cut_x : float
        Position of the cut line.
    x : ndarray, shape (N,)
        Unwrapped x coordinate of every particle, in ``[cut_x, cut_x + Lx)``.
    particles : ndarray of int, shape (M,)
        Backbone particles, the column order of :attr:`C` (``2 * k + dim``).
    cut : ndarray of int, shape (n_cut,)
        Indices (into the network's bond list) of the deleted bonds.
    kept : ndarray of int, shape (Nc - n_cut,)
        Indices of the bonds that remain.
    """

    network: Network
    source: Packing | Network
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
    def packing(self) -> Packing:
        """The packing that was cut (a :class:`ValueError` for a plain network)."""
        if not isinstance(self.source, Packing):
            raise ValueError("this cut system was made from a network, not a packing")
        return self.source

    @property
    def width(self) -> float:
        """W = Ly, the periodic direction."""
        return float(self.network.box_length[1])

    @property
    def depth(self) -> float:
        """D = Lx, the distance between the free faces."""
        return float(self.network.box_length[0])

    @property
    def n_backbone(self) -> int:
        return len(self.particles)

    def compatibility(self, *, which: str = "kept") -> sp.csr_matrix:
        """C of the uncut network (``"all"``) or of the cut system (``"kept"``),
        shape (rows, 2M), columns ordered as :attr:`particles`."""
        rows = {"kept": self.kept, "all": np.arange(self.network.n_bonds)}[which]
        return self.network.compatibility(rows, particles=self.particles)

    def side_particles(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Column-order indices (into :attr:`particles`) of the ``n`` backbone
        particles farthest to the left and to the right."""
        xb = self.x[self.particles]
        order = np.argsort(xb, kind="stable")
        n = min(n, len(order))
        return np.sort(order[:n]), np.sort(order[-n:])


def cut_packing(packing: Packing | Network, *, cut_x: float | None = None) -> CutSystem:
    """Delete every bond crossing x = ``cut_x`` (mod Lx).

    Parameters
    ----------
    packing : Packing or Network
        A rigid network: a jammed or paper-convention packing, a lattice, any
        :class:`packings.networks.network.Network`.
    cut_x : float, optional
        The cut line, in ``[0, Lx)``; default 0 (the box edge), so that ``x`` is
        the stored x.

    Returns
    -------
    CutSystem

    Raises
    ------
    CutError
        If the line is not finite, lies outside ``[0, Lx)`` or crosses no contact.
    """
    net = as_network(packing)
    lx = float(net.box_length[0])
    cut_x = 0.0 if cut_x is None else float(cut_x)
    if not np.isfinite(cut_x):
        raise CutError(f"cut line x = {cut_x} is not finite")
    if not 0.0 <= cut_x < lx:
        # x and x + Lx are the same line, but the stored cut_x would say otherwise
        raise CutError(f"cut_x = {cut_x:g} (--cut-x) must lie in [0, {lx:.4g}), the box along x")
    x = cut_x + np.mod(net.position[:, 0] - cut_x, lx)
    dx = net.bond_vectors()[:, 0]
    if np.any(np.abs(dx) >= lx):
        raise CutError("a bond is longer than the box along x: the cut would cross it twice")
    # the bond crosses the line exactly when following it from i leaves [X, X + Lx)
    end = x[net.bond_i] + dx
    crosses = (end < cut_x) | (end >= cut_x + lx)
    cut = np.flatnonzero(crosses)
    if len(cut) == 0:
        raise CutError(f"the line x = {cut_x:g} crosses no bond (no contact): nothing to cut")
    return CutSystem(
        network=net,
        source=packing,
        cut_x=cut_x,
        x=x,
        particles=net.backbone,
        cut=cut,
        kept=np.flatnonzero(~crosses),
    )


cut_network = cut_packing
