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

from rlv_igc.paper import RETARGET_TIME_BASE
from rlv_igc.simulation.case import DEFAULT_SEED, Case, Command, Disturbance
from rlv_igc.simulation.engine import run
from rlv_igc.vehicle.effectors import realistic_vehicle
from rlv_igc.vehicle.model import load_vehicle

__all__ = ["THETA0", "STEP_SIZE", "RAMP_RATE", "RAMP_DURATION", "command", "attitude_case",
           "run_case", "NAMED_RUNS", "named_case", "named_run", "retarget_time", "flight_case",
           "NAMED_FLIGHTS", "named_flight_case", "named_flight", "FLIGHT_PRESET"]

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


# ---------------------------------------------------------------------------
# The integrated closed loop: Case 1 and Case 2 of Sect. 4
# ---------------------------------------------------------------------------

#: The preset Cases 1 and 2 fly by default (it flies with and without latency
#: compensation; the paper's own preset flies with it and diverges without it,
#: see ``book/paper_gains.md``).
FLIGHT_PRESET = "tuned"


def retarget_time(seed):
    """Case 2's ``t_r = 100 (1 + eps)`` s with ``eps ~ U(0, 1)`` from ``numpy.random.default_rng(seed)`` (Sect. 4).

    Examples
    --------
    >>> round(retarget_time(20261213), 3) == round(retarget_time(20261213), 3)
    True
    >>> 100.0 <= retarget_time(1) <= 200.0
    True
    """
    eps = float(np.random.default_rng(int(seed)).uniform(0.0, 1.0))
    return RETARGET_TIME_BASE * (1.0 + eps)


def flight_case(case=1, *, inertia_error=0.3, preset=FLIGHT_PRESET, clock="fixed", seed=DEFAULT_SEED,
                latency_compensation=True, vehicle=None, truth_vehicle=None, t_final=1500.0, name="", **kw):
    """Case 1 (original TAEM interface) or Case 2 (retarget at ``t_r``) of Sect. 4 on the 6-DOF closed loop.

    Parameters
    ----------
    case : {1, 2}
    inertia_error : float, optional
        Truth inertia ``(1 + f) I`` (Sect. 4: +-0.3).
    preset : str, optional
        Gain preset (default :data:`FLIGHT_PRESET`).
    clock : {"fixed", "measured"}, optional
    seed : int, optional
        Seeds Case 2's retarget time (:func:`retarget_time`).
    latency_compensation : bool, optional
    vehicle, truth_vehicle : Vehicle, optional
        Nominal and flown vehicle (default the shipped one, both).
    t_final : float, optional
        Time limit, s.
    **kw
        Other :class:`Case` fields (e.g. ``record_every``, ``guidance_period``).

    Returns
    -------
    Case
    """
    if case not in (1, 2):
        raise ValueError(f"case must be 1 or 2; found {case!r}")
    vehicle = load_vehicle() if vehicle is None else vehicle
    extra = {"retarget_time": retarget_time(seed), "retarget_taem": "retarget"} if case == 2 else {}
    return Case(vehicle, None, t_final=float(t_final), truth_vehicle=truth_vehicle, plant="six_dof",
                inertia_error=float(inertia_error), preset=preset, clock=clock, seed=int(seed),
                latency_compensation=bool(latency_compensation), taem="original",
                name=name or f"case{case}/{inertia_error:+.1f}", **extra, **kw)


