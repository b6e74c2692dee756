"""The arrays behind the allocation figures: the named sweeps that notebooks/allocation.ipynb shows."""

import numpy as np
import pytest

from rlv_igc.allocation.sweeps import NAMED_SWEEPS, named_sweep
from rlv_igc.vehicle import load_vehicle


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def test_pitch_sweep_meets_the_moment_below_reach_and_saturates_above(vehicle):
    d = named_sweep(vehicle, "pitch")
    below = d["moment"] < 0.99 * d["reach"]
    assert np.all(np.array(d["status"])[below] == "ATTAINED")
    assert np.all(d["residual"][below] < 1e-6 * d["reach"])
    above = d["moment"] > 1.01 * d["reach"]
    assert np.all(np.array(d["status"])[above] == "SATURATED")
    assert np.all(np.diff(d["residual"][above]) > 0)         # residual grows past the reach
    assert d["max_difference"] < 1e-6                          # the two solvers agree
    assert np.all(np.abs(d["delta_as"]) <= vehicle.delta_max + 1e-12)


def test_a_lost_surface_shrinks_the_reach_and_stays_at_zero(vehicle):
    full = named_sweep(vehicle, "roll")
    lost = named_sweep(vehicle, "roll-REO-lost")
    assert lost["reach"] < full["reach"]
    assert np.all(lost["delta_as"][:, 1] == 0.0) and np.all(lost["delta_cvx"][:, 1] == 0.0)


def test_stuck_surface_is_held(vehicle):
    d = named_sweep(vehicle, "yaw-LR-stuck-10deg")
    np.testing.assert_allclose(d["delta_as"][:, 7], np.deg2rad(10.0))
    assert d["max_difference"] < 1e-6


def test_named_sweeps_are_known_and_unknown_names_are_refused(vehicle):
    assert set(NAMED_SWEEPS) == {"pitch", "roll", "roll-REO-lost", "yaw-LR-stuck-10deg"}
    with pytest.raises(KeyError, match="no named sweep 'pitc'"):
        named_sweep(vehicle, "pitc")
