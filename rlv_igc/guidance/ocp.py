"""The paper's reentry trajectory problem (Sect. 3.1) on the project's GPM.

The optimal control problem of Sect. 3.1, built from a
:class:`~rlv_igc.vehicle.Vehicle` and solved by :mod:`rlv_igc.gpm`:

* augmented state ``x = [h, lon, lat, V, gamma, chi, alpha, sigma]``
  (ft, rad, rad, ft/s, rad, rad, rad, rad): the translational state of
  eqs. (1)-(6) plus angle of attack and bank angle;
* virtual control ``u = [alpha_dot, sigma_dot]`` (rad/s), bounded, so that
  the guidance commands alpha(t), sigma(t) are continuous (Sect. 3.1);
* path constraints: heat rate, dynamic pressure and normal load of
  :mod:`rlv_igc.vehicle.constraints` with the vehicle's limits;
* initial state from Sect. 4 and a TAEM interface ``h_f, V_f, gamma_f``
  (Sect. 4, Case 1 and Case 2), both entering the NLP as *parameters*
  ``p = [t0, x0 (8), h_f, V_f, gamma_f, K_L, K_D]``, so one NLP serves
  every re-solve of Steps 2-3 and every retarget without a rebuild;
* the lift and drag multipliers ``K_L = L_sensed / L_model``, ``K_D =
  D_sensed / D_model`` (issue 18, not in the paper; 1 for the nominal
  vehicle) are parameters too: the dynamics fly ``K_L L`` and ``K_D D``,
  the load factor is that of those forces, and the dynamic pressure and
  heat rate use the density factor :func:`density_factor` (``min(K_L,
  K_D)``, conservative together with the lowered q̄ and heat-rate limits
  of :func:`rlv_igc.simulation.closed_loop.guidance_vehicle`,
  ``book/errata.md`` G5);
* cost: see :data:`COSTS`. The paper says only "minimizing final latitude"
  (Sect. 2). The default ``"min_final_latitude"`` minimises exactly that,
  ``J = lat(t_f)``, the paper's theta of eqs. (2)-(6) (its nomenclature
  calls it phi; see ``book/errata.md``), plus a control-rate penalty
  ``w_u * integral((u / u_max)^2 dt)`` (default ``w_u`` =
  :data:`CONTROL_WEIGHT` = 1e-3, a *surrogate*: it makes the rate controls
  unique and smooth where the Mayer cost leaves them bang-bang or singular,
  which the hp refinement needs on this multimodal problem; it moves
  lat(tf) by about 0.25 deg, errata G1; ``w_u = 0`` gives the pure Mayer
  cost).

Step 1 of Sect. 3.1 is :func:`solve_offline`; :class:`OnlineGuidance`
builds the NLP of a fixed online mesh once and re-solves it warm from a
previous solution shifted in time, for Steps 2-3 (the closed loop and
eq. (13) live in the simulation).

Examples
--------
>>> from rlv_igc.vehicle import load_vehicle
>>> ocp = reentry_ocp(load_vehicle())
>>> ocp.n_x, ocp.n_u, ocp.n_p, ocp.n_g
(8, 2, 14, 3)
"""

import numpy as np

from rlv_igc import backend as bk
from rlv_igc import gpm
from rlv_igc.vehicle.constraints import dynamic_pressure, heat_rate, normal_load, path_constraints
from rlv_igc.dynamics.translational import open_loop_glide, translational_rhs
from rlv_igc.dynamics.states import GUIDANCE_CONTROL_NAMES, GUIDANCE_STATE_NAMES
from rlv_igc.errors import DimensionError, DomainError, InfeasibleError, NonFiniteError
from rlv_igc.paper import INITIAL_STATE, TAEM_ORIGINAL, TAEM_RETARGET

__all__ = [
    "COSTS", "TAEM_INTERFACES", "ALPHA_DOT_MAX",
    "SIGMA_DOT_MAX", "SIGMA_MAX", "CONTROL_WEIGHT", "OFFLINE_MESH", "ONLINE_MESH", "PATH_TOL",
    "entry_alpha_range", "augmented_initial_state", "taem_interface", "parameter_vector", "reentry_ocp",
    "initial_guess", "aero_scales", "density_factor", "TAEM_SLICE", "SCALE_SLICE",
]

_D = np.pi / 180.0


