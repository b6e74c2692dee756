"""GPM against published optima, analytic costates and optimality conditions.

Sources of the reference numbers (also in ``rlv_igc.gpm.examples``):
- brachistochrone: exact cycloid time (Bernoulli 1697; Bryson & Ho 1975,
  sec. 2.7); dymos docs quote tf = 1.8016 s for x 0 -> 10 m, y 10 -> 5 m,
  g = 9.80665 m/s^2.
- orbit raising: Bryson & Ho, *Applied Optimal Control*, 1975, sec. 2.5,
  pp. 66-69: r(tf) = 1.525 (4 significant figures) for T = 0.1405,
  m_dot = 0.0749, tf = 3.32.
- hyper-sensitive problem (Rao & Mease 2000), tf = 10, x(0) = 1,
  x(tf) = 1.5: J = 6.7239253914, TOMLAB PROPT example 51
  (tomopt.com/docs/propt/tomlab_propt052.php).
- linear-quadratic problem: closed form derived in
  ``examples.linear_quadratic_exact``.
"""

import numpy as np
import pytest

from rlv_igc import gpm
from rlv_igc.gpm import examples as ex

DYMOS_BRACHISTOCHRONE_TF = 1.8016  # s, dymos documentation
BRYSON_HO_ORBIT_RF = 1.525  # Bryson & Ho 1975 p. 68
PROPT_HYPERSENSITIVE_J = 6.7239253914  # TOMLAB PROPT example 51


def sig4(v):
    return float(f"{v:.4g}")


@pytest.fixture(scope="module")
def brach():
    ocp = ex.brachistochrone()
    return gpm.solve(ocp, p=[10.0], tol=1e-7)


def test_brachistochrone_matches_cycloid_and_dymos(brach):
    exact = ex.brachistochrone_time(10.0, 5.0)
    assert brach.success and brach.mesh_converged
    assert brach.tf == pytest.approx(exact, rel=1e-8)
    assert abs(brach.tf - DYMOS_BRACHISTOCHRONE_TF) < 5e-5  # all quoted digits
    assert brach.x[0, -1] == pytest.approx(10.0, abs=1e-9)
    assert len(brach.mesh_history) >= 1
    assert set(brach.mesh_history[0]) >= {"segments", "degrees", "max_error", "n_var",
                                          "n_con", "iterations", "wall_time"}


def _cycloid():
    """phi_f, R of the cycloid through (10, -5): (phi - sin phi)/(1 - cos phi) = 2."""
    from scipy.optimize import brentq
    phi_f = brentq(lambda a: (a - np.sin(a)) - 2.0 * (1 - np.cos(a)), 1e-3, 2 * np.pi - 1e-9)
    return phi_f, 5.0 / (1 - np.cos(phi_f))


def test_brachistochrone_interpolant_is_the_cycloid(brach):
    """Barycentric interpolation between nodes reproduces the analytic path:
    x = R (phi - sin phi), y = 10 - R (1 - cos phi), phi = t sqrt(g / R),
    theta = phi / 2 (from the downward vertical)."""
    _, radius = _cycloid()
    t = np.linspace(0, brach.tf, 41)[1:-1] + 0.013
    phi = t * np.sqrt(ex.G0_SI / radius)
    x, u = brach.interpolate(t)
    # 1e-5 m on a 10 m path (the mesh tolerance is 1e-7 relative per segment)
    np.testing.assert_allclose(x[0], radius * (phi - np.sin(phi)), atol=1e-5)
    np.testing.assert_allclose(x[1], 10.0 - radius * (1 - np.cos(phi)), atol=1e-5)
    np.testing.assert_allclose(u[0], phi / 2, atol=1e-4)


def test_brachistochrone_hamiltonian_and_costates(brach):
    """Mayer cost tf, free tf, time-invariant f: H = -dphi/dtf = -1 (constant).
    lambda_x is unique (y, v carry the energy invariant, so lambda_y, lambda_v
    are not): H = -1 with H_theta = 0 gives lambda_x = -sin(theta)/v, which on
    the cycloid is -1/(2 sqrt(g R))."""
    lg = brach.is_lg
    np.testing.assert_allclose(brach.hamiltonian[lg], -1.0, atol=1e-5)
    _, radius = _cycloid()
    lam_x = -1.0 / (2.0 * np.sqrt(ex.G0_SI * radius))
    # tolerance: 2e-3 relative overall (the control is indeterminate at v = 0,
    # which perturbs the first segment), 1e-6 after the first segment
    np.testing.assert_allclose(brach.costate[0, lg], lam_x, rtol=2e-3)
    late = lg & (np.arange(brach.t.size) > brach.mesh.start[1])
    np.testing.assert_allclose(brach.costate[0, late], lam_x, rtol=1e-6)


def test_lagrange_form_gives_same_time_and_zero_hamiltonian():
    ocp = ex.brachistochrone(lagrange_form=True)
    sol = gpm.solve(ocp, p=[10.0], mesh=gpm.Mesh.uniform(2, 8), tol=1e-7)
    assert sol.success
    assert sol.cost == pytest.approx(ex.brachistochrone_time(10.0, 5.0), rel=1e-8)
    np.testing.assert_allclose(sol.hamiltonian[sol.is_lg], 0.0, atol=1e-5)


def test_orbit_raising_bryson_ho():
    guess = gpm.Guess([0, 3.32], [[1, 1.5], [0, 2.5], [0, 0], [1, 0.8]], [[0, 0], [1, 1]])
    sol = gpm.solve(ex.orbit_raising(), guess=guess, tol=1e-6)
    assert sol.success, sol.message
    assert sig4(sol.xf[0]) == BRYSON_HO_ORBIT_RF
    # thrust direction is a unit vector at the collocation points (path constraint)
    np.testing.assert_allclose(np.sum(sol.u[:, sol.is_lg] ** 2, axis=0), 1.0, atol=1e-8)
    # theta is cyclic: lambda_theta = 0 (free theta(tf), theta absent from f)
    np.testing.assert_allclose(sol.costate[1], 0.0, atol=1e-6)


