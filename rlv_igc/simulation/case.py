"""What a run depends on, as values: :class:`Case`, :class:`Command`, :class:`Disturbance`.

A :class:`Case` is frozen and picklable (a Monte Carlo campaign ships it
to a worker as it is). Everything a run uses comes from it: the
controller's (nominal) vehicle and the truth vehicle, the inertia error,
the plant, the gain preset, the command, the disturbances, the sample
time, the duration, the seed and how densely to record. Nothing is read
from a default file behind the caller's back.
"""

import math
import numbers
from dataclasses import dataclass, field, fields, replace

import numpy as np

from rlv_igc.control.gains import PRESETS
from rlv_igc.dynamics.control_oriented import paper_disturbance
from rlv_igc.errors import DimensionError, DomainError, InputTypeError, NonFiniteError, check_real
from rlv_igc.gpm import METHODS
from rlv_igc.vehicle import Vehicle
from rlv_igc.paper import DISTURBANCE_AMPLITUDE, DISTURBANCE_HALF_PERIODS, GUIDANCE_FIRST_UPDATE, T_SAMPLE

__all__ = ["make_case_controller", "Command", "Disturbance", "Case", "PLANTS", "CLOCKS", "GUIDANCE_MODES", "FAILURE_MODES",
           "DEFAULT_SEED", "PATH_MARGIN", "kinematic_disturbance", "failure_angle", "CASE_CHECKS",
           "DISTURBANCE_CHECKS", "DENSITY_UNCERTAINTY", "check_path_margin", "check_integer", "TERMINAL_MODES"]

#: The project's recorded seed (README, ``tests/conftest.py``).
DEFAULT_SEED = 20261213

#: Default planning margin of the 6-DOF loop (:attr:`Case.path_margin`): the
#: guidance plans against its three path limits lowered by this fraction.
#: *Surrogate*: the paper gives none; 2 % covers the 0.8 % load-factor
#: excess measured on the nominal truth without it
#: (:func:`rlv_igc.simulation.closed_loop.guidance_vehicle`).
PATH_MARGIN = 0.02

#: Default relative uncertainty of the flight software's lift and drag
#: coefficients (:attr:`Case.density_uncertainty`): the re-plans plan the
#: dynamic pressure and the heat rate against the highest density their
#: sensed ``K_L, K_D`` allow with ``|k_CL - 1|, |k_CD - 1| <= u``
#: (``book/errata.md`` G5). *Surrogate*: the surrogate aero deck states no
#: uncertainty; 0.10 is the campaign's CL and CD half-width
#: (:class:`rlv_igc.campaign.Dispersion`).
DENSITY_UNCERTAINTY = 0.10

#: The plants of :func:`rlv_igc.simulation.run`: the control-oriented model
#: (17)-(18) (``plants.py``) and the integrated 6-DOF closed loop
#: (``closed_loop.py``: guidance, attitude control, allocation, eqs. (1)-(12)).
PLANTS = ("control_oriented", "six_dof")

#: Guidance modes of the closed loop: ``online`` (Steps 1-3 of Sect. 3.1:
#: re-solves every Delta T) or ``offline`` (the baseline: the off-line
#: Step-1 plan tracked to the end, no re-solve).
GUIDANCE_MODES = ("online", "offline")

#: Effector failure models of the closed loop (Case 3, beyond the paper):
#: ``stuck`` at the deflection of the failure time, ``zero`` (held at 0 rad),
#: or a hard-over ``hardover+`` / ``hardover-`` (driven to the allocator's
#: upper / lower deflection limit (31), +-40 deg, and held there).
FAILURE_MODES = ("stuck", "zero", "hardover+", "hardover-")

#: Guidance clocks of the closed loop: ``fixed`` (Delta T = guidance_period)
#: or ``measured`` (Delta T = the solve's wall time, Remark 1).
CLOCKS = ("fixed", "measured")