#: Selectable costs (keyword ``cost``):
#: ``min_final_latitude`` J = lat(tf) (the paper, Sect. 2);
#: ``max_final_latitude`` J = -lat(tf) (Betts' maximum crossrange);
#: ``min_heat_load`` J = integral of the heat rate (Btu/ft^2);
#: ``min_time`` J = tf - t0 (s);
#: ``min_control_effort`` J = integral of (u / u_max)^2 (s).
COSTS = ("min_final_latitude", "max_final_latitude", "min_heat_load", "min_time",
         "min_control_effort")

#: The two TAEM interfaces of Sect. 4 (Case 1 original, Case 2 retarget).
TAEM_INTERFACES = {"original": TAEM_ORIGINAL, "retarget": TAEM_RETARGET}

# surrogate: the paper gives no bounds on the virtual control; 2 deg/s in
# alpha and 5 deg/s in bank are of the order of Shuttle entry attitude rates.
ALPHA_DOT_MAX = 2.0 * _D
SIGMA_DOT_MAX = 5.0 * _D
# surrogate: |sigma| <= 90 deg keeps the lift vector's vertical component up
# (Betts bounds bank to [-89, 1] deg for his left-turn problem).
SIGMA_MAX = 90.0 * _D
# surrogate: weight of the control-rate penalty (module docstring); at the
# Step-1 optimum the penalty is 0.013, i.e. 0.75 deg of latitude, and moves
# lat(tf) by about 0.25 deg against w_u = 1e-4 (book/errata.md, G1).
CONTROL_WEIGHT = 1e-3
# surrogate: bounds that keep eqs. (2), (6) away from their singularities
# (cos(lat) = 0, cos(gamma) = 0) and the state inside a sensible envelope.
_LAT_MAX = 80.0 * _D
_GAMMA_MAX = 80.0 * _D
_H_MAX = 4.0e5
_V_MIN, _V_MAX = 100.0, 3.0e4
_TF_MAX = 4000.0  # s, far above every entry time met here

#: Initial mesh of the offline Step-1 solve (hp refinement follows).
OFFLINE_MESH = (10, 10)
#: Fixed mesh of the online re-solves (no refinement on line).
ONLINE_MESH = (8, 5)
#: surrogate: tolerance of the offline hp refinement on the excess of each
#: path constraint over its limit between the collocation points, relative
#: to the limit (0.1 %; ``gpm.path_violations``). Without it the constraints
#: hold at the LG points only and the optimum bulges up to 0.6 % above the
#: normal-load limit in the 10 s gaps between two active LG points.
PATH_TOL = 1e-3

# Reference values of the NLP scaling (rockit/dymos style: scaling lives in
# the problem set-up, not in the physics).
_X_SCALE = np.array([1.0e5, 1.0, 1.0, 1.0e4, 0.1, 1.0, 0.5, 1.0])
_T_SCALE = 1.0e3
_N_P = 14
#: Where the TAEM interface ``[h_f, V_f, gamma_f]`` and the multipliers
#: ``[K_L, K_D]`` sit in the parameter vector (:func:`parameter_vector`).
TAEM_SLICE = slice(9, 12)
SCALE_SLICE = slice(12, 14)


def entry_alpha_range(x6, vehicle, *, n=901):
    """Angles of attack at which every path constraint holds at a state.

    Parameters
    ----------
    x6 : array_like, shape (6,)
        ``[h, lon, lat, V, gamma, chi]``.
    vehicle : Vehicle
    n : int, optional
        Grid points over ``[alpha_min, alpha_max]``.

    Returns
    -------
    (float, float)
        Smallest and largest admissible alpha, rad.

    Raises
    ------
    InfeasibleError
        No alpha of the vehicle's range satisfies all three constraints.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> lo, hi = entry_alpha_range(INITIAL_STATE, load_vehicle())
    >>> round(float(np.rad2deg(lo)), 1), round(float(np.rad2deg(hi)), 1)
    (22.7, 38.5)
    """
    x6 = np.asarray(x6, dtype=float).ravel()
    if x6.shape != (6,):
        raise DimensionError(f"x6 must have shape (6,); found {x6.shape}")
    a = np.linspace(vehicle.alpha_min, vehicle.alpha_max, int(n))
    ok = np.ones(a.size, dtype=bool)
    for val, lim in path_constraints(x6[0], x6[3], a, vehicle).values():
        ok &= np.broadcast_to(val, a.shape) <= lim
    if not np.any(ok):
        raise InfeasibleError(f"no angle of attack in [{vehicle.alpha_min}, {vehicle.alpha_max}] rad "
                              f"meets the path constraints at h = {x6[0]} ft, V = {x6[3]} ft/s")
    return float(a[ok][0]), float(a[ok][-1])


