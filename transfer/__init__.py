"""Transfer analysis of the cut packing: free modes, the pessimistic basis, decay spectra.

The direct method, each step callable on its own::

    cut_packing          -- delete the contacts crossing x = X; CutSystem
    zero_modes           -- orthonormal free modes (sparse LU + QR, or dense SVD)
    pessimistic_basis    -- the paper's basis, labels p, side intensities
    fit_decay, fit_line  -- finite modes, kappa_p, chi and kappa_0
    side_decay_rates     -- kappa_p from the side intensities alone
    transmission_spectrum-- basis-free decay rates from the end layers
    projection, projection_profile -- f_i and f(x)
    analyze_modes, modes_dataset   -- all of it, and the modes.nc dataset
    chi_estimates, fit_rank_slope  -- chi by every estimator

The strip argument::

    slice_strips, strip_relation, strip_spectrum -- strips, one strip's relation, the product
    strip_decay_rates, direct_decay_rates, decay_rates -- both methods as DecaySpectrum
    pair_decay_rates, compare_decay_rates, spectrum_dataset -- side by side, spectrum.nc
    lyapunov_spectrum, qr_positive -- Benettin's QR method on its own

Every spectrum is reported as decay rates kappa (1/length, descending) with the
paper's sign: kappa > 0 for modes that decay from left to right.
"""

from .analysis import (
    CHI_ESTIMATORS,
    ModeAnalysis,
    analyze_modes,
    chi_estimates,
    chi_fit,
    modes_dataset,
)
from .basis import PessimisticBasis, pessimistic_basis, side_decay_rates, side_intensity
from .cut import CutError, CutSystem, cut_packing
from .exponents import (
    DecaySpectrum,
    compare_decay_rates,
    decay_rates,
    decay_spectra,
    direct_decay_rates,
    pair_decay_rates,
    spectrum_dataset,
    strip_decay_rates,
)
from .fits import (
    FINITE_FLOOR,
    DecayFit,
    LineFit,
    fit_decay,
    fit_line,
    fit_rank_slope,
    rank_labels,
    scaled_p_max,
)
from .lyapunov import lyapunov_spectrum, qr_positive
from .projection import ProjectionProfile, projection, projection_profile
from .spectrum import END_LAYER, QUOTIENTS, TransmissionSpectrum, transmission_spectrum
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
    "CHI_ESTIMATORS",
    "END_LAYER",
    "FINITE_FLOOR",
    "QUOTIENTS",
    "CutError",
    "CutSystem",
    "DecayFit",
    "DecaySpectrum",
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
    "chi_estimates",
    "chi_fit",
    "compare_decay_rates",
    "cut_packing",
    "decay_rates",
    "decay_spectra",
    "direct_decay_rates",
    "fit_decay",
    "fit_line",
    "fit_rank_slope",
    "longest_contact",
    "lyapunov_spectrum",
    "modes_dataset",
    "pair_decay_rates",
    "pessimistic_basis",
    "projection",
    "projection_profile",
    "qr_positive",
    "rank_labels",
    "scaled_p_max",
    "side_decay_rates",
    "side_intensity",
    "slice_strips",
    "spectrum_dataset",
    "strip_decay_rates",
    "strip_relation",
    "strip_spectrum",
    "translations",
    "transmission_spectrum",
    "zero_modes",
]
