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

The basis at a chosen precision (:mod:`transfer.precision`)::

    basis_fits, BasisFits -- the basis and its fits in double, in N digits, or "auto"
    extended_free_modes, ExtendedFreeModes -- the free modes refined to N digits

The registries every layer above reads (:mod:`transfer.estimators`)::

    ANALYSES, Analysis             -- the analyses, what each needs, the spectra's methods
    SPECTRUM_METHODS, QUOTIENTS    -- the spectra's methods and quotients, in a study's order
    CHI_ESTIMATORS, Estimator      -- the chi estimators: names, display names, functions
    chi_estimates, chi_fit, P_FIT  -- chi by every estimator; the basis fit; its window

Local cuts, a hole or a few bonds (:mod:`transfer.radial`, :mod:`transfer.local`)::

    cut_system, Strip, Hole, CutBonds -- one cut, three geometries (the strip is one)
    annuli, radial_profile, radial_spectrum -- f(r) and the rim-to-r transmission
    localised_basis, rim_harmonics     -- most localised modes first; their harmonic m
    annulus_counts                     -- free modes of annuli cut out on their own
    analyze_local, local_dataset       -- all of it, and the cut.nc dataset
    plot_local_cut, plot_radial_projection, plot_radial_spectrum, plot_localised_modes,
    plot_mode_decay, plot_annulus_counts -- their figures (:mod:`transfer.radial_plot`)

The strip argument::

    slice_strips, strip_relation, strip_spectrum -- strips, one strip's relation, the product
    layer_defaults       -- the end layer, shared layer and strip width a network implies
    strip_decay_rates, direct_decay_rates, decay_rates -- both methods as DecaySpectrum
    pair_decay_rates, compare_decay_rates, spectrum_dataset -- side by side, spectrum.nc
    lyapunov_spectrum, qr_positive -- Benettin's QR method on its own

The deep limit (:mod:`transfer.channels`, :mod:`transfer.rate_density`)::

    channel_profile, ChannelProfile -- free modes carried across every layer; the
                                       channels that reach both faces; Maxwell counts
    plot_trapped_modes   -- the modes each face traps against the depth
    lyapunov_rates       -- a long strip's Lyapunov exponents (interior local rates)
    rate_density, rate_counting, RateDensity -- g(kappa) per unit width over an ensemble

The law of decay around a hole (:mod:`transfer.decay_laws`)::

    fit_decay_laws, DecayLaws, LawFit -- exponential or power law in r, and the verdict
    P_ACCEPT             -- the p-value at or above which a law describes the data
    local_exponents, LocalExponents   -- running -d ln y/d r and -d ln y/d ln r
    default_fit_range    -- past the rim's layers, short of the box's far field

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
        "ChannelProfile": "channels",
        "plot_trapped_modes": "plot",
        "channel_profile": "channels",
        "RateDensity": "rate_density",
        "lyapunov_rates": "rate_density",
        "rate_counting": "rate_density",
        "rate_density": "rate_density",
        "Analysis": "estimators",
        "CHI_ESTIMATORS": "estimators",
        "Estimator": "estimators",
        "P_ACCEPT": "decay_laws",
        "P_FIT": "estimators",
        "SPECTRUM_METHODS": "estimators",
        "CutBonds": "cut",
        "CutError": "cut",
        "CutSystem": "cut",
        "GEOMETRIES": "cut",
        "Hole": "cut",
        "Strip": "cut",
        "cut_system": "cut",
        "ANNULUS_WIDTH": "radial",
        "AnnulusCounts": "radial",
        "LocalisedBasis": "radial",
        "RadialProfile": "radial",
        "RadialSpectrum": "radial",
        "annuli": "radial",
        "annulus_counts": "radial",
        "localised_basis": "radial",
        "radial_profile": "radial",
        "radial_spectrum": "radial",
        "rim_harmonics": "radial",
        "COUNT_WIDTH": "local",
        "LocalAnalysis": "local",
        "analyze_local": "local",
        "local_dataset": "local",
        "plot_annulus_counts": "radial_plot",
        "plot_local_cut": "radial_plot",
        "plot_localised_modes": "radial_plot",
        "plot_mode_decay": "radial_plot",
        "plot_radial_projection": "radial_plot",
        "plot_radial_spectrum": "radial_plot",
        "DecayFit": "fits",
        "DecayLaws": "decay_laws",
        "DecaySpectrum": "decay",
        "END_LAYER": "spectrum",
        "FINITE_FLOOR": "fits",
        "BasisFits": "precision",
        "ExtendedFreeModes": "extended_modes",
        "basis_fits": "precision",
        "extended_free_modes": "extended_modes",
        "FreeModeError": "free_modes",
        "FreeModes": "free_modes",
        "LawFit": "decay_laws",
        "LineFit": "fits",
        "LocalExponents": "decay_laws",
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
        "default_fit_range": "decay_laws",
        "direct_decay_rates": "decay",
        "fit_decay": "fits",
        "fit_decay_laws": "decay_laws",
        "fit_line": "fits",
        "fit_rank_slope": "fits",
        "free_modes": "free_modes",
        "local_exponents": "decay_laws",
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
