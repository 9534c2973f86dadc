"""The elastic reference for a circular hole: how a rim displacement spreads outwards.

Setting
-------
An isotropic elastic plane with a hole of radius ``R``, in polar coordinates
``(r, theta)`` and displacement ``u = (u_r, u_theta)``. The rim ``r = R`` is moved by
one angular harmonic ``m``::

    u_r(R, theta) = U_r cos(m theta),   u_theta(R, theta) = U_t sin(m theta)

(the other parity, ``sin`` / ``-cos``, is the same field turned by ``pi/(2m)`` and has
the same radial functions; for ``m = 0`` the two are a uniform ``u_r`` and a uniform
``u_theta``). The medium obeys ``mu lap u + (lambda + mu) grad div u = 0``. Only
``lambda/mu = (3 - kappa)/(kappa - 1)`` enters, with the Kolosov constant
``kappa = 1/gamma`` of :func:`theory.elastic.elastic_gamma`: ``3 - 4 nu`` in plane
strain, ``(3 - nu)/(1 + nu)`` in plane stress. A two-dimensional packing's own Poisson
ratio is the plane-stress ``nu`` (``lambda/mu = 2 nu/(1 - nu)``); near jamming the bulk
modulus dwarfs the shear modulus and ``nu`` approaches 1 (the plane-strain counterpart
is 1/2). Both limits are ``kappa -> 1``, the incompressible medium; every formula below
stays finite there, so ``nu`` close to its limit is as well conditioned as any other.

The four solutions of each harmonic
-----------------------------------
Putting ``u_r = a r^s cos m theta``, ``u_theta = b r^s sin m theta`` into the
equations gives ``M(s) (a, b) = 0`` with ``det M(s) ∝ (s^2 - (m+1)^2)(s^2 - (m-1)^2)``
(:func:`theory.symbolic.hole_exponent_matrix`, :func:`theory.symbolic.hole_radial_expr`
derive all of this with sympy). For ``m >= 2`` there are four powers (Michell's
general solution), with ``(a, b)``::

    s = m + 1 :  (m + 1 - kappa, -(m + 1 + kappa))     grows
    s = m - 1 :  (1, -1)                                grows
    s = 1 - m :  (m - 1 + kappa, m - 1 - kappa)        decays
    s = -(m + 1) :  (1, 1)                              decays

The pair ``s = m - 1`` and ``s = -(m + 1)`` are the gradients of the harmonic potentials
``r^{+-m} cos m theta`` (divergence- and curl-free), hence independent of ``nu``; the
pair ``s = m + 1`` and ``s = 1 - m`` carry ``kappa``. ``m = 1`` is degenerate: ``s = 0``
is a double root with the single power solution ``(1, -1)`` (a rigid translation), and
the second is Kelvin's point-force field ``(1 - kappa ln r, kappa ln r)``; with
``r^2 (2 - kappa, -(2 + kappa))`` and ``r^-2 (1, 1)`` these are the four. ``m = 0``
decouples into ``u_r = a r + b/r`` and ``u_theta = c r + d/r`` (dilation and Lamé's
field, rigid rotation and a point torque), independent of ``nu``.

Far field
---------
For ``m >= 2`` the infinite plane keeps the two decaying solutions: the displacement
falls like ``r^-(m-1)`` (:func:`hole_decay_exponent`). ``m = 0`` decays like ``R/r``;
``m = 1`` has no field decaying at infinity that can take an arbitrary rim motion (a
net force, its far field ``ln r``), so ``R_out=None`` refuses it. The toolkit's
packings are periodic boxes, so one treatment holds for every ``m``: the annulus
``R <= r <= R_out`` with ``u = 0`` on ``r = R_out`` (the stand-in for the periodic far
field; ``R_out`` half the box in use). Its field tends to the infinite plane's as
``R_out`` grows: the growing solutions needed to cancel the decaying field at
``R_out`` change the field at a fixed ``r`` by a relative ``(r/R_out)^(2(m-1))`` for
``m >= 2`` and ``(r/R_out)^2`` for ``m = 0``.

Scaled basis
------------
With ``rho = R/r <= 1`` and ``q = r/R_out <= 1`` the four fields are carried as::

    e1 = rho^(m+1) (1, 1)
    e2 = rho^(m-1) (c tau, c tau - 1),       tau = 1 - rho^2,  c = (m - 1 + kappa)/(2 kappa)
    f1 = q^(m-1) (1, -1)
    f2 = q^(m-1) (tau'/delta + q^2, -tau'/delta),
                                             tau' = 1 - q^2,   1/delta = (m + 1 + kappa)/(2 kappa)

``e2`` is ``(s = 1 - m) - (s = -(m+1))`` and ``f2`` is ``(s = m - 1) - (s = m + 1)``,
each divided by the small difference of their directions, so that
``e1(R), e2(R) = (1, 1), (0, -1)`` and ``f1(R_out), f2(R_out) = (1, -1), (1, 0)``:
the 4x4 system (rim rows, outer rows) has O(1) entries, and no power exceeds 1 (small
ones underflow to 0 harmlessly), for every ``m`` and ``R_out/R``. For ``m = 1``
Kelvin's field replaces ``e2``, as ``(1, 0) - kappa ln(r/sqrt(R R_out)) (1, -1)``
divided by ``1 + kappa ln(R_out/R)/2``. Over ``m <= 200`` and ``nu`` up to its limits
the condition number is below 15 for ``R_out/R >= 10`` and below 300 for
``R_out/R >= 1.5`` (the worst case is ``m = 1`` near incompressibility); only in thin
annuli, where the four fields look alike, does it grow (1.6e4 at ``R_out/R = 1.1``,
2e8 at ``1 + 1e-4``). For ``m = 0``, ``G_0(r) = rho (1 - q^2)/(1 - (R/R_out)^2) I``
(``rho I`` in the infinite plane).

Transmission and projection
---------------------------
:func:`hole_field` is the 2x2 map ``G_m(r)`` from the rim coefficients ``(U_r, U_t)``
to those on the circle of radius ``r``. Its singular values
(:func:`hole_transmission`) are the ratios of RMS displacement on that circle to that
on the rim for the two principal rim fields of harmonic ``m``, each counted twice for
``m >= 1`` (two parities): the spectrum a measured radial transmission spectrum is set
beside. :func:`hole_projection` is the angle-averaged ``|u|^2`` of an orthonormal
basis (L2 over the annulus) of all fields with rim harmonics ``0..m_max``, averaged
over the basis: the hole's counterpart of :func:`theory.projection.projection_function`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from theory.elastic import elastic_gamma

__all__ = [
    "HoleTransmission",
    "hole_decay_exponent",
    "hole_field",
    "hole_projection",
    "hole_transmission",
]

# Gauss-Legendre nodes per panel of the radial quadrature (Notes of hole_projection:
# near the ends a panel spans one e-fold of the fastest exponential, further in the
# integrand is negligible or slow, so 20 nodes integrate every panel to rounding)
_GAUSS_NODES = 20


def _check_harmonic(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
    return int(value)


def _kappa(nu: float, plane: str) -> float:
    """The Kolosov constant ``1/gamma``, after checking ``nu`` for the plane."""
    upper = {"strain": 0.5, "stress": 1.0}.get(plane)
    if upper is None:
        raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")
    if not (-1.0 < nu < upper):
        raise ValueError(f"nu must lie in (-1, {upper}) in plane {plane}, got {nu!r}")
    return 1.0 / elastic_gamma(float(nu), plane=plane)


def _check_radii(R: float, R_out: float | None) -> tuple[float, float | None]:
    if not (math.isfinite(R) and R > 0):
        raise ValueError(f"R must be positive and finite, got {R!r}")
    if R_out is not None and not (math.isfinite(R_out) and R_out > R):
        raise ValueError(f"R_out must be finite and > R = {R!r} (or None), got {R_out!r}")
    return float(R), None if R_out is None else float(R_out)


def _check_r(r, R: float, R_out: float | None) -> np.ndarray:
    r = np.atleast_1d(np.asarray(r, dtype=float))
    if r.ndim != 1:
        raise ValueError(f"r must be a scalar or 1-D, got shape {r.shape}")
    top = math.inf if R_out is None else R_out
    if not np.all((r >= R) & (r <= top)):
        raise ValueError(f"r must lie in [R, R_out] = [{R!r}, {top!r}]")
    return r


def _basis(m: int, t: np.ndarray, T: float | None, kappa: float) -> np.ndarray:
    """The scaled fields of the module docstring at ``t = ln(r/R)``, shape (n, 2, n_basis).

    Columns ``e1, e2`` (``m = 1``: ``e1``, Kelvin's field) and, for ``T = ln(R_out/R)``
    finite, ``f1, f2``. ``m >= 1``.
    """
    one = np.ones_like(t)
    rho_m = np.exp(-(m - 1) * t)
    tau = -np.expm1(-2.0 * t)
    e1 = np.exp(-(m + 1) * t)
    cols = [np.stack([e1, e1], axis=-1)]
    if m == 1:
        if T is None:
            raise ValueError("m = 1 needs a finite R_out (its far field grows like log r)")
        # referred to the mid-annulus and divided by its largest size, so that a large
        # kappa (nu -> -1) does not unbalance the system
        log_term = kappa * (t - 0.5 * T)
        size = 1.0 + 0.5 * kappa * T
        cols.append(np.stack([(one - log_term) / size, log_term / size], axis=-1))
    else:
        c = (m - 1 + kappa) / (2.0 * kappa)
        cols.append(np.stack([rho_m * c * tau, rho_m * (c * tau - 1.0)], axis=-1))
    if T is not None:
        q_m = np.exp((m - 1) * (t - T))
        q2 = np.exp(2.0 * (t - T))
        tau_out = -np.expm1(2.0 * (t - T))
        inv_delta = (m + 1 + kappa) / (2.0 * kappa)
        cols.append(np.stack([q_m, -q_m], axis=-1))
        cols.append(
            np.stack([q_m * (tau_out * inv_delta + q2), -q_m * tau_out * inv_delta], axis=-1)
        )
    return np.stack(cols, axis=-1)


def _system(m: int, T: float | None, kappa: float) -> np.ndarray:
    """The scaled basis on the rim (and the outer circle): rows ``u_r(R), u_t(R)[, u_r(R_out),
    u_t(R_out)]``, columns the fields of :func:`_basis`."""
    ends = np.array([0.0] if T is None else [0.0, T])
    B = _basis(m, ends, T, kappa)
    return B.reshape(-1, B.shape[-1])


class _Harmonic:
    """``G_m`` for one ``m``: the coefficients of the scaled basis, solved once."""

    def __init__(self, m: int, R: float, R_out: float | None, kappa: float):
        self.m, self.R, self.kappa = m, R, kappa
        self.T = None if R_out is None else math.log(R_out / R)
        if m == 0:
            return
        system = _system(m, self.T, kappa)
        rhs = np.zeros((system.shape[0], 2))
        rhs[0, 0] = rhs[1, 1] = 1.0
        self.coefficients = np.linalg.solve(system, rhs)

    def field(self, r: np.ndarray) -> np.ndarray:
        t = np.log(r / self.R)
        if self.m == 0:
            g = np.exp(-t)
            if self.T is not None:
                g = g * np.expm1(2.0 * (t - self.T)) / math.expm1(-2.0 * self.T)
            return g[:, None, None] * np.eye(2)
        return _basis(self.m, t, self.T, self.kappa) @ self.coefficients


def hole_field(
    m: int,
    r,
    *,
    R: float,
    R_out: float | None = None,
    nu: float,
    plane: str = "strain",
) -> np.ndarray:
    """``G_m(r)``: the rim-to-radius-``r`` displacement map of harmonic ``m``.

    Parameters
    ----------
    m : int
        Angular harmonic, ``m >= 0`` (``m = 1`` needs a finite ``R_out``).
    r : float or array_like, shape (n_r,)
        Radii, ``R <= r <= R_out`` (``r >= R`` for the infinite plane).
    R : float
        Hole radius, ``R > 0``.
    R_out : float or None, optional
        Radius of the clamped outer circle, ``> R`` (half the periodic box in use);
        ``None`` (default) for the infinite plane with only decaying solutions.
    nu : float
        Poisson ratio: in ``(-1, 1/2)`` for plane strain, ``(-1, 1)`` for plane stress.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress (fixes ``kappa``, module docstring). Default
        "strain".

    Returns
    -------
    ndarray, shape (n_r, 2, 2)
        Column ``j`` is the field for the unit rim coefficient ``j`` (0: ``U_r = 1``;
        1: ``U_t = 1``); rows are the coefficients of ``cos m theta`` in ``u_r`` and of
        ``sin m theta`` in ``u_theta`` at each ``r`` (``m = 0``: uniform ``u_r`` and
        ``u_theta``). ``G_m(R)`` is the identity, ``G_m(R_out) = 0``.

    Raises
    ------
    ValueError
        For a negative or non-integer ``m``, ``R <= 0``, ``R_out <= R``, ``r`` outside
        the annulus, ``nu`` out of range, or ``m = 1`` with ``R_out=None``.
    """
    m = _check_harmonic(m, "m")
    R, R_out = _check_radii(R, R_out)
    kappa = _kappa(nu, plane)
    r = _check_r(r, R, R_out)
    if m == 1 and R_out is None:
        raise ValueError("m = 1 needs a finite R_out (its far field grows like log r)")
    return _Harmonic(m, R, R_out, kappa).field(r)


def hole_decay_exponent(m: int) -> int:
    """The far-field power of harmonic ``m`` in the infinite plane: ``|u| ~ r^-p``.

    Parameters
    ----------
    m : int
        Angular harmonic, ``m = 0`` or ``m >= 2``.

    Returns
    -------
    int
        ``m - 1`` for ``m >= 2`` (the ``s = 1 - m`` solution), 1 for ``m = 0``.

    Raises
    ------
    ValueError
        For ``m = 1`` (no decaying field: its far field grows like ``ln r``) or a bad ``m``.
    """
    m = _check_harmonic(m, "m")
    if m == 1:
        raise ValueError("m = 1 has no decaying far field (it grows like log r)")
    return 1 if m == 0 else m - 1


@dataclass(frozen=True)
class HoleTransmission:
    """Singular values of ``G_m(r)`` for ``m = 0..m_max``: the hole's transmission spectrum.

    Attributes
    ----------
    r : ndarray, shape (n_r,)
        Radii.
    R : float
        Hole radius.
    R_out : float or None
        Clamped outer radius (``None``: infinite plane).
    nu : float
        Poisson ratio.
    plane : str
        "strain" or "stress".
    m : ndarray of int, shape (n_m,)
        Harmonics ``0..m_max``.
    multiplicity : ndarray of int, shape (n_m,)
        1 for ``m = 0``, 2 for ``m >= 1`` (the two parities).
    sigma : ndarray, shape (n_r, n_m, 2)
        The two singular values of ``G_m(r)``, descending: RMS displacement on the
        circle of radius ``r`` over that on the rim, for the two principal rim fields.
    """

    r: np.ndarray
    R: float
    R_out: float | None
    nu: float
    plane: str
    m: np.ndarray
    multiplicity: np.ndarray
    sigma: np.ndarray

    @property
    def n_total(self) -> int:
        """Number of rim fields counted, ``2 + 4 m_max``."""
        return int(2 * self.multiplicity.sum())

    def spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        """The full spectrum, each singular value repeated by its multiplicity, descending.

        Returns
        -------
        values : ndarray, shape (n_r, n_total)
            Descending at each ``r``.
        m : ndarray of int, shape (n_r, n_total)
            The harmonic of each value (order changes with ``r``).
        """
        reps = np.repeat(np.arange(len(self.m)), self.multiplicity)
        values = self.sigma[:, reps, :].reshape(len(self.r), -1)
        labels = np.broadcast_to(np.repeat(self.m[reps], 2), values.shape)
        order = np.argsort(-values, axis=1, kind="stable")
        return np.take_along_axis(values, order, 1), np.take_along_axis(labels, order, 1)


def _harmonics(m_max: int, R: float, R_out: float | None, kappa: float) -> list[_Harmonic]:
    m_max = _check_harmonic(m_max, "m_max")
    if R_out is None and m_max >= 1:
        raise ValueError("m_max >= 1 needs a finite R_out (m = 1 grows like log r)")
    return [_Harmonic(m, R, R_out, kappa) for m in range(m_max + 1)]


def hole_transmission(
    r,
    *,
    R: float,
    m_max: int,
    R_out: float | None = None,
    nu: float,
    plane: str = "strain",
) -> HoleTransmission:
    """The transmission spectrum of the hole: singular values of ``G_m(r)``, ``m <= m_max``.

    Parameters
    ----------
    r : float or array_like, shape (n_r,)
        Radii, ``R <= r <= R_out``.
    R : float
        Hole radius, ``R > 0``.
    m_max : int
        Largest harmonic, ``m_max >= 0``.
    R_out : float or None, optional
        Clamped outer radius, ``> R``; ``None`` (the infinite plane) only with
        ``m_max = 0``, as ``m = 1`` needs a finite one.
    nu : float
        Poisson ratio: in ``(-1, 1/2)`` for plane strain, ``(-1, 1)`` for plane stress.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress. Default "strain".

    Returns
    -------
    HoleTransmission
        ``sigma[:, k]`` for ``m = k``; :meth:`HoleTransmission.spectrum` flattens it.

    Raises
    ------
    ValueError
        For bad ``R``, ``R_out``, ``r``, ``m_max`` or ``nu``.
    """
    R, R_out = _check_radii(R, R_out)
    kappa = _kappa(nu, plane)
    r = _check_r(r, R, R_out)
    harmonics = _harmonics(m_max, R, R_out, kappa)
    sigma = np.stack([np.linalg.svd(h.field(r), compute_uv=False) for h in harmonics], axis=1)
    m = np.arange(len(harmonics))
    return HoleTransmission(r, R, R_out, float(nu), plane, m, np.where(m == 0, 1, 2), sigma)


def _log_panels(T: float, h0: float) -> np.ndarray:
    """Panel edges on ``[0, T]``: width ``h0`` at both ends, doubling towards the middle."""
    half = 0.5 * T
    left, width = [0.0], h0
    while left[-1] + width < half:
        left.append(left[-1] + width)
        width = left[-1]  # the next panel is as wide as its distance from the end
    left.append(half)
    edges = np.array(left)
    return np.concatenate([edges, T - edges[-2::-1]])


def hole_projection(
    r,
    *,
    R: float,
    m_max: int,
    R_out: float,
    nu: float,
    plane: str = "strain",
) -> np.ndarray:
    """The elastic radial projection function ``f(r)`` of the annulus ``R < r < R_out``.

    Take the ``n_total = 2 + 4 m_max`` fields with rim harmonics ``0..m_max`` (both
    parities), made orthonormal in L2 over the annulus (area measure);
    ``f(r) = (1/n_total) sum`` over that basis of the angle-averaged ``|u|^2``, so that
    ``int_R^R_out f(r) 2 pi r dr = 1``.

    Parameters
    ----------
    r : float or array_like, shape (n_r,)
        Radii, ``R <= r <= R_out``.
    R : float
        Hole radius, ``R > 0``.
    m_max : int
        Largest harmonic, ``m_max >= 0``.
    R_out : float
        Clamped outer radius, ``> R`` (required: the basis is normalised over the
        annulus).
    nu : float
        Poisson ratio: in ``(-1, 1/2)`` for plane strain, ``(-1, 1)`` for plane stress.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress. Default "strain".

    Returns
    -------
    ndarray, shape (n_r,)
        ``f(r)``, per unit area.

    Raises
    ------
    ValueError
        For bad ``R``, ``R_out`` (``None`` included), ``r``, ``m_max`` or ``nu``.

    Notes
    -----
    Fields of different ``m`` or parity are orthogonal on every circle, so the
    orthonormalisation is one 2x2 Gram matrix per ``m``,
    ``A_m = int G_m^T G_m r dr``; a field ``G_m c`` has squared norm ``pi c^T A_m c``
    (``2 pi`` for ``m = 0``) and the basis contributes
    ``(multiplicity / 2 pi) tr(G_m A_m^-1 G_m^T)`` to ``n_total f``. ``A_m`` is
    integrated in ``t = ln(r/R)`` (``r dr = r^2 dt``) by Gauss-Legendre on panels of
    width ``1/(2(m+1))`` at both ends (one e-fold of ``|G_m|^2``, which varies like
    ``e^{-+2(m+1) t}`` there), doubling towards the middle.
    """
    if R_out is None:
        raise ValueError("R_out must be given: the projection is normalised over the annulus")
    R, R_out = _check_radii(R, R_out)
    kappa = _kappa(nu, plane)
    r = _check_r(r, R, R_out)
    harmonics = _harmonics(m_max, R, R_out, kappa)
    T = math.log(R_out / R)
    x, w = np.polynomial.legendre.leggauss(_GAUSS_NODES)
    total = np.zeros(len(r))
    for h in harmonics:
        edges = _log_panels(T, 0.5 / (h.m + 1))
        lo, width = edges[:-1, None], np.diff(edges)[:, None]
        t = (lo + 0.5 * width * (x + 1.0)).ravel()
        weights = (0.5 * width * w).ravel()
        nodes_r = R * np.exp(t)
        # A_m = F^T F with F the weighted samples; F = QU gives tr(G A^-1 G^T) as
        # |G U^-1|^2, a sum of squares, without squaring cond(A_m) (4e5 for m = 1
        # at R_out/R = 1e4: the far field is nearly a translation)
        F = np.sqrt(weights * nodes_r**2)[:, None, None] * h.field(nodes_r)
        U = np.linalg.qr(F.reshape(-1, 2), mode="r")
        Y = np.linalg.solve(U.T, h.field(r)[..., None])  # rows y of G U^-1: U^T y = g
        multiplicity = 1 if h.m == 0 else 2
        total += multiplicity / (2.0 * math.pi) * np.sum(Y**2, axis=(1, 2, 3))
    return total / (2 + 4 * (len(harmonics) - 1))
