"""Warm starts along a sweep: the secant predictor and the infeasible chain.

The reference for every answer is a single cold `optimise` call of the same
point: a warm start may change how IPOPT gets there, never where it ends.
"""

import pytest

import catapult_opt
from catapult_opt.continuation import _weights, positions_on_line, predicted
from catapult_opt.optimiser import Optimiser
from catapult_opt.sweeps import sweep

# warm and cold solves converge to the same KKT point within IPOPT's tolerance
# (1e-8, scaled): 1e-6 relative on the objective, as in test_sweep
REL = 1e-6


@pytest.fixture(scope="module")
def min_rail():
    return catapult_opt.load_problem("paper_min_rail")


def test_positions_only_straight_on_along_one_key():
    a, b = {"m": 120.0, "n": 8}, {"m": 122.0, "n": 8}
    assert positions_on_line([a, b], {"m": 124.0, "n": 8}) == [120.0, 122.0, 124.0]
    assert positions_on_line([a, b], {"m": 126.0, "n": 8}) == [120.0, 122.0, 126.0]
    assert positions_on_line([a, b], {"m": 120.0, "n": 8}) is None    # turned back
    assert positions_on_line([a, b], {"m": 128.0, "n": 8}) is None    # too far ahead
    assert positions_on_line([a, b], {"m": 124.0, "n": 12}) is None   # another key moved too
    assert positions_on_line([a], {"m": 122.0, "n": 8}) is None       # one point is no line
    turn = [a, b, {"m": 122.0, "n": 12}]                                # a serpentine turn
    assert positions_on_line(turn, {"m": 122.0, "n": 16}) is None
    assert positions_on_line(turn[1:], {"m": 122.0, "n": 16}) == [8.0, 12.0, 16.0]


def test_lagrange_weights_reproduce_a_quadratic_exactly():
    t, at = [120.0, 122.0, 125.0], 126.5
    c = _weights(t, at)
    for f in (lambda x: 1.0, lambda x: x, lambda x: 3 * x**2 - x + 2):
        assert sum(ci * f(ti) for ci, ti in zip(c, t)) == pytest.approx(f(at), rel=1e-12)


def test_predicted_starts_converge_to_the_cold_optimum_in_fewer_iterations(min_rail):
    masses = (158.0, 160.0, 162.0, 164.0)  # 19 cords from 160 kg, the same active limits
    opt = Optimiser()
    history = [opt.optimise(min_rail.with_values({"uav.mass": masses[0]}))]
    for m in masses[1:3]:
        history.append(opt.optimise(min_rail.with_values({"uav.mass": m}), warm=history[-1]))
    point = min_rail.with_values({"uav.mass": masses[3]})
    plain = opt.optimise(point, warm=history[-1])
    secant = opt.optimise(point, warm=predicted(history[-2:], list(masses[1:3]), masses[3]))
    quadratic = opt.optimise(point, warm=predicted(history, list(masses[:3]), masses[3]))
    cold = Optimiser().optimise(point)
    for result in (plain, secant, quadratic):
        assert result.feasible and result.design["cord_count"] == cold.design["cord_count"]
        assert result.objective == pytest.approx(cold.objective, rel=REL)
        assert result.design["release_position"] == pytest.approx(
            cold.design["release_position"], rel=REL)
    its = [r.solver["iterations"] for r in (plain, secant, quadratic)]
    assert its[0] > its[1] >= its[2], its


def test_infeasible_points_are_confirmed_cold_once_then_chain_warm(min_rail):
    """Past 180 kg no count meets 10 g and 1.15 v_stall within the bounds (paper_min_rail).

    The first infeasible point after a feasible one is solved again cold; the
    next ones start from it.  Each agrees with a single cold optimise call.
    """
    masses = [176.0, 178.0, 180.0, 182.0, 184.0]
    table = sweep(min_rail, {"uav.mass": masses})
    starts = [row["start"] for row in table.rows]
    statuses = [row["status"] for row in table.rows]
    assert statuses == ["optimal", "optimal", "infeasible", "infeasible", "infeasible"]
    assert starts == ["cold", "warm", "cold after warm", "warm", "warm"]
    for row in table.rows:
        single = Optimiser().optimise(min_rail.with_values({"uav.mass": row["uav.mass"]}))
        assert row["verified"] is single.feasible
        if single.feasible:
            assert row["objective"] == pytest.approx(single.objective, rel=REL)
        else:  # the same least-violation design, re-simulated
            assert row["release_speed"] == pytest.approx(
                single.verified.performance.release_speed, rel=1e-6)
            assert row["message"] == "; ".join(single.diagnosis)


def test_certified_count_sets_give_the_exact_search_answer_point_by_point():
    """150-178 kg in 40 steps: most points solve one count; each equals a cold exact search."""
    problem = catapult_opt.load_problem("paper_min_rail")
    masses = [150.0 + 28.0 * k / 39 for k in range(40)]
    table = sweep(problem, {"uav.mass": masses})
    certified = sum(row["solves"] == 1 for row in table.rows)
    assert certified >= 20, certified
    counts = set()
    for row in table.rows:
        single = Optimiser().optimise(problem.with_values({"uav.mass": row["uav.mass"]}))
        assert row["verified"] is single.feasible is True
        assert row["design.cord_count"] == single.design["cord_count"], row["uav.mass"]
        assert row["objective"] == pytest.approx(single.objective, rel=REL)
        counts.add(row["design.cord_count"])
    assert counts == {18, 19, 20}   # the best count switches twice along the way


def test_a_wrong_certificate_falls_back_to_the_exact_search():
    from dataclasses import replace

    from catapult_opt.continuation import Certificate, Estimate

    problem = catapult_opt.load_problem("paper_min_rail").with_values({"uav.mass": 160.0})
    optimiser = Optimiser()
    exact = optimiser.optimise(problem)
    n = exact.design["cord_count"]
    # claims n cords are the best by far, with a rail 1 m shorter than it is
    wrong = Certificate({1: "bound", -1: "bound"}, {
        k: Estimate(exact.objective + (-1.0 if k == n else 5.0), 0.0) for k in range(1, 21)})
    bad = replace(exact, search=replace(exact.search, certificate=wrong))
    again = optimiser.optimise(problem, warm=bad)
    assert again.search.certified is False          # the best count's solve missed its band
    assert again.design["cord_count"] == n
    assert again.objective == pytest.approx(exact.objective, rel=REL)
    assert again.solver["solves"] > 1
