"""The compiled 5 ms inner loop of the integrated closed loop (Fig. 1).

Per sample ``k`` (``t_k = k dt``, ``dt`` = 5 ms, Sect. 4):

1. measure the truth ``Theta = [alpha, beta, sigma]``, ``omega = [p, q, r]``;
2. controller step: observers (22), (24), laws (23), (25), Levant's
   differentiator for ``omega*_dot``, integrators -> ``M_cmd``
   (:class:`rlv_igc.control.AttitudeController`);
3. allocation at the current flight condition with the *nominal* vehicle:
   ``(M0, B) = Lambda C_B, Lambda B`` of eq. (33), ``B delta = M_cmd - M0``
   solved by the two-stage active set of (34)
   (:func:`rlv_igc.allocation.allocate_active_set`, warm-started from the
   previous sample) -> ``delta`` and the achieved moment ``M = M0 + B delta``;
4. truth 6-DOF step: eqs. (1)-(12) with the truth vehicle and inertia,
   classical RK4 over ``[t_k, t_k + dt]``, zero-order hold on ``delta``,
   disturbance ``s dD(t)`` of Sect. 4 at the stage times.

Three implementations of the same loop, one record layout
(:data:`RECORD_FIELDS`):

* :func:`run_samples` -- a numba kernel: the controller twin
  :func:`controller_step` (state in plain arrays, error codes instead of
  exceptions), the numba SLS kernels of :mod:`rlv_igc.allocation.active_set`,
  and the truth step, allocation terms and path quantities compiled to C
  from the symbolic equations (:mod:`rlv_igc.simulation.codegen`), called through
  their addresses;
* :func:`run_samples_reference` -- the readable Python loop with
  :class:`~rlv_igc.control.AttitudeController`,
  :func:`~rlv_igc.allocation.allocate_active_set` and any plant object
  (:class:`NumpyPlant`: RK4 on :func:`rlv_igc.dynamics.six_dof_rhs`; or the
  Python-called casadi Functions of :mod:`rlv_igc.simulation.codegen`, the fallback
  without a C compiler);
* :class:`ClosedLoopKernel` -- the object a guidance loop holds: truth
  state, controller and allocator states, and :meth:`ClosedLoopKernel.run`
  for one guidance interval of ``N`` samples with any backend.

The tests compare the kernel with the reference sample by sample.

Examples
--------
>>> import numpy as np
>>> from rlv_igc.vehicle import load_vehicle
>>> from rlv_igc.control import make_controller
>>> from rlv_igc.paper import INITIAL_STATE
>>> v = load_vehicle()
>>> loop = ClosedLoopKernel(v, make_controller(v.inertia, "tuned"), backend="numpy")
>>> loop.reset(np.concatenate([INITIAL_STATE, [0.534, 0.0, 0.0, 0.0, 0.0, 0.0]]))
>>> cmd = np.tile([0.534, 0.0, 0.0], (4, 1))
>>> res = loop.run(cmd, np.zeros((4, 3)))
>>> res.status, res.n_done, res.records["delta"].shape
(0, 4, (4, 8))
"""

import math
import warnings
from dataclasses import dataclass

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from rlv_igc.allocation.two_stage import (
    ATTAIN_RTOL,
    MAX_ITERATIONS,
    AllocationResult,
    Status,
    _LAM_TOL,
    _RANK_TOL,
)
from rlv_igc.allocation.two_stage import allocate_active_set, rate_limited_box
from rlv_igc.allocation.jets import augment_with_jets
from rlv_igc.allocation.active_set import (
    STATUS_OPTIMAL,
    _chol_solve,
    _cholesky,
    finish_allocation,
    rate_box,
    reduce_problem,
    sls_solve,
)
from rlv_igc.dynamics.actuators import (N_ACT_PARAMS, N_ACT_STATE, actuator_parameters,
                                        actuator_step, initial_actuator_state)
from rlv_igc.dynamics.control_oriented import paper_disturbance
from rlv_igc.simulation.codegen import N_DELTA, N_STATE, build_plant
from rlv_igc.vehicle.constraints import dynamic_pressure, heat_rate, normal_load
from rlv_igc.control.controller import AttitudeController
from rlv_igc.dynamics.six_dof import six_dof_rhs
from rlv_igc.errors import DimensionError, DomainError, NonFiniteError, SingularityError
from rlv_igc.paper import T_SAMPLE

__all__ = [
    "STATUS_OK", "STATUS_NONFINITE", "STATUS_SINGULARITY", "STATUS_ALLOCATION", "STATUS_H_MIN",
    "STATUS_NAMES", "ALLOC_CODES", "RECORD_FIELDS", "RECORD_SLICES", "N_RECORD",
    "N_CTRL_PARAMS", "N_CTRL_STATE", "N_CTRL_DIAG", "N_CTRL_WORK",
    "controller_params", "controller_state", "controller_step",
    "NumpyPlant", "run_samples", "run_samples_reference", "new_records", "record_views",
    "IntervalResult", "ClosedLoopKernel",
]

# ----------------------------------------------------------------- status codes
STATUS_OK = 0           #: all N samples done
STATUS_NONFINITE = 1    #: a NaN/inf in the controller's inputs or outputs, or in the truth step
STATUS_SINGULARITY = 2  #: |cos(beta)| < cos_beta_min: R of eq. (19) near-singular
STATUS_ALLOCATION = 3   #: the allocator failed (no authority or iteration limit)
STATUS_H_MIN = 4        #: the truth altitude fell below ``h_min`` (sample completed)
STATUS_NAMES = {STATUS_OK: "ok", STATUS_NONFINITE: "non-finite", STATUS_SINGULARITY: "singularity",
                STATUS_ALLOCATION: "allocation failure", STATUS_H_MIN: "below h_min"}

#: Allocation status per sample (record column ``alloc_status``).
ALLOC_CODES = {0: Status.ATTAINED, 1: Status.SATURATED, 2: Status.NO_AUTHORITY, 3: Status.MAX_ITERATIONS}
_ALLOC_CODE = {v: k for k, v in ALLOC_CODES.items()}

# ----------------------------------------------------------------- record layout
#: Columns of a record row (name, width), written at every sample k. The row
#: holds the state at t_k, the command at t_k, what the controller and the
#: allocator computed from them, and the deflections held over [t_k, t_k + dt].
#: Units: t s; x [ft, rad, rad, ft/s, rad, rad, rad, rad, rad, rad/s, rad/s,
#: rad/s]; Theta_cmd rad; Theta_cmd_dot rad/s; omega_cmd (omega*) rad/s;
#: omega_cmd_dot rad/s^2; M_cmd, M ft*lbf; delta rad; path [Btu/ft^2/s,
#: lbf/ft^2, g]; sigma_o rad; sigma_i rad/s; dF1_hat rad/s; dF2_hat rad/s^2;
#: x2o rad/s; x2i rad/s^2; alloc_status (ALLOC_CODES), alloc_iterations,
#: alloc_residual ft*lbf; delta_cmd rad (the allocator's deflections, eq. (34));
#: delta_rate rad/s. With ideal surfaces ``delta`` is ``delta_cmd``, held over
#: the sample, and ``delta_rate`` its jump from the last sample over dt (0 at
#: the first sample: the rate an ideal surface is asked for); with actuators
#: (:mod:`rlv_igc.dynamics.actuators`) ``delta`` is the surface positions at
#: t_k and ``delta_rate`` the largest |rate| of each surface over [t_k, t_k + dt].
#: ``M`` is the allocator's moment ``M0 + B delta_cmd`` (plus the jets'); ``M_rcs``
#: ft*lbf, the reaction-control jets' torque held over the sample (beyond the
#: paper, :mod:`rlv_igc.vehicle.rcs`; 0 without jets).
RECORD_FIELDS = (
    ("t", 1), ("x", 12), ("Theta_cmd", 3), ("Theta_cmd_dot", 3),
    ("omega_cmd", 3), ("omega_cmd_dot", 3), ("sigma_o", 3), ("sigma_i", 3),    # controller diagnostics,
    ("dF1_hat", 3), ("dF2_hat", 3), ("x2o", 3), ("x2i", 3),                    # contiguous, in diag order
    ("M_cmd", 3), ("M", 3), ("delta", 8), ("path", 3),
    ("alloc_status", 1), ("alloc_iterations", 1), ("alloc_residual", 1),
    ("delta_cmd", 8), ("delta_rate", 8), ("M_rcs", 3),
)
RECORD_SLICES = {}
_o = 0
for _name, _w in RECORD_FIELDS:
    RECORD_SLICES[_name] = slice(_o, _o + _w)
    _o += _w
N_RECORD = _o  #: columns of a record row
del _o, _name, _w
_C_T = RECORD_SLICES["t"].start
_C_X = RECORD_SLICES["x"].start
_C_TC = RECORD_SLICES["Theta_cmd"].start
_C_TCD = RECORD_SLICES["Theta_cmd_dot"].start
_C_DIAG = RECORD_SLICES["omega_cmd"].start   # omega_cmd .. x2i: the controller diagnostics, in order
_C_MCMD = RECORD_SLICES["M_cmd"].start
_C_M = RECORD_SLICES["M"].start
_C_DELTA = RECORD_SLICES["delta"].start
_C_PATH = RECORD_SLICES["path"].start
assert RECORD_SLICES["x2i"].stop - _C_DIAG == 24
_C_AST = RECORD_SLICES["alloc_status"].start
_C_DCMD = RECORD_SLICES["delta_cmd"].start
_C_DRATE = RECORD_SLICES["delta_rate"].start
_C_MRCS = RECORD_SLICES["M_rcs"].start

# ----------------------------------------------------------------- controller arrays
# parameters (float64): gains, observer gains, dt, switches, differentiator, inertia
_P_K1O, _P_K2O, _P_K1I, _P_K2I, _P_P = 0, 1, 2, 3, 4
_P_OBS_O = 5      # k1..k4 of (22)
_P_OBS_I = 9      # k1..k4 of (24)
_P_DT, _P_USE_OBS, _P_USE_INT, _P_ORDER, _P_COSB = 13, 14, 15, 16, 17
_P_G0, _P_G1, _P_GTOP = 18, 21, 24   # differentiator gains per channel (3 each)
_P_I, _P_IINV = 27, 36               # I, I^-1 row-major (9 each)
N_CTRL_PARAMS = 45
# state (float64): x2o, x2i, observer (22) z1 z2, observer (24) z1 z2, differentiator z (3 x 3), flags
_S_X2O, _S_X2I, _S_Z1O, _S_Z2O, _S_Z1I, _S_Z2I, _S_DZ = 0, 3, 6, 9, 12, 15, 18
_S_INIT_O, _S_INIT_I, _S_INIT_D = 27, 28, 29
N_CTRL_STATE = 30
#: diagnostics: omega*, omega*_dot, sigma_o, sigma_i, dF1_hat, dF2_hat, x2o, x2i (3 each)
N_CTRL_DIAG = 24