def test_hyper_sensitive_hp_refinement_reaches_propt_optimum():
    sol = gpm.solve(ex.hyper_sensitive(), mesh=gpm.Mesh.uniform(4, 4), tol=1e-7,
                    max_mesh_iterations=10)
    hist = sol.mesh_history
    assert sol.success and sol.mesh_converged
    assert len(hist) >= 2 and hist[0]["max_error"] > 1e-4 > 1e-7 >= hist[-1]["max_error"]
    assert sol.mesh.n_segments > 4  # h-refinement happened in the boundary layers
    assert sol.cost == pytest.approx(PROPT_HYPERSENSITIVE_J, rel=1e-7)
    # time-invariant with fixed tf: H constant along the solution
    h = sol.hamiltonian[sol.is_lg]
    assert np.ptp(h) < 1e-3 * (1 + abs(sol.cost))


@pytest.mark.parametrize("mesh", [gpm.Mesh.uniform(1, 12), gpm.Mesh([-1, -0.3, 0.4, 1], [5, 7, 6])])
def test_linear_quadratic_costate_and_hamiltonian_exact(mesh):
    ocp = ex.linear_quadratic(tf=2.0)
    sol = gpm.GaussPseudospectral(ocp, mesh, options={"ipopt.tol": 1e-12}).solve()
    exact = ex.linear_quadratic_exact(sol.t, tf=2.0)
    assert sol.success
    assert sol.cost == pytest.approx(exact["J"], rel=1e-8)
    np.testing.assert_allclose(sol.x[0], exact["x"], atol=1e-7)
    np.testing.assert_allclose(sol.costate[0], exact["lam"], atol=1e-6)  # covector mapping
    np.testing.assert_allclose(sol.hamiltonian[sol.is_lg], exact["H"], atol=1e-6)
    tq = np.linspace(0.0, 2.0, 13)
    np.testing.assert_allclose(sol.interpolate_costate(tq)[0],
                               ex.linear_quadratic_exact(tq, tf=2.0)["lam"], atol=1e-6)


def test_spectral_convergence_with_degree():
    """The cost error falls geometrically with the degree N (one segment)."""
    ocp = ex.linear_quadratic(tf=3.0)
    exact = ex.linear_quadratic_exact(0.0, tf=3.0)["J"]
    errs = []
    for n in (2, 4, 6, 8):
        tr = gpm.GaussPseudospectral(ocp, gpm.Mesh.uniform(1, n), options={"ipopt.tol": 1e-14})
        errs.append(abs(tr.solve().cost - exact))
    assert all(b < a * 1e-2 for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 1e-11


def test_scale_invariance():
    """Prime-number scale factors (rockit tests/test_scaling.py idea): same optimum,
    same costates (they are returned in unscaled units)."""
    guess = gpm.Guess([0, 3.32], [[1, 1.5], [0, 2.5], [0, 0], [1, 0.8]], [[0, 0], [1, 1]])
    mesh = gpm.Mesh.uniform(4, 8)
    opts = {"ipopt.tol": 1e-12}  # both solves far below the compared tolerance
    base = gpm.GaussPseudospectral(ex.orbit_raising(), mesh, options=opts).solve(guess=guess)
    scaled_ocp = ex.orbit_raising(x_scale=[7.0, 3.0, 11.0, 5.0], u_scale=[2.0, 13.0],
                                  t_scale=19.0, path_scale=[23.0], event_scale=[29.0],
                                  cost_scale=31.0)
    scaled = gpm.GaussPseudospectral(scaled_ocp, mesh, options=opts).solve(guess=guess)
    assert base.success and scaled.success
    assert scaled.cost == pytest.approx(base.cost, rel=1e-9)
    np.testing.assert_allclose(scaled.x, base.x, atol=1e-7)
    np.testing.assert_allclose(scaled.u, base.u, atol=1e-6)
    np.testing.assert_allclose(scaled.costate, base.costate, atol=1e-6)


def test_shuttle_reentry_betts():
    """Betts 2010, sec. 6.1: tf = 2008.59 s, lat_f = 34.1412 deg (max crossrange).
    Free tf, time-invariant, Mayer cost without tf: H = 0; longitude is cyclic
    with a free end, so lambda_lon = 0."""
    from rlv_igc.guidance import BETTS_PUBLISHED, betts_guess, betts_ocp
    from rlv_igc.vehicle import load_vehicle

    pub = BETTS_PUBLISHED["unconstrained"]
    sol = gpm.solve(betts_ocp(load_vehicle().replace(Omega=0.0)), guess=betts_guess(),
                    mesh=gpm.Mesh.uniform(10, 6), tol=1e-6, max_mesh_iterations=6)
    assert sol.success, sol.message
    assert abs(sol.tf - pub["tf"]) < 0.01
    assert abs(np.degrees(sol.xf[2]) - pub["lat_f_deg"]) < 1e-4
    # |H| against the size of its terms |lambda_i f_i|
    n = sol.t.size
    f = np.array(sol.problem.mapped("dynamics", n)(sol.x, sol.u, sol.t[None, :], np.zeros((0, n))))
    scale = np.max(np.abs(sol.costate * f))
    assert np.max(np.abs(sol.hamiltonian)) < 1e-4 * scale
    assert np.max(np.abs(sol.costate[1])) < 1e-4 * np.max(np.abs(sol.costate[2]))
