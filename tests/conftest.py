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
