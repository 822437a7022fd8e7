"""The cord model against the paper's eq. (37), (38) and (40)."""

import numpy as np
import pytest

from catapult_opt.cords import CordCurve, shipped_cord

# eq. (37): (a1, a2, a3) of the lower (unloading) and upper (loading) curves
PAPER_UNLOADING = (1609.0, -617.95, 81.032)
PAPER_LOADING = (1735.0, -546.449, 67.707)


@pytest.mark.parametrize("branch, paper", [("unloading", PAPER_UNLOADING),
                                           ("loading", PAPER_LOADING)])
def test_fit_of_shipped_table_gives_eq37(branch, paper):
    curve = getattr(shipped_cord("paper-d30"), branch)
    np.testing.assert_allclose(curve.coefficients, paper, rtol=0.01)


def test_fit_correlations_meet_eq38():
    model = shipped_cord("paper-d30")
    assert model.unloading.correlation >= 0.98   # paper: 0.99
    assert model.loading.correlation >= 0.98     # paper: 0.98


def test_stored_work_of_one_cord_eq40():
    # eq. (40): the lower curve stores about 4872 J from 0 to 4 m
    assert shipped_cord("paper-d30").unloading.work(4.0) == pytest.approx(4872, rel=0.005)


def test_fit_recovers_an_exact_cubic():
    x = np.linspace(0, 5, 12)
    truth = (1200.0, -300.0, 40.0)
    curve = CordCurve.fit(np.column_stack([x, CordCurve(*truth).force(x)]))
    np.testing.assert_allclose(curve.coefficients, truth, rtol=1e-9)
    assert curve.correlation == pytest.approx(1.0, abs=1e-12)


def test_work_is_the_integral_of_force():
    curve = shipped_cord("paper-d30").loading
    x = np.linspace(0, 3.3, 20001)
    f = curve.force(x)
    trapezoid = float(np.sum((f[1:] + f[:-1]) / 2 * np.diff(x)))
    assert curve.work(3.3) == pytest.approx(trapezoid, rel=1e-7)
