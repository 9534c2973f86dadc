"""Ensemble results of a study with the channels analysis: the deep limit.

:func:`deep_summary` reduces a store (``deep_channels``) to a small dataset (the one
``notebooks/deep_limit.ipynb`` reads and the figures draw), per grid shape (width,
aspect):

- the channels (free modes that vanish on neither end layer), the Maxwell walk's bound
  on them, the free modes, with standard errors over the realisations;
- the free modes each face traps against the distance from it (ensemble means), and
  the spread of the Maxwell walk there (bounded, for a packing isostatic slab by slab);
- g(kappa), the density of the channels' decay rates per unit width, on bins of
  kappa W (``g`` is the density of kappa W in one realisation: (1/W) dN/dkappa =
  dN/d(kappa W)), and g(0) from the rates with ``|kappa W| < G0_HALF_WIDTH``: ``g``
  and ``g0`` from the layer quotient (each face modulo its own uniform motion, the
  quotient of the Lyapunov rates), ``g_finite`` and ``g0_finite`` from the toolkit's
  convention (modulo the translations of the whole and the modes that vanish on a
  face). The two count the same channels and differ in their rates.

:func:`fit_channel_law` fits a law of the channel count against depth to some widths
and tests it on the others.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .aggregate import done, ensemble

__all__ = [
    "CHANNEL_LAWS",
    "G0_HALF_WIDTH",
    "TRAPPED_FROM",
    "ChannelLaw",
    "deep_summary",
    "fit_channel_law",
]

# g(0): the rates with |kappa W| below this, over twice it. Wide enough to hold about
# one channel at the paper's chi W ~ 0.7 per mode, narrow against the spread of kappa W
# (a few units).
G0_HALF_WIDTH = 1.0
# the bins of kappa W for g(kappa)
KAPPA_W_EDGES = np.linspace(-8.0, 8.0, 17)


def _per_shape(ds, name):
    return ensemble(done(ds, ds[name].astype(float)))


def deep_summary(ds):
    """Per grid shape: channels, trapped modes against the face distance, g(kappa W).

    Parameters
    ----------
    ds : xarray.Dataset
        A study with the channels analysis (:func:`~transmissibility.study.open_study`).

    Returns
    -------
    xarray.Dataset
        Dims (width, aspect) and ``face_distance``, ``kappa_W_bin``; every variable with
        ``long_name`` and units. ``n_realisations`` says how many realisations enter.
    """
    import xarray as xr

    if "n_channels" not in ds:
        raise ValueError("the study has no channels analysis (analyses.channels = true)")
    out = {}
    for name, label in (
        ("n_channels", "channels: free modes that vanish on neither end layer"),
        ("n_channels_walk", "the Maxwell walk's bound on the channels"),
        ("n_free_modes", "free modes"),
    ):
        stats = _per_shape(ds, name)
        out[name] = stats["mean"].assign_attrs(long_name=label, units="1")
        out[f"{name}_stderr"] = stats["stderr"].assign_attrs(long_name="its standard error")
    out["n_realisations"] = _per_shape(ds, "n_channels")["count"].assign_attrs(
        long_name="realisations done"
    )
    for name in ("box_width", "box_depth"):
        out[name] = _per_shape(ds, name)["mean"].assign_attrs(
            long_name=f"mean {name.replace('box_', '')}", units="largest radius"
        )
    out["n_particles"] = _per_shape(ds, "n_particles")["mean"].assign_attrs(
        long_name="mean particles (backbone and rattlers)", units="1"
    )
    n_done = out["n_realisations"]
    for side in ("left", "right"):
        stats = _per_shape(ds, f"trapped_{side}")
        # only distances every finished realisation reaches: the boxes' depths differ a
        # little, and a mean over the deeper ones alone would jump at the far face
        every = stats["count"] == n_done
        out[f"trapped_{side}"] = (
            stats["mean"]
            .where(every)
            .assign_attrs(
                long_name=f"free modes the {side} face traps within the distance", units="1"
            )
        )
        out[f"trapped_{side}_stderr"] = stats["stderr"].where(every)
        walk = _per_shape(ds, f"trapped_{side}_walk")["mean"].where(every)
        out[f"trapped_{side}_walk"] = walk.assign_attrs(
            long_name="the Maxwell walk's bound", units="1"
        )
    if "walk_left" in ds:  # stores written before it was stored have none
        out["walk_left_std"] = (
            done(ds, ds["walk_left"])
            .std("seed", ddof=1)
            .assign_attrs(
                long_name="spread of the Maxwell walk over the realisations, against the distance",
                units="1",
            )
        )
    slope = ensemble(done(ds, _trapped_slopes(ds)))
    out["trapped_slope"] = slope["mean"].assign_attrs(
        long_name="d z / d ln(distance): modes trapped per e-fold of the distance from a face "
        f"(both faces, {TRAPPED_FROM:g} from the face to the box's middle)",
        units="1",
    )
    out["trapped_slope_stderr"] = slope["stderr"]
    for suffix, what in (("", "layer quotient"), ("_finite", "the convention's quotient")):
        g, g_err, g0, g0_err = _densities(ds, f"channel_kappa{suffix}")
        out[f"g{suffix}"] = g.assign_attrs(
            long_name=f"g: channels' rates ({what}) per unit width per unit kappa", units="1"
        )
        out[f"g{suffix}_stderr"] = g_err
        out[f"g0{suffix}"] = g0.assign_attrs(
            long_name=f"g(0) ({what}): rates with |kappa W| < {G0_HALF_WIDTH:g}", units="1"
        )
        out[f"g0{suffix}_stderr"] = g0_err
    res = xr.Dataset(out)
    res = res.assign_coords(
        kappa_W_bin=("kappa_W_bin", 0.5 * (KAPPA_W_EDGES[1:] + KAPPA_W_EDGES[:-1]))
    )
    res["kappa_W_bin"].attrs = {"long_name": "bin centre in kappa W", "units": "1"}
    # the study's provenance (seeds, protocol, versions, fingerprint) travels with it
    res.attrs = {**ds.attrs, "g0_half_width": G0_HALF_WIDTH}
    return res


# the trapped modes' growth with ln(distance) is fitted from this distance from the face
# (past the first interior layer, where the face's own modes are trapped at once) to the
# middle of the box
TRAPPED_FROM = 10.0


def _trapped_slopes(ds):
    """Per realisation: the least-squares slope of the trapped modes against ln(distance),
    both faces pooled, from TRAPPED_FROM to half the box's depth (NaN with fewer than
    three distances)."""
    d = np.tile(ds["face_distance"].values, 2)  # both faces side by side
    half = 0.5 * ds["box_depth"].values
    z = np.concatenate([ds["trapped_left"].values, ds["trapped_right"].values], axis=-1)
    x = np.log(np.maximum(d, TRAPPED_FROM))  # only d >= TRAPPED_FROM enters
    out = np.full(half.shape, np.nan)
    for idx in np.ndindex(out.shape):
        ok = (d >= TRAPPED_FROM) & (d <= half[idx]) & np.isfinite(z[idx])
        if np.count_nonzero(ok) >= 3:
            out[idx] = np.polyfit(x[ok], z[idx][ok], 1)[0]
    return ds["box_depth"].copy(data=out)


def _densities(ds, name: str):
    """g on KAPPA_W_EDGES and g(0), per shape, from the stored rates ``name``."""
    import xarray as xr

    kw = done(ds, ds[name] * ds["box_width"])
    depth = next(d for d in ds["status"].dims if d not in ("width", "seed"))
    shape = (ds.sizes["width"], ds.sizes[depth])
    g = np.full((*shape, len(KAPPA_W_EDGES) - 1), np.nan)
    g_err = np.full_like(g, np.nan)
    g0, g0_err = np.full(shape, np.nan), np.full(shape, np.nan)
    for i in range(shape[0]):
        for j in range(shape[1]):
            cell = kw.isel(width=i, **{depth: j}).transpose("seed", "rank").values
            finished = (ds["status"].isel(width=i, **{depth: j}) == 1).values
            rows = [r[np.isfinite(r)] for r in cell[finished]]
            if len(rows) < 2:
                continue
            # kappa W is the rate in units of 1/W: the per-realisation density of kappa W
            # is (1/W) dN/dkappa = g
            hist = np.array([np.histogram(r, bins=KAPPA_W_EDGES)[0] for r in rows])
            hist = hist / np.diff(KAPPA_W_EDGES)
            g[i, j] = hist.mean(axis=0)
            g_err[i, j] = hist.std(axis=0, ddof=1) / np.sqrt(len(rows))
            near = np.array([np.sum(np.abs(r) < G0_HALF_WIDTH) for r in rows]) / (
                2 * G0_HALF_WIDTH
            )
            g0[i, j], g0_err[i, j] = near.mean(), near.std(ddof=1) / np.sqrt(len(rows))
    dims = ("width", depth)
    coords = {"width": ds["width"].values, depth: ds[depth].values}
    return (
        xr.DataArray(g, dims=(*dims, "kappa_W_bin"), coords=coords),
        xr.DataArray(g_err, dims=(*dims, "kappa_W_bin"), coords=coords),
        xr.DataArray(g0, dims=dims, coords=coords),
        xr.DataArray(g0_err, dims=dims, coords=coords),
    )


# The laws of the channel count n against depth D at width W that fit_channel_law
# knows: name -> (the columns of the design matrix, the parameter names, what it says)
CHANNEL_LAWS = {
    "log_aspect": (
        lambda W, D: np.stack([W, -W * np.log(D / W)], axis=1),
        ("a", "b"),
        "n = W (a - b ln(D/W)): a channel density that falls by b per e-fold of D/W",
    ),
    "log_depth": (
        lambda W, D: np.stack([W, -W * np.log(D)], axis=1),
        ("a", "b"),
        "n = W (a - b ln D): the same with the depth alone",
    ),
    "log_aspect_offset": (
        lambda W, D: np.stack([W, -np.log(D / W)], axis=1),
        ("a", "b"),
        "n = a W - b ln(D/W): a fall per e-fold that does not grow with W",
    ),
    "log_depth_offset": (
        lambda W, D: np.stack([W, -np.log(D)], axis=1),
        ("a", "b"),
        "n = a W - b ln D: the same with the depth alone",
    ),
}


@dataclass(frozen=True)
class ChannelLaw:
    """A law of the channel count fitted to some widths and tested on the others.

    Attributes
    ----------
    law : str
        A key of :data:`CHANNEL_LAWS`.
    params : dict of str to float
    stderr : dict of str to float
    chi2_fit, dof_fit : float, int
        Weighted residuals of the fitted shapes (weights: the ensemble standard errors).
    chi2_test, n_test : float, int
        Of the shapes it was not fitted on (NaN, 0 without any).
    trained_on, tested_on : tuple of float
        The widths.
    """

    law: str
    params: dict
    stderr: dict
    chi2_fit: float
    dof_fit: int
    chi2_test: float
    n_test: int
    trained_on: tuple
    tested_on: tuple

    def predict(self, W, D) -> np.ndarray:
        """The law's channel count at widths ``W`` and depths ``D`` (arrays of one shape)."""
        X = CHANNEL_LAWS[self.law][0](np.atleast_1d(W), np.atleast_1d(D))
        return X @ np.array(list(self.params.values()))


