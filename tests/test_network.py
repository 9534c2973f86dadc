"""Networks: the file, the exact conversion from packings, counting, bad input."""

import dataclasses

import numpy as np
import pytest

from packings import (
    Network,
    NetworkError,
    check_rigid,
    generate_packing,
    kagome_cell,
    kagome_lattice,
    network_counts,
    network_from_packing,
    read_network,
    read_packing_or_network,
    write_network,
    write_packing,
)
from packings.networks.lattices import TWISTED
from transfer import FreeModeError, cut_packing, free_modes, strip_spectrum

EPS = np.finfo(float).eps


@pytest.fixture(scope="module")
def packing():
    return generate_packing(n=64, rng=0, call="pytest")


def test_packing_converts_exactly(packing):
    net = network_from_packing(packing)
    assert net.n_nodes == packing.n_particles and net.n_bonds == packing.n_contacts
    np.testing.assert_array_equal(net.backbone, packing.backbone)
    a = cut_packing(packing).compatibility(which="all").toarray()
    b = cut_packing(net).compatibility(which="all").toarray()
    # the shifts are the minimum images: the same matrix, bit for bit
    np.testing.assert_array_equal(a, b)
    # and every bond is a contact: length = sum of radii to the packing's gaps
    gap = (
        np.linalg.norm(net.bond_vectors(), axis=1)
        - net.radius[net.bond_i]
        - net.radius[net.bond_j]
    )
    assert np.abs(gap).max() < 1e-8


def test_network_file_round_trip(tmp_path, packing):
    net = kagome_lattice(TWISTED, width=4, rows=6, disorder=0.01, rng=3)
    path = write_network(net, tmp_path / "net.nc")
    back = read_network(path)
    for name in ("position", "box_length", "bond_i", "bond_j", "bond_shift"):
        np.testing.assert_array_equal(getattr(back, name), getattr(net, name))
    assert back.radius is None and back.attrs["kind"] == "kagome"
    assert isinstance(read_packing_or_network(path), Network)
    write_packing(packing, tmp_path / "p.nc")
    assert not isinstance(read_packing_or_network(tmp_path / "p.nc"), Network)


def test_long_bonds_are_exact_through_their_shift():
    # one cell across: every bond along the edge is longer than half the box
    # width (1/2 of 1 cell), where a minimum image would pick the wrong one
    net = kagome_lattice(TWISTED, width=1, rows=4)
    length = np.linalg.norm(net.bond_vectors(), axis=1)
    np.testing.assert_allclose(length, length[0], rtol=1e-14)
    assert network_counts(net).n_floppy == 0


def test_counts_of_lattices_and_packings(packing):
    c = network_counts(kagome_lattice(TWISTED, width=4, rows=6))
    # periodic kagome: 2N bonds on 2N degrees of freedom, rigid in a fixed box,
    # the two states of self-stress of q = 0
    assert (c.maxwell, c.n_floppy, c.n_self_stress) == (0, 0, 2)
    assert c.gap > 1e10
    p = network_counts(network_from_packing(packing))
    assert (p.maxwell, p.n_floppy, p.n_self_stress) == (1, 0, 1)  # jammed: Nc = 2M - 1


@pytest.mark.parametrize("dim", [2, 3])
def test_a_packings_network_counts_in_its_dimension(tmp_path, packings_by_kind, dim):
    """dM - Nc = d - 1 at the jamming point, rigid but for the d translations, one
    state of self-stress; the network file keeps the dimension."""
    packing = packings_by_kind("soft", "jammed", dim=dim)
    net = network_from_packing(packing)
    assert net.dim == dim and net.bond_shift.shape == (packing.n_contacts, dim)
    c = check_rigid(net)
    assert (c.n_dof, c.maxwell, c.n_floppy, c.n_self_stress) == (
        dim * packing.n_backbone,
        dim - 1,
        0,
        1,
    )
    back = read_network(write_network(net, tmp_path / "net.nc"))
    for name in ("position", "box_length", "bond_i", "bond_j", "bond_shift"):
        np.testing.assert_array_equal(getattr(back, name), getattr(net, name))


