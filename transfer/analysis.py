"""The direct method end to end: cut, zero modes, basis, fits, spectrum, projection.

:func:`analyze_modes` computes only what is asked for (the projection needs
only orthonormal zero modes; the pessimistic basis and its fits are skipped
with ``basis=False``) and returns the ``modes.nc`` dataset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from packings import Packing
from packings.network import Network
from packings.provenance import provenance

from .basis import PessimisticBasis, pessimistic_basis, side_decay_rates
from .cut import CutSystem, cut_packing
from .fits import DecayFit, LineFit, fit_decay, fit_line, fit_rank_slope, scaled_p_max
from .projection import ProjectionProfile, projection, projection_profile
from .spectrum import END_LAYER, TransmissionSpectrum, transmission_spectrum
from .zero_modes import ZeroModes, zero_modes

__all__ = [
    "CHI_ESTIMATORS",
    "ModeAnalysis",
    "analyze_modes",
    "chi_estimates",
    "chi_fit",
    "modes_dataset",
]

# chi and kappa_0 are fitted over |p| <= P_FIT, where kappa is linear in p
# (PHYSICS.md section 3: "near p = 0").
P_FIT = 5


@dataclass
class ModeAnalysis:
    """Everything the direct method computed (``None`` for what was skipped)."""

    cut: CutSystem
    zero: ZeroModes
    basis: PessimisticBasis | None
    decay: DecayFit | None
    chi: LineFit | None
    spectrum: TransmissionSpectrum | None
    projection: np.ndarray
    profile: ProjectionProfile
    p_max: int = P_FIT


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


# Estimators of chi on one packing (chi_estimates), by the name a study stores:
CHI_ESTIMATORS = {
    "fit": "least-squares kappa_p of the pessimistic basis, |p| <= 5 (the paper's)",
    "fit_scaled": "least-squares kappa_p of the pessimistic basis, |p| <= n/8",
    "side": "kappa_p from the side intensities, ln(I_L/I_R)/(2 Delta), |p| <= 5",
    "direct_spectrum": "slope of the sorted transmission spectrum at zero, |p| <= 5",
}


def chi_estimates(res: ModeAnalysis) -> dict[str, LineFit | None]:
    """chi by every estimator the analysis allows (:data:`CHI_ESTIMATORS`).

    Parameters
    ----------
    res : ModeAnalysis
        The basis estimators need ``res.basis``; the spectrum estimator needs
        ``res.spectrum`` (its rates below the precision floor, rank-labelled
        from the slowest).

    Returns
    -------
    dict of str to LineFit or None
        By estimator name; those whose input was skipped are absent, ``None``
        means too few modes in the window.
    """
    out: dict[str, LineFit | None] = {}
    if res.basis is not None:
        p, dec = res.basis.p, res.decay
        n = res.zero.n_modes
        out["fit"] = chi_fit(p, dec, p_max=P_FIT)
        out["fit_scaled"] = chi_fit(p, dec, p_max=scaled_p_max(n))
        out["side"] = chi_fit(p, dec, p_max=P_FIT, kappa=side_decay_rates(res.cut, res.basis))
    if res.spectrum is not None:
        spec = res.spectrum
        out["direct_spectrum"] = fit_rank_slope(spec.kappa[spec.trusted], p_max=P_FIT)
    return out


def analyze_modes(
    packing: Packing | Network,
    *,
    cut_x: float | None = None,
    method: str = "sparse",
    basis: bool = True,
    spectrum: bool = True,
    end_layer: float = END_LAYER,
    p_max: int = P_FIT,
    fit_all: bool = True,
    bin_width: float = 2.0,
) -> ModeAnalysis:
    """Run the direct method on a packing or any rigid central-force network.

    Parameters
    ----------
    packing : Packing or Network
        A packing, or a :class:`packings.network.Network` (a lattice, an
        imported network).
    cut_x : float, optional
        Cut line (default 0).
    method : {"sparse", "dense"}
        Zero-mode path.
    basis : bool
        Build the pessimistic basis and fit its decay rates.
    spectrum : bool
        Compute the transmission spectrum.
    end_layer : float
        End-layer thickness of the transmission spectrum.
    p_max : int
        Range ``|p| <= p_max`` of the chi fit.
    fit_all : bool
        Fit every mode's decay rate; with False only ``|p| <= p_max`` are fitted
        (enough for chi and kappa_0), the others are NaN.
    bin_width : float
        Bin width of the projection profile.

    Returns
    -------
    ModeAnalysis
    """
    cut = cut_packing(packing, cut_x=cut_x)
    zero = zero_modes(cut, method=method)
    pb = decay = chi = None
    if basis:
        pb = pessimistic_basis(cut, zero)
        which = None if fit_all else np.abs(pb.p) <= p_max
        decay = fit_decay(cut.x[cut.particles], pb.modes, min_zero=2 * cut.n_cut, which=which)
        chi = chi_fit(pb.p, decay, p_max=p_max)
    spec = transmission_spectrum(cut, zero, end_layer=end_layer) if spectrum else None
    f = projection(zero.Z)
    prof = projection_profile(cut, f, bin_width=bin_width)
    return ModeAnalysis(cut, zero, pb, decay, chi, spec, f, prof, p_max)


def _per_particle(cut: CutSystem, rows: np.ndarray) -> np.ndarray:
    """(2M, k) in column order -> (k, N, 2) over all particles, rattlers zero."""
    k = rows.shape[1]
    out = np.zeros((k, cut.network.n_nodes, 2))
    out[:, cut.particles, :] = rows.T.reshape(k, -1, 2)
    return out


def modes_dataset(result: ModeAnalysis, *, call: str | None = None):
    """The ``modes.nc`` dataset (dims ``mode``, ``p``, ``particle``, ``dim``).

    Parameters
    ----------
    result : ModeAnalysis
    call : str, optional
        The command line or call, for the provenance.

    Returns
    -------
    xarray.Dataset
        Free modes, projection and profile; with the basis, its modes,
        intensities, decay rates and finite flags; with the spectrum, the
        transmission rates and the partition of the free modes (attributes).
    """
    import xarray as xr

    cut, zero = result.cut, result.zero
    n = zero.n_modes
    f_all = np.zeros(cut.network.n_nodes)
    f_all[cut.particles] = result.projection
    data = {
        "zero_mode": (("mode", "particle", "dim"), _per_particle(cut, zero.Z)),
        "projection": (("particle",), f_all),
        "projection_profile": (("x_bin",), result.profile.f),
    }
    coords = {
        "mode": np.arange(n),
        "dim": ["x", "y"],
        "x_bin": result.profile.x,
    }
    if result.basis is not None:
        b, d = result.basis, result.decay
        coords["p"] = b.p
        data.update(
            basis=(("p", "particle", "dim"), _per_particle(cut, b.modes)),
            intensity_left=(("p",), b.intensity_left),
            intensity_right=(("p",), b.intensity_right),
            finite=(("p",), d.finite.astype(np.int8)),
            kappa=(("p",), d.kappa),
            kappa_stderr=(("p",), d.kappa_stderr),
        )
    if result.spectrum is not None:
        data["transmission_kappa"] = (("mode",), result.spectrum.kappa)
    ds = xr.Dataset(data, coords=coords)
    units = {"units": "1 / largest radius"}
    ds["zero_mode"].attrs = {"long_name": "orthonormal free modes, orthogonal to translations"}
    ds["projection"].attrs = {"long_name": "f_i = (1/n) sum_k |dr_i^k|^2; sums to 1"}
    ds["projection_profile"].attrs = {
        "long_name": "f(x): f_i summed per bin over the bin width",
        **units,
        "bin_width": result.profile.bin_width,
    }
    ds["x_bin"].attrs = {"long_name": "bin centre from the mid-line", "units": "largest radius"}
    if result.basis is not None:
        ds["p"].attrs = {"long_name": "pessimistic-basis label (> 0: left-concentrated)"}
        ds["basis"].attrs = {"long_name": "pessimistic basis"}
        ds["intensity_left"].attrs = {
            "long_name": f"sum of |dr|^2 over the {result.basis.n_side} leftmost particles"
        }
        ds["intensity_right"].attrs = {
            "long_name": f"sum of |dr|^2 over the {result.basis.n_side} rightmost particles"
        }
        ds["finite"].attrs = {"long_name": "1: numerically zero over a layer or more"}
        ds["kappa"].attrs = {
            "long_name": "decay rate, |dr| ~ exp(-kappa x) (least squares over the depth)",
            "sign": "> 0 for left-concentrated modes (p > 0)",
            **units,
        }
        ds["kappa_stderr"].attrs = {"long_name": "standard error of kappa", **units}
    if result.spectrum is not None:
        spec = result.spectrum
        ds["transmission_kappa"].attrs = {
            "long_name": "decay rate ln(c/s)/d from the end layers' generalized singular values",
            "sign": "> 0 for modes that decay from left to right (left-concentrated)",
            **units,
            "precision_floor": spec.precision_floor,
            "end_layer": spec.end_layer,
            "layer_distance": spec.distance,
            "n_finite": spec.n_finite,
            "n_vanishing_left": spec.n_vanishing_left,
            "n_vanishing_right": spec.n_vanishing_right,
        }
    chi = result.chi
    nan = float("nan")
    ds.attrs = {
        "cut_x": cut.cut_x,
        "n_cut": cut.n_cut,
        "n_free_modes": n,
        "n_self_stress": zero.n_self_stress,
        "zero_mode_method": zero.method,
        "zero_mode_gap": zero.gap,
        "zero_mode_cond": zero.cond,
        "width": cut.width,
        "depth": cut.depth,
        "chi": chi.slope if chi else nan,
        "chi_stderr": chi.slope_stderr if chi else nan,
        "kappa0": chi.intercept if chi else nan,
        "kappa0_stderr": chi.intercept_stderr if chi else nan,
        "p_fit_range": result.p_max if chi else -1,
        "f_mid": result.profile.f_mid,
        "packing_seed": int(cut.network.attrs.get("seed", -1)),
        "packing_protocol": str(cut.network.attrs.get("protocol", "")),
        "packing_convention": str(cut.network.attrs.get("convention", "")),
        **provenance(call),
    }
    return ds
