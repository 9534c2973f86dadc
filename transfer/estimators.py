"""The registries of the analyses and of the chi estimators: one table each, read by all.

:data:`ANALYSES` names every analysis of the direct method and the strips (the keys of a
study spec's ``[analyses]`` table), what each needs and, for the spectra, its method.
:data:`CHI_ESTIMATORS` names every estimator of chi: its name (the value of a study's
``estimator`` coordinate), its display name (figures, mathtext allowed), a one-line
description (tables, the store's attributes), the analysis it needs, and the function
that computes it from a :class:`~transfer.ModeAnalysis` (what it reads of one:
:class:`AnalysisResults`). :func:`chi_estimates`, the study's tasks and store,
``chi_table.md`` and the figures all read these tables, so an estimator is added by one
function and one entry::

    def _fit_window3(res: ModeAnalysis) -> LineFit | None:
        return chi_fit(res.basis.p, res.decay, p_max=3)

    CHI_ESTIMATORS["fit_window3"] = Estimator(
        label=r"basis fit, $|p| \\leq 3$",
        description="least-squares kappa_p of the pessimistic basis, |p| <= 3",
        needs="basis",
        compute=_fit_window3,
    )

The order of the entries is the order of a study's ``estimator`` coordinate; the spectrum
analyses' order, direct then strips, is that of its ``spectrum`` coordinate
(:data:`SPECTRUM_METHODS`). Both orders are those of the stores written so far: append,
never reorder.

The constants several modules of :mod:`transfer` share live here too (:data:`QUOTIENTS`,
:data:`SPECTRUM_METHODS`), and this module imports no module of the analyses, so that
every one of them can read the registry.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from packings.regression import P_FIT

from .fits import DecayFit, LineFit, fit_line, fit_rank_slope, scaled_p_max

if TYPE_CHECKING:  # annotations only (neither module imports this one: no circle)
    from .basis import PessimisticBasis
    from .free_modes import FreeModes
    from .precision import BasisFits

__all__ = [
    "ANALYSES",
    "CHI_ESTIMATORS",
    "P_FIT",
    "QUOTIENTS",
    "SPECTRUM_METHODS",
    "Analysis",
    "AnalysisResults",
    "Estimator",
    "chi_estimates",
    "chi_fit",
    "spectrum_analysis",
]


@dataclass(frozen=True)
class Analysis:
    """One analysis: what it computes, what it needs, and for a spectrum its method.

    Attributes
    ----------
    description : str
        One line: what it computes.
    needs : tuple of str
        The analyses it needs (keys of :data:`ANALYSES`).
    method : str or None
        A spectrum's method (``"direct"`` or ``"strips"``, one of
        :data:`SPECTRUM_METHODS`); None for the others.
    label : str
        A spectrum's display name (figures); empty for the others.
    geometry : str
        The cut it analyses (a kind of :data:`transfer.cut.GEOMETRIES`): ``"strip"``,
        ``"hole"`` or ``"bonds"``.
    """

    description: str
    needs: tuple[str, ...] = ()
    method: str | None = None
    label: str = ""
    geometry: str = "strip"


ANALYSES = {
    "basis": Analysis("the pessimistic basis, its decay fits, chi"),
    "projection": Analysis("the projection function f(x) and f(0)"),
    "direct_spectrum": Analysis(
        "the transmission spectrum of the whole-system free modes",
        method="direct",
        label="transmission spectrum",
    ),
    "strips": Analysis("the strip product", method="strips", label="strip spectrum"),
    "comparison": Analysis(
        "strips against direct, per realisation", needs=("direct_spectrum", "strips")
    ),
    "hole": Analysis(
        "free modes about a circular hole: f(r), the radial spectrum, the localised basis, "
        "annulus counts",
        geometry="hole",
    ),
    "cut_bonds": Analysis(
        "free modes about a few cut bonds: f(r) and the most localised mode against r",
        geometry="bonds",
    ),
    "channels": Analysis(
        "the deep limit: the free modes that reach both faces (channels), the modes each "
        "face traps against depth with the Maxwell walk's bound, the layer quotient's rates "
        "and Lyapunov rates"
    ),
    "basis_extended": Analysis(
        "the pessimistic basis again in extended precision (digits chosen and checked), "
        "its decay fits"
    ),
}
# the spectrum methods in the registry's order: a study's spectrum coordinate
SPECTRUM_METHODS = tuple(a.method for a in ANALYSES.values() if a.method)
# What a spectrum's end relation is taken modulo (transfer.spectrum): the translations
# of the whole (the convention), or also every mode that vanishes on a face. Its order
# is a study's quotient coordinate.
QUOTIENTS = ("translations", "finite")


def spectrum_analysis(method: str) -> str:
    """The analysis that computes the spectrum of ``method`` (``"direct"`` or ``"strips"``).

    Parameters
    ----------
    method : str
        A spectrum method, one of :data:`SPECTRUM_METHODS`.

    Returns
    -------
    str
        Its key in :data:`ANALYSES`.

    Raises
    ------
    ValueError
        For an unknown method.
    """
    for name, analysis in ANALYSES.items():
        if analysis.method == method:
            return name
    raise ValueError(f"unknown spectrum method {method!r}; choose from {SPECTRUM_METHODS}")


class AnalysisResults(Protocol):
    """What an estimator reads of an analysis; :class:`~transfer.ModeAnalysis` is one.

    The registry names the part of the results it needs rather than the class that
    holds them, so that it imports nothing of the analysis that reads it.
    """

    @property
    def basis(self) -> PessimisticBasis | None:
        """The pessimistic basis (None when skipped)."""

    @property
    def decay(self) -> DecayFit | None:
        """The basis's decay fits (None when skipped)."""

    @property
    def free(self) -> FreeModes | None:
        """The cut system's free modes (None when no analysis needed them)."""

    @property
    def kappa_side(self) -> np.ndarray | None:
        """The basis's decay rates from the side intensities (None without the basis)."""

    @property
    def extended(self) -> BasisFits | None:
        """The basis again in extended precision (None when skipped)."""

    @property
    def kappa_side_extended(self) -> np.ndarray | None:
        """Its side-intensity rates (None without it)."""

    @property
    def analyses(self) -> frozenset[str]:
        """The analyses whose results are held (keys of :data:`ANALYSES`)."""

    def decay_rates(self, method: str, quotient: str = "translations") -> np.ndarray | None:
        """The trusted decay rates of one spectrum, or None if it was not computed."""


