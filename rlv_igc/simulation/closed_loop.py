"""The integrated closed loop of Fig. 1: on-line optimal feedback guidance, attitude control, allocation, 6-DOF truth.

Tasks at rates (Sect. 3.1 Steps 1-3, Sect. 3.3, Sect. 3.4):

* **Step 1** (before ``t0``): the off-line trajectory by adaptive GPM
  (:func:`rlv_igc.guidance.solve_offline`); it is the first plan.
* **Step 2** (``[t0, t1]``, ``t1`` = 15 s): the attitude loop tracks the
  off-line plan's ``alpha*(t), sigma*(t)`` and their rates.
* **Step 3** (``[t_i, t_i+1]``): a re-solve starts at ``t_i`` while the
  attitude loop keeps tracking the previous plan; the new plan becomes
  active when its solve is finished, ``t_i+1 = t_i + Delta T_i``
  (Remark 1). ``Delta T_i`` is 1 s with the ``fixed`` clock (the default,
  deterministic, for the tests and the book) or the solve's own wall time
  with the ``measured`` clock (as in the paper; optional floor).
* **Latency compensation** (on by default, not in the paper): the re-solve
  started at ``t_i`` does not start from the state measured at ``t_i`` but
  from the state predicted at its activation time ``t_i + Delta T`` (the
  measured translational state propagated with eqs. (1)-(6) under the
  active plan's commands, with the lift and drag estimates ``K_L, K_D``
  the re-plan uses; ``alpha, sigma`` = the active plan's commands at
  that time). So each new plan starts where the command it replaces is,
  and the command is continuous across plan switches. Without it, each
  plan starts from the attitude measured at ``t_i`` but is used from
  ``t_i + Delta T``, and the command jumps at every switch by roughly the
  tracking error (the mechanism that destabilises the paper's outer
  observer; ``book/paper_gains.md``).
* **Attitude loop** every 5 ms: observers (22)/(24) and the SOSM laws
  (23)/(25), allocation (34) at the current flight condition of the
  nominal vehicle, the 6-DOF truth (eqs. (1)-(12), RK4, zero-order hold,
  the paper's disturbance at the stage times, truth inertia ``(1 + f) I``)
  -- the compiled kernel :class:`rlv_igc.simulation.fastloop.ClosedLoopKernel`.
* **End of flight**: re-solves stop once the active plan has less than
  ``final_hold`` s to go (default 5 s: the on-line mesh over a horizon of
  a few seconds is ill-conditioned and its last solves chatter, as the
  paper notes); the loop then flies the last plan to the interface, with
  the terminal predictor-corrector of :mod:`rlv_igc.guidance.terminal` on
  ``alpha*`` (``Case.terminal = "feedback"``, the default) or open loop
  (``"hold"``, the paper).
* **Path protection** (``Case.path_protection``, on by default; beyond the
  paper): between re-solves, the sensed-load limiter of
  :mod:`rlv_igc.guidance.protection` cuts ``alpha*`` and ``|sigma*|`` when a
  path quantity is predicted within 1 % of its limit (both laws run every
  0.1 s in :class:`rlv_igc.simulation.onboard.Onboard`).

Stop rules: (35) at the TAEM interface (``|h - h_f| <= 30 ft``,
``|V - V_f| <= 3 ft/s``, ``|gamma - gamma_f| <= 0.1 deg``) -- the paper's
rule; the downward crossing of ``h_f`` is located within the step and the
errors there are reported too. Otherwise a clear reason: ``taem_missed``
(below ``h_f - 30 ft`` without (35)), ``path_violation`` (a path quantity
above ``(1 + path_tolerance)`` times its limit), ``non_finite_state``,
``singularity``, ``allocation_failure``, ``solver_failures`` (more than
``max_failed_solves`` consecutive failed re-solves; a failed re-solve
keeps the last good plan and is counted), ``time_limit``.

Bounded re-solves (issue 18, beyond the paper): each re-solve has a
wall-time budget (:func:`resolve_budget`: by default the update interval
on the ``measured`` clock; none on the ``fixed`` clock, which must stay
deterministic under any load, where the re-solves slower than the interval
are counted instead); one over it is a time-out, a failure like any other
(the current plan goes on, it is counted). The summary's ``resolve_budget``
gives the budget, the worst re-solve, the fallbacks, the time-outs and the
count over the interval
(:meth:`rlv_igc.guidance.OnlineGuidance.report`).
"""

import math
import time

import numpy as np

from rlv_igc.dynamics.kinematics import body_rates_from_attitude_rates
from rlv_igc.dynamics.states import truth_state
from rlv_igc.dynamics.translational import translational_rhs
from rlv_igc.errors import DomainError
from rlv_igc.guidance.ocp import taem_interface
from rlv_igc.guidance.offline import solve_offline
from rlv_igc.guidance.online import OnlineGuidance
from rlv_igc.paper import DISTURBANCE_AMPLITUDE, DISTURBANCE_HALF_PERIODS, STOP_TOLERANCE
from rlv_igc.simulation.history import History
from rlv_igc.vehicle.aero import ScaledAero

