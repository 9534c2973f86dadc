"""A medium without bulk modulus outside a hole: the free modes are conformal maps.

The twisted kagome lattice (Sun, Souslov, Mao & Lubensky, PNAS 109, 12369 (2012)) is
isostatic like a jammed packing, but its continuum limit is an elastic medium whose
bulk modulus vanishes (Poisson ratio -1): the energy density is the shear modulus times
the squared shear strain, ``(e_xx - e_yy)^2 + (2 e_xy)^2``, and nothing else. A zero
mode is then any displacement without shear strain, ``d_x u_x = d_y u_y`` and
``d_y u_x = -d_x u_y``: the Cauchy-Riemann equations of ``f(z) = u_x + i u_y`` in
``z = x + i y``. The medium's free modes are the analytic (conformal) maps.

Outside a hole of radius ``R`` in a periodic box they are the functions analytic in the
torus less a disk: near the hole, ``f = sum_m c_m z^-m``, and periodicity decides which
``m`` occur. A constant (``m = 0``) is a translation. ``m = 1`` cannot occur: by
Cauchy's theorem the integral of ``f`` around the hole, ``2 pi i c_1``, equals that
around the cell's boundary, which periodicity makes zero (an elliptic function has no
single simple pole). Every ``m >= 2`` occurs, through
the Weierstrass function ``wp(z)`` (``~ z^-2``) and its derivatives (``~ z^-m``), each
with a complex coefficient: two free modes per ``m``, related by a rotation of ``f``
by ``i``. In polar components ``u_r + i u_theta = e^{-i theta} f``, so the mode of
``z^-m`` is harmonic ``m + 1`` on the rim and falls as ``r^-m``:
:func:`theory.symbolic.conformal_hole_expr` checks both, and that its shear strain
vanishes, with sympy.

Set beside the isotropic elastic hole (:mod:`theory.hole`), whose rim harmonic ``m``
spreads as ``r^-(m-1)``, the exponents agree harmonic by harmonic (``m + 1`` on the rim,
``r^-m``): what differs is which harmonics are free, here ``3, 4, 5, ...``, two each,
and none of ``0, 1, 2``. The radial transmission spectrum of a twisted kagome lattice
with a hole, ordered by size, therefore falls as ``r^-2, r^-2, r^-3, r^-3, ...``, up to
lattice corrections of the finite twist and the box's images.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

__all__ = ["ConformalHole", "conformal_hole"]

# the smallest power of z^-m a free mode of the periodic medium carries (module docstring)
_M_MIN = 2


@dataclass(frozen=True)
class ConformalHole:
    """The free modes of a medium without bulk modulus outside a hole, by rank.

    Attributes
    ----------
    power : ndarray of int, shape (n_modes,)
        Each mode's decay ``|u| ~ r^-power``: ``2, 2, 3, 3, ...``.
    harmonic : ndarray of int, shape (n_modes,)
        Its angular harmonic on the rim in polar components, ``power + 1``.
    """

    power: np.ndarray
    harmonic: np.ndarray

    def transmission(self, r, *, R: float) -> np.ndarray:
        """The radial transmission spectrum in the infinite plane, ``(R/r)^power``.

        Parameters
        ----------
        r : array_like, shape (n_r,)
            Radii, ``r >= R``.
        R : float
            The hole's radius.

        Returns
        -------
        ndarray, shape (n_r, n_modes)
            Descending along each row, like a measured spectrum.
        """
        r = np.asarray(r, dtype=float)
        if not (np.isfinite(R) and R > 0):
            raise ValueError(f"the hole's radius R must be positive, got {R!r}")
        if r.ndim != 1 or not np.all(np.isfinite(r)) or np.any(r < R):
            raise ValueError("r must be a 1-D array of finite radii at least R")
        return (R / r[:, None]) ** self.power[None, :]


def conformal_hole(n_modes: int) -> ConformalHole:
    """The ``n_modes`` slowest free modes of the conformal medium around a hole.

    Parameters
    ----------
    n_modes : int
        How many, at least 1.

    Returns
    -------
    ConformalHole
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, numbers.Integral) or n_modes < 1:
        raise ValueError(f"n_modes must be an integer >= 1, got {n_modes!r}")
    power = _M_MIN + np.arange(int(n_modes)) // 2
    return ConformalHole(power=power, harmonic=power + 1)
