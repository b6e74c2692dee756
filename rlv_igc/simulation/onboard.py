"""The flight software's fast tasks between re-solves: path protection and terminal feedback.

Beyond the paper.

:func:`rlv_igc.simulation.closed_loop.fly` flies each guidance interval as
one run of the 5 ms kernel on the active plan's commands. With an
:class:`Onboard`, it flies the interval in periods instead (0.1 s), and
before each period the two laws of :mod:`rlv_igc.guidance` change the
plan's commands:

* **path protection** (:mod:`rlv_igc.guidance.protection`): the sensed-load
  limiter cuts ``alpha*`` and ``|sigma*|`` when a path quantity is predicted
  within 1 % of its limit;
* **terminal feedback** (:mod:`rlv_igc.guidance.terminal`, ``terminal =
  "feedback"``): once the re-solves have stopped (the active plan has less
  than ``final_hold`` s left), a predictor-corrector adds ``delta_alpha(t)``
  to the last plan down to the ``h_f`` crossing, blended linearly from one
  update to the next.

What the laws see is what the flight software may know: the navigated
state and the sensed body-normal load factor (the IMU's accelerometers
along body z at the sample just flown), both from the flight's
:class:`~rlv_igc.simulation.sensing.Sensing`, which then processes the
truth samples period by period (the same IMU noise stream as interval by
interval), and the guidance's nominal model. Nothing of the truth vehicle
and no truth force. Without a ``sensing`` (unit tests of the laws alone)
they read the kernel's state and the record's load factor: an ideal
navigation and accelerometer.
"""

import numpy as np

from rlv_igc.guidance.protection import (PathProtection, ProtectionState, cut_commands, path_limits,
                                         protection_step, sensed_path)
from rlv_igc.guidance.terminal import (TerminalCorrection, TerminalFeedback, correction_at,
                                       terminal_correction)
from rlv_igc.vehicle.constraints import normal_load

__all__ = ["Onboard"]