#: Named flights: the book's Sect. 4 figures and Table 1, the tests and ``reproduce``.
NAMED_FLIGHTS = {
    # Sect. 4: the estimator and the terminal feedback on; the paper's path limits (no density
    # uncertainty allowance) and no sensed-load limiter (the nominal truth comes within 1 % of a
    # limit in 9 of 7,255 limiter periods only: with the limiter, Case 1 at +30 % moves by
    # 0.20 deg in sigma*, 0.57 ft and 0.037 ft/s at the stop; book/robust_guidance_diagnosis.md)
    "case1/+0.3": dict(case=1, inertia_error=0.3, path_protection=False, density_uncertainty=0.0),
    "case1/-0.3": dict(case=1, inertia_error=-0.3, path_protection=False, density_uncertainty=0.0),
    "case2/+0.3": dict(case=2, inertia_error=0.3, path_protection=False, density_uncertainty=0.0),
    "case2/-0.3": dict(case=2, inertia_error=-0.3, path_protection=False, density_uncertainty=0.0),
    # the paper's gains flown with the paper's guidance: no on-board estimator, the last
    # plan held open loop, no limiter (what book/paper_gains.md studies; issue 18's
    # additions would confound it)
    "case1/paper/+0.3": dict(case=1, inertia_error=0.3, preset="paper", estimator=False,
                             terminal="hold", path_protection=False,
                             density_uncertainty=0.0),
    "case1/paper-uncompensated/+0.3": dict(case=1, inertia_error=0.3, preset="paper",
                                           latency_compensation=False, estimator=False,
                                           terminal="hold", path_protection=False,
                                           density_uncertainty=0.0),
    # beyond the paper (issue 19): the same flights on the realistic vehicle, in the truth and in
    # the flight software: winged-cone moment tables, hydraulic actuators and the Orbiter's aft
    # jets; "realistic" is the jets' schedule (rlv_igc.vehicle.realistic_vehicle: "pitch_kept",
    # the pitch jets kept on to Mach 1; None: no jets)
    "case1/+0.3/realistic": dict(case=1, inertia_error=0.3, path_protection=False,
                                 density_uncertainty=0.0, realistic="pitch_kept"),
    "case2/+0.3/realistic": dict(case=2, inertia_error=0.3, path_protection=False,
                                 density_uncertainty=0.0, realistic="pitch_kept"),
    # the attitude chapter's: the first 60 s of Case 1 with the jets, and without them
    # (the loop departs: book/wingedcone_moments.md)
    "case1/+0.3/realistic/60s": dict(case=1, inertia_error=0.3, path_protection=False,
                                     density_uncertainty=0.0, realistic="pitch_kept",
                                     t_final=60.0),
    "case1/+0.3/realistic-no-jets/60s": dict(case=1, inertia_error=0.3, path_protection=False,
                                             density_uncertainty=0.0, realistic=None,
                                             t_final=60.0),
}


def named_flight_case(name, vehicle=None):
    """The :class:`Case` of a named flight (:data:`NAMED_FLIGHTS`).

    Parameters
    ----------
    name : str
        A key of :data:`NAMED_FLIGHTS`.
    vehicle : Vehicle, optional
        The nominal vehicle (default: the shipped one; for a flight with a
        ``realistic`` entry, ``realistic_vehicle(jets=realistic)``). A
        realistic flight flies its vehicle in the truth and in the flight
        software alike.

    Returns
    -------
    Case

    Examples
    --------
    >>> c = named_flight_case("case1/+0.3/realistic")
    >>> c.name, c.vehicle.actuators is not None, c.truth_vehicle is c.vehicle
    ('case1/+0.3/realistic', True, True)
    >>> named_flight_case("case1/+0.3").vehicle.actuators is None
    True
    >>> named_flight_case("case1/+0.3/realistic-no-jets/60s").vehicle.rcs is None
    True
    """
    if name not in NAMED_FLIGHTS:
        raise KeyError(f"no named flight {name!r}; known: {sorted(NAMED_FLIGHTS)}")
    kw = dict(NAMED_FLIGHTS[name])
    if "realistic" not in kw:
        return flight_case(vehicle=vehicle, name=name, **kw)
    jets = kw.pop("realistic")
    vehicle = realistic_vehicle(jets=jets) if vehicle is None else vehicle
    return flight_case(vehicle=vehicle, truth_vehicle=vehicle, name=name, **kw)


@functools.lru_cache(maxsize=None)
def named_flight(name):
    """The :class:`History` of a named flight with the shipped vehicle (cached per process)."""
    return run(named_flight_case(name))