def _rows(summary, widths):
    sel = summary.sel(width=list(widths))
    W, D = sel["box_width"].values.ravel(), sel["box_depth"].values.ravel()
    n, e = sel["n_channels"].values.ravel(), sel["n_channels_stderr"].values.ravel()
    ok = np.isfinite(W) & np.isfinite(D) & np.isfinite(n) & np.isfinite(e) & (e > 0)
    return W[ok], D[ok], n[ok], e[ok]


def fit_channel_law(summary, *, law: str, train) -> ChannelLaw:
    """Fit a law of the channel count against depth to the widths ``train``, weighted by
    the ensemble standard errors, and test it on the study's other widths.

    Parameters
    ----------
    summary : xarray.Dataset
        From :func:`deep_summary`.
    law : str
        A key of :data:`CHANNEL_LAWS`.
    train : sequence of float
        The widths (values of the ``width`` coordinate) to fit on.

    Returns
    -------
    ChannelLaw
    """
    if law not in CHANNEL_LAWS:
        raise ValueError(f"unknown channel law {law!r}; choose from {', '.join(CHANNEL_LAWS)}")
    design, names, _ = CHANNEL_LAWS[law]
    train = tuple(float(w) for w in train)
    test = tuple(float(w) for w in summary["width"].values if float(w) not in train)
    W, D, n, e = _rows(summary, train)
    if len(n) <= len(names):
        raise ValueError(f"{len(n)} shapes to fit {len(names)} parameters: too few")
    X = design(W, D) / e[:, None]
    coef, *_ = np.linalg.lstsq(X, n / e, rcond=None)
    cov = np.linalg.inv(X.T @ X)
    chi2 = float(np.sum((X @ coef - n / e) ** 2))
    chi2_test, n_test = np.nan, 0
    if test:
        Wt, Dt, nt, et = _rows(summary, test)
        chi2_test, n_test = float(np.sum(((design(Wt, Dt) @ coef - nt) / et) ** 2)), len(nt)
    return ChannelLaw(
        law=law,
        params=dict(zip(names, map(float, coef), strict=True)),
        stderr=dict(zip(names, map(float, np.sqrt(np.diag(cov))), strict=True)),
        chi2_fit=chi2,
        dof_fit=len(n) - len(names),
        chi2_test=chi2_test,
        n_test=n_test,
        trained_on=train,
        tested_on=test,
    )