__all__ = ["fly", "stop_test", "offline_plan", "guidance_vehicle", "HISTORY_UNITS"]

_D = math.pi / 180.0

#: Units of the saved history channels.
HISTORY_UNITS = {
    "t": "s", "h": "ft", "lon": "rad", "lat": "rad", "V": "ft/s", "gamma": "rad", "chi": "rad",
    "alpha": "rad", "beta": "rad", "sigma": "rad", "p": "rad/s", "q": "rad/s", "r": "rad/s",
    "alpha_cmd": "rad", "beta_cmd": "rad", "sigma_cmd": "rad", "p_cmd": "rad/s", "q_cmd": "rad/s",
    "r_cmd": "rad/s", "M_cmd": "ft*lbf", "M": "ft*lbf", "delta": "rad", "delta_cmd": "rad",
    "heat_rate": "Btu/ft^2/s",
    "dynamic_pressure": "lbf/ft^2", "load_factor": "g", "update_t": "s", "solve_time": "s",
    "solve_status": "1 = success, 0 = failure", "command_jump_alpha": "rad", "command_jump_sigma": "rad",
    "lift_scale_est": "1", "drag_scale_est": "1",
}

_OFFLINE_CACHE = {}


_GUIDANCE_VEHICLES = {}


def guidance_vehicle(vehicle, margin, density_uncertainty=0.0):
    """The guidance's model: ``vehicle`` with its path limits lowered (planning margins).

    The on-line mesh enforces the path constraints at its nodes only and the
    attitude loop's tracking error adds to them; planning against limits
    lowered by ``margin`` (default 2 %, *surrogate*: the excess measured in
    flight without it was 0.8 % in load factor) keeps the flown values at or
    below the true limits. The dynamic pressure and the heat rate depend on
    the density alone, which the sensed lift and drag do not separate from
    the coefficients: with ``density_uncertainty = u`` (the coefficients'
    relative uncertainty), their limits are lowered further by ``1 - u``
    and ``sqrt(1 - u)`` (``qbar ~ rho``, ``Qdot ~ sqrt(rho)``), which with
    the re-plan's reading ``k_rho = min(K_L, K_D)``
    (:func:`rlv_igc.guidance.density_factor`) plans against the highest
    density the sensing allows (``book/errata.md`` G5). The same object is
    returned for the same inputs (so the Step-1 cache hits).

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> v = load_vehicle()
    >>> g = guidance_vehicle(v, 0.02, 0.10)
    >>> [round(getattr(g, k) / getattr(v, k), 5) for k in ("q_max", "heat_rate_max", "n_max")]
    [0.882, 0.92971, 0.98]
    """
    u = float(density_uncertainty)
    if margin == 0.0 and u == 0.0:
        return vehicle
    key = (id(vehicle), float(margin), u)
    hit = _GUIDANCE_VEHICLES.get(key)
    if hit is not None and hit[0] is vehicle:
        return hit[1]
    f = 1.0 - float(margin)
    gv = vehicle.replace(heat_rate_max=f * math.sqrt(1.0 - u) * vehicle.heat_rate_max,
                         q_max=f * (1.0 - u) * vehicle.q_max, n_max=f * vehicle.n_max)
    _GUIDANCE_VEHICLES[key] = (vehicle, gv)
    return gv


def offline_plan(vehicle, taem):
    """Step 1: the off-line optimum (cached per vehicle object and TAEM interface)."""
    key = (id(vehicle), tuple(taem_interface(taem)))
    sol = _OFFLINE_CACHE.get(key)
    if sol is None or sol[0] is not vehicle:
        s = solve_offline(vehicle, taem)
        if not s.success:
            raise RuntimeError(f"the off-line Step-1 solve failed: {s.status}: {s.message}")
        _OFFLINE_CACHE[key] = (vehicle, s)
        return s
    return sol[1]


def resolve_budget(case):
    """The wall-time budget of each re-solve, s, or None (no limit).

    ``case.solve_budget`` if given (inf: no limit). By default (None) the
    update interval ``case.guidance_period`` with the ``measured`` clock,
    whose flight depends on wall time anyway (issue 18, sect. 6); with the
    ``fixed`` clock no limit is enforced, so that a fixed-clock flight stays
    a deterministic function of its Case on any machine and under any load,
    and the re-solves slower than the interval are counted instead
    (``over_interval`` in the summary's ``resolve_budget``).

    Examples
    --------
    >>> from rlv_igc.simulation.runs import flight_case
    >>> resolve_budget(flight_case(1)) is None, resolve_budget(flight_case(1, clock="measured"))
    (True, 1.0)
    >>> resolve_budget(flight_case(1, solve_budget=0.5))
    0.5
    """
    if case.solve_budget is not None:
        return float(case.solve_budget)
    return case.guidance_period if case.clock == "measured" else None


