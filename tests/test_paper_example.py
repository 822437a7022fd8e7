"""The paper's numerical example: the figures it prints, within the stated tolerances."""

import pytest


def test_release_time_and_speed(paper_run):
    _, perf = paper_run
    assert perf.release_time == pytest.approx(0.48, rel=0.02)     # t_F
    assert perf.release_speed == pytest.approx(30.0, rel=0.01)    # v_F
    assert perf.release_position == pytest.approx(-0.6737, abs=1e-9)


def test_peak_acceleration_about_9g_at_the_start(paper_run):
    trajectory, perf = paper_run
    assert perf.peak_acceleration_g == pytest.approx(9.0, rel=0.03)
    assert abs(trajectory.a[0]) / trajectory.gravity == pytest.approx(perf.peak_acceleration_g)


def test_rest_time_and_rail_length(paper_run):
    _, perf = paper_run
    assert perf.rest_time == pytest.approx(2.87, rel=0.05)        # t_k
    assert perf.rail_length == pytest.approx(9.0, abs=0.5)        # read off Fig. 7


# eq. (44)-(57); A_mu3 is not among them (see the README: it does not follow
# from the paper's own eq. (53)-(54)).
PAPER_ENERGY = {"cords": 95635.0, "thrust": 2168.5, "gravity": 4294.4,
                "friction_rail": 1602.0, "friction_lift": -45.0, "drag": 3583.0}


@pytest.mark.parametrize("term", sorted(PAPER_ENERGY))
def test_energy_terms_eq44_to_57(paper_run, term):
    _, perf = paper_run
    assert getattr(perf.energy, term) == pytest.approx(PAPER_ENERGY[term], rel=0.02)


def test_energy_balance_closes(paper_run):
    _, perf = paper_run
    # the paper accepts 0.51 %; integrated work terms close to the integrator's tolerance
    assert abs(perf.energy.residual) / perf.energy.supplied < 1e-7


def test_requirements_hold(paper_run):
    _, perf = paper_run
    assert perf.feasible
