"""Calibration from launch records, against known true values and an independent fit.

The records are synthetic: the event-driven simulator's launch with stated true
values plus Gaussian noise of a stated size (`synthetic_records`, and the shipped
example's `problems/calibration/make_records.py`).  The references: the true
values themselves; a coverage count over 50 noise seeds (binomial: 150 intervals
at 95 %); scipy's least_squares on the single-shooting problem, each launch
integrated by scipy's DOP853 through its phases (no NLP, no CVODES).
"""

import dataclasses

import numpy as np
import pytest
from references import scipy_launch_samples
from scipy.optimize import least_squares

import catapult_opt
from catapult_opt.atmosphere import STANDARD_GRAVITY
from catapult_opt.calibration import Calibrator
from catapult_opt.dynamics import Params, parameter_values, start_position
from catapult_opt.synthetic_records import synthetic_record

# the true values and noise of problems/calibration/make_records.py
TRUE = {"catapult.friction": 0.12, "cords.force_scale": 0.95, "uav.drag_coefficient": 0.5}
STATED_NOISE = {"run_175kg.csv": {"position": 0.002, "acceleration": 0.03 * STANDARD_GRAVITY},
                "run_120kg.csv": {"position": 0.002, "speed": 0.05}}


@pytest.fixture(scope="module")
def calibrator():
    return Calibrator()


@pytest.fixture(scope="module")
def shipped(calibrator):
    return calibrator.calibrate("paper_calibration")


def test_shipped_records_give_intervals_that_hold_the_true_values(shipped):
    for key, truth in TRUE.items():
        lo, hi = shipped.intervals[key]
        assert lo <= truth <= hi, (key, shipped.intervals[key])
        assert hi - lo < 0.05 * truth  # and say something: within 5 % of the value
    for run in shipped.runs:
        for channel, sigma in STATED_NOISE[run.record.name].items():
            # the RMS of 117-271 Gaussian draws lies within 15 % of their sigma
            assert run.rms(channel) == pytest.approx(sigma, rel=0.15), (run.label, channel)
            assert run.estimated[channel]
            assert run.agreement(channel) < 0.01  # RK4 of the fit vs CVODES, in sigma
    assert shipped.ok and shipped.dof == sum(2 * len(r.record) for r in shipped.runs) - 3


def _single_shooting_residuals(result):
    """Weighted residuals of the records against scipy's integration, by theta."""
    problem = result.problem
    bases = [problem.with_values(run.values) for run in result.runs]

    def residuals(theta):
        out = []
        for run, base in zip(result.runs, bases):
            p = parameter_values(base.with_values(dict(zip(result.keys, theta))).launcher)
            times = run.record.time[run.used]
            x, v, a = scipy_launch_samples(p, problem.fidelity, times)
            x0 = float(start_position(Params(p), problem.fidelity))
            model = {"position": x0 - x, "speed": -v, "acceleration": -a}
            for c in run.residuals:
                out.append((model[c] - run.record.channels[c][run.used]) / run.noise[c])
        return np.concatenate(out)

    return residuals


def test_fit_and_covariance_match_scipy_least_squares_by_simulation(shipped):
    residuals = _single_shooting_residuals(shipped)
    start = [shipped.start[k] for k in shipped.keys]
    bounds = np.array([shipped.bounds[k] for k in shipped.keys]).T
    peer = least_squares(residuals, start, bounds=bounds, diff_step=1e-6, xtol=1e-12,
                         ftol=1e-12, x_scale=[0.1, 1.0, 0.4])
    se = np.array([shipped.standard_errors[k] for k in shipped.keys])
    fitted = np.array([shipped.values[k] for k in shipped.keys])
    np.testing.assert_allclose(peer.x, fitted, atol=0.01 * se.min())  # within 1/100 sigma
    s2 = np.sum(peer.fun**2) / (len(peer.fun) - len(start))
    cov = s2 * np.linalg.inv(peer.jac.T @ peer.jac)
    np.testing.assert_allclose(np.sqrt(np.diag(cov)), se, rtol=0.02)
    corr = cov / np.outer(np.sqrt(np.diag(cov)), np.sqrt(np.diag(cov)))
    np.testing.assert_allclose(corr, shipped.correlation, atol=0.02)


def _exact_records(problem, runs):
    return [synthetic_record(problem.with_values({**TRUE, **values}), rate,
                             {c: 0.0 for c in noise}, 0, source=name)
            for name, values, rate, noise in runs]


def test_intervals_cover_the_truth_in_90_to_99_percent_of_50_noise_seeds(calibrator):
    # 125 samples/s and 8 ms RK4 steps keep the 50 fits quick; the re-simulation
    # checks that the fit's RK4 still agrees with CVODES (result.ok)
    problem = catapult_opt.load_problem("paper_calibration").with_values(
        {"calibrate.max_step": 0.008})
    runs = [("run_175kg.csv", {"uav.mass": 175.0}, 125.0, {"position": 0.002,
                                                           "acceleration": 0.3}),
            ("run_120kg.csv", {"uav.mass": 120.0}, 125.0, {"position": 0.002, "speed": 0.05})]
    exact = _exact_records(problem, runs)
    covered = []
    for seed in range(50):
        rng = np.random.default_rng(1000 + seed)
        noisy = [dataclasses.replace(r, channels={c: v + rng.normal(0.0, noise[c], v.size)
                                                  for c, v in r.channels.items()})
                 for r, (_, _, _, noise) in zip(exact, runs)]
        result = calibrator.calibrate(problem, records=noisy)
        assert result.ok, result.warnings
        covered += [lo <= TRUE[k] <= hi for k, (lo, hi) in result.intervals.items()]
    assert 0.90 * 150 <= sum(covered) <= 0.99 * 150, sum(covered)


