"""Transfer analysis of the cut packing: free modes, the pessimistic basis, decay spectra.

The direct method, each step callable on its own::

    cut_packing          -- delete the contacts crossing x = X; CutSystem
    free_modes           -- orthonormal free modes (sparse LU + QR, or dense SVD)
    pessimistic_basis    -- the paper's basis, labels p, side intensities
    fit_decay, fit_line  -- finite modes, kappa_p, chi and kappa_0
    side_decay_rates     -- kappa_p from the side intensities alone
    transmission_spectrum-- basis-free decay rates from the end layers
    projection, projection_profile -- f_i and f(x)
    analyze_modes, modes_dataset   -- all of it, and the modes.nc dataset

The registries every layer above reads (:mod:`transfer.estimators`)::

    ANALYSES, Analysis             -- the analyses, what each needs, the spectra's methods
    SPECTRUM_METHODS, QUOTIENTS    -- the spectra's methods and quotients, in a study's order
    CHI_ESTIMATORS, Estimator      -- the chi estimators: names, display names, functions
    chi_estimates, chi_fit, P_FIT  -- chi by every estimator; the basis fit; its window

The strip argument::

    slice_strips, strip_relation, strip_spectrum -- strips, one strip's relation, the product
    layer_defaults       -- the end layer, shared layer and strip width a network implies
    strip_decay_rates, direct_decay_rates, decay_rates -- both methods as DecaySpectrum
    pair_decay_rates, compare_decay_rates, spectrum_dataset -- side by side, spectrum.nc
    lyapunov_spectrum, qr_positive -- Benettin's QR method on its own

Every spectrum is reported as decay rates kappa (1/length, descending) with the
paper's sign: kappa > 0 for modes that decay from left to right. (The paper calls them
Lyapunov-like exponents; the strip product computes them as Benettin's method computes
Lyapunov exponents, with the depth for time.)
"""

from packings._support.lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "ANALYSES": "estimators",
        "Analysis": "estimators",
        "CHI_ESTIMATORS": "estimators",
        "Estimator": "estimators",
        "P_FIT": "estimators",
        "SPECTRUM_METHODS": "estimators",
        "CutError": "cut",
        "CutSystem": "cut",
        "DecayFit": "fits",
        "DecaySpectrum": "decay",
        "END_LAYER": "spectrum",
        "FINITE_FLOOR": "fits",
        "FreeModeError": "free_modes",
        "FreeModes": "free_modes",
        "LineFit": "fits",
        "ModeAnalysis": "analysis",
        "PessimisticBasis": "basis",
        "ProjectionProfile": "projection",
        "QUOTIENTS": "estimators",
        "StripError": "strips",
        "StripSlicing": "strips",
        "StripSpectrum": "strips",
        "TransmissionSpectrum": "spectrum",
        "analyze_modes": "analysis",
        "chi_estimates": "estimators",
        "chi_fit": "estimators",
        "compare_decay_rates": "decay",
        "cut_network": "cut",
        "cut_packing": "cut",
        "decay_rates": "decay",
        "decay_spectra": "decay",
        "direct_decay_rates": "decay",
        "fit_decay": "fits",
        "fit_line": "fits",
        "fit_rank_slope": "fits",
        "free_modes": "free_modes",
        "longest_contact": "strips",
        "lyapunov_spectrum": "lyapunov",
        "modes_dataset": "analysis",
        "pair_decay_rates": "decay",
        "pessimistic_basis": "basis",
        "projection": "projection",
        "projection_profile": "projection",
        "qr_positive": "lyapunov",
        "rank_labels": "fits",
        "scaled_p_max": "fits",
        "side_decay_rates": "basis",
        "side_intensity": "basis",
        "slice_strips": "strips",
        "spectrum_dataset": "decay",
        "strip_decay_rates": "decay",
        "strip_relation": "strips",
        "strip_spectrum": "strips",
        "layer_defaults": "strips",
        "LayerDefaults": "strips",
        "translations": "free_modes",
        "transmission_spectrum": "spectrum",
        "require_rigid": "free_modes",
    },
)
