"""Compiled truth model of the 5 ms loop: casadi C code from the same equations.

The truth 6-DOF model of Fig. 1 (eqs. (1)-(12) with the moment model
(29)-(33)) is written once, in :func:`rlv_igc.dynamics.six_dof_rhs`,
which evaluates on numpy values and on casadi symbols. This module
evaluates it on casadi symbols and builds three casadi Functions:

* ``rk4``: one classical RK4 step of length ``dt`` of the truth model,
  ``(x (12), delta (8), t, p) -> x_next (12)``, with the deflections held
  (zero-order hold) and the disturbance ``s * dD(t)`` of Sect. 4 evaluated
  at the stage times ``t, t + dt/2, t + dt``;
* ``alloc``: the allocation terms of eq. (33) of the *nominal* vehicle at
  a flight state, ``x (12) -> (M0 = Lambda C_B (3), Lambda B (3, 8))``;
* ``path``: the path quantities of the *truth* vehicle,
  ``(x (12), p) -> [heat rate (Btu/ft^2/s), qbar (lbf/ft^2), load factor (g)]``
  (:mod:`rlv_igc.vehicle.constraints`);
* ``act``: one sample of the surface actuators (beyond the paper,
  :func:`rlv_igc.dynamics.actuators.actuator_step`), ``(a (16), u (8),
  q (40)) -> (a_next (16), stages (24), peak (8))``: positions and rates,
  the commanded angles held, the actuator parameters; the positions at
  the start, middle and end of the sample and the largest rate;
* ``rk4s``: the ``rk4`` step with the deflections given per stage
  (``stages``: at ``t``, ``t + dt/2``, ``t + dt``), ``(x, stages (24), t,
  p) -> x_next``; flown only with actuators (ideal surfaces fly ``rk4``).

``p`` is the vector of the *truth parameters* (:func:`truth_parameters`,
layout :func:`parameter_layout`): the disturbance factor ``s`` and phases,
the truth inertia, and every number of the dispersion wrappers of a
campaign's truth vehicle -- the ``CL``/``CD`` factors of a
:class:`~rlv_igc.vehicle.ScaledAero`, the bias and harmonics of a
:class:`~rlv_igc.vehicle.PerturbedAtmosphere`, and every coefficient of
a linear :class:`~rlv_igc.vehicle.MomentModel`. They are runtime inputs of
the generated C, so one compiled library serves every run of a campaign
(every dispersed truth of the same vehicle); a truth without a wrapper
flies the identity values (factor 1, bias and amplitudes 0), which leave
every number as it was, bit for bit. The rest of the truth (the base aero
and atmosphere models, mass, area, Earth, heating, limits) and the whole
nominal vehicle are constants of the C.

:func:`build_plant` generates C with casadi's ``CodeGenerator``, adds flat
wrappers (plain ``double*`` arguments, a scalar by value, work arrays on
the stack), compiles it with ``gcc -O3 -fPIC -shared`` into a per-user
cache (``$RLV_IGC_CACHE``, else ``$XDG_CACHE_HOME/rlv_igc`` or
``~/.cache/rlv_igc``) under :data:`GENERATOR_VERSION` and the SHA-256 of
the C source and the compiler command (so: one library per vehicle, dt
and generator version), and loads it with :mod:`ctypes`; a process keeps
the models it has built (:func:`truth_model`), so a campaign's later runs
generate and compile nothing. The wrappers' addresses
(:attr:`CompiledPlant.addresses`) are what the numba kernel of
:mod:`rlv_igc.simulation.fastloop` calls. Without a C compiler, or with
``compile=False``, the same casadi Functions are called from Python
(:class:`CasadiPlant`, the fallback).

Examples
--------
>>> import numpy as np
>>> from rlv_igc.vehicle import load_vehicle
>>> from rlv_igc.paper import INITIAL_STATE
>>> v = load_vehicle()
>>> plant = build_plant(v, v, compile=False)
>>> x = np.concatenate([INITIAL_STATE, [0.534, 0.0, 0.0, 0.0, 0.0, 0.0]])
>>> plant.rk4(x, np.zeros(8), 0.0).shape
(12,)
"""

import ctypes
import dataclasses
import hashlib
import math
import sys
import threading
from pathlib import Path

import casadi as ca
import numpy as np

from rlv_igc.vehicle import MomentModel, PerturbedAtmosphere, ScaledAero
from rlv_igc.vehicle.constraints import dynamic_pressure, heat_rate, normal_load
from rlv_igc.dynamics.actuators import N_ACT_PARAMS, N_ACT_STATE, actuator_step
from rlv_igc.dynamics.six_dof import six_dof_rhs
from rlv_igc.compiler import cache_dir, compiler_available, find_compiler
from rlv_igc.compiler import compile_library as _compile
from rlv_igc.errors import DimensionError, DomainError, NonFiniteError, SingularityError
from rlv_igc.paper import DISTURBANCE_AMPLITUDE, DISTURBANCE_HALF_PERIODS, T_SAMPLE

__all__ = [
    "N_STATE", "N_DELTA", "N_HARMONICS", "CFLAGS", "GENERATOR_VERSION", "FUNCTIONS",
    "JET_FUNCTIONS",
    "symbolic_disturbance", "parameter_layout", "truth_parameters", "plant_functions", "generate_c",
    "cache_dir", "compile_library", "TruthModel", "truth_model", "build_plant", "CasadiPlant",
    "CompiledPlant", "compiler_available",
]

