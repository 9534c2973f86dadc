"""The pessimistic basis and its fits at a chosen precision (double or extended).

``precision="double"`` is the paper's construction in double precision. An integer
is a number of decimal digits: the free modes are refined to it
(:func:`transfer.extended_free_modes`) and the basis built in it. ``"auto"`` builds
the basis at :data:`AUTO_START` digits and again at :data:`AUTO_STEP` more, and
accepts it when the two agree: the same labels, the same modes finite, and every
rate equal within the two rounding bounds; otherwise it goes on with more digits,
up to :data:`AUTO_LIMIT`. A mode exactly zero on a face stays at the working
precision's floor however many digits are used, an exponential one keeps its
value: two precisions that agree classify every mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .basis import PessimisticBasis, pessimistic_basis
from .cut import CutSystem
from .extended_modes import DOUBLE_DIGITS, ExtendedFreeModes, extended_free_modes
from .fits import DecayFit, fit_decay
from .free_modes import FreeModes

__all__ = ["AUTO_LIMIT", "AUTO_START", "AUTO_STEP", "BasisFits", "basis_fits", "parse_precision"]

# "auto": the first precision tried, the step to the one that checks it, and the most
# digits tried before giving up (decimal digits). 40 digits resolve a far-face
# amplitude of 1e-30 with the guard digits: a mode decaying at kappa W = 10 over
# three widths.
AUTO_START = 40
AUTO_STEP = 24
AUTO_LIMIT = 400


@dataclass(frozen=True)
class BasisFits:
    """The pessimistic basis at one precision with its decay fits.

    Attributes
    ----------
    basis : PessimisticBasis
    decay : DecayFit
        Its least-squares rates, with ``kappa_rounding`` from the precision.
    digits : int
        Decimal digits it was built in (16: double).
    verified : bool
        ``"auto"``: whether a second precision agreed (False if :data:`AUTO_LIMIT`
        was reached first); an explicit precision: True when the construction
        converged (its classification is then as good as its digits).
    checked_digits : int
        ``"auto"``: the digits of the check (equal to ``digits`` otherwise).
    """

    basis: PessimisticBasis
    decay: DecayFit
    digits: int
    verified: bool
    checked_digits: int


def parse_precision(precision) -> str | int:
    """``"double"``, ``"auto"`` or a number of digits above 16; one-line ValueError else."""
    if isinstance(precision, str) and precision.strip().lower() in ("double", "auto"):
        return precision.strip().lower()
    try:
        digits = int(precision)
    except (TypeError, ValueError):
        digits = None
    if digits is None or str(precision).strip() not in (str(digits), f"{digits}.0"):
        raise ValueError(
            f"precision must be 'double', 'auto' or a number of decimal digits, not {precision!r}"
        )
    if digits == DOUBLE_DIGITS:
        return "double"
    if digits < DOUBLE_DIGITS:
        raise ValueError(f"precision of {digits} digits is below double's {DOUBLE_DIGITS}")
    return digits


def _fits(cut: CutSystem, free: FreeModes | ExtendedFreeModes, p_max: int | None) -> BasisFits:
    basis = pessimistic_basis(cut, free)
    which = None if p_max is None else np.abs(basis.p) <= p_max
    decay = fit_decay(
        cut.x[cut.particles],
        basis.modes,
        min_zero=2 * cut.n_cut,
        floor=basis.floor,
        which=which,
        resolution=basis.resolution,
    )
    converged = basis.converged and getattr(free, "converged", True)
    return BasisFits(basis, decay, basis.digits, converged, basis.digits)


def _agree(a: BasisFits, b: BasisFits) -> bool:
    """Same labels, same finite modes, rates within the sum of the rounding bounds."""
    if not np.array_equal(a.basis.p, b.basis.p) or not np.array_equal(
        a.decay.finite, b.decay.finite
    ):
        return False
    fitted = np.isfinite(a.decay.kappa) & np.isfinite(b.decay.kappa)
    if not np.array_equal(fitted, np.isfinite(a.decay.kappa) | np.isfinite(b.decay.kappa)):
        return False
    bound = a.decay.kappa_rounding[fitted] + b.decay.kappa_rounding[fitted]
    return bool(np.all(np.abs(a.decay.kappa[fitted] - b.decay.kappa[fitted]) <= bound))


def basis_fits(
    cut: CutSystem,
    free: FreeModes,
    *,
    precision: str | int = "double",
    p_max: int | None = None,
) -> BasisFits:
    """The pessimistic basis of a strip cut and its decay fits at a chosen precision.

    Parameters
    ----------
    cut : CutSystem
    free : FreeModes
        The double-precision free modes (they fix the count; extended precision
        refines the same square system).
    precision : {"double", "auto"} or int
        Double precision, a number of decimal digits, or the fewest that a second
        precision confirms (module docstring).
    p_max : int, optional
        Fit only the modes with ``|p| <= p_max`` (default: every mode).

    Returns
    -------
    BasisFits
    """
    precision = parse_precision(precision)
    if precision == "double":
        return _fits(cut, free, p_max)
    if precision != "auto":
        return _fits(cut, extended_free_modes(cut, digits=precision, free=free), p_max)
    digits = AUTO_START
    found = _fits(cut, extended_free_modes(cut, digits=digits, free=free), p_max)
    while digits + AUTO_STEP <= AUTO_LIMIT:
        check = _fits(cut, extended_free_modes(cut, digits=digits + AUTO_STEP, free=free), p_max)
        if _agree(found, check):
            return BasisFits(found.basis, found.decay, digits, True, digits + AUTO_STEP)
        digits, found = digits + AUTO_STEP, check
    return BasisFits(found.basis, found.decay, digits, False, digits)
