"""The law of decay (transfer.decay_laws): exponential or power law, judged honestly.

Synthetic data with Gaussian noise of known sigma in ln y: the true law is found and
its exponent recovered within its standard error, the wrong law is rejected when the
range makes the two distinguishable (checked from the noiseless misfit, not assumed),
the reported standard errors and chi2 match the spread over many realisations, and bad
input is refused in one line.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from transfer.decay_laws import (
    P_ACCEPT,
    default_fit_range,
    fit_decay_laws,
    local_exponents,
)

SIGMA = 0.05  # the noise in ln y
ALPHA = 2.3
XI = 5.0
EPS = np.finfo(float).eps


def _noisy(log_y, sigma, seed):
    rng = np.random.default_rng(seed)
    return np.exp(log_y + rng.normal(0.0, sigma, np.shape(log_y)))


def _misfit(r, log_y, sigma):
    """The noiseless chi2 of each law (the noncentrality a noisy chi2 adds to its dof)."""
    fit = fit_decay_laws(r, np.exp(log_y), log_err=np.full(len(r), sigma))
    return fit.exponential.chi2, fit.power.chi2, fit.power.dof


def _surely_rejected(misfit, dof):
    """A noncentral chi2 five standard deviations above its mean still fails P_ACCEPT."""
    low = dof + misfit - 5 * np.sqrt(2 * (dof + 2 * misfit))
    return low > stats.chi2.isf(P_ACCEPT, dof)


def test_a_power_law_is_found_and_the_exponential_rejected():
    r = np.geomspace(2.0, 60.0, 40)  # 1.5 decades
    log_y = 1.0 - ALPHA * np.log(r)
    exp_misfit, pow_misfit, dof = _misfit(r, log_y, SIGMA)
    assert pow_misfit < 1e-20 and _surely_rejected(exp_misfit, dof)
    fit = fit_decay_laws(r, _noisy(log_y, SIGMA, 1), log_err=np.full(r.size, SIGMA))
    assert fit.verdict == "power"
    assert abs(fit.alpha - ALPHA) < 3 * fit.alpha_stderr
    assert fit.exponential.p_value < P_ACCEPT <= fit.power.p_value
    assert fit.delta_chi2 > 0 and fit.log_likelihood_ratio == 0.5 * fit.delta_chi2
    line = fit.summary()
    assert line.startswith("power law alpha = ") and "exponential rejected" in line
    assert "\n" not in line


def test_an_exponential_is_found_and_the_power_law_rejected():
    r = np.linspace(2.0, 40.0, 40)
    log_y = 0.5 - r / XI
    exp_misfit, pow_misfit, dof = _misfit(r, log_y, SIGMA)
    assert exp_misfit < 1e-20 and _surely_rejected(pow_misfit, dof)
    fit = fit_decay_laws(r, _noisy(log_y, SIGMA, 2), log_err=np.full(r.size, SIGMA))
    assert fit.verdict == "exponential"
    assert abs(fit.rate - 1 / XI) < 3 * fit.rate_stderr
    assert abs(fit.xi - XI) < 3 * fit.xi_stderr
    assert fit.power.p_value < P_ACCEPT <= fit.exponential.p_value
    assert fit.delta_chi2 < 0
    assert fit.summary().startswith("exponential xi = ")


def test_y_err_is_the_first_order_error_of_ln_y():
    r = np.linspace(2.0, 40.0, 30)
    y = _noisy(-r / XI, SIGMA, 3)
    by_log = fit_decay_laws(r, y, log_err=np.full(r.size, SIGMA))
    by_y = fit_decay_laws(r, y, y_err=SIGMA * y)
    assert by_y.rate == pytest.approx(by_log.rate, rel=1e-12)
    assert by_y.rate_stderr == pytest.approx(by_log.rate_stderr, rel=1e-12)
    assert by_y.exponential.chi2 == pytest.approx(by_log.exponential.chi2, rel=1e-12)


def test_a_power_times_an_exponential_is_neither():
    r = np.geomspace(2.0, 60.0, 40)
    log_y = -2.0 * np.log(r) - r / 10.0  # both factors strong over the range
    exp_misfit, pow_misfit, dof = _misfit(r, log_y, SIGMA)
    assert _surely_rejected(exp_misfit, dof) and _surely_rejected(pow_misfit, dof)
    fit = fit_decay_laws(r, _noisy(log_y, SIGMA, 4), log_err=np.full(r.size, SIGMA))
    assert fit.verdict == "neither"
    assert fit.summary().startswith("neither law fits")
    # what the data do instead: the local power-law exponent grows with r, as 2 + r/10
    local = local_exponents(r, np.exp(log_y))
    assert np.allclose(local.alpha, 2.0 + local.r_log_mid / 10.0, rtol=0.01)


def test_a_short_range_fits_both():
    r = np.linspace(20.0, 22.0, 20)
    log_y = -ALPHA * np.log(r)
    # ln r is nearly linear over a tenth of r: the exponential's misfit is far below
    # the noise, so the data cannot tell the laws apart
    exp_misfit, _, dof = _misfit(r, log_y, SIGMA)
    assert exp_misfit < 0.01 * dof
    fit = fit_decay_laws(r, _noisy(log_y, SIGMA, 5), log_err=np.full(r.size, SIGMA))
    assert fit.verdict == "both"
    assert "tell them apart" in fit.summary()


def test_the_range_selects_the_points():
    r = np.geomspace(1.0, 100.0, 50)
    log_y = -ALPHA * np.log(r)
    y = _noisy(log_y, SIGMA, 6)
    y[:5] = 0.0  # the rim: left out by the range, so allowed
    r_min = r[5]
    fit = fit_decay_laws(r, y, log_err=np.full(r.size, SIGMA), r_min=r_min, r_max=50.0)
    assert fit.r.min() == r_min and fit.r.max() <= 50.0
    assert fit.power.dof == np.count_nonzero((r >= r_min) & (r <= 50.0)) - 2
    assert fit.verdict == "power"


def test_without_errors_there_is_no_verdict_but_there_are_fits():
    r = np.geomspace(2.0, 60.0, 40)
    fit = fit_decay_laws(r, _noisy(-ALPHA * np.log(r), SIGMA, 7))
    assert fit.verdict == "unknown"
    assert np.isnan(fit.power.chi2) and np.isnan(fit.power.p_value)
    assert np.isnan(fit.delta_chi2) and fit.log_err is None
    assert abs(fit.alpha - ALPHA) < 3 * fit.alpha_stderr
    assert fit.summary().startswith("no errors given")


def _spread_over_draws(r, log_y, sigma, weighted, n_draws=200):
    rng = np.random.default_rng(8)
    fits = []
    for _ in range(n_draws):
        y = np.exp(log_y + rng.normal(0.0, sigma))
        fits.append(fit_decay_laws(r, y, log_err=sigma if weighted else None))
    return fits


# 200 draws: the sample standard deviation is known to about 1/sqrt(2 * 199) = 5%, so
# 0.8..1.25 is four to five of its standard deviations
RATIO = (0.8, 1.25)


def test_the_weighted_standard_errors_are_the_spread():
    r = np.geomspace(2.0, 60.0, 30)
    sigma = 0.02 * np.sqrt(r)  # errors that grow with r, so the weights matter
    fits = _spread_over_draws(r, -ALPHA * np.log(r), sigma, weighted=True)
    alpha = np.array([f.alpha for f in fits])
    reported = np.mean([f.alpha_stderr for f in fits])
    assert RATIO[0] < alpha.std(ddof=1) / reported < RATIO[1]
    # the chi2 of the true law has mean dof, known to sqrt(2 dof / n_draws)
    chi2 = np.array([f.power.chi2 for f in fits])
    dof = fits[0].power.dof
    assert abs(chi2.mean() - dof) < 5 * np.sqrt(2 * dof / len(fits))
    # and the true law is wrongly rejected at the rate P_ACCEPT (binomial, 1e-4 tail)
    wrong = sum(not f.power.describes for f in fits)
    assert wrong <= stats.binom.isf(1e-4, len(fits), P_ACCEPT)


def test_the_unweighted_standard_errors_are_the_spread():
    r = np.linspace(2.0, 40.0, 30)
    fits = _spread_over_draws(r, -r / XI, np.full(r.size, SIGMA), weighted=False)
    rate = np.array([f.rate for f in fits])
    reported = np.mean([f.rate_stderr for f in fits])
    assert RATIO[0] < rate.std(ddof=1) / reported < RATIO[1]


# the floor's tests: a power law over 1.5 decades falling 200-fold onto a floor of 1/50
# of its first value (f(r) about a hole: decaying modes over extended ones)
FLOOR_R = np.geomspace(5.0, 150.0, 30)
FLOOR_B = 0.02 * 5.0**-ALPHA


def _with_floor(r, b=FLOOR_B):
    return np.log(r**-ALPHA + b)


def test_a_power_law_over_a_floor_is_neither_law_but_found_with_a_floor():
    r, log_y = FLOOR_R, _with_floor(FLOOR_R)
    exp_misfit, pow_misfit, dof = _misfit(r, log_y, SIGMA)
    assert _surely_rejected(exp_misfit, dof) and _surely_rejected(pow_misfit, dof)
    y, err = _noisy(log_y, SIGMA, 3), np.full(r.size, SIGMA)
    assert fit_decay_laws(r, y, log_err=err).verdict == "neither"
    fit = fit_decay_laws(r, y, log_err=err, floor=True)
    assert fit.verdict == "power"
    assert fit.power.dof == r.size - 3
    assert abs(fit.alpha - ALPHA) < 3 * fit.alpha_stderr
    assert abs(fit.power.floor - FLOOR_B) < 3 * fit.power.floor_stderr
    # the law with its floor is the curve through the data: residuals of the noise's size
    np.testing.assert_allclose(np.log(fit.power(r)) - np.log(y), -fit.power.residuals)
    assert "+ floor" in fit.summary()


def test_without_a_floor_in_the_data_the_floor_is_zero_within_its_error():
    r = FLOOR_R
    fit = fit_decay_laws(
        r, _noisy(-ALPHA * np.log(r), SIGMA, 4), log_err=np.full(r.size, SIGMA), floor=True
    )
    assert fit.power.describes
    assert fit.power.floor >= 0.0
    assert fit.power.floor < 3 * fit.power.floor_stderr
    assert abs(fit.alpha - ALPHA) < 3 * fit.alpha_stderr


def test_an_exponential_over_a_floor_is_found_with_a_floor():
    r = np.linspace(2.0, 60.0, 40)
    b = 1e-3 * np.exp(-2.0 / XI)
    log_y = np.log(np.exp(-r / XI) + b)
    fit = fit_decay_laws(r, _noisy(log_y, SIGMA, 5), log_err=np.full(r.size, SIGMA), floor=True)
    assert fit.exponential.describes
    assert abs(fit.rate - 1 / XI) < 3 * fit.rate_stderr
    assert abs(fit.exponential.floor - b) < 3 * fit.exponential.floor_stderr


def test_the_floors_standard_errors_are_the_spread():
    r = FLOOR_R
    sigma = np.full(r.size, SIGMA)
    rng = np.random.default_rng(9)
    fits = [
        fit_decay_laws(
            r, np.exp(_with_floor(r) + rng.normal(0.0, sigma)), log_err=sigma, floor=True
        )
        for _ in range(200)
    ]
    for values, errors in (
        ([f.alpha for f in fits], [f.alpha_stderr for f in fits]),
        ([f.power.floor for f in fits], [f.power.floor_stderr for f in fits]),
    ):
        assert RATIO[0] < np.std(values, ddof=1) / np.mean(errors) < RATIO[1]
    chi2 = np.array([f.power.chi2 for f in fits])
    dof = fits[0].power.dof
    assert abs(chi2.mean() - dof) < 5 * np.sqrt(2 * dof / len(fits))


def _rounding(u, log_y):
    """What rounding in ln y and in the abscissa u makes of a difference quotient."""
    step = np.diff(u).min()
    return 4 * EPS * (1 + np.abs(log_y).max()) / step, 4 * EPS * (1 + np.abs(u).max()) / step


def test_local_exponents_of_a_power_law_are_its_exponent():
    r = np.geomspace(1.5, 80.0, 25)
    local = local_exponents(r, r**-ALPHA)
    atol, rtol = _rounding(np.log(r), -ALPHA * np.log(r))
    assert local.alpha.shape == local.r_log_mid.shape == (24,)
    assert np.allclose(local.alpha, ALPHA, rtol=rtol, atol=atol)
    assert np.all(np.diff(local.rate) < 0)  # the local rate of a power law falls as 1/r


def test_local_exponents_of_an_exponential_are_its_rate():
    r = np.linspace(1.0, 30.0, 25)
    local = local_exponents(r, np.exp(-r / XI))
    atol, rtol = _rounding(r, -r / XI)
    assert np.allclose(local.rate, 1 / XI, rtol=rtol, atol=atol)
    assert np.allclose(local.r_mid, 0.5 * (r[1:] + r[:-1]))
    assert "\n" not in local.summary()


def test_the_default_range_skips_the_rim_and_the_far_field():
    assert default_fit_range(4.0, 40.0) == (4.0 + 3 * 2.0, 0.8 * 40.0)
    assert default_fit_range(4.0, 40.0, rim_layers=1, layer=1.0, far_fraction=0.5) == (5.0, 20.0)


def _one_line(call, *args, **kwargs):
    with pytest.raises(ValueError) as info:
        call(*args, **kwargs)
    assert "\n" not in str(info.value)
    return str(info.value)


def test_bad_input_is_refused_in_one_line():
    r = np.arange(1.0, 21.0)
    y = r**-ALPHA
    err = np.full(r.size, SIGMA)
    bad = y.copy()
    bad[[3, 7]] = [0.0, np.nan]
    assert "2 of the 20 points" in _one_line(fit_decay_laws, r, bad, log_err=err)
    assert "differ in shape" in _one_line(fit_decay_laws, r, y[:-1])
    assert "differ in shape" in _one_line(fit_decay_laws, r, y, log_err=err[:-1])
    assert "holds 0 points" in _one_line(fit_decay_laws, r, y, r_min=2.2, r_max=2.8)
    assert "r_min < r_max" in _one_line(fit_decay_laws, r, y, r_min=10.0, r_max=10.0)
    assert "r_min < r_max" in _one_line(fit_decay_laws, r, y, r_min=12.0, r_max=10.0)
    assert "leaves the data" in _one_line(fit_decay_laws, r, y, r_min=0.5)
    assert "not both" in _one_line(fit_decay_laws, r, y, y_err=err * y, log_err=err)
    assert "not positive" in _one_line(fit_decay_laws, r, y, log_err=0 * err)
    assert "with a floor needs >= 4" in _one_line(
        fit_decay_laws, r, y, log_err=err, r_min=1.0, r_max=3.0, floor=True
    )
    assert "no fitting range" in _one_line(default_fit_range, 10.0, 15.0)
    assert "strictly increasing" in _one_line(local_exponents, r[::-1], y)
    assert "1 of the 20 points" in _one_line(local_exponents, r, np.where(r == 5, -1.0, y))
