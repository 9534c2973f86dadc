"""The elastic reference: an isotropic elastic strip, periodic along its faces.

Coordinates follow the paper's equation (elasticProfile): ``x`` along the faces
(periodic with period ``W``; the toolkit's y) and ``z`` into the medium from the
driven face (the toolkit's depth x). Displacements ``u = (u_x, u_z)``.

Decaying solutions
------------------
Plane elasticity ``mu lap u + (lambda + mu) grad div u = 0`` has, for each
wavenumber ``k = 2 pi n / W > 0``, two solutions decaying into ``z > 0`` at rate
``|k|``: in complex form ``u = e^{ikx - kz} [U + k z M U]`` with
``U = (P, R)`` and, substituting into the Navier equations (the ``z e^{-kz}``
terms force ``S = i Q``; the rest gives ``(lambda + mu)(iP + S - R) = -2 i mu Q``)::

    M = gamma [[-1, -i], [-i, 1]],   gamma = (lambda + mu) / (lambda + 3 mu),

``gamma = 1/(3 - 4 nu)`` in plane strain and ``(1 + nu)/(3 - nu)`` in plane stress.
With ``P = A_x - i B_x`` and ``R = A_z - i B_z`` this is the paper's
``e^{-kz} [(A cos kx + B sin kx) + k z (B' cos kx + A' sin kx)]`` with::

    B'_x = -gamma (A_x + B_z),   A'_x = gamma (A_z - B_x),
    B'_z =  gamma (A_z - B_x),   A'_z = gamma (A_x + B_z).

Four independent amplitudes (``A_x, A_z, B_x, B_z``) per rate: to hold ``p``
modes takes on average ``n = p/4``, i.e. ``kappa = (p/4)(2 pi / W) = pi p / (2W)``.

Finite strip
------------
A strip of depth ``R`` driven on ``z = 0`` and traction-free on ``z = R`` is
solved in the basis of the two solutions decaying from ``z = 0`` (scaled to 1
there) and their mirror images ``(u_x, -u_z)(R - z)`` decaying from ``z = R``
(scaled to 1 there). The growing amplitudes are carried as
``e^{-kR}`` times an O(1) unknown, so the 4x4 system contains only ``e^{-2kR}``
(which may underflow to 0 harmlessly) and O(kR) entries: it is well
conditioned for every ``kR``, and the transmission is returned as
``e^{-kR}`` times an O(kR) matrix, so it never overflows or underflows either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from packings.regression import LineFit, fit_line

__all__ = [
    "StripTransmission",
    "elastic_coefficients",
    "elastic_gamma",
    "elastic_profile",
    "elastic_rates",
    "elastic_slope",
    "elastic_slope_deviation",
    "strip_transmission",
]


def elastic_gamma(nu, *, plane: str = "strain"):
    """``gamma = (lambda + mu)/(lambda + 3 mu)`` from the Poisson ratio.

    ``1/(3 - 4 nu)`` (plane strain) or ``(1 + nu)/(3 - nu)`` (plane stress); works on
    floats, arrays and sympy expressions alike.
    """
    if plane == "strain":
        return 1 / (3 - 4 * nu)
    if plane == "stress":
        return (1 + nu) / (3 - nu)
    raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")


def elastic_coefficients(A, B, *, nu, plane: str = "strain") -> tuple[np.ndarray, np.ndarray]:
    """The amplitudes ``A'`` and ``B'`` of the paper's equation (elasticProfile).

    Parameters
    ----------
    A, B : array_like, shape (2,)
        ``(A_x, A_z)`` and ``(B_x, B_z)``: the displacement imposed on ``z = 0`` is
        ``A cos kx + B sin kx`` (floats or sympy expressions).
    nu : float
        Poisson ratio.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress (fixes ``gamma``, :func:`elastic_gamma`). Default
        "strain".

    Returns
    -------
    A_prime, B_prime : ndarray, shape (2,)
        ``(A'_x, A'_z)`` and ``(B'_x, B'_z)`` (module docstring), for ``k > 0``.
    """
    g = elastic_gamma(nu, plane=plane)
    (ax, az), (bx, bz) = A, B
    A_prime = np.array([g * (az - bx), g * (ax + bz)])
    B_prime = np.array([-g * (ax + bz), g * (az - bx)])
    return A_prime, B_prime


def elastic_profile(
    x: np.ndarray, z: np.ndarray, *, k: float, A, B, nu: float, plane: str = "strain"
) -> np.ndarray:
    """Displacement of a half-space ``z >= 0`` with ``A cos kx + B sin kx`` imposed at z = 0.

    ``e^{-|k| z} [(A cos kx + B sin kx) + |k| z (B' cos kx + A' sin kx)]``.

    Parameters
    ----------
    x, z : array_like, broadcastable
        Position along the face and depth (``z >= 0``).
    k : float
        Wavenumber, ``k > 0`` (``2 pi n / W``); the decay rate is ``k``.
    A, B : array_like, shape (2,)
        ``(A_x, A_z)`` and ``(B_x, B_z)``: the displacement imposed on ``z = 0``.
    nu : float
        Poisson ratio.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress (fixes ``gamma``, :func:`elastic_gamma`). Default
        "strain".

    Returns
    -------
    ndarray, shape broadcast(x, z) + (2,)
        ``(u_x, u_z)``.
    """
    if not k > 0:
        raise ValueError(f"k must be positive, got {k!r}")
    A, B = np.asarray(A, float), np.asarray(B, float)
    Ap, Bp = elastic_coefficients(A, B, nu=nu, plane=plane)
    x, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float))
    c, s = np.cos(k * x)[..., None], np.sin(k * x)[..., None]
    kz = (k * z)[..., None]
    return np.exp(-kz) * ((A * c + B * s) + kz * (Bp * c + Ap * s))


def elastic_rates(n_max: int, *, W: float) -> tuple[np.ndarray, np.ndarray]:
    """The staircase of decay rates of a finite elastic strip, labelled like the modes.

    Each ``n = 1..n_max`` gives four solutions decaying from the left face
    (``kappa = +2 pi n / W``) and four from the right (``-2 pi n / W``); ``n = 0``
    gives four of rate 0 (two translations, a shear and a stretch linear in depth).
    Sorted by rate and labelled symmetrically, the ``L = 4 n_max + 2`` labels on
    each side are the half-integers ``p = +-1/2, +-3/2, ...``, so each step of four
    is centred on the line ``kappa = pi p / (2W)``.

    Parameters
    ----------
    n_max : int
        Largest wavenumber index ``n`` (``k = 2 pi n / W``), ``n_max >= 0``.
    W : float
        Width of the strip (the period along its faces).

    Returns
    -------
    p : ndarray, shape (8 n_max + 4,)
        Mode labels, the half-integers ``-(L - 1/2) .. L - 1/2``, ascending.
    kappa : ndarray, shape (8 n_max + 4,)
        Decay rates of the modes ``p`` (1/length), non-decreasing: positive for
        modes decaying from the left face, negative from the right.
    """
    n = np.concatenate([np.zeros(2, int), np.repeat(np.arange(1, n_max + 1), 4)])
    kappa_pos = 2.0 * np.pi * n / W  # p = 1/2, 3/2, ...
    p_pos = np.arange(len(n)) + 0.5
    return np.concatenate([-p_pos[::-1], p_pos]), np.concatenate([-kappa_pos[::-1], kappa_pos])


def elastic_slope_deviation(n_max: int) -> float:
    """Exact relative deviation of the least-squares slope of the staircase from pi/(2W).

    Over a step centred on ``4n`` the staircase minus the line is
    ``-(pi/2W)(p - 4n)``, so ``sum p (kappa - pi p/2W) = -(pi/2W) 5 (2 n_max + 1)``
    while ``sum p^2 = L (4 L^2 - 1)/6`` with ``L = 4 n_max + 2``: the slope is
    ``(pi/2W)(1 - 15/(4 L^2 - 1))``, 2.1e-3 low at ``n_max = 10``.
    """
    L = 4 * n_max + 2
    return -15.0 / (4.0 * L * L - 1.0)


def elastic_slope(n_max: int, *, W: float) -> LineFit:
    """Least-squares line ``kappa = chi p + kappa_0`` through :func:`elastic_rates`.

    Parameters
    ----------
    n_max : int
        Largest wavenumber index of the staircase, ``n_max >= 0``.
    W : float
        Width of the strip (the period along its faces).

    Returns
    -------
    packings.regression.LineFit
        ``slope`` is ``chi``, ``(pi/2W)(1 + elastic_slope_deviation(n_max))``;
        ``intercept`` is ``kappa_0``, 0 by symmetry.
    """
    p, kappa = elastic_rates(n_max, W=W)
    return fit_line(p, kappa)


@dataclass(frozen=True)
class StripTransmission:
    """Displacement on the free face per unit displacement imposed on the driven face.

    For complex amplitudes of ``e^{ikx}``, ``U(z = R) = T U(z = 0)`` with
    ``T = exp(log_scale) * scaled``.

    Attributes
    ----------
    k : float
    depth : float
        ``R``.
    nu : float
    log_scale : float
        ``-k R``.
    scaled : ndarray, complex, shape (2, 2)
        ``e^{kR} T``, entries O(kR).
    """

    k: float
    depth: float
    nu: float
    log_scale: float
    scaled: np.ndarray

    @property
    def matrix(self) -> np.ndarray:
        """``T``, shape (2, 2) (underflows to 0 past ``kR ~ 740``)."""
        return math.exp(self.log_scale) * self.scaled

    @property
    def log_singular_values(self) -> np.ndarray:
        """``ln`` of the singular values of ``T``, descending, shape (2,); never underflow."""
        return self.log_scale + np.log(np.linalg.svd(self.scaled, compute_uv=False))


def _decay_matrix(gamma: float) -> np.ndarray:
    """``M`` of the module docstring: ``u = e^{-kz}(I + kz M) U``."""
    return gamma * np.array([[-1.0, -1.0j], [-1.0j, 1.0]])


def strip_transmission(
    k: float, depth: float, *, nu: float, plane: str = "strain"
) -> StripTransmission:
    """Transmission of a strip of depth ``R`` driven on ``z = 0``, traction-free on ``z = R``.

    Parameters
    ----------
    k : float
        Wavenumber, ``k >= 0`` (``k = 0``: rigid translation, ``T = I``; ``-k`` gives the
        complex conjugate).
    depth : float
        ``R > 0``.
    nu : float
        Poisson ratio, ``-1 < nu < 1/2``.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress (fixes ``gamma``, :func:`elastic_gamma`). Default
        "strain".

    Returns
    -------
    StripTransmission
        The transmission matrix ``T`` as ``exp(log_scale) * scaled``.

    Raises
    ------
    ValueError
        For ``k < 0``, ``depth <= 0`` or ``nu`` outside ``(-1, 1/2)``.

    Notes
    -----
    Unknowns: ``U_d`` (solutions decaying from ``z = 0``) and ``e^{-kR} V_g``
    (mirror solutions decaying from ``z = R``). Rows: displacement at ``z = 0``;
    traction at ``z = R``, divided by ``mu k e^{-kR}``. With ``Pi = diag(1, -1)``,
    ``D_z = diag(1, lambda/mu + 2)``, ``D_x = [[0, i], [i lambda/mu, 0]]`` (traction
    ``t / mu = D_z du/dz + k D_x u``) and ``E = I + kR M``::

        [ I                                   e^{-2kR} Pi E     ] [U_d]   [U_0]
        [ D_z (M - I - kR M) + D_x E          D_x Pi - D_z Pi (M - I)] [V_g] = [ 0 ]

    and ``e^{kR} U(R) = E U_d + Pi V_g``. No entry exceeds O(kR).
    """
    if not (k >= 0 and depth > 0):
        raise ValueError(f"need k >= 0 and depth > 0, got k={k!r}, depth={depth!r}")
    if not (-1.0 < nu < 0.5):
        raise ValueError(f"nu must lie in (-1, 1/2), got {nu!r}")
    if k == 0:
        return StripTransmission(k, depth, nu, 0.0, np.eye(2, dtype=complex))
    g = elastic_gamma(nu, plane=plane)
    lam = (3.0 * g - 1.0) / (1.0 - g)  # lambda/mu from gamma (plane stress: lambda*)
    kR = k * depth
    eye = np.eye(2, dtype=complex)
    M = _decay_matrix(g)
    Pi = np.diag([1.0, -1.0]).astype(complex)
    Dz = np.diag([1.0, lam + 2.0]).astype(complex)
    Dx = np.array([[0.0, 1.0j], [1.0j * lam, 0.0]])
    E = eye + kR * M
    system = np.block(
        [
            [eye, math.exp(-2.0 * kR) * (Pi @ E)],
            [Dz @ (M - eye - kR * M) + Dx @ E, Dx @ Pi - Dz @ Pi @ (M - eye)],
        ]
    )
    rhs = np.vstack([eye, np.zeros((2, 2))])
    sol = np.linalg.solve(system, rhs)  # columns: unit U_0 along u_x, u_z
    scaled = E @ sol[:2] + Pi @ sol[2:]
    return StripTransmission(k, depth, nu, -kR, scaled)
