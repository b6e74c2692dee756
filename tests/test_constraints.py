"""Path constraints: closed forms, numpy/casadi agreement, gradients, feasibility of the limits."""

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rlv_igc.vehicle import dynamic_pressure, heat_rate, lift_drag, normal_load, path_constraints
from rlv_igc.dynamics import translational_rhs
from rlv_igc.paper import INITIAL_STATE, TAEM_ORIGINAL
from rlv_igc.vehicle import load_vehicle

VEH = load_vehicle()


def test_dynamic_pressure_closed_form():
    # rho(80 kft) = 0.002378 exp(-80000/23800) (Betts p. 248)
    rho = 0.002378 * np.exp(-80000.0 / 23800.0)
    assert dynamic_pressure(80000.0, 2500.0, VEH) == pytest.approx(0.5 * rho * 2500.0**2, rel=1e-14)


def test_heat_rate_closed_form():
    # Betts p. 248 (dymos heating_comp.py): q = qa * 17700 sqrt(rho) (1e-4 V)^3.07, alpha in deg
    h, V, a = 200000.0, 20000.0, 35.0
    rho = 0.002378 * np.exp(-h / 23800.0)
    qa = 1.0672181 - 0.19213774e-1 * a + 0.21286289e-3 * a**2 - 0.10117249e-5 * a**3
    expect = qa * 17700.0 * np.sqrt(rho) * (1e-4 * V) ** 3.07
    assert heat_rate(h, V, np.deg2rad(a), VEH) == pytest.approx(expect, rel=1e-13)


def test_normal_load_is_body_z_force():
    h, V, a = 150000.0, 12000.0, np.deg2rad(30.0)
    L, D = lift_drag(h, V, a, VEH)
    # aerodynamic force in the body frame: F_z = -(L cos a + D sin a) (z down)
    Fx = -D * np.cos(a) + L * np.sin(a)
    Fz = -(L * np.cos(a) + D * np.sin(a))
    assert np.hypot(Fx, Fz) == pytest.approx(np.hypot(L, D), rel=1e-13)
    assert normal_load(h, V, a, VEH) == pytest.approx(-Fz / (VEH.mass * VEH.g0), rel=1e-13)


def test_numpy_casadi_agree_and_gradients_fd():
    h, V, a = ca.SX.sym("h"), ca.SX.sym("V"), ca.SX.sym("a")
    z = ca.vertcat(h, V, a)
    exprs = ca.vertcat(heat_rate(h, V, a, VEH), dynamic_pressure(h, V, VEH), normal_load(h, V, a, VEH))
    F = ca.Function("F", [z], [exprs, ca.jacobian(exprs, z)])
    z0 = np.array([170000.0, 15000.0, 0.6])
    val, J = (np.array(v) for v in F(z0))

    def f(zz):
        return np.array([heat_rate(zz[0], zz[1], zz[2], VEH), dynamic_pressure(zz[0], zz[1], VEH),
                         normal_load(zz[0], zz[1], zz[2], VEH)])

    np.testing.assert_allclose(val.ravel(), f(z0), rtol=1e-13)
    for j, step in enumerate((1.0, 0.01, 1e-6)):
        dz = np.zeros(3)
        dz[j] = step
        np.testing.assert_allclose(J[:, j], (f(z0 + dz) - f(z0 - dz)) / (2 * step), rtol=1e-6, atol=1e-12)


def test_arrays_broadcast():
    h = np.array([100e3, 150e3, 200e3])
    out = path_constraints(h, 10000.0, 0.5, VEH)
    assert all(np.shape(v) == (3,) for v, _ in out.values())


def test_limits_admit_a_feasible_glide():
    """The limits leave a corridor: an open-loop glide from the paper's initial state
    (alpha = 30 deg, bank 60 deg) reaches the TAEM speed without violating any of them."""
    a, s = np.deg2rad(30.0), np.deg2rad(60.0)
    ev = lambda t, x: x[3] - TAEM_ORIGINAL["V"]  # noqa: E731
    ev.terminal = True
    sol = solve_ivp(lambda t, x: translational_rhs(x, a, s, VEH), [0, 3000.0], INITIAL_STATE,
                    events=ev, rtol=1e-8, atol=1e-6, max_step=5.0)
    assert sol.status == 1                          # stopped at V = 2500 ft/s
    h, V = sol.y[0], sol.y[3]
    assert h.min() > TAEM_ORIGINAL["h"]             # still above the TAEM altitude
    for name, (val, lim) in path_constraints(h, V, a, VEH).items():
        assert np.max(val) < lim, name
    # and the TAEM point itself is inside the dynamic-pressure limit
    assert dynamic_pressure(TAEM_ORIGINAL["h"], TAEM_ORIGINAL["V"], VEH) < VEH.q_max
