"""The statistics of a fit: covariance, standard errors, intervals, correlations.

From the weighted residuals' Jacobian in the fitted keys (along the shooting
constraints, `CalibrationNLP.reduced_jacobian`), the Gauss-Newton covariance
s^2 (J' J)^-1 and the normal intervals value +- q standard errors, and the
warnings they call for: keys at a bound, keys the records can hardly tell
apart, a combination of keys they cannot tell at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .settings import FitSettings


@dataclass
class Statistics:
    """Covariance (keys' units), standard errors, correlation, intervals, warnings."""

    covariance: np.ndarray
    standard_errors: np.ndarray
    correlation: np.ndarray
    intervals: dict
    warnings: list


def statistics(keys: tuple, values: dict, jacobian: np.ndarray | None, s2: float,
               free: np.ndarray, scale: np.ndarray, bounds: dict,
               settings: FitSettings) -> Statistics:
    """The statistics of fitted ``values``.

    Parameters
    ----------
    keys : tuple of str
    values : dict
        Key -> fitted value.
    jacobian : numpy.ndarray or None
        d(weighted residuals)/du for the free keys, u = theta / scale; None
        when it could not be computed.
    s2 : float
        Variance factor: the mean square weighted residual per degree of
        freedom (1 when the noise is given).
    free : numpy.ndarray of bool
        The keys not at a bound.
    """
    k = len(keys)
    cov = np.full((k, k), np.nan)
    warnings: list[str] = []
    if jacobian is not None:
        info = jacobian.T @ jacobian
        norm = np.sqrt(np.diag(info))
        normed = info / np.outer(norm, norm)
        eig, vec = np.linalg.eigh(normed)
        if eig[0] < settings.singular * eig[-1]:
            names = [f"{c:+.3f} {key}" for c, key in zip(vec[:, 0], np.array(keys)[free])
                     if abs(c) > 0.05]
            warnings.append("the records cannot tell apart a combination of the fitted keys "
                            f"({' '.join(names)}, in units of their standard deviations): fix "
                            "all but one of them, or add a run that separates them")
        inv = np.linalg.pinv(normed) / np.outer(norm, norm)
        cov[np.ix_(free, free)] = s2 * inv * np.outer(scale[free], scale[free])
    se = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    q = settings.quantile
    intervals = {key: (values[key] - q * se[i], values[key] + q * se[i])
                 for i, key in enumerate(keys)}
    for i, key in enumerate(keys):
        if not free[i]:
            warnings.append(f"{key} = {values[key]:.6g} is at its bound {bounds[key]}: no "
                            "interval; widen the bound if the value is plausible")
    for i in range(k):
        for j in range(i + 1, k):
            if abs(corr[i, j]) > settings.correlation_limit:
                warnings.append(f"{keys[i]} and {keys[j]} can hardly be told apart by these "
                                f"records (correlation {corr[i, j]:+.3f}); fix one, or add a "
                                "run that separates them (another mass, ...)")
    return Statistics(cov, se, corr, intervals, warnings)
