"""Decay exponents of the cut system by either method, side by side, and ``spectrum.nc``.

Both methods answer the same question (PHYSICS.md section 3): the generalized
singular values of the end layers' displacements over the zero-mode space, with
the two rigid translations of the whole removed. Exponents are ``ln(s/c)/d``
in 1/length, descending: positive for modes that grow from left to right
(right-concentrated), the negatives of :func:`transfer.transmission_spectrum`'s
decay rates.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from packings.provenance import provenance

from .cut import CutSystem
from .spectrum import transmission_spectrum
from .strips import StripSpectrum, strip_spectrum
from .zero_modes import ZeroModes, zero_modes

__all__ = [
    "METHODS",
    "Exponents",
    "compare_exponents",
    "direct_exponents",
    "exponents",
    "spectrum_dataset",
    "strip_exponents",
]

METHODS = ("strips", "direct")
_EPS = np.finfo(float).eps


@dataclass
class Exponents:
    """A decay spectrum and how far it can be trusted.

    Attributes
    ----------
    method : str
    exponent : ndarray, shape (n,)
        Descending, 1/length.
    exponent_error : ndarray, shape (n,)
        Strips: strip-to-strip standard error. Direct: the rounding error,
        ``eps cond exp(|exponent| d) / d`` (a value whose smaller layer
        amplitude is ``exp(-|exponent| d)`` carries relative error eps*cond).
    precision_floor : float
        ``|exponent|`` above which values are not trustworthy (inf: none).
    n_finite_modes : int
        Strips: finite modes deflated. Direct: values at or beyond the floor.
    attrs : dict
        Method parameters (width, depth, layer, strip_width, ...).
    """

    method: str
    exponent: np.ndarray
    exponent_error: np.ndarray
    precision_floor: float
    n_finite_modes: int
    attrs: dict = field(default_factory=dict)

    @property
    def trusted(self) -> np.ndarray:
        """Mask of the exponents below the precision floor, shape (n,)."""
        return np.abs(self.exponent) < self.precision_floor


def direct_exponents(
    cut: CutSystem, *, layer: float = 3.0, method: str = "sparse", zero: ZeroModes | None = None
) -> Exponents:
    """Exponents from the whole-system zero modes (issue 3's transmission spectrum);
    ``zero`` are this cut's modes if already computed."""
    zero = zero if zero is not None else zero_modes(cut, method=method)
    spec = transmission_spectrum(cut, zero, layer=layer)
    exps = np.sort(-spec.rate)[::-1]
    with np.errstate(over="ignore"):
        err = _EPS * zero.cond * np.exp(np.abs(exps) * spec.distance) / spec.distance
    return Exponents(
        method="direct",
        exponent=exps,
        exponent_error=err,
        precision_floor=spec.precision_floor,
        n_finite_modes=int(np.count_nonzero(np.abs(exps) >= spec.precision_floor)),
        attrs={"end_layer": layer, "distance": spec.distance, "zero_mode_cond": zero.cond},
    )


def strip_exponents(
    cut: CutSystem,
    *,
    layer: float = 3.0,
    strip_width: float | None = None,
    overlap: float | None = None,
) -> Exponents:
    """Exponents from the strip product (:func:`transfer.strips.strip_spectrum`).

    ``layer`` is the end-layer thickness, ``overlap`` the shared layers'.
    """
    s: StripSpectrum = strip_spectrum(cut, strip_width=strip_width, overlap=overlap, layer=layer)
    return Exponents(
        method="strips",
        exponent=s.exponent,
        exponent_error=s.exponent_error,
        precision_floor=s.precision_floor,
        n_finite_modes=s.n_finite_modes,
        attrs={
            "end_layer": layer,
            "distance": s.distance,
            "strip_width": s.slicing.strip_width,
            "layer": s.slicing.overlap,
            "n_strips": s.slicing.n_strips,
            "n_born": s.n_born,
            "n_dying": s.n_dying,
            "n_interior": s.n_interior,
            "end_problem_digits": s.digits,
        },
    )


def exponents(cut: CutSystem, *, method: str = "strips", **kwargs) -> Exponents:
    """Exponents by ``method`` ("strips" or "direct")."""
    if method == "strips":
        return strip_exponents(cut, **kwargs)
    if method == "direct":
        return direct_exponents(cut, layer=kwargs.get("layer", 3.0))
    raise ValueError(f"unknown method {method!r}; choose from {METHODS}")


def compare_exponents(strips: Exponents, direct: Exponents) -> np.ndarray:
    """Strip minus direct exponents where both are trustworthy, shape (k,).

    The direct values below the direct precision floor are matched by rank with
    the strip values in the same window (strips solved in extended precision
    resolve larger exponents too, which the direct method cannot check).
    """
    d = direct.exponent[direct.trusted]
    s = strips.exponent[strips.trusted & (np.abs(strips.exponent) < direct.precision_floor)]
    if len(d) != len(s):
        raise ValueError(
            f"{len(s)} strip exponents against {len(d)} trustworthy direct ones "
            f"below the direct precision floor {direct.precision_floor:.3g}"
        )
    return s - d


def spectrum_dataset(spec: Exponents, cut: CutSystem, *, call: str | None = None) -> xr.Dataset:
    """The ``spectrum.nc`` dataset: dim ``exponent_index``, exponents and errors."""
    n = len(spec.exponent)
    ds = xr.Dataset(
        {
            "exponent": (("exponent_index",), spec.exponent),
            "exponent_error": (("exponent_index",), spec.exponent_error),
        },
        coords={"exponent_index": np.arange(n)},
    )
    ds["exponent"].attrs = {
        "long_name": "decay exponent ln(s/c)/d, > 0 for right-concentrated modes",
        "units": "1 / largest radius",
    }
    ds["exponent_error"].attrs = {
        "long_name": "error bar of the exponent",
        "units": "1 / largest radius",
    }
    attrs = {
        "method": spec.method,
        "width": cut.width,
        "depth": cut.depth,
        "cut_x": cut.cut_x,
        "n_cut": cut.m,
        "n_finite_modes": spec.n_finite_modes,
        "precision_floor": spec.precision_floor,
        "packing_seed": int(cut.packing.attrs.get("seed", -1)),
        "packing_protocol": str(cut.packing.attrs.get("protocol", "")),
        "packing_convention": str(cut.packing.attrs.get("convention", "")),
    }
    attrs.update(spec.attrs)
    # strips-only parameters are NaN for the direct method, so every file has them
    attrs.setdefault("strip_width", float("nan"))
    attrs.setdefault("layer", float("nan"))
    ds.attrs = {**attrs, **provenance(call)}
    return ds