def controller_params(controller):
    """Parameters of an :class:`AttitudeController` as a flat array.

    Parameters
    ----------
    controller : AttitudeController

    Returns
    -------
    params : ndarray, shape (N_CTRL_PARAMS,)
        Gains of (23), (25), observer gains of (22), (24), ``dt`` (s), the
        switches, the differentiator's gains and order, ``cos_beta_min``,
        ``I`` and ``I^-1`` (slug*ft^2, row-major), as the controller holds them.
    """
    if not isinstance(controller, AttitudeController):
        raise TypeError(f"controller must be an AttitudeController; found {type(controller).__name__}")
    c = controller
    g, go, gi, d = c.gains, c.outer_observer.gains, c.inner_observer.gains, c.differentiator
    if d.m != 3:
        raise DimensionError(f"the differentiator must have 3 channels; found {d.m}")
    P = np.zeros(N_CTRL_PARAMS)
    P[[_P_K1O, _P_K2O, _P_K1I, _P_K2I, _P_P]] = g.K1o, g.K2o, g.K1i, g.K2i, g.p
    P[_P_OBS_O:_P_OBS_O + 4] = go.k1, go.k2, go.k3, go.k4
    P[_P_OBS_I:_P_OBS_I + 4] = gi.k1, gi.k2, gi.k3, gi.k4
    for name, obj in (("outer observer", c.outer_observer), ("inner observer", c.inner_observer),
                      ("differentiator", d)):
        if obj.dt != c.dt:
            raise ValueError(f"the {name} must sample at the controller's dt = {c.dt} s; found {obj.dt}")
    P[_P_DT] = c.dt
    P[_P_USE_OBS] = float(c.use_observers)
    P[_P_USE_INT] = float(c.use_integrators)
    P[_P_ORDER] = d.order
    P[_P_COSB] = c.cos_beta_min
    P[_P_G0:_P_G0 + 3] = d._g0              # the differentiator's own gains (same bits)
    P[_P_G1:_P_G1 + 3] = d._g1 if d.order == 2 else 0.0
    P[_P_GTOP:_P_GTOP + 3] = d._gtop
    P[_P_I:_P_I + 9] = c.I.ravel()
    P[_P_IINV:_P_IINV + 9] = c.I_inv.ravel()
    return P


def controller_state(controller):
    """Current states of an :class:`AttitudeController` as a flat array.

    Parameters
    ----------
    controller : AttitudeController

    Returns
    -------
    state : ndarray, shape (N_CTRL_STATE,)
        ``x2o`` (rad/s), ``x2i`` (rad/s^2), ``z1, z2`` of (22) and (24),
        the differentiator states, and three flags (1 once the observers /
        differentiator have been initialised at their first sample).
    """
    c = controller
    S = np.zeros(N_CTRL_STATE)
    S[_S_X2O:_S_X2O + 3] = c.x2o
    S[_S_X2I:_S_X2I + 3] = c.x2i
    for obs, z1, z2, flag in ((c.outer_observer, _S_Z1O, _S_Z2O, _S_INIT_O),
                              (c.inner_observer, _S_Z1I, _S_Z2I, _S_INIT_I)):
        S[z2:z2 + 3] = obs.z2
        if obs.z1 is not None:
            S[z1:z1 + 3] = obs.z1
            S[flag] = 1.0
    d = c.differentiator
    if d.z is not None:
        S[_S_DZ:_S_DZ + 3 * (d.order + 1)] = d.z.ravel()
        S[_S_INIT_D] = 1.0
    return S


# ----------------------------------------------------------------- numba controller twin
@njit(cache=True, inline="always")
def _pow3(x0, x1, x2, a):
    """:func:`rlv_igc.sosm.pow_vec` on a 3-vector, same arithmetic: ``||x||^(a-1) x``."""
    m = max(abs(x0), abs(x1), abs(x2))
    if m == 0.0:
        return 0.0, 0.0, 0.0
    y0 = x0 / m
    y1 = x1 / m
    y2 = x2 / m
    ny = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
    scale = (m ** a) * (ny ** a) / ny
    return y0 * scale, y1 * scale, y2 * scale


@njit(cache=True, inline="always")
def _sign(v):
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return 0.0


@njit(cache=True)
def _solve3(A, b, a, x):
    """``x = A^-1 b`` for 3x3 ``A`` by LU with partial pivoting (LAPACK getf2/getrs order).

    ``a`` (3, 3) and ``x`` (3,) are work/output arrays (no allocation).
    """
    for i in range(3):
        x[i] = b[i]
        for c in range(3):
            a[i, c] = A[i, c]
    for j in range(3):
        piv = j
        big = abs(a[j, j])
        for i in range(j + 1, 3):
            if abs(a[i, j]) > big:
                big = abs(a[i, j])
                piv = i
        if piv != j:
            for c in range(3):
                tmp = a[j, c]
                a[j, c] = a[piv, c]
                a[piv, c] = tmp
            tmp = x[j]
            x[j] = x[piv]
            x[piv] = tmp
        r = 1.0 / a[j, j]
        for i in range(j + 1, 3):
            a[i, j] *= r
            for c in range(j + 1, 3):
                a[i, c] -= a[i, j] * a[j, c]
    for i in range(3):              # L y = P b (unit lower)
        for c in range(i):
            x[i] -= a[i, c] * x[c]
    for i in range(2, -1, -1):      # U x = y
        for c in range(i + 1, 3):
            x[i] -= a[i, c] * x[c]
        x[i] /= a[i, i]


@njit(cache=True, inline="always")
def _observer_update(P, S, kp, iz1, iz2, z1, z2, sg, phi, h):
    """One explicit-Euler step of observer (22)/(24) (:class:`rlv_igc.observers.DisturbanceObserver`)."""
    k1 = P[kp]
    k2 = P[kp + 1]
    k3 = P[kp + 2]
    k4 = P[kp + 3]
    e0 = z1[0] - sg[0]
    e1 = z1[1] - sg[1]
    e2 = z1[2] - sg[2]
    h0, h1, h2 = _pow3(e0, e1, e2, 0.5)
    u0, u1, u2 = _pow3(e0, e1, e2, 0.0)
    S[iz1] = z1[0] + h * (-k1 * h0 - k2 * e0 + z2[0] + phi[0])
    S[iz1 + 1] = z1[1] + h * (-k1 * h1 - k2 * e1 + z2[1] + phi[1])
    S[iz1 + 2] = z1[2] + h * (-k1 * h2 - k2 * e2 + z2[2] + phi[2])
    S[iz2] = z2[0] + h * (-k3 * u0 - k4 * e0)
    S[iz2 + 1] = z2[1] + h * (-k3 * u1 - k4 * e1)
    S[iz2 + 2] = z2[2] + h * (-k3 * u2 - k4 * e2)


#: Length of the controller's work array (scratch, no state).
N_CTRL_WORK = 96


@njit(cache=True)
def controller_step(P, S, Theta, omega, Theta_cmd, Theta_cmd_dot, M, diag):
    """One 5 ms sample of the controller, numba twin of :meth:`AttitudeController.step`.

    Parameters
    ----------
    P : ndarray, shape (N_CTRL_PARAMS,)
        :func:`controller_params`.
    S : ndarray, shape (N_CTRL_STATE,)
        :func:`controller_state`; advanced in place (only on success).
    Theta, omega : ndarray, shape (3,)
        Measured [alpha, beta, sigma] (rad) and [p, q, r] (rad/s).
    Theta_cmd, Theta_cmd_dot : ndarray, shape (3,)
        Command Theta* (rad) and its rate (rad/s).
    M : ndarray, shape (3,)
        Out: control moments of eq. (25), ft*lbf.
    diag : ndarray, shape (N_CTRL_DIAG,)
        Out: omega*, omega*_dot, sigma_o, sigma_i, dF1_hat, dF2_hat, x2o,
        x2i at this sample (before the states advance).

    Returns
    -------
    code : int
        ``STATUS_OK``, ``STATUS_NONFINITE`` (an input or ``M`` not finite)
        or ``STATUS_SINGULARITY`` (``|cos beta| < cos_beta_min``). On an
        error ``S`` is left unchanged.
    """
    W = np.empty(N_CTRL_WORK)
    return _controller_step(P, S, Theta, omega, Theta_cmd, Theta_cmd_dot, M, diag, W)


