"""Every analytic result a measurement is compared with (PHYSICS.md sections 3, 5 and 6).

The exact expressions are in :mod:`theory.symbolic` (sympy; never in a hot
path); the rest is numeric::

    projection_function, projection_midline, projection_midline_limit
                          -- f(x) of the paper, fast and to a few ulps for m <= 1e5
    midline_local_exponent, midline_secant_exponent -- d ln f(0) / d ln N
    elastic_coefficients, elastic_profile -- the paper's eq. (elasticProfile)
    elastic_rates, elastic_slope          -- the staircase, slope pi/(2W)
    strip_transmission                    -- finite elastic strip, stable for any kR
    signal_capacity, elastic_capacity, mode_capacity, precision_needed
                                          -- PHYSICS.md section 6
    fit_projection, compare_a_chi         -- a from a profile against chi W
    theory_table, format_theory_table, theory_table_csv, plot_theory
                                          -- the table and figure of ``transmissibility theory``
    load_reference_csv, write_reference_csv -- external reference data (format
                                             in theory.reference)
"""

from .capacity import elastic_capacity, mode_capacity, precision_needed, signal_capacity
from .compare import (
    AChiComparison,
    ProjectionFit,
    TheoryRow,
    compare_a_chi,
    fit_projection,
    format_theory_table,
    theory_table,
    theory_table_csv,
)
from .elastic import (
    StripTransmission,
    elastic_coefficients,
    elastic_profile,
    elastic_rates,
    elastic_slope,
    strip_transmission,
)
from .plot import plot_theory
from .projection import (
    A_PAPER,
    M_PAPER,
    midline_local_exponent,
    midline_secant_exponent,
    projection_function,
    projection_midline,
    projection_midline_limit,
)
from .reference import (
    MidlineData,
    ProfileData,
    ReferenceDataError,
    load_reference_csv,
    profile_data,
    write_reference_csv,
)

__all__ = [
    "A_PAPER",
    "M_PAPER",
    "AChiComparison",
    "MidlineData",
    "ProfileData",
    "ProjectionFit",
    "ReferenceDataError",
    "StripTransmission",
    "TheoryRow",
    "compare_a_chi",
    "elastic_capacity",
    "elastic_coefficients",
    "elastic_profile",
    "elastic_rates",
    "elastic_slope",
    "fit_projection",
    "format_theory_table",
    "load_reference_csv",
    "midline_local_exponent",
    "midline_secant_exponent",
    "mode_capacity",
    "plot_theory",
    "precision_needed",
    "profile_data",
    "projection_function",
    "projection_midline",
    "projection_midline_limit",
    "signal_capacity",
    "strip_transmission",
    "theory_table",
    "theory_table_csv",
    "write_reference_csv",
]
