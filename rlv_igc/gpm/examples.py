"""Benchmark problems with published or analytic optima, for tests and benchmarks.

Each builder returns an ``OptimalControlProblem``; the reference optimum
and its source are in the docstring. Units are those of each source
(nondimensional or SI), not the package's ft/slug/s, since these problems
only validate the generic solver.
"""

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from rlv_igc.gpm.problem import OptimalControlProblem

__all__ = [
    "G0_SI", "brachistochrone", "brachistochrone_time", "orbit_raising",
    "hyper_sensitive", "linear_quadratic", "linear_quadratic_exact",
]

#: standard gravity, m/s^2 (CGPM 1901; the value dymos uses for its brachistochrone)
G0_SI = 9.80665


def brachistochrone(*, x_f=10.0, y_0=10.0, y_f=5.0, g=G0_SI, lagrange_form=False, **scaling):
    """Minimum-time brachistochrone; p = [x_f] is the final abscissa, m.

    States [x, y, v] (m, m, m/s), control theta (rad, from the downward
    vertical): ``x_dot = v sin(theta), y_dot = -v cos(theta),
    v_dot = g cos(theta)``. Start (0, y_0) at rest; end at y_f with x = p[0].
    dymos quotes tf = 1.8016 s for x 0 -> 10 m, y 10 -> 5 m (dymos docs,
    "Brachistochrone"); the exact value is ``brachistochrone_time``.

    Parameters
    ----------
    x_f, y_0, y_f, g : float
        Nominal end abscissa (sets the x bound), heights (m) and gravity (m/s^2).
    lagrange_form : bool
        Cost ``int 1 dt`` (H = 0 on the optimum) instead of Mayer ``tf`` (H = -1).
    **scaling
        Passed to ``OptimalControlProblem`` (x_scale, u_scale, t_scale, ...).

    Examples
    --------
    >>> brachistochrone().n_p
    1
    """
    def f(x, u, t, p):
        return ca.vertcat(x[2] * ca.sin(u[0]), -x[2] * ca.cos(u[0]), g * ca.cos(u[0]))

    cost = {"lagrange": lambda x, u, t, p: 1.0} if lagrange_form else \
        {"mayer": lambda x0, t0, xf, tf, p: tf}
    return OptimalControlProblem(
        3, 1, f, n_p=1, x_bounds=([0.0, min(y_f, 0.0), 0.0], [2 * x_f, y_0, 100.0]),
        u_bounds=(0.0, np.pi), x0_bounds=([0.0, y_0, 0.0], [0.0, y_0, 0.0]),
        xf_bounds=([0.0, y_f, 0.0], [2 * x_f, y_f, 100.0]), tf_bounds=(0.1, 10.0),
        events=lambda x0, t0, xf, tf, p: xf[0] - p[0], event_bounds=(0.0, 0.0),
        x_names=["x", "y", "v"], u_names=["theta"], name="brachistochrone", **cost, **scaling)


def brachistochrone_time(x_f, drop, g=G0_SI):
    """Exact minimum time of the brachistochrone (cycloid), s.

    The cycloid ``x = R (phi - sin phi), drop = R (1 - cos phi)`` through the
    end point fixes phi_f from ``(phi - sin phi) / (1 - cos phi) = x_f / drop``;
    then ``T = phi_f sqrt(R / g)`` (Bernoulli 1697; e.g. Bryson & Ho 1975, sec. 2.7).

    Examples
    --------
    >>> round(float(brachistochrone_time(10.0, 5.0)), 4)
    1.8016
    """
    ratio = x_f / drop
    phi = brentq(lambda a: (a - np.sin(a)) - ratio * (1 - np.cos(a)), 1e-3, 2 * np.pi - 1e-9)
    radius = drop / (1 - np.cos(phi))
    return phi * np.sqrt(radius / g)


