"""Defaults a designer can trust: the full model unless told otherwise, the ISA in both
fidelities, cords whose inertia scales with their count, and warnings where the model
leaves its data.

References: the shipped files as written; the ISA's closed form and its published
table; closed-form effective masses; the paper's printed cord polynomial, eq. (37).
"""

import math

import casadi as ca
import pytest

import catapult_opt
from catapult_opt.dynamics import (
    INDEX,
    PARAMETERS,
    Mode,
    Params,
    effective_mass,
    parameter_values,
)
from catapult_opt.problem import shipped_problems
from catapult_opt.report import simulation_report


def without_fidelity():
    doc = catapult_opt.load_problem("paper_example").document
    return catapult_opt.problem.from_dict({k: v for k, v in doc.items() if k != "fidelity"})


def test_a_problem_without_fidelity_runs_the_full_model():
    problem = without_fidelity()
    assert problem.fidelity == "full"
    _, full = catapult_opt.simulate(problem)
    _, paper = catapult_opt.simulate(catapult_opt.load_problem("paper_example"))
    # the full model's corrections change the launch (mirror, rope geometry, ...)
    assert abs(full.rail_length - paper.rail_length) > 0.1
    text = simulation_report(problem, full)
    assert ("fidelity full: unset, so taken as zero: catapult.slider_mass, "
            "catapult.travelling_pulley_mass") in " ".join(text.split())
    assert "uav.thrust_zero_speed unset, so the thrust is constant" in text


def test_the_shipped_paper_problems_keep_the_papers_model():
    for name in shipped_problems():
        if name.startswith(("paper_", "study_")) and name != "paper_vs_full":
            assert catapult_opt.load_problem(name).fidelity == "paper", name


@pytest.mark.parametrize("fidelity", ["paper", "full"])
@pytest.mark.parametrize("altitude, offset, table", [
    (1000.0, 0.0, 1.1117),    # ISA table, kg/m^3 (4 decimals)
    (2000.0, 0.0, 1.0065),
    (None, 15.0, 101325.0 / (287.05287 * 303.15)),  # sea-level pressure at 303.15 K
])
def test_altitude_and_temperature_offset_work_in_both_fidelities(fidelity, altitude, offset,
                                                                 table):
    base = catapult_opt.load_problem("paper_example").with_values({"fidelity": fidelity})
    isa = base.with_values({"environment.air_density": None, "environment.altitude": altitude,
                            "environment.temperature_offset": offset})
    rho = isa.launcher.environment.air_density
    assert rho == pytest.approx(table, abs=6e-5)
    _, by_isa = catapult_opt.simulate(isa)
    _, given = catapult_opt.simulate(base.with_values({"environment.air_density": rho}))
    assert by_isa.release_speed == pytest.approx(given.release_speed, rel=1e-12)


def test_air_density_and_the_isa_together_are_refused_naming_the_key():
    with pytest.raises(catapult_opt.ProblemError) as err:
        catapult_opt.load_problem("paper_example").with_values(
            {"environment.temperature_offset": 10.0})
    assert any(e.startswith("environment.temperature_offset = 10.0: give either the ISA")
               for e in err.value.errors)


def test_mass_per_cord_is_the_same_machine_as_the_cords_total_mass():
    base = catapult_opt.load_problem("paper_vs_full")
    each = base.with_values({"cords.mass": None, "cords.mass_per_cord": 10.0})
    _, total = catapult_opt.simulate(base)              # cords.mass 200 kg for 20 cords
    _, per_cord = catapult_opt.simulate(each)
    assert per_cord.release_speed == pytest.approx(total.release_speed, rel=1e-12)
    assert per_cord.energy.kinetic_machine == pytest.approx(total.energy.kinetic_machine,
                                                            rel=1e-12)
    with pytest.raises(catapult_opt.ProblemError, match="give either cords.mass"):
        base.with_values({"cords.mass_per_cord": 10.0})


def test_the_cords_inertia_is_symbolic_in_the_cord_count():
    """M(x) - m = [(m_s + n m_c / 3) / 4 + m_r] q^2: dM/dn = m_c / 12 q^2 for any n."""
    problem = catapult_opt.load_problem("paper_vs_full").with_values(
        {"cords.mass": None, "cords.mass_per_cord": 6.0})
    p = ca.SX(ca.DM(parameter_values(problem.launcher)))
    n = ca.SX.sym("n")
    p[INDEX["cord_count"]] = n
    x, d = 0.7, problem.launcher.catapult.pulley_offset
    m, _ = effective_mass(x, Params(p), Mode(True, 1, -1), problem.fidelity)
    slope = float(ca.jacobian(m, n))
    assert slope == pytest.approx(6.0 / 12 * x**2 / (x**2 + d**2), rel=1e-12)
    assert len(PARAMETERS) == len(set(PARAMETERS))


def test_the_paper_cord_polynomial_beyond_its_data_is_reported(paper_problem, paper_run):
    _, perf = paper_run
    text = " ".join(simulation_report(paper_problem, perf).split())
    # eq. (37)'s upper curve at x1 = x/2 < 0 against its mirror, at the farthest point
    a1, a2, a3 = 1735.0, -546.449, 67.707
    e = -perf.farthest_position / 2
    ratio = (a1 * e - a2 * e**2 + a3 * e**3) / (a1 * e + a2 * e**2 + a3 * e**3)
    assert f"come out {ratio:.2f} times as stiff as the mirror of the measured loading" in text
    assert f"x = {perf.farthest_position:.3f} m" in text
    problem = without_fidelity()  # fidelity full mirrors the curve: no such warning
    assert "beyond its data" not in simulation_report(problem,
                                                      catapult_opt.simulate(problem)[1])
    assert math.isclose(ratio, 1.58, abs_tol=0.01)
