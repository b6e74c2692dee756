"""The aerodynamic specific force in body axes, and lift and drag read back from it.

What an accelerometer triad at the centre of mass measures is the
non-gravitational acceleration, here the aerodynamic force over the mass
(no thrust in reentry). The model of eqs. (4)-(6) has lift and drag only
(no side force, Sect. 2.1), so in wind axes (x along the air-relative
velocity, z down in the plane of symmetry) ``F_w = [-D, 0, -L]``. With the
wind-from-body rotation

``C_wb = [[ca cb, sb, sa cb], [-ca sb, cb, -sa sb], [-sa, 0, ca]]``

(``a = alpha``, ``b = beta``), the body-axis specific force is
``f_b = C_wb^T F_w / m``. At ``beta = 0`` its ``-z`` component is
``(L cos a + D sin a) / m``: the load factor of
:func:`rlv_igc.vehicle.constraints.normal_load` times ``g0``.

The truth side evaluates :func:`aerodynamic_specific_force` on the truth
vehicle (the IMU's input); the flight software only applies
:func:`lift_drag_from_specific_force` to what the IMU gives it, with its
navigated ``alpha, beta``. One rotation, :func:`wind_from_body`, serves
both.

Examples
--------
>>> from rlv_igc.vehicle import load_vehicle
>>> from rlv_igc.vehicle.constraints import lift_drag, normal_load
>>> v = load_vehicle()
>>> x = np.array([[150000.0, 0, 0, 15000.0, -0.01, 0, 0.70, 0.0, 0.3, 0, 0, 0]])
>>> f = aerodynamic_specific_force(x, v)
>>> bool(np.isclose(-f[0, 2] / v.g0, normal_load(150000.0, 15000.0, 0.70, v), rtol=1e-12))
True
>>> aL, aD = lift_drag_from_specific_force(f, x[:, 6], x[:, 7])
>>> L, D = lift_drag(150000.0, 15000.0, 0.70, v)
>>> bool(np.isclose(aL[0], L / v.mass, rtol=1e-12) and np.isclose(aD[0], D / v.mass, rtol=1e-12))
True
"""

import numpy as np

from rlv_igc.errors import DimensionError
from rlv_igc.vehicle.constraints import lift_drag

__all__ = ["wind_from_body", "aerodynamic_specific_force", "lift_drag_from_specific_force"]


def wind_from_body(alpha, beta):
    """The rotations ``C_wb`` (wind from body axes) at angles ``alpha, beta`` (rad), shape (n, 3, 3)."""
    a = np.atleast_1d(np.asarray(alpha, dtype=float))
    b = np.atleast_1d(np.asarray(beta, dtype=float))
    a, b = np.broadcast_arrays(a, b)
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    C = np.empty(a.shape + (3, 3))
    C[..., 0, 0], C[..., 0, 1], C[..., 0, 2] = ca * cb, sb, sa * cb
    C[..., 1, 0], C[..., 1, 1], C[..., 1, 2] = -ca * sb, cb, -sa * sb
    C[..., 2, 0], C[..., 2, 1], C[..., 2, 2] = -sa, 0.0, ca
    return C


def _states(x):
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 12:
        raise DimensionError(f"x must have shape (n, 12) [h, lon, lat, V, gamma, chi, alpha, beta, sigma, "
                             f"p, q, r]; found {x.shape}")
    return x


def aerodynamic_specific_force(x, vehicle):
    """Aerodynamic specific force in body axes, ft/s^2, at truth states ``x``.

    Parameters
    ----------
    x : array_like, shape (n, 12)
        ``[h, lon, lat, V, gamma, chi, alpha, beta, sigma, p, q, r]`` (ft,
        rad, rad, ft/s, rad x 5, rad/s x 3).
    vehicle : Vehicle
        The vehicle whose aero model and atmosphere give ``L, D`` (eqs.
        (4)-(6), :func:`rlv_igc.vehicle.constraints.lift_drag`).

    Returns
    -------
    ndarray, shape (n, 3)
        ``f_b = C_wb^T [-D, 0, -L] / m``.
    """
    x = _states(x)
    L, D = lift_drag(x[:, 0], x[:, 3], x[:, 6], vehicle)
    Fw = np.zeros((x.shape[0], 3))
    Fw[:, 0], Fw[:, 2] = -np.asarray(D) / vehicle.mass, -np.asarray(L) / vehicle.mass
    return np.einsum("nji,nj->ni", wind_from_body(x[:, 6], x[:, 7]), Fw)


def lift_drag_from_specific_force(f_body, alpha, beta):
    """Lift and drag accelerations ``(L/m, D/m)``, ft/s^2, from a body-axis specific force.

    Parameters
    ----------
    f_body : array_like, shape (n, 3)
        Specific force in body axes, ft/s^2 (e.g. an accelerometer triad's).
    alpha, beta : array_like, shape (n,)
        Angles of attack and sideslip, rad, that rotate it to wind axes.

    Returns
    -------
    a_L, a_D : ndarray, shape (n,)
        ``-f_w[2]`` and ``-f_w[0]`` of ``f_w = C_wb f_b``.
    """
    f = np.asarray(f_body, dtype=float)
    if f.ndim != 2 or f.shape[1] != 3:
        raise DimensionError(f"f_body must have shape (n, 3), ft/s^2; found {f.shape}")
    fw = np.einsum("nij,nj->ni", wind_from_body(alpha, beta), f)
    return -fw[:, 2], -fw[:, 0]