def stop_test(h, V, gamma, taem, tolerance=STOP_TOLERANCE):
    """Eq. (35): True where ``|h - h_f| <= 30 ft``, ``|V - V_f| <= 3 ft/s``, ``|gamma - gamma_f| <= 0.1 deg``.

    Examples
    --------
    >>> import numpy as np
    >>> bool(stop_test(80010.0, 2502.0, np.deg2rad(-5.05), "original"))
    True
    >>> bool(stop_test(80010.0, 2504.0, np.deg2rad(-5.05), "original"))
    False
    """
    hf, Vf, gf = taem_interface(taem)
    return ((np.abs(np.asarray(h) - hf) <= tolerance["h"]) & (np.abs(np.asarray(V) - Vf) <= tolerance["V"])
            & (np.abs(np.asarray(gamma) - gf) <= tolerance["gamma"]))


def _plan_commands(plan, t):
    """``(Theta_cmd (n, 3), Theta_cmd_dot (n, 3))`` of a plan at times t (clipped to its window)."""
    tt = np.clip(t, plan.t0, plan.tf)
    x, u = plan.interpolate(tt)
    past = t > plan.tf                      # after the plan's end: hold its final attitude
    n = t.size
    Tc = np.zeros((n, 3))
    Tcd = np.zeros((n, 3))
    Tc[:, 0], Tc[:, 2] = x[6], x[7]
    Tcd[:, 0], Tcd[:, 2] = np.where(past, 0.0, u[0]), np.where(past, 0.0, u[1])
    return Tc, Tcd


def _predict(plan, vehicle, x8_now, t_now, t_next, n_steps=4, lift_scale=1.0, drag_scale=1.0):
    """Guidance state predicted at ``t_next``: eqs. (1)-(6) by RK4 under the plan's commands.

    ``lift_scale``, ``drag_scale``: the estimates ``K_L``, ``K_D`` on the model's lift and
    drag, the same the re-plan flies (default 1, the nominal model): a nominal predictor
    starts a re-plan of a 0.765 K_L vehicle 0.19 deg off in gamma (issue 18, corner 2).
    """
    x = np.array(x8_now[:6], dtype=float)
    h = (t_next - t_now) / n_steps
    if h <= 0.0:
        return np.array(x8_now, dtype=float)
    if (lift_scale, drag_scale) != (1.0, 1.0):
        vehicle = vehicle.replace(aero=ScaledAero(vehicle.aero, lift_scale, drag_scale))
    # the plan's attitude at every RK4 stage time, in one interpolation
    ts = t_now + 0.5 * h * np.arange(2 * n_steps + 1)
    att = plan.interpolate(np.clip(ts, plan.t0, plan.tf))[0][6:8]
    x = _rk4(x, att, h, n_steps, vehicle)
    return np.concatenate([x, att[:, -1]])


def _rk4(x, att, h, n_steps, vehicle):
    """``n_steps`` RK4 steps of eqs. (1)-(6) under stage attitudes ``att`` (2, 2 n + 1); numbers or casadi."""
    for i in range(n_steps):
        a0, a1, a2 = att[:, 2 * i], att[:, 2 * i + 1], att[:, 2 * i + 2]
        k1 = translational_rhs(x, a0[0], a0[1], vehicle)
        k2 = translational_rhs(x + h / 2 * k1, a1[0], a1[1], vehicle)
        k3 = translational_rhs(x + h / 2 * k2, a1[0], a1[1], vehicle)
        k4 = translational_rhs(x + h * k3, a2[0], a2[1], vehicle)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


