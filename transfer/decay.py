"""Decay spectra of the cut system by either method, side by side, and ``spectrum.nc``.

Both methods answer the same question (:mod:`transfer.spectrum`): the generalized
singular values of the end layers' displacements over the free modes (the zero-energy
modes, the two rigid translations of the whole removed). Every spectrum is reported as
decay rates ``kappa`` in 1/length, descending, with the paper's sign: ``kappa > 0`` for
modes that decay from left to right (left-concentrated). The paper calls them
"Lyapunov-like exponents": rates of decay along the depth, as Lyapunov exponents are
rates of growth in time.
Each also reports the partition of the free modes, ``n_free_modes =
len(kappa) + n_finite``, and how many modes vanish on each face.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from packings.provenance import provenance

from .cut import CutSystem
from .estimators import QUOTIENTS, SPECTRUM_METHODS
from .free_modes import FreeModes, free_modes
from .spectrum import transmission_spectrum
from .strips import StripSpectrum, end_layer_of, layer_defaults, strip_spectrum

__all__ = [
    "DecaySpectrum",
    "compare_decay_rates",
    "decay_rates",
    "decay_spectra",
    "direct_decay_rates",
    "pair_decay_rates",
    "spectrum_dataset",
    "strip_decay_rates",
]

_EPS = np.finfo(float).eps


@dataclass
class DecaySpectrum:
    """A decay spectrum, its partition of the free modes and how far it can be trusted.

    Attributes
    ----------
    method : str
        ``"strips"`` or ``"direct"``.
    kappa : ndarray, shape (n_transmitting,)
        Decay rates of the transmitting modes, descending, 1/length; ``> 0``
        for left-concentrated modes. The direct method lists only values below
        its precision floor.
    kappa_stderr : ndarray, shape (n_transmitting,)
        Strips: the strip-to-strip standard error of each rate (statistical;
        falls as one over the square root of the depth). Direct: NaN.
    kappa_rounding : ndarray, shape (n_transmitting,)
        Direct: the rounding bound ``eps cond exp(|kappa| d) / d`` (a rate whose
        smaller layer amplitude is ``exp(-|kappa| d)`` carries relative error
        eps*cond). Strips: 0 in extended precision, else the same form with the
        end problem's precision.
    precision_floor : float
        ``|kappa|`` at and beyond which values are not resolved (inf: all are).
    n_free_modes : int
    n_finite : int
        Free modes finite on one face, ``n_free_modes - len(kappa)``.
    n_vanishing_left, n_vanishing_right : int
        Free modes that vanish on the left (right) face modulo a translation.
    n_sliding : int
        Free modes that vanish on both faces modulo a translation (a rigid
        relative sliding of the faces; counted in both ``n_vanishing_*``).
    quotient : str
        ``"translations"`` (the convention) or ``"finite"``.
    attrs : dict
        Method parameters (end_layer, distance, strip_width, ...) and
        ``layer_defaults``: which layers were defaults and what they derive from.
    warning : str
        Why some rates may be wrong and the fix, when the method can tell (the
        strips near the translation quotient's floor,
        :attr:`transfer.strips.StripSpectrum.floor_warning`); empty otherwise.
    """

    method: str
    kappa: np.ndarray
    kappa_stderr: np.ndarray
    kappa_rounding: np.ndarray
    precision_floor: float
    n_free_modes: int
    n_finite: int
    n_vanishing_left: int
    n_vanishing_right: int
    n_sliding: int
    quotient: str = "translations"
    attrs: dict = field(default_factory=dict)
    warning: str = ""

    @property
    def n_transmitting(self) -> int:
        return len(self.kappa)

    @property
    def n_vanishing(self) -> int:
        """Free modes that vanish on at least one face modulo a translation."""
        return self.n_vanishing_left + self.n_vanishing_right - self.n_sliding

    @property
    def n_paired(self) -> int:
        """Modes that vanish on a face but transmit in the convention: rigid slidings
        and finite modes whose mean displacement pairs with a translation."""
        if self.quotient == "finite":
            return 0
        return self.n_vanishing - self.n_finite


def direct_decay_rates(
    cut: CutSystem,
    *,
    end_layer: float | None = None,
    solver: str = "sparse",
    quotient: str = "translations",
    free: FreeModes | None = None,
) -> DecaySpectrum:
    """The transmission spectrum of the whole-system free modes, as a DecaySpectrum.

    Parameters
    ----------
    cut : CutSystem
    end_layer : float, optional
        End-layer thickness b, in ``(longest contact, depth / 2]``; default
        from the network (:func:`transfer.strips.layer_defaults`: 3 for a
        packing, one row of a lattice).
    solver : {"sparse", "dense"}
        How the free modes are found (:func:`transfer.free_modes`; ignored when ``free``
        is given).
    quotient : {"translations", "finite"}
        See :func:`transfer.transmission_spectrum`.
    free : FreeModes, optional
        This cut's free modes, if already computed.

    Returns
    -------
    DecaySpectrum
        Only the rates below the precision floor; the others count as finite.

    Raises
    ------
    ValueError
        For an end layer outside its range, before any work.
    """
    b = end_layer_of(cut, end_layer)
    free = free if free is not None else free_modes(cut, solver=solver)
    spec = transmission_spectrum(cut, free, end_layer=b, quotient=quotient)
    kappa = spec.kappa[spec.trusted]
    with np.errstate(over="ignore"):
        rounding = _EPS * free.cond * np.exp(np.abs(kappa) * spec.distance) / spec.distance
    return DecaySpectrum(
        method="direct",
        kappa=kappa,
        kappa_stderr=np.full(len(kappa), np.nan),
        kappa_rounding=rounding,
        precision_floor=spec.precision_floor,
        n_free_modes=spec.n_free_modes,
        n_finite=spec.n_free_modes - len(kappa),
        n_vanishing_left=spec.n_vanishing_left,
        n_vanishing_right=spec.n_vanishing_right,
        n_sliding=spec.n_sliding,
        quotient=quotient,
        attrs={
            "end_layer": spec.end_layer,
            "distance": spec.distance,
            "free_mode_cond": free.cond,
            "layer_defaults": (
                f"end_layer from the {layer_defaults(cut).end_layer_basis}"
                if end_layer is None
                else ""
            ),
        },
    )


def strip_decay_rates(
    cut: CutSystem,
    *,
    end_layer: float | None = None,
    strip_width: float | None = None,
    shared_layer: float | None = None,
    quotient: str = "translations",
) -> DecaySpectrum:
    """Decay rates from the strip product (:func:`transfer.strips.strip_spectrum`).

    Parameters
    ----------
    cut : CutSystem
    end_layer, strip_width, shared_layer : float, optional
        End-layer thickness b, strip width and the thickness t of the layers
        neighbouring strips share; each checked against its range and by
        default derived from the network (:func:`transfer.strips.slice_strips`).
    quotient : {"translations", "finite", "layers"}

    Returns
    -------
    DecaySpectrum

    Raises
    ------
    transfer.strips.StripError
        A ``ValueError``, for a layer outside its range, before any work.
    """
    s = strip_spectrum(
        cut,
        strip_width=strip_width,
        shared_layer=shared_layer,
        end_layer=end_layer,
        quotient=quotient,
    )
    return _from_strips(s)


def _from_strips(s: StripSpectrum) -> DecaySpectrum:
    if np.isfinite(s.precision_floor):
        rounding = 10.0 ** (2 - s.digits) * np.exp(np.abs(s.kappa) * s.distance) / s.distance
    else:
        rounding = np.zeros(len(s.kappa))
    return DecaySpectrum(
        method="strips",
        kappa=s.kappa,
        kappa_stderr=s.kappa_stderr,
        kappa_rounding=rounding,
        precision_floor=s.precision_floor,
        n_free_modes=s.n_free_modes,
        n_finite=s.n_finite,
        n_vanishing_left=s.n_vanishing_left,
        n_vanishing_right=s.n_vanishing_right,
        n_sliding=s.n_sliding,
        quotient=s.quotient,
        attrs={
            "end_layer": s.slicing.end_layer,
            "distance": s.distance,
            "strip_width": s.slicing.strip_width,
            "shared_layer": s.slicing.shared_layer,
            "n_strips": s.slicing.n_strips,
            "n_born": s.n_born,
            "n_dying": s.n_dying,
            "n_interior": s.n_interior,
            "end_problem_digits": s.digits,
            "layer_defaults": s.slicing.defaults,
        },
        warning=s.floor_warning,
    )


def decay_spectra(
    cut: CutSystem,
    *,
    methods: tuple[str, ...] = SPECTRUM_METHODS,
    quotients: tuple[str, ...] = QUOTIENTS,
    end_layer: float | None = None,
    shared_layer: float | None = None,
    free: FreeModes | None = None,
) -> dict[tuple[str, str], DecaySpectrum]:
    """Every requested spectrum of one cut, each costly step done once.

    The strips sweep once for all quotients, the direct method computes the
    free modes once (or takes ``free``).

    Parameters
    ----------
    cut : CutSystem
    methods : tuple of {"strips", "direct"}
    quotients : tuple of {"translations", "finite"}
    end_layer : float, optional
        End-layer thickness b (default: from the network, as for either method).
    shared_layer : float, optional
        Shared-layer thickness t of the strips (default: from the network).
    free : FreeModes, optional
        This cut's free modes, if already computed (direct method).

    Returns
    -------
    dict of (method, quotient) to DecaySpectrum
    """
    out = {}
    if "strips" in methods:
        spectra = strip_spectrum(
            cut, end_layer=end_layer, shared_layer=shared_layer, quotient=quotients
        )
        for q, s in spectra.items():
            out["strips", q] = _from_strips(s)
    if "direct" in methods:
        free = free if free is not None else free_modes(cut)
        for q in quotients:
            out["direct", q] = direct_decay_rates(cut, end_layer=end_layer, quotient=q, free=free)
    return out


def decay_rates(cut: CutSystem, *, method: str = "strips", **kwargs) -> DecaySpectrum:
    """Decay rates by one method.

    Parameters
    ----------
    cut : CutSystem
    method : {"strips", "direct"}
    **kwargs
        Passed to :func:`strip_decay_rates` or :func:`direct_decay_rates`.

    Returns
    -------
    DecaySpectrum
    """
    if method == "strips":
        return strip_decay_rates(cut, **kwargs)
    if method == "direct":
        return direct_decay_rates(cut, **kwargs)
    raise ValueError(f"unknown method {method!r}; choose from {SPECTRUM_METHODS}")


def pair_decay_rates(strips: DecaySpectrum, direct: DecaySpectrum) -> np.ndarray:
    """The direct rate paired with each strip rate, shape ``strips.kappa.shape``.

    The direct rates (all below the direct precision floor) are matched by rank
    with the strip rates in the same window ``|kappa| < direct.precision_floor``;
    strip rates outside it (the strips resolve larger rates in extended
    precision, which the direct method cannot check) get NaN.

    Parameters
    ----------
    strips : DecaySpectrum
        From :func:`strip_decay_rates`.
    direct : DecaySpectrum
        From :func:`direct_decay_rates`, of the same cut.

    Returns
    -------
    ndarray, shape (len(strips.kappa),)

    Raises
    ------
    ValueError
        If the window holds different numbers of rates: the methods disagree on
        the spectrum itself, and pairing by rank would compare unrelated modes.
    """
    window = np.abs(strips.kappa) < direct.precision_floor
    d = direct.kappa
    if np.count_nonzero(window) != len(d):
        raise ValueError(
            f"{np.count_nonzero(window)} strip rates against {len(d)} direct ones "
            f"below the direct precision floor {direct.precision_floor:.3g}"
        )
    out = np.full(len(strips.kappa), np.nan)
    out[window] = d
    return out


def compare_decay_rates(strips: DecaySpectrum, direct: DecaySpectrum) -> np.ndarray:
    """Strip minus direct rates in the window where both resolve them.

    Parameters
    ----------
    strips, direct : DecaySpectrum
        Of the same cut (see :func:`pair_decay_rates`).

    Returns
    -------
    ndarray, shape (k,)
    """
    paired = pair_decay_rates(strips, direct)
    ok = np.isfinite(paired)
    return strips.kappa[ok] - paired[ok]


def spectrum_dataset(
    spec: DecaySpectrum,
    cut: CutSystem,
    *,
    direct: DecaySpectrum | None = None,
    call: str | None = None,
):
    """The ``spectrum.nc`` dataset: dim ``rank``, decay rates, errors, the partition.

    Parameters
    ----------
    spec : DecaySpectrum
        The spectrum the file holds.
    cut : CutSystem
    direct : DecaySpectrum, optional
        The direct method beside strips: adds ``direct_kappa`` and
        ``difference`` (paired as :func:`pair_decay_rates` does, NaN where a
        strip rate lies beyond the direct floor).
    call : str, optional
        Recorded in the provenance.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    n = len(spec.kappa)
    # a network without radii has lengths in its own unit (a lattice's: the cell)
    length_unit = "largest radius" if cut.network.radius is not None else "length"
    units = f"1 / {length_unit}"
    ds = xr.Dataset(
        {
            "kappa": (("rank",), spec.kappa),
            "kappa_stderr": (("rank",), spec.kappa_stderr),
            "kappa_rounding": (("rank",), spec.kappa_rounding),
        },
        coords={"rank": np.arange(n)},
    )
    ds["kappa"].attrs = {
        "long_name": "decay rate ln(c/s)/d of a transmitting mode, descending",
        "sign": "> 0 for modes that decay from left to right (left-concentrated)",
        "units": units,
    }
    ds["kappa_stderr"].attrs = {
        "long_name": "statistical error: strip-to-strip standard error (NaN for direct)",
        "units": units,
    }
    ds["kappa_rounding"].attrs = {
        "long_name": "rounding bound of the rate (0 for an extended-precision end problem)",
        "units": units,
    }
    ds["kappa_W"] = (("rank",), spec.kappa * cut.width)
    ds["kappa_W"].attrs = {
        "long_name": "kappa W: the decay rate times W = Ly, the packing's periodic width",
        "units": "1",
    }
    attrs = {
        "method": spec.method,
        "quotient": spec.quotient,
        "width": cut.width,
        "depth": cut.depth,
        "cut_x": cut.cut_x,
        "n_cut": cut.n_cut,
        "n_free_modes": spec.n_free_modes,
        "n_transmitting": spec.n_transmitting,
        "n_finite": spec.n_finite,
        "n_vanishing_left": spec.n_vanishing_left,
        "n_vanishing_right": spec.n_vanishing_right,
        "n_sliding": spec.n_sliding,
        "n_paired": spec.n_paired,
        "precision_floor": spec.precision_floor,
        "packing_seed": int(cut.network.attrs.get("seed", -1)),
        "packing_protocol": str(cut.network.attrs.get("protocol", "")),
        "packing_convention": str(cut.network.attrs.get("convention", "")),
    }
    attrs.update(spec.attrs)
    attrs["length_unit"] = length_unit
    attrs["warning"] = spec.warning
    # strips-only parameters are NaN for the direct method, so every file has them
    for key in ("strip_width", "shared_layer"):
        attrs.setdefault(key, float("nan"))
    attrs.setdefault("layer_defaults", "")
    if direct is not None and direct is not spec:
        try:
            paired = pair_decay_rates(spec, direct)
            attrs["pairing"] = "by rank below the direct precision floor"
        except ValueError as exc:
            paired = np.full(n, np.nan)
            attrs["pairing"] = f"failed: {exc}"
        ds["direct_kappa"] = (("rank",), paired)
        ds["difference"] = (("rank",), spec.kappa - paired)
        ds["direct_kappa"].attrs = {
            "long_name": "the direct rate paired with this rate (NaN beyond the direct floor)",
            "precision_floor": direct.precision_floor,
            "units": units,
        }
        ds["difference"].attrs = {"long_name": f"{spec.method} minus direct", "units": units}
        attrs["method"] = f"{spec.method}+direct"
    ds.attrs = {**attrs, **provenance(call)}
    return ds