@njit(cache=True)
def _controller_step(P, S, Theta, omega, Theta_cmd, Theta_cmd_dot, M, diag, W):
    """:func:`controller_step` with a work array ``W`` (N_CTRL_WORK,): no allocation."""
    for i in range(3):
        if not (math.isfinite(Theta[i]) and math.isfinite(omega[i]) and math.isfinite(Theta_cmd[i])
                and math.isfinite(Theta_cmd_dot[i])):
            return STATUS_NONFINITE
    alpha = Theta[0]
    beta = Theta[1]
    cb = math.cos(beta)
    if abs(cb) < P[_P_COSB]:
        return STATUS_SINGULARITY
    p = P[_P_P]
    h = P[_P_DT]
    use_obs = P[_P_USE_OBS] != 0.0

    # ---- outer loop: eqs. (20), (22), (23)
    sa = math.sin(alpha)
    ca_ = math.cos(alpha)
    tb = math.tan(beta)
    R = W[0:9].reshape((3, 3))
    R[0, 0] = -ca_ * tb                     # eq. (19), package bank convention
    R[0, 1] = 1.0
    R[0, 2] = -sa * tb
    R[1, 0] = sa
    R[1, 1] = 0.0
    R[1, 2] = -ca_
    R[2, 0] = ca_ / cb
    R[2, 1] = 0.0
    R[2, 2] = sa / cb
    so = W[18:21]
    for i in range(3):
        so[i] = Theta[i] - Theta_cmd[i]
    init_o = S[_S_INIT_O] != 0.0
    z1o = W[21:24]
    z2o = W[24:27]
    for i in range(3):
        z1o[i] = S[_S_Z1O + i] if init_o else so[i]     # observer reset at its first sample
        z2o[i] = S[_S_Z2O + i] if init_o else 0.0
    dF1 = W[27:30]
    for i in range(3):
        dF1[i] = z2o[i] if use_obs else 0.0
    q0, q1, q2 = _pow3(so[0], so[1], so[2], p)
    v = W[30:33]
    K1o = P[_P_K1O]
    v[0] = Theta_cmd_dot[0] - K1o * q0 + S[_S_X2O] - dF1[0]
    v[1] = Theta_cmd_dot[1] - K1o * q1 + S[_S_X2O + 1] - dF1[1]
    v[2] = Theta_cmd_dot[2] - K1o * q2 + S[_S_X2O + 2] - dF1[2]
    ws = W[63:66]
    _solve3(R, v, W[66:75].reshape((3, 3)), ws)         # eq. (23): omega* = R^-1 v

    # ---- omega*_dot: Levant differentiator (rlv_igc.differentiator)
    order = int(P[_P_ORDER])
    init_d = S[_S_INIT_D] != 0.0
    dz = W[9:18].reshape((3, 3))
    for r_ in range(3):
        for i in range(3):
            dz[r_, i] = S[_S_DZ + 3 * r_ + i] if init_d else 0.0
    if not init_d:
        for i in range(3):
            dz[0, i] = ws[i]
    wsd = W[33:36]
    for i in range(3):
        e0 = dz[0, i] - ws[i]
        g0 = P[_P_G0 + i]
        gtop = P[_P_GTOP + i]
        if order == 1:
            v0 = -g0 * math.sqrt(abs(e0)) * _sign(e0) + dz[1, i]
            dz[1, i] = dz[1, i] - h * gtop * _sign(dz[1, i] - v0)
            dz[0, i] = dz[0, i] + h * v0
        else:
            v0 = -g0 * np.cbrt(e0 * e0) * _sign(e0) + dz[1, i]
            e1 = dz[1, i] - v0
            v1 = -P[_P_G1 + i] * math.sqrt(abs(e1)) * _sign(e1) + dz[2, i]
            dz[2, i] = dz[2, i] - h * gtop * _sign(dz[2, i] - v1)
            dz[1, i] = dz[1, i] + h * v1
            dz[0, i] = dz[0, i] + h * v0
        wsd[i] = dz[1, i]

    # ---- inner loop: eqs. (21), (24), (25)
    si = W[36:39]
    for i in range(3):
        si[i] = omega[i] - ws[i]
    init_i = S[_S_INIT_I] != 0.0
    z1i = W[39:42]
    z2i = W[42:45]
    for i in range(3):
        z1i[i] = S[_S_Z1I + i] if init_i else si[i]
        z2i[i] = S[_S_Z2I + i] if init_i else 0.0
    dF2 = W[45:48]
    for i in range(3):
        dF2[i] = z2i[i] if use_obs else 0.0
    Iw = W[48:51]
    for i in range(3):
        Iw[i] = P[_P_I + 3 * i] * omega[0] + P[_P_I + 3 * i + 1] * omega[1] + P[_P_I + 3 * i + 2] * omega[2]
    c0 = -omega[2] * Iw[1] + omega[1] * Iw[2]           # Omega(omega) I omega
    c1 = omega[2] * Iw[0] - omega[0] * Iw[2]
    c2 = -omega[1] * Iw[0] + omega[0] * Iw[1]
    gyro = W[51:54]
    for i in range(3):
        gyro[i] = P[_P_IINV + 3 * i] * c0 + P[_P_IINV + 3 * i + 1] * c1 + P[_P_IINV + 3 * i + 2] * c2
    r0, r1, r2 = _pow3(si[0], si[1], si[2], p)
    K1i = P[_P_K1I]
    a = W[54:57]
    a[0] = gyro[0] + wsd[0] - K1i * r0 + S[_S_X2I] - dF2[0]
    a[1] = gyro[1] + wsd[1] - K1i * r1 + S[_S_X2I + 1] - dF2[1]
    a[2] = gyro[2] + wsd[2] - K1i * r2 + S[_S_X2I + 2] - dF2[2]
    for i in range(3):                                   # eq. (25): M = I a
        M[i] = P[_P_I + 3 * i] * a[0] + P[_P_I + 3 * i + 1] * a[1] + P[_P_I + 3 * i + 2] * a[2]
    for i in range(3):
        if not math.isfinite(M[i]):
            return STATUS_NONFINITE

    # ---- diagnostics at this sample
    for i in range(3):
        diag[i] = ws[i]
        diag[3 + i] = wsd[i]
        diag[6 + i] = so[i]
        diag[9 + i] = si[i]
        diag[12 + i] = dF1[i]
        diag[15 + i] = dF2[i]
        diag[18 + i] = S[_S_X2O + i]
        diag[21 + i] = S[_S_X2I + i]

    # ---- advance the states, explicit Euler (commit)
    phi_o = W[57:60]                                  # R omega - Theta*_dot, eq. (22)
    for i in range(3):
        phi_o[i] = (R[i, 0] * omega[0] + R[i, 1] * omega[1] + R[i, 2] * omega[2]) - Theta_cmd_dot[i]
    phi_i = W[60:63]                                  # -gyro - omega*_dot + I^-1 M, eq. (24)
    for i in range(3):
        iM = P[_P_IINV + 3 * i] * M[0] + P[_P_IINV + 3 * i + 1] * M[1] + P[_P_IINV + 3 * i + 2] * M[2]
        phi_i[i] = -gyro[i] - wsd[i] + iM
    _observer_update(P, S, _P_OBS_O, _S_Z1O, _S_Z2O, z1o, z2o, so, phi_o, h)   # eq. (22)
    _observer_update(P, S, _P_OBS_I, _S_Z1I, _S_Z2I, z1i, z2i, si, phi_i, h)   # eq. (24)
    if P[_P_USE_INT] != 0.0:
        e = 2.0 * p - 1.0
        f0, f1, f2 = _pow3(so[0], so[1], so[2], e)
        c = h * P[_P_K2O] * p
        S[_S_X2O] = S[_S_X2O] - c * f0                   # eq. (23)
        S[_S_X2O + 1] = S[_S_X2O + 1] - c * f1
        S[_S_X2O + 2] = S[_S_X2O + 2] - c * f2
        f0, f1, f2 = _pow3(si[0], si[1], si[2], e)
        c = h * P[_P_K2I] * p
        S[_S_X2I] = S[_S_X2I] - c * f0                   # eq. (25)
        S[_S_X2I + 1] = S[_S_X2I + 1] - c * f1
        S[_S_X2I + 2] = S[_S_X2I + 2] - c * f2
    for r_ in range(3):
        for i in range(3):
            S[_S_DZ + 3 * r_ + i] = dz[r_, i]
    S[_S_INIT_O] = 1.0
    S[_S_INIT_I] = 1.0
    S[_S_INIT_D] = 1.0
    return STATUS_OK


# ----------------------------------------------------------------- C calls from numba
_DBL = ir.DoubleType()
_DP = _DBL.as_pointer()
_I32 = ir.IntType(32)


def _data(context, builder, aty, val):
    return context.make_array(aty)(context, builder, val).data


@intrinsic
def _c_rk4(typingctx, addr, x, delta, t, p, out):
    """Call ``int rk4(double* x, double* delta, double t, double* p, double* out)`` at ``addr``."""
    sig = types.int32(types.int64, x, delta, types.float64, p, out)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32, [_DP, _DP, _DBL, _DP, _DP])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = signature.args
        return builder.call(fn, [_data(context, builder, a[1], args[1]), _data(context, builder, a[2], args[2]),
                                 args[3], _data(context, builder, a[4], args[4]),
                                 _data(context, builder, a[5], args[5])])
    return sig, codegen


@intrinsic
def _c_rk4j(typingctx, addr, x, delta, m, t, p, out):
    """Call ``int rk4j(double* x, double* delta, double* m_rcs, double t, double* p, double* out)``.
    """
    sig = types.int32(types.int64, x, delta, m, types.float64, p, out)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32, [_DP, _DP, _DP, _DBL, _DP, _DP])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = signature.args
        return builder.call(fn, [_data(context, builder, a[1], args[1]),
                                 _data(context, builder, a[2], args[2]),
                                 _data(context, builder, a[3], args[3]), args[4],
                                 _data(context, builder, a[5], args[5]),
                                 _data(context, builder, a[6], args[6])])
    return sig, codegen


@intrinsic
def _c_air(typingctx, addr, x, out):
    """Call ``int air(double* x, double* out)`` at ``addr`` (the jets' qbar and Mach)."""
    sig = types.int32(types.int64, x, out)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32, [_DP, _DP])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = signature.args
        return builder.call(fn, [_data(context, builder, a[i], args[i]) for i in (1, 2)])
    return sig, codegen


@intrinsic
def _c_alloc(typingctx, addr, x, M0, B):
    """Call ``int alloc(double* x, double* M0, double* B)`` at ``addr``."""
    sig = types.int32(types.int64, x, M0, B)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32, [_DP, _DP, _DP])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = signature.args
        return builder.call(fn, [_data(context, builder, a[i], args[i]) for i in (1, 2, 3)])
    return sig, codegen


@intrinsic
def _c_act(typingctx, addr, a, u, q, a_next, stages, peak):
    """Call ``int act(double* a, double* u, double* q, double* a_next, double* stages, double* peak)``.
    """
    sig = types.int32(types.int64, a, u, q, a_next, stages, peak)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32, [_DP] * 6)
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a_ = signature.args
        return builder.call(fn, [_data(context, builder, a_[i], args[i]) for i in range(1, 7)])
    return sig, codegen


@intrinsic
def _c_path(typingctx, addr, x, p, out):
    """Call ``int path(double* x, double* p, double* out)`` at ``addr``."""
    sig = types.int32(types.int64, x, p, out)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32, [_DP, _DP, _DP])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = signature.args
        return builder.call(fn, [_data(context, builder, a[i], args[i]) for i in (1, 2, 3)])
    return sig, codegen


# ----------------------------------------------------------------- allocation fast path
#: Smallest Cholesky pivot of ``A H^-1 A^T`` (relative to its trace; ``||A||_F = 1``)
#: for the closed-form interior solution; below it the active set decides.
_INTERIOR_PIVOT_TOL = 1e-8


@njit(cache=True)
def _interior_allocation(A, b, H, hvec, lo, hi, x):
    """Closed-form solution of the reduced (34) when no bound is active.

    On the reduced, scaled problem of :func:`rlv_igc.allocation.active_set.reduce_problem`
    (``min x'Hx/2 + h'x`` over the minimisers of ``||A x - b||`` in the box):
    if ``A`` has full row rank, stage 1 attains ``A x = b`` and the stage-2
    optimum without the box is
    ``x* = H^-1 A^T (A H^-1 A^T)^-1 (b + A H^-1 h) - H^-1 h``.
    When ``x*`` lies strictly inside the box it solves (34) (feasible and
    optimal for a relaxation), which is the common, unsaturated case of
    the 5 ms loop. Writes ``x`` and returns True then; returns False
    (``x`` untouched) otherwise, and the active set
    (:func:`rlv_igc.allocation.active_set.sls_solve`) takes over.
    """
    r, n = A.shape
    if n < r:
        return False
    L = _cholesky(H)
    Y = _chol_solve(L, np.ascontiguousarray(A.T))             # H^-1 A^T, (n, r)
    g = np.empty((n, 1))
    for j in range(n):
        g[j, 0] = hvec[j]
    g = _chol_solve(L, g)                                      # H^-1 h
    G = np.zeros((r, r))
    rhs = np.empty(r)
    for i in range(r):
        acc = b[i]
        for j in range(n):
            acc += A[i, j] * g[j, 0]
        rhs[i] = acc
        for c in range(r):
            acc = 0.0
            for j in range(n):
                acc += A[i, j] * Y[j, c]
            G[i, c] = acc
    tr = 0.0
    for i in range(r):
        tr += G[i, i]
    Lg = np.zeros((r, r))                                      # Cholesky of G with a rank test
    for j in range(r):
        d = G[j, j]
        for k in range(j):
            d -= Lg[j, k] * Lg[j, k]
        if not d > _INTERIOR_PIVOT_TOL * tr:
            return False
        Lg[j, j] = math.sqrt(d)
        for i in range(j + 1, r):
            acc = G[i, j]
            for k in range(j):
                acc -= Lg[i, k] * Lg[j, k]
            Lg[i, j] = acc / Lg[j, j]
    mu = _chol_solve(Lg, rhs.reshape(r, 1))
    xs = np.empty(n)
    for j in range(n):
        acc = -g[j, 0]
        for c in range(r):
            acc += Y[j, c] * mu[c, 0]
        if not (lo[j] < acc < hi[j]):
            return False
        xs[j] = acc
    x[:] = xs
    return True