class LatencyPredictor:
    """Compiled twin of :func:`_predict`: the same RK4 of eqs. (1)-(6) as one casadi function.

    Built once per flight (symbolic ``translational_rhs`` over the vehicle with
    symbolic ``K_L, K_D``: lift and drag times the estimates, as in the
    re-plan's model, :class:`rlv_igc.guidance.ocp._ScaledModel`), it costs
    ~0.2 ms per call against ~4 ms for the Python reference (most of it the
    plan's interpolation now); a test holds the two to 1e-10 relative. A
    state outside the domain of eqs. (1)-(6) at either end, or a non-finite
    result, is handed to the reference, which raises the named error.

    Parameters
    ----------
    vehicle : Vehicle
        The guidance's (nominal) vehicle.
    n_steps : int, optional
        RK4 steps over the interval (default 4, as :func:`_predict`).
    """

    def __init__(self, vehicle, n_steps=4):
        import casadi as ca

        from rlv_igc.guidance.ocp import _ScaledModel

        self.vehicle, self.n_steps = vehicle, int(n_steps)
        x0 = ca.SX.sym("x", 6)
        att = ca.SX.sym("att", 2, 2 * self.n_steps + 1)
        h, kl, kd = ca.SX.sym("h"), ca.SX.sym("K_L"), ca.SX.sym("K_D")
        model = _ScaledModel(vehicle, kl, kd)
        x = _rk4(x0, att, h, self.n_steps, model)           # the RK4 of _predict, on symbols
        self._f = ca.Function("latency_predictor", [x0, att, h, kl, kd], [x])

    def __call__(self, plan, x8_now, t_now, t_next, lift_scale=1.0, drag_scale=1.0):
        """Guidance state predicted at ``t_next``, as :func:`_predict`.

        Parameters
        ----------
        plan : gpm.Solution
            The active plan, whose ``alpha*, sigma*`` the prediction flies.
        x8_now : array_like, shape (8,)
            Guidance state at ``t_now`` (ft, rad, rad, ft/s, rad, rad, rad, rad).
        t_now, t_next : float
            The interval, s.
        lift_scale, drag_scale : float, optional
            The estimates ``K_L, K_D`` (> 0; default 1).

        Returns
        -------
        ndarray, shape (8,)
            The translational state at ``t_next`` and the plan's attitude there.
        """
        if not (lift_scale > 0.0 and drag_scale > 0.0):
            raise DomainError(f"lift_scale and drag_scale must be > 0; found {lift_scale!r}, {drag_scale!r}")
        h = (t_next - t_now) / self.n_steps
        if h <= 0.0:
            return np.array(x8_now, dtype=float)
        ts = t_now + 0.5 * h * np.arange(2 * self.n_steps + 1)
        att = plan.interpolate(np.clip(ts, plan.t0, plan.tf))[0][6:8]
        x0 = np.asarray(x8_now[:6], dtype=float)
        x = np.asarray(self._f(x0, att, h, float(lift_scale), float(drag_scale))).ravel()
        if not (np.all(np.isfinite(x)) and _in_flight(x0) and _in_flight(x)):
            # the reference raises the named error (h < 0, a pole, ...) of the stage that causes it
            return _predict(plan, self.vehicle, x8_now, t_now, t_next, self.n_steps,
                            lift_scale, drag_scale)
        return np.concatenate([x, att[:, -1]])


def _in_flight(x):
    """Whether ``[h, lon, lat, V, gamma, chi]`` passes eqs. (1)-(6)'s domain checks."""
    return bool(x[0] >= 0.0 and x[3] > 0.0 and abs(math.cos(x[2])) >= 1e-9
                and abs(math.cos(x[4])) >= 1e-9)


def _initial_truth(vehicle, plan):
    """Truth state at t0: the plan's initial state, beta = 0, body rates consistent with the plan's rates."""
    x8 = np.asarray(plan.x0, dtype=float)
    _, u = plan.interpolate([plan.t0])
    Theta = np.array([x8[6], 0.0, x8[7]])
    Theta_dot = np.array([u[0, 0], 0.0, u[1, 0]])
    xd = translational_rhs(x8[:6], x8[6], x8[7], vehicle)
    omega = body_rates_from_attitude_rates(Theta, Theta_dot, x8[:6], xd, vehicle.Omega)
    return truth_state(x8, beta=0.0, omega=omega)


def _crossing(t, x, hf):
    """Interpolated state where h first falls through hf (or None)."""
    below = np.flatnonzero(x[:, 0] <= hf)
    if below.size == 0 or below[0] == 0:
        return None
    k = below[0]
    h0, h1 = x[k - 1, 0], x[k, 0]
    w = (h0 - hf) / (h0 - h1)
    return t[k - 1] + w * (t[k] - t[k - 1]), x[k - 1] + w * (x[k] - x[k - 1])


def _onboard(case, vehicle, taem, sensing):
    """The path protection and terminal feedback of a case (None when it asks for neither).

    ``sensing`` (the flight's :class:`~rlv_igc.simulation.sensing.Sensing`) is required: the
    laws read its navigated state and sensed load, never the kernel's truth.
    """
    from rlv_igc.guidance.protection import PathProtection, path_limits
    from rlv_igc.guidance.terminal import TerminalFeedback
    from rlv_igc.simulation.onboard import Onboard

    feedback = case.terminal == "feedback" and case.guidance == "online"
    if not (case.path_protection or feedback):
        return None
    return Onboard(vehicle, path_limits(vehicle), taem,
                   protection=PathProtection() if case.path_protection else None,
                   terminal=TerminalFeedback() if feedback else None,
                   final_hold=case.final_hold, dt=case.dt, sensing=sensing)


