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

from .compatibility import compatibility_matrix
from .contacts import ContactDetectionError, ContactNetwork, find_contacts, maxwell_count
from .diagnostics import (
    CompressionScaling,
    SingleBondIPR,
    compression_scaling,
    frequency_density,
    inverse_participation_ratio,
    mode_frequencies,
    plot_compression_scaling,
    plot_frequency_density,
    plot_single_bond_ipr,
    single_bond_ipr,
)
from .files import atomic_path, write_dataset, write_text
from .generate import MaxwellCountError, generate_packing, to_paper_convention
from .inspect import inspect_packing
from .lp import LPError
from .packing import Packing, PackingFileError, read_packing, write_packing
from .plot import plot_packing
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
    "atomic_path",
    "compatibility_matrix",
    "compression_scaling",
    "find_contacts",
    "frequency_density",
    "generate_packing",
    "inspect_packing",
    "inverse_participation_ratio",
    "maxwell_count",
    "mode_frequencies",
    "plot_compression_scaling",
    "plot_frequency_density",
    "plot_packing",
    "plot_single_bond_ipr",
    "provenance",
    "read_packing",
    "rigidity_report",
    "self_stress",
    "single_bond_ipr",
    "to_paper_convention",
    "write_dataset",
    "write_packing",
    "write_text",
]