N_STATE = 12  #: truth state [h, lon, lat, V, gamma, chi, alpha, beta, sigma, p, q, r]
N_DELTA = 8   #: surfaces [REI, REO, LEI, LEO, RF, LF, RR, LR], eq. (30)
#: Density harmonics a generated model carries at least (a campaign's default
#: :class:`~rlv_igc.campaign.Dispersion` draws 3); unused ones fly amplitude 0.
N_HARMONICS = 3
#: Version of the generated code (part of every library's name and hash):
#: 2 = the truth's dispersion, inertia and disturbance as the parameter vector ``p``;
#: 3 = the surface actuators (``act``) and the RK4 step with the deflections per stage (``rk4s``).
GENERATOR_VERSION = 3
#: Compiler flags (no fast-math: IEEE arithmetic, so the library agrees with
#: the casadi Function to rounding).
CFLAGS = ("-O3", "-fPIC", "-shared")
#: The generated functions, in the order of :attr:`CompiledPlant.addresses`
#: (a new output is one more entry here and in :func:`plant_functions`).
FUNCTIONS = ("rk4", "alloc", "path", "act", "rk4s")
#: The functions of a nominal vehicle with reaction-control jets (beyond the paper), generated
#: and compiled after :data:`FUNCTIONS` only for such a vehicle (addresses 5, 6, 7): the steps
#: with the jets' torque and the nominal's air data. A vehicle without jets compiles the same
#: library as before they existed.
JET_FUNCTIONS = ("rk4j", "rk4sj", "air")
_PREFIX = "rlv_fl"


def symbolic_disturbance(t, phases=(0.0, 0.0), scale=1.0):
    """Sect. 4's disturbance ``s dD_i(t)``, ft*lbf, on a casadi symbol.

    ``dD_i = [1 + sin(pi t/125 + phi1) + sin(pi t/250 + phi2)] * 1e2`` on
    each axis, the casadi twin of
    :func:`rlv_igc.dynamics.control_oriented.paper_disturbance` (same
    constants from :mod:`rlv_igc.paper`; a test compares the two). With
    both phases the number 0 (the paper's) the expression is the printed
    one, term for term; symbolic phases (the generated model's) are
    added as they are. The factor multiplies the amplitude,
    ``(s A) [...]``: what casadi folds ``s * (A [...])`` into for a
    number ``s``, so a symbolic ``s`` rounds the same.

    Parameters
    ----------
    t : casadi.SX or casadi.MX
        Time, s.
    phases : tuple of 2 floats or casadi symbols, optional
        ``(phi1, phi2)``, rad (common to the three axes).
    scale : float or casadi symbol, optional
        ``s`` (default 1).

    Returns
    -------
    dD : casadi column (3, 1), ft*lbf
    """
    T1, T2 = DISTURBANCE_HALF_PERIODS
    p1, p2 = (p if isinstance(p, (ca.SX, ca.MX)) else float(p) for p in phases)
    sym = isinstance(scale, (ca.SX, ca.MX))
    A = scale * DISTURBANCE_AMPLITUDE if sym or float(scale) != 1.0 else DISTURBANCE_AMPLITUDE
    if all(not isinstance(p, (ca.SX, ca.MX)) and p == 0.0 for p in (p1, p2)):
        v = A * (1.0 + ca.sin(math.pi * t / T1) + ca.sin(math.pi * t / T2))
    else:
        v = A * (1.0 + ca.sin(math.pi * t / T1 + p1) + ca.sin(math.pi * t / T2 + p2))
    return ca.vertcat(v, v, v)


# ----------------------------------------------------------------- truth parameters
#: Fields of a linear moment model that stay constants of the C: the reference
#: span and chord (geometry, not dispersed; casadi folds ``qbar S b`` of two
#: constants into one, so a parameter there would round differently).
_MOMENT_CONSTANTS = ("b", "c")


def _moment_fields(moments):
    """The coefficient fields of a linear moment model, in dataclass order: ``[(name, shape)]``."""
    if not isinstance(moments, MomentModel):
        return []
    return [(f.name, np.shape(getattr(moments, f.name))) for f in dataclasses.fields(moments)
            if f.name not in _MOMENT_CONSTANTS]


def _harmonics(atmosphere, n_harmonics):
    n = len(atmosphere.amplitudes) if isinstance(atmosphere, PerturbedAtmosphere) else 0
    return max(int(n_harmonics), n)


def parameter_layout(truth, n_harmonics=N_HARMONICS):
    """Where each truth parameter sits in ``p``: ``{name: slice}`` (and the size of ``p``).

    Parameters
    ----------
    truth : Vehicle
        The flown vehicle (its moment model decides whether the moment
        coefficients are parameters: a linear
        :class:`~rlv_igc.vehicle.MomentModel`'s are).
    n_harmonics : int, optional
        Density harmonics carried at least (default :data:`N_HARMONICS`).

    Returns
    -------
    layout : dict of str to slice
        ``disturbance_scale`` (1), ``disturbance_phases`` (2, rad),
        ``inertia`` (9, slug*ft^2, column-major), ``inertia_inverse`` (9,
        its inverse, computed as casadi folds it for a constant inertia),
        ``CL_scale``, ``CD_scale`` (1 each), ``density_bias`` (1), ``density_amplitudes``,
        ``density_wavelengths`` (ft), ``density_phases`` (rad) (``n`` each),
        then ``moments.<field>`` for each coefficient of a linear moment
        model (``B`` column-major, 24; its span and chord are constants).
    size : int

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> layout, n = parameter_layout(load_vehicle())
    >>> layout["inertia"], layout["density_phases"], n
    (slice(3, 12, None), slice(30, 33, None), 66)
    """
    n = _harmonics(truth.atmosphere, n_harmonics)
    sizes = [("disturbance_scale", 1), ("disturbance_phases", 2), ("inertia", 9), ("inertia_inverse", 9),
             ("CL_scale", 1), ("CD_scale", 1), ("density_bias", 1), ("density_amplitudes", n),
             ("density_wavelengths", n), ("density_phases", n)]
    sizes += [(f"moments.{name}", int(np.prod(shape, dtype=int))) for name, shape in _moment_fields(truth.moments)]
    layout, k = {}, 0
    for name, m in sizes:
        layout[name] = slice(k, k + m)
        k += m
    return layout, k


