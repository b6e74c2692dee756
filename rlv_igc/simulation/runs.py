"""Named runs: the experiments the notebooks show and the tests check.

One place for the set-ups of the attitude chapter (``notebooks/attitude_control.ipynb``,
``tests/test_control_sim.py``): start ``Theta0 = [40, 0, 0] deg`` (a
reentry-like angle of attack), ``omega0 = 0``; plant inertia
``(1 + fraction) I`` with the vehicle's nominal I and ``fraction = +-0.3``
(Sect. 4's dI = 30% I); the paper's dD; optionally the surrogate
kinematic disturbance dF1 (:func:`~rlv_igc.simulation.case.kinematic_disturbance`).

A notebook shows :func:`named_run` ``(name)``; a test checks the arrays of
the same name. :data:`NAMED_RUNS` lists them.
"""

import functools

import numpy as np

from rlv_igc.simulation.case import Case, Command, Disturbance
from rlv_igc.simulation.engine import run
from rlv_igc.vehicle.model import load_vehicle

__all__ = ["THETA0", "STEP_SIZE", "RAMP_RATE", "RAMP_DURATION", "command", "attitude_case",
           "run_case", "NAMED_RUNS", "named_case", "named_run"]

_DEG = np.pi / 180.0
#: Initial attitude [alpha, beta, sigma], rad (40 deg: reentry-like alpha).
THETA0 = np.array([40.0, 0.0, 0.0]) * _DEG
#: Step applied to alpha, beta and sigma together, rad (5 deg each).
STEP_SIZE = np.array([5.0, 5.0, 5.0]) * _DEG
#: Ramp rate of alpha, beta and sigma, rad/s (1 deg/s each) ...
RAMP_RATE = np.array([1.0, 1.0, 1.0]) * _DEG
#: ... held for this long, s, then the command holds.
RAMP_DURATION = 10.0


def command(kind):
    """The :class:`Command` of kind "step", "ramp" or "hold" from :data:`THETA0`.

    Examples
    --------
    >>> np.degrees(command("step")(0.0)[0]).round(1)
    array([45.,  5.,  5.])
    """
    if kind == "step":
        return Command("step", THETA0, STEP_SIZE)
    if kind == "ramp":
        return Command("ramp", THETA0, RAMP_RATE, t_end=RAMP_DURATION)
    if kind == "hold":
        return Command("step", THETA0, np.zeros(3))
    raise ValueError(f"kind must be 'step', 'ramp' or 'hold'; found {kind!r}")


def attitude_case(preset, kind, t_final, inertia_fraction, with_dF1=False, *, vehicle=None,
                  name="", **controller_kw):
    """One attitude-only case on the control-oriented model (17)-(18).

    Parameters
    ----------
    preset : {"paper", "tuned", "lemma2"}
        Gain set (:data:`rlv_igc.control.PRESETS`).
    kind : {"step", "ramp", "hold"}
        Command (:func:`command`).
    t_final : float
        Duration, s.
    inertia_fraction : float
        Plant inertia is ``(1 + inertia_fraction) I``.
    with_dF1 : bool, optional
        Add the surrogate kinematic disturbance to (17).
    vehicle : Vehicle, optional
        The nominal vehicle (default :func:`~rlv_igc.vehicle.load_vehicle`).
    name : str, optional
    **controller_kw
        e.g. ``use_observers=False``.

    Returns
    -------
    Case
    """
    vehicle = load_vehicle() if vehicle is None else vehicle
    return Case(vehicle, command(kind), t_final=float(t_final), inertia_error=float(inertia_fraction),
                preset=preset, controller_options=tuple(controller_kw.items()),
                Theta0=THETA0, disturbance=Disturbance(moment=True, kinematic=bool(with_dF1)), name=name)


def run_case(preset, kind, t_final, inertia_fraction, with_dF1=False, **controller_kw):
    """:func:`~rlv_igc.simulation.run` of :func:`attitude_case` (same arguments).

    Examples
    --------
    >>> h = run_case("tuned", "hold", 0.05, 0.3)
    >>> bool(np.all(np.isfinite(h.M)))
    True
    """
    return run(attitude_case(preset, kind, t_final, inertia_fraction, with_dF1, **controller_kw))


#: The named runs of the attitude chapter: name -> arguments of :func:`attitude_case`.
NAMED_RUNS = {
    "attitude/paper-step-1.3I": dict(preset="paper", kind="step", t_final=100.0, inertia_fraction=0.3),
    "attitude/tuned-step-1.3I": dict(preset="tuned", kind="step", t_final=30.0, inertia_fraction=0.3),
    "attitude/tuned-step-0.7I": dict(preset="tuned", kind="step", t_final=30.0, inertia_fraction=-0.3),
    "attitude/tuned-ramp-1.3I": dict(preset="tuned", kind="ramp", t_final=30.0, inertia_fraction=0.3),
    "attitude/tuned-ramp-0.7I": dict(preset="tuned", kind="ramp", t_final=30.0, inertia_fraction=-0.3),
    "attitude/tuned-step-1.3I-dynamic-inversion": dict(preset="tuned", kind="step", t_final=30.0,
                                                       inertia_fraction=0.3, use_observers=False,
                                                       use_integrators=False),
    "attitude/lemma2-step-1.3I": dict(preset="lemma2", kind="step", t_final=30.0, inertia_fraction=0.3),
    "attitude/paper-hold-dF1": dict(preset="paper", kind="hold", t_final=30.0, inertia_fraction=0.3,
                                    with_dF1=True),
    "attitude/paper-hold-dF1-no-observers": dict(preset="paper", kind="hold", t_final=30.0,
                                                 inertia_fraction=0.3, with_dF1=True, use_observers=False),
    "attitude/tuned-hold-dF1": dict(preset="tuned", kind="hold", t_final=30.0, inertia_fraction=0.3,
                                    with_dF1=True),
    "attitude/tuned-hold-dF1-no-observers": dict(preset="tuned", kind="hold", t_final=30.0,
                                                 inertia_fraction=0.3, with_dF1=True, use_observers=False),
    "attitude/lemma2-hold-dF1": dict(preset="lemma2", kind="hold", t_final=30.0, inertia_fraction=0.3,
                                     with_dF1=True),
}


def named_case(name, vehicle=None):
    """The :class:`Case` of a named run (:data:`NAMED_RUNS`)."""
    if name not in NAMED_RUNS:
        raise KeyError(f"no named run {name!r}; known: {sorted(NAMED_RUNS)}")
    return attitude_case(vehicle=vehicle, name=name, **NAMED_RUNS[name])


@functools.lru_cache(maxsize=None)
def named_run(name):
    """The :class:`History` of a named run with the shipped vehicle (cached per process)."""
    return run(named_case(name))
