"""Marginally jammed 2D disk packings: generation, contacts, counting, the compatibility matrix.

The public surface::

    generate_packing   -- a jammed packing by the "slp" or "paper" protocol
    read_packing, write_packing, Packing
    find_contacts, maxwell_count, ContactNetwork
    compatibility_matrix
    rigidity_report, self_stress
    mode_frequencies, single_bond_ipr, compression_scaling, plot_diagnostics
                       -- the uncut packing's checks against the jamming literature
"""

from .compatibility import compatibility_matrix
from .contacts import ContactDetectionError, ContactNetwork, find_contacts, maxwell_count
from .diagnostics import (
    CompressionScaling,
    SingleBondIPR,
    compression_scaling,
    frequency_density,
    inverse_participation_ratio,
    mode_frequencies,
    plot_diagnostics,
    single_bond_ipr,
)
from .generate import MaxwellCountError, generate_packing
from .lp import LPError
from .packing import Packing, PackingFileError, read_packing, write_dataset, write_packing
from .provenance import provenance
from .rigidity import RigidityReport, SingularNetworkError, rigidity_report, self_stress

__all__ = [
    "CompressionScaling",
    "ContactDetectionError",
    "ContactNetwork",
    "LPError",
    "MaxwellCountError",
    "Packing",
    "PackingFileError",
    "RigidityReport",
    "SingleBondIPR",
    "SingularNetworkError",
    "compatibility_matrix",
    "compression_scaling",
    "find_contacts",
    "frequency_density",
    "generate_packing",
    "inverse_participation_ratio",
    "maxwell_count",
    "mode_frequencies",
    "plot_diagnostics",
    "provenance",
    "read_packing",
    "rigidity_report",
    "self_stress",
    "single_bond_ipr",
    "write_dataset",
    "write_packing",
]