def truth_parameters(truth, inertia_true=None, disturbance_scale=1.0, disturbance_phases=(0.0, 0.0),
                     n_harmonics=N_HARMONICS):
    """The parameter vector ``p`` of a truth vehicle (layout :func:`parameter_layout`).

    Parameters
    ----------
    truth : Vehicle
        The flown vehicle; a :class:`~rlv_igc.vehicle.ScaledAero`, a
        :class:`~rlv_igc.vehicle.PerturbedAtmosphere` and a linear
        :class:`~rlv_igc.vehicle.MomentModel` give their numbers, anything
        else the identity (factors 1, bias and amplitudes 0, wavelengths
        1 ft, phases 0).
    inertia_true : array_like, shape (3, 3), optional
        Truth inertia, slug*ft^2 (default ``truth.inertia``).
    disturbance_scale : float, optional
        ``s`` on Sect. 4's ``dD`` (default 1).
    disturbance_phases : tuple of 2 floats, optional
        ``(phi1, phi2)`` of ``dD``, rad (default 0, the paper's).
    n_harmonics : int, optional

    Returns
    -------
    ndarray of float

    Raises
    ------
    DimensionError
        An inertia that is not (3, 3).
    NonFiniteError
        A NaN or infinite inertia, disturbance factor or phase.
    SingularityError
        A singular inertia.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> v = load_vehicle()
    >>> layout, _ = parameter_layout(v)
    >>> p = truth_parameters(v, disturbance_scale=0.5)
    >>> float(p[0]), float(p[layout["CL_scale"]][0]), float(p[layout["density_bias"]][0])
    (0.5, 1.0, 0.0)
    """
    I_true = np.array(truth.inertia if inertia_true is None else inertia_true, dtype=float)
    if I_true.shape != (3, 3):
        raise DimensionError(f"inertia_true must have shape (3, 3); found {I_true.shape}")
    if not np.all(np.isfinite(I_true)):
        raise NonFiniteError(f"inertia_true must be finite; found {I_true.tolist()}")
    s = float(disturbance_scale)
    if not math.isfinite(s):
        raise NonFiniteError(f"disturbance_scale must be finite; found {disturbance_scale}")
    ph = tuple(float(v) for v in disturbance_phases)
    if len(ph) != 2 or not all(math.isfinite(v) for v in ph):
        raise NonFiniteError(f"disturbance_phases must be 2 finite numbers (rad); found {disturbance_phases!r}")
    layout, size = parameter_layout(truth, n_harmonics)
    n = layout["density_amplitudes"].stop - layout["density_amplitudes"].start
    p = np.empty(size)
    aero, atm = truth.aero, truth.atmosphere
    scaled = isinstance(aero, ScaledAero)
    perturbed = isinstance(atm, PerturbedAtmosphere)

    def pad(values, fill):
        return list(values) + [fill] * (n - len(values))

    p[layout["disturbance_scale"]] = s
    p[layout["disturbance_phases"]] = ph
    p[layout["inertia"]] = I_true.ravel(order="F")
    # casadi's own inverse: what it folds into the C for a constant inertia (bit for bit)
    inv = np.array(ca.inv(ca.DM(I_true)))
    if np.linalg.det(I_true) == 0.0 or not np.all(np.isfinite(inv)):
        raise SingularityError(f"inertia_true must be invertible; found the singular {I_true.tolist()}")
    p[layout["inertia_inverse"]] = inv.ravel(order="F")
    p[layout["CL_scale"]] = aero.CL_scale if scaled else 1.0
    p[layout["CD_scale"]] = aero.CD_scale if scaled else 1.0
    p[layout["density_bias"]] = atm.bias if perturbed else 0.0
    p[layout["density_amplitudes"]] = pad(atm.amplitudes if perturbed else (), 0.0)
    p[layout["density_wavelengths"]] = pad(atm.wavelengths if perturbed else (), 1.0)
    p[layout["density_phases"]] = pad(atm.phases if perturbed else (), 0.0)
    for name, _shape in _moment_fields(truth.moments):
        p[layout[f"moments.{name}"]] = np.asarray(getattr(truth.moments, name), dtype=float).ravel(order="F")
    return p


class _TruthView:
    """A truth vehicle with some models replaced (for the symbolic evaluation; everything else delegated)."""

    def __init__(self, vehicle, **models):
        self._vehicle = vehicle
        self.__dict__.update(models)

    def __getattr__(self, name):
        return getattr(self._vehicle, name)


def _unchecked(cls, **fields):
    """An instance of a frozen dataclass with these fields, its ``__post_init__`` not run.

    The dispersion wrappers check their numbers as numbers (``float(...)``);
    here the fields are casadi symbols, and the numbers they stand for are
    checked where they are made (the wrappers built by
    :func:`~rlv_igc.campaign.truth_vehicle`, :func:`truth_parameters`).
    The wrappers' own methods then evaluate on the symbols: one source of
    each equation.
    """
    obj = object.__new__(cls)
    for name, value in fields.items():
        object.__setattr__(obj, name, value)
    return obj


