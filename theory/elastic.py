"""The elastic reference: an isotropic elastic strip (2D) or slab (3D), periodic along its faces.

Coordinates follow the paper's equation (elasticProfile): ``x`` along the faces
(periodic with period ``W``; the toolkit's y) and ``z`` into the medium from the
driven face (the toolkit's depth x). Displacements ``u = (u_x, u_z)``. The slab
(``dim=3``) has two coordinates ``x, y`` along its faces, periodic on a ``W x W``
square, and ``u = (u_x, u_y, u_z)``.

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

The slab (three dimensions)
---------------------------
Wave vectors along the faces lie on the square lattice ``q = (2 pi / W)(n_1, n_2)``.
For ``q != 0`` turn the in-face axes so that ``xi`` runs along ``qhat = q / |q|`` and
``eta`` along ``qhat_perp = (-qhat_y, qhat_x)``. A solution ``e^{i |q| xi} f(z)``
does not depend on ``eta``, so ``div u = d_xi u_xi + d_z u_z`` and the Navier
equation ``mu lap u + (lambda + mu) grad div u = 0`` splits in two:

(a) ``(u_xi, u_z)`` obey exactly the strip's equations with the true ``lambda`` and
    ``mu`` (3D elasticity with no dependence on ``eta`` is plane strain):
    ``gamma = 1/(3 - 4 nu)``, the two solutions above with ``k = |q|``;
(b) the antiplane shear ``u_eta`` obeys ``mu lap u_eta = 0`` (``d_eta div u = 0``):
    ``u_eta = e^{i q.r - |q| z}``, with no ``z e^{-|q| z}`` term.

So each ``q != 0`` has three solutions decaying at rate ``|q|``; in the ``(x, y, z)``
frame ``u = e^{i q.r - |q| z} [U + |q| z M(q) U]`` with (``qhat`` a column)::

    M(q) = gamma [[-qhat qhat^T, -i qhat], [-i qhat^T, 1]],

the strip's ``M`` for ``qhat = 1``, with the antiplane direction ``(qhat_perp, 0)``
as null vector. In the real form ``A cos q.r + B sin q.r + |q| z (B' cos q.r +
A' sin q.r)`` (:func:`elastic_coefficients` with ``q``), ``A'`` and ``B'`` are the
strip's with ``A_x -> qhat . A``, ``B_x -> qhat . B``, their x components laid along
``qhat``; the antiplane parts of ``A`` and ``B`` contribute nothing.

Counting the modes
------------------
A real field pairs the amplitudes at ``q`` and ``-q`` (``U(-q) = conj U(q)``), so a
pair ``+-n != 0`` carries ``2 dim`` real amplitudes per face: ``dim`` per lattice
point ``n`` of ``Z^d``, ``d = dim - 1`` (strip: 2 per ``n in Z``, i.e. the four per
``|n|`` above; slab: 3 per ``n in Z^2``). ``q = 0`` gives ``2 dim`` modes of rate 0,
``dim`` translations and ``dim`` fields linear in depth (the shears ``u_x = z``,
``u_y = z`` and the stretch ``u_z = z``), ``dim`` counted to each face. The modes
decaying from one face at rate ``<= kappa`` thus number ``dim N_d(kappa W / 2 pi)``,
``N_d(r)`` the lattice points of ``Z^d`` in the closed ball of radius ``r``; with
``N_d(r) ~ V_d r^d`` (``V_1 = 2``, ``V_2 = pi``) the label ``p`` (the count) gives
the smooth law of :func:`elastic_rate_law`::

    strip:  p ~ 2 kappa W / pi,                kappa_p ~ pi p / (2W)           (linear in p)
    slab:   p ~ 3 kappa^2 W^2 / (4 pi),        kappa_p ~ sqrt(4 pi p / 3) / W  (like sqrt p)

Its error is the Gauss circle problem's boundary term. The unit cells centred on
the lattice points have half-diagonal ``sqrt(d)/2``, so those of the points with
``|n| <= r`` lie inside the ball of radius ``r + sqrt(d)/2`` and those with
``|n| < r`` cover the ball of radius ``r - sqrt(d)/2``::

    V_d (r - sqrt(d)/2)^d  <=  N_d(r^-)  <=  N_d(r)  <=  V_d (r + sqrt(d)/2)^d,

an O(r^{d-1}) term, relative O(1/r) (slab: ``|N_2(m)/(pi m^2) - 1| <= sqrt(2)/m +
1/(2 m^2)``). A mode at lattice radius ``r`` has its label between
``dim N_d(r^-)`` and ``dim N_d(r)``, so the law lies within ``sqrt(d)/2`` of ``r``:
``|kappa_p - law(p)| < (2 pi / W) sqrt(d) / 2`` for every ``p`` (strip ``pi / W``,
slab ``sqrt(2) pi / W``), a fixed width about a law that grows without bound.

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

Finite slab
-----------
The traction on a face ``z = const`` is ``t_i = sigma_iz = mu (d_i u_z + d_z u_i) +
lambda delta_iz div u``. In the turned frame ``(xi, eta, z)`` the in-plane block of
the slab's transmission is the strip's at ``k = |q|`` (plane strain), and the
antiplane shear solves ``u_eta'' = q^2 u_eta`` with ``u_eta(0) = 1`` and
``t_eta = mu u_eta'(R) = 0``::

    u_eta(z) = cosh(|q| (R - z)) / cosh(|q| R)
             = [e^{-|q| z} + e^{-|q| R} e^{-|q| (R - z)}] / (1 + e^{-2 |q| R}),

so ``T_eta = 1/cosh(|q| R) = e^{-|q| R} 2 / (1 + e^{-2 |q| R})``, carried with the same
``e^{-|q| R}`` as the in-plane block (and, like it, a sum of a solution decaying
from ``z = 0`` and one decaying from ``z = R``). Back in ``(x, y, z)``::

    T = Q T_turned Q^T,   Q = [[qhat_x, -qhat_y, 0], [qhat_y, qhat_x, 0], [0, 0, 1]]

(the columns of ``Q`` are ``xi, eta, z``). ``q = 0`` is a rigid translation,
``T = I``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from packings.regression import LineFit, fit_line

__all__ = [
    "StripTransmission",
    "elastic_coefficients",
    "elastic_gamma",
    "elastic_profile",
    "elastic_rate_law",
    "elastic_rates",
    "elastic_slope",
    "elastic_slope_deviation",
    "strip_field",
    "strip_transmission",
]

# V_d, the volume of the unit ball of Z^d's space, d = dim - 1 (module docstring)
_BALL_VOLUME = {2: 2.0, 3: math.pi}


def _check_dim(dim) -> int:
    """``dim`` if it is 2 (the strip) or 3 (the slab); a ValueError otherwise."""
    if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or dim not in (2, 3):
        raise ValueError(f"dim must be 2 (strip) or 3 (slab), got {dim!r}")
    return int(dim)


def _check_plane(plane: str, dim: int) -> None:
    """A slab is true 3D elasticity: its in-plane problem is plane strain, never stress."""
    if dim == 3 and plane != "strain":
        raise ValueError(
            f"dim=3 is 3D elasticity (plane strain in the q-z plane), got plane={plane!r}"
        )


def _direction(q) -> tuple:
    """``qhat = q / |q|`` of a nonzero in-face wave vector ``q = (q_x, q_y)``.

    Works on floats and on sympy expressions (then ``|q|`` is the exact root).
    """
    if np.shape(q) != (2,):
        raise ValueError(f"the slab's wave vector is q = (q_x, q_y), got shape {np.shape(q)}")
    qx, qy = q
    try:
        norm = math.hypot(qx, qy)
    except TypeError:  # symbolic
        norm = (qx * qx + qy * qy) ** Fraction(1, 2)
    if norm == 0:
        raise ValueError("the slab's wave vector q must be nonzero here")
    return qx / norm, qy / norm


def elastic_gamma(nu, *, plane: str = "strain"):
    """``gamma = (lambda + mu)/(lambda + 3 mu)`` from the Poisson ratio.

    ``1/(3 - 4 nu)`` (plane strain, and the slab's in-plane problem) or
    ``(1 + nu)/(3 - nu)`` (plane stress); works on floats, arrays and sympy
    expressions alike.
    """
    if plane == "strain":
        return 1 / (3 - 4 * nu)
    if plane == "stress":
        return (1 + nu) / (3 - nu)
    raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")


def elastic_coefficients(
    A, B, *, nu, plane: str = "strain", q: Sequence | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The amplitudes ``A'`` and ``B'`` of the paper's equation (elasticProfile).

    Parameters
    ----------
    A, B : array_like, shape (2,) or (3,)
        The displacement imposed on ``z = 0`` is ``A cos kx + B sin kx`` with
        ``(A_x, A_z)`` and ``(B_x, B_z)`` (strip), or ``A cos q.r + B sin q.r`` with
        ``(A_x, A_y, A_z)`` and ``(B_x, B_y, B_z)`` (slab, with ``q``); floats or sympy
        expressions.
    nu : float
        Poisson ratio.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress (fixes ``gamma``, :func:`elastic_gamma`); a slab
        takes only "strain". Default "strain".
    q : array_like, shape (2,), optional
        The slab's in-face wave vector ``(q_x, q_y)``, nonzero (floats or sympy
        expressions); only its direction enters (module docstring, "The slab"). None
        (default): the strip, ``k > 0``.

    Returns
    -------
    A_prime, B_prime : ndarray, shape (2,) or (3,)
        ``(A'_x, A'_z)`` and ``(B'_x, B'_z)`` (module docstring), for ``k > 0``; with
        ``q``, ``(A'_x, A'_y, A'_z)`` and ``(B'_x, B'_y, B'_z)`` of
        ``e^{-|q| z} [A cos q.r + B sin q.r + |q| z (B' cos q.r + A' sin q.r)]``.

    Raises
    ------
    ValueError
        For amplitudes of the wrong length, a ``q`` that is not a nonzero pair, or
        plane stress in a slab.
    """
    n = 2 if q is None else 3
    if np.shape(A) != (n,) or np.shape(B) != (n,):
        raise ValueError(
            f"A and B need {n} components ({'slab, with q' if q is not None else 'strip'}),"
            f" got shapes {np.shape(A)} and {np.shape(B)}"
        )
    if q is not None:  # the strip's formulas in the plane of q (module docstring)
        _check_plane(plane, 3)
        c, s = _direction(q)
        (ax, ay, az), (bx, by, bz) = A, B
        Ap, Bp = elastic_coefficients((c * ax + s * ay, az), (c * bx + s * by, bz), nu=nu)
        return np.array([c * Ap[0], s * Ap[0], Ap[1]]), np.array([c * Bp[0], s * Bp[0], Bp[1]])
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


def elastic_rates(n_max: int, *, W: float, dim: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The staircase of decay rates of a finite elastic strip or slab, labelled like the modes.

    Each lattice point ``n`` of ``Z^(dim-1)`` with ``|n| <= n_max`` (the strip: the
    ``2 n_max + 1`` integers ``-n_max..n_max``; the slab: every ``n = (n_1, n_2)`` in
    the closed disc ``n_1^2 + n_2^2 <= n_max^2``) carries ``dim`` modes decaying from
    the left face (``kappa = +2 pi |n| / W``) and ``dim`` from the right
    (``-2 pi |n| / W``); ``n = 0`` gives the ``2 dim`` modes of rate 0 (translations,
    shears and a stretch linear in depth), ``dim`` on each side (module docstring,
    "Counting the modes"). The disc is complete: every rate up to ``2 pi n_max / W``
    is there with its full multiplicity. Sorted by rate and labelled symmetrically,
    the ``L`` labels on each side are the half-integers ``p = +-1/2, +-3/2, ...``.

    Strip: ``L = 4 n_max + 2``, each step of four centred on ``kappa = pi p / (2W)``.
    Slab: ``L = 3 N_2(n_max)`` (``N_2`` the lattice points in the disc, ``~ pi
    n_max^2``), and the steps follow ``kappa ~ sqrt(4 pi p / 3) / W`` (the number of
    modes of rate below ``kappa`` on one side is ``~ 3 kappa^2 W^2 / (4 pi)``): ``kappa_p``
    grows like ``sqrt(p)``, against the strip's linear law. Either law is
    :func:`elastic_rate_law`, and ``|kappa_p - law(p)| < (pi / W) sqrt(dim - 1)``.

    Parameters
    ----------
    n_max : int
        Radius of the lattice disc, in units of ``2 pi / W``; ``n_max >= 0``.
    W : float
        Width of the strip, or side of the slab's square cross-section (the period
        along its faces).
    dim : {2, 3}, optional
        2 (default): the strip; 3: the slab.

    Returns
    -------
    p : ndarray, shape (2 L,)
        Mode labels, the half-integers ``-(L - 1/2) .. L - 1/2``, ascending
        (``2 L = 8 n_max + 4`` for the strip).
    kappa : ndarray, shape (2 L,)
        Decay rates of the modes ``p`` (1/length), non-decreasing: positive for
        modes decaying from the left face, negative from the right.

    Raises
    ------
    ValueError
        For ``dim`` other than 2 or 3, or ``n_max < 0``.
    """
    dim = _check_dim(dim)
    if not n_max >= 0:
        raise ValueError(f"n_max must be >= 0, got {n_max!r}")
    lattice = np.indices((2 * n_max + 1,) * (dim - 1)) - n_max
    n2 = (lattice * lattice).sum(axis=0).ravel()
    n2 = np.sort(n2[n2 <= n_max * n_max])  # integers: the disc is exact
    n = np.repeat(np.sqrt(n2), dim)  # dim modes per lattice point on each side
    kappa_pos = 2.0 * np.pi * n / W  # p = 1/2, 3/2, ...
    p_pos = np.arange(len(n)) + 0.5
    return np.concatenate([-p_pos[::-1], p_pos]), np.concatenate([-kappa_pos[::-1], kappa_pos])


def elastic_rate_law(p, *, W: float, dim: int = 2) -> np.ndarray:
    """The smooth law the staircase :func:`elastic_rates` follows, ``kappa(p)``.

    The number of modes decaying from one face at rate ``<= kappa`` is
    ``~ dim V_d (kappa W / 2 pi)^d``, ``d = dim - 1``, ``V_1 = 2``, ``V_2 = pi``
    (module docstring, "Counting the modes"); solved for ``kappa`` at count ``|p|``:

    * strip: ``kappa = pi p / (2W)``, linear in ``p``;
    * slab: ``kappa = sign(p) sqrt(4 pi |p| / 3) / W``, growing like ``sqrt(p)``.

    Every label of the staircase lies within ``(pi / W) sqrt(dim - 1)`` of it (the
    Gauss circle problem's boundary term, derived in the module docstring).

    Parameters
    ----------
    p : array_like
        Mode labels (any real numbers; negative for the right face).
    W : float
        Width of the strip, or side of the slab's square cross-section.
    dim : {2, 3}, optional
        2 (default): the strip; 3: the slab.

    Returns
    -------
    ndarray, shape of p
        The law's ``kappa`` (1/length), odd in ``p``.

    Raises
    ------
    ValueError
        For ``dim`` other than 2 or 3.
    """
    dim = _check_dim(dim)
    p = np.asarray(p, float)
    radius = (np.abs(p) / (dim * _BALL_VOLUME[dim])) ** (1.0 / (dim - 1))  # in 2 pi / W
    return np.sign(p) * (2.0 * np.pi / W) * radius


def elastic_slope_deviation(n_max: int) -> float:
    """Exact relative deviation of the least-squares slope of the staircase from pi/(2W).

    Over a step centred on ``4n`` the staircase minus the line is
    ``-(pi/2W)(p - 4n)``, so ``sum p (kappa - pi p/2W) = -(pi/2W) 5 (2 n_max + 1)``
    while ``sum p^2 = L (4 L^2 - 1)/6`` with ``L = 4 n_max + 2``: the slope is
    ``(pi/2W)(1 - 15/(4 L^2 - 1))``, 2.1e-3 low at ``n_max = 10``. The strip's only:
    the slab's staircase is no line (:func:`elastic_rate_law`).
    """
    L = 4 * n_max + 2
    return -15.0 / (4.0 * L * L - 1.0)


def elastic_slope(n_max: int, *, W: float) -> LineFit:
    """Least-squares line ``kappa = chi p + kappa_0`` through the strip's :func:`elastic_rates`.

    The strip's only: the slab's staircase follows ``sqrt(p)``, no line
    (:func:`elastic_rate_law`).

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

    For complex amplitudes of ``e^{ikx}`` (strip) or ``e^{i q.r}`` (slab),
    ``U(z = R) = T U(z = 0)`` with ``T = exp(log_scale) * scaled``; components
    ``(u_x, u_z)`` or ``(u_x, u_y, u_z)``.

    Attributes
    ----------
    k : float
        The wavenumber (strip) or ``|q|`` (slab): the decay rate.
    depth : float
        ``R``.
    nu : float
    log_scale : float
        ``-k R``.
    scaled : ndarray, complex, shape (dim, dim)
        ``e^{kR} T``, entries O(kR); (2, 2) for the strip, (3, 3) for the slab.
    wavevector : tuple of float, optional
        The slab's ``q = (q_x, q_y)``; None for the strip.
    """

    k: float
    depth: float
    nu: float
    log_scale: float
    scaled: np.ndarray
    wavevector: tuple[float, float] | None = None

    @property
    def matrix(self) -> np.ndarray:
        """``T``, shape (dim, dim) (underflows to 0 past ``kR ~ 740``)."""
        return math.exp(self.log_scale) * self.scaled

    @property
    def log_singular_values(self) -> np.ndarray:
        """``ln`` of the singular values of ``T``, descending, shape (dim,); never underflow."""
        return self.log_scale + np.log(np.linalg.svd(self.scaled, compute_uv=False))


def _decay_matrix(gamma: float) -> np.ndarray:
    """``M`` of the module docstring: ``u = e^{-kz}(I + kz M) U``."""
    return gamma * np.array([[-1.0, -1.0j], [-1.0j, 1.0]])


def _wavevector(k, dim: int):
    """``(|k|, qhat, wavevector)`` of strip_transmission's ``k``.

    ``qhat`` is None but for a slab's ``q != 0``; ``wavevector`` None for the strip.
    """
    if dim == 2:
        if np.ndim(k) != 0:
            raise ValueError(f"dim=2 takes a scalar wavenumber k, got shape {np.shape(k)}")
        return k, None, None
    if np.shape(k) != (2,):
        got = "a scalar" if np.ndim(k) == 0 else f"shape {np.shape(k)}"
        raise ValueError(f"dim=3 takes the wave vector k = (k_x, k_y), got {got}")
    qx, qy = (float(v) for v in k)
    if not (math.isfinite(qx) and math.isfinite(qy)):
        raise ValueError(f"the wave vector must be finite, got k=({qx!r}, {qy!r})")
    k_abs = math.hypot(qx, qy)
    return k_abs, (_direction((qx, qy)) if k_abs > 0 else None), (qx, qy)


def _check_strip(k, depth: float, nu: float, plane: str, dim: int):
    """Validate strip_transmission's arguments; ``(|k|, qhat, wavevector, dim)``."""
    dim = _check_dim(dim)
    k_abs, qhat, wavevector = _wavevector(k, dim)
    if not (k_abs >= 0 and depth > 0):
        raise ValueError(f"need k >= 0 and depth > 0, got k={k!r}, depth={depth!r}")
    if not (-1.0 < nu < 0.5):
        raise ValueError(f"nu must lie in (-1, 1/2), got {nu!r}")
    _check_plane(plane, dim)
    return k_abs, qhat, wavevector, dim


def _strip_solve(k: float, depth: float, gamma: float):
    """``U_d``, ``V_g`` (columns: unit drives along ``u_x``, ``u_z``), ``M`` and ``Pi``.

    The 4x4 system of :func:`strip_transmission`'s Notes, for ``k > 0``.
    """
    lam = (3.0 * gamma - 1.0) / (1.0 - gamma)  # lambda/mu from gamma (plane stress: lambda*)
    kR = k * depth
    eye = np.eye(2, dtype=complex)
    M = _decay_matrix(gamma)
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
    return sol[:2], sol[2:], M, Pi


def _to_slab_frame(inplane: np.ndarray, antiplane, qhat) -> np.ndarray:
    """``Q T_turned Q^T``: shape (..., 3, 3) in ``(x, y, z)`` (module docstring).

    ``inplane`` (..., 2, 2) is the block in ``(xi, z)``, ``antiplane`` (...) the ``eta``
    entry of the turned frame.
    """
    inplane = np.asarray(inplane)
    turned = np.zeros((*inplane.shape[:-2], 3, 3), dtype=complex)
    turned[..., 0::2, 0::2] = inplane
    turned[..., 1, 1] = antiplane
    c, s = qhat
    Q = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return Q @ turned @ Q.T


def strip_transmission(
    k, depth: float, *, nu: float, plane: str = "strain", dim: int = 2
) -> StripTransmission:
    """Transmission of a strip or slab of depth ``R`` driven on ``z = 0``, free on ``z = R``.

    Parameters
    ----------
    k : float or array_like, shape (2,)
        Strip (``dim=2``): the wavenumber, ``k >= 0`` (``k = 0``: rigid translation,
        ``T = I``; ``-k`` gives the complex conjugate). Slab (``dim=3``): the wave
        vector ``q = (q_x, q_y)`` along the faces, any finite pair (``q = 0``:
        ``T = I``; ``-q`` gives the complex conjugate).
    depth : float
        ``R > 0``.
    nu : float
        Poisson ratio, ``-1 < nu < 1/2``.
    plane : {"strain", "stress"}, optional
        Plane strain or plane stress (fixes ``gamma``, :func:`elastic_gamma`). Default
        "strain", the only one a slab takes (its in-plane problem is plane strain).
    dim : {2, 3}, optional
        2 (default): the strip, ``T`` of shape (2, 2) in ``(u_x, u_z)``; 3: the slab,
        ``T`` of shape (3, 3) in ``(u_x, u_y, u_z)``.

    Returns
    -------
    StripTransmission
        The transmission matrix ``T`` as ``exp(log_scale) * scaled``.

    Raises
    ------
    ValueError
        For ``k < 0``, ``depth <= 0``, ``nu`` outside ``(-1, 1/2)``, ``dim`` other than 2
        or 3, a ``k`` of the wrong shape for ``dim``, or plane stress in a slab.

    Notes
    -----
    Unknowns: ``U_d`` (solutions decaying from ``z = 0``) and ``e^{-kR} V_g``
    (mirror solutions decaying from ``z = R``). Rows: displacement at ``z = 0``;
    traction at ``z = R``, divided by ``mu k e^{-kR}``. With ``Pi = diag(1, -1)``,
    ``D_z = diag(1, lambda/mu + 2)``, ``D_x = [[0, i], [i lambda/mu, 0]]`` (traction
    ``t / mu = D_z du/dz + k D_x u``) and ``E = I + kR M``::

        [ I                                   e^{-2kR} Pi E     ] [U_d]   [U_0]
        [ D_z (M - I - kR M) + D_x E          D_x Pi - D_z Pi (M - I)] [V_g] = [ 0 ]

    and ``e^{kR} U(R) = E U_d + Pi V_g``. No entry exceeds O(kR). The slab's ``T`` is
    this block at ``k = |q|`` and ``e^{kR} T_eta = 2 / (1 + e^{-2kR})``, turned back
    to ``(x, y, z)`` (module docstring, "Finite slab").
    """
    k_abs, qhat, wavevector, dim = _check_strip(k, depth, nu, plane, dim)
    if k_abs == 0:
        return StripTransmission(k_abs, depth, nu, 0.0, np.eye(dim, dtype=complex), wavevector)
    g = elastic_gamma(nu, plane=plane)
    U_d, V_g, M, Pi = _strip_solve(k_abs, depth, g)
    kR = k_abs * depth
    E = np.eye(2, dtype=complex) + kR * M
    scaled = E @ U_d + Pi @ V_g
    if dim == 3:
        scaled = _to_slab_frame(scaled, 2.0 / (1.0 + math.exp(-2.0 * kR)), qhat)
    return StripTransmission(k_abs, depth, nu, -kR, scaled, wavevector)


def strip_field(
    k, depth: float, z, *, nu: float, plane: str = "strain", dim: int = 2
) -> np.ndarray:
    """The displacement inside the strip or slab of :func:`strip_transmission`.

    ``u(z) = e^{-kz} (I + kz M) U_d + e^{-kR} e^{-k(R - z)} Pi (I + k(R - z) M) V_g``
    (its Notes), and in the slab the antiplane shear ``cosh(k(R - z))/cosh(kR)``
    turned back to ``(x, y, z)`` (module docstring). ``u(0) = I`` and
    ``u(R) = T``; it solves the Navier equation and is traction-free on ``z = R``.
    For ``0 <= z <= R`` no exponential exceeds 1 (deep inside a thick one the field
    underflows to 0 harmlessly); outside, the same formula continues analytically.

    Parameters
    ----------
    k : float or array_like, shape (2,)
        The wavenumber (strip) or wave vector ``(q_x, q_y)`` (slab), as in
        :func:`strip_transmission`.
    depth : float
        ``R > 0``.
    z : array_like
        Depths at which to evaluate.
    nu : float
        Poisson ratio, ``-1 < nu < 1/2``.
    plane : {"strain", "stress"}, optional
        As in :func:`strip_transmission`. Default "strain".
    dim : {2, 3}, optional
        2 (default): the strip; 3: the slab.

    Returns
    -------
    ndarray, complex, shape z.shape + (dim, dim)
        Column ``j`` is the complex amplitude (of ``e^{ikx}`` or ``e^{i q.r}``) of the
        displacement at depth ``z`` for the unit drive ``U(0) = e_j``.

    Raises
    ------
    ValueError
        As :func:`strip_transmission`.
    """
    k_abs, qhat, _, dim = _check_strip(k, depth, nu, plane, dim)
    z = np.asarray(z, float)
    if k_abs == 0:
        return np.broadcast_to(np.eye(dim, dtype=complex), (*z.shape, dim, dim)).copy()
    g = elastic_gamma(nu, plane=plane)
    U_d, V_g, M, Pi = _strip_solve(k_abs, depth, g)
    kR = k_abs * depth
    kz, kw = k_abs * z, k_abs * (depth - z)  # distances from the two faces
    eye = np.eye(2)
    near = np.exp(-kz)[..., None, None] * (eye + kz[..., None, None] * M) @ U_d
    far = np.exp(-kR - kw)[..., None, None] * (Pi @ (eye + kw[..., None, None] * M)) @ V_g
    if dim == 2:
        return near + far
    antiplane = (np.exp(-kz) + np.exp(-kR - kw)) / (1.0 + math.exp(-2.0 * kR))
    return _to_slab_frame(near + far, antiplane, qhat)