def orbit_raising(**scaling):
    """Bryson & Ho maximum-radius orbit transfer in fixed time tf = 3.32.

    Nondimensional (mu = 1, r_0 = 1). States [r, theta, v_r, v_theta], controls
    the thrust direction [u1, u2] with ``u1^2 + u2^2 = 1`` (path constraint),
    thrust acceleration ``T / (m0 - |m_dot| t)``, T = 0.1405, m0 = 1,
    |m_dot| = 0.0749. Maximise r(tf) with v_r(tf) = 0, v_theta(tf) = sqrt(mu / r(tf)).
    Bryson & Ho, *Applied Optimal Control*, 1975, sec. 2.5, pp. 66-69, give
    r(tf) = 1.525 (GPOPS-II "orbitRaising" example, same data).

    Examples
    --------
    >>> orbit_raising().n_g
    1
    """
    thrust, m0, m_dot, mu = 0.1405, 1.0, 0.0749, 1.0

    def f(x, u, t, p):
        r, _, vr, vt = x[0], x[1], x[2], x[3]
        a = thrust / (m0 - m_dot * t)
        return ca.vertcat(vr, vt / r, vt**2 / r - mu / r**2 + a * u[0], -vr * vt / r + a * u[1])

    return OptimalControlProblem(
        4, 2, f, x_bounds=([0.9, -np.pi, -5.0, -5.0], [5.0, 2 * np.pi, 5.0, 5.0]),
        u_bounds=([-1.1, -1.1], [1.1, 1.1]),
        x0_bounds=([1.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]),
        xf_bounds=([0.9, -np.pi, 0.0, -5.0], [5.0, 2 * np.pi, 0.0, 5.0]),
        t0_bounds=(0.0, 0.0), tf_bounds=(3.32, 3.32),
        path=lambda x, u, t, p: u[0]**2 + u[1]**2, path_bounds=(1.0, 1.0),
        events=lambda x0, t0, xf, tf, p: xf[3] - ca.sqrt(mu / xf[0]), event_bounds=(0.0, 0.0),
        mayer=lambda x0, t0, xf, tf, p: -xf[0],
        x_names=["r", "theta", "v_r", "v_theta"], u_names=["u1", "u2"],
        name="orbit_raising", **scaling)


def hyper_sensitive(tf=10.0, **scaling):
    """Hyper-sensitive problem of Rao & Mease (2000), PROPT form.

    ``min int_0^tf (x^2 + u^2) dt``, ``x_dot = -x^3 + u``, x(0) = 1,
    x(tf) = 1.5, tf = 10. TOMLAB PROPT example 51 ("Hyper Sensitive Optimal
    Control", tomopt.com/docs/propt/tomlab_propt052.php) reports
    J = 6.7239253914. Two boundary layers make it a test of hp refinement.

    Examples
    --------
    >>> hyper_sensitive().n_x
    1
    """
    return OptimalControlProblem(
        1, 1, lambda x, u, t, p: -x**3 + u, x_bounds=(-5.0, 5.0), u_bounds=(-50.0, 50.0),
        x0_bounds=(1.0, 1.0), xf_bounds=(1.5, 1.5), tf_bounds=(tf, tf),
        lagrange=lambda x, u, t, p: x**2 + u**2, name="hyper_sensitive", **scaling)


def linear_quadratic(tf=1.0, **scaling):
    """``min 1/2 int_0^tf (x^2 + u^2) dt``, ``x_dot = u``, x(0) = 1, x(tf) free.

    Analytic solution in ``linear_quadratic_exact`` (derived from Pontryagin:
    lambda_dot = -x, u = -lambda, lambda(tf) = 0).

    Examples
    --------
    >>> linear_quadratic().tf_bounds[0].tolist()
    [1.0]
    """
    return OptimalControlProblem(
        1, 1, lambda x, u, t, p: u, x0_bounds=(1.0, 1.0), tf_bounds=(tf, tf),
        lagrange=lambda x, u, t, p: 0.5 * (x**2 + u**2), name="linear_quadratic", **scaling)


def linear_quadratic_exact(t, tf=1.0):
    """Exact x, u, lambda, H and J of ``linear_quadratic``.

    ``x = cosh(tf - t)/cosh(tf)``, ``lambda = sinh(tf - t)/cosh(tf) = -u``,
    ``H = L + lambda u = 1 / (2 cosh(tf)^2)`` (constant), ``J = tanh(tf)/2``.

    Examples
    --------
    >>> ex = linear_quadratic_exact([0.0])
    >>> round(float(ex["J"]), 6), round(float(ex["H"]), 6)
    (0.380797, 0.209987)
    """
    t = np.asarray(t, dtype=float)
    c = np.cosh(tf)
    lam = np.sinh(tf - t) / c
    return {"x": np.cosh(tf - t) / c, "u": -lam, "lam": lam,
            "H": 0.5 / c**2, "J": 0.5 * np.tanh(tf)}
