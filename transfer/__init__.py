"""Transfer analysis of the cut packing: free modes, the pessimistic basis, decay spectra.

The direct method (issue 3), each step callable on its own::

    cut_packing          -- delete the contacts crossing x = X; CutSystem
    zero_modes           -- orthonormal free modes (sparse LU + QR, or dense SVD)
    pessimistic_basis    -- the paper's basis, labels p, side intensities
    fit_decay, fit_line  -- finite modes, kappa_p, chi and kappa_0
    transmission_spectrum-- basis-free decay rates from the end layers
    projection, projection_profile -- f_i and f(x)
    analyze_modes, modes_dataset   -- all of it, and the modes.nc dataset
"""

from .analysis import ModeAnalysis, analyze_modes, chi_fit, modes_dataset
from .basis import PessimisticBasis, pessimistic_basis, side_intensity
from .cut import CutError, CutSystem, cut_packing
from .fits import FINITE_FLOOR, DecayFit, LineFit, fit_decay, fit_line
from .projection import ProjectionProfile, projection, projection_profile
from .spectrum import TransmissionSpectrum, transmission_spectrum
from .zero_modes import ZeroModeError, ZeroModes, translations, zero_modes

__all__ = [
    "FINITE_FLOOR",
    "CutError",
    "CutSystem",
    "DecayFit",
    "LineFit",
    "ModeAnalysis",
    "PessimisticBasis",
    "ProjectionProfile",
    "TransmissionSpectrum",
    "ZeroModeError",
    "ZeroModes",
    "analyze_modes",
    "chi_fit",
    "cut_packing",
    "fit_decay",
    "fit_line",
    "modes_dataset",
    "pessimistic_basis",
    "projection",
    "projection_profile",
    "side_intensity",
    "translations",
    "transmission_spectrum",
    "zero_modes",
]
