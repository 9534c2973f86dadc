"""Ordinary least-squares lines with standard errors, shared by every layer's fits, and
the window of the paper's chi fit, which transfer's estimators and the theory share."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["P_FIT", "LineFit", "fit_line"]

# chi and kappa_0 are fitted over |p| <= P_FIT, near p = 0 where kappa is linear in p
# (the paper's window); theory.bloch predicts that fit over the same window
P_FIT = 5


@dataclass(frozen=True)
class LineFit:
    """``y = slope x + intercept`` by ordinary least squares."""

    slope: float
    slope_stderr: float
    intercept: float
    intercept_stderr: float
    n_points: int


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit:
    """Least-squares line through (x, y) with standard errors from the residuals.

    Parameters
    ----------
    x, y : ndarray, shape (n,)

    Returns
    -------
    LineFit

    Raises
    ------
    ValueError
        With fewer than three points (no error estimate).
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    if n < 3:
        raise ValueError(f"a line fit with error bars needs >= 3 points, got {n}")
    X = np.stack([x, np.ones(n)], axis=1)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    s2 = float(resid @ resid) / (n - 2)
    cov = s2 * np.linalg.inv(X.T @ X)
    return LineFit(
        slope=float(coef[0]),
        slope_stderr=float(np.sqrt(cov[0, 0])),
        intercept=float(coef[1]),
        intercept_stderr=float(np.sqrt(cov[1, 1])),
        n_points=n,
    )