def fly(case, *, offline=None, progress=None, kernel_backend="compiled"):
    """Fly one closed-loop case (plant ``"six_dof"``); return its :class:`History`.

    Parameters
    ----------
    case : Case
        With ``plant="six_dof"``; uses ``taem``, ``retarget_time``,
        ``retarget_taem``, ``clock``, ``guidance_period``, ``solve_floor``,
        ``first_update``, ``latency_compensation``, ``final_hold``,
        ``path_tolerance``, ``max_failed_solves``, ``t_final`` (time limit),
        ``preset``, ``inertia_error``, ``dt``, ``record_every``,
        ``initial_offset`` (added to the truth's initial translational state).
    offline : gpm.Solution, optional
        The Step-1 solution (default :func:`offline_plan` of the case's
        vehicle and TAEM interface).
    progress : callable, optional
        Called as ``progress(t, h)`` after every guidance interval.
    kernel_backend : {"compiled", "casadi", "numpy"}, optional
        The 5 ms loop's implementation (default the compiled kernel);
        ``"numpy"`` also predicts the re-solves' initial state with the
        Python RK4 :func:`_predict`, the others with its compiled twin
        :class:`LatencyPredictor`.

    Returns
    -------
    History
        Channels at every recorded sample (see :data:`HISTORY_UNITS`), the
        per-update arrays in ``meta["updates"]`` and the summary in
        ``meta["summary"]``.
    """
    from rlv_igc.simulation.case import failure_angle, make_case_controller
    from rlv_igc.simulation.fastloop import ClosedLoopKernel, RECORD_SLICES, new_records
    from rlv_igc.simulation.sensing import Sensing

    start = time.perf_counter()
    vehicle, truth = case.vehicle, case.plant_vehicle
    dt = case.dt
    taem = taem_interface(case.taem)
    gv = guidance_vehicle(vehicle, case.path_margin, case.density_uncertainty)
    plan = offline_plan(gv, case.taem) if offline is None else offline
    opts = dict(case.guidance_options)
    guidance = (OnlineGuidance(gv, plan, taem=taem, budget=resolve_budget(case),
                               resolver=case.resolver,
                               **({"options": opts, "warm_options": opts} if opts else {}))
                if case.guidance == "online" else None)     # offline baseline: no re-solve object
    if kernel_backend == "numpy":       # the all-Python reference: the readable predictor
        def predict(plan, x8, t0, t1, **scales):
            return _predict(plan, vehicle, x8, t0, t1, **scales)
    else:
        predict = (LatencyPredictor(vehicle) if guidance is not None and case.latency_compensation
                   and case.clock == "fixed" else None)      # built only where it predicts
    controller = make_case_controller(case)
    hf = taem[0]
    d = case.disturbance
    scale = d.amplitude / DISTURBANCE_AMPLITUDE if d.moment else 0.0
    if d.moment and tuple(d.half_periods) != tuple(DISTURBANCE_HALF_PERIODS):
        raise ValueError("the 6-DOF loop flies the paper's disturbance half-periods "
                         f"{DISTURBANCE_HALF_PERIODS}; found {tuple(d.half_periods)}")
    kernel = ClosedLoopKernel(vehicle, controller, truth=truth, inertia_true=case.truth_inertia,
                              disturbance_scale=scale, h_min=hf - STOP_TOLERANCE["h"] - 1.0,
                              command_gain=(case.command_gain, 0.0, case.command_gain),
                              backend=kernel_backend, verbose=True, disturbance_phases=d.phases)
    k_change = None if case.truth_change is None else int(round(case.truth_change[0] / dt))
    x12 = _initial_truth(vehicle, plan)
    x12[:6] += np.asarray(case.initial_offset)          # entry-state dispersion: the truth only
    kernel.reset(x12, 0)
    n_max = int(round(case.t_final / dt)) + 1
    rec = new_records(n_max)
    sensing = Sensing(case, n_max)          # IMU, navigation error, K_L/K_D estimator (issue 18)
    onboard = _onboard(case, vehicle, taem, sensing)    # senses what it flies, period by period
    t_update, solve_time, solve_ok, jump_a, jump_s, retargeted = [], [], [], [], [], False
    failed_in_row = failed_total = 0
    pending = None              # (activation sample index, solution)
    next_start = int(round(case.first_update / dt))
    stop, message = "time_limit", ""
    limits = np.array([truth.heat_rate_max, truth.q_max, truth.n_max])
    ps = RECORD_SLICES["path"]
    xs = RECORD_SLICES["x"]
    stop_at = reached_at = None
    k_fail = None if case.failed_surface is None else int(round(case.failure_time / dt))
    failure = None                      # (surface, held angle rad, sample) once it has happened
    ds = RECORD_SLICES["delta"]
    while kernel.k < n_max - 1:
        k0 = kernel.k
        # --- effector failure (Case 3): the surface is held from k_fail on, the allocator is told
        if k_fail is not None and failure is None and k0 >= k_fail:
            j = case.failed_surface
            angle = failure_angle(case.failure_mode, float(rec[k0 - 1, ds][j]) if k0 > 0 else 0.0,
                                  kernel.lower[j], kernel.upper[j])
            kernel.set_fixed_surfaces(stuck={j: angle})
            failure = (j, angle, k0)
        # --- scheduled truth change (tests): the plant flies another vehicle from k_change on
        if k_change is not None and k0 >= k_change:
            kernel.set_truth(case.truth_change[1], (1.0 + case.inertia_error) * np.asarray(
                case.truth_change[1].inertia, dtype=float))
            sensing.set_truth(case.truth_change[1])     # the IMU senses the new truth's forces
            k_change = None
        # --- guidance task: activate a finished plan, start the next solve
        if pending is not None and k0 >= pending[0]:
            new = pending[1]
            old_cmd, _ = _plan_commands(plan, np.array([k0 * dt]))
            new_cmd, _ = _plan_commands(new, np.array([k0 * dt]))
            jump_a.append(new_cmd[0, 0] - old_cmd[0, 0])
            jump_s.append(new_cmd[0, 2] - old_cmd[0, 2])
            plan, pending = new, None
        if (case.guidance == "online" and reached_at is None and pending is None and k0 >= next_start
                and plan.tf - k0 * dt > case.final_hold):
            t_i = k0 * dt
            if case.retarget_time is not None and not retargeted and t_i >= case.retarget_time:
                taem, retargeted = taem_interface(case.retarget_taem), True
            x_meas = sensing.navigated_now(kernel.x)
            x8 = np.concatenate([x_meas[:6], [x_meas[6], x_meas[8]]])
            period = case.guidance_period
            scales = sensing.resolve_keywords(guidance)   # {} or K_L, K_D: predictor and re-plan
            if case.latency_compensation and case.clock == "fixed":
                t0_solve = t_i + period
                x0_solve = predict(plan, x8, t_i, t_i + period, **scales)
            else:
                t0_solve, x0_solve = t_i, x8
            c0 = time.perf_counter()
            sol = guidance.resolve(t0_solve, x0_solve, taem=taem, **scales)
            wall = time.perf_counter() - c0
            if case.clock == "measured":
                period = max(wall, case.solve_floor)
            n_period = max(1, int(round(period / dt)))
            t_update.append(t_i)
            solve_time.append(wall)
            solve_ok.append(bool(sol.success))
            if sol.success:
                failed_in_row = 0
                pending = (k0 + n_period, sol)
            else:
                failed_in_row += 1
                failed_total += 1
                if failed_in_row > case.max_failed_solves:
                    stop, message = "solver_failures", f"{failed_in_row} consecutive failed re-solves ({sol.status})"
                    break
            next_start = k0 + n_period
        # --- attitude loop until the next guidance event
        events = [n_max - 1] if reached_at is None else [min(n_max - 1, k0 + 20)]
        if pending is not None:
            events.append(pending[0])
        if k_fail is not None and failure is None:
            events.append(k_fail)
        if k_change is not None:
            events.append(k_change)
        if next_start > k0:
            events.append(next_start)
        terminal_phase = case.guidance == "online" and plan.tf - k0 * dt <= case.final_hold
        if terminal_phase and onboard is not None and onboard.terminal is not None:
            # intervals of one terminal period: the estimates K_L, K_D reach every terminal update
            events.append(k0 + max(1, int(round(onboard.terminal.period / dt))))
        k1 = min(e for e in events if e > k0)
        n = k1 - k0
        t = (k0 + np.arange(n)) * dt
        Tc, Tcd = _plan_commands(plan, t)
        if onboard is None:
            res = kernel.run(Tc, Tcd, out=rec[k0:], x_err=sensing.x_error(n))
        else:                   # path protection / terminal feedback between re-solves
            scales = sensing.resolve_keywords(guidance) if guidance is not None else {}
            res = onboard.run(kernel, plan, Tc, Tcd, t, rec[k0:], taem=taem,
                              terminal_phase=terminal_phase,
                aero_scales=None if not scales else (scales["lift_scale"], scales["drag_scale"]))
        done = res.n_done
        seg = rec[k0:k0 + done]
        if onboard is None:
            sensing.sense(seg[:, RECORD_SLICES["x"]], k0)
        # stop test (35) on the samples of this interval
        ok35 = stop_test(seg[:, xs][:, 0], seg[:, xs][:, 3], seg[:, xs][:, 4], taem)
        over = np.any(seg[:, ps] > (1.0 + case.path_tolerance) * limits, axis=1)
        first35 = int(np.argmax(ok35)) if ok35.any() else None
        firstover = int(np.argmax(over)) if over.any() else None
        if firstover is not None and (first35 is None or firstover < first35):
            stop_at, stop = k0 + firstover + 1, "path_violation"
            q = seg[firstover, ps]
            message = f"path quantities {q.tolist()} above (1 + {case.path_tolerance}) x limits {limits.tolist()}"
            break
        if first35 is not None and reached_at is None:
            reached_at = k0 + first35
        if reached_at is not None:
            # (35) holds: the paper stops here; fly on to the h_f crossing (at most 2 s) to report it
            below = np.flatnonzero(seg[:, xs][:, 0] <= taem[0])
            if below.size or kernel.k - reached_at > int(2.0 / dt) or not res.ok:
                # keep the sample where (35) first held: it may lie just below h_f (|h - h_f| <= 30 ft)
                stop_at = max(k0 + (int(below[0]) + 1 if below.size else done), reached_at + 1)
                stop = "taem_reached"
                break
            continue
        if not res.ok:
            stop_at = k0 + done
            stop = {"non-finite": "non_finite_state", "singularity": "singularity",
                    "allocation failure": "allocation_failure", "below h_min": "taem_missed"}.get(res.reason, res.reason)
            message = f"5 ms loop stopped: {res.reason} at t = {kernel.t:.3f} s"
            break
        if progress is not None:
            progress(kernel.t, kernel.x[0])
    n_rec = stop_at if stop_at is not None else kernel.k
    raw = rec[:n_rec]
    history = _history(case, raw, taem, stop, message, start, t_update, solve_time, solve_ok, jump_a, jump_s,
                       failed_total, limits, retargeted, reached_at)
    history.meta["summary"]["resolve_budget"] = (
        None if guidance is None else guidance.report(interval=case.guidance_period))
    sensing.record(history, n_rec, case.record_every, guidance)
    if onboard is not None:
        history.meta["summary"].update(onboard.summary())
        history.meta["onboard"] = {k: np.array(v) for k, v in onboard.log.items()}
    if case.failed_surface is not None:
        history.meta["summary"]["failure"] = {
            "surface": int(case.failed_surface), "mode": case.failure_mode, "time_s": float(case.failure_time),
            "happened": failure is not None,
            "held_deg": None if failure is None else float(np.rad2deg(failure[1]))}
        if failure is not None and (truth.actuators is not None or vehicle.rcs is not None):
            history.meta["summary"]["failure"].update(_after_failure(truth, vehicle, raw, failure,
                                                                     dt))
    return history