def augmented_initial_state(x6=None, alpha0=None, sigma0=0.0, vehicle=None):
    """Sect. 4 initial state augmented with the attitude ``[alpha0, sigma0]``.

    Parameters
    ----------
    x6 : array_like, shape (6,), optional
        ``[h, lon, lat, V, gamma, chi]``; default ``scenario.INITIAL_STATE``.
    alpha0 : float, optional
        Initial angle of attack, rad. The paper gives none; the default is
        the middle of :func:`entry_alpha_range` (30.6 deg at the Sect. 4
        entry point: both the max-L/D angle, 17 deg, which overheats, and
        the Shuttle's 40 deg, which overloads, violate a path constraint
        there). Needs ``vehicle``.
    sigma0 : float, optional
        Initial bank angle, rad (default 0, wings level; *surrogate*: the
        paper gives none).
    vehicle : Vehicle, optional
        Needed for the default ``alpha0``.

    Returns
    -------
    ndarray, shape (8,)

    Examples
    --------
    >>> x0 = augmented_initial_state(alpha0=0.5)
    >>> x0.shape, float(x0[6])
    ((8,), 0.5)
    >>> augmented_initial_state()
    Traceback (most recent call last):
    ...
    ValueError: alpha0 is None: give alpha0 (rad) or a vehicle to derive it from
    """
    x6 = INITIAL_STATE if x6 is None else np.asarray(x6, dtype=float)
    if x6.shape != (6,):
        raise DimensionError(f"x6 must have shape (6,); found {x6.shape}")
    if alpha0 is None:
        if vehicle is None:
            raise ValueError("alpha0 is None: give alpha0 (rad) or a vehicle to derive it from")
        alpha0 = 0.5 * sum(entry_alpha_range(x6, vehicle))
    return np.concatenate((x6, [float(alpha0), float(sigma0)]))