def _symbolic_truth(truth, p, layout):
    """The truth vehicle with its dispersion numbers read from the symbol ``p``."""
    def sl(name):
        r = layout[name]
        return [p[i] for i in range(r.start, r.stop)]

    aero = truth.aero.base if isinstance(truth.aero, ScaledAero) else truth.aero
    atm = truth.atmosphere.base if isinstance(truth.atmosphere, PerturbedAtmosphere) else truth.atmosphere
    models = {
        "aero": _unchecked(ScaledAero, base=aero, CL_scale=p[layout["CL_scale"].start],
                           CD_scale=p[layout["CD_scale"].start]),
        "atmosphere": _unchecked(PerturbedAtmosphere, base=atm, bias=p[layout["density_bias"].start],
                                 amplitudes=tuple(sl("density_amplitudes")),
                                 wavelengths=tuple(sl("density_wavelengths")), phases=tuple(sl("density_phases"))),
    }
    fields = _moment_fields(truth.moments)
    if fields:
        vals = {}
        for name, shape in fields:
            r = layout[f"moments.{name}"]
            vals[name] = ca.reshape(p[r], *shape) if len(shape) == 2 else p[r.start]
        vals.update({name: getattr(truth.moments, name) for name in _MOMENT_CONSTANTS})
        models["moments"] = _unchecked(type(truth.moments), **vals)
    return (_TruthView(truth, **models), ca.reshape(p[layout["inertia"]], 3, 3),
            ca.reshape(p[layout["inertia_inverse"]], 3, 3))


def plant_functions(nominal, truth=None, dt=T_SAMPLE, n_harmonics=N_HARMONICS):
    """The casadi Functions of :data:`FUNCTIONS`: ``rk4``, ``alloc`` and ``path``.

    Parameters
    ----------
    nominal : Vehicle
        The controller's vehicle, whose moment model the allocator uses
        (eq. (33)).
    truth : Vehicle, optional
        The flown vehicle (default ``nominal``): it gives the structure
        (its base aero and atmosphere models, mass, Earth, heating); its
        dispersion numbers and inertia are the parameter ``p``.
    dt : float, optional
        Step of the RK4 integrator, s (default 5 ms, Sect. 4).
    n_harmonics : int, optional
        Density harmonics carried at least (default :data:`N_HARMONICS`).

    Returns
    -------
    dict
        ``{"rk4": Function(x, delta, t, p) -> x_next, "alloc": Function(x) ->
        (M0, B), "path": Function(x, p) -> [qdot, qbar, n], "act": Function(a,
        u, q) -> (a_next, stages, peak), "rk4s": Function(x, stages, t, p) ->
        x_next, "layout": {name: slice}}`` (:func:`parameter_layout`).

    Notes
    -----
    RK4 (classical, zero-order hold on ``delta``)::

        k1 = f(x, t), k2 = f(x + dt/2 k1, t + dt/2),
        k3 = f(x + dt/2 k2, t + dt/2), k4 = f(x + dt k3, t + dt),
        x_next = x + dt/6 (k1 + 2 k2 + 2 k3 + k4)

    with ``f(x, t) = six_dof_rhs(x, delta, truth(p), moment_extra=s dD(t),
    inertia=I(p), inertia_inverse=I^-1(p))``: ``omega_dot = I^-1 (...)`` a
    product, as casadi folds it for a constant inertia, so that the
    parameterised library computes what a per-run library with the same
    numbers as constants computes. SX graphs are tried first (compact C); models that SX
    cannot evaluate (casadi B-spline tables) fall back to MX.
    """
    truth = nominal if truth is None else truth
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be finite and > 0 (s); found {dt}")
    layout, size = parameter_layout(truth, n_harmonics)
    last = None
    for kind in ("SX", "MX"):
        try:
            return _plant_functions(kind, nominal, truth, dt, layout, size)
        except (NotImplementedError, RuntimeError, TypeError) as exc:  # SX cannot call an MX-only Function
            last = exc
    raise RuntimeError(f"cannot build the plant Functions: {last}")