#: A failed surface within this of its held angle has arrived there, rad (0.01 deg).
ARRIVED_TOL = np.deg2rad(0.01)


def _after_failure(truth, vehicle, raw, failure, dt):
    """What the actuators and the jets did from the failure on (beyond the paper, issue 19).

    With actuators, the failed surface's actuator is commanded to its held
    angle from the failure on (a hard-over runs there at its rate limit; a
    stuck surface holds the position it had, a servo's fail-hold). Full-rate
    records, from the failure sample on.

    Returns
    -------
    dict
        With actuators: ``runaway_s`` (time until the failed surface is within
        :data:`ARRIVED_TOL` of its held angle; None if never), ``held_drift_deg``
        (its largest distance from the held angle after that; None if never
        there), ``time_rate_limited_after_s`` (8: samples at the rate limit
        times ``dt``, failed surface included), ``peak_rate_after_deg_s`` (8).
        With jets: ``jets_used_after_s``, ``jets_at_limit_after_s`` (3: roll,
        pitch, yaw; as :func:`~rlv_igc.simulation.actuation.rcs_summary` counts them),
        ``jets_peak_after_ftlbf`` (3).
    """
    from rlv_igc.simulation.actuation import JET_LIMIT_RTOL, JET_USED_RTOL, RATE_LIMITED_RTOL
    from rlv_igc.simulation.fastloop import RECORD_SLICES

    j, held, k = failure
    R = raw[k:]
    out = {}
    if truth.actuators is not None:
        d = R[:, RECORD_SLICES["delta"]][:, j]
        gap = np.abs(d - held)
        there = np.flatnonzero(gap <= ARRIVED_TOL)
        rate = R[:, RECORD_SLICES["delta_rate"]]
        lim = np.asarray(truth.actuators.rate_limit, dtype=float)
        out.update(runaway_s=float(there[0] * dt) if there.size else None,
                   held_drift_deg=(float(np.rad2deg(gap[there[0]:].max())) if there.size
                                   else None),
                   time_rate_limited_after_s=[
                       float(c * dt) for c in (rate >= (1.0 - RATE_LIMITED_RTOL) * lim).sum(axis=0)],
                   peak_rate_after_deg_s=[float(v) for v in np.rad2deg(rate.max(axis=0))])
    if vehicle.rcs is not None:
        m = np.abs(R[:, RECORD_SLICES["M_rcs"]])
        T = np.asarray(vehicle.rcs.torque_limit, dtype=float)
        out.update(jets_used_after_s=[float(c * dt) for c in (m > JET_USED_RTOL * T).sum(axis=0)],
                   jets_at_limit_after_s=[float(c * dt)
                                          for c in (m >= (1 - JET_LIMIT_RTOL) * T).sum(axis=0)],
                   jets_peak_after_ftlbf=[float(v) for v in m.max(axis=0)])
    return out