@njit(cache=True)
def _interior_allocation_full(B, m, Winv, lo, hi, Y, delta):
    """Allocation-free :func:`_interior_allocation` on the full problem (no failed/stuck surfaces).

    ``delta* = W^-1 B^T (B W^-1 B^T)^-1 m`` (``W = W_delta``), the stage-2
    optimum of (34) when ``B`` (3, k) has full row rank; accepted (True,
    ``delta`` written) only strictly inside the box. ``Y`` is (k, 3) scratch.
    """
    k = B.shape[1]
    for j in range(k):                     # Y = W^-1 B^T
        for c in range(3):
            acc = 0.0
            for q in range(k):
                acc += Winv[j, q] * B[c, q]
            Y[j, c] = acc
    g00 = g01 = g02 = g11 = g12 = g22 = 0.0
    for j in range(k):                     # G = B Y (SPD for full rank)
        g00 += B[0, j] * Y[j, 0]
        g01 += B[0, j] * Y[j, 1]
        g02 += B[0, j] * Y[j, 2]
        g11 += B[1, j] * Y[j, 1]
        g12 += B[1, j] * Y[j, 2]
        g22 += B[2, j] * Y[j, 2]
    tol = _INTERIOR_PIVOT_TOL * (g00 + g11 + g22)
    if not g00 > tol:                      # Cholesky G = L L^T with a rank test
        return False
    l00 = math.sqrt(g00)
    l10 = g01 / l00
    l20 = g02 / l00
    d1 = g11 - l10 * l10
    if not d1 > tol:
        return False
    l11 = math.sqrt(d1)
    l21 = (g12 - l20 * l10) / l11
    d2 = g22 - l20 * l20 - l21 * l21
    if not d2 > tol:
        return False
    l22 = math.sqrt(d2)
    y0 = m[0] / l00                        # G mu = m
    y1 = (m[1] - l10 * y0) / l11
    y2 = (m[2] - l20 * y0 - l21 * y1) / l22
    mu2 = y2 / l22
    mu1 = (y1 - l21 * mu2) / l11
    mu0 = (y0 - l10 * mu1 - l20 * mu2) / l00
    for j in range(k):
        v = Y[j, 0] * mu0 + Y[j, 1] * mu1 + Y[j, 2] * mu2
        if not (lo[j] < v < hi[j]):
            return False
    for j in range(k):
        delta[j] = Y[j, 0] * mu0 + Y[j, 1] * mu1 + Y[j, 2] * mu2
    return True


@njit(cache=True)
def _solve_reduced(B, mvec, W, Lt, free, fixed_val, A, b, lo_f, hi_f, H, hvec, s, xw, wsf, imax):
    """The reduced problem of (34), warm-started at ``xw``/``wsf``: the interior closed form, or
    the active set (``sls_solve``), then the full solution and its attainment code.

    One step shared by the surfaces-only and the jets' allocation; ``wsf`` is updated in place.
    Returns ``(alloc code, iterations, solution, residual)``: code 0 attained, 1 not attained,
    2 no authority (``s == 0``), 3 the active set did not converge.
    """
    nf = free.shape[0]
    acode = 0
    it = 0
    if nf > 0 and _interior_allocation(A, b, H, hvec, lo_f, hi_f, xw):
        for j in range(nf):               # interior: no bound in the working set
            wsf[j] = 0
    elif nf > 0:
        sc, it1, it2 = sls_solve(A, b, lo_f, hi_f, H, hvec, xw, wsf, imax, _RANK_TOL, _LAM_TOL)
        it = it1 + it2
        if sc != STATUS_OPTIMAL:
            acode = 3
    d_, residual, cost, bound = finish_allocation(B, mvec, W, Lt, free, fixed_val, xw, lo_f, hi_f)
    if acode == 0:
        if s == 0.0:
            acode = 2
        elif residual / s <= ATTAIN_RTOL * bound:   # as two_stage._finish: no overflow
            acode = 0
        else:
            acode = 1
    return acode, it, d_, residual


@njit(cache=True)
def _allocate_with_jets(B, mvec, lo_k, hi_k, W_delta, Lt, fixed, fixed_val, alloc_delta, alloc_ws,
                        jets, on, jet_u, jet_ws, imax, delta, u, wsf_full, jws):
    """(34) over ``[delta; u]`` with a column ``T_i e_i`` per jet axis below its hand-over.

    The compiled twin of :func:`rlv_igc.allocation.augment_with_jets` and
    :func:`~rlv_igc.allocation.allocate_active_set` (beyond the paper): the
    surfaces' box ``lo_k, hi_k`` (rate box included), the throttles in
    [-1, 1], the weight ``blockdiag(W_delta, diag(w_on))``; warm-started from
    the last deflections and throttles. Writes ``delta`` (8), ``u`` (3, 0 for
    the axes handed over), the active sets ``wsf_full`` (8) and ``jws`` (3);
    returns ``(alloc code, iterations, residual)``.
    """
    n_on = 0
    for i in range(3):
        if on[i]:
            n_on += 1
    k = N_DELTA + n_on
    Ba = np.zeros((3, k))
    lo_a = np.empty(k)
    hi_a = np.empty(k)
    Wa = np.zeros((k, k))
    fx = np.zeros(k, dtype=np.bool_)
    fv = np.zeros(k)
    axis = np.empty(n_on, dtype=np.int64)
    for j in range(N_DELTA):
        for i in range(3):
            Ba[i, j] = B[i, j]
        lo_a[j] = lo_k[j]
        hi_a[j] = hi_k[j]
        fx[j] = fixed[j]
        fv[j] = fixed_val[j]
        for q in range(N_DELTA):
            Wa[j, q] = W_delta[j, q]
    c = N_DELTA
    for i in range(3):
        if on[i]:
            Ba[i, c] = jets[i]              # diag(T): ft*lbf per unit throttle
            lo_a[c] = -1.0
            hi_a[c] = 1.0
            Wa[c, c] = jets[9 + i]          # the jets' stage-2 weight
            axis[c - N_DELTA] = i
            c += 1
    free, A, b, lo_f, hi_f, H, hvec, s = reduce_problem(Ba, mvec, lo_a, hi_a, Wa, Lt, fx, fv)
    nf = free.shape[0]
    xw = np.empty(nf)
    wsf = np.empty(nf, dtype=np.int8)
    for j in range(nf):
        f = free[j]
        if f < N_DELTA:
            xw[j] = alloc_delta[f]
            a_ = alloc_ws[f]
        else:
            xw[j] = min(1.0, max(-1.0, jet_u[axis[f - N_DELTA]]))
            a_ = jet_ws[axis[f - N_DELTA]]
        wsf[j] = 1 if a_ > 0 else (-1 if a_ < 0 else 0)
    acode, it, d_, residual = _solve_reduced(Ba, mvec, Wa, Lt, free, fv, A, b, lo_f, hi_f, H, hvec,
                                             s, xw, wsf, imax)
    for j in range(N_DELTA):
        delta[j] = d_[j]
        wsf_full[j] = 0
    for i in range(3):
        u[i] = 0.0
        jws[i] = 0
    for j in range(n_on):
        u[axis[j]] = d_[N_DELTA + j]
    for j in range(nf):
        f = free[j]
        w_ = 1 if wsf[j] > 0 else (-1 if wsf[j] < 0 else 0)
        if f < N_DELTA:
            wsf_full[f] = w_
        else:
            jws[axis[f - N_DELTA]] = w_
    return acode, it, residual