class Onboard:
    """Path protection and terminal feedback around one flight's kernel runs.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle (the flight software's model).
    limits : array_like, shape (3,)
        ``[heat_rate_max, q_max, n_max]`` that the protection guards
        (the vehicle's true limits, not the lowered planning limits).
    taem : array_like, shape (3,)
        ``[h_f, V_f, gamma_f]`` (ft, ft/s, rad) for the terminal feedback.
    protection : PathProtection or None
        None: no path protection.
    terminal : TerminalFeedback or None
        None: the last plan is flown open loop (``terminal="hold"``).
    final_hold : float
        The terminal phase starts when the active plan has less than this left, s.
    dt : float
        Sample time of the kernel, s.
    sensing : Sensing, optional
        The flight's sensing (IMU, navigation error, estimator): the laws
        read its navigated state and sensed load factor, and :meth:`run`
        feeds it every sample flown. None: the kernel's state and the
        record's load factor (ideal sensors).

    Attributes
    ----------
    log : dict of lists
        ``t`` (s), ``cut_alpha``, ``cut_sigma`` (rad) at every protection
        update; ``terminal_t`` (s), ``terminal_a`` (rad), ``terminal_b``
        (rad/s), ``terminal_K``, ``terminal_K_D`` (the predictor's lift and
        drag factors: the estimates ``K_L, K_D`` when given, else both the
        sensed over the modelled load), ``terminal_V_err`` (ft/s),
        ``terminal_gamma_err`` (rad) at every terminal update.
    """

    def __init__(self, vehicle, limits, taem, *, protection=PathProtection(), terminal=None,
                 final_hold=5.0, dt=0.005, sensing=None):
        self.vehicle = vehicle
        self.sensing = sensing
        self.limits = path_limits(vehicle) if limits is None else np.asarray(limits, dtype=float)
        self.taem = np.asarray(taem, dtype=float)
        self.protection = protection
        self.terminal = terminal
        self.final_hold = float(final_hold)
        self.dt = float(dt)
        # the grid of the periods: the limiter's (it updates at every one), else the terminal law's
        law = protection if protection is not None else terminal
        self.n_period = None if law is None else max(1, int(round(law.period / self.dt)))
        self.state = ProtectionState()
        self.correction = None            # TerminalCorrection in force
        self._next_terminal = None        # sample index of the next terminal update
        self._blend = None                # (old, new correction, k_start, n) while blending
        self.log = {"t": [], "cut_alpha": [], "cut_sigma": [], "terminal_t": [], "terminal_a": [],
                    "terminal_b": [], "terminal_K": [], "terminal_K_D": [], "terminal_V_err": [],
                    "terminal_gamma_err": []}

    # ---------------------------------------------------------------- terminal feedback
    def _terminal_update(self, plan, kernel, k, aero_scales=None):
        t_now = k * self.dt
        x = self._x_nav(kernel)
        ts = np.linspace(t_now, max(plan.tf, t_now) + 30.0, 301)
        xs, _ = plan.interpolate(np.clip(ts, plan.t0, plan.tf))
        K = 1.0                  # sensed-to-modelled load: the predictor's lift and drag factor
        if aero_scales is not None:             # the estimator's K_L, K_D, as in the re-plans
            K = (float(aero_scales[0]), float(aero_scales[1]))
        elif self._n_sensed is not None:
            n_model = float(normal_load(x[0], x[3], x[6], self.vehicle))
            r = self._n_sensed / n_model if n_model > 0.1 else 1.0     # 0.1 g: enough load to read
            # surrogate: within 1 % the model is taken as it is (the 6-DOF truth's beta and
            # body axes alone move the ratio by ~1e-3); beyond, the ratio, kept within [0.5, 2]
            K = float(np.clip(r, 0.5, 2.0)) if abs(r - 1.0) > 0.01 else 1.0
        new = terminal_correction(x[:6], t_now, ts, xs[6], xs[7], self.taem, self.vehicle,
                                  previous=self.correction, settings=self.terminal, aero_scale=K)
        old = self.correction if self.correction is not None else TerminalCorrection(t_now)
        n = max(1, int(round(self.terminal.period / self.dt)))
        self._blend = (old, new, k, n)
        self.correction = new
        self._next_terminal = k + n
        lg = self.log
        lg["terminal_t"].append(t_now)
        lg["terminal_a"].append(new.a)
        lg["terminal_b"].append(new.b)
        lg["terminal_K"].append(K[0] if isinstance(K, tuple) else K)
        lg["terminal_K_D"].append(K[1] if isinstance(K, tuple) else K)
        lg["terminal_V_err"].append(np.nan if new.predicted is None else new.predicted[1])
        lg["terminal_gamma_err"].append(np.nan if new.predicted is None else new.predicted[2])

    def _delta_alpha(self, t):
        """The terminal correction on samples ``t`` and its rate (old and new blended linearly)."""
        old, new, k0, n = self._blend
        w = np.clip((np.round(t / self.dt) - k0) / n, 0.0, 1.0)
        da = (1.0 - w) * correction_at(old, t) + w * correction_at(new, t)
        gap = (correction_at(new, t) - correction_at(old, t)) / (n * self.dt)
        rate = (1.0 - w) * old.b + w * new.b + np.where(w < 1.0, gap, 0.0)
        return da, rate

    # ---------------------------------------------------------------- the interval
    def run(self, kernel, plan, Tc, Tcd, t, out, *, terminal_phase, taem=None, aero_scales=None):
        """Fly the samples ``t`` (the plan's ``Tc, Tcd``) in periods, with the laws applied.

        Parameters
        ----------
        kernel : ClosedLoopKernel
        plan : gpm.Solution
            The active plan.
        Tc, Tcd : ndarray, shape (n, 3)
            Its commands and rates at ``t``.
        t : ndarray, shape (n,)
            Sample times, s.
        out : ndarray
            Record rows of the interval.
        terminal_phase : bool
            The re-solves have stopped: the terminal feedback (if any) acts.
        taem : array_like, shape (3,), optional
            The current TAEM interface (after a retarget); default the last one.
        aero_scales : (float, float), optional
            The estimator's ``(K_L, K_D)`` for the terminal predictor; default
            none (estimator off): the sensed-to-modelled load ratio on both.

        Returns
        -------
        IntervalResult
            As :meth:`ClosedLoopKernel.run` for the whole interval.
        """
        from rlv_igc.simulation.fastloop import IntervalResult, STATUS_OK

        if taem is not None:
            self.taem = np.asarray(taem, dtype=float)
        if self.protection is None and not (self.terminal is not None and terminal_phase):
            k0 = kernel.k                              # neither law acts: the plan's commands
            res = kernel.run(Tc, Tcd, out=out, x_err=self._x_err(Tc.shape[0]))
            self._sense(out, 0, res.n_done, k0)
            return res
        n = t.size
        done, status = 0, STATUS_OK
        P = self.n_period
        while done < n:
            k = kernel.k
            m = min(P - k % P, n - done)             # periods on the global grid k = 0, P, 2P, ...
            tt = t[done:done + m]
            A, Ad = Tc[done:done + m].copy(), Tcd[done:done + m].copy()
            if self.terminal is not None and terminal_phase:
                if self._next_terminal is None or k >= self._next_terminal:
                    self._terminal_update(plan, kernel, k, aero_scales)
                da, rate = self._delta_alpha(tt)
                A[:, 0] += da
                Ad[:, 0] += rate
            if self.protection is not None:
                if k % P == 0 and self._n_sensed is not None:
                    x_nav = self._x_nav(kernel)
                    y = sensed_path(self._n_sensed, x_nav[:6], float(x_nav[6]), self.vehicle)
                    self._ramp = (self.state, k)
                    self.state = protection_step(self.state, y, x_nav[:6], float(x_nav[6]),
                                                 self.vehicle, self.limits, self.protection)
                    self.log["t"].append(k * self.dt)
                    self.log["cut_alpha"].append(self.state.cut_alpha)
                    self.log["cut_sigma"].append(self.state.cut_sigma)
                old, k0 = self._ramp if self._ramp is not None else (self.state, k)
                if (old.cut_alpha, old.cut_sigma, self.state.cut_alpha, self.state.cut_sigma) != (0.0,) * 4:
                    c_old = np.array([old.cut_alpha, old.cut_sigma])
                    c_new = np.array([self.state.cut_alpha, self.state.cut_sigma])
                    step = (c_new - c_old) / P
                    j = np.arange(k, k + m) - k0 + 1
                    cuts = c_old + step * np.minimum(j, P)[:, None]
                    rates = np.where((j <= P)[:, None], step / self.dt, 0.0)
                    if np.any(cuts > 0.0) or np.any(rates != 0.0):
                        A, Ad = cut_commands(A, Ad, cuts, rates, self.vehicle.alpha_min)
            res = kernel.run(A, Ad, out=out[done:], x_err=self._x_err(m))
            self._sense(out, done, res.n_done, k)
            done += res.n_done
            if not res.ok:
                status = res.status
                break
        return IntervalResult(int(status), int(done), out)

    _n_sensed = None
    _ramp = None

    def _x_err(self, n):
        """The navigation error the 5 ms loop sees over the next ``n`` samples (None: ideal)."""
        return None if self.sensing is None else self.sensing.x_error(n)

    def _x_nav(self, kernel):
        """The navigated state (12,) now: the sensing's, else the kernel's (ideal navigation)."""
        return kernel.x if self.sensing is None else self.sensing.navigated_now(kernel.x)

    def _sense(self, out, start, n, k0):
        """Rows ``start .. start + n`` of ``out`` were flown from sample ``k0``: sense them."""
        from rlv_igc.simulation.fastloop import RECORD_SLICES

        if n <= 0:
            return
        if self.sensing is None:        # ideal accelerometer: the record's load factor
            self._n_sensed = float(out[start + n - 1, RECORD_SLICES["path"]][2])
            return
        self.sensing.sense(out[start:start + n, RECORD_SLICES["x"]], k0)
        self._n_sensed = float(self.sensing.load_factor_sensed[k0 + n - 1])

    def summary(self):
        """What the laws did: ``protection`` and ``terminal`` summaries (of those that are on)."""
        lg = self.log
        prot = None
        if self.protection is not None:
            ca, cs = np.asarray(lg["cut_alpha"]), np.asarray(lg["cut_sigma"])
            active = (ca > 0.0) | (cs > 0.0)
            prot = {"updates": int(ca.size), "active_updates": int(np.count_nonzero(active)),
                    "max_cut_alpha_deg": float(np.rad2deg(ca.max())) if ca.size else 0.0,
                    "max_cut_sigma_deg": float(np.rad2deg(cs.max())) if cs.size else 0.0,
                    "first_active_t_s": (float(np.asarray(lg["t"])[active][0]) if active.any()
                                         else None)}
        term = None
        if self.terminal is not None:
            a = np.asarray(lg["terminal_a"])
            term = {"updates": int(a.size),
                    "max_delta_alpha_deg": float(np.rad2deg(np.max(np.abs(a)))) if a.size else 0.0,
                    "last_aero_scale": float(lg["terminal_K"][-1]) if a.size else None,
                    "last_drag_scale": float(lg["terminal_K_D"][-1]) if a.size else None}
        return {k: v for k, v in (("protection", prot), ("terminal", term)) if v is not None}
