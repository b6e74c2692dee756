"""Betts' shuttle reentry: the project's GPM + vehicle against a published optimum.

Betts, Practical Methods for Optimal Control and Estimation Using
Nonlinear Programming, 2nd ed., SIAM 2010, sect. 6.1 (Example "Space
shuttle reentry", pp. 247-256); the same optimum is asserted by
OpenMDAO/dymos ``dymos/examples/shuttle_reentry/test/test_reentry.py``:
maximum crossrange ``lat(tf) = 34.1412 deg`` at ``tf = 2008.59 s`` without
a heating limit, and ``30.6255 deg`` at ``2198.67 s`` with ``q <= 70
Btu/ft^2/s``. Betts' Earth does not rotate: ``Omega = 0``. The vehicle's
aero (Betts' polynomials), atmosphere, heating, mass and Earth constants
come from ``rlv_igc/data/vehicle.toml`` (the same numbers), the dynamics
from ``rlv_igc.dynamics.translational_rhs``: this checks GPM and vehicle
together.
"""

import numpy as np
import pytest

from rlv_igc import gpm
from rlv_igc import guidance as G
from rlv_igc.vehicle import heat_rate
from rlv_igc.guidance import simulate_open_loop
from rlv_igc.vehicle import load_vehicle

# (heat-rate limit, tf s, lat(tf) deg): Betts 2010, sect. 6.1; dymos test_reentry.py
PUBLISHED = [(None, 2008.59, 34.1412), (70.0, 2198.67, 30.6255)]


@pytest.fixture(scope="module")
def betts_vehicle():
    return load_vehicle().replace(Omega=0.0)


def _guess():
    """A crude straight-line guess: alpha 17 deg, bank -75 deg, tf 2000 s."""
    d = np.pi / 180.0
    t = np.array([0.0, 2000.0])
    x = np.array([[260000.0, 80000.0], [0.0, 1.3], [0.0, 0.6], [25600.0, 2500.0],
                  [-1.0 * d, -5.0 * d], [90.0 * d, 0.0]])
    u = np.array([[17.0 * d, 17.0 * d], [-75.0 * d, -75.0 * d]])
    return gpm.Guess(t, x, u)


@pytest.fixture(scope="module")
def betts_solutions(betts_vehicle):
    out = {}
    for qmax, _, _ in PUBLISHED:
        ocp = G.betts_ocp(betts_vehicle, heat_rate_max=qmax)
        out[qmax] = gpm.solve(ocp, mesh=gpm.Mesh.uniform(10, 6), guess=_guess(), tol=1e-6,
                              max_mesh_iterations=8)
    return out


@pytest.mark.parametrize("qmax, tf, lat_deg", PUBLISHED)
def test_betts_published_optimum(betts_solutions, qmax, tf, lat_deg):
    sol = betts_solutions[qmax]
    assert sol.success, sol.message
    # 4 significant figures (the published values have 6)
    assert sol.tf == pytest.approx(tf, rel=5e-4)
    assert np.rad2deg(sol.xf[2]) == pytest.approx(lat_deg, rel=5e-4)
    # in fact the agreement is closer: 0.05 s and 1e-3 deg
    assert abs(sol.tf - tf) < 0.05 and abs(np.rad2deg(sol.xf[2]) - lat_deg) < 1e-3


def test_betts_heat_limit_holds(betts_solutions, betts_vehicle):
    sol = betts_solutions[70.0]
    lg = sol.is_lg
    q = heat_rate(sol.x[0, lg], sol.x[3, lg], sol.u[0, lg], betts_vehicle)
    assert np.max(q) <= 70.0 * (1 + 1e-6) and np.max(q) > 69.9
    free = betts_solutions[None]
    q_free = heat_rate(free.x[0], free.x[3], free.u[0], betts_vehicle)
    assert np.max(q_free) > 70.0    # the limit is active, not decorative


@pytest.mark.parametrize("qmax", [None, 70.0])
def test_betts_resimulation(betts_solutions, betts_vehicle, qmax):
    # collocation against re-simulation of the same controls (dymos test style)
    sol = betts_solutions[qmax]
    res = simulate_open_loop(sol, betts_vehicle, rtol=1e-10)
    yf = res.y[:, -1]
    assert abs(yf[0] - 80000.0) < 30.0 and abs(yf[3] - 2500.0) < 3.0
    assert abs(yf[4] - np.deg2rad(-5.0)) < np.deg2rad(0.1)
    assert abs(np.rad2deg(yf[2]) - np.rad2deg(sol.xf[2])) < 1e-3