def _plant_functions(kind, nominal, truth, dt, layout, size):
    S = ca.SX if kind == "SX" else ca.MX
    x, delta, t, p = S.sym("x", N_STATE), S.sym("delta", N_DELTA), S.sym("t"), S.sym("p", size)
    tv, I_true, I_inv = _symbolic_truth(truth, p, layout)
    ds, dp = layout["disturbance_scale"], layout["disturbance_phases"]
    s, phases = p[ds.start], [p[i] for i in range(dp.start, dp.stop)]

    def f(xx, dd, tt, mm=None):
        dD = symbolic_disturbance(tt, phases, s)
        return six_dof_rhs(xx, dd, tv, moment_extra=dD if mm is None else dD + mm,
                           inertia=I_true, inertia_inverse=I_inv)

    def step(d0, d1, d2, mm=None):
        k1 = f(x, d0, t, mm)                           # classical RK4, delta at the stage times
        k2 = f(x + dt / 2 * k1, d1, t + dt / 2, mm)
        k3 = f(x + dt / 2 * k2, d1, t + dt / 2, mm)
        k4 = f(x + dt * k3, d2, t + dt, mm)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    x_next = step(delta, delta, delta)                 # ideal surfaces: delta held (ZOH)
    rk4 = ca.Function(f"{_PREFIX}_rk4", [x, delta, t, p], [x_next], ["x", "delta", "t", "p"], ["x_next"])
    stages = S.sym("stages", 3 * N_DELTA)
    x_next_s = step(stages[0:N_DELTA], stages[N_DELTA:2 * N_DELTA], stages[2 * N_DELTA:])
    rk4s = ca.Function(f"{_PREFIX}_rk4s", [x, stages, t, p], [x_next_s], ["x", "stages", "t", "p"],
                       ["x_next"])
    a, u, q = S.sym("a", N_ACT_STATE), S.sym("u", N_DELTA), S.sym("q", N_ACT_PARAMS)
    a_next, a_stages, a_peak = actuator_step(a, u, q, dt)      # the surface actuators
    act = ca.Function(f"{_PREFIX}_act", [a, u, q], [a_next, a_stages, a_peak], ["a", "u", "q"],
                      ["a_next", "act_stages", "peak"])

    h, V, alpha, beta = x[0], x[3], x[6], x[7]
    omega = x[9:12]
    atm = nominal.atmosphere
    qbar = 0.5 * atm.density(h) * V**2                               # as in six_dof_rhs
    M0, B = nominal.moments.allocation_terms(qbar, nominal.S, alpha, beta, omega, V, atm.mach(h, V))  # eq. (33)
    alloc = ca.Function(f"{_PREFIX}_alloc", [x], [M0, B], ["x"], ["M0", "B"])

    path = ca.Function(f"{_PREFIX}_path", [x, p], [ca.vertcat(heat_rate(h, V, alpha, tv),
                                                             dynamic_pressure(h, V, tv),
                                                             normal_load(h, V, alpha, tv))],
                       ["x", "p"], ["path"])
    out = {"rk4": rk4, "alloc": alloc, "path": path, "act": act, "rk4s": rk4s, "layout": layout}
    if nominal.rcs is not None:
        # beyond the paper: the steps with the reaction-control jets' torque m_rcs (3, ft*lbf)
        # held over the step and added to the moment of eqs. (7)-(9); and the nominal's air data
        # for the hand-overs (JET_FUNCTIONS, generated only for a nominal with jets)
        m = S.sym("m_rcs", 3)
        out["rk4j"] = ca.Function(f"{_PREFIX}_rk4j", [x, delta, m, t, p],
                                  [step(delta, delta, delta, m)],
                                  ["x", "delta", "m_rcs", "t", "p"], ["x_next"])
        out["rk4sj"] = ca.Function(f"{_PREFIX}_rk4sj", [x, stages, m, t, p],
                                   [step(stages[0:N_DELTA], stages[N_DELTA:2 * N_DELTA],
                                         stages[2 * N_DELTA:], m)],
                                   ["x", "stages", "m_rcs", "t", "p"], ["x_next"])
        out["air"] = ca.Function(f"{_PREFIX}_air", [x], [ca.vertcat(qbar, atm.mach(h, V))], ["x"],
                                 ["air"])
    return out



_WRAPPER = r"""
CASADI_SYMBOL_EXPORT int {p}_{name}_flat({params}) {{
  const casadi_real* arg[RLV_MAX({n_arg}, 1)]; casadi_real* res[RLV_MAX({n_res}, 1)];
  casadi_int iw[RLV_MAX({n_iw}, 1)]; casadi_real w[RLV_MAX({n_w}, 1)];
  {assign}
  return {p}_{name}(arg, res, iw, w, 0);
}}
"""


def _signature(f):
    """``[(name, by_value)]`` of the inputs and the output names of a Function's flat wrapper."""
    ins = [(f.name_in(i), f.numel_in(i) == 1) for i in range(f.n_in())]      # a scalar by value
    return ins, [f.name_out(i) for i in range(f.n_out())]


def generate_c(functions):
    """C source of the Functions of :data:`FUNCTIONS` plus their flat wrappers.

    Each wrapper ``rlv_fl_<name>_flat`` takes the Function's inputs in
    order (a scalar by value, anything else as ``const double*``), then one
    ``double*`` per output (matrices column-major), and returns 0 on
    success: ``rk4_flat(x, delta, t, p, x_next)``, ``alloc_flat(x, M0, B)``,
    ``path_flat(x, p, out)``.

    Parameters
    ----------
    functions : dict
        The output of :func:`plant_functions`.

    Returns
    -------
    str
    """
    cg = ca.CodeGenerator(f"{_PREFIX}.c", {"with_header": False, "casadi_real": "double"})
    for name in _names(functions):
        cg.add(functions[name])
    out = [cg.dump(), "\n/* ---- flat wrappers (rlv_igc.simulation.codegen): plain pointers, work arrays on the "
                      "stack ---- */\n#define RLV_MAX(a, b) ((a) > (b) ? (a) : (b))\n"]
    for name in _names(functions):
        f = functions[name]
        ins, outs = _signature(f)
        params = [f"double {n}" if val else f"const double* {n}" for n, val in ins] + [f"double* {n}" for n in outs]
        assign = [f"arg[{i}] = {'&' if val else ''}{n};" for i, (n, val) in enumerate(ins)]
        assign += [f"res[{i}] = {n};" for i, n in enumerate(outs)]
        out.append(_WRAPPER.format(p=_PREFIX, name=name, params=", ".join(params), assign=" ".join(assign),
                                   n_arg=f.sz_arg(), n_res=f.sz_res(), n_iw=f.sz_iw(), n_w=f.sz_w()))
    return "".join(out)


def _names(functions):
    """:data:`FUNCTIONS`, then :data:`JET_FUNCTIONS` if the model has them (a nominal with jets)."""
    return FUNCTIONS + tuple(n for n in JET_FUNCTIONS if n in functions)


