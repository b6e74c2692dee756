"""Betts' maximum-crossrange shuttle reentry: the validation problem of the GPM and eqs. (1)-(6).

The one definition of the problem in the package (Betts 2010, sect. 6.1),
flown on the package's own translational dynamics and aerodynamics, with
its published optima in :data:`BETTS_PUBLISHED` (``tests/test_betts.py``
and ``tests/test_gpm_optima.py`` check them).
"""

import numpy as np

from rlv_igc import gpm
from rlv_igc.dynamics.states import TRANSLATIONAL_STATE_NAMES
from rlv_igc.vehicle.constraints import heat_rate
from rlv_igc.dynamics.translational import translational_rhs
from rlv_igc.guidance.ocp import _T_SCALE, _TF_MAX, _X_SCALE, _D

__all__ = ["betts_ocp", "betts_guess", "BETTS_PUBLISHED"]

#: Published optima, Betts (2010), Practical Methods for Optimal Control,
#: 2nd ed., p. 252 (also dymos ``examples/shuttle_reentry/test/test_reentry.py``):
#: final time (s) and final latitude (deg) without and with ``q <= 70 Btu/ft^2/s``.
BETTS_PUBLISHED = {
    "unconstrained": {"tf": 2008.59, "lat_f_deg": 34.1412},
    "heat_rate_70": {"tf": 2198.67, "lat_f_deg": 30.6255},
}


def betts_ocp(vehicle, *, heat_rate_max=None):
    """Betts' maximum-crossrange shuttle reentry (Betts 2010, sect. 6.1).

    Controls are the attitude angles themselves, ``u = [alpha, sigma]``
    (rad), state ``[h, lon, lat, V, gamma, chi]``; the dynamics are eqs.
    (1)-(6) of :func:`rlv_igc.dynamics.translational_rhs` (pass a vehicle
    with ``Omega = 0`` for Betts' non-rotating Earth). Initial state
    ``h = 260000 ft, lon = lat = 0, V = 25600 ft/s, gamma = -1 deg,
    chi = 90 deg``; final ``h = 80000 ft, V = 2500 ft/s, gamma = -5 deg``;
    ``-90 <= alpha <= 90 deg``, ``-89 <= sigma <= 1 deg``; maximise
    ``lat(tf)``.

    Parameters
    ----------
    vehicle : Vehicle
    heat_rate_max : float, optional
        Heat-rate limit, Btu/ft^2/s (Betts' constrained case: 70).

    Returns
    -------
    gpm.OptimalControlProblem

    Notes
    -----
    Published optimum (Betts 2010, p. 252; dymos ``test_reentry.py``):
    ``tf = 2008.59 s``, ``lat(tf) = 34.1412 deg`` without the heat-rate
    limit and ``2198.67 s``, ``30.6255 deg`` with ``q <= 70``.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> betts_ocp(load_vehicle().replace(Omega=0.0)).n_x
    6
    """
    x0 = np.array([260000.0, 0.0, 0.0, 25600.0, -1.0 * _D, 90.0 * _D])  # Betts p. 248
    xf_lb = np.array([80000.0, -np.inf, -np.inf, 2500.0, -5.0 * _D, -np.inf])
    xf_ub = np.array([80000.0, np.inf, np.inf, 2500.0, -5.0 * _D, np.inf])
    x_lb = np.array([0.0, -np.pi, -89.0 * _D, 1.0, -89.0 * _D, -np.pi])
    x_ub = np.array([300000.0, np.pi, 89.0 * _D, 30000.0, 89.0 * _D, np.pi])
    kw = {}
    if heat_rate_max is not None:
        kw = {"path": lambda x, u, t, p: heat_rate(x[0], x[3], u[0], vehicle),
              "path_bounds": (-np.inf, heat_rate_max), "path_scale": heat_rate_max}
    return gpm.OptimalControlProblem(
        6, 2, lambda x, u, t, p: translational_rhs(x, u[0], u[1], vehicle),
        x_bounds=(x_lb, x_ub), u_bounds=([-90.0 * _D, -89.0 * _D], [90.0 * _D, 1.0 * _D]),
        x0_bounds=(x0, x0), xf_bounds=(xf_lb, xf_ub), tf_bounds=(100.0, _TF_MAX),
        mayer=lambda x0_, t0, xf, tf, p: -xf[2], x_scale=_X_SCALE[:6], u_scale=[1.0, 1.0],
        t_scale=_T_SCALE, cost_scale=0.1, x_names=TRANSLATIONAL_STATE_NAMES, u_names=("alpha", "sigma"),
        name="betts-shuttle-reentry", **kw)


def betts_guess():
    """The straight-line guess of ``tests/test_betts.py``: alpha 17 deg, bank -75 deg, tf 2000 s.

    Returns
    -------
    gpm.Guess

    Examples
    --------
    >>> betts_guess().tf
    2000.0
    """
    t = np.array([0.0, 2000.0])
    x = np.array([[260000.0, 80000.0], [0.0, 1.3], [0.0, 0.6], [25600.0, 2500.0],
                  [-1.0 * _D, -5.0 * _D], [90.0 * _D, 0.0]])
    u = np.array([[17.0 * _D, 17.0 * _D], [-75.0 * _D, -75.0 * _D]])
    return gpm.Guess(t, x, u)
