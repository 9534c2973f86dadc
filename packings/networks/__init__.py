"""Any central-force network: bonds between nodes, with periodic images.

``network`` is the model (:class:`Network`, its file, its counts and its rigidity
check; a packing's contact network is one); ``lattices`` builds Kane & Lubensky's
deformed kagome lattices. Every stage of the transfer analysis takes a network.
"""

from .._support.lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "KagomeCell": "lattices",
        "Network": "network",
        "NetworkError": "network",
        "TWISTED": "lattices",
        "check_rigid": "network",
        "kagome_cell": "lattices",
        "kagome_lattice": "lattices",
        "network_counts": "network",
        "network_from_packing": "network",
        "read_network": "network",
        "read_packing_or_network": "network",
        "write_network": "network",
    },
)