def test_floppy_network_is_refused():
    net = kagome_lattice(TWISTED, width=4, rows=6)
    keep = np.ones(net.n_bonds, dtype=bool)
    keep[[0, 7, 20]] = False  # dilute: three bonds fewer than a rigid lattice needs
    diluted = Network(
        position=net.position,
        box_length=net.box_length,
        bond_i=net.bond_i[keep],
        bond_j=net.bond_j[keep],
        bond_shift=net.bond_shift[keep],
    )
    with pytest.raises(NetworkError, match="floppy: 1 zero modes"):
        check_rigid(diluted)
    with pytest.raises(FreeModeError, match="floppy"):
        free_modes(cut_packing(diluted))
    with pytest.raises(FreeModeError, match="floppy"):
        strip_spectrum(cut_packing(diluted))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda n: dict(bond_j=np.where(np.arange(n.n_bonds) == 3, n.n_nodes, n.bond_j)),
            "missing",
        ),
        (
            lambda n: dict(
                bond_shift=n.bond_shift + np.array([[0, 3]]) * (np.arange(n.n_bonds) == 5)[:, None]
            ),
            "shift is inconsistent",
        ),
        (
            lambda n: dict(
                position=np.where(np.arange(n.n_nodes)[:, None] == 2, np.nan, n.position)
            ),
            "position of node 2 is not finite",
        ),
        (
            lambda n: dict(
                bond_i=np.concatenate([n.bond_i, n.bond_j[:1]]),
                bond_j=np.concatenate([n.bond_j, n.bond_i[:1]]),
                bond_shift=np.concatenate([n.bond_shift, -n.bond_shift[:1]]),
            ),
            "listed twice",
        ),
        (lambda n: dict(radius=np.full(n.n_nodes, 0.2)), "radii and bonds disagree"),
        (lambda n: dict(position=n.position + n.box_length), "outside the box"),
    ],
)
def test_bad_networks_are_one_line_errors(change, message):
    net = kagome_lattice(TWISTED, width=4, rows=6)
    fields = {f.name: getattr(net, f.name) for f in dataclasses.fields(Network)}
    fields.update(change(net))
    with pytest.raises(NetworkError, match=message) as info:
        Network(**fields)
    assert "\n" not in str(info.value)


def test_a_file_that_is_not_a_network(tmp_path, packing):
    write_packing(packing, tmp_path / "p.nc")
    with pytest.raises(NetworkError, match="missing variable 'bond_i'"):
        read_network(tmp_path / "p.nc")
    (tmp_path / "junk.nc").write_bytes(b"not netcdf")
    with pytest.raises(NetworkError, match="not a netCDF-4 file"):
        read_network(tmp_path / "junk.nc")


def test_bad_lattice_parameters():
    with pytest.raises(ValueError, match="rows must be even"):
        kagome_lattice(TWISTED, width=4, rows=5)
    with pytest.raises(ValueError, match="finite"):
        kagome_cell(np.nan, 0.1, 0.1)
    with pytest.raises(ValueError, match="disorder"):
        kagome_lattice(TWISTED, width=4, rows=6, disorder=0.5)


def test_imported_packing_strips_equal_direct(tmp_path):
    """A packing written as plain text by numpy and imported back: its network is
    the original's, and the two spectra agree as for the toolkit's own packings
    (to the direct method's rounding bound)."""
    from packings import import_packing
    from transfer import direct_decay_rates, strip_decay_rates

    p = generate_packing(n=128, rng=2, call="pytest")
    path = tmp_path / "p.csv"
    header = f"box: {float(p.box_length[0])!r} {float(p.box_length[1])!r}\nx,y,radius"
    np.savetxt(
        path, np.column_stack([p.position, p.radius]), fmt="%.17g", delimiter=",", header=header
    )
    q = import_packing(path).packing
    assert q.attrs["convention"] == "jammed" and q.n_contacts == p.n_contacts
    cut = cut_packing(q)
    strips, direct = strip_decay_rates(cut), direct_decay_rates(cut)
    assert strips.n_free_modes == direct.n_free_modes == cut.n_cut - 1
    assert strips.n_transmitting == direct.n_transmitting
    bound = np.maximum(direct.kappa_rounding, 1e-12)
    assert np.all(np.abs(strips.kappa - direct.kappa) <= bound)
