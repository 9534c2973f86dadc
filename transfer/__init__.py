"""Transfer analysis of the cut packing: free modes, the pessimistic basis, decay spectra.

The direct method (issue 3), each step callable on its own::

    cut_packing          -- delete the contacts crossing x = X; CutSystem
    zero_modes           -- orthonormal free modes (sparse LU + QR, or dense SVD)
    pessimistic_basis    -- the paper's basis, labels p, side intensities
    fit_decay, fit_line  -- finite modes, kappa_p, chi and kappa_0
    transmission_spectrum-- basis-free decay rates from the end layers
    projection, projection_profile -- f_i and f(x)
    analyze_modes, modes_dataset   -- all of it, and the modes.nc dataset

The strip argument (issue 4)::

    slice_strips, strip_relation, strip_spectrum -- strips, one strip's relation, the product
    strip_exponents, direct_exponents, spectrum_dataset -- both methods and spectrum.nc
    lyapunov_spectrum, qr_positive -- Benettin's QR method on its own
"""

from .analysis import ModeAnalysis, analyze_modes, chi_fit, modes_dataset
from .basis import PessimisticBasis, pessimistic_basis, side_intensity
from .cut import CutError, CutSystem, cut_packing
from .exponents import (
    Exponents,
    compare_exponents,
    direct_exponents,
    spectrum_dataset,
    strip_exponents,
)
from .fits import FINITE_FLOOR, DecayFit, LineFit, fit_decay, fit_line
from .lyapunov import lyapunov_spectrum, qr_positive
from .projection import ProjectionProfile, projection, projection_profile
from .spectrum import TransmissionSpectrum, transmission_spectrum
from .strips import (
    StripError,
    StripSlicing,
    StripSpectrum,
    longest_contact,
    slice_strips,
    strip_relation,
    strip_spectrum,
)
from .zero_modes import ZeroModeError, ZeroModes, translations, zero_modes

__all__ = [
    "FINITE_FLOOR",
    "CutError",
    "CutSystem",
    "DecayFit",
    "Exponents",
    "LineFit",
    "ModeAnalysis",
    "PessimisticBasis",
    "ProjectionProfile",
    "StripError",
    "StripSlicing",
    "StripSpectrum",
    "TransmissionSpectrum",
    "ZeroModeError",
    "ZeroModes",
    "analyze_modes",
    "chi_fit",
    "compare_exponents",
    "cut_packing",
    "direct_exponents",
    "fit_decay",
    "fit_line",
    "longest_contact",
    "lyapunov_spectrum",
    "modes_dataset",
    "pessimistic_basis",
    "projection",
    "projection_profile",
    "qr_positive",
    "side_intensity",
    "slice_strips",
    "spectrum_dataset",
    "strip_exponents",
    "strip_relation",
    "strip_spectrum",
    "translations",
    "transmission_spectrum",
    "zero_modes",
]