# ----------------------------------------------------------------- the kernel
@njit(cache=True)
def run_samples(fn, x, k0, dt, params, P, S, Theta_cmd, Theta_cmd_dot,
                lower, upper, W_delta, Winv, Lt, fixed, fixed_val, alloc_delta, alloc_ws, imax,
                h_min, rec, k_cmd, act_q, act_state, rate, prev_cmd, x_err, jets, jets_truth,
                jet_u, jet_ws):
    """Run ``N`` consecutive 5 ms samples of the closed loop (compiled).

    Parameters
    ----------
    fn : ndarray of int64, shape (5,) or (8,)
        Addresses of the compiled ``rk4``, ``alloc``, ``path``, ``act`` and
        ``rk4s`` functions (:attr:`rlv_igc.simulation.codegen.CompiledPlant.addresses`),
        with jets also ``rk4j``, ``rk4sj``, ``air``.
    x : ndarray, shape (12,)
        Truth state at ``t = k0 dt``; advanced in place.
    k0 : int
        Global index of the first sample (``t_k = (k0 + k) dt``).
    dt : float
        Sample period, s (the plant's RK4 step).
    params : ndarray, shape (n_p,)
        The truth parameters ``p`` (:func:`rlv_igc.simulation.codegen.truth_parameters`:
        disturbance factor and phases, inertia, dispersion), passed to
        ``rk4`` and ``path``.
    P, S : ndarray
        Controller parameters and state (:func:`controller_params`,
        :func:`controller_state`); ``S`` advanced in place.
    Theta_cmd, Theta_cmd_dot : ndarray, shape (N, 3)
        Commands on the sample grid, rad and rad/s.
    lower, upper : ndarray, shape (8,)
        Deflection limits (31), rad.
    W_delta, Winv : ndarray, shape (8, 8)
        Control weight of (34) and its inverse.
    Lt : ndarray, shape (3, 3)
        ``L^T`` of ``W_M = L L^T``.
    fixed : ndarray of bool, shape (8,); fixed_val : ndarray, shape (8,)
        Failed (0 rad) or stuck surfaces and their angles, rad.
    alloc_delta : ndarray, shape (8,); alloc_ws : ndarray of int8, shape (8,)
        Warm start (last deflections and active set); updated in place.
    imax : int
        Allocator iteration limit.
    h_min : float
        Stop after the first step that ends below this altitude, ft.
    rec : ndarray, shape (>= N, N_RECORD)
        Record rows, written at every sample (layout :data:`RECORD_FIELDS`).
    k_cmd : ndarray, shape (3,)
        ``k`` of eq. (13), 1/s.
    act_q : ndarray, shape (N_ACT_PARAMS,) or (0,)
        The truth's actuator parameters
        (:func:`rlv_igc.dynamics.actuators.actuator_parameters`); empty for
        ideal surfaces (``delta`` held over the sample, ``rk4``).
    act_state : ndarray, shape (N_ACT_STATE,)
        Actuator positions and rates; NaN: at rest at the first allocation.
        Advanced in place.
    rate : ndarray, shape (8,)
        The allocator's rate limits, rad/s (``inf``: no rate box).
    prev_cmd : ndarray, shape (8,)
        The previous sample's allocated deflections, rad (NaN: none);
        updated in place.
    x_err : ndarray, shape (N, 12) or (0, 12)
        Navigation error of each sample: the controller and the allocator
        see ``x + x_err[k]`` (the navigated state), the truth flies ``x``;
        empty: they see the truth.
    jets : ndarray, shape (12,) or (0,)
        The nominal's reaction-control jets (beyond the paper,
        :mod:`rlv_igc.vehicle.rcs`): torque limits (ft*lbf), q̄ hand-overs
        (lbf/ft^2), Mach hand-overs, weights, 3 each; empty: no jets.
    jets_truth : ndarray, shape (3,) or (0,)
        The flown jets' torque limits, ft*lbf (the torque ``T u`` on the truth).
    jet_u : ndarray, shape (3,); jet_ws : ndarray of int8, shape (3,)
        The jets' last throttles and active set (warm start); updated in place.

    Returns
    -------
    status : int
        ``STATUS_OK`` or the reason of the stop.
    n_done : int
        Samples completed; ``x``, ``S``, the actuators and the warm start are those at
        ``t = (k0 + n_done) dt``. Rows ``[0, n_done)`` are complete; after
        an error, row ``n_done`` holds what was computed before it.
    """
    N = Theta_cmd.shape[0]
    M_cmd = np.empty(3)
    diag = np.empty(N_CTRL_DIAG)
    Theta = np.empty(3)
    omega = np.empty(3)
    tc = np.empty(3)
    tcd = np.empty(3)
    M0 = np.empty(3)
    Bcm = np.empty(3 * N_DELTA)
    B = np.empty((3, N_DELTA))
    mvec = np.empty(3)
    pq = np.empty(3)
    xn = np.empty(N_STATE)
    S_save = np.empty(S.shape[0])
    Wc = np.empty(N_CTRL_WORK)
    Y = np.empty((N_DELTA, 3))
    delta = np.empty(N_DELTA)
    wsf_full = np.zeros(N_DELTA, dtype=np.int8)
    lo_k = np.empty(N_DELTA)
    hi_k = np.empty(N_DELTA)
    act_on = act_q.shape[0] > 0
    a_next = np.empty(N_ACT_STATE)
    a_cur = np.empty(N_ACT_STATE)
    stages = np.empty(3 * N_DELTA)
    peak = np.empty(N_DELTA)
    xm = np.empty(N_STATE)              # the state the flight software sees
    err_on = x_err.shape[0] > 0
    jets_on = jets.shape[0] > 0
    air = np.empty(2)
    on = np.zeros(3, dtype=np.bool_)
    u = np.zeros(3)
    jws = np.zeros(3, dtype=np.int8)
    m_rcs = np.zeros(3)
    nfix = 0
    for j in range(N_DELTA):
        if fixed[j]:
            nfix += 1
    for k in range(N):
        t = (k0 + k) * dt
        row = rec[k]
        row[_C_T] = t
        for i in range(N_STATE):
            row[_C_X + i] = x[i]
            xm[i] = x[i] + x_err[k, i] if err_on else x[i]
        for i in range(3):
            Theta[i] = xm[6 + i]
            omega[i] = xm[9 + i]
            tc[i] = Theta_cmd[k, i]
            # eq. (13) (errata C2): Theta*_dot = u* + k (Theta_des - Theta); k = 0 gives u* alone
            tcd[i] = Theta_cmd_dot[k, i] + k_cmd[i] * (tc[i] - Theta[i])
            row[_C_TC + i] = tc[i]
            row[_C_TCD + i] = tcd[i]
        # ---- controller, eqs. (22)-(25)
        S_save[:] = S
        code = _controller_step(P, S, Theta, omega, tc, tcd, M_cmd, diag, Wc)
        if code != STATUS_OK:
            return code, k
        for i in range(N_CTRL_DIAG):
            row[_C_DIAG + i] = diag[i]
        for i in range(3):
            row[_C_MCMD + i] = M_cmd[i]
        # ---- allocation (33)-(34) with the nominal vehicle at this flight condition,
        # in the limits (31) within rate * dt of the last deflections (ideal: the limits)
        rate_box(lower, upper, prev_cmd, rate, dt, lo_k, hi_k)
        bound_full = 0.0
        for j in range(N_DELTA):
            bound_full = max(bound_full, abs(lo_k[j]), abs(hi_k[j]))
        _c_alloc(fn[1], xm, M0, Bcm)          # the nominal vehicle at the navigated state
        for i in range(3):
            for j in range(N_DELTA):
                B[i, j] = Bcm[i + 3 * j]
            mvec[i] = M_cmd[i] - M0[i]
        acode = 0
        it = 0
        nf = N_DELTA
        n_on = 0
        if jets_on:                              # the jets below their hand-over (beyond the paper)
            _c_air(fn[7], xm, air)               # the nominal's qbar, Mach at the navigated state
            for i in range(3):
                on[i] = air[0] < jets[3 + i] and air[1] > jets[6 + i]
                if on[i]:
                    n_on += 1
        for i in range(3):
            u[i] = 0.0
        if n_on > 0:
            acode, it, residual = _allocate_with_jets(B, mvec, lo_k, hi_k, W_delta, Lt, fixed,
                                                      fixed_val, alloc_delta, alloc_ws, jets, on,
                                                      jet_u, jet_ws, imax, delta, u, wsf_full, jws)
        elif nfix == 0 and _interior_allocation_full(B, mvec, Winv, lo_k, hi_k, Y, delta):
            # unsaturated, no failures: the closed form of (34), no bound active
            residual = 0.0
            for i in range(3):
                acc = 0.0
                for q in range(3):
                    e = -mvec[q]
                    for j in range(N_DELTA):
                        e += B[q, j] * delta[j]
                    acc += Lt[i, q] * e
                residual += acc * acc
            residual = math.sqrt(residual)
            s = 0.0
            for i in range(3):
                for j in range(N_DELTA):
                    acc = 0.0
                    for q in range(3):
                        acc += Lt[i, q] * B[q, j]
                    s += acc * acc
            s = math.sqrt(s)
            for j in range(N_DELTA):
                wsf_full[j] = 0
            if not residual <= ATTAIN_RTOL * s * bound_full:
                acode = 1
        else:
            free, A, b, lo_f, hi_f, H, hvec, s = reduce_problem(B, mvec, lo_k, hi_k, W_delta, Lt, fixed,
                                                                fixed_val)
            nf = free.shape[0]
            xw = np.empty(nf)
            wsf = np.empty(nf, dtype=np.int8)
            for j in range(nf):
                xw[j] = alloc_delta[free[j]]
                a_ = alloc_ws[free[j]]
                wsf[j] = 1 if a_ > 0 else (-1 if a_ < 0 else 0)
            acode, it, d_, residual = _solve_reduced(B, mvec, W_delta, Lt, free, fixed_val, A, b,
                                                     lo_f, hi_f, H, hvec, s, xw, wsf, imax)
            delta[:] = d_
            for j in range(N_DELTA):
                wsf_full[j] = 0
            for j in range(nf):
                wsf_full[free[j]] = 1 if wsf[j] > 0 else (-1 if wsf[j] < 0 else 0)
        row[_C_AST] = acode
        row[_C_AST + 1] = it
        row[_C_AST + 2] = residual
        for j in range(N_DELTA):
            row[_C_DCMD + j] = delta[j]
            row[_C_DELTA + j] = delta[j]
            # ideal surfaces: the jump from the last sample over dt (0 at the first sample)
            row[_C_DRATE + j] = 0.0 if math.isnan(prev_cmd[j]) else abs(delta[j] - prev_cmd[j]) / dt
        for i in range(3):                       # achieved moment M = M0 + B delta, eq. (33)
            acc = M0[i]
            for j in range(N_DELTA):
                acc += B[i, j] * delta[j]
            if n_on > 0:                         # + the jets' T u, and their torque on the truth
                acc += jets[i] * u[i]
                m_rcs[i] = jets_truth[i] * u[i]
            else:
                m_rcs[i] = 0.0
            row[_C_M + i] = acc
            row[_C_MRCS + i] = m_rcs[i]
        if acode >= 2:
            S[:] = S_save
            return STATUS_ALLOCATION, k
        # ---- path quantities at t_k (truth vehicle)
        _c_path(fn[2], x, params, pq)
        for i in range(3):
            row[_C_PATH + i] = pq[i]
        # ---- truth: RK4 over [t_k, t_k + dt], delta held (ideal) or the actuators' positions
        # at the stage times
        if act_on:
            for i in range(N_ACT_STATE):
                a_cur[i] = act_state[i]
            if math.isnan(a_cur[0]):             # at rest at the first allocation
                for j in range(N_DELTA):
                    a_cur[j] = delta[j]
                    a_cur[N_DELTA + j] = 0.0
            _c_act(fn[3], a_cur, delta, act_q, a_next, stages, peak)
            for j in range(N_DELTA):
                row[_C_DELTA + j] = stages[j]
                row[_C_DRATE + j] = peak[j]
            if n_on > 0:
                _c_rk4j(fn[6], x, stages, m_rcs, t, params, xn)
            else:
                _c_rk4(fn[4], x, stages, t, params, xn)
        elif n_on > 0:
            _c_rk4j(fn[5], x, delta, m_rcs, t, params, xn)
        else:
            _c_rk4(fn[0], x, delta, t, params, xn)
        for i in range(N_STATE):
            if not math.isfinite(xn[i]):
                S[:] = S_save
                return STATUS_NONFINITE, k
        for j in range(N_DELTA):                 # commit the warm start
            alloc_delta[j] = delta[j]
            alloc_ws[j] = wsf_full[j]
            prev_cmd[j] = delta[j]
        for i in range(3):
            jet_u[i] = u[i]
            jet_ws[i] = jws[i] if n_on > 0 else 0
        if act_on:
            act_state[:] = a_next
        x[:] = xn
        if x[0] < h_min:
            return STATUS_H_MIN, k + 1
    return STATUS_OK, N