def test_a_second_mass_tells_friction_from_thrust(calibrator):
    """To release, mu M g cos(alpha) and the thrust push alike on one mass; two masses differ."""
    problem = catapult_opt.load_problem("paper_calibration").with_values({"calibrate": {
        "parameters": {"catapult.friction": {"min": 0.0, "max": 0.3},
                       "uav.thrust": {"min": 0.0, "max": 1000.0}}}})
    truth = {"catapult.friction": 0.12, "uav.thrust": 300.0}
    noise = {"position": 0.002, "acceleration": 0.3}
    records = [synthetic_record(problem.with_values({**truth, "uav.mass": m}), 500.0, noise,
                                seed, until="release", source=f"{m:g}kg.csv")
               for m, seed in ((175.0, 1), (100.0, 2))]
    one = calibrator.calibrate(problem, data=["175kg.csv"], records=records[:1])
    two = calibrator.calibrate(problem.with_values({"calibrate.runs": {
        "175kg.csv": {"uav.mass": 175.0}, "100kg.csv": {"uav.mass": 100.0}}}),
        records=records)
    assert abs(one.correlation[0, 1]) > 0.99
    assert any("can hardly be told apart" in w for w in one.warnings)
    assert abs(two.correlation[0, 1]) < 0.95
    assert two.standard_errors["catapult.friction"] < one.standard_errors[
        "catapult.friction"] / 3
    for result in (one, two):
        for key, value in truth.items():
            lo, hi = result.intervals[key]
            assert lo <= value <= hi, (key, result.intervals[key])


def test_full_model_fit_recovers_a_slider_mass_from_noise_free_records(calibrator):
    """Fidelity full: the effective mass, rope geometry, hysteresis; exact data, exact answer."""
    base = catapult_opt.load_problem("paper_calibration").with_values({
        "fidelity": "full", "cords.mass_per_cord": 2.0,
        "calibrate": {"parameters": {"catapult.slider_mass": {"min": 0.0, "max": 40.0},
                                     "catapult.friction": {"min": 0.0, "max": 0.3}},
                      "noise": {"position": 0.002, "speed": 0.05}}})
    truth = {"catapult.slider_mass": 12.0, "catapult.friction": 0.11}
    record = synthetic_record(base.with_values(truth), 500.0, {"position": 0.0, "speed": 0.0},
                              0, source="exact.csv")
    result = calibrator.calibrate(base, data=["exact.csv"], records=[record])
    for key, value in truth.items():
        assert result.values[key] == pytest.approx(value, rel=1e-4), key
    assert result.chi2 < 1e-4  # the fit's RK4 against CVODES, in the stated sigmas


def test_samples_past_the_farthest_point_are_not_fitted(calibrator, shipped):
    problem = catapult_opt.load_problem("paper_calibration")
    records = [run.record for run in shipped.runs]
    first = records[0]
    t_extra = first.time[-1] + 0.05 + 0.002 * np.arange(10)
    longer = dataclasses.replace(first, time=np.concatenate([first.time, t_extra]), channels={
        c: np.concatenate([v, np.full(10, 1e3)]) for c, v in first.channels.items()},
        lines=np.arange(len(first) + 10))
    result = calibrator.calibrate(problem, records=[longer, records[1]])
    assert (~result.runs[0].used).sum() == 10
    assert any("10 samples after the farthest point" in w for w in result.warnings)
    for key in TRUE:
        assert result.values[key] == pytest.approx(shipped.values[key],
                                                   abs=1e-3 * shipped.standard_errors[key])


def test_records_of_the_acceleration_alone_settle_their_phases(calibrator):
    """The release's jump of the acceleration (the UAV leaves) must not flip the phases."""
    problem = catapult_opt.load_problem("paper_calibration").with_values({"calibrate.runs": {
        "a175.csv": {"uav.mass": 175.0}, "a120.csv": {"uav.mass": 120.0}}})
    records = [synthetic_record(problem.with_values({**TRUE, "uav.mass": m}), 500.0,
                                {"acceleration": 0.3}, seed, source=f"a{m:g}.csv")
               for m, seed in ((175.0, 1), (120.0, 2))]
    result = calibrator.calibrate(problem, records=records)
    assert result.ok and not any("did not settle" in w for w in result.warnings)
    assert all(run.used.all() for run in result.runs)
    for key, truth in TRUE.items():  # one noise draw: within 4 standard errors
        assert abs(result.values[key] - truth) < 4 * result.standard_errors[key], key