def compile_library(source, cc=None, flags=CFLAGS, verbose=True):
    """Compile the truth model's C source into a shared library in :func:`cache_dir`, once.

    :func:`rlv_igc.compiler.compile_library` under this generator's name and
    :data:`GENERATOR_VERSION`.

    Parameters
    ----------
    source : str
        C source (from :func:`generate_c`).
    cc : str, optional
        Compiler (default ``$CC``, else ``cc``, else ``gcc``).
    flags : sequence of str, optional
        Compiler flags (default :data:`CFLAGS`).
    verbose : bool, optional
        Print a line on stderr while compiling (default True).

    Returns
    -------
    path : pathlib.Path
        The ``.so``; reused when a library of the same SHA-256 (source and
        command) exists.
    seconds : float
        Time spent compiling (0 when cached).

    Raises
    ------
    RuntimeError
        No compiler, or the compiler failed (its stderr is in the message).
    """
    return _compile(source, prefix=f"{_PREFIX}_v{GENERATOR_VERSION}", tag=f"v{GENERATOR_VERSION}",
                    flags=flags, cc=cc, verbose=verbose, what="the truth model")


def _vec(name, a, n):
    a = np.asarray(a, dtype=float)
    if a.shape != (n,):
        raise DimensionError(f"{name} must have shape ({n},); found {a.shape}")
    return a



class TruthModel:
    """One generated truth model: its Functions, and its compiled library when there is one.

    Made by :func:`truth_model` (once per vehicle structure, ``dt`` and
    process); :meth:`plant` makes the plant of one run from it.

    Attributes
    ----------
    functions : dict
        ``rk4``, ``alloc``, ``path`` and ``layout`` (:func:`plant_functions`).
    dt : float
        RK4 step, s.
    n_harmonics : int
        Density harmonics of ``p``.
    library : pathlib.Path or None
        The shared library (None: not compiled).
    compile_seconds : float
        Time spent compiling it (0 when it came from the cache).
    """

    def __init__(self, functions, dt, n_harmonics, library=None, compile_seconds=0.0):
        self.functions = functions
        self.dt = float(dt)
        self.n_harmonics = int(n_harmonics)
        self.library = None if library is None else Path(library)
        self.compile_seconds = float(compile_seconds)
        self.addresses = None
        if self.library is not None:
            self._lib = ctypes.CDLL(str(self.library))
            self._c = {}
            for name in _names(functions):
                fn = getattr(self._lib, f"{_PREFIX}_{name}_flat")
                ins, outs = _signature(functions[name])
                fn.argtypes = [ctypes.c_double if val else _DP for _n, val in ins] + [_DP] * len(outs)
                fn.restype = ctypes.c_int
                self._c[name] = fn
            self.addresses = np.array([ctypes.cast(self._c[n], ctypes.c_void_p).value
                                       for n in _names(functions)], dtype=np.int64)

    @property
    def compiled(self):
        """True when the library is loaded."""
        return self.library is not None

    def plant(self, truth, inertia_true=None, disturbance_scale=1.0, disturbance_phases=(0.0, 0.0)):
        """The plant of one run: this model with the parameters of ``truth`` (:func:`truth_parameters`).

        Returns
        -------
        CompiledPlant or CasadiPlant
        """
        p = truth_parameters(truth, inertia_true, disturbance_scale, disturbance_phases, self.n_harmonics)
        if p.shape[0] != _size(self.functions):
            raise DimensionError(f"the truth gives {p.shape[0]} parameters; this model takes "
                                 f"{_size(self.functions)} (another vehicle structure)")
        cls = CompiledPlant if self.compiled else CasadiPlant
        return cls(self, p)


def _size(functions):
    return max(s.stop for s in functions["layout"].values())


#: Models built by this process: {key: TruthModel} (:func:`truth_model`).
_MODELS = {}
_MODELS_LOCK = threading.Lock()


