"""The law of decay: does a measure fall off with distance r exponentially or as a power?

A measure y(r) > 0 on a grid of radii (the ensemble mean of, say, the free modes'
intensity at distance r from a hole in a jammed packing) is fitted over one range
``[r_min, r_max]`` by both laws, each a straight line in log space::

    exponential   ln y = c - r / xi       (rate 1/xi, decay length xi)
    power law     ln y = c - alpha ln r   (exponent alpha)

by weighted least squares with the standard error of ``ln y`` (preferably the standard
error of the ensemble mean of ``ln y``; ``y_err / y`` to first order otherwise). Each
fit's chi2 against its degrees of freedom gives a p-value; a law *describes* the data
when its p-value is at least :data:`P_ACCEPT`. The verdict is ``"exponential"``,
``"power"``, ``"both"`` (the range is too short to tell the two apart),
``"neither"`` (then :func:`local_exponents` shows what the data do instead: an
exponent that drifts, an exponential that sets in past some r) or ``"unknown"``
(no errors given, a single realisation: the fits are returned, with standard errors
from the residuals, but there is no yardstick for a misfit).

With ``floor=True`` each law gets a third parameter, a constant floor b >= 0 beneath
it, fitted in the same log space::

    exponential + floor   y = exp(c - r / xi) + b
    power law + floor     y = exp(c) r^-alpha + b

A measure averaged over modes of which some decay and some fill the whole box (f(r)
about a hole in a jammed packing) is of this form: the floor is the extended modes'
share, and neither pure law describes it over a long range.

The range is the caller's: the fit uses every point in ``[r_min, r_max]`` and no other,
and does not itself leave out the rim's first layers (where the hole's own structure
dominates) or the box's far field (where the periodic images of the hole meet).
:func:`default_fit_range` gives the usual choice.

The chi2 treats the errors at different radii as independent. Means over the same
packings at neighbouring radii are correlated (one mode feeds every radius); where
they are, the chi2 and the p-values are only approximate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from packings.regression import LineFit, fit_line

__all__ = [
    "P_ACCEPT",
    "DecayLaws",
    "LawFit",
    "LocalExponents",
    "default_fit_range",
    "fit_decay_laws",
    "local_exponents",
]

# A law is rejected when its p-value falls below P_ACCEPT. Strict (1%, not 5%): each of
# the two laws is tested on the same data, the errors come from a finite ensemble and
# their correlations across radii are ignored, so the chi2 is only roughly chi2
# distributed; a law is then rejected only for a clear misfit, and a true law is
# wrongly rejected in about 1 range out of 100.
P_ACCEPT = 0.01


@dataclass(frozen=True)
class LawFit:
    """One law's straight-line fit in log space.

    Attributes
    ----------
    law : str
        ``"exponential"`` (``ln y`` against ``r``) or ``"power"`` (against ``ln r``).
    exponent : float
        The decay exponent, minus the line's slope: the rate ``1/xi`` (1/length) of
        the exponential, the exponent ``alpha`` of the power law.
    exponent_stderr : float
        Its standard error: from the given errors when the fit is weighted, from the
        residuals otherwise.
    line : LineFit
        The line ``ln y = slope u + intercept`` (``u = r`` or ``ln r``); weighted
        least squares with standard errors from the given errors when errors are given.
    residuals : ndarray, shape (n,)
        ``ln y`` minus the line at each radius of the range.
    chi2 : float
        ``sum((residuals / log_err)**2)``; NaN without errors.
    dof : int
        Degrees of freedom, ``n - 2``.
    reduced_chi2 : float
        ``chi2 / dof``; NaN without errors.
    p_value : float
        Probability of a chi2 at least this large if the law holds; NaN without errors.
    floor : float
        The constant ``b >= 0`` beneath the law (``y = exp(line) + b``); 0 for a fit
        without a floor, whose ``dof`` is then ``n - 2`` (``n - 3`` with one).
    floor_stderr : float
        Its standard error; NaN for a fit without a floor.
    """

    law: str
    exponent: float
    exponent_stderr: float
    line: LineFit
    residuals: np.ndarray
    chi2: float
    dof: int
    reduced_chi2: float
    p_value: float
    floor: float = 0.0
    floor_stderr: float = math.nan

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """The fitted law at radii ``r``: ``exp(slope u + intercept) + floor``.

        Parameters
        ----------
        r : ndarray, shape (n,)
            Radii (positive, for the power law's ``ln r``).

        Returns
        -------
        ndarray, shape (n,)
        """
        r = np.asarray(r, dtype=float)
        u = r if self.law == "exponential" else np.log(r)
        return np.exp(self.line.slope * u + self.line.intercept) + self.floor

    @property
    def describes(self) -> bool:
        """Whether the law describes the data: ``p_value >= P_ACCEPT`` (False without errors)."""
        return bool(self.p_value >= P_ACCEPT)


@dataclass(frozen=True)
class DecayLaws:
    """Both laws fitted over one range, and the verdict.

    Attributes
    ----------
    exponential : LawFit
        ``ln y = c - r / xi``.
    power : LawFit
        ``ln y = c - alpha ln r``.
    verdict : str
        ``"exponential"`` or ``"power"`` (that law alone describes the data),
        ``"both"`` (the data cannot tell them apart over this range), ``"neither"``,
        or ``"unknown"`` (no errors given: no yardstick for a misfit).
    delta_chi2 : float
        ``exponential.chi2 - power.chi2``: positive when the power law fits better;
        NaN without errors. Both laws have as many parameters (two; three with a
        floor), so no penalty enters.
    r_min, r_max : float
        The range fitted.
    r : ndarray, shape (n,)
        The radii in the range.
    log_err : ndarray, shape (n,) or None
        The standard error of ``ln y`` used as weights; None without errors.
    """

    exponential: LawFit
    power: LawFit
    verdict: str
    delta_chi2: float
    r_min: float
    r_max: float
    r: np.ndarray
    log_err: np.ndarray | None

    @property
    def rate(self) -> float:
        """The exponential's rate ``1/xi`` (1/length)."""
        return self.exponential.exponent

    @property
    def rate_stderr(self) -> float:
        """The standard error of :attr:`rate`."""
        return self.exponential.exponent_stderr

    @property
    def xi(self) -> float:
        """The exponential's decay length ``xi = 1 / rate`` (inf at rate 0)."""
        return 1.0 / self.rate if self.rate != 0 else math.inf

    @property
    def xi_stderr(self) -> float:
        """The standard error of :attr:`xi`, ``rate_stderr / rate**2`` (first order)."""
        return self.rate_stderr / self.rate**2 if self.rate != 0 else math.inf

    @property
    def alpha(self) -> float:
        """The power law's exponent."""
        return self.power.exponent

    @property
    def alpha_stderr(self) -> float:
        """The standard error of :attr:`alpha`."""
        return self.power.exponent_stderr

    @property
    def log_likelihood_ratio(self) -> float:
        """``ln(L_power / L_exponential) = delta_chi2 / 2`` for Gaussian errors in ``ln y``."""
        return 0.5 * self.delta_chi2

    def summary(self) -> str:
        """One line: the verdict, each law's exponent and p-value.

        Returns
        -------
        str
            For example ``"power law alpha = 2.31 +- 0.05 (p = 0.42); exponential
            rejected (p = 3e-09)"``.
        """
        power = f"alpha = {_pm(self.alpha, self.alpha_stderr)}{_floor_text(self.power)}"
        exponential = f"xi = {_pm(self.xi, self.xi_stderr)}{_floor_text(self.exponential)}"
        p_pow, p_exp = _p(self.power.p_value), _p(self.exponential.p_value)
        where = f"r in [{self.r_min:.4g}, {self.r_max:.4g}]"
        if self.verdict == "power":
            return f"power law {power} (p = {p_pow}); exponential rejected (p = {p_exp})"
        if self.verdict == "exponential":
            return f"exponential {exponential} (p = {p_exp}); power law rejected (p = {p_pow})"
        if self.verdict == "both":
            return (
                f"both laws fit over {where}, too short a range to tell them apart: "
                f"power law {power} (p = {p_pow}), exponential {exponential} (p = {p_exp})"
            )
        if self.verdict == "neither":
            return (
                f"neither law fits over {where}: power law {power} (p = {p_pow}), "
                f"exponential {exponential} (p = {p_exp}); see local_exponents"
            )
        return (
            f"no errors given, no verdict over {where}: power law {power}, "
            f"exponential {exponential} (standard errors from the residuals)"
        )

    def __str__(self) -> str:
        return self.summary()


@dataclass(frozen=True)
class LocalExponents:
    """Running slopes of ``ln y`` between neighbouring radii.

    Attributes
    ----------
    r_mid : ndarray, shape (n - 1,)
        Arithmetic mid-points ``(r_i + r_{i+1}) / 2``, where :attr:`rate` is centred.
    r_log_mid : ndarray, shape (n - 1,)
        Geometric mid-points ``sqrt(r_i r_{i+1})``, where :attr:`alpha` is centred
        (the mid-point in ``ln r``).
    rate : ndarray, shape (n - 1,)
        Local rate ``-d ln y / d r``: constant (``1/xi``) for an exponential.
    alpha : ndarray, shape (n - 1,)
        Local exponent ``-d ln y / d ln r``: constant for a power law.
    """

    r_mid: np.ndarray
    r_log_mid: np.ndarray
    rate: np.ndarray
    alpha: np.ndarray

    def summary(self) -> str:
        """One line: how each local exponent runs from the first radius to the last.

        Returns
        -------
        str
        """
        return (
            f"over r = {self.r_mid[0]:.4g} .. {self.r_mid[-1]:.4g}: "
            f"local alpha {self.alpha[0]:.3g} -> {self.alpha[-1]:.3g}, "
            f"local rate {self.rate[0]:.3g} -> {self.rate[-1]:.3g}"
        )

    def __str__(self) -> str:
        return self.summary()


def fit_decay_laws(
    r: np.ndarray,
    y: np.ndarray,
    *,
    y_err: np.ndarray | None = None,
    log_err: np.ndarray | None = None,
    r_min: float | None = None,
    r_max: float | None = None,
    floor: bool = False,
) -> DecayLaws:
    """Fit an exponential and a power law to ``y(r)`` over ``[r_min, r_max]`` and judge.

    The range is used as given: leaving out the rim's first layers and the box's far
    field is the caller's choice (:func:`default_fit_range`).

    Parameters
    ----------
    r : ndarray, shape (n,)
        Radii (finite; positive in the range, for ``ln r``).
    y : ndarray, shape (n,)
        The measure at each radius (an ensemble mean); positive and finite in the range.
    y_err : ndarray, shape (n,), optional
        Standard error of ``y``; taken as the error ``y_err / y`` of ``ln y``.
    log_err : ndarray, shape (n,), optional
        Standard error of ``ln y`` directly (of the ensemble mean of ``ln y``:
        preferred, being exact where ``y_err / y`` is first order). At most one of
        ``y_err`` and ``log_err``; with neither the fits are unweighted and the
        verdict is ``"unknown"``.
    r_min, r_max : float, optional
        The range, ``r_min < r_max``, both within the data's radii; defaults the
        smallest and the largest radius.
    floor : bool
        Fit each law with a constant floor ``b >= 0`` beneath it (three parameters,
        ``n - 3`` degrees of freedom; at least four points in range).

    Returns
    -------
    DecayLaws

    Raises
    ------
    ValueError
        On mismatched shapes, a range outside the data or empty, fewer than three
        points in range (four with a floor), or points in range with ``y <= 0``, non-finite values,
        ``r <= 0`` or errors that are not positive.
    """
    r = _vector(r, "r")
    y = _vector(y, "y")
    if y.shape != r.shape:
        raise ValueError(f"r and y differ in shape: {r.shape} and {y.shape}")
    if y_err is not None and log_err is not None:
        raise ValueError("give y_err or log_err, not both")
    err = y_err if log_err is None else log_err
    name = "y_err" if log_err is None else "log_err"
    if err is not None:
        err = _vector(err, name)
        if err.shape != r.shape:
            raise ValueError(f"r and {name} differ in shape: {r.shape} and {err.shape}")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"{np.count_nonzero(~np.isfinite(r))} radii are not finite")
    lo, hi = float(r.min()), float(r.max())
    r_min = lo if r_min is None else float(r_min)
    r_max = hi if r_max is None else float(r_max)
    if not r_min < r_max:
        raise ValueError(f"the range needs r_min < r_max, got [{r_min:g}, {r_max:g}]")
    if r_min < lo or r_max > hi:
        raise ValueError(f"the range [{r_min:g}, {r_max:g}] leaves the data's [{lo:g}, {hi:g}]")
    keep = (r >= r_min) & (r <= r_max)
    n = int(np.count_nonzero(keep))
    need = 4 if floor else 3
    if n < need:
        what = "a law with a floor" if floor else "a law"
        raise ValueError(
            f"the range [{r_min:g}, {r_max:g}] holds {n} points; fitting {what} needs >= {need}"
        )
    r, y = r[keep], y[keep]
    bad = ~np.isfinite(y) | (y <= 0)
    if bad.any():
        raise ValueError(
            f"{np.count_nonzero(bad)} of the {n} points in [{r_min:g}, {r_max:g}] "
            "have y <= 0 or not finite; narrow the range or drop them"
        )
    if np.any(r <= 0):
        raise ValueError(f"{np.count_nonzero(r <= 0)} radii in range are <= 0 (ln r)")
    if err is not None:
        err = err[keep] / y if log_err is None else err[keep]
        bad = ~np.isfinite(err) | (err <= 0)
        if bad.any():
            raise ValueError(
                f"{np.count_nonzero(bad)} of the {n} errors in range are not positive and finite"
            )
    log_y = np.log(y)
    exponential = _law("exponential", r, log_y, err)
    power = _law("power", np.log(r), log_y, err)
    if floor:
        exponential = _law_with_floor(exponential, r, log_y, err)
        power = _law_with_floor(power, np.log(r), log_y, err)
    if err is None:
        verdict = "unknown"
    else:
        verdict = {
            (True, True): "both",
            (True, False): "exponential",
            (False, True): "power",
            (False, False): "neither",
        }[(exponential.describes, power.describes)]
    return DecayLaws(
        exponential=exponential,
        power=power,
        verdict=verdict,
        delta_chi2=exponential.chi2 - power.chi2,
        r_min=r_min,
        r_max=r_max,
        r=r,
        log_err=err,
    )


