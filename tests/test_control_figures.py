"""Figure functions of the attitude controller return the arrays they draw."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from rlv_igc.vehicle import load_vehicle
from rlv_igc.simulation import Case, Command, run
from rlv_igc.figures.control import attitude_tracking, error_norm_comparison, observer_estimates

I = load_vehicle().inertia
THETA0 = np.radians([40.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def history():
    return run(Case(load_vehicle(), Command("step", THETA0, np.radians([1.0, 0, 1.0])), t_final=2.0,
                    preset="tuned", inertia_error=0.3))


def test_attitude_tracking(history):
    d = attitude_tracking(history, draw=True)
    np.testing.assert_allclose(d["sigma_o_deg"], np.degrees(history.Theta - history.Theta_cmd))
    np.testing.assert_allclose(d["sigma_i_degps"], np.degrees(history.omega - history.omega_star))
    assert d["fig"] is not None and len(d["fig"].axes) == 3
    assert d["sigma_o_deg"][0, 0] == pytest.approx(-1.0)


def test_observer_estimates(history):
    d = observer_estimates(history, window=20, draw=True)
    n = len(history.t) - 20
    assert d["t"].shape == (n,) and d["dF2_hat"].shape == (n, 3)
    np.testing.assert_allclose(d["dF2_true"][0], history.dF2_true[1:21].mean(axis=0))
    assert len(d["fig"].axes) == 2


def test_error_norm_comparison(history):
    d = error_norm_comparison({"tuned": history}, draw=True)
    t, n = d["tuned"]
    assert n[0] == pytest.approx(np.sqrt(2.0))
    assert d["fig"] is not None
