"""The density of decay rates g(kappa): Lyapunov exponents of long strips, per unit width.

The strip sweep carries a frame of regular columns from face to face; each column's
log growth through strip k, over the strip step, is its *local rate* there
(:attr:`transfer.StripSpectrum.local_kappa`). Averaged over the strips away from the
faces, these are the Lyapunov exponents of the strip product (Benettin), the decay rates
of an infinitely deep system; in a lattice, periodic along the depth, every strip gives
them exactly (the Bloch rates). Yan, Bouchaud & Wyart (arXiv:1608.07222) predict their
density, per unit width,

    g(kappa) = (1 / W) dN / dkappa,

with N(kappa) the number of rates in a system of width W: finite at kappa = 0 and
falling exponentially at large abs(kappa). The rate nearest zero sets how far a signal
travels: with the p-th rate kappa_p = chi p near zero, g(0) = 1 / (chi W).

Rates are in 1/length and g in 1/(1/length) per length: dimensionless.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .strips import StripSpectrum

__all__ = ["RateDensity", "lyapunov_rates", "rate_counting", "rate_density"]

# Strips at each end left out of the Lyapunov means by default: the frame starts on
# the face's modes and needs a strip to turn to the product's directions (measured on
# 8 packings W = 15, D/W = 16: the first strip's local rates deviate from the interior
# mean by 1.5 strip-to-strip standard deviations rms, the next ones by 0.4 to 1.2, as
# interior strips do); two at each end, to be safe.
FACE_STRIPS = 2


def lyapunov_rates(spectrum: StripSpectrum, *, skip: int = FACE_STRIPS) -> np.ndarray:
    """The strip product's Lyapunov exponents: each regular column's local rate,
    averaged over the strips at least ``skip`` from either face.

    Parameters
    ----------
    spectrum : StripSpectrum
        From :func:`transfer.strip_spectrum`; the layer quotient gives the free modes
        modulo each layer's uniform motion (no translations among the columns).
    skip : int
        Strips left out at each end.

    Returns
    -------
    ndarray, shape (n_regular,)
        Descending, 1/length (> 0: decaying from left to right).

    Raises
    ------
    ValueError
        If the system has fewer than ``2 skip + 1`` strips.
    """
    local = np.asarray(spectrum.local_kappa, dtype=float)
    K = local.shape[0]
    if K < 2 * skip + 1:
        raise ValueError(
            f"a strip product of {K} strips has no interior {skip} strips from each face: "
            "use a deeper system or a smaller skip"
        )
    return np.sort(local[skip : K - skip].mean(axis=0))[::-1]


@dataclass(frozen=True)
class RateDensity:
    """g(kappa) over an ensemble, on bins of kappa.

    Attributes
    ----------
    edges : ndarray, shape (n_bins + 1,)
        Bin edges in kappa (1/length).
    density : ndarray, shape (n_bins,)
        Mean over the realisations of (rates in the bin) / (W x bin width).
    stderr : ndarray, shape (n_bins,)
        Standard error of the mean over the realisations (NaN for one).
    n_realisations : int
    """

    edges: np.ndarray
    density: np.ndarray
    stderr: np.ndarray
    n_realisations: int

    @property
    def centres(self) -> np.ndarray:
        """Bin centres, shape (n_bins,)."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])


def _check(rates: Sequence[np.ndarray], widths: Sequence[float]) -> tuple[list, np.ndarray]:
    rates = [np.asarray(r, dtype=float).ravel() for r in rates]
    widths = np.asarray(widths, dtype=float).ravel()
    if len(rates) != len(widths) or not len(rates):
        raise ValueError(
            f"one width per realisation: got {len(rates)} rate arrays and {len(widths)} widths"
        )
    if not np.all(widths > 0):
        raise ValueError("widths must be positive")
    if any(not np.all(np.isfinite(r)) for r in rates):
        raise ValueError("rates must be finite (drop the NaN padding of a stored row)")
    return rates, widths


def rate_density(
    rates: Sequence[np.ndarray], widths: Sequence[float], *, edges: np.ndarray
) -> RateDensity:
    """g(kappa) per unit width, averaged over realisations.

    Parameters
    ----------
    rates : sequence of ndarray, each shape (n_i,)
        The rates of each realisation (1/length).
    widths : sequence of float, shape (n_realisations,)
        Each realisation's width W (length).
    edges : ndarray, shape (n_bins + 1,)
        Ascending bin edges in kappa.

    Returns
    -------
    RateDensity
    """
    rates, widths = _check(rates, widths)
    edges = np.asarray(edges, dtype=float)
    if edges.ndim != 1 or len(edges) < 2 or not np.all(np.diff(edges) > 0):
        raise ValueError("edges must be at least two ascending values")
    per = np.array(
        [
            np.histogram(r, bins=edges)[0] / (w * np.diff(edges))
            for r, w in zip(rates, widths, strict=True)
        ]
    )
    n = len(per)
    err = per.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.full(per.shape[1], np.nan)
    return RateDensity(edges=edges, density=per.mean(axis=0), stderr=err, n_realisations=n)


def rate_counting(
    rates: Sequence[np.ndarray], widths: Sequence[float], *, kappa: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The integrated density: rates above each ``kappa`` per unit width, N(>kappa) / W.

    Parameters
    ----------
    rates, widths
        As for :func:`rate_density`.
    kappa : ndarray, shape (n,)

    Returns
    -------
    mean, stderr : ndarray, shape (n,)
        Over the realisations (stderr NaN for one).
    """
    rates, widths = _check(rates, widths)
    kappa = np.asarray(kappa, dtype=float)
    per = np.array(
        [(r[:, None] > kappa[None, :]).sum(axis=0) / w for r, w in zip(rates, widths, strict=True)]
    )
    n = len(per)
    err = per.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.full(len(kappa), np.nan)
    return per.mean(axis=0), err