def _history(case, raw, taem, stop, message, start, t_update, solve_time, solve_ok, jump_a, jump_s,
             failed_total, limits, retargeted, reached_at=None):
    from rlv_igc.simulation.actuation import actuator_summary, rcs_summary
    from rlv_igc.simulation.fastloop import RECORD_SLICES

    every = case.record_every
    R = {k: raw[:, s] for k, s in RECORD_SLICES.items()}
    t = R["t"][:, 0]
    x = R["x"]
    names = ("h", "lon", "lat", "V", "gamma", "chi", "alpha", "beta", "sigma", "p", "q", "r")
    ch = {n: x[::every, i] for i, n in enumerate(names)}
    ch.update({"alpha_cmd": R["Theta_cmd"][::every, 0], "beta_cmd": R["Theta_cmd"][::every, 1],
               "sigma_cmd": R["Theta_cmd"][::every, 2],
               "p_cmd": R["omega_cmd"][::every, 0], "q_cmd": R["omega_cmd"][::every, 1],
               "r_cmd": R["omega_cmd"][::every, 2], "M_cmd": R["M_cmd"][::every], "M": R["M"][::every],
               "delta": R["delta"][::every], "delta_cmd": R["delta_cmd"][::every],
               "heat_rate": R["path"][::every, 0],
               "dynamic_pressure": R["path"][::every, 1], "load_factor": R["path"][::every, 2]})
    updates = {"update_t": np.array(t_update), "solve_time": np.array(solve_time),
               "solve_status": np.array(solve_ok, dtype=int),
               "command_jump_alpha": np.array(jump_a), "command_jump_sigma": np.array(jump_s)}
    hf, Vf, gf = taem
    summary = {
        "case": case.name, "seed": int(case.seed), "guidance": case.guidance, "clock": case.clock,
        "preset": case.preset,
        "inertia_error": float(case.inertia_error), "latency_compensation": bool(case.latency_compensation),
        "retarget_time_s": None if case.retarget_time is None else float(case.retarget_time),
        "retargeted": bool(retargeted),
        "taem": {"h_ft": float(hf), "V_ftps": float(Vf), "gamma_deg": float(np.rad2deg(gf))},
        "flight_time_s": float(t[reached_at]) if reached_at is not None and reached_at < t.size
        else (float(t[-1] + case.dt) if t.size else 0.0), "stop_reason": stop, "message": message,
        "wall_time_s": float(time.perf_counter() - start),
        "meets_taem_tolerance": stop == "taem_reached",
        "feedback_count": int(len(t_update)), "failed_solves": int(failed_total),
    }
    if t.size:
        last = x[reached_at] if reached_at is not None and reached_at < len(x) else x[-1]
        summary["terminal_error"] = {"at_stop": {"h_ft": float(abs(last[0] - hf)), "V_ftps": float(abs(last[3] - Vf)),
                                                 "gamma_deg": float(np.rad2deg(abs(last[4] - gf)))}}
        cr = _crossing(t, x, hf)
        summary["terminal_error"]["at_h_f_crossing"] = None if cr is None else {
            "t_s": float(cr[0]), "h_ft": float(abs(cr[1][0] - hf)), "V_ftps": float(abs(cr[1][3] - Vf)),
            "gamma_deg": float(np.rad2deg(abs(cr[1][4] - gf)))}
        st = np.array(solve_time) if solve_time else np.array([np.nan])
        summary["solve_time_s"] = {"mean": float(np.mean(st)), "median": float(np.median(st)), "max": float(np.max(st))}
        names3 = ("heat_rate", "dynamic_pressure", "load_factor")
        summary["path_max"] = {n: float(np.max(R["path"][:, i])) for i, n in enumerate(names3)}
        summary["path_limits"] = {n: float(limits[i]) for i, n in enumerate(names3)}
        summary["max_deflection_deg"] = float(np.rad2deg(np.max(np.abs(R["delta"]))))
        summary["actuator"] = actuator_summary(case.plant_vehicle, R["delta_cmd"], R["delta"],
                                               R["delta_rate"], case.dt)      # issue 19
        if case.vehicle.rcs is not None:        # the jets (beyond the paper): only when flown
            summary["rcs"] = rcs_summary(case.vehicle, t, x, R["M_rcs"], case.dt)
        summary["max_command_jump_deg"] = {
            "alpha": float(np.rad2deg(np.max(np.abs(jump_a)))) if jump_a else 0.0,
            "sigma": float(np.rad2deg(np.max(np.abs(jump_s)))) if jump_s else 0.0}
        late = t >= 20.0
        err = x[:, [6, 7, 8]] - R["Theta_cmd"]
        summary["max_tracking_error_deg"] = {
            n: (float(np.rad2deg(np.max(np.abs(err[late, i])))) if late.any() else None)
            for i, n in enumerate(("alpha", "beta", "sigma"))}
    units = HISTORY_UNITS
    if case.plant_vehicle.actuators is not None:   # issue 19: the rates flown, only with actuators
        ch["delta_rate"] = R["delta_rate"][::every]
        units = {**units, "delta_rate": "rad/s"}
    if case.vehicle.rcs is not None:
        ch["M_rcs"] = R["M_rcs"][::every]
        units = {**units, "M_rcs": "ft*lbf"}
    return History(t=t[::every], channels=ch, case=case, stop_reason=stop, message=message,
                   wall_time_s=summary["wall_time_s"], meta={"seed": case.seed, "updates": updates,
                                                              "summary": summary, "units": units})