# ----------------------------------------------------------------- Python reference
class NumpyPlant:
    """The truth plant on numpy: RK4 on :func:`rlv_igc.dynamics.six_dof_rhs`.

    The readable reference of :mod:`rlv_igc.simulation.codegen`'s compiled plant.

    Parameters
    ----------
    nominal : Vehicle
        Vehicle of the allocator (eq. (33)).
    truth : Vehicle, optional
        Flown vehicle (default ``nominal``).
    inertia_true : array_like, shape (3, 3), optional
        Truth inertia, slug*ft^2 (default ``truth.inertia``).
    dt : float, optional
        RK4 step, s.
    disturbance_scale : float, optional
        Factor on :func:`rlv_igc.dynamics.control_oriented.paper_disturbance`.
    disturbance_phases : tuple of 2 floats, optional
        Its ``(phi1, phi2)``, rad (default 0, the paper's).
    """

    compiled = False

    def __init__(self, nominal, truth=None, inertia_true=None, dt=T_SAMPLE, disturbance_scale=1.0,
                 disturbance_phases=(0.0, 0.0)):
        self.nominal = nominal
        self.truth = nominal if truth is None else truth
        self.inertia_true = np.array(self.truth.inertia if inertia_true is None else inertia_true, dtype=float)
        self.dt = float(dt)
        self.disturbance_scale = float(disturbance_scale)
        self.disturbance_phases = tuple(float(p) for p in disturbance_phases)

    def _f(self, x, delta, t, m_rcs=None):
        dD = self.disturbance_scale * paper_disturbance(t, self.disturbance_phases)
        if m_rcs is not None:               # the jets' torque, added to eqs. (7)-(9)'s moment
            dD = dD + m_rcs
        return six_dof_rhs(x, delta, self.truth, moment_extra=dD, inertia=self.inertia_true)

    def rk4(self, x, delta, t, m_rcs=None):
        """Classical RK4 step from ``x`` at ``t`` (s), ``delta`` (rad) held.

        ``m_rcs`` (3,), optional: the reaction-control jets' body torque,
        ft*lbf, held over the step (beyond the paper; None: no jets).
        """
        dt = self.dt
        k1 = self._f(x, delta, t, m_rcs)
        k2 = self._f(x + dt / 2 * k1, delta, t + dt / 2, m_rcs)
        k3 = self._f(x + dt / 2 * k2, delta, t + dt / 2, m_rcs)
        k4 = self._f(x + dt * k3, delta, t + dt, m_rcs)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def rk4_stages(self, x, stages, t, m_rcs=None):
        """Classical RK4 step from ``x`` at ``t`` (s), the deflections at ``t``, ``t + dt/2``,
        ``t + dt``.

        ``stages`` (24,): the three deflection vectors (rad), e.g. the
        actuators' positions (:meth:`actuate`); ``m_rcs`` as in :meth:`rk4`.
        """
        dt = self.dt
        d0, d1, d2 = stages[:N_DELTA], stages[N_DELTA:2 * N_DELTA], stages[2 * N_DELTA:]
        k1 = self._f(x, d0, t, m_rcs)
        k2 = self._f(x + dt / 2 * k1, d1, t + dt / 2, m_rcs)
        k3 = self._f(x + dt / 2 * k2, d1, t + dt / 2, m_rcs)
        k4 = self._f(x + dt * k3, d2, t + dt, m_rcs)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def air_data(self, x):
        """``(qbar (lbf/ft^2), Mach)`` of the nominal vehicle at ``x``: the jets' hand-over test."""
        v = self.nominal
        h, V = float(x[0]), float(x[3])
        return 0.5 * v.atmosphere.density(h) * V**2, float(v.atmosphere.mach(h, V))

    def actuate(self, a, u, q):
        """One sample of the surface actuators (:func:`rlv_igc.dynamics.actuators.actuator_step`).

        Returns ``(a_next (16,), stages (24,), peak (8,))``: state, positions
        at the start, middle and end of the sample (rad), largest rates (rad/s).
        """
        return actuator_step(np.asarray(a, dtype=float), np.asarray(u, dtype=float),
                             np.asarray(q, dtype=float), self.dt)

    def alloc_terms(self, x):
        """``(M0, B)`` of eq. (33) for the nominal vehicle at ``x`` (ft*lbf, ft*lbf/rad)."""
        v = self.nominal
        h, V = float(x[0]), float(x[3])
        qbar = 0.5 * v.atmosphere.density(h) * V**2
        return v.moments.allocation_terms(qbar, v.S, float(x[6]), float(x[7]), np.asarray(x[9:12], dtype=float),
                                          V, v.atmosphere.mach(h, V))

    def path(self, x):
        """``[heat rate, qbar, load factor]`` of the truth vehicle at ``x``."""
        v = self.truth
        h, V, a = float(x[0]), float(x[3]), float(x[6])
        return np.array([heat_rate(h, V, a, v), dynamic_pressure(h, V, v), normal_load(h, V, a, v)], dtype=float)


def new_records(n):
    """Empty record rows for ``n`` samples, shape (n, N_RECORD), NaN-filled."""
    return np.full((int(n), N_RECORD), np.nan)


def record_views(rec):
    """Named views of record rows (:data:`RECORD_FIELDS`), no copies.

    Parameters
    ----------
    rec : ndarray, shape (n, N_RECORD)

    Returns
    -------
    dict of str to ndarray
        ``(n,)`` for width-1 fields, ``(n, w)`` otherwise.
    """
    out = {}
    for name, w in RECORD_FIELDS:
        sl = RECORD_SLICES[name]
        out[name] = rec[:, sl.start] if w == 1 else rec[:, sl]
    return out


def run_samples_reference(plant, controller, x, k0, Theta_cmd, Theta_cmd_dot, lower, upper,
                          W_delta=None, W_m=None, failed=None, stuck=None, warm_start=None,
                          h_min=-math.inf, rec=None, k_cmd=(0.0, 0.0, 0.0), max_iterations=MAX_ITERATIONS,
                          act_q=None, act_state=None, rate=None, prev_cmd=None, x_err=None,
                          rcs=None, rcs_truth=None):
    """The readable Python loop that :func:`run_samples` compiles (and, beyond it, the jets).

    Parameters
    ----------
    plant : NumpyPlant, CasadiPlant or CompiledPlant
        ``rk4(x, delta, t)``, ``alloc_terms(x)``, ``path(x)``; its ``dt``.
    controller : AttitudeController
        Stepped in place.
    x : ndarray, shape (12,)
        Truth state at ``t = k0 dt``; advanced in place.
    k0 : int
        Global index of the first sample.
    Theta_cmd, Theta_cmd_dot : array_like, shape (N, 3)
        Commands, rad and rad/s.
    lower, upper : array_like, shape (8,)
        Deflection limits, rad.
    W_delta, W_m, failed, stuck, max_iterations
        As in :func:`rlv_igc.allocation.allocate_active_set`.
    warm_start : AllocationResult, optional
        Previous allocation.
    h_min : float, optional
        Stop after a step that ends below this altitude, ft.
    rec : ndarray, shape (>= N, N_RECORD), optional
        Record rows (new ones if None).
    k_cmd : array_like, shape (3,), optional
        ``k`` of eq. (13), 1/s.
    act_q : ndarray, shape (N_ACT_PARAMS,), optional
        The truth's actuator parameters (None: ideal surfaces); the plant's
        ``actuate`` and ``rk4_stages`` fly them.
    act_state : ndarray, shape (N_ACT_STATE,), optional
        Actuator positions and rates (NaN: at rest at the first
        allocation); advanced in place. Required with ``act_q``.
    rate : ndarray, shape (8,), optional
        The allocator's rate limits, rad/s (None or all ``inf``: no rate box).
    prev_cmd : ndarray, shape (8,), optional
        The previous allocated deflections, rad (NaN: none); updated in
        place. Required with ``rate``.
    x_err : array_like, shape (N, 12), optional
        Navigation error of each sample: the controller and the allocator
        see ``x + x_err[k]``, the truth flies ``x`` (None: they see the truth).
    rcs : ReactionControl, optional
        The nominal vehicle's reaction-control jets (beyond the paper,
        :mod:`rlv_igc.vehicle.rcs`): three more effector columns of (34)
        below their hand-overs (:func:`rlv_igc.allocation.augment_with_jets`,
        q̄ and Mach from the plant's ``air_data`` at the navigated state);
        the plant's ``rk4``/``rk4_stages`` take their torque (``m_rcs``).
        None: the surfaces alone (the paper's problem, unchanged).
    rcs_truth : ReactionControl, optional
        The flown jets, whose ``torque`` of the allocated throttles acts
        on the truth (default ``rcs``).

    Returns
    -------
    status : int
    n_done : int
    rec : ndarray
    warm_start : AllocationResult or None
        The last successful allocation (with jets: of the augmented problem).

    Notes
    -----
    On an error the controller has already been stepped for the failing
    sample (unlike the kernel, which restores its state).
    """
    Tc = np.asarray(Theta_cmd, dtype=float)
    Tcd = np.asarray(Theta_cmd_dot, dtype=float)
    k_cmd = np.asarray(k_cmd, dtype=float)
    N = Tc.shape[0]
    rec = new_records(N) if rec is None else rec
    dt = plant.dt
    if act_q is not None and (act_state is None or np.shape(act_state) != (N_ACT_STATE,)):
        raise DimensionError(f"act_q needs act_state of shape ({N_ACT_STATE},); found "
                             f"{None if act_state is None else np.shape(act_state)}")
    rate_on = rate is not None and bool(np.isfinite(rate).any())
    if rate_on and (prev_cmd is None or np.shape(prev_cmd) != (N_DELTA,)):
        raise DimensionError(f"rate needs prev_cmd of shape ({N_DELTA},)")
    x_err = None if x_err is None else _check_x_err(x_err, N)
    for k in range(N):
        t = (k0 + k) * dt
        row = rec[k]
        row[_C_T] = t
        row[RECORD_SLICES["x"]] = x
        row[RECORD_SLICES["Theta_cmd"]] = Tc[k]
        xm = x if x_err is None else x + x_err[k]      # what the flight software sees
        tcd_k = Tcd[k] + k_cmd * (Tc[k] - xm[6:9])     # eq. (13), errata C2 (k = 0: u* alone)
        row[RECORD_SLICES["Theta_cmd_dot"]] = tcd_k
        try:
            M_cmd = controller.step(t, xm[6:9], xm[9:12], Tc[k], tcd_k)      # eqs. (22)-(25)
        except SingularityError:
            return STATUS_SINGULARITY, k, rec, warm_start
        except NonFiniteError:
            return STATUS_NONFINITE, k, rec, warm_start
        st = controller.state
        for name, val in (("omega_cmd", st.omega_star), ("omega_cmd_dot", st.omega_star_dot),
                          ("sigma_o", st.sigma_o), ("sigma_i", st.sigma_i), ("dF1_hat", st.dF1_hat),
                          ("dF2_hat", st.dF2_hat), ("x2o", st.x2o), ("x2i", st.x2i)):
            row[RECORD_SLICES[name]] = val
        row[RECORD_SLICES["M_cmd"]] = M_cmd
        M0, B = plant.alloc_terms(xm)                                          # eq. (33)
        rate_kw = {}
        if rate_on and not np.isnan(prev_cmd).any():                           # the rate box
            rate_kw = {"delta_prev": prev_cmd.copy(), "rate_limit": rate, "dt": dt}
        air = None if rcs is None else plant.air_data(xm)      # the nominal's qbar and Mach
        on = None if rcs is None else rcs.available(*air)      # the jets below their hand-over
        n_on = 0 if on is None else int(on.sum())
        if warm_start is not None and np.shape(warm_start.delta) != (N_DELTA + n_on,):
            warm_start = None                   # a jet axis handed over: a new problem size
        if n_on == 0:                           # the paper's problem (34), surfaces alone
            res = allocate_active_set(B, M_cmd - M0, lower, upper, W_delta, W_m, failed=failed,
                                      stuck=stuck, warm_start=warm_start,
                                      max_iterations=max_iterations, **rate_kw)     # eq. (34)
            delta, m_rcs, B_all = res.delta, None, B
        else:   # beyond the paper: (34) over [delta; u], a column per jet axis below its hand-over
            lo_s, hi_s = ((lower, upper) if not rate_kw else
                          rate_limited_box(lower, upper, rate_kw["delta_prev"], rate, dt))
            Bj, lo_j, hi_j = rcs.columns(*air)
            # the axes above their hand-over (box [0, 0]) are left out: the same optimum, and
            # with every axis handed over the problem is the surfaces' alone, bit for bit
            B_all, lo_a, hi_a, W_a = augment_with_jets(B, lo_s, hi_s, W_delta, Bj[:, on], lo_j[on],
                                                       hi_j[on], rcs.weight[on])
            res = allocate_active_set(B_all, M_cmd - M0, lo_a, hi_a, W_a, W_m, failed=failed,
                                      stuck=stuck, warm_start=warm_start,
                                      max_iterations=max_iterations)
            delta, u = res.delta[:N_DELTA], np.zeros(3)
            u[on] = res.delta[N_DELTA:]
            m_rcs = (rcs if rcs_truth is None else rcs_truth).torque(u)       # on the truth
        row[_C_AST] = _ALLOC_CODE[res.status]
        row[_C_AST + 1] = res.iterations
        row[_C_AST + 2] = res.residual
        row[RECORD_SLICES["delta_cmd"]] = delta
        row[RECORD_SLICES["delta"]] = delta
        row[RECORD_SLICES["delta_rate"]] = (                                   # ideal: jump / dt
            0.0 if prev_cmd is None or np.isnan(prev_cmd).any() else np.abs(delta - prev_cmd) / dt)
        row[RECORD_SLICES["M"]] = M0 + B_all @ res.delta
        row[RECORD_SLICES["M_rcs"]] = 0.0 if m_rcs is None else m_rcs
        if not res.success:
            return STATUS_ALLOCATION, k, rec, warm_start
        row[RECORD_SLICES["path"]] = plant.path(x)
        jets = {} if m_rcs is None else {"m_rcs": m_rcs}
        try:
            if act_q is None:
                xn = plant.rk4(x, delta, t, **jets)                            # delta held (ideal)
            else:
                a_cur = (initial_actuator_state(delta) if np.isnan(act_state[0])   # at rest at
                         else act_state.copy())                                  # the first sample
                a_next, stages, peak = plant.actuate(a_cur, delta, act_q)
                row[RECORD_SLICES["delta"]] = stages[:N_DELTA]
                row[RECORD_SLICES["delta_rate"]] = peak
                xn = plant.rk4_stages(x, stages, t, **jets)
        except (NonFiniteError, ValueError, ArithmeticError):
            return STATUS_NONFINITE, k, rec, warm_start
        if not np.all(np.isfinite(xn)):
            return STATUS_NONFINITE, k, rec, warm_start
        warm_start = res
        if prev_cmd is not None:
            prev_cmd[:] = delta
        if act_q is not None:
            act_state[:] = a_next
        x[:] = xn
        if x[0] < h_min:
            return STATUS_H_MIN, k + 1, rec, warm_start
    return STATUS_OK, N, rec, warm_start