def taem_interface(taem):
    """A TAEM interface as the array ``[h_f, V_f, gamma_f]`` (ft, ft/s, rad).

    Parameters
    ----------
    taem : {"original", "retarget"} or dict or array_like
        A name of :data:`TAEM_INTERFACES`, a dict with keys ``h, V, gamma``
        or a length-3 array.

    Examples
    --------
    >>> taem_interface("retarget").round(4).tolist()
    [80000.0, 2000.0, -0.1047]
    """
    if isinstance(taem, str):
        if taem not in TAEM_INTERFACES:
            raise ValueError(f"taem must be one of {sorted(TAEM_INTERFACES)}; found {taem!r}")
        taem = TAEM_INTERFACES[taem]
    if isinstance(taem, dict):
        taem = [taem["h"], taem["V"], taem["gamma"]]
    a = np.asarray(taem, dtype=float).ravel()
    if a.shape != (3,):
        raise DimensionError(f"taem must have 3 entries [h_f, V_f, gamma_f]; found shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise NonFiniteError(f"taem must be finite; found {a.tolist()}")
    return a


def aero_scales(lift_scale=1.0, drag_scale=1.0):
    """The lift and drag multipliers ``[K_L, K_D]``, checked.

    Parameters
    ----------
    lift_scale, drag_scale : float, optional
        ``K_L = L_sensed / L_model`` and ``K_D = D_sensed / D_model``
        (dimensionless, finite, > 0; 1 is the nominal vehicle).

    Returns
    -------
    ndarray, shape (2,)

    Raises
    ------
    NonFiniteError
        A multiplier is NaN or infinite (or not a number).
    DomainError
        A multiplier is zero or negative.

    Examples
    --------
    >>> aero_scales(1.1, 0.95).tolist()
    [1.1, 0.95]
    >>> aero_scales(0.0)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: lift_scale must be > 0 (a multiplier of the modelled force); found 0.0
    """
    out = []
    for name, v in (("lift_scale", lift_scale), ("drag_scale", drag_scale)):
        try:
            f = float(v) if not isinstance(v, (bool, str)) else None
        except (TypeError, ValueError):
            f = None
        if f is None:
            raise NonFiniteError(f"{name} must be a finite number; found {v!r}")
        if not np.isfinite(f):
            raise NonFiniteError(f"{name} must be finite; found {v!r}")
        if not f > 0.0:
            raise DomainError(f"{name} must be > 0 (a multiplier of the modelled force); found {f}")
        out.append(f)
    return np.array(out)


def density_factor(lift_scale, drag_scale):
    """The density factor the re-plan's ``qbar`` and heat rate use: ``min(K_L, K_D)``.

    ``K_L = k_rho k_CL`` and ``K_D = k_rho k_CD`` do not determine the
    density factor ``k_rho`` alone (``book/errata.md`` G5). If the
    coefficients' uncertainty is ``|k_CL - 1|, |k_CD - 1| <= u``, then
    ``k_rho <= min(K_L, K_D) / (1 - u)``, and this bound is reached (both
    coefficients at ``1 - u``). The re-plan reads ``k_rho = min(K_L, K_D)``
    and plans against ``qbar`` and heat-rate limits lowered by ``1 - u``
    and ``sqrt(1 - u)`` (:func:`rlv_igc.simulation.closed_loop.guidance_vehicle`,
    ``Case.density_uncertainty``), so that it plans against the highest
    density its sensing and its coefficients' uncertainty allow; the
    lowered limits hold at ``K_L = K_D = 1`` as well, so the Step-1 plan
    and the re-plans share them. Works on numbers and casadi symbols.

    Examples
    --------
    >>> float(density_factor(1.265, 1.15)), float(density_factor(0.765, 0.935))
    (1.15, 0.765)
    """
    return bk.fmin(lift_scale, drag_scale)


def parameter_vector(t0, x0, taem, lift_scale=1.0, drag_scale=1.0):
    """The NLP parameter ``p = [t0, x0 (8), h_f, V_f, gamma_f, K_L, K_D]``.

    Parameters
    ----------
    t0 : float
        Initial time, s.
    x0 : array_like, shape (8,)
        Augmented initial state.
    taem : str or dict or array_like
        TAEM interface (:func:`taem_interface`).
    lift_scale, drag_scale : float, optional
        Multipliers ``K_L, K_D`` (:func:`aero_scales`; default 1, nominal).

    Examples
    --------
    >>> p = parameter_vector(0.0, augmented_initial_state(alpha0=0.7), "original")
    >>> p.shape, p[SCALE_SLICE].tolist()
    ((14,), [1.0, 1.0])
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.shape != (8,):
        raise DimensionError(f"x0 must have shape (8,) (augmented state); found {x0.shape}")
    head = np.concatenate(([float(t0)], x0))
    if not np.all(np.isfinite(head)):
        raise NonFiniteError(f"t0 and x0 must be finite; found {head.tolist()}")
    return np.concatenate((head, taem_interface(taem), aero_scales(lift_scale, drag_scale)))


class _ScaledModel:
    """The vehicle with lift ``K_L L``, drag ``K_D D`` and density ``k_rho rho``.

    A view of ``vehicle`` for the NLP's symbols: density times ``k_rho =
    density_factor(K_L, K_D)``, ``CL`` and ``CD`` times ``K_L / k_rho`` and
    ``K_D / k_rho`` (so ``L`` and ``D`` are ``K_L`` and ``K_D`` times the
    model's); every other attribute is the vehicle's. The equations stay
    those of :mod:`rlv_igc.dynamics.translational` and
    :mod:`rlv_igc.vehicle.constraints`.
    """

    def __init__(self, vehicle, lift_scale, drag_scale):
        self._vehicle = vehicle
        k_rho = density_factor(lift_scale, drag_scale)
        self.atmosphere = _ScaledDensity(vehicle.atmosphere, k_rho)
        self.aero = _ScaledCoefficients(vehicle.aero, lift_scale / k_rho, drag_scale / k_rho)

    def __getattr__(self, name):
        return getattr(self._vehicle, name)


class _ScaledDensity:
    def __init__(self, base, factor):
        self._base, self._factor = base, factor

    def density(self, h):
        return self._factor * self._base.density(h)

    def __getattr__(self, name):  # speed of sound, Mach: the base model's
        return getattr(self._base, name)


class _ScaledCoefficients:
    def __init__(self, base, k_cl, k_cd):
        self._base, self._k_cl, self._k_cd = base, k_cl, k_cd

    def CL(self, alpha, mach=None):
        return self._k_cl * self._base.CL(alpha, mach)

    def CD(self, alpha, mach=None):
        return self._k_cd * self._base.CD(alpha, mach)


def reentry_ocp(vehicle, *, cost="min_final_latitude", control_weight=CONTROL_WEIGHT,
                alpha_dot_max=ALPHA_DOT_MAX, sigma_dot_max=SIGMA_DOT_MAX,
                sigma_max=SIGMA_MAX, path_limits=True):
    """The reentry optimal control problem of Sect. 3.1 for a vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        Aero, atmosphere, Earth and limits (``heat_rate_max``, ``q_max``,
        ``n_max``, ``alpha_min``, ``alpha_max``).
    cost : str, optional
        One of :data:`COSTS`; default the paper's minimum final latitude.
    control_weight : float, optional
        Weight ``w_u >= 0`` of ``integral((u / u_max)^2 dt)`` added to the
        Mayer costs (module docstring); for ``min_heat_load`` it is
        multiplied by 1e4 Btu/ft^2, the cost's magnitude. Ignored for
        ``min_control_effort``.
    alpha_dot_max, sigma_dot_max : float, optional
        Bounds of the virtual control ``|alpha_dot|``, ``|sigma_dot|``, rad/s.
    sigma_max : float, optional
        Bound of ``|sigma|``, rad.
    path_limits : bool, optional
        Impose heat rate, dynamic pressure and normal load (default True).

    Returns
    -------
    gpm.OptimalControlProblem
        ``n_x = 8``, ``n_u = 2``, ``n_p = 14`` (see
        :func:`parameter_vector`), ``n_g = 3`` (0 without path limits) and
        12 event constraints (``t0``, ``x(t0) = x0`` and the TAEM interface
        ``h, V, gamma`` at ``tf``).

    Notes
    -----
    Dynamics: eqs. (1)-(6) from :func:`rlv_igc.dynamics.translational_rhs`
    with ``alpha_dot = u_1``, ``sigma_dot = u_2`` (Sect. 3.1), flown with
    ``K_L L`` and ``K_D D`` (``p[SCALE_SLICE]``); the path constraints are
    those of the same forces and of the density factor
    :func:`density_factor` (module docstring). At ``K_L = K_D = 1`` the
    NLP is that of ``vehicle``.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> reentry_ocp(load_vehicle(), cost="min_time").name
    'reentry-min_time'
    >>> reentry_ocp(load_vehicle(), cost="fastest")
    Traceback (most recent call last):
    ...
    ValueError: cost must be one of ('min_final_latitude', 'max_final_latitude', 'min_heat_load', 'min_time', 'min_control_effort'); found 'fastest'
    """
    if cost not in COSTS:
        raise ValueError(f"cost must be one of {COSTS}; found {cost!r}")
    if not control_weight >= 0.0:
        raise ValueError(f"control_weight must be >= 0; found {control_weight}")
    for name, val in (("alpha_dot_max", alpha_dot_max), ("sigma_dot_max", sigma_dot_max),
                      ("sigma_max", sigma_max)):
        if not val > 0.0:
            raise ValueError(f"{name} must be positive; found {val}")
    u_max = np.array([alpha_dot_max, sigma_dot_max])

    def dynamics(x, u, t, p):
        model = _ScaledModel(vehicle, p[12], p[13])               # K_L, K_D
        xd = translational_rhs(x[0:6], x[6], x[7], model)        # eqs. (1)-(6)
        return bk.vertcat(xd, u[0], u[1])                        # Sect. 3.1

    def path(x, u, t, p):
        model = _ScaledModel(vehicle, p[12], p[13])
        h, V, alpha = x[0], x[3], x[6]
        return [heat_rate(h, V, alpha, model), dynamic_pressure(h, V, model),
                normal_load(h, V, alpha, model)]

    def events(x0, t0, xf, tf, p):
        return bk.vertcat(t0 - p[0], x0 - p[1:9], xf[0] - p[9], xf[3] - p[10], xf[4] - p[11])

    def effort(x, u, t, p):
        return (u[0] / u_max[0]) ** 2 + (u[1] / u_max[1]) ** 2

    # Mayer term and the typical magnitude of the cost (NLP scaling only):
    # latitude ~0.1 rad, time ~1e3 s, heat load ~1e4 Btu/ft^2, effort ~1e3 s.
    mayer = {"min_final_latitude": lambda x0, t0, xf, tf, p: xf[2],
             "max_final_latitude": lambda x0, t0, xf, tf, p: -xf[2],
             "min_time": lambda x0, t0, xf, tf, p: tf - t0}.get(cost)
    cost_scale = {"min_final_latitude": 0.1, "max_final_latitude": 0.1, "min_time": _T_SCALE,
                  "min_heat_load": 1.0e4, "min_control_effort": _T_SCALE}[cost]
    w = float(control_weight)
    if cost == "min_control_effort":
        lagrange = effort
    elif cost == "min_heat_load":
        # the penalty is weighted relative to the cost's magnitude
        def lagrange(x, u, t, p):
            model = _ScaledModel(vehicle, p[12], p[13])
            return heat_rate(x[0], x[3], x[6], model) + w * cost_scale * effort(x, u, t, p)
    elif w > 0.0:
        def lagrange(x, u, t, p):
            return w * effort(x, u, t, p)
    else:
        lagrange = None

    x_lb = np.array([0.0, -4 * np.pi, -_LAT_MAX, _V_MIN, -_GAMMA_MAX, -4 * np.pi,
                     vehicle.alpha_min, -sigma_max])
    x_ub = np.array([_H_MAX, 4 * np.pi, _LAT_MAX, _V_MAX, _GAMMA_MAX, 4 * np.pi,
                     vehicle.alpha_max, sigma_max])
    limits = np.array([vehicle.heat_rate_max, vehicle.q_max, vehicle.n_max])
    ev_scale = np.concatenate(([_T_SCALE], _X_SCALE, _X_SCALE[[0, 3, 4]]))
    kw = {}
    if path_limits:
        kw = {"path": path, "path_bounds": (np.full(3, -np.inf), limits), "path_scale": limits}
    return gpm.OptimalControlProblem(
        8, 2, dynamics, n_p=_N_P,
        x_bounds=(x_lb, x_ub), u_bounds=(-u_max, u_max),
        t0_bounds=(-_TF_MAX, _TF_MAX), tf_bounds=(-_TF_MAX, 2 * _TF_MAX),
        events=events, event_bounds=(np.zeros(12), np.zeros(12)), event_scale=ev_scale,
        mayer=mayer, lagrange=lagrange, x_scale=_X_SCALE, u_scale=u_max, t_scale=_T_SCALE,
        cost_scale=cost_scale, x_names=GUIDANCE_STATE_NAMES, u_names=GUIDANCE_CONTROL_NAMES,
        name=f"reentry-{cost}", **kw)


def initial_guess(vehicle, x0, taem, *, t0=0.0, alpha=None, sigma=None, n=201):
    """An initial guess by simulating eqs. (1)-(6) at constant attitude.

    Flies ``alpha`` and a constant bank ``sigma`` from ``x0`` until the
    speed falls to the TAEM speed ``V_f`` (or the altitude to ``h_f``) and
    returns the samples as a :class:`rlv_igc.gpm.Guess` (zero rate controls).

    Parameters
    ----------
    vehicle : Vehicle
    x0 : array_like, shape (8,)
        Augmented initial state.
    taem : str or dict or array_like
        TAEM interface (see :func:`taem_interface`).
    t0 : float, optional
        Initial time, s.
    alpha, sigma : float, optional
        Attitude flown, rad. Default ``x0[6]`` and 50 deg toward the lower
        latitude side (a *surrogate* starting bank).
    n : int, optional
        Number of samples.

    Returns
    -------
    gpm.Guess

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> v = load_vehicle()
    >>> g = initial_guess(v, augmented_initial_state(vehicle=v), "original", n=11)
    >>> g.x.shape, bool(g.tf > 500.0)
    ((8, 11), True)
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.shape != (8,):
        raise DimensionError(f"x0 must have shape (8,); found {x0.shape}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n must be an int >= 2; found {n!r}")
    hf, Vf, _ = taem_interface(taem)
    alpha = float(x0[6]) if alpha is None else float(alpha)
    if sigma is None:
        # turning toward the equator lowers the final latitude: chi -> 180 deg
        sigma = 50.0 * _D * (1.0 if np.cos(x0[5]) >= 0.0 else -1.0)

    # eqs. (1)-(6) are autonomous: fly from 0 and shift by t0
    glide = open_loop_glide(vehicle, x0[:6], alpha=alpha, sigma=sigma, t_final=_TF_MAX,
                            V_stop=Vf, h_stop=hf, n_out=int(n))
    t = t0 + glide["t"]
    tf = float(t[-1])
    x6 = glide["x"]
    x = np.vstack((x6, np.full(t.size, alpha), np.full(t.size, sigma)))
    x[:, 0] = x0
    # let the guessed attitude blend from x0's attitude over the first 10 %
    blend = np.clip((t - t0) / (0.1 * (tf - t0)), 0.0, 1.0)
    x[6] = x0[6] + blend * (alpha - x0[6])
    x[7] = x0[7] + blend * (sigma - x0[7])
    return gpm.Guess(t, x, np.zeros((2, t.size)))