@dataclass(frozen=True)
class Estimator:
    """One estimator of chi: how it is shown, what it needs, and the function computing it.

    Its name is its key in :data:`CHI_ESTIMATORS` (a study's ``estimator`` coordinate).

    Attributes
    ----------
    label : str
        Display name in figures and tables (mathtext allowed).
    description : str
        One line, plain text: what it fits over which window.
    needs : str
        The analysis whose results it reads (a key of :data:`ANALYSES`).
    compute : callable
        ``compute(res: AnalysisResults) -> LineFit | None``: the line ``kappa = chi p +
        kappa_0`` (None with too few modes in its window). It is called only when
        :meth:`available` says its input was computed.
    quotient : str or None
        For an estimator on a spectrum: the quotient of the spectrum it reads
        (:data:`transfer.QUOTIENTS`); None for the others.
    """

    label: str
    description: str
    needs: str
    compute: Callable[[AnalysisResults], LineFit | None]
    quotient: str | None = None

    def __post_init__(self):
        if self.needs not in ANALYSES:
            raise ValueError(
                f"an estimator needs one of the analyses {', '.join(ANALYSES)}, not {self.needs!r}"
            )
        on_spectrum = ANALYSES[self.needs].method is not None
        if on_spectrum != (self.quotient is not None):
            what = "names the quotient of its spectrum" if on_spectrum else "takes no quotient"
            raise ValueError(f"an estimator on {self.needs!r} {what}")

    def available(self, res: AnalysisResults) -> bool:
        """Whether ``res`` holds what this estimator reads.

        Parameters
        ----------
        res : AnalysisResults

        Returns
        -------
        bool
        """
        method = ANALYSES[self.needs].method
        if method is not None:
            return res.decay_rates(method, self.quotient) is not None
        return self.needs in res.analyses


def chi_fit(
    p: np.ndarray, decay: DecayFit, *, p_max: int = P_FIT, kappa: np.ndarray | None = None
) -> LineFit | None:
    """``kappa = chi p + kappa_0`` over the exponential modes with ``|p| <= p_max``.

    Parameters
    ----------
    p : ndarray of int, shape (n,)
        Pessimistic-basis labels.
    decay : DecayFit
        Which modes are finite, and their least-squares rates.
    p_max : int
        The window ``|p| <= p_max``.
    kappa : ndarray, shape (n,), optional
        Rates to fit instead of ``decay.kappa`` (for example the side-intensity
        rates); ``decay`` still says which modes are finite.

    Returns
    -------
    LineFit or None
        ``None`` with fewer than three exponential modes in the window.
    """
    kappa = decay.kappa if kappa is None else np.asarray(kappa, dtype=float)
    ok = ~decay.finite & (np.abs(p) <= p_max) & np.isfinite(kappa)
    if np.count_nonzero(ok) < 3:
        return None
    return fit_line(p[ok], kappa[ok])


