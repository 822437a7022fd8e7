"""A scipy peer for the calibration: what a careful user would write without catapult_opt's NLP.

scipy.optimize.least_squares (trust-region reflective, 2-point finite-difference
Jacobian with relative step 1e-6, xtol = ftol = 1e-12, within the bounds) over the
fitted keys; each residual evaluation integrates every run by solve_ivp DOP853
(rtol = atol = 1e-11) through the launch phases, events located by scipy, the
samples read off the dense output.  The forces are catapult_opt's own right-hand
sides (`dynamics.Dynamics`), so that both fit the same model.  The weights are
fixed (the noise given); the covariance is s^2 (J' J)^-1 from the last Jacobian.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from catapult_opt.dynamics import Params, parameter_values, start_position

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from references import scipy_launch_samples  # noqa: E402  (the tests' scipy launch)


def fit(problem, keys, bounds, runs, noise):
    """Least squares over ``keys``; runs: list of (the run's problem, LaunchRecord).

    Returns (values, standard errors, correlation matrix, function evaluations).
    """
    def residuals(theta):
        out = []
        for base, record in runs:
            p = parameter_values(base.with_values(dict(zip(keys, theta))).launcher)
            x, v, a = scipy_launch_samples(p, problem.fidelity, record.time)
            x0 = float(start_position(Params(p), problem.fidelity))
            model = {"position": x0 - x, "speed": -v, "acceleration": -a}
            for c, measured in record.channels.items():
                out.append((model[c] - measured) / noise[record.name][c])
        return np.concatenate(out)

    start = [problem.document[k.split(".")[0]][k.split(".")[1]] for k in keys]
    lo, hi = np.array([bounds[k] for k in keys]).T
    result = least_squares(residuals, start, bounds=(lo, hi), diff_step=1e-6, xtol=1e-12,
                           ftol=1e-12, x_scale=np.maximum(np.abs(start), (hi - lo) / 10))
    s2 = np.sum(result.fun**2) / (len(result.fun) - len(keys))
    cov = s2 * np.linalg.inv(result.jac.T @ result.jac)
    se = np.sqrt(np.diag(cov))
    return result.x, se, cov / np.outer(se, se), result.nfev + result.njev * len(keys)
