"""Marginally jammed packings of disks (2D) and spheres (3D): generation, contacts, counting, C.

The public surface::

    generate_packing, to_paper_convention
                       -- a jammed packing by the "slp", "soft" or "paper" protocol;
                          the same realisation with its weakest contact opened
    read_packing, write_packing, Packing, inspect_packing
    find_contacts, maxwell_count, ContactNetwork
    compatibility_matrix
    rigidity_report, self_stress
    bond_order         -- bond-orientational order (Q_6, psi_6): amorphous or crystallising
    mode_frequencies, single_bond_ipr, compression_scaling, diagnose_packing
                       -- the uncut packing's checks against the jamming literature
    plot_packing, plot_frequency_density, plot_single_bond_ipr, plot_compression_scaling
                       -- figures on matplotlib axes
    atomic_path, write_dataset, write_text
                       -- atomic output files (every file the toolkit writes)
    progress_bar       -- the one progress bar (stderr, only on a terminal)
    Network, read_network, write_network, network_from_packing, read_packing_or_network,
    network_counts, check_rigid
                       -- any central-force network (bonds with periodic images)
    kagome_cell, kagome_lattice, TWISTED
                       -- Kane & Lubensky's deformed kagome lattices
    import_packing     -- packings made by other codes (CSV, NumPy, XYZ, GSD, LAMMPS)
"""

from ._support.lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "CompressionScaling": "diagnostics",
        "ContactDetectionError": "contacts",
        "ContactNetwork": "contacts",
        "LPError": "protocols.lp",
        "MaxwellCountError": "protocols.generate",
        "Packing": "packing",
        "PackingFileError": "packing",
        "RigidityReport": "rigidity",
        "SingleBondIPR": "diagnostics",
        "SingularNetworkError": "rigidity",
        "ImportResult": "io.importing",
        "KagomeCell": "networks.lattices",
        "Network": "networks.network",
        "NetworkCounts": "networks.network",
        "NetworkError": "networks.network",
        "PackingImportError": "io.importing",
        "TWISTED": "networks.lattices",
        "atomic_path": "io.files",
        "check_rigid": "networks.network",
        "import_packing": "io.importing",
        "kagome_cell": "networks.lattices",
        "kagome_lattice": "networks.lattices",
        "network_counts": "networks.network",
        "network_from_packing": "networks.network",
        "read_network": "networks.network",
        "read_packing_or_network": "networks.network",
        "write_network": "networks.network",
        "bond_order": "structure",
        "compatibility_matrix": "compatibility",
        "compression_scaling": "diagnostics",
        "find_contacts": "contacts",
        "frequency_density": "diagnostics",
        "generate_packing": "protocols.generate",
        "inspect_packing": "inspect",
        "inverse_participation_ratio": "diagnostics",
        "maxwell_count": "contacts",
        "nearby_jamming_point": "protocols.rejam",
        "mode_frequencies": "diagnostics",
        "plot_compression_scaling": "diagnostics",
        "plot_frequency_density": "diagnostics",
        "plot_packing": "plot",
        "plot_single_bond_ipr": "diagnostics",
        "provenance": "provenance",
        "progress_bar": "_support.progress",
        "read_packing": "packing",
        "rigidity_report": "rigidity",
        "self_stress": "rigidity",
        "single_bond_ipr": "diagnostics",
        "diagnose_packing": "diagnostics",
        "Diagnosis": "diagnostics",
        "to_paper_convention": "protocols.generate",
        "write_dataset": "io.files",
        "write_packing": "packing",
        "write_text": "io.files",
    },
)