def _basis_fit(res: AnalysisResults) -> LineFit | None:
    return chi_fit(res.basis.p, res.decay, p_max=P_FIT)


def _basis_fit_scaled(res: AnalysisResults) -> LineFit | None:
    return chi_fit(res.basis.p, res.decay, p_max=scaled_p_max(res.free.n_modes))


def _side_fit(res: AnalysisResults) -> LineFit | None:
    return chi_fit(res.basis.p, res.decay, p_max=P_FIT, kappa=res.kappa_side)


def _extended_fit(res: AnalysisResults) -> LineFit | None:
    return chi_fit(res.extended.basis.p, res.extended.decay, p_max=P_FIT)


def _extended_side_fit(res: AnalysisResults) -> LineFit | None:
    ext = res.extended
    return chi_fit(ext.basis.p, ext.decay, p_max=P_FIT, kappa=res.kappa_side_extended)


def _spectrum_estimator(method: str, quotient: str, label: str, description: str) -> Estimator:
    """The slope at zero of a sorted spectrum, its rates rank-labelled, ``|p| <= P_FIT``."""

    def compute(res: AnalysisResults) -> LineFit | None:
        return fit_rank_slope(res.decay_rates(method, quotient), p_max=P_FIT)

    return Estimator(
        label=label,
        description=description,
        needs=spectrum_analysis(method),
        compute=compute,
        quotient=quotient,
    )


_DIRECT, _STRIPS = ANALYSES["direct_spectrum"].label, ANALYSES["strips"].label
_VANISHING = "the same with every mode that vanishes on a face removed too"
CHI_ESTIMATORS = {
    "fit": Estimator(
        label=rf"basis fit, $|p| \leq {P_FIT}$ (the paper's)",
        description=f"least-squares kappa_p of the pessimistic basis, |p| <= {P_FIT} "
        "(the paper's)",
        needs="basis",
        compute=_basis_fit,
    ),
    "fit_scaled": Estimator(
        label=r"basis fit, $|p| \leq n/8$",
        description="least-squares kappa_p of the pessimistic basis, |p| <= n/8",
        needs="basis",
        compute=_basis_fit_scaled,
    ),
    "side": Estimator(
        label=rf"side intensities, $|p| \leq {P_FIT}$",
        description=f"kappa_p from the side intensities ln(I_L/I_R)/(2 Delta), |p| <= {P_FIT}",
        needs="basis",
        compute=_side_fit,
    ),
    "direct_spectrum": _spectrum_estimator(
        "direct",
        "translations",
        _DIRECT,
        f"slope at zero of the sorted transmission spectrum, translations removed, |p| <= {P_FIT}",
    ),
    "direct_spectrum_finite": _spectrum_estimator(
        "direct", "finite", f"{_DIRECT}, vanishing modes removed", _VANISHING
    ),
    "strips": _spectrum_estimator(
        "strips",
        "translations",
        _STRIPS,
        f"slope at zero of the sorted strip spectrum, translations removed, |p| <= {P_FIT}",
    ),
    "strips_finite": _spectrum_estimator(
        "strips", "finite", f"{_STRIPS}, vanishing modes removed", _VANISHING
    ),
    "fit_extended": Estimator(
        label=rf"basis fit, extended precision, $|p| \leq {P_FIT}$",
        description=f"the paper's fit, |p| <= {P_FIT}, on the basis built in extended precision",
        needs="basis_extended",
        compute=_extended_fit,
    ),
    "side_extended": Estimator(
        label=rf"side intensities, extended precision, $|p| \leq {P_FIT}$",
        description=f"side-intensity rates, |p| <= {P_FIT}, of the basis built in "
        "extended precision",
        needs="basis_extended",
        compute=_extended_side_fit,
    ),
}


def chi_estimates(res: AnalysisResults) -> dict[str, LineFit | None]:
    """chi by every estimator of :data:`CHI_ESTIMATORS` whose input ``res`` holds.

    Parameters
    ----------
    res : AnalysisResults
        The basis estimators need ``res.basis``; the spectrum estimators the
        spectrum of their method and quotient (:meth:`~transfer.ModeAnalysis.decay_rates`).

    Returns
    -------
    dict of str to LineFit or None
        By estimator name, in the registry's order; those whose input was skipped
        are absent, ``None`` means too few modes in the window.
    """
    return {name: est.compute(res) for name, est in CHI_ESTIMATORS.items() if est.available(res)}
