"""Central-force networks: nodes, a periodic box and bonds with explicit periodic images.

Everything after contact detection (the cut, the free modes, the pessimistic
basis, the transmission spectrum, the strip product) needs only node positions,
a periodic box and a list of bonds. A :class:`Network` holds exactly that. Each
bond carries the integer periodic image of its second node, ``bond_shift``, so
that its vector is

    ``position[j] + bond_shift * box_length - position[i]``

exactly: bonds longer than half the box and lattices of any size need no
minimum-image guess. A disk packing converts to a network exactly
(:func:`network_from_packing`: the shifts are the minimum images, which are
unambiguous for contacts shorter than half the box); lattices come from
:mod:`packings.networks.lattices`, networks made elsewhere from a network file.

The network file (netCDF-4, ``engine="h5netcdf"``) has dims ``node``, ``dim``
and ``bond``; variables ``position(node, dim)``, ``box_length(dim)``,
``bond_i(bond)``, ``bond_j(bond)``, ``bond_shift(bond, dim)`` and, optionally,
``radius(node)``; attrs say what it is (``kind``) and where it came from.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._support.validation import (
    check_box,
    check_finite,
    check_indices,
    check_inside,
    check_listed_once,
    check_radii,
    require_variables,
)
from ..geometry import vector_length
from ..io.files import file_kind, read_file_dataset, write_dataset

__all__ = [
    "Network",
    "NetworkCounts",
    "NetworkError",
    "as_network",
    "check_rigid",
    "network_counts",
    "network_from_packing",
    "read_network",
    "read_packing_or_network",
    "write_network",
]

# a radius and a bond disagree when the bond's length differs from the sum of
# the radii by more than this (packing contacts sit at gaps of ~1e-12)
_RADIUS_BOND_TOL = 1e-8
# a shifted bond is "inconsistent" when it is longer than this many times the
# median bond (a wrong image puts a box length into it)
_SHIFT_RATIO = 10.0


class NetworkError(ValueError):
    """A network (or network file) is invalid; the message names the problem."""


@dataclass
class Network:
    """A central-force network in a periodic box.

    Attributes
    ----------
    position : ndarray, shape (N, d)
        Node positions, wrapped into ``[0, box_length)``; d = 2 or 3.
    box_length : ndarray, shape (d,)
        Periodic box sides (x is the depth, y (and z) the width of the cut system).
    bond_i, bond_j : ndarray of int64, shape (B,)
        Bond end points.
    bond_shift : ndarray of int64, shape (B, d)
        Periodic image of ``bond_j`` seen from ``bond_i``.
    radius : ndarray, shape (N,), optional
        Disk radii, when the network is a packing's contact network.
    attrs : dict
        ``kind`` (``"packing"``, ``"kagome"``, ...), parameters and provenance.
    """

    position: np.ndarray
    box_length: np.ndarray
    bond_i: np.ndarray
    bond_j: np.ndarray
    bond_shift: np.ndarray
    radius: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)

    def __post_init__(self):
        self.position = np.asarray(self.position, dtype=float)
        self.box_length = np.asarray(self.box_length, dtype=float)
        self.bond_i = np.asarray(self.bond_i, dtype=np.int64)
        self.bond_j = np.asarray(self.bond_j, dtype=np.int64)
        dim = self.position.shape[1] if self.position.ndim == 2 else 2
        self.bond_shift = np.asarray(self.bond_shift, dtype=np.int64).reshape(-1, dim)
        if self.radius is not None:
            self.radius = np.asarray(self.radius, dtype=float)
        _validate(self, "network")

    @property
    def n_nodes(self) -> int:
        return len(self.position)

    @property
    def dim(self) -> int:
        """d: 2 or 3."""
        return int(self.position.shape[1])

    @property
    def n_bonds(self) -> int:
        return len(self.bond_i)

    @property
    def backbone(self) -> np.ndarray:
        """Nodes with at least one bond (the degrees of freedom), shape (M,).

        Bond-free nodes (a packing's rattlers) carry no constraint and are left out.
        """
        has = np.zeros(self.n_nodes, dtype=bool)
        has[self.bond_i] = has[self.bond_j] = True
        return np.flatnonzero(has)

    @property
    def n_backbone(self) -> int:
        return len(self.backbone)

    def bond_vectors(self, bonds: np.ndarray | None = None) -> np.ndarray:
        """Exact vectors from ``bond_i`` to the image of ``bond_j``, shape (B, d)."""
        b = slice(None) if bonds is None else np.asarray(bonds)
        return (
            self.position[self.bond_j[b]]
            + self.bond_shift[b] * self.box_length
            - self.position[self.bond_i[b]]
        )

    def compatibility(
        self,
        bonds: np.ndarray | None = None,
        *,
        particles: np.ndarray | None = None,
        com_rows: bool = False,
    ):
        """Compatibility matrix of (a subset of) the bonds.

        Parameters
        ----------
        bonds : ndarray of int, shape (B',), optional
            Rows, in this order (default: every bond).
        particles : ndarray of int, shape (M,), optional
            Column order (default: :attr:`backbone`).
        com_rows : bool
            Append the two centre-of-mass rows.

        Returns
        -------
        scipy.sparse.csr_matrix, shape (B' [+ 2], 2 M)
        """
        from ..compatibility import compatibility_matrix

        b = np.arange(self.n_bonds) if bonds is None else np.asarray(bonds, dtype=np.int64)
        return compatibility_matrix(
            self.position,
            self.box_length,
            self.bond_i[b],
            self.bond_j[b],
            shift=self.bond_shift[b],
            particles=self.backbone if particles is None else particles,
            com_rows=com_rows,
        )

    def to_dataset(self):
        """The network as an ``xarray.Dataset`` in the network-file schema."""
        import xarray as xr

        data = {
            "position": (("node", "dim"), self.position),
            "box_length": (("dim",), self.box_length),
            "bond_i": (("bond",), self.bond_i),
            "bond_j": (("bond",), self.bond_j),
            "bond_shift": (("bond", "dim"), self.bond_shift),
        }
        if self.radius is not None:
            data["radius"] = (("node",), self.radius)
        ds = xr.Dataset(data, coords={"dim": list("xyz"[: self.dim])})
        ds["position"].attrs = {"long_name": "node position", "units": "length"}
        ds["box_length"].attrs = {"long_name": "periodic box side", "units": "length"}
        ds["bond_i"].attrs = {"long_name": "first node of a bond"}
        ds["bond_j"].attrs = {"long_name": "second node of a bond"}
        ds["bond_shift"].attrs = {
            "long_name": "periodic image of bond_j: vector = r_j + shift * box - r_i"
        }
        if self.radius is not None:
            ds["radius"].attrs = {"long_name": "disk radius", "units": "length"}
        ds.attrs = {
            "schema": "transmissibility network",
            **{
                k: (int(v) if isinstance(v, bool | np.bool_) else v) for k, v in self.attrs.items()
            },
        }
        return ds

    @classmethod
    def from_dataset(cls, ds, *, source: str = "dataset") -> Network:
        """Validate a dataset in the network-file schema and build a Network."""
        required = {
            "position": ("node", "dim"),
            "box_length": ("dim",),
            "bond_i": ("bond",),
            "bond_j": ("bond",),
            "bond_shift": ("bond", "dim"),
        }

        def fail(message: str):
            raise NetworkError(f"{source}: {message}")

        require_variables(ds, required, fail, accepted=("network",))
        if not np.issubdtype(ds["bond_shift"].dtype, np.integer):
            fail(f"bond shifts must be integers, got {ds['bond_shift'].dtype}")
        check_indices(
            ds["bond_i"].values,
            ds["bond_j"].values,
            ds.sizes["node"],
            fail,
            what="bond",
            item="node",
        )
        radius = ds["radius"].values if "radius" in ds else None
        try:
            return cls(
                position=ds["position"].values,
                box_length=ds["box_length"].values,
                bond_i=ds["bond_i"].values,
                bond_j=ds["bond_j"].values,
                bond_shift=ds["bond_shift"].values,
                radius=radius,
                attrs={k: v for k, v in ds.attrs.items() if k != "schema"},
            )
        except NetworkError as exc:
            raise NetworkError(str(exc).replace("network:", f"{source}:", 1)) from None


def _node(k: int) -> str:
    return f"node {k}"


def _validate(net: Network, source: str) -> None:
    def fail(msg: str):
        raise NetworkError(f"{source}: {msg}")

    pos, box = net.position, net.box_length
    if pos.ndim != 2 or pos.shape[1] not in (2, 3):
        fail(f"positions must have shape (N, 2) or (N, 3), got {pos.shape}")
    if box.shape != (pos.shape[1],):
        fail(f"box_length must have shape ({pos.shape[1]},), got {box.shape}")
    check_box(box, fail)
    check_finite("position", pos, fail, _node)
    check_inside(pos, box, fail, _node)
    n, i, j = len(pos), net.bond_i, net.bond_j
    if not (len(i) == len(j) == len(net.bond_shift)):
        fail("bond_i, bond_j and bond_shift have different lengths")
    if len(i) == 0:
        fail("the network has no bonds")
    check_indices(i, j, n, fail, what="bond", item="node")
    self_bond = (i == j) & np.all(net.bond_shift == 0, axis=1)
    if self_bond.any():
        fail(f"bond {int(np.flatnonzero(self_bond)[0])} joins a node to itself")
    # a bond listed twice, in either direction (i, j, s) ~ (j, i, -s)
    flip = i > j
    key = np.stack(
        [
            np.where(flip, j, i),
            np.where(flip, i, j),
            *(
                np.where(flip, -net.bond_shift[:, c], net.bond_shift[:, c])
                for c in range(pos.shape[1])
            ),
        ],
        axis=1,
    )
    check_listed_once(key, fail, what="bond")
    vec = net.bond_vectors()
    length = vector_length(vec)
    if np.any(length == 0):
        fail(f"bond {int(np.argmin(length))} has zero length: its direction is undefined")
    med = float(np.median(length))
    if length.max() > _SHIFT_RATIO * med:
        k = int(np.argmax(length))
        fail(
            f"bond {k} ({i[k]}, {j[k]}) with shift {net.bond_shift[k].tolist()} is "
            f"{length[k]:.4g} long against a median bond of {med:.4g}: its shift is "
            "inconsistent with the positions"
        )
    if net.radius is not None:
        r = net.radius
        if r.shape != (n,):
            fail(f"radius must have shape ({n},), got {r.shape}")
        check_radii(r, fail, _node)
        gap = length - r[i] - r[j]
        k = int(np.argmax(np.abs(gap)))
        if abs(gap[k]) > _RADIUS_BOND_TOL:
            fail(
                f"radii and bonds disagree: bond {k} ({i[k]}, {j[k]}) has surface gap "
                f"{gap[k]:.3g}, not a contact"
            )


@dataclass(frozen=True)
class NetworkCounts:
    """Maxwell counting of a network before the cut.

    Attributes
    ----------
    n_dof : int
        dM (M nodes with bonds, d = 2 or 3).
    n_bonds : int
    maxwell : int
        ``dM - B``: floppy modes minus states of self-stress.
    n_floppy : int or None
        Zero modes of C beyond the d uniform translations (None: not computed).
    n_self_stress : int or None
        ``B - rank C``.
    gap : float
        Ratio of the smallest non-zero to the largest zero singular value of C.
    """

    n_dof: int
    n_bonds: int
    maxwell: int
    n_floppy: int | None
    n_self_stress: int | None
    gap: float


def network_counts(net: Network, *, dense_limit: int = 6000) -> NetworkCounts:
    """Maxwell count, floppy modes and states of self-stress of the uncut network.

    The rank of C comes from a dense SVD up to ``dense_limit`` degrees of
    freedom (read off at the singular-value gap); above it only the Maxwell
    count is returned and the floppiness check falls to the strip sweep, which
    refuses end layers with more free modes than cut bonds.

    Parameters
    ----------
    net : Network
    dense_limit : int
        Largest dM for the SVD.

    Returns
    -------
    NetworkCounts
    """
    import scipy.linalg as la

    from ..rigidity import _numerical_rank

    m2 = net.dim * net.n_backbone
    nb = net.n_bonds
    if m2 > dense_limit:
        return NetworkCounts(m2, nb, m2 - nb, None, None, float("nan"))
    s = la.svdvals(net.compatibility().toarray())
    rank, kept, dropped, floor = _numerical_rank(s, (nb, m2))
    gap = kept / max(dropped, floor)
    return NetworkCounts(m2, nb, m2 - nb, m2 - rank - net.dim, nb - rank, gap)


def check_rigid(net: Network, *, dense_limit: int = 6000) -> NetworkCounts:
    """:func:`network_counts`, refusing a network floppy beyond the translations.

    Parameters
    ----------
    net : Network
    dense_limit : int
        Largest dM for the SVD (above it nothing is refused here).

    Returns
    -------
    NetworkCounts

    Raises
    ------
    NetworkError
        If C has zero modes besides the d uniform translations.
    """
    counts = network_counts(net, dense_limit=dense_limit)
    if counts.n_floppy:
        raise NetworkError(
            f"the network is floppy: {counts.n_floppy} zero modes besides the {net.dim} "
            f"translations (dM = {counts.n_dof}, {counts.n_bonds} bonds, "
            f"{counts.n_self_stress} states of self-stress); a cut system of it has no "
            "well-defined free modes"
        )
    return counts


def network_from_packing(packing) -> Network:
    """The contact network of a packing, exactly (shifts are the minimum images).

    Parameters
    ----------
    packing : Packing

    Returns
    -------
    Network
        Same nodes (rattlers become bond-free nodes), bonds = backbone contacts,
        ``radius`` and the packing's attrs kept, ``kind = "packing"``.
    """
    d = packing.position[packing.contact_j] - packing.position[packing.contact_i]
    shift = -np.round(d / packing.box_length).astype(np.int64)
    return Network(
        position=packing.position.copy(),
        box_length=packing.box_length.copy(),
        bond_i=packing.contact_i.copy(),
        bond_j=packing.contact_j.copy(),
        bond_shift=shift,
        radius=packing.radius.copy(),
        attrs={**packing.attrs, "kind": "packing"},
    )


def as_network(obj) -> Network:
    """A :class:`Network` from a Network (returned as is) or a Packing.

    Parameters
    ----------
    obj : Network or Packing

    Returns
    -------
    Network
    """
    if isinstance(obj, Network):
        return obj
    if hasattr(obj, "contact_i") and hasattr(obj, "radius"):
        return network_from_packing(obj)
    raise TypeError(f"expected a Network or a Packing, got {type(obj).__name__}")


def write_network(net: Network, path: str | os.PathLike) -> Path:
    """Write a network file atomically (netCDF-4 through h5netcdf).

    Parameters
    ----------
    net : Network
    path : path-like

    Returns
    -------
    Path
    """
    return write_dataset(net.to_dataset(), path)


def read_network(path: str | os.PathLike) -> Network:
    """Read and validate a network file.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    Network

    Raises
    ------
    NetworkError
        With a one-line message naming the problem.
    """
    ds = read_file_dataset(path, NetworkError)
    return Network.from_dataset(ds, source=str(path))


def read_packing_or_network(path: str | os.PathLike):
    """Read a packing file or a network file, whichever ``path`` is.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    Packing or Network

    Raises
    ------
    NetworkError or PackingFileError
        With a one-line message naming the problem.
    """
    from ..packing import _REQUIRED, Packing, PackingFileError

    ds = read_file_dataset(path, PackingFileError)
    if file_kind(ds) == "network":
        return Network.from_dataset(ds, source=str(path))

    def fail(message: str):
        raise PackingFileError(f"{path}: {message}")

    # a file of another kind is named as what it is, before the packing schema is checked
    require_variables(ds, _REQUIRED, fail, accepted=("packing", "network"))
    return Packing.from_dataset(ds, source=str(path))
