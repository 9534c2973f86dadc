"""The jamming protocols: from random disks to an exact jamming point.

``generate`` (the entry point, :func:`generate_packing`) runs one of

* ``slp`` -- sequential linear programs that grow the disks to contact (HiGHS);
* ``soft`` -- harmonic soft disks compressed to a small overlap and decompressed to
  the jamming point by bisection (FIRE, compiled in ``_kernels``), then ``refine``;
* ``paper`` -- Pinson & Witten's LP protocol, as the paper describes it.

``lp`` wraps the HiGHS solver, ``refine`` takes a near-jammed packing onto the exact
jamming point of its contact network (Newton), and ``rejam`` takes a soft packing made
by another code to a nearby jamming point. Everything these modules run decides a
generated packing bit for bit: :func:`packings.provenance.protocol_fingerprint` hashes it.
"""

from .._support.lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "LPError": "lp",
        "MaxwellCountError": "generate",
        "generate_packing": "generate",
        "nearby_jamming_point": "rejam",
        "to_paper_convention": "generate",
    },
)
