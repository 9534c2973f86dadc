"""Signal capacity: how many modes a measurement of precision eps resolves at depth R.

From docs/physics.md, section "Signal capacity". A mode of decay rate ``kappa_p``
launched with unit amplitude on one face arrives at depth ``R`` with
``e^{-kappa_p R}``; it can be detected when that is at least ``eps``, i.e.
``kappa_p R <= -ln eps``. A sender on one face uses the modes concentrated on its
side, ``p = 0, 1, 2, ...`` (``p = 0`` is free when ``kappa_0 = 0``).

* Elastic medium, ``kappa_p = pi p / (2W)``: ``p = -(2W / (pi R)) ln eps``.
* Measured line ``kappa_p = chi p + kappa_0``: ``p = (-ln(eps)/R - kappa_0) / chi``,
  and the precision needed to send ``n`` scalars (``p = 0 .. n-1``) is
  ``exp(-kappa_{n-1} R)``; with ``chi = 0.6/W`` five scalars to depth ``W`` need
  ``exp(-0.6 * 4) = 0.09`` (the paper's example).
"""

from __future__ import annotations

import math

__all__ = ["elastic_capacity", "mode_capacity", "precision_needed", "signal_capacity"]

# kappa_p R <= -ln eps is decided with this relative slack, so that
# mode_capacity(precision_needed(n)) == n despite the rounding of exp and log
_SLACK = 1e-12


def _check(R: float, chi: float) -> None:
    if not (R > 0 and chi > 0):
        raise ValueError(f"need R > 0 and chi > 0, got R={R!r}, chi={chi!r}")


def _check_eps(eps: float) -> None:
    if not (0 < eps <= 1):
        raise ValueError(f"eps must lie in (0, 1], got {eps!r}")


def signal_capacity(eps: float, *, R: float, chi: float, kappa_0: float = 0.0) -> float:
    """The largest detectable mode label ``p = (-ln(eps)/R - kappa_0)/chi`` (real-valued).

    For ``chi = pi/(2W)`` and ``kappa_0 = 0`` this is the paper's
    ``-(2W/(pi R)) ln eps`` (:func:`elastic_capacity`).

    Parameters
    ----------
    eps : float
        Measurement precision, ``0 < eps <= 1``: the smallest amplitude detected.
    R : float
        Depth the signal has to reach, ``R > 0``.
    chi : float
        Slope of the decay rates ``kappa_p = chi p + kappa_0`` (1/length), ``chi > 0``.
    kappa_0 : float, optional
        Intercept of ``kappa_p = chi p + kappa_0`` (1/length). Default 0.

    Returns
    -------
    p : float
        The mode label at which ``kappa_p R = -ln eps``; negative when not even
        ``p = 0`` is detectable.

    Raises
    ------
    ValueError
        For ``R <= 0``, ``chi <= 0`` or ``eps`` outside ``(0, 1]``.
    """
    _check(R, chi)
    _check_eps(eps)
    return (-math.log(eps) / R - kappa_0) / chi


def elastic_capacity(eps: float, *, W: float, R: float) -> float:
    """``p = -(2W / (pi R)) ln eps``: distinguishable modes of an elastic strip of width W.

    Parameters
    ----------
    eps : float
        Measurement precision, ``0 < eps <= 1``: the smallest amplitude detected.
    W : float
        Width of the strip, ``W > 0``; the decay rates are ``kappa_p = pi p / (2W)``.
    R : float
        Depth the signal has to reach, ``R > 0``.

    Returns
    -------
    p : float
        The largest detectable mode label (real-valued, :func:`signal_capacity`).

    Raises
    ------
    ValueError
        For ``W <= 0``, ``R <= 0`` or ``eps`` outside ``(0, 1]``.
    """
    if not W > 0:
        raise ValueError(f"W must be positive, got {W!r}")
    return signal_capacity(eps, R=R, chi=math.pi / (2.0 * W))


def mode_capacity(eps: float, *, R: float, chi: float, kappa_0: float = 0.0) -> int:
    """How many of ``p = 0, 1, 2, ...`` satisfy ``kappa_p R <= -ln eps`` (an integer).

    ``floor(signal_capacity) + 1`` when that is non-negative (``p = 0`` counted),
    else 0.

    Parameters
    ----------
    eps : float
        Measurement precision, ``0 < eps <= 1``: the smallest amplitude detected.
    R : float
        Depth the signal has to reach, ``R > 0``.
    chi : float
        Slope of the decay rates ``kappa_p = chi p + kappa_0`` (1/length), ``chi > 0``.
    kappa_0 : float, optional
        Intercept of ``kappa_p = chi p + kappa_0`` (1/length). Default 0.

    Returns
    -------
    int
        Number of detectable modes, ``>= 0``; the inverse of :func:`precision_needed`.

    Raises
    ------
    ValueError
        For ``R <= 0``, ``chi <= 0`` or ``eps`` outside ``(0, 1]``.
    """
    p = signal_capacity(eps, R=R, chi=chi, kappa_0=kappa_0)
    p_max = math.floor(p * (1.0 + _SLACK) + _SLACK)
    return max(p_max + 1, 0)


def precision_needed(n_scalars: int, *, R: float, chi: float, kappa_0: float = 0.0) -> float:
    """The precision ``eps`` needed to send ``n_scalars`` (modes 0 to n - 1) to depth R.

    ``exp(-max_p kappa_p R)``, capped at 1 (a growing mode needs no precision).

    Parameters
    ----------
    n_scalars : int
        Number of scalars to send, ``>= 1``: one per mode ``p = 0 .. n_scalars - 1``.
    R : float
        Depth the signal has to reach, ``R > 0``.
    chi : float
        Slope of the decay rates ``kappa_p = chi p + kappa_0`` (1/length), ``chi > 0``.
    kappa_0 : float, optional
        Intercept of ``kappa_p = chi p + kappa_0`` (1/length). Default 0.

    Returns
    -------
    eps : float
        The largest precision that resolves all ``n_scalars`` modes, in ``(0, 1]``.

    Raises
    ------
    ValueError
        For ``R <= 0``, ``chi <= 0`` or ``n_scalars`` not a positive integer.
    """
    _check(R, chi)
    if int(n_scalars) != n_scalars or n_scalars < 1:
        raise ValueError(f"n_scalars must be a positive integer, got {n_scalars!r}")
    kappa_max = chi * (n_scalars - 1) + kappa_0
    return math.exp(-max(kappa_max, 0.0) * R)