def _feed(obj, h, mask=()):
    """Feed the numbers of ``obj`` into the hash ``h``; fields named in ``mask`` by their shape only."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(f"<{type(obj).__module__}.{type(obj).__qualname__}>".encode())
        for f in dataclasses.fields(obj):
            if f.name in ("name", "sources", "source"):          # labels and citations, not numbers
                continue
            h.update(f.name.encode())
            v = getattr(obj, f.name)
            if f.name in mask:
                h.update(repr(np.shape(v)).encode())
            else:
                _feed(v, h)
    elif isinstance(obj, (np.ndarray, np.generic)):
        a = np.ascontiguousarray(obj)
        if a.dtype == object:
            raise TypeError("object array")
        h.update(f"{a.dtype.str}{a.shape}".encode() + a.tobytes())
    elif isinstance(obj, float):
        h.update(obj.hex().encode())
    elif isinstance(obj, (bool, int, str, type(None))):
        h.update(repr(obj).encode())
    elif isinstance(obj, (list, tuple)):
        h.update(b"[")
        for v in obj:
            _feed(v, h)
        h.update(b"]")
    elif isinstance(obj, dict):
        h.update(b"{")
        for k in sorted(obj, key=str):
            h.update(str(k).encode())
            _feed(obj[k], h)
        h.update(b"}")
    elif isinstance(obj, ca.Function):
        h.update(obj.serialize().encode())
    else:
        raise TypeError(f"cannot hash a {type(obj).__name__}")


def _model_key(nominal, truth, dt, n_harmonics, compile, cc):
    """What a generated model depends on: the nominal vehicle and the truth *without* its parameters."""
    h = hashlib.sha256(f"v{GENERATOR_VERSION} dt={float(dt).hex()} n={n_harmonics} cc={compile}:{cc}".encode())
    try:
        _feed(nominal, h)
        aero = truth.aero.base if isinstance(truth.aero, ScaledAero) else truth.aero
        atm = truth.atmosphere.base if isinstance(truth.atmosphere, PerturbedAtmosphere) else truth.atmosphere
        for name, v in (("aero", aero), ("atmosphere", atm)):
            h.update(name.encode())
            _feed(v, h)
        h.update(b"moments")
        mm = truth.moments
        _feed(mm, h, mask=[n for n, _ in _moment_fields(mm)])
        h.update(b"truth")
        _feed({f.name: getattr(truth, f.name) for f in dataclasses.fields(truth)
               if f.name not in ("name", "sources", "aero", "atmosphere", "moments")}, h)
    except TypeError:
        return None                         # something unhashable: build the model again (the C cache still holds)
    return h.hexdigest()


def truth_model(nominal, truth=None, dt=T_SAMPLE, compile=True, cc=None, verbose=True, n_harmonics=N_HARMONICS):
    """The generated (and, if possible, compiled) truth model of a vehicle, once per process.

    Parameters
    ----------
    nominal : Vehicle
    truth : Vehicle, optional
        Any truth of the same structure gives the same model (its
        parameters are not part of it).
    dt : float, optional
    compile : bool, optional
        Compile the C (default True); False, or no compiler, gives a model
        whose plants call the casadi Functions from Python.
    cc : str, optional
    verbose : bool, optional
    n_harmonics : int, optional

    Returns
    -------
    TruthModel
    """
    truth = nominal if truth is None else truth
    n = _harmonics(truth.atmosphere, n_harmonics)
    do_compile = bool(compile) and compiler_available(cc)
    key = _model_key(nominal, truth, dt, n, do_compile, find_compiler(cc) if do_compile else None)
    with _MODELS_LOCK:
        if key is not None and key in _MODELS:
            return _MODELS[key]
        funcs = plant_functions(nominal, truth, dt, n)
        if do_compile:
            so, secs = compile_library(generate_c(funcs), cc=cc, verbose=verbose)
            model = TruthModel(funcs, dt, n, so, secs)
        else:
            if compile and verbose:
                print("rlv_igc.simulation.codegen: no C compiler found; the plant runs as casadi Functions "
                      "from Python", file=sys.stderr, flush=True)
            model = TruthModel(funcs, dt, n)
        if key is not None:
            _MODELS[key] = model
        return model


_DP = ctypes.POINTER(ctypes.c_double)


class CasadiPlant:
    """The plant Functions called from Python (the no-compiler fallback), with one run's parameters.

    Attributes
    ----------
    model : TruthModel
    parameters : ndarray
        ``p`` (:func:`truth_parameters`).
    dt : float
        RK4 step, s.
    """

    compiled = False

    def __init__(self, model, parameters):
        self.model = model
        self.functions = model.functions
        self.dt = model.dt
        self.parameters = np.ascontiguousarray(parameters, dtype=float)

    @property
    def disturbance_scale(self):
        """``s`` multiplying Sect. 4's ``dD`` (1: the paper's, 0: none)."""
        return float(self.parameters[self.functions["layout"]["disturbance_scale"]][0])

    def rk4(self, x, delta, t, m_rcs=None):
        """One RK4 step from ``x`` at time ``t`` (s) with ``delta`` (rad) held.

        ``m_rcs`` (3,), optional: the reaction-control jets' torque, ft*lbf,
        held over the step (``rk4j``; a nominal vehicle with jets only).
        """
        if m_rcs is not None:
            out = self._jets("rk4j")(_vec("x", x, N_STATE), _vec("delta", delta, N_DELTA),
                                     _vec("m_rcs", m_rcs, 3), float(t), self.parameters)
            return np.array(out).ravel()
        out = self.functions["rk4"](_vec("x", x, N_STATE), _vec("delta", delta, N_DELTA), float(t), self.parameters)
        return np.array(out).ravel()

    def _jets(self, name):
        if name not in self.functions:
            raise DomainError(f"this plant was built for a nominal vehicle without "
                              f"reaction-control jets: no {name!r} function")
        return self.functions[name]

    def air_data(self, x):
        """``(qbar (lbf/ft^2), Mach)`` of the nominal vehicle at ``x`` (the jets' hand-overs)."""
        q, mach = np.array(self._jets("air")(_vec("x", x, N_STATE))).ravel()
        return float(q), float(mach)

    def alloc_terms(self, x):
        """``(M0 (3,), B (3, 8))`` of eq. (33) for the nominal vehicle at ``x``, ft*lbf."""
        M0, B = self.functions["alloc"](_vec("x", x, N_STATE))
        return np.array(M0).ravel(), np.array(B)

    def actuate(self, a, u, q):
        """One sample of the actuators: ``(a_next (16,), stages (24,), peak (8,))`` (``act``)."""
        out = self.functions["act"](_vec("a", a, N_ACT_STATE), _vec("u", u, N_DELTA),
                                    _vec("q", q, N_ACT_PARAMS))
        return tuple(np.array(o).ravel() for o in out)

    def rk4_stages(self, x, stages, t, m_rcs=None):
        """One RK4 step from ``x`` at ``t`` (s), the deflections ``stages`` (24,) per stage.

        ``rk4s``; with ``m_rcs`` (as in :meth:`rk4`) ``rk4sj``.
        """
        if m_rcs is not None:
            out = self._jets("rk4sj")(_vec("x", x, N_STATE), _vec("stages", stages, 3 * N_DELTA),
                                      _vec("m_rcs", m_rcs, 3), float(t), self.parameters)
            return np.array(out).ravel()
        out = self.functions["rk4s"](_vec("x", x, N_STATE), _vec("stages", stages, 3 * N_DELTA),
                                     float(t), self.parameters)
        return np.array(out).ravel()

    def path(self, x):
        """``[heat rate (Btu/ft^2/s), qbar (lbf/ft^2), load factor (g)]`` at ``x``."""
        return np.array(self.functions["path"](_vec("x", x, N_STATE), self.parameters)).ravel()


class CompiledPlant(CasadiPlant):
    """The plant Functions compiled to C and loaded with :mod:`ctypes`, with one run's parameters.

    Same methods as :class:`CasadiPlant` (called through ctypes); the
    numba kernel calls the C functions directly through
    :attr:`addresses` (:data:`FUNCTIONS`: ``rk4, alloc, path, act, rk4s``; with jets also
    :data:`JET_FUNCTIONS`: ``rk4j, rk4sj, air``) with :attr:`parameters`.

    Attributes
    ----------
    library : pathlib.Path
        The shared library (the model's: one per vehicle, not per run).
    compile_seconds : float
        Time the model spent compiling it (0 when it came from the cache).
    addresses : ndarray of int64, shape (5,) or (8,)
    """

    compiled = True

    def __init__(self, model, parameters):
        super().__init__(model, parameters)
        self.library = model.library
        self.compile_seconds = model.compile_seconds
        self.addresses = model.addresses
        self._c = model._c

    @staticmethod
    def _p(a):
        return a.ctypes.data_as(_DP)

    def rk4(self, x, delta, t, m_rcs=None):
        x = np.ascontiguousarray(_vec("x", x, N_STATE))
        d = np.ascontiguousarray(_vec("delta", delta, N_DELTA))
        out = np.empty(N_STATE)
        if m_rcs is not None:
            self._jets("rk4j")
            m = np.ascontiguousarray(_vec("m_rcs", m_rcs, 3))
            self._c["rk4j"](self._p(x), self._p(d), self._p(m), float(t), self._p(self.parameters),
                            self._p(out))
            return out
        self._c["rk4"](self._p(x), self._p(d), float(t), self._p(self.parameters), self._p(out))
        return out

    def air_data(self, x):
        self._jets("air")
        x = np.ascontiguousarray(_vec("x", x, N_STATE))
        out = np.empty(2)
        self._c["air"](self._p(x), self._p(out))
        return float(out[0]), float(out[1])

    def alloc_terms(self, x):
        x = np.ascontiguousarray(_vec("x", x, N_STATE))
        M0, Bcm = np.empty(3), np.empty(3 * N_DELTA)
        self._c["alloc"](self._p(x), self._p(M0), self._p(Bcm))
        return M0, Bcm.reshape(N_DELTA, 3).T.copy()

    def path(self, x):
        x = np.ascontiguousarray(_vec("x", x, N_STATE))
        out = np.empty(3)
        self._c["path"](self._p(x), self._p(self.parameters), self._p(out))
        return out

    def actuate(self, a, u, q):
        a = np.ascontiguousarray(_vec("a", a, N_ACT_STATE))
        u = np.ascontiguousarray(_vec("u", u, N_DELTA))
        q = np.ascontiguousarray(_vec("q", q, N_ACT_PARAMS))
        an, st, pk = np.empty(N_ACT_STATE), np.empty(3 * N_DELTA), np.empty(N_DELTA)
        self._c["act"](self._p(a), self._p(u), self._p(q), self._p(an), self._p(st), self._p(pk))
        return an, st, pk

    def rk4_stages(self, x, stages, t, m_rcs=None):
        x = np.ascontiguousarray(_vec("x", x, N_STATE))
        d = np.ascontiguousarray(_vec("stages", stages, 3 * N_DELTA))
        out = np.empty(N_STATE)
        if m_rcs is not None:
            self._jets("rk4sj")
            m = np.ascontiguousarray(_vec("m_rcs", m_rcs, 3))
            self._c["rk4sj"](self._p(x), self._p(d), self._p(m), float(t), self._p(self.parameters),
                             self._p(out))
            return out
        self._c["rk4s"](self._p(x), self._p(d), float(t), self._p(self.parameters), self._p(out))
        return out


def build_plant(nominal, truth=None, inertia_true=None, dt=T_SAMPLE, disturbance_scale=1.0,
                compile=True, cc=None, verbose=True, disturbance_phases=(0.0, 0.0)):
    """Build the truth plant of the 5 ms loop, compiled if possible.

    The model comes from :func:`truth_model` (generated and compiled once
    per vehicle and process); the run's truth numbers are its parameters
    (:func:`truth_parameters`).

    Parameters
    ----------
    nominal : Vehicle
        The controller's vehicle (its moment model feeds the allocator).
    truth : Vehicle, optional
        The flown vehicle (default ``nominal``).
    inertia_true : array_like, shape (3, 3), optional
        Truth inertia, slug*ft^2 (default ``truth.inertia``).
    dt : float, optional
        Sample period and RK4 step, s (default 5 ms).
    disturbance_scale : float, optional
        Factor on Sect. 4's ``dD`` (default 1; 0 switches it off).
    compile : bool, optional
        Generate and compile C (default True). False, or no compiler
        found, gives the Python-called :class:`CasadiPlant`.
    cc : str, optional
        C compiler to use.
    verbose : bool, optional
        Print a line on stderr while compiling.
    disturbance_phases : tuple of 2 floats, optional
        ``(phi1, phi2)`` of Sect. 4's ``dD``, rad (default 0, the paper's).

    Returns
    -------
    CompiledPlant or CasadiPlant
    """
    truth = nominal if truth is None else truth
    truth_parameters(truth, inertia_true, disturbance_scale, disturbance_phases)   # bad numbers: nothing built
    model = truth_model(nominal, truth, dt, compile=compile, cc=cc, verbose=verbose)
    return model.plant(truth, inertia_true, disturbance_scale, disturbance_phases)