#: What the closed loop flies once the re-solves stop (``final_hold`` s before
#: the plan's end): ``hold`` the last plan open loop (the paper), ``feedback``
#: the last plan with the terminal predictor-corrector of
#: :mod:`rlv_igc.guidance.terminal` down to the h_f crossing (beyond the paper).
TERMINAL_MODES = ("hold", "feedback")
#: how the on-line warm re-solves are solved (:class:`rlv_igc.guidance.OnlineGuidance`'s
#: ``resolver``): the active-set Newton re-solve with IPOPT behind it, or IPOPT
RESOLVERS = METHODS


def _vec3(name, v):
    return _numbers(3)(name, v)


# --- the checks of the fields of Case and Disturbance: each builds ``check(name, value) -> value``
def _real(**bounds):
    """A real number (:func:`~rlv_igc.errors.check_real`: type, finiteness, ``bounds``) as a float."""
    return lambda name, v: check_real(name, v, **bounds)


def check_integer(name, value, low=0):
    """``value`` as an int ``>= low``; a bool, a float (even 5.0: never truncated), a string or None
    is refused.

    Raises
    ------
    InputTypeError
        Not an int (numpy ints are ints).
    DomainError
        Below ``low``.

    Examples
    --------
    >>> check_integer("seed", 2.5)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.InputTypeError: seed must be an int; found float 2.5
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{name} must be an int; found {type(value).__name__} {value!r}")
    if value < low:
        raise DomainError(f"{name} must be an int >= {low}; found {value}")
    return int(value)


def _integer(low):
    """An int ``>= low`` (:func:`check_integer`)."""
    return lambda name, v: check_integer(name, v, low)


def _optional(check):
    """None, or what ``check`` accepts."""
    return lambda name, v: None if v is None else check(name, v)


def _flag(name, v):
    if not isinstance(v, (bool, np.bool_)):
        raise InputTypeError(f"{name} must be True or False; found {type(v).__name__} {v!r}")
    return bool(v)


def _one_of(choices):
    def check(name, v):
        if not (isinstance(v, str) and v in choices):
            raise DomainError(f"{name} must be one of {tuple(choices)}; found {v!r}")
        return v
    return check


def _instance(cls, hint=""):
    def check(name, v):
        if not isinstance(v, cls):
            raise InputTypeError(f"{name} must be a {cls.__name__}{hint}; found {type(v).__name__} {v!r:.80}")
        return v
    return check


def _text(name, v):
    if not isinstance(v, str):
        raise InputTypeError(f"{name} must be a str; found {type(v).__name__} {v!r}")
    return v


def _numbers(n, unit="", **bounds):
    """``n`` finite real numbers (each within ``bounds``) as a tuple of floats."""
    def check(name, v):
        if isinstance(v, (str, bytes)) or not hasattr(v, "__len__"):
            raise InputTypeError(f"{name} must be {n} finite numbers{unit}; found {type(v).__name__} {v!r}")
        if np.ndim(v) != 1 or len(v) != n:
            raise DimensionError(f"{name} must be {n} finite numbers{unit}; found {v!r}")
        try:
            return tuple(check_real(f"{name}[{i}]", x, **bounds) for i, x in enumerate(v))
        except (NonFiniteError, InputTypeError, DomainError) as e:
            raise type(e)(f"{name} must be {n} finite numbers{unit}; found {tuple(v)!r} ({e})") from None
    return check


def _pairs(name, v):
    """(key, value) pairs (a dict or a sequence of 2-tuples with str keys), as sorted tuple."""
    try:
        d = dict(v)
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be (key, value) pairs; found {type(v).__name__} {v!r}") from None
    bad = [k for k in d if not isinstance(k, str)]
    if bad:
        raise InputTypeError(f"{name} keys must be strings; found {bad!r}")
    return tuple(sorted(d.items()))


def _apply(obj, checks):
    """Run ``checks`` (field -> check) over the fields of the frozen dataclass ``obj``, in order."""
    cls = type(obj).__name__
    for f in fields(obj):
        object.__setattr__(obj, f.name, checks[f.name](f"{cls}.{f.name}", getattr(obj, f.name)))


@dataclass(frozen=True)
class Command:
    """An attitude command profile ``t -> (Theta*, Theta*_dot)`` as a value.

    Parameters
    ----------
    kind : {"step", "ramp"}
        ``"step"``: ``Theta* = Theta0 + delta`` for ``t >= 0``;
        ``"ramp"``: ``Theta* = Theta0 + rate min(t, t_end)``, then hold.
    Theta0 : tuple of 3 floats
        Start, rad.
    delta : tuple of 3 floats, optional
        Step (rad) or ramp rate (rad/s).
    t_end : float, optional
        End of the ramp, s.

    Examples
    --------
    >>> Command("ramp", (0.0, 0.0, 0.0), (0.01, 0.0, 0.0), t_end=10.0)(5.0)[0].tolist()
    [0.05, 0.0, 0.0]
    """

    kind: str
    Theta0: tuple
    delta: tuple = (0.0, 0.0, 0.0)
    t_end: float = math.inf

    def __post_init__(self):
        if self.kind not in ("step", "ramp"):
            raise ValueError(f"Command kind must be 'step' or 'ramp'; found {self.kind!r}")
        object.__setattr__(self, "Theta0", _vec3("Theta0", self.Theta0))
        object.__setattr__(self, "delta", _vec3("delta", self.delta))
        object.__setattr__(self, "t_end", check_real("Command.t_end (s)", self.t_end, low=0.0, low_open=True,
                                                     allow_inf=True))

    def __call__(self, t):
        """``(Theta*, Theta*_dot)`` at time ``t``, rad and rad/s."""
        T0, d = np.array(self.Theta0), np.array(self.delta)
        if self.kind == "step":
            return T0 + d, np.zeros(3)
        if t < self.t_end:
            return T0 + d * t, d
        return T0 + d * self.t_end, np.zeros(3)


def kinematic_disturbance(t, Theta=None, omega=None):
    """Surrogate dF1 of eq. (17), rad/s.

    The paper gives no dF1 for its tests; this one has the size of the
    translational terms that (17) neglects from (10)-(12) (~1e-3 rad/s at
    reentry turn rates) and a 20 s period:
    ``1e-3 [1, -0.5, 0.5] (1 + sin(pi t / 10))``.

    Examples
    --------
    >>> kinematic_disturbance(0.0)
    array([ 0.001 , -0.0005,  0.0005])
    """
    return 1e-3 * np.array([1.0, -0.5, 0.5]) * (1.0 + np.sin(np.pi * t / 10.0))


@dataclass(frozen=True)
class Disturbance:
    """The disturbances of a run, as values.

    Parameters
    ----------
    moment : bool, optional
        The paper's ``Delta D_i = A [1 + sin(pi t/T1) + sin(pi t/T2)]`` on
        each axis (Sect. 4), ft*lbf (default True).
    amplitude : float, optional
        ``A``, ft*lbf (default Sect. 4's 100).
    half_periods : tuple of 2 floats, optional
        ``(T1, T2)``, s (default Sect. 4's (125, 250)).
    kinematic : bool, optional
        The surrogate dF1 of :func:`kinematic_disturbance` in eq. (17)
        (control-oriented plant only; default False).
    phases : tuple of 2 floats, optional
        ``(phi1, phi2)``, rad, in ``A [1 + sin(pi t/T1 + phi1) + sin(pi
        t/T2 + phi2)]``, common to the three axes (default 0: the paper's;
        a campaign draws them, *surrogate*: the paper states no phase).

    Examples
    --------
    >>> Disturbance(phases=(math.pi / 2, 0.0)).moment_at(0.0).tolist()
    [200.0, 200.0, 200.0]
    >>> Disturbance(phases=(0.0, float("nan")))
    Traceback (most recent call last):
    ...
    rlv_igc.errors.NonFiniteError: Disturbance.phases must be 2 finite numbers (rad); found (0.0, nan) (Disturbance.phases[1] must be ...)
    >>> Disturbance(half_periods=(125.0, 0.0))
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: Disturbance.half_periods must be 2 finite numbers (s, > 0); found (125.0, 0.0) (Disturbance.half_periods[1] must be in (0.0, inf); found 0.0)
    """

    moment: bool = True
    amplitude: float = DISTURBANCE_AMPLITUDE
    half_periods: tuple = DISTURBANCE_HALF_PERIODS
    kinematic: bool = False
    phases: tuple = (0.0, 0.0)

    def __post_init__(self):
        _apply(self, DISTURBANCE_CHECKS)

    def moment_at(self, t):
        """``Delta D(t)``, ft*lbf, shape (3,)."""
        if not self.moment:
            return np.zeros(3)
        if (self.amplitude, tuple(self.half_periods)) == (DISTURBANCE_AMPLITUDE, DISTURBANCE_HALF_PERIODS):
            return paper_disturbance(t, self.phases)
        T1, T2 = self.half_periods
        p1, p2 = self.phases
        return self.amplitude * (1.0 + math.sin(math.pi * t / T1 + p1) + math.sin(math.pi * t / T2 + p2)) * np.ones(3)

    def kinematic_at(self, t, Theta, omega):
        """dF1 of eq. (17) at ``t``, rad/s (zero unless ``kinematic``)."""
        return kinematic_disturbance(t, Theta, omega) if self.kinematic else np.zeros(3)


#: Disturbance field -> its check (a new field is one line here; ``tests/test_bad_inputs.py``
#: checks that every field has one).
DISTURBANCE_CHECKS = {
    "moment": _flag,
    "amplitude": _real(low=0.0),                                    # ft*lbf
    "half_periods": _numbers(2, " (s, > 0)", low=0.0, low_open=True),
    "kinematic": _flag,
    "phases": _numbers(2, " (rad)"),
}


@dataclass(frozen=True, eq=False)
class Case:
    """Everything one run depends on (frozen, picklable).

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle: the controller's inertia (and, in the closed
        loop, the guidance's and the allocator's model) come from it.
    command : Command
        Attitude command (attitude-only plants).
    t_final : float
        Duration, s.
    truth_vehicle : Vehicle, optional
        The plant's vehicle (default: ``vehicle``); may carry another
        inertia or dispersed aerodynamics.
    inertia_error : float, optional
        Relative inertia error ``f`` of the plant: its inertia is
        ``(1 + f)`` times the truth vehicle's (Sect. 4: +-0.3). Default 0.
    plant : str, optional
        One of :data:`PLANTS` (default ``"control_oriented"``, eqs. (17)-(18)).
    preset : str, optional
        Gain preset of :data:`rlv_igc.control.PRESETS` (default ``"paper"``).
    controller_options : tuple of (str, value) pairs, optional
        Extra :class:`~rlv_igc.control.AttitudeController` keywords, e.g.
        ``(("use_observers", False),)``.
    Theta0, omega0 : tuple of 3 floats, optional
        Initial attitude (rad) and body rates (rad/s); default: the
        command's start and zero rates.
    disturbance : Disturbance, optional
        Default: the paper's moment disturbance only.
    dt : float, optional
        Sample time of the attitude loop, s (Sect. 4: 5 ms).
    seed : int, optional
        Seed of any randomness of the run (recorded in its history).
    record_every : int, optional
        Record every k-th sample (default 1).
    name : str, optional
        A label (the named runs of :mod:`rlv_igc.simulation.runs` set it).

    Closed loop (``plant="six_dof"``; see :mod:`rlv_igc.simulation.closed_loop`)
        ``taem`` (TAEM interface, default ``"original"``), ``retarget_time``
        (s, None: no retarget) and ``retarget_taem`` (default
        ``"retarget"``), ``clock`` (:data:`CLOCKS`), ``guidance_period``
        (fixed-clock Delta T, s, default 1), ``solve_floor`` (smallest
        measured Delta T, s), ``first_update`` (t1 of Step 2, s, default 15),
        ``latency_compensation`` (default True), ``final_hold`` (no
        re-solves once the plan has less than this left, s, default 5,
        *surrogate*), ``path_tolerance`` (relative excess over a path limit
        that stops the run, default 0.02), ``path_margin`` (the guidance plans
        against its heat-rate, dynamic-pressure and load-factor limits
        lowered by this fraction, ``0 <= path_margin < 1``, default
        :data:`PATH_MARGIN` = 0.02, *surrogate*), ``density_uncertainty``
        (the coefficients' relative uncertainty ``u`` the re-plans allow for:
        their dynamic-pressure and heat-rate limits are lowered further by
        ``1 - u`` and ``sqrt(1 - u)``, with the density read as ``min(K_L,
        K_D)``; ``0 <= u < 1``, default :data:`DENSITY_UNCERTAINTY` = 0.10;
        0: the sensed multipliers are taken at their word, as in the named
        Sect. 4 flights),
        ``max_failed_solves`` (default 5), ``command_gain`` (``k_alpha =
        k_sigma`` of eq. (13), 1/s: the attitude loop receives
        ``Theta*_dot = u* + k (Theta* - Theta)``; default 0, errata C2),
        ``guidance_options`` (casadi nlpsol options of the re-solves, as
        (key, value) pairs), ``initial_offset`` (6 numbers added to the
        truth's initial ``[h, lon, lat, V, gamma, chi]``, ft, rad, ft/s, rad:
        an entry-state dispersion the guidance learns of only by measuring
        it; default 0), ``guidance`` (:data:`GUIDANCE_MODES`, default
        ``"online"``; ``"offline"``: no re-solve, the attitude loop tracks
        the Step-1 plan's ``alpha*, sigma*, alpha_dot*, sigma_dot*`` to its
        end and then holds its final attitude; the stop test (35) applies
        as on-line -- a beyond-the-paper baseline), ``failed_surface``
        (index 0-7 of eq. (30)'s surfaces, or None: no failure),
        ``failure_time`` (s, default 100, *surrogate*) and ``failure_mode``
        (:data:`FAILURE_MODES`: ``"stuck"`` -- the surface stays at the
        deflection it had at the failure time; ``"zero"`` -- it returns to
        and stays at 0 rad; ``"hardover+"`` / ``"hardover-"`` -- it runs to
        its upper / lower deflection limit (31), +-40 deg, and stays there;
        see :func:`failure_angle`): from the failure time on, the truth and
        the allocator both hold the surface there (the allocator is told and
        reallocates over the other seven; Case 3, beyond the paper; with
        actuators the truth's surface gets there at its actuator's rate).
        ``solve_budget`` (wall-time budget of each re-solve, s; default
        None: the update interval ``guidance_period`` on the ``measured``
        clock, no limit on the deterministic ``fixed`` clock; ``math.inf``:
        no limit): a re-solve over it is a time-out, counted as a fallback
        while the current plan goes on (issue 18, beyond the paper).
        ``estimator`` (default True: the on-line re-plans receive the
        on-board estimates of the lift and drag multipliers ``K_L, K_D``,
        :class:`rlv_igc.navigation.AeroScaleEstimator`, which always runs and
        is recorded; False: the re-plans keep the nominal model) and
        ``navigation_error`` (default False: the flight software sees the
        truth state; True: guidance, estimator, limiter, terminal feedback
        and the 5 ms attitude controller and allocator see the navigated
        state, truth plus the seeded error of
        :class:`rlv_igc.navigation.Navigator`; beyond the paper, issue 18),
        ``path_protection`` (the sensed-load limiter of
        :mod:`rlv_igc.guidance.protection` between re-solves; default True,
        issue 18: the ablation of ``notebooks/robust_campaign.ipynb`` shows
        what it buys; the named Sect. 4 flights and the paper's own guidance fly
        without it),
        ``terminal`` (:data:`TERMINAL_MODES`, default ``"feedback"``: the
        paper's Case 1 and Case 2 meet (35) with it at both inertia signs, and
        fly exactly as with ``"hold"``, since their predicted errors at h_f
        stay below 5 % of (35)'s tolerances and the correction stays 0),
        ``truth_change`` (None, or ``(t, vehicle)``: from ``t`` s on the
        truth flies ``vehicle``, with the same inertia error -- a scheduled
        jump of the truth, for tests of what reacts to it; default None),
        ``resolver`` (:data:`RESOLVERS`, default ``"newton"``: how the on-line
        warm re-solves are solved, by the active-set Newton re-solve of
        :mod:`rlv_igc.gpm.newton` with IPOPT where it does not converge;
        ``"ipopt"``: IPOPT alone, as every flight before 2026-12-24 and the
        committed campaign stores; issue 20).

    Raises
    ------
    InputTypeError
        A field of the wrong type: a string or None where a number belongs,
        a float where an int belongs (``seed``, ``record_every``,
        ``max_failed_solves``: never truncated), a path where a
        :class:`~rlv_igc.vehicle.Vehicle` belongs, a non-bool flag.
    NonFiniteError, DomainError, DimensionError
        A number NaN, infinite or out of its range (:data:`CASE_CHECKS`:
        times >= 0, ``dt`` and ``guidance_period`` > 0, ``path_tolerance``
        in [0, 1], ...), a name not among its choices, a vector of the wrong
        length. :meth:`replace` checks its copy the same way.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> c = Case(load_vehicle(), Command("step", (0.7, 0, 0), (0.01, 0, 0)), t_final=1.0, preset="tuned")
    >>> bool(c.truth_inertia[0, 0] == c.vehicle.inertia[0, 0])
    True
    >>> c.replace(inertia_error=0.3).truth_inertia[0, 0] / c.vehicle.inertia[0, 0]
    np.float64(1.3)
    """

    vehicle: object
    command: Command
    t_final: float
    truth_vehicle: object = None
    inertia_error: float = 0.0
    plant: str = "control_oriented"
    preset: str = "paper"
    controller_options: tuple = ()
    Theta0: tuple = None
    omega0: tuple = (0.0, 0.0, 0.0)
    disturbance: Disturbance = field(default_factory=Disturbance)
    dt: float = T_SAMPLE
    seed: int = DEFAULT_SEED
    record_every: int = 1
    name: str = ""
    taem: object = "original"
    retarget_time: float = None
    retarget_taem: object = "retarget"
    clock: str = "fixed"
    guidance_period: float = 1.0
    solve_floor: float = 0.0
    first_update: float = GUIDANCE_FIRST_UPDATE
    latency_compensation: bool = True
    final_hold: float = 5.0
    path_tolerance: float = 0.02
    path_margin: float = PATH_MARGIN
    max_failed_solves: int = 5
    guidance_options: tuple = ()
    command_gain: float = 0.0
    initial_offset: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    guidance: str = "online"
    failed_surface: int = None
    failure_time: float = 100.0
    failure_mode: str = "stuck"
    solve_budget: float = None
    estimator: bool = True
    navigation_error: bool = False
    path_protection: bool = True
    terminal: str = "feedback"
    truth_change: tuple = None
    resolver: str = RESOLVERS[0]
    density_uncertainty: float = DENSITY_UNCERTAINTY

    def __post_init__(self):
        _apply(self, CASE_CHECKS)                         # each field alone: type, finiteness, range
        if self.t_final < self.dt:
            raise DomainError(f"Case.t_final must be >= one sample ({self.dt} s); found {self.t_final}")
        if self.plant == "six_dof":
            if self.command is not None:
                raise ValueError("a six_dof case takes its commands from the guidance; command must be None")
            if self.Theta0 is None:
                object.__setattr__(self, "Theta0", (0.0, 0.0, 0.0))
        elif not isinstance(self.command, Command):
            raise InputTypeError(f"Case.command must be a Command; found {type(self.command).__name__}")
        if self.Theta0 is None:
            object.__setattr__(self, "Theta0", self.command.Theta0)

    @property
    def plant_vehicle(self):
        """The truth vehicle (``truth_vehicle`` or, if None, ``vehicle``)."""
        return self.vehicle if self.truth_vehicle is None else self.truth_vehicle

    @property
    def truth_inertia(self):
        """The plant's inertia ``(1 + inertia_error) I_truth``, slug*ft^2."""
        return (1.0 + self.inertia_error) * np.asarray(self.plant_vehicle.inertia, dtype=float)

    @property
    def n_samples(self):
        """Number of samples ``round(t_final / dt)``."""
        return int(round(self.t_final / self.dt))

    def replace(self, **changes):
        """A copy with some fields changed, checked as a new Case (a refused change raises).

        Examples
        --------
        >>> from rlv_igc.vehicle import load_vehicle
        >>> c = Case(load_vehicle(), Command("step", (0.7, 0, 0)), t_final=1.0)
        >>> c.replace(dt=float("nan"))
        Traceback (most recent call last):
        ...
        rlv_igc.errors.NonFiniteError: Case.dt must be ...finite...; found nan
        """
        return replace(self, **changes)


_S = dict(low=0.0)                      # a time or a fraction >= 0
_VEHICLE = _instance(Vehicle, " (load a file with rlv_igc.load_vehicle(path))")

#: Case field -> its check, in field order (a new field is one line here; ``tests/test_bad_inputs.py``
#: checks that every field has one). Checks involving two fields follow in ``Case.__post_init__``.
CASE_CHECKS = {
    "vehicle": _VEHICLE,
    "command": _optional(_instance(Command)),
    "t_final": _real(low=0.0, low_open=True),                      # s (and >= dt)
    "truth_vehicle": _optional(_VEHICLE),
    "inertia_error": _real(low=-1.0, low_open=True),              # 1
    "plant": _one_of(PLANTS),
    "preset": _one_of(tuple(sorted(PRESETS))),
    "controller_options": _pairs,
    "Theta0": _optional(_numbers(3, " (rad)")),
    "omega0": _numbers(3, " (rad/s)"),
    "disturbance": _instance(Disturbance),
    "dt": _real(low=0.0, low_open=True),                           # s
    "seed": _integer(0),
    "record_every": _integer(1),
    "name": _text,
    "taem": lambda name, v: _taem(name, v),                        # a name, a dict or 3 numbers
    "retarget_time": _optional(_real(**_S)),                       # s
    "retarget_taem": lambda name, v: _taem(name, v),
    "clock": _one_of(CLOCKS),
    "guidance_period": _real(low=0.0, low_open=True),              # s
    "solve_floor": _real(**_S),                                    # s
    "first_update": _real(**_S),                                   # s
    "latency_compensation": _flag,
    "final_hold": _real(**_S),                                     # s
    "path_tolerance": _real(low=0.0, high=1.0),                    # relative excess
    "path_margin": lambda name, v: check_path_margin(v),            # fraction of each limit
    "max_failed_solves": _integer(0),
    "guidance_options": _pairs,
    "command_gain": _real(**_S),                                   # 1/s
    "initial_offset": _numbers(6, " [h, lon, lat, V, gamma, chi]"),
    "guidance": _one_of(GUIDANCE_MODES),
    "failed_surface": _optional(lambda name, v: _check_surface(name, v)),
    "failure_time": _real(**_S),                                   # s
    "failure_mode": _one_of(FAILURE_MODES),
    "solve_budget": _optional(_real(low=0.0, low_open=True, allow_inf=True)),   # s (None, inf)
    "estimator": _flag,
    "navigation_error": _flag,
    "path_protection": _flag,
    "terminal": _one_of(TERMINAL_MODES),
    "truth_change": _optional(lambda name, v: _truth_change(name, v)),   # (t s, Vehicle)
    "resolver": _one_of(RESOLVERS),
    "density_uncertainty": _real(low=0.0, high=1.0, high_open=True),      # relative
}


def _truth_change(name, v):
    """``(t, vehicle)``: a time >= 0 s and a Vehicle (a scheduled jump of the truth)."""
    if not (isinstance(v, tuple) and len(v) == 2):
        raise InputTypeError(f"{name} must be None or (t >= 0 s, Vehicle); found {v!r:.80}")
    return (check_real(f"{name}[0] (s)", v[0], low=0.0), _VEHICLE(f"{name}[1]", v[1]))


def _taem(name, v):
    """A TAEM interface the guidance takes (:func:`rlv_igc.guidance.ocp.taem_interface`), kept as given."""
    from rlv_igc.guidance.ocp import TAEM_INTERFACES, taem_interface

    try:
        if v is None or isinstance(v, (bool, numbers.Number)):
            raise TypeError(v)
        taem_interface(v)
    except (NonFiniteError, DimensionError) as e:
        raise type(e)(f"{name}: {e}") from None
    except (ValueError, TypeError, KeyError):
        raise DomainError(f"{name} must be one of {sorted(TAEM_INTERFACES)}, a dict with keys h, V, gamma or "
                          f"3 numbers [h_f (ft), V_f (ft/s), gamma_f (rad)]; found {v!r}") from None
    return v


def check_path_margin(value):
    """``value`` as a float planning margin ``0 <= path_margin < 1`` (:attr:`Case.path_margin`).

    Raises
    ------
    DomainError
        Anything else (NaN, infinity, a bool or a string too).
    """
    if not (isinstance(value, (int, float, np.floating)) and not isinstance(value, bool)
            and math.isfinite(value) and 0.0 <= value < 1.0):
        raise DomainError(f"path_margin must be a finite fraction 0 <= path_margin < 1 of each path limit; "
                          f"found {value!r}")
    return float(value)


def _check_surface(name, v):
    v = _integer(0)(name, v)
    if v >= 8:
        raise DomainError(f"{name} must be None or a surface index in 0..7; found {v}")
    return v


def failure_angle(mode, previous, lower, upper):
    """The angle a failed surface is held at from the failure time on, rad.

    Parameters
    ----------
    mode : str
        One of :data:`FAILURE_MODES`.
    previous : float
        The surface's deflection at the last sample before the failure, rad.
    lower, upper : float
        Its deflection limits (31) as the allocator knows them, rad.

    Returns
    -------
    float
        ``previous`` (``"stuck"``), 0 (``"zero"``), ``upper``
        (``"hardover+"``) or ``lower`` (``"hardover-"``). On ideal surfaces
        (the paper's: no actuator model) the jump is instantaneous, so a
        hard-over reaches its limit within the sample. On a vehicle with
        actuators (issue 19) the angle is the failed actuator's *command*:
        a hard-over runs away to the limit at the actuator's rate limit
        (20 deg/s elevons and rudders, 5 deg/s flaps) through its
        second-order dynamics, and a stuck surface is a servo's fail-hold
        (commanded to hold the position it had). The allocator is told the
        held angle from the failure on, also while the surface is still
        running there.

    Raises
    ------
    DomainError
        ``mode`` is not one of :data:`FAILURE_MODES`.

    Examples
    --------
    >>> from rlv_igc.paper import DELTA_LIMIT
    >>> failure_angle("hardover-", 0.01, -DELTA_LIMIT, DELTA_LIMIT) == -DELTA_LIMIT
    True
    >>> failure_angle("stuck", 0.01, -DELTA_LIMIT, DELTA_LIMIT), failure_angle("zero", 0.01, -1.0, 1.0)
    (0.01, 0.0)
    >>> failure_angle("hardover", 0.0, -1.0, 1.0)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: failure_mode must be one of ('stuck', 'zero', 'hardover+', 'hardover-'); found 'hardover'
    """
    if mode == "stuck":
        return float(previous)
    if mode == "zero":
        return 0.0
    if mode == "hardover+":
        return float(upper)
    if mode == "hardover-":
        return float(lower)
    raise DomainError(f"failure_mode must be one of {FAILURE_MODES}; found {mode!r}")


def make_case_controller(case):
    """The attitude controller of ``case``: its preset, options, sample time and nominal inertia."""
    from rlv_igc.control.controller import make_controller

    return make_controller(np.asarray(case.vehicle.inertia, dtype=float), case.preset, dt=case.dt,
                           **dict(case.controller_options))