# ----------------------------------------------------------------- the object a guidance loop holds
@dataclass
class IntervalResult:
    """Outcome of :meth:`ClosedLoopKernel.run` over one guidance interval.

    Attributes
    ----------
    status : int
        ``STATUS_OK`` or the stop reason (:data:`STATUS_NAMES`).
    n_done : int
        Samples completed.
    raw : ndarray, shape (N, N_RECORD)
        Record rows; rows ``[0, n_done)`` are complete.
    """

    status: int
    n_done: int
    raw: np.ndarray

    @property
    def ok(self):
        """True when every sample of the interval ran."""
        return self.status == STATUS_OK

    @property
    def reason(self):
        """Human-readable status."""
        return STATUS_NAMES[self.status]

    @property
    def records(self):
        """Named views of the completed rows (:func:`record_views`)."""
        return record_views(self.raw[:self.n_done])


def _limits(vehicle, lower, upper):
    lo = np.array(vehicle.delta_min if lower is None else lower, dtype=float)
    hi = np.array(vehicle.delta_max if upper is None else upper, dtype=float)
    for name, a in (("lower", lo), ("upper", hi)):
        if a.shape != (N_DELTA,):
            raise DimensionError(f"{name} must have shape ({N_DELTA},); found {a.shape}")
    return lo, hi