def local_exponents(r: np.ndarray, y: np.ndarray) -> LocalExponents:
    """Local rate and local power-law exponent between neighbouring radii.

    Centred differences of ``ln y``: ``-(ln y_{i+1} - ln y_i) / (r_{i+1} - r_i)`` at
    the arithmetic mid-point and ``-(ln y_{i+1} - ln y_i) / (ln r_{i+1} - ln r_i)`` at
    the geometric one. Exact (to rounding) for a pure exponential and a pure power
    law; where neither law fits, they show what the data do.

    Parameters
    ----------
    r : ndarray, shape (n,)
        Radii, positive and strictly increasing, ``n >= 2``.
    y : ndarray, shape (n,)
        The measure, positive and finite.

    Returns
    -------
    LocalExponents

    Raises
    ------
    ValueError
        On mismatched shapes, fewer than two points, radii not positive and strictly
        increasing, or ``y`` not positive and finite.
    """
    r = _vector(r, "r")
    y = _vector(y, "y")
    if y.shape != r.shape:
        raise ValueError(f"r and y differ in shape: {r.shape} and {y.shape}")
    if len(r) < 2:
        raise ValueError(f"local exponents need >= 2 points, got {len(r)}")
    if not (np.all(np.isfinite(r)) and r[0] > 0 and np.all(np.diff(r) > 0)):
        raise ValueError("local exponents need finite radii, positive and strictly increasing")
    bad = ~np.isfinite(y) | (y <= 0)
    if bad.any():
        raise ValueError(
            f"{np.count_nonzero(bad)} of the {len(y)} points have y <= 0 or not finite"
        )
    d_log_y = np.diff(np.log(y))
    return LocalExponents(
        r_mid=0.5 * (r[1:] + r[:-1]),
        r_log_mid=np.sqrt(r[1:] * r[:-1]),
        rate=-d_log_y / np.diff(r),
        alpha=-d_log_y / np.diff(np.log(r)),
    )


