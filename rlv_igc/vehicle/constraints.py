"""Path constraints: heat rate, dynamic pressure and normal load.

The paper (Sect. 2 and 4) keeps the trajectory within the path constraints
of its ref. [6]; we use (limits in ``rlv_igc/data/vehicle.toml``):

* heat rate, Betts' model (Betts 2010, sect. 6.1, p. 248):
  ``Qdot = (c0 + c1 a + c2 a^2 + c3 a^3) * 17700 sqrt(rho) (V / 1e4)^3.07``,
  ``a`` = alpha in degrees, Btu/ft^2/s;
* dynamic pressure ``qbar = rho V^2 / 2``, lbf/ft^2;
* body-normal load factor ``n = (L cos alpha + D sin alpha) / (m g0)``, g
  (the aerodynamic force along the body z axis; with beta = 0 the lift and
  drag lie in the body x-z plane).

Each function takes ``h`` (ft), ``V`` (ft/s), ``alpha`` (rad) and a
:class:`~rlv_igc.vehicle.Vehicle`, and evaluates on numpy values (scalars
or arrays, broadcast) and on casadi symbols.

Examples
--------
>>> from rlv_igc.vehicle import load_vehicle
>>> v = load_vehicle()
>>> round(float(dynamic_pressure(80000.0, 2500.0, v)), 1)
257.8
"""

import numpy as np

from rlv_igc import backend as bk

__all__ = ["heat_rate", "dynamic_pressure", "normal_load", "path_constraints", "lift_drag"]

_RAD2DEG = 180.0 / np.pi


def dynamic_pressure(h, V, vehicle):
    """Dynamic pressure ``qbar = rho(h) V^2 / 2``, lbf/ft^2 (limit ``vehicle.q_max``).

    Parameters
    ----------
    h : float, ndarray or casadi symbol
        Altitude, ft.
    V : float, ndarray or casadi symbol
        Earth-relative speed, ft/s.
    vehicle : Vehicle
        Its atmosphere (density ``rho(h)``, slug/ft^3).

    Returns
    -------
    qbar : like ``h`` and ``V`` (broadcast), lbf/ft^2.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> round(float(dynamic_pressure(0.0, 100.0, load_vehicle())), 2)
    11.89
    """
    return 0.5 * vehicle.atmosphere.density(h) * V**2


def heat_rate(h, V, alpha, vehicle):
    """Betts' stagnation heat rate, Btu/ft^2/s (Betts 2010, p. 248).

    ``Qdot = (c0 + c1 a + c2 a^2 + c3 a^3) k sqrt(rho) (V / V_ref)^n`` with
    ``a`` = alpha in degrees, ``rho`` in slug/ft^3, ``k = 17700``
    Btu/ft^2/s per sqrt(slug/ft^3), ``V_ref = 1e4`` ft/s, ``n = 3.07``
    (``vehicle.heating``); limit ``vehicle.heat_rate_max``.

    Parameters
    ----------
    h : float, ndarray or casadi symbol
        Altitude, ft.
    V : float, ndarray or casadi symbol
        Earth-relative speed, ft/s.
    alpha : float, ndarray or casadi symbol
        Angle of attack, rad.
    vehicle : Vehicle

    Returns
    -------
    Qdot : like the inputs (broadcast), Btu/ft^2/s.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> round(float(heat_rate(183330.0, 17147.04, np.deg2rad(40.0), load_vehicle())), 2)
    55.16
    """
    hm = vehicle.heating
    rho = vehicle.atmosphere.density(h)
    a = alpha * _RAD2DEG
    q_r = hm.k * bk.sqrt(rho) * (V / hm.V_ref) ** hm.exponent
    q_a = hm.c[0] + hm.c[1] * a + hm.c[2] * a**2 + hm.c[3] * a**3
    return q_a * q_r


def lift_drag(h, V, alpha, vehicle):
    """Lift and drag forces ``(L, D)``, lbf, from the vehicle's aero model.

    ``L = qbar S CL(alpha, Mach)``, ``D = qbar S CD(alpha, Mach)``, the
    forces of eqs. (4)-(6).

    Parameters
    ----------
    h : float, ndarray or casadi symbol
        Altitude, ft.
    V : float, ndarray or casadi symbol
        Earth-relative speed, ft/s.
    alpha : float, ndarray or casadi symbol
        Angle of attack, rad.
    vehicle : Vehicle

    Returns
    -------
    L, D : like the inputs (broadcast), lbf.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> L, D = lift_drag(80000.0, 2500.0, np.deg2rad(10.0), load_vehicle())
    >>> round(float(L / D), 3)
    1.08
    """
    atm = vehicle.atmosphere
    qS = 0.5 * atm.density(h) * V**2 * vehicle.S
    mach = atm.mach(h, V)
    return qS * vehicle.aero.CL(alpha, mach), qS * vehicle.aero.CD(alpha, mach)


def normal_load(h, V, alpha, vehicle):
    """Body-normal aerodynamic load factor ``(L cos a + D sin a)/(m g0)``, g.

    The aerodynamic force along the body -z axis (beta = 0) over the
    weight ``m g0``; limit ``vehicle.n_max``.

    Parameters
    ----------
    h : float, ndarray or casadi symbol
        Altitude, ft.
    V : float, ndarray or casadi symbol
        Earth-relative speed, ft/s.
    alpha : float, ndarray or casadi symbol
        Angle of attack, rad.
    vehicle : Vehicle

    Returns
    -------
    n : like the inputs (broadcast), g.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> round(float(normal_load(80000.0, 2500.0, np.deg2rad(10.0), load_vehicle())), 3)
    0.334
    """
    L, D = lift_drag(h, V, alpha, vehicle)
    return (L * bk.cos(alpha) + D * bk.sin(alpha)) / (vehicle.mass * vehicle.g0)


def path_constraints(h, V, alpha, vehicle):
    """All three path constraints as a dict, with their limits.

    Returns
    -------
    dict
        ``{"heat_rate": (value, limit), "dynamic_pressure": (...),
        "normal_load": (...)}``, units Btu/ft^2/s, lbf/ft^2, g.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> pc = path_constraints(80000.0, 2500.0, 0.3, load_vehicle())
    >>> sorted(pc)
    ['dynamic_pressure', 'heat_rate', 'normal_load']
    """
    return {
        "heat_rate": (heat_rate(h, V, alpha, vehicle), vehicle.heat_rate_max),
        "dynamic_pressure": (dynamic_pressure(h, V, vehicle), vehicle.q_max),
        "normal_load": (normal_load(h, V, alpha, vehicle), vehicle.n_max),
    }
