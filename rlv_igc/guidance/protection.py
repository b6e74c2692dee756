"""Path-limit protection between re-solves: a sensed-load limiter on alpha and sigma.

Beyond the paper.

The on-line plan (Steps 2-3 of Sect. 3.1) keeps the heat rate, the dynamic
pressure and the normal load below their limits at its collocation points,
in its own model and at the time of its solve. Between two re-solves, the
flown values can exceed the limits: the plan bulges between its nodes, its
model misses the truth (density waves, aerodynamic errors), and it goes stale
for ``Delta T``. This module keeps the *commands* from driving any path
quantity more than 1 % above its limit, whatever the plan says, in the manner
of the Shuttle's entry guidance, which limits its commands on the load the
accelerometers sense (Harpold and Graves, "Shuttle entry guidance", J.
Astronaut. Sci. 27(3), 1979, pp. 239-268).

Every ``period`` s (default 0.1 s) the limiter reads what the flight software
may know -- the navigated state, the sensed body-normal load factor ``n_s``
(the accelerometers' aerodynamic specific force along body z over ``g0``),
the nominal vehicle -- and forms:

* **the sensed path quantities** (:func:`sensed_path`): ``n_s`` itself; the
  dynamic pressure and the heat rate of the nominal model at the navigated
  state, scaled by the conservative reading of the sensed-to-modelled load
  ratio ``k = n_s / n_model``: all of ``k > 1`` is taken as density, none of
  ``k < 1`` (``qbar = max(1, k) qbar_model``, ``Qdot = sqrt(max(1, k))
  Qdot_model``, since ``Qdot ~ sqrt(rho)``);
* **the predicted ratio to each limit** ``r_i = (y_i + T_lead y_i_dot) / y_i_max``
  with ``y_dot`` a first-order filtered difference of successive readings;
* **two cuts** (rad), targets proportional to the excess ``e = r - onset`` above the
  onset ratio (default 0.99: the limiter does nothing below 99 % of every
  limit):

  - ``cut_alpha = e_n / (d ln n / d alpha)``, the decrease of the angle of
    attack that brings the predicted load back to the onset (the partial
    derivative of the nominal model at the navigated state);
  - ``cut_sigma = k_sigma max(e_n, e_qbar, e_Qdot)``, a decrease of the bank
    magnitude: more of the lift points up, the vehicle sinks more slowly into
    denser air, and all three quantities fall.

  Each cut moves toward its target at most at its attack rate (default the
  plan's own rate bounds, 2 deg/s in alpha and 5 deg/s in sigma) and relaxes
  at its release rate (0.5 and 1 deg/s), so the cut commands are continuous
  (the caller ramps them linearly over each period,
  :class:`rlv_igc.simulation.onboard.Onboard`).

The load factor is sensed; the dynamic pressure and the heat rate are not,
and their readings here share the ambiguity of ``book/errata.md`` G5: a
density excess hidden behind low coefficients (``k < 1``) is not seen. The
re-plans cover that case with their density allowance
(``Case.density_uncertainty``), not the limiter: without the allowance, 12
of the first 50 dispersed draws stop on the heat rate with the limiter on
(the ``case1-robust-density0`` ablation, ``notebooks/robust_campaign.ipynb``).

The commands flown are ``alpha* - cut_alpha`` (not below ``alpha_min``) and
``sign(sigma*) max(|sigma*| - cut_sigma, 0)`` (:func:`apply_cuts`). The gains
and rates are *surrogates* (the paper has no path protection); the tests
check that the limiter bites only near a limit and keeps the commands
continuous (``tests/test_protection.py``).
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from rlv_igc.errors import DimensionError, DomainError, NonFiniteError
from rlv_igc.guidance.ocp import ALPHA_DOT_MAX, SIGMA_DOT_MAX
from rlv_igc.vehicle.constraints import dynamic_pressure, heat_rate, normal_load

__all__ = ["PathProtection", "ProtectionState", "sensed_path", "protection_step", "apply_cuts",
           "cut_commands", "path_limits"]

_D = math.pi / 180.0


@dataclass(frozen=True)
class PathProtection:
    """Settings of the sensed-load limiter (all *surrogates*; see the module docstring).

    Parameters
    ----------
    onset : float
        Predicted ratio to a limit at which the limiter starts to bite
        (default 0.99), dimensionless, in (0, 1.01].
    lead : float
        Prediction horizon ``T_lead`` of ``y + T_lead y_dot``, s (default 2).
    period : float
        Update period of the limiter, s (default 0.1).
    rate_filter : float
        Time constant of the first-order filter on ``y_dot``, s (default 0.5).
    k_sigma : float
        Bank cut per unit excess ratio, rad (default 3: 1.7 deg per 1 %).
    alpha_attack, sigma_attack : float
        Largest rate at which a cut grows, rad/s (default the plan's bounds
        :data:`~rlv_igc.guidance.ocp.ALPHA_DOT_MAX`, 2 deg/s, and
        :data:`~rlv_igc.guidance.ocp.SIGMA_DOT_MAX`, 5 deg/s).
    alpha_release, sigma_release : float
        Largest rate at which a cut relaxes, rad/s (default 0.5 and 1 deg/s).
    alpha_cut_max, sigma_cut_max : float
        Bounds of the cuts, rad (default 10 and 30 deg).
    dlnn_dalpha_min : float
        Floor of ``d ln n / d alpha`` in the alpha cut, 1/rad (default 0.5).

    Examples
    --------
    >>> PathProtection().onset
    0.99
    >>> PathProtection(onset=1.2)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: PathProtection.onset must be in (0, 1.01]; found 1.2
    """

    onset: float = 0.99
    lead: float = 2.0
    period: float = 0.1
    rate_filter: float = 0.5
    k_sigma: float = 3.0
    alpha_attack: float = ALPHA_DOT_MAX
    sigma_attack: float = SIGMA_DOT_MAX
    alpha_release: float = 0.5 * _D
    sigma_release: float = 1.0 * _D
    alpha_cut_max: float = 10.0 * _D
    sigma_cut_max: float = 30.0 * _D
    dlnn_dalpha_min: float = 0.5

    def __post_init__(self):
        for name in ("lead", "rate_filter", "k_sigma", "alpha_attack", "sigma_attack",
                     "alpha_release", "sigma_release", "alpha_cut_max", "sigma_cut_max",
                     "dlnn_dalpha_min", "period"):
            v = getattr(self, name)
            if (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                    or v < 0.0):
                raise DomainError(f"PathProtection.{name} must be a finite number >= 0; "
                                  f"found {v!r}")
            object.__setattr__(self, name, float(v))
        if not self.period > 0.0:
            raise DomainError(f"PathProtection.period must be > 0 s; found {self.period!r}")
        if not self.dlnn_dalpha_min > 0.0:
            raise DomainError(f"PathProtection.dlnn_dalpha_min must be > 0 1/rad; "
                              f"found {self.dlnn_dalpha_min!r}")
        o = self.onset
        if isinstance(o, bool) or not isinstance(o, (int, float)) or not (0.0 < o <= 1.01):
            raise DomainError(f"PathProtection.onset must be in (0, 1.01]; found {o!r}")
        object.__setattr__(self, "onset", float(o))


class ProtectionState(NamedTuple):
    """What the limiter carries from one period to the next.

    Attributes
    ----------
    cut_alpha, cut_sigma : float
        Current cuts, rad (>= 0).
    y : ndarray, shape (3,) or None
        Last sensed ``[Qdot (Btu/ft^2/s), qbar (lbf/ft^2), n (g)]`` (None before the first reading).
    y_dot : ndarray, shape (3,) or None
        Filtered rates of ``y``, per s (None: zero).
    """

    cut_alpha: float = 0.0
    cut_sigma: float = 0.0
    y: np.ndarray = None
    y_dot: np.ndarray = None


def path_limits(vehicle):
    """``[heat_rate_max, q_max, n_max]`` of a vehicle (Btu/ft^2/s, lbf/ft^2, g).

    The order of :func:`sensed_path`.
    """
    return np.array([vehicle.heat_rate_max, vehicle.q_max, vehicle.n_max], dtype=float)


def _nav(x_nav):
    x = np.asarray(x_nav, dtype=float)
    if x.ndim != 1 or x.size < 6:
        raise DimensionError(f"x_nav must be the navigated state [h, lon, lat, V, gamma, chi, ...] "
                             f"(>= 6 entries); found shape {x.shape}")
    if not all(map(math.isfinite, x[:6].tolist())):
        raise NonFiniteError(f"x_nav must be finite; found {x[:6].tolist()}")
    return x


def sensed_path(n_sensed, x_nav, alpha, vehicle):
    """Heat rate, dynamic pressure and load factor as the flight software knows them.

    Parameters
    ----------
    n_sensed : float
        Sensed body-normal load factor (accelerometers), g.
    x_nav : array_like, shape (>= 6,)
        Navigated ``[h, lon, lat, V, gamma, chi, ...]``, ft, rad, ft/s.
    alpha : float
        Navigated angle of attack, rad.
    vehicle : Vehicle
        The nominal vehicle (its aero, atmosphere and heating model).

    Returns
    -------
    ndarray, shape (3,)
        ``[Qdot, qbar, n]``, Btu/ft^2/s, lbf/ft^2, g: ``n = n_sensed``,
        ``qbar = max(1, k) qbar_model``, ``Qdot = sqrt(max(1, k)) Qdot_model``
        with ``k = n_sensed / n_model`` (the conservative reading: a load
        above the model's is density, one below it is not).

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> v = load_vehicle()
    >>> x = [160000.0, 0.0, 0.0, 12000.0, -0.02, 0.0]
    >>> n = float(normal_load(x[0], x[3], 0.4, v))
    >>> y = sensed_path(1.1 * n, x, 0.4, v)
    >>> round(float(y[1] / dynamic_pressure(x[0], x[3], v)), 6), round(float(y[2] / n), 6)
    (1.1, 1.1)
    >>> bool(sensed_path(0.9 * n, x, 0.4, v)[1] == dynamic_pressure(x[0], x[3], v))
    True
    """
    x = _nav(x_nav)
    if not (math.isfinite(n_sensed) and math.isfinite(alpha)):
        raise NonFiniteError(f"n_sensed and alpha must be finite; found {n_sensed!r}, {alpha!r}")
    h, V = x[0], x[3]
    n_model = float(normal_load(h, V, alpha, vehicle))
    k = max(1.0, float(n_sensed) / n_model) if n_model > 0.0 else 1.0
    return np.array([math.sqrt(k) * float(heat_rate(h, V, alpha, vehicle)),
                     k * float(dynamic_pressure(h, V, vehicle)), float(n_sensed)])


def _dlnn_dalpha(h, V, alpha, vehicle, floor):
    """``d ln n / d alpha`` of the nominal model, central difference (0.1 deg), 1/rad, floored."""
    da = 0.1 * _D
    n1 = float(normal_load(h, V, alpha + da, vehicle))
    n0 = float(normal_load(h, V, alpha - da, vehicle))
    if not (n1 > 0.0 and n0 > 0.0):
        return floor
    return max(floor, (math.log(n1) - math.log(n0)) / (2.0 * da))


def protection_step(state, y, x_nav, alpha, vehicle, limits, settings=PathProtection()):
    """One period of the limiter: the new cuts from the sensed path quantities.

    Parameters
    ----------
    state : ProtectionState
        The state after the previous period (``ProtectionState()`` at the start).
    y : array_like, shape (3,)
        Sensed ``[Qdot, qbar, n]`` now (:func:`sensed_path`).
    x_nav : array_like, shape (>= 6,)
        Navigated translational state, ft, rad, ft/s.
    alpha : float
        Navigated angle of attack, rad.
    vehicle : Vehicle
        The nominal vehicle (for ``d ln n / d alpha``).
    limits : array_like, shape (3,)
        ``[heat_rate_max, q_max, n_max]`` (:func:`path_limits`).
    settings : PathProtection, optional

    Returns
    -------
    ProtectionState
        With the cuts at the end of this period (the caller ramps from the
        old to the new cuts over the next period).

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> v = load_vehicle()
    >>> x = [160000.0, 0.0, 0.0, 12000.0, -0.02, 0.0]
    >>> lim = path_limits(v)
    >>> s = protection_step(ProtectionState(), 0.9 * lim, x, 0.4, v, lim)
    >>> s.cut_alpha, s.cut_sigma
    (0.0, 0.0)
    >>> y = [0.5 * lim[0], 0.5 * lim[1], 1.03 * lim[2]]
    >>> s = protection_step(ProtectionState(), y, x, 0.4, v, lim)
    >>> bool(s.cut_alpha > 0.0 and s.cut_sigma > 0.0)
    True
    """
    x = _nav(x_nav)
    y = np.asarray(y, dtype=float)
    lim = np.asarray(limits, dtype=float)
    if y.shape != (3,) or lim.shape != (3,):
        raise DimensionError(f"y and limits must have shape (3,); found {y.shape} and {lim.shape}")
    if not (all(map(math.isfinite, y.tolist())) and all(math.isfinite(v) and v > 0.0 for v in lim.tolist())):
        raise NonFiniteError(f"y must be finite and limits finite and > 0; found {y.tolist()}, "
                             f"{lim.tolist()}")
    # three quantities, element by element in floats (numpy on 3-vectors cost ~0.15 ms a period)
    T = settings.period
    ys, ls = y.tolist(), lim.tolist()
    if state.y is None:
        yd = [0.0, 0.0, 0.0]
    else:
        w = T / (settings.rate_filter + T)          # first-order filter, backward Euler
        prev = [0.0, 0.0, 0.0] if state.y_dot is None else np.asarray(state.y_dot, dtype=float).tolist()
        yold = np.asarray(state.y, dtype=float).tolist()
        yd = [(1.0 - w) * prev[i] + w * (ys[i] - yold[i]) / T for i in range(3)]
    r = [(ys[i] + settings.lead * max(yd[i], 0.0)) / ls[i] for i in range(3)]
    e = [max(ri - settings.onset, 0.0) for ri in r]
    target_a = min(settings.alpha_cut_max,
                   e[2] / _dlnn_dalpha(x[0], x[3], alpha, vehicle, settings.dlnn_dalpha_min))
    target_s = min(settings.sigma_cut_max, settings.k_sigma * max(e))
    ca = state.cut_alpha + _clip(target_a - state.cut_alpha, -settings.alpha_release * T,
                                 settings.alpha_attack * T)
    cs = state.cut_sigma + _clip(target_s - state.cut_sigma, -settings.sigma_release * T,
                                 settings.sigma_attack * T)
    return ProtectionState(max(0.0, ca), max(0.0, cs), y.copy(), np.array(yd))


def _clip(v, lo, hi):
    """``np.clip`` of one float."""
    return min(max(v, lo), hi)


def apply_cuts(alpha_cmd, sigma_cmd, cut_alpha, cut_sigma, alpha_min=-math.inf):
    """The commands after the cuts.

    ``alpha* - cut_alpha`` and ``sign(sigma*) max(|sigma*| - cut_sigma, 0)``.

    Parameters
    ----------
    alpha_cmd, sigma_cmd : float or ndarray
        The plan's commands, rad.
    cut_alpha, cut_sigma : float or ndarray
        Cuts (>= 0), rad.
    alpha_min : float, optional
        Lowest angle of attack the cut may command, rad (the vehicle's
        ``alpha_min``): a command already below it is left as it is.

    Returns
    -------
    alpha, sigma : ndarray
        rad.

    Examples
    --------
    >>> a, s = apply_cuts(0.4, -0.5, 0.1, 0.7)
    >>> round(float(a), 12), abs(float(s))
    (0.3, 0.0)
    >>> float(apply_cuts(0.4, 0.5, 0.1, 0.0, alpha_min=0.35)[0])
    0.35
    """
    a = np.asarray(alpha_cmd, dtype=float)
    s = np.asarray(sigma_cmd, dtype=float)
    a_cut = np.minimum(a, np.maximum(a - cut_alpha, alpha_min))
    s_cut = np.sign(s) * np.maximum(np.abs(s) - cut_sigma, 0.0)
    return a_cut, s_cut


def cut_commands(Theta_cmd, Theta_cmd_dot, cuts, cut_rates, alpha_min=-math.inf):
    """Attitude commands ``(n, 3)`` and their rates after the cuts (:func:`apply_cuts` row by row).

    Parameters
    ----------
    Theta_cmd, Theta_cmd_dot : ndarray, shape (n, 3)
        ``[alpha*, beta*, sigma*]`` (rad) and rates (rad/s) of the plan.
    cuts : ndarray, shape (n, 2)
        ``[cut_alpha, cut_sigma]`` at each sample, rad.
    cut_rates : array_like, shape (2,) or (n, 2)
        Their rates, rad/s.
    alpha_min : float, optional
        As in :func:`apply_cuts`, rad.

    Returns
    -------
    Tc, Tcd : ndarray, shape (n, 3)
        New arrays (the inputs are not changed): ``d/dt (alpha* - cut_alpha)``
        where the cut acts, the plan's rate where ``alpha_min`` holds it;
        ``sigma``'s rate likewise, zero inside the cut's dead zone.

    Examples
    --------
    >>> Tc, Tcd = cut_commands(np.array([[0.4, 0.0, 0.5]]), np.array([[0.01, 0.0, 0.02]]),
    ...                        np.array([[0.1, 0.1]]), [0.05, 0.0])
    >>> np.round(Tc, 12).tolist(), np.round(Tcd, 12).tolist()
    ([[0.3, 0.0, 0.4]], [[-0.04, 0.0, 0.02]])
    """
    Tc = np.array(Theta_cmd, dtype=float)
    Tcd = np.array(Theta_cmd_dot, dtype=float)
    c = np.asarray(cuts, dtype=float)
    cr = np.broadcast_to(np.asarray(cut_rates, dtype=float), c.shape)
    if Tc.ndim != 2 or Tc.shape[1] != 3 or Tcd.shape != Tc.shape or c.shape != (Tc.shape[0], 2):
        raise DimensionError(f"Theta_cmd, Theta_cmd_dot must be (n, 3) and cuts (n, 2); "
                             f"found {Tc.shape}, "
                             f"{Tcd.shape}, {c.shape}")
    a, s = Tc[:, 0], Tc[:, 2]
    a_new, s_new = apply_cuts(a, s, c[:, 0], c[:, 1], alpha_min)
    a_free = a_new < a                              # the cut acts (not held by alpha_min, not zero)
    Tcd[:, 0] = np.where(a_free, Tcd[:, 0] - cr[:, 0], Tcd[:, 0])
    Tcd[:, 2] = np.where(np.abs(s) > c[:, 1], Tcd[:, 2] - np.sign(s) * cr[:, 1], 0.0)
    Tc[:, 0], Tc[:, 2] = a_new, s_new
    return Tc, Tcd
