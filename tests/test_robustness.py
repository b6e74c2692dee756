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


# ----------------------------------------------------------------------------- allocation
from rlv_igc.allocation import AllocationResult, Status, allocate_active_set  # noqa: E402

_B = np.array([[1.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
_LIM = np.full(3, 0.5)


def _assert_success_is_sound(res, lower, upper):
    if res.success:
        assert np.isfinite(res.delta).all() and np.isfinite(res.residual)
        assert np.all(res.delta >= lower) and np.all(res.delta <= upper)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", ["delta", "active_set"])
def test_nonfinite_or_invalid_warm_start_is_refused(bad, where):
    """A warm start holding NaN/inf (or an active set outside {-1, 0, 1}) raises.

    Failed before the fix: NaN deflections came back with ``success=True``.
    """
    good = allocate_active_set(_B, [0.4, 0.2], -_LIM, _LIM)
    if where == "delta":
        ws = AllocationResult(np.array([bad, 0.0, 0.0]), good.status, good.residual, good.cost,
                              1, good.active_set)
        err = NonFiniteError
    else:
        ws = AllocationResult(good.delta, good.status, good.residual, good.cost, 1,
                              np.array([0, 3 if np.isnan(bad) else 2, 0]))
        err = ValueError
    with pytest.raises(err, match="warm_start"):
        allocate_active_set(_B, [0.4, 0.2], -_LIM, _LIM, warm_start=ws)


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-160, 1e160, 1e200, 1e300])
@pytest.mark.parametrize("what", ["B_and_m", "m", "limits", "B"])
def test_attainment_does_not_overflow(scale, what):
    """Scaling B and m, or the limits, by 1e+-300 gives the same answer.

    Failed before the fix: with B ~ 1e300 the scaled norm overflowed, the
    deflections came back 0 and ATTAINED with an infinite residual.
    """
    m = np.array([0.4, 0.2])
    B, lo, hi = _B.copy(), -_LIM, _LIM
    ref = allocate_active_set(B, m, lo, hi)
    if what == "B_and_m":
        B, m = B * scale, m * scale
    elif what == "limits":
        lo, hi, m = lo * scale, hi * scale, m * scale
    elif what == "m":
        m = m * scale
    else:
        B = B * scale
    res = allocate_active_set(B, m, lo, hi)
    _assert_success_is_sound(res, lo, hi)
    assert np.isfinite(res.residual)
    if what == "B_and_m":
        assert res.status is ref.status
        np.testing.assert_allclose(res.delta, ref.delta, rtol=1e-12, atol=1e-15)
    elif what == "limits":
        assert res.status is ref.status
        np.testing.assert_allclose(res.delta, ref.delta * scale, rtol=1e-12, atol=0.0)
    elif what == "m":
        # a far unattainable (saturated) or a negligible (attained, ~0) moment
        assert res.status is (Status.SATURATED if scale > 1 else Status.ATTAINED)
    else:
        assert res.status is (Status.ATTAINED if scale > 1 else Status.SATURATED)