def default_fit_range(
    r_rim: float,
    half_box: float,
    *,
    rim_layers: int = 3,
    layer: float = 2.0,
    far_fraction: float = 0.8,
) -> tuple[float, float]:
    """The usual fitting range around a hole: past the rim's layers, short of the far field.

    Parameters
    ----------
    r_rim : float
        The hole's radius (its rim).
    half_box : float
        Half the box's side: where the hole's periodic images start to matter.
    rim_layers : int
        Layers next to the rim left out (the hole's own structure).
    layer : float
        One layer's thickness; 2.0 is a diameter of the toolkit's disks (largest
        radius 1).
    far_fraction : float
        The fraction of ``half_box`` kept.

    Returns
    -------
    (float, float)
        ``(r_rim + rim_layers * layer, far_fraction * half_box)``.

    Raises
    ------
    ValueError
        When the range is empty.
    """
    r_min = r_rim + rim_layers * layer
    r_max = far_fraction * half_box
    if not r_min < r_max:
        raise ValueError(
            f"no fitting range: r_rim + rim_layers * layer = {r_min:g} is not below "
            f"far_fraction * half_box = {r_max:g}"
        )
    return float(r_min), float(r_max)


def _vector(a, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {a.shape}")
    return a


def _law(law: str, u: np.ndarray, log_y: np.ndarray, err: np.ndarray | None) -> LawFit:
    """``log_y = slope u + intercept``, weighted by ``1 / err**2`` when errors are given."""
    dof = len(u) - 2
    line = fit_line(u, log_y) if err is None else _weighted_line(u, log_y, err)
    residuals = log_y - (line.slope * u + line.intercept)
    chi2 = p_value = math.nan
    if err is not None:
        from scipy.stats import chi2 as chi2_distribution  # here: keeps imports light

        chi2 = float(np.sum((residuals / err) ** 2))
        p_value = float(chi2_distribution.sf(chi2, dof))
    return LawFit(
        law=law,
        exponent=-line.slope,
        exponent_stderr=line.slope_stderr,
        line=line,
        residuals=residuals,
        chi2=chi2,
        dof=dof,
        reduced_chi2=chi2 / dof,
        p_value=p_value,
    )


def _law_with_floor(
    pure: LawFit, u: np.ndarray, log_y: np.ndarray, err: np.ndarray | None
) -> LawFit:
    """``log_y = ln(exp(slope u + intercept) + b)``, ``b >= 0``, started from the pure law.

    Nonlinear least squares in the same weights; two starts (no floor, and a floor of
    half the smallest value under the law refitted to what is left) guard against the
    local minimum of a floor that swallows the decay. Errors from the Jacobian: the
    given errors' covariance, or rescaled by the residuals without errors.
    """
    from scipy.optimize import least_squares
    from scipy.stats import chi2 as chi2_distribution

    w = np.ones_like(u) if err is None else err
    y = np.exp(log_y)

    def resid(q):
        return (np.log(np.exp(q[0] * u + q[1]) + q[2]) - log_y) / w

    b0 = 0.5 * float(y.min())
    rest = fit_line(u, np.log(y - b0))
    starts = [(pure.line.slope, pure.line.intercept, 0.0), (rest.slope, rest.intercept, b0)]
    fits = [
        least_squares(resid, q0, bounds=([-np.inf, -np.inf, 0.0], np.inf), x_scale="jac")
        for q0 in starts
    ]
    best = min(fits, key=lambda f: f.cost)
    dof = len(u) - 3
    residuals = -best.fun * w  # ln y minus the law, as the pure laws have it
    chi2 = float(np.sum(best.fun**2))
    cov = np.linalg.pinv(best.jac.T @ best.jac)
    if err is None:
        cov *= chi2 / dof  # the residuals' scale stands in for the missing errors
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    slope, intercept, b = (float(v) for v in best.x)
    line = LineFit(slope, float(se[0]), intercept, float(se[1]), n_points=len(u))
    p_value = math.nan if err is None else float(chi2_distribution.sf(chi2, dof))
    return LawFit(
        law=pure.law,
        exponent=-slope,
        exponent_stderr=float(se[0]),
        line=line,
        residuals=residuals,
        chi2=chi2 if err is not None else math.nan,
        dof=dof,
        reduced_chi2=(chi2 / dof) if err is not None else math.nan,
        p_value=p_value,
        floor=b,
        floor_stderr=float(se[2]),
    )


def _weighted_line(u: np.ndarray, v: np.ndarray, err: np.ndarray) -> LineFit:
    """Weighted least squares; the covariance from the errors, not rescaled by the residuals."""
    # rows scaled by 1/err: an ordinary problem whose solution is the weighted one
    X = np.stack([u, np.ones_like(u)], axis=1) / err[:, None]
    coef, *_ = np.linalg.lstsq(X, v / err, rcond=None)
    cov = np.linalg.inv(X.T @ X)
    return LineFit(
        slope=float(coef[0]),
        slope_stderr=float(np.sqrt(cov[0, 0])),
        intercept=float(coef[1]),
        intercept_stderr=float(np.sqrt(cov[1, 1])),
        n_points=len(u),
    )


def _floor_text(fit: LawFit) -> str:
    """`` + floor b +- err`` for a fit with a floor, nothing otherwise."""
    return "" if math.isnan(fit.floor_stderr) else f" + floor {_pm(fit.floor, fit.floor_stderr)}"


def _pm(value: float, err: float) -> str:
    """``value +- err`` with the error to two significant figures, the value to match."""
    if not (math.isfinite(value) and math.isfinite(err) and err > 0):
        return f"{value:.4g} +- {err:.2g}"
    decimals = max(0, 1 - math.floor(math.log10(err)))
    return f"{value:.{decimals}f} +- {err:.{decimals}f}"


def _p(p: float) -> str:
    return f"{p:.2g}"
