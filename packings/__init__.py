"""Marginally jammed 2D disk packings: generation, contacts, counting, the compatibility matrix.

The public surface::

    generate_packing   -- a jammed packing by the "slp" or "paper" protocol
    read_packing, write_packing, Packing
    find_contacts, maxwell_count, ContactNetwork
    compatibility_matrix
    rigidity_report, self_stress
"""

from .compatibility import compatibility_matrix
from .contacts import ContactDetectionError, ContactNetwork, find_contacts, maxwell_count
from .generate import MaxwellCountError, generate_packing
from .lp import LPError
from .packing import Packing, PackingFileError, read_packing, write_dataset, write_packing
from .provenance import provenance
from .rigidity import RigidityReport, SingularNetworkError, rigidity_report, self_stress

__all__ = [
    "ContactDetectionError",
    "ContactNetwork",
    "LPError",
    "MaxwellCountError",
    "Packing",
    "PackingFileError",
    "RigidityReport",
    "SingularNetworkError",
    "compatibility_matrix",
    "find_contacts",
    "generate_packing",
    "maxwell_count",
    "provenance",
    "read_packing",
    "rigidity_report",
    "self_stress",
    "write_dataset",
    "write_packing",
]
