"""Steps 2-3 of Sect. 3.1: the on-line optimal feedback re-solves (build once, solve warm)."""

import math
import time
from typing import NamedTuple

import numpy as np

from rlv_igc import gpm
from rlv_igc.errors import DomainError, NonFiniteError, UnknownNameError
from rlv_igc.guidance.ocp import (
    ONLINE_MESH,
    SCALE_SLICE,
    parameter_vector,
    reentry_ocp,
    taem_interface,
)

__all__ = ["OnlineGuidance", "GuidanceCommand", "TIMEOUT_STATUSES", "BUDGET_STATUS"]

#: IPOPT statuses of a solve stopped by its time limit (``max_wall_time``,
#: ``max_cpu_time``): a time-out, never a success.
TIMEOUT_STATUSES = ("Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded")
#: Status given to a re-solve that converged but took longer than its
#: budget in all (guess, IPOPT, solution): its plan would come too late.
BUDGET_STATUS = "Resolve_Budget_Exceeded"


class GuidanceCommand(NamedTuple):
    """Attitude commands of the guidance and their rates (rad, rad/s)."""

    alpha: np.ndarray
    sigma: np.ndarray
    alpha_dot: np.ndarray
    sigma_dot: np.ndarray


class OnlineGuidance:
    """Build-once, re-solve-fast reentry NLP for Steps 2-3 of Sect. 3.1.

    The NLP of :func:`reentry_ocp` on one fixed mesh is built once; the
    current time and augmented state and the TAEM interface are its
    parameters ``p`` (:func:`parameter_vector`). Each :meth:`resolve`
    starts from the previous solution interpolated onto the new window
    ``[t_now, tf_prev]`` (the remaining part of the old trajectory).

    Parameters
    ----------
    vehicle : Vehicle
    reference : gpm.Solution
        The off-line (Step 1) solution; the first re-solve starts from it.
    taem : str or dict or array_like, optional
        Current TAEM interface.
    mesh : gpm.Mesh, optional
        Online mesh; default ``Mesh.uniform(*ONLINE_MESH)``.
    cost : str, optional
    options, warm_options : dict, optional
        casadi nlpsol options of the cold and the multiplier warm-start
        IPOPT instances (see :class:`rlv_igc.gpm.GaussPseudospectral`).
    warm_start_multipliers : bool, optional
        Reuse the previous multipliers when the previous solution comes
        from this NLP and the TAEM target is unchanged (default True).
    prime : bool, optional
        Solve once from ``reference`` at its own initial point while
        constructing, so that both IPOPT instances (cold and multiplier
        warm start) and the ``resolver``'s solver exist before the first
        timed re-solve and :attr:`last`
        is a solution of this NLP (default True; the priming solves have
        the same budget).
    resolver : {"newton", "ipopt"}, optional
        How a warm re-solve is solved (``method`` of
        :meth:`rlv_igc.gpm.GaussPseudospectral.solve`): ``"newton"`` (the
        default), the active-set Newton re-solve with IPOPT when it does
        not converge (issue 20; ``benchmarks/RESULTS_resolve_methods.md``:
        the same plans to 9e-5 deg at half the CPU), or ``"ipopt"`` alone
        (every solve before 2026-12-24, and the committed campaign stores).
        The priming solves and a retarget (no multipliers) are IPOPT's.
    budget : float or None, optional
        Wall-time budget of one re-solve, s (> 0; default None or inf: no limit).
        IPOPT stops at it (``ipopt.max_wall_time``), and a re-solve whose
        whole wall time (guess, IPOPT, solution) exceeds it is a time-out
        too (status :data:`BUDGET_STATUS`): either way it is a failure, the
        current plan goes on, and it is counted (:meth:`report`).
    **ocp_kwargs
        Passed to :func:`reentry_ocp`.

    Attributes
    ----------
    transcription : gpm.GaussPseudospectral
    last : gpm.Solution
        The latest successful solution (initially ``reference``).
    history : list of dict
        Per re-solve: ``t, status, iterations, wall_time`` (IPOPT),
        ``resolve_wall_time`` (all), ``tf, retarget, lift_scale,
        drag_scale, timeout, fallback``.
    budget : float or None

    Examples
    --------
    See ``tests/test_guidance.py`` and ``benchmarks/bench_guidance.py``.
    """

    def __init__(self, vehicle, reference, *, taem="original", mesh=None,
                 cost="min_final_latitude", options=None, warm_options=None,
                 warm_start_multipliers=True, prime=True, budget=None, resolver="newton",
                 **ocp_kwargs):
        if resolver not in gpm.METHODS:
            raise UnknownNameError(f"resolver must be one of {gpm.METHODS}; found {resolver!r}")
        self.resolver = resolver
        budget = _budget(budget)
        if budget is not None:  # IPOPT stops at the budget (both instances)
            limit = {"ipopt.max_wall_time": budget}
            options = {**(options or {}), **limit}
            warm_options = {**(warm_options or {}), **limit}
        self.budget = budget
        self.vehicle = vehicle
        self.taem = taem_interface(taem)
        self.mesh = gpm.Mesh.uniform(*ONLINE_MESH) if mesh is None else mesh
        ocp = (reference.problem if (not ocp_kwargs and cost == _cost_of(reference))
               else reentry_ocp(vehicle, cost=cost, **ocp_kwargs))
        self.problem = ocp
        self.transcription = gpm.GaussPseudospectral(ocp, self.mesh, options=options,
                                                     warm_options=warm_options)
        self.warm_start_multipliers = bool(warm_start_multipliers)
        self.last = reference
        self.history = []
        if prime:
            self.transcription.prepare(resolver)     # the Newton re-solver compiles here, untimed
            p = parameter_vector(reference.t0, reference.x0, self.taem, *reference.p[SCALE_SLICE])
            sol = self.transcription.solve(p=p, guess=reference)
            if sol.success:
                self.last = sol
                if self.warm_start_multipliers:
                    sol2 = self.transcription.solve(p=p, guess=sol, warm_start_multipliers=True)
                    if sol2.success:
                        self.last = sol2

    def resolve(self, t_now, x_now, *, taem=None, guess=None, lift_scale=1.0, drag_scale=1.0):
        """Re-solve from the current time and augmented state.

        Parameters
        ----------
        t_now : float
            Current time, s.
        x_now : array_like, shape (8,)
            Current augmented state ``[h, lon, lat, V, gamma, chi, alpha, sigma]``.
        taem : str or dict or array_like, optional
            A new TAEM interface (retarget, Remark 2); default the current.
        guess : gpm.Guess or gpm.Solution, optional
            Default: the latest solution shifted to ``[t_now, tf_prev]``.
        lift_scale, drag_scale : float, optional
            The lift and drag multipliers ``K_L = L_sensed / L_model``,
            ``K_D = D_sensed / D_model`` the re-plan flies (NLP parameters,
            no rebuild; default 1, the nominal model; see
            :func:`rlv_igc.guidance.reentry_ocp`).

        Returns
        -------
        gpm.Solution
            A failed solve is returned with ``success=False`` and replaces
            neither :attr:`last` nor :attr:`taem`: a retarget takes effect
            only when its solve succeeds (call again with ``taem`` to retry).
            It is recorded in :attr:`history`. A re-solve over its
            :attr:`budget` is a failure (a time-out, never a success).

        Raises
        ------
        DimensionError, NonFiniteError
            ``x_now`` is not a finite (8,) vector, ``t_now`` not finite or
            a multiplier not finite; nothing is changed.
        DomainError
            A multiplier is not positive; nothing is changed.
        ValueError
            ``taem`` is not a known interface; nothing is changed.
        """
        # Everything is computed on locals; taem and last change together,
        # and only on success, so the target, the plan and the multipliers
        # the next call reuses (those of `last`) always belong together.
        target = self.taem if taem is None else taem_interface(taem)
        retarget = not np.array_equal(target, self.taem)
        p = parameter_vector(t_now, x_now, target, lift_scale, drag_scale)
        start = time.perf_counter()     # the budget covers guess, IPOPT and solution
        prev = self.last
        if guess is None:
            tf = max(prev.tf, float(t_now) + 1.0)
            guess = gpm.Guess.from_solution(prev, t0=float(t_now), tf=tf)
        warm = self.warm_start_multipliers and not retarget
        sol = self.transcription.solve(p=p, guess=guess, warm_start_multipliers=warm,
                                       method=self.resolver)
        elapsed = time.perf_counter() - start
        sol.stats["resolve_wall_time"] = elapsed
        timeout = sol.status in TIMEOUT_STATUSES
        if sol.success and self.budget is not None and elapsed > self.budget:
            sol.success, sol.status, timeout = False, BUDGET_STATUS, True
            sol.message = (f"converged, but the re-solve took {elapsed:.3g} s against its "
                           f"budget of {self.budget:.3g} s: its plan would come too late")
        kl, kd = p[SCALE_SLICE]
        self.history.append({"t": float(t_now), "status": sol.status,
                             "iterations": sol.stats["iterations"],
                             "wall_time": sol.stats["wall_time"], "resolve_wall_time": elapsed,
                             "tf": sol.tf, "retarget": retarget,
                             "multiplier_warm_start": sol.stats["multiplier_warm_start"],
                             "lift_scale": float(kl), "drag_scale": float(kd),
                             "timeout": bool(timeout), "fallback": not sol.success,
                             "method": sol.stats.get("method", "ipopt")})
        if sol.success:
            self.taem, self.last = target, sol
        return sol

    def report(self, interval=None):
        """The re-solves so far against the budget.

        Parameters
        ----------
        interval : float, optional
            An update interval, s (> 0): the re-solves whose wall time
            exceeded it are counted as ``over_interval`` (a measurement of
            this machine, not used by the guidance).

        Returns
        -------
        dict
            ``budget_s`` (None: no limit), ``resolves``, ``worst_resolve_s``
            (the largest whole re-solve wall time; None before the first),
            ``fallbacks`` (re-solves that failed or timed out: the current
            plan went on), ``timeouts`` (of those, stopped by or over the
            budget); with ``interval``, ``interval_s`` and ``over_interval``.
        """
        walls = [h["resolve_wall_time"] for h in self.history]
        out = {"budget_s": self.budget, "resolves": len(self.history),
               "worst_resolve_s": float(max(walls)) if walls else None,
               "fallbacks": int(sum(h["fallback"] for h in self.history)),
               "timeouts": int(sum(h["timeout"] for h in self.history))}
        if interval is not None:
            interval = _budget(interval)
            out["interval_s"] = interval
            out["over_interval"] = int(sum(w > interval for w in walls))
        return out


    def commands(self, t):
        """Guidance commands of the latest plan and their rates.

        The commands ``alpha*(t), sigma*(t)`` are the augmented states 7-8
        of :attr:`last`, i.e. the integral of the optimal virtual control
        ``u* = [alpha_dot, sigma_dot]`` (Sect. 3.1, used by eq. (13)); the
        rates are ``u*`` itself, which the attitude controller needs as
        ``Theta*_dot`` (eq. (23)). Times outside the plan are clipped to its
        window (and the rates there are the plan's end values).

        Parameters
        ----------
        t : float or array_like, shape (k,)
            Times, s.

        Returns
        -------
        GuidanceCommand
            ``alpha, sigma`` (rad) and ``alpha_dot, sigma_dot`` (rad/s), each
            shape (k,); unpacks as ``alpha, sigma, alpha_dot, sigma_dot``.
        """
        s = self.last
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), s.t0, s.tf)
        x, u = s.interpolate(tt)
        return GuidanceCommand(x[6], x[7], u[0], u[1])


def _budget(budget):
    """A re-solve budget checked: seconds > 0, or None for no limit (also inf)."""
    if budget is None:
        return None
    what = f"budget must be a number of seconds > 0 or None; found {budget!r}"
    try:
        b = float(budget)
    except (TypeError, ValueError):
        raise NonFiniteError(what) from None
    if math.isnan(b):
        raise NonFiniteError(what)
    if not b > 0.0:
        raise DomainError(what)
    return b if math.isfinite(b) else None


def _cost_of(solution):
    name = solution.problem.name
    return name.split("reentry-", 1)[1] if name.startswith("reentry-") else None
