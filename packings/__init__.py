"""Marginally jammed 2D disk packings: generation, contacts, counting, the compatibility matrix.

The public surface::

    generate_packing, to_paper_convention
                       -- a jammed packing by the "slp", "soft" or "paper" protocol;
                          the same realisation with its weakest contact opened
    read_packing, write_packing, Packing, inspect_packing
    find_contacts, maxwell_count, ContactNetwork
    compatibility_matrix
    rigidity_report, self_stress
    mode_frequencies, single_bond_ipr, compression_scaling
                       -- the uncut packing's checks against the jamming literature
    plot_packing, plot_frequency_density, plot_single_bond_ipr, plot_compression_scaling
                       -- figures on matplotlib axes
    atomic_path, write_dataset, write_text
                       -- atomic output files (every file the toolkit writes)
"""

from ._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "CompressionScaling": "diagnostics",
        "ContactDetectionError": "contacts",
        "ContactNetwork": "contacts",
        "LPError": "lp",
        "MaxwellCountError": "generate",
        "Packing": "packing",
        "PackingFileError": "packing",
        "RigidityReport": "rigidity",
        "SingleBondIPR": "diagnostics",
        "SingularNetworkError": "rigidity",
        "atomic_path": "files",
        "compatibility_matrix": "compatibility",
        "compression_scaling": "diagnostics",
        "find_contacts": "contacts",
        "frequency_density": "diagnostics",
        "generate_packing": "generate",
        "inspect_packing": "inspect",
        "inverse_participation_ratio": "diagnostics",
        "maxwell_count": "contacts",
        "mode_frequencies": "diagnostics",
        "plot_compression_scaling": "diagnostics",
        "plot_frequency_density": "diagnostics",
        "plot_packing": "plot",
        "plot_single_bond_ipr": "diagnostics",
        "provenance": "provenance",
        "read_packing": "packing",
        "rigidity_report": "rigidity",
        "self_stress": "rigidity",
        "single_bond_ipr": "diagnostics",
        "to_paper_convention": "generate",
        "write_dataset": "files",
        "write_packing": "packing",
        "write_text": "files",
    },
)
