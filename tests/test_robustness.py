"""Issue 12, section 1: no silent wrong answers, no state corrupted by a failed call.

Each test here failed on the code before the fix it names (see the
docstrings); together with ``tests/test_bad_inputs.py`` they pin the
classes of defect, not the single cases.
"""

import copy
import warnings

import numpy as np
import pytest

from rlv_igc.control import AttitudeController, make_controller
from rlv_igc.errors import NonFiniteError
from rlv_igc.vehicle import load_vehicle

I = load_vehicle().inertia
Z3 = np.zeros(3)


def _controller_state(c):
    """Every piece of state a step may change, deep-copied."""
    return copy.deepcopy({"x2o": c.x2o, "x2i": c.x2i, "t_last": c.t_last,
                          "outer": vars(c.outer_observer), "inner": vars(c.inner_observer),
                          "diff": vars(c.differentiator), "state": vars(c.state)})


def _assert_same_state(a, b):
    assert a.keys() == b.keys()
    for key in a:
        va, vb = a[key], b[key]
        if isinstance(va, dict):
            _assert_same_state(va, vb)
        elif isinstance(va, np.ndarray) or isinstance(vb, np.ndarray):
            np.testing.assert_array_equal(va, vb, err_msg=key)
        else:
            assert va == vb, key


# ----------------------------------------------------------------------------- controller
_OVERFLOWING_STEPS = [
    pytest.param(dict(Theta_cmd_dot=[1e300, 0.0, 0.0]), id="huge-cmd-rate"),
    pytest.param(dict(Theta_cmd=[1e200, 0.0, 0.0]), id="huge-cmd"),
    pytest.param(dict(Theta_cmd_dot=[0.0, 0.0, 1e308]), id="max-float-cmd-rate"),
    pytest.param(dict(omega=[1e154, 0.0, 0.0]), id="huge-rate"),
    pytest.param(dict(omega=[0.0, -1e300, 1e300]), id="huge-rates"),
]


@pytest.mark.parametrize("preset", ["paper", "tuned"])
@pytest.mark.parametrize("bad", _OVERFLOWING_STEPS)
def test_failed_controller_step_leaves_state_unchanged(preset, bad):
    """A step that raises leaves every state as before; the next step is normal.

    Failed before the fix: the differentiator had stored inf, so every
    later step with normal inputs raised too (the controller latched).
    """
    rng = np.random.default_rng(3)
    ref = make_controller(I, preset)
    c = make_controller(I, preset)
    samples = [(np.radians([40.0, 1.0, 10.0]) + rng.normal(0, 0.02, 3), rng.normal(0, 0.02, 3),
                np.radians([41.0, 0.0, 12.0]), rng.normal(0, 0.01, 3)) for _ in range(4)]
    for k, s in enumerate(samples[:2]):
        ref.step(k * ref.dt, *s)
        c.step(k * c.dt, *s)
    before = _controller_state(c)
    args = dict(zip(("Theta", "omega", "Theta_cmd", "Theta_cmd_dot"), samples[2]))
    args.update({k: np.asarray(v, dtype=float) for k, v in bad.items()})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(NonFiniteError):
            c.step(2 * c.dt, **args)
    _assert_same_state(before, _controller_state(c))
    for k, s in enumerate(samples[2:], start=2):      # same numbers as a controller never hit
        np.testing.assert_array_equal(c.step(k * c.dt, *s), ref.step(k * ref.dt, *s))
