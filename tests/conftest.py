"""Shared fixtures: the paper's example, simulated once per test session."""

import pytest

from catapult_opt.performance import simulate
from catapult_opt.problem import load_problem


@pytest.fixture(scope="session")
def paper_problem():
    return load_problem("paper_example")


@pytest.fixture(scope="session")
def paper_run(paper_problem):
    """(trajectory, performance) of the paper's example."""
    return simulate(paper_problem)


@pytest.fixture(scope="session")
def mass_sweep():
    """paper_min_rail over 150-180 kg: the optimum's cord count changes, 180 kg fails."""
    import catapult_opt

    return catapult_opt.sweep("paper_min_rail", vary={"uav.mass": "150:180:4"})