class ClosedLoopKernel:
    """The 5 ms loop of Fig. 1 with its states, run one guidance interval at a time.

    Parameters
    ----------
    nominal : Vehicle
        The controller's and allocator's vehicle.
    controller : AttitudeController
        Its gains and current states are taken over (copied for the
        ``"compiled"`` backend, stepped in place by the Python backends).
        Its inertia should be the nominal one.
    truth : Vehicle, optional
        The flown vehicle (default ``nominal``).
    inertia_true : array_like, shape (3, 3), optional
        Truth inertia (default ``truth.inertia``), slug*ft^2.
    disturbance_scale : float, optional
        Factor on Sect. 4's ``dD`` (default 1).
    disturbance_phases : tuple of 2 floats, optional
        ``(phi1, phi2)`` of ``dD``, rad (default 0, the paper's).
    lower, upper : array_like, shape (8,), optional
        Deflection limits, rad (default the nominal vehicle's, +-40 deg).
    W_delta : array_like, shape (8,) or (8, 8), optional
        Control weight of (34) (default I8, Sect. 4).
    W_m : array_like, shape (3,) or (3, 3), optional
        Moment weight of (34) (default I3).
    failed : sequence of int, optional
        Failed surfaces (held at 0 rad).
    stuck : dict of int to float, optional
        Stuck surfaces and their angles, rad.
    h_min : float, optional
        :meth:`run` stops after the first step ending below this altitude,
        ft (default -inf: never).
    command_gain : array_like, shape (3,), optional
        ``k`` of eq. (13) for ``[alpha, beta, sigma]``, 1/s: the attitude
        loop receives ``Theta*_dot = u* + k (Theta* - Theta)`` (errata C2;
        default 0: the plan's rates alone).
    rate_limited : bool, optional
        With a nominal vehicle that has actuators, allocate in the limits
        within ``rate * dt`` of the last deflections
        (:func:`rlv_igc.allocation.rate_limited_box`; default True). The
        truth's actuators (``truth.actuators``) fly either way; ideal
        surfaces (``actuators`` None) change nothing.
    backend : {"compiled", "casadi", "numpy"}, optional
        ``"compiled"`` (default): the numba kernel :func:`run_samples` with
        the C plant; ``"casadi"``: :func:`run_samples_reference` with the
        casadi Functions called from Python (also the fallback when no C
        compiler is found); ``"numpy"``: the reference with
        :class:`NumpyPlant`. A nominal vehicle with reaction-control jets
        (``nominal.rcs``, beyond the paper) flies them in every backend:
        the kernel's :func:`_allocate_with_jets` and the generated ``rk4j``,
        ``rk4sj``, ``air`` (:data:`rlv_igc.simulation.codegen.JET_FUNCTIONS`),
        or :func:`run_samples_reference`.
    verbose : bool, optional
        Print a line on stderr while compiling.

    Attributes
    ----------
    x : ndarray, shape (12,)
        Truth state at ``t = k dt``.
    k : int
        Global index of the next sample.
    plant : CompiledPlant, CasadiPlant or NumpyPlant

    Examples
    --------
    See the module docstring.
    """

    def __init__(self, nominal, controller, truth=None, inertia_true=None, *, disturbance_scale=1.0,
                 lower=None, upper=None, W_delta=None, W_m=None, failed=None, stuck=None,
                 h_min=-math.inf, command_gain=(0.0, 0.0, 0.0), backend="compiled", verbose=True,
                 disturbance_phases=(0.0, 0.0), rate_limited=True):
        if backend not in ("compiled", "casadi", "numpy"):
            raise ValueError(f"backend must be 'compiled', 'casadi' or 'numpy'; found {backend!r}")
        self._rcs, self._rcs_truth = _jets(nominal, nominal if truth is None else truth)
        self._jet_data = (_NO_ACT if self._rcs is None else np.concatenate(
            [self._rcs.torque_limit, self._rcs.qbar_handover, self._rcs.mach_handover,
             self._rcs.weight]))
        self._jets_truth = (_NO_ACT if self._rcs_truth is None
                            else np.array(self._rcs_truth.torque_limit, dtype=float))
        self._jet_u = np.zeros(3)
        self._jet_ws = np.zeros(3, dtype=np.int8)
        if not isinstance(controller, AttitudeController):
            raise TypeError(f"controller must be an AttitudeController; found {type(controller).__name__}")
        self.dt = controller.dt
        self.nominal = nominal
        self.lower, self.upper = _limits(nominal, lower, upper)
        self.W_delta, self.W_m, self.failed, self.stuck = W_delta, W_m, failed, stuck
        self.h_min = float(h_min)
        self.k_cmd = np.array(command_gain, dtype=float)
        if self.k_cmd.shape != (3,) or not np.all(np.isfinite(self.k_cmd)) or np.any(self.k_cmd < 0.0):
            raise ValueError(f"command_gain must be 3 finite numbers >= 0 (1/s); found {command_gain!r}")
        if backend == "numpy":
            self.plant = NumpyPlant(nominal, truth, inertia_true, self.dt, disturbance_scale, disturbance_phases)
        else:
            self.plant = build_plant(nominal, truth, inertia_true, self.dt, disturbance_scale,
                                     compile=(backend == "compiled"), verbose=verbose,
                                     disturbance_phases=disturbance_phases)
            if backend == "compiled" and not self.plant.compiled:
                warnings.warn("no C compiler: ClosedLoopKernel falls back to the 'casadi' backend",
                              RuntimeWarning, stacklevel=2)
                backend = "casadi"
        self.backend = backend
        self._plant_args = (disturbance_scale, tuple(disturbance_phases), verbose)
        self.controller = controller
        if backend == "compiled":
            # validated once here; the kernel sees plain arrays
            red = _alloc_arrays(nominal, self.lower, self.upper, W_delta, W_m, failed, stuck)
            self._Wd, self._Lt, self._fixed, self._fixed_val = red
            self._Winv = np.linalg.inv(self._Wd)
            self._P = controller_params(controller)
            self._S = controller_state(controller)
        self.x = None
        self.k = 0
        self._warm = None
        self._alloc_delta = np.zeros(N_DELTA)
        self._alloc_ws = np.zeros(N_DELTA, dtype=np.int8)
        # surface actuators (beyond the paper): the truth's dynamics, the nominal's rate limits
        self._act_q = actuator_parameters(nominal if truth is None else truth, self.dt)
        act = nominal.actuators
        self._rate = (np.array(act.rate_limit, dtype=float) if act is not None and rate_limited
                      else np.full(N_DELTA, np.inf))
        self._act_state = np.full(N_ACT_STATE, np.nan)
        self._prev_cmd = np.full(N_DELTA, np.nan)

    def reset(self, x0, k0=0):
        """Set the truth state at sample ``k0`` (``t = k0 dt``).

        Parameters
        ----------
        x0 : array_like, shape (12,)
            ``[h, lon, lat, V, gamma, chi, alpha, beta, sigma, p, q, r]``.
        k0 : int, optional
            Global sample index.
        """
        x0 = np.array(x0, dtype=float)
        if x0.shape != (N_STATE,):
            raise DimensionError(f"x0 must have shape ({N_STATE},); found {x0.shape}")
        if not np.all(np.isfinite(x0)):
            raise NonFiniteError(f"x0 must be finite; found {x0.tolist()}")
        self.x = x0
        self.k = int(k0)

    @property
    def actuator_state(self):
        """Actuator positions (rad) and rates (rad/s), shape (16,); NaN before the first sample."""
        return self._act_state.copy()

    @property
    def delta_prev(self):
        """The last allocated deflections (rad), shape (8,); NaN before the first sample."""
        return self._prev_cmd.copy()

    def load(self, x, k, controller_state=None, warm_start=None, actuator_state=None,
             delta_prev=None):
        """Set the whole loop state (compiled backend), e.g. to follow a reference.

        Parameters
        ----------
        x : array_like, shape (12,)
            Truth state at sample ``k``.
        k : int
            Global sample index.
        controller_state : array_like, shape (N_CTRL_STATE,), optional
            :func:`controller_state` layout (unchanged if None).
        warm_start : AllocationResult, optional
            The allocation whose deflections and active set start the next
            one (unchanged if None).
        actuator_state : array_like, shape (16,), optional
            Actuator positions and rates (:attr:`actuator_state`; unchanged if None).
        delta_prev : array_like, shape (8,), optional
            The last allocated deflections, rad (:attr:`delta_prev`; unchanged if None).
        """
        if self.backend != "compiled":
            raise RuntimeError("load() is for the 'compiled' backend; the Python backends keep their "
                               "state in the controller object")
        self.reset(x, k)
        if controller_state is not None:
            S = np.array(controller_state, dtype=float)
            if S.shape != (N_CTRL_STATE,):
                raise DimensionError(f"controller_state must have shape ({N_CTRL_STATE},); found {S.shape}")
            self._S[:] = S
        if warm_start is not None:
            if not isinstance(warm_start, AllocationResult):
                raise TypeError(f"warm_start must be an AllocationResult; found {type(warm_start).__name__}")
            self._alloc_delta[:] = warm_start.delta[:N_DELTA]      # with jets: the surfaces'
            self._alloc_ws[:] = np.sign(warm_start.active_set[:N_DELTA])
        for name, val, dst, n in (("actuator_state", actuator_state, self._act_state, N_ACT_STATE),
                                  ("delta_prev", delta_prev, self._prev_cmd, N_DELTA)):
            if val is not None:
                a = np.array(val, dtype=float)
                if a.shape != (n,):
                    raise DimensionError(f"{name} must have shape ({n},); found {a.shape}")
                dst[:] = a

    def set_fixed_surfaces(self, failed=None, stuck=None):
        """Tell the allocator of failed (0 rad) or stuck surfaces from the next sample on (an effector failure).

        Validated as the allocator would before anything changes (a bad
        index or angle raises and leaves the kernel as it was).

        Parameters
        ----------
        failed : sequence of int, optional
            Surfaces held at 0 rad.
        stuck : dict of int to float, optional
            Surfaces held at these angles, rad.
        """
        red = _alloc_arrays(self.nominal, self.lower, self.upper, self.W_delta, self.W_m, failed, stuck)
        self.failed, self.stuck = failed, stuck
        if self.backend == "compiled":
            self._fixed[:], self._fixed_val[:] = red[2], red[3]
            # the held surfaces start the next allocation where they are held
            self._alloc_delta[self._fixed] = self._fixed_val[self._fixed]
            self._alloc_ws[self._fixed] = 0
        else:
            self._warm = None

    def set_truth(self, truth, inertia_true=None):
        """Fly another truth vehicle from the next sample on (a scheduled truth change).

        The truth state, the controller's states and the allocator's warm
        start carry over; only the plant's vehicle (aero, atmosphere, moments)
        and inertia change. The new plant is built before anything changes.

        Parameters
        ----------
        truth : Vehicle
        inertia_true : array_like, shape (3, 3), optional
            Truth inertia, slug*ft^2 (default ``truth.inertia``).
        """
        scale, phases, verbose = self._plant_args
        if self.backend == "numpy":
            plant = NumpyPlant(self.nominal, truth, inertia_true, self.dt, scale, phases)
        else:
            plant = build_plant(self.nominal, truth, inertia_true, self.dt, scale,
                                compile=(self.backend == "compiled"), verbose=verbose,
                                disturbance_phases=phases)
        act_q = actuator_parameters(truth, self.dt)
        _, rcs_truth = _jets(self.nominal, truth)
        self.plant = plant
        self._act_q = act_q
        self._rcs_truth = rcs_truth
        self._jets_truth = (_NO_ACT if rcs_truth is None
                            else np.array(rcs_truth.torque_limit, dtype=float))

    @property
    def t(self):
        """Time of the next sample, s."""
        return self.k * self.dt

    @property
    def controller_state(self):
        """Controller states (compiled backend: :func:`controller_state` layout)."""
        return self._S if self.backend == "compiled" else controller_state(self.controller)

    def run(self, Theta_cmd, Theta_cmd_dot, out=None, x_err=None):
        """Run one interval of ``N`` samples from the current state.

        Parameters
        ----------
        Theta_cmd : array_like, shape (N, 3)
            ``[alpha*, beta* (0), sigma*]`` at ``t_k = (self.k + j) dt``, rad.
        Theta_cmd_dot : array_like, shape (N, 3)
            Their rates, rad/s.
        out : ndarray, shape (>= N, N_RECORD), optional
            Rows to write into (e.g. a slice of a whole-flight buffer).
        x_err : array_like, shape (N, 12), optional
            Navigation error of each sample: the attitude controller and
            the allocator see the navigated state ``x + x_err[k]``, the truth
            flies ``x`` and the record holds ``x`` (None: they see the truth).

        Returns
        -------
        IntervalResult
            ``x`` and ``k`` advance by ``n_done`` samples.
        """
        if self.x is None:
            raise RuntimeError("call reset(x0) before run()")
        Tc = np.ascontiguousarray(Theta_cmd, dtype=float)
        Tcd = np.ascontiguousarray(Theta_cmd_dot, dtype=float)
        if Tc.ndim != 2 or Tc.shape[1] != 3 or Tcd.shape != Tc.shape:
            raise DimensionError(f"Theta_cmd and Theta_cmd_dot must have the same shape (N, 3); "
                                 f"found {Tc.shape} and {Tcd.shape}")
        N = Tc.shape[0]
        err = None if x_err is None else _check_x_err(x_err, N)
        rec = new_records(N) if out is None else out
        if rec.ndim != 2 or rec.shape[0] < N or rec.shape[1] != N_RECORD or rec.dtype != np.float64 \
                or not rec.flags.c_contiguous:
            raise DimensionError(f"out must be a C-contiguous float64 array of shape (>= {N}, {N_RECORD}); "
                                 f"found {rec.shape}")
        if self.backend == "compiled":
            status, n = run_samples(self.plant.addresses, self.x, self.k, self.dt, self.plant.parameters,
                                    self._P, self._S, Tc, Tcd, self.lower, self.upper, self._Wd, self._Winv, self._Lt,
                                    self._fixed, self._fixed_val, self._alloc_delta, self._alloc_ws,
                                    MAX_ITERATIONS, self.h_min, rec, self.k_cmd,
                                    _NO_ACT if self._act_q is None else self._act_q,
                                    self._act_state, self._rate, self._prev_cmd,
                                    _NO_ERR if err is None else err, self._jet_data,
                                    self._jets_truth, self._jet_u, self._jet_ws)
        else:
            status, n, rec, self._warm = run_samples_reference(
                self.plant, self.controller, self.x, self.k, Tc, Tcd, self.lower, self.upper, self.W_delta,
                self.W_m, self.failed, self.stuck, self._warm, self.h_min, rec, self.k_cmd,
                act_q=self._act_q, act_state=self._act_state, rate=self._rate,
                prev_cmd=self._prev_cmd, x_err=err, rcs=self._rcs, rcs_truth=self._rcs_truth)
        self.k += int(n)
        return IntervalResult(int(status), int(n), rec)


_NO_ACT = np.zeros(0)   # act_q of ideal surfaces
_NO_ERR = np.zeros((0, N_STATE))    # x_err of ideal navigation


def _jets(nominal, truth):
    """``(nominal.rcs, truth.rcs)``: both None, or both jets (the truth's fly what is allocated)."""
    if (nominal.rcs is None) != (truth.rcs is None):
        raise DomainError(
            f"the nominal and the truth vehicle must both have reaction-control jets or neither; "
            f"found nominal.rcs {type(nominal.rcs).__name__}, truth.rcs {type(truth.rcs).__name__}")
    return nominal.rcs, truth.rcs


def _check_x_err(x_err, N):
    e = np.ascontiguousarray(x_err, dtype=float)
    if e.shape != (N, N_STATE):
        raise DimensionError(f"x_err must have shape ({N}, {N_STATE}) (one navigation error per "
                             f"sample); found {e.shape}")
    if not np.all(np.isfinite(e)):
        raise NonFiniteError("x_err must be finite")
    return e


def _alloc_arrays(nominal, lower, upper, W_delta, W_m, failed, stuck):
    """Validate (34)'s weights and failures once, as the allocator would."""
    from rlv_igc.allocation.two_stage import _fixed_surfaces, _weight

    Wd, _ = _weight("W_delta", W_delta, N_DELTA)
    _W, Lt = _weight("W_m", W_m, 3)
    mask, val = _fixed_surfaces(N_DELTA, failed, stuck)
    if np.any(lower > upper):
        raise ValueError("lower must not exceed upper")
    return (np.ascontiguousarray(Wd, dtype=float), np.ascontiguousarray(Lt, dtype=float),
            mask.copy(), val.copy())
