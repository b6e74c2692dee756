"""The compiled 5 ms loop against its readable references.

* truth step: casadi-generated C vs the casadi Function vs RK4 on the
  numpy :func:`rlv_igc.dynamics.six_dof_rhs`;
* controller: the numba twin vs :class:`rlv_igc.control.AttitudeController`,
  sample by sample, for every preset;
* whole loop: :func:`rlv_igc.simulation.fastloop.run_samples` vs
  :func:`rlv_igc.simulation.fastloop.run_samples_reference`, sample by sample over
  2 s of flight from the paper's initial state, and every stop reason.

Why the strict comparisons run in lockstep: the observers' super-twisting
term ``e1/||e1||`` (eqs. (22), (24)) amplifies rounding by ~1/||e1|| once
the observer slides (``e1`` -> 0), so two correct implementations that
differ only in rounding drift apart (the reference against itself with
alpha0 moved by one ulp: up to 3e-6 relative in M over 20 s, tuned preset).
Lockstep tests load the reference's state into the fast implementation
before every sample and compare one sample at ``LOCKSTEP_REL`` = 1e-9 of
each channel's size (``tests/tolerances.py``: generated C, numba and numpy
order their operations differently and a CPU with FMA or wider vectors
rounds differently again; measured ~1e-16 to 1e-12, while a wrong
coefficient, sign or index moves a channel by >= 1e-6); free-running
comparisons hold at the same until the sliding starts and within the
rounding envelope after it.
"""

import math

import casadi as ca
import numpy as np
import pytest

from rlv_igc.simulation import codegen  # noqa: E402  (compiled truth model)
from rlv_igc.simulation import fastloop as fl
from rlv_igc.allocation import Status, allocate_active_set
from rlv_igc.dynamics import control_oriented_rhs, paper_disturbance
from rlv_igc.control import PRESETS, make_controller
from rlv_igc.errors import NonFiniteError, SingularityError
from rlv_igc.paper import DISTURBANCE_AMPLITUDE, INITIAL_STATE
from rlv_igc.vehicle import load_vehicle
from tests.tolerances import LOCKSTEP_REL

DT = 0.005
V0 = load_vehicle()
ALPHA0 = math.radians(30.6)
X0 = np.concatenate([INITIAL_STATE, [ALPHA0, 0.0, 0.0, 0.0, 0.0, 0.0]])

needs_cc = pytest.mark.skipif(not codegen.compiler_available(), reason="no C compiler")


@pytest.fixture(scope="module")
def vehicle():
    return V0


def _command(n, k0=0, sigma_rate=math.radians(2.5), t_ramp=2.0):
    """alpha* = 30.6 deg, beta* = 0, sigma* ramping at 2.5 deg/s for 2 s, then held."""
    t = (k0 + np.arange(n)) * DT
    Tc = np.zeros((n, 3))
    Tcd = np.zeros((n, 3))
    Tc[:, 0] = ALPHA0 + math.radians(0.5) * np.sin(0.5 * t)
    Tcd[:, 0] = math.radians(0.5) * 0.5 * np.cos(0.5 * t)
    Tc[:, 2] = sigma_rate * np.minimum(t, t_ramp)
    Tcd[:, 2] = np.where(t < t_ramp, sigma_rate, 0.0)
    return Tc, Tcd


def _states(rng, n):
    """Flight states near the paper's entry point, with attitude and rates."""
    xs = np.tile(X0, (n, 1))
    xs[:, 0] += rng.uniform(-5e4, 0.0, n)
    xs[:, 3] *= rng.uniform(0.3, 1.0, n)
    xs[:, 4] += np.radians(rng.uniform(-2, 2, n))
    xs[:, 6] += np.radians(rng.uniform(-10, 10, n))
    xs[:, 7] = np.radians(rng.uniform(-3, 3, n))
    xs[:, 8] = np.radians(rng.uniform(-60, 60, n))
    xs[:, 9:12] = rng.uniform(-0.05, 0.05, (n, 3))
    return xs


# ---------------------------------------------------------------- truth step
def test_symbolic_disturbance_is_paper_disturbance():
    t = ca.SX.sym("t")
    f = ca.Function("dD", [t], [codegen.symbolic_disturbance(t)])
    for tk in (0.0, 3.7, 125.0, 400.123):
        np.testing.assert_allclose(np.array(f(tk)).ravel(), paper_disturbance(tk), rtol=0,
                                   atol=LOCKSTEP_REL * DISTURBANCE_AMPLITUDE)


def test_symbolic_disturbance_with_phases_is_paper_disturbance():
    t = ca.SX.sym("t")
    ph = (1.1, 4.2)
    f = ca.Function("dD", [t], [codegen.symbolic_disturbance(t, ph)])
    for tk in (0.0, 3.7, 125.0, 400.123):
        np.testing.assert_allclose(np.array(f(tk)).ravel(), paper_disturbance(tk, ph), rtol=0,
                                   atol=LOCKSTEP_REL * DISTURBANCE_AMPLITUDE)
    # the published form with phases: A [1 + sin(pi t/125 + phi1) + sin(pi t/250 + phi2)]
    assert paper_disturbance(10.0, ph)[0] == pytest.approx(
        100.0 * (1.0 + math.sin(math.pi * 10 / 125 + 1.1) + math.sin(math.pi * 10 / 250 + 4.2)), rel=1e-15)
    # zero phases: bit-identical to the paper's expression
    assert paper_disturbance(37.3, (0.0, 0.0)).tolist() == paper_disturbance(37.3).tolist()


@needs_cc
def test_truth_step_with_disturbance_phases_compiled_and_numpy_agree(vehicle, rng):
    ph = (2.0, 5.5)
    comp = codegen.build_plant(vehicle, vehicle, 1.3 * vehicle.inertia, verbose=False, disturbance_phases=ph)
    ref = fl.NumpyPlant(vehicle, vehicle, 1.3 * vehicle.inertia, disturbance_phases=ph)
    ref0 = fl.NumpyPlant(vehicle, vehicle, 1.3 * vehicle.inertia)
    x, d, t = _states(rng, 1)[0], np.radians(rng.uniform(-40, 40, 8)), 33.0
    inc_ref = ref.rk4(x, d, t) - x
    np.testing.assert_allclose(comp.rk4(x, d, t) - x, inc_ref, rtol=LOCKSTEP_REL,
                               atol=LOCKSTEP_REL * np.abs(inc_ref).max())
    assert not np.allclose(ref0.rk4(x, d, t)[9:12], ref.rk4(x, d, t)[9:12], rtol=LOCKSTEP_REL,
                           atol=0)  # phases act
    with pytest.raises(NonFiniteError, match="disturbance_phases must be 2 finite numbers"):
        codegen.truth_parameters(vehicle, disturbance_phases=(0.0, math.nan))


@needs_cc
@pytest.mark.parametrize("factor, scale", [(1.3, 1.0), (0.7, 1.0), (1.0, 0.0)])
def test_truth_step_compiled_casadi_numpy_agree(vehicle, rng, factor, scale):
    I_true = factor * vehicle.inertia
    comp = codegen.build_plant(vehicle, vehicle, I_true, disturbance_scale=scale, verbose=False)
    cas = codegen.build_plant(vehicle, vehicle, I_true, disturbance_scale=scale, compile=False)
    ref = fl.NumpyPlant(vehicle, vehicle, I_true, disturbance_scale=scale)
    assert comp.compiled and not cas.compiled
    for x in _states(rng, 20):
        d = np.radians(rng.uniform(-40, 40, 8))
        t = float(rng.uniform(0, 700))
        inc_ref = ref.rk4(x, d, t) - x
        for plant in (comp, cas):
            inc = plant.rk4(x, d, t) - x
            # increments over one step, relative to their own size: ~1e-16 measured
            np.testing.assert_allclose(inc, inc_ref, rtol=LOCKSTEP_REL,
                                       atol=LOCKSTEP_REL * np.abs(inc_ref).max())
            M0, B = plant.alloc_terms(x)
            M0r, Br = ref.alloc_terms(x)
            np.testing.assert_allclose(B, Br, rtol=LOCKSTEP_REL, atol=LOCKSTEP_REL * np.abs(Br).max())
            np.testing.assert_allclose(M0, M0r, rtol=LOCKSTEP_REL, atol=LOCKSTEP_REL * np.abs(M0r).max())
            np.testing.assert_allclose(plant.path(x), ref.path(x), rtol=LOCKSTEP_REL)


def test_rk4_reference_is_fourth_order(vehicle):
    """NumpyPlant.rk4 halving dt cuts the one-step error by ~2^5 (classical RK4)."""
    x = _states(np.random.default_rng(1), 1)[0]
    d = np.radians([5, -5, 3, -3, 2, -2, 1, -1.0])

    def run(dt, n):
        p = fl.NumpyPlant(V0, dt=dt)
        y = x.copy()
        for k in range(n):
            y = p.rk4(y, d, k * dt)
        return y

    exact = run(0.5 / 64, 64)
    e1 = np.abs(run(0.5, 1) - exact)[9:12].max()
    e2 = np.abs(run(0.25, 2) - exact)[9:12].max()
    assert 8.0 < e1 / e2 < 64.0


@needs_cc
def test_library_cache_is_keyed_by_the_vehicle(vehicle):
    """Inertia and disturbance are parameters (one library); another vehicle or generator is another one."""
    a = codegen.build_plant(vehicle, vehicle, 1.3 * vehicle.inertia, verbose=False)
    b = codegen.build_plant(vehicle, vehicle, 0.7 * vehicle.inertia, disturbance_scale=0.0, verbose=False)
    assert a.library == b.library and not np.array_equal(a.parameters, b.parameters)
    other = vehicle.replace(S=1.1 * vehicle.S)
    assert codegen.build_plant(vehicle, other, verbose=False).library != a.library
    assert codegen.build_plant(other, vehicle, verbose=False).library != a.library   # the allocator's vehicle too
    src = codegen.generate_c(a.functions)
    assert codegen.compile_library(src, verbose=False) == (a.library, 0.0)           # from the disk cache
    assert a.library.parent == codegen.cache_dir()
    assert a.library.name.startswith(f"rlv_fl_v{codegen.GENERATOR_VERSION}_")


@needs_cc
def test_table_vehicle_compiles_and_agrees(rng):
    """A vehicle with casadi B-spline aero and moment tables (the data-file option) compiles too."""
    from rlv_igc.vehicle import FULL_TABLE_PATH, load_aero_table
    from rlv_igc.vehicle import TableMomentModel

    tab = load_aero_table(FULL_TABLE_PATH)
    lin = V0.moments
    vt = V0.replace(aero=tab, moments=TableMomentModel(tab, lin.Cl_p, lin.Cl_r, lin.Cm_q, lin.Cn_p, lin.Cn_r,
                                                       lin.b, lin.c))
    comp = codegen.build_plant(vt, vt, verbose=False)
    ref = fl.NumpyPlant(vt, vt)
    for x in _states(rng, 5):
        d = np.radians(rng.uniform(-40, 40, 8))
        inc, inc_ref = comp.rk4(x, d, 1.0) - x, ref.rk4(x, d, 1.0) - x
        np.testing.assert_allclose(inc, inc_ref, rtol=LOCKSTEP_REL, atol=LOCKSTEP_REL * np.abs(inc_ref).max())
        np.testing.assert_allclose(comp.alloc_terms(x)[1], ref.alloc_terms(x)[1], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(comp.path(x), ref.path(x), rtol=LOCKSTEP_REL)


@needs_cc
def test_compile_error_is_reported():
    with pytest.raises(RuntimeError, match="failed"):
        codegen.compile_library("this is not C;", verbose=False)


def test_inertia_shape_is_checked(vehicle):
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        codegen.truth_parameters(vehicle, np.eye(2))


# ---------------------------------------------------------------- controller twin
def _drive(preset, n, lockstep):
    """Reference controller on the control-oriented plant (17)-(18); the twin sees the same inputs."""
    I = V0.inertia
    ref = make_controller(I, preset)
    P = fl.controller_params(ref)
    S = fl.controller_state(ref)
    M = np.empty(3)
    diag = np.empty(fl.N_CTRL_DIAG)
    Th = np.radians([30.0, 0.5, -2.0])
    w = np.array([0.01, -0.02, 0.005])
    out = {"M": [], "M_ref": [], "diag": [], "diag_ref": [], "S": [], "S_ref": []}
    for k in range(n):
        t = k * DT
        tc = np.radians([30.6 + 2 * np.sin(0.3 * t), 0.0, 10 * np.sin(0.1 * t)])
        tcd = np.radians([0.6 * np.cos(0.3 * t), 0.0, np.cos(0.1 * t)])
        if lockstep:
            S = fl.controller_state(ref)
        Mr = ref.step(t, Th, w, tc, tcd)
        assert fl.controller_step(P, S, Th, w, tc, tcd, M, diag) == fl.STATUS_OK
        st = ref.state
        out["M"].append(M.copy())
        out["M_ref"].append(Mr)
        out["diag"].append(diag.copy())
        out["diag_ref"].append(np.concatenate([st.omega_star, st.omega_star_dot, st.sigma_o, st.sigma_i,
                                               st.dF1_hat, st.dF2_hat, st.x2o, st.x2i]))
        out["S"].append(S.copy())
        out["S_ref"].append(fl.controller_state(ref))
        Td, wd = control_oriented_rhs(Th, w, Mr, 1.3 * I, dD=paper_disturbance(t))
        Th = Th + DT * Td
        w = w + DT * wd
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_controller_twin_lockstep(preset):
    """Each of 3000 samples from the reference's state: M, diagnostics and new state to LOCKSTEP_REL."""
    o = _drive(preset, 3000, lockstep=True)
    scale_M = np.abs(o["M_ref"]).max(axis=1, keepdims=True)
    assert np.all(np.abs(o["M"] - o["M_ref"]) <= LOCKSTEP_REL * scale_M)
    # each diagnostic against its run-wide size (sigma_i = omega - omega* cancels)
    d, dr = o["diag"].reshape(-1, 8, 3), o["diag_ref"].reshape(-1, 8, 3)
    scale_d = np.abs(dr).max(axis=(0, 2), keepdims=True)
    assert np.all(np.abs(d - dr) <= LOCKSTEP_REL * scale_d)
    scale_S = np.abs(o["S_ref"]).max(axis=0, keepdims=True)
    assert np.all(np.abs(o["S"] - o["S_ref"]) <= LOCKSTEP_REL * scale_S + 1e-300)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_controller_twin_free_running(preset):
    """Without re-synchronisation: LOCKSTEP_REL until the observers slide (first 100 samples)."""
    o = _drive(preset, 100, lockstep=False)
    scale = np.abs(o["M_ref"]).max()
    np.testing.assert_allclose(o["M"], o["M_ref"], rtol=0, atol=LOCKSTEP_REL * scale)
    np.testing.assert_allclose(o["S"], o["S_ref"], rtol=0, atol=LOCKSTEP_REL * np.abs(o["S_ref"]).max())


def test_controller_twin_error_codes():
    ref = make_controller(V0.inertia, "tuned")
    P, S = fl.controller_params(ref), fl.controller_state(ref)
    M, diag = np.zeros(3), np.zeros(fl.N_CTRL_DIAG)
    z = np.zeros(3)
    S0 = S.copy()
    bad = np.array([0.5, math.radians(86.0), 0.0])
    with pytest.raises(SingularityError):
        ref.step(0.0, bad, z, z, z)
    assert fl.controller_step(P, S, bad, z, z, z, M, diag) == fl.STATUS_SINGULARITY
    nan = np.array([0.5, 0.0, np.nan])
    with pytest.raises(NonFiniteError):
        ref.step(0.0, nan, z, z, z)
    assert fl.controller_step(P, S, nan, z, z, z, M, diag) == fl.STATUS_NONFINITE
    assert fl.controller_step(P, S, z, z, z, nan, M, diag) == fl.STATUS_NONFINITE
    np.testing.assert_array_equal(S, S0)          # state untouched on error


def test_controller_params_need_a_controller():
    with pytest.raises(TypeError, match="AttitudeController"):
        fl.controller_params(object())


# ---------------------------------------------------------------- whole loop
def _pair(preset="tuned", factor=1.3, **kw):
    fast = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, preset), inertia_true=factor * V0.inertia,
                               verbose=False, **kw)
    ref = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, preset), inertia_true=factor * V0.inertia,
                              backend="numpy", **kw)
    return fast, ref


_COMPARED = [name for name, _ in fl.RECORD_FIELDS if name != "alloc_iterations"]


def _assert_rows_close(a, b, rtol):
    """Record rows agree field by field, relative to each field's size in the run."""
    va, vb = fl.record_views(a), fl.record_views(b)
    for name in _COMPARED:
        nan = np.isnan(vb[name])          # delta_rate: NaN with ideal surfaces, in both
        assert np.array_equal(nan, np.isnan(va[name])), name
        if nan.all():
            continue
        if name == "alloc_residual":      # ~0 when attained: compare against the moment size
            scale = np.abs(vb["M_cmd"]).max()
        else:
            scale = np.abs(vb[name][~nan]).max()
        err = np.abs(va[name][~nan] - vb[name][~nan]).max()
        assert err <= rtol * scale, f"{name}: {err:.3e} > {rtol:g} * {scale:.3e}"


def _lockstep(fast, ref, n, Tc, Tcd, x_err=None):
    """Run the reference sample by sample; before each, load its state into the kernel."""
    ref.reset(X0)
    fast_rows, ref_rows, x_fast, x_ref = [], [], [], []
    for k in range(n):
        fast.load(ref.x, ref.k, fl.controller_state(ref.controller), ref._warm)
        e = None if x_err is None else x_err[k:k + 1]
        rf = fast.run(Tc[k:k + 1], Tcd[k:k + 1], x_err=e)
        rr = ref.run(Tc[k:k + 1], Tcd[k:k + 1], x_err=e)
        assert rf.status == rr.status == fl.STATUS_OK
        fast_rows.append(rf.raw[0])
        ref_rows.append(rr.raw[0])
        x_fast.append(fast.x.copy())
        x_ref.append(ref.x.copy())
    return np.array(fast_rows), np.array(ref_rows), np.array(x_fast), np.array(x_ref)


@needs_cc
@pytest.mark.parametrize("factor", [1.3, 0.7])
def test_kernel_matches_reference_lockstep(factor):
    """2 s of flight from the paper's entry state, every sample to LOCKSTEP_REL (records and next state)."""
    fast, ref = _pair(factor=factor)
    n = 400
    Tc, Tcd = _command(n)
    a, b, xa, xb = _lockstep(fast, ref, n, Tc, Tcd)
    _assert_rows_close(a, b, LOCKSTEP_REL)
    inc_a, inc_b = xa - b[:, fl.RECORD_SLICES["x"]], xb - b[:, fl.RECORD_SLICES["x"]]
    np.testing.assert_allclose(inc_a, inc_b, rtol=0, atol=LOCKSTEP_REL * np.abs(inc_b).max(axis=0).max())


@needs_cc
def test_kernel_matches_reference_with_the_eq13_command_correction():
    """Eq. (13) read as Theta*_dot = u* + k (Theta* - Theta) (errata C2): kernel and reference agree
    sample by sample, and the correction is what reaches the controller."""
    fast, ref = _pair(command_gain=(0.5, 0.0, 0.5))
    n = 200
    Tc, Tcd = _command(n)
    a, b, xa, xb = _lockstep(fast, ref, n, Tc, Tcd)
    _assert_rows_close(a, b, LOCKSTEP_REL)
    rv = fl.record_views(b)
    expected = Tcd + np.array([0.5, 0.0, 0.5]) * (Tc - rv["x"][:, 6:9])
    np.testing.assert_allclose(rv["Theta_cmd_dot"], expected, rtol=0,
                               atol=LOCKSTEP_REL * np.abs(expected).max())
    assert np.max(np.abs(rv["Theta_cmd_dot"] - Tcd)) > 1e-6               # the correction is active
    with pytest.raises(ValueError, match="command_gain must be 3 finite numbers >= 0"):
        fl.ClosedLoopKernel(V0, make_controller(V0.inertia), command_gain=(-1.0, 0.0, 0.0), backend="numpy")


@needs_cc
def test_kernel_matches_reference_saturated_and_failures():
    """Limits of +-8 deg and a 6 deg alpha step: 95 of 200 samples saturate; one failed, one stuck surface."""
    lim = np.full(8, math.radians(8.0))
    fast, ref = _pair(failed=[0], stuck={5: math.radians(2.0)}, lower=-lim, upper=lim)
    n = 200
    Tc, Tcd = _command(n)
    Tc[:, 0] += math.radians(6.0)
    a, b, xa, xb = _lockstep(fast, ref, n, Tc, Tcd)
    status = fl.record_views(b)["alloc_status"]
    assert np.any(status == 1) and np.any(status == 0)     # both saturated and attained samples
    assert np.all(fl.record_views(a)["delta"][:, 0] == 0.0)
    np.testing.assert_array_equal(fl.record_views(a)["delta"][:, 5], math.radians(2.0))
    _assert_rows_close(a, b, LOCKSTEP_REL)


def _closed_form(B, m, lo, hi):
    delta = np.full(B.shape[1], np.nan)
    k = B.shape[1]
    ok = fl._interior_allocation_full(B, m, np.eye(k), lo, hi, np.empty((k, 3)), delta)
    return ok, delta


def test_closed_form_allocation_accepts_only_strictly_inside_the_limits():
    """The closed form of (34) without failed surfaces, delta* = W^-1 B^T (B W^-1 B^T)^-1 m, on +-1
    limits: demands of -5 and +5 per surface (in B's row space, so delta* is exactly that) are
    refused, at the lower and at the upper limit; the active set saturates them instead; 0.5 per
    surface is accepted as it is."""
    k = fl.N_DELTA
    j = np.arange(k, dtype=float)
    B = np.vstack([np.ones(k), j - j.mean(), (-1.0) ** j])   # full row rank, ones in its row space
    lo, hi = -np.ones(k), np.ones(k)
    for per_surface, side in ((-5.0, lo), (5.0, hi)):
        m = B @ np.full(k, per_surface)
        ok, delta = _closed_form(B, m, lo, hi)
        assert not ok and np.all(np.isnan(delta)), per_surface      # refused, delta untouched
        res = allocate_active_set(B, m, lo, hi)
        np.testing.assert_allclose(res.delta, side, rtol=0, atol=1e-9)     # saturated, rad
    m = B @ np.full(k, 0.5)
    ok, delta = _closed_form(B, m, lo, hi)
    assert ok
    np.testing.assert_allclose(delta, 0.5, rtol=0, atol=1e-12)


@needs_cc
@pytest.mark.parametrize("limits_deg, step_deg, side", [((-4.0, 4.0), 6.0, "lower"),
                                                         ((-6.0, 2.0), -6.0, "upper")],
                         ids=["to-lower-limits", "to-upper-limits"])
def test_kernel_matches_reference_saturated_without_failures(limits_deg, step_deg, side):
    """No failed or stuck surface (the kernel's closed-form path is tried first on every sample):
    a 6 deg alpha step on narrow limits drives surfaces to their lower (resp. upper) limits on many
    samples, where the unconstrained optimum lies beyond them; kernel and reference agree sample by
    sample and no deflection leaves the box."""
    lo, hi = (np.full(8, math.radians(d)) for d in limits_deg)
    fast, ref = _pair(lower=lo, upper=hi)
    n = 200
    Tc, Tcd = _command(n)
    Tc[:, 0] += math.radians(step_deg)
    a, b, xa, xb = _lockstep(fast, ref, n, Tc, Tcd)
    _assert_rows_close(a, b, 1e-10)
    d = fl.record_views(a)["delta"]
    assert np.all(d >= lo - 1e-12) and np.all(d <= hi + 1e-12)           # rad
    at = np.isclose(d, lo if side == "lower" else hi, rtol=0, atol=1e-9)
    assert at.any(axis=1).sum() >= 20, at.any(axis=1).sum()              # samples at that limit


@needs_cc
def test_kernel_free_running_stays_in_the_rounding_envelope():
    """Whole intervals without re-synchronisation: the flight is the same to rounding."""
    fast, ref = _pair()
    n = 400
    Tc, Tcd = _command(n)
    fast.reset(X0)
    ref.reset(X0)
    ra = fast.run(Tc[:200], Tcd[:200])
    rb = fast.run(Tc[200:], Tcd[200:])            # two guidance intervals
    rr = ref.run(Tc, Tcd)
    assert ra.ok and rb.ok and rr.ok and fast.k == ref.k == n
    a = np.vstack([ra.raw, rb.raw])
    va, vb = fl.record_views(a), fl.record_views(rr.raw)
    # states: each column within 1e-9 of its size (measured 1e-11 for the rates, 1e-17 for h)
    assert np.all(np.abs(va["x"] - vb["x"]) <= 1e-9 * np.abs(vb["x"]).max(axis=0))
    assert np.abs(va["M_cmd"] - vb["M_cmd"]).max() <= 1e-6 * np.abs(vb["M_cmd"]).max()
    assert np.abs(va["delta"] - vb["delta"]).max() <= 1e-6 * np.abs(vb["delta"]).max()
    # one call of 400 samples is the same as two of 200 (state carried exactly)
    one, _ = _pair()
    one.reset(X0)
    np.testing.assert_array_equal(one.run(Tc, Tcd).raw, a)
    np.testing.assert_array_equal(one.x, fast.x)


@needs_cc
def test_casadi_fallback_backend_agrees():
    fast, _ = _pair()
    cas = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, "tuned"), inertia_true=1.3 * V0.inertia,
                              backend="casadi")
    assert cas.backend == "casadi" and not cas.plant.compiled
    Tc, Tcd = _command(20)
    fast.reset(X0)
    cas.reset(X0)
    a, b = fast.run(Tc, Tcd), cas.run(Tc, Tcd)
    _assert_rows_close(a.raw, b.raw, LOCKSTEP_REL)


@needs_cc
def test_stop_below_h_min():
    fast, ref = _pair(h_min=X0[0] - 1.0)          # h_dot = V sin(gamma0) = -90 ft/s
    Tc, Tcd = _command(50)
    for loop in (fast, ref):
        loop.reset(X0)
        r = loop.run(Tc, Tcd)
        assert r.status == fl.STATUS_H_MIN and r.reason == "below h_min"
        assert r.n_done == 3 and loop.k == 3 and loop.x[0] < X0[0] - 1.0
        assert np.all(np.isfinite(r.records["M"]))


@needs_cc
def test_stop_on_singularity_keeps_state():
    fast, ref = _pair()
    x = X0.copy()
    x[7] = math.radians(86.0)
    Tc, Tcd = _command(10)
    for loop in (fast, ref):
        loop.reset(x)
        S0 = loop.controller_state.copy()
        r = loop.run(Tc, Tcd)
        assert r.status == fl.STATUS_SINGULARITY and r.n_done == 0 and loop.k == 0
        np.testing.assert_array_equal(loop.x, x)
    np.testing.assert_array_equal(fast.controller_state, S0)


@needs_cc
def test_stop_on_non_finite_command_keeps_consistent_state():
    fast, _ = _pair()
    Tc, Tcd = _command(10)
    Tc[6, 2] = np.nan
    fast.reset(X0)
    r = fast.run(Tc, Tcd)
    assert r.status == fl.STATUS_NONFINITE and r.n_done == 6 and fast.k == 6
    clean, _ = _pair()
    clean.reset(X0)
    rc = clean.run(Tc[:6], Tcd[:6])                 # the same 6 samples, no NaN
    np.testing.assert_array_equal(fast.x, clean.x)
    np.testing.assert_array_equal(fast.controller_state, clean.controller_state)
    np.testing.assert_array_equal(r.raw[:6], rc.raw)


@needs_cc
def test_stop_on_allocation_failure():
    fast, ref = _pair(failed=list(range(8)))
    Tc, Tcd = _command(5)
    for loop in (fast, ref):
        loop.reset(X0)
        r = loop.run(Tc, Tcd)
        assert r.status == fl.STATUS_ALLOCATION and r.n_done == 0
        assert fl.ALLOC_CODES[int(r.raw[0, fl.RECORD_SLICES["alloc_status"].start])] is Status.NO_AUTHORITY


@needs_cc
def test_run_writes_into_a_flight_buffer():
    fast, _ = _pair()
    buf = fl.new_records(300)
    Tc, Tcd = _command(300)
    fast.reset(X0)
    for i in range(3):
        r = fast.run(Tc[100 * i:100 * (i + 1)], Tcd[100 * i:100 * (i + 1)], out=buf[100 * i:])
        assert r.ok
    v = fl.record_views(buf)
    np.testing.assert_allclose(v["t"], np.arange(300) * DT, rtol=0, atol=1e-12)
    assert np.all(np.isfinite(buf))
    assert np.abs(v["delta"]).max() <= math.radians(40.0)


def test_input_checks():
    loop = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, "tuned"), backend="numpy")
    with pytest.raises(RuntimeError, match="reset"):
        loop.run(np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"shape \(12,\)"):
        loop.reset(np.zeros(6))
    loop.reset(X0)
    with pytest.raises(ValueError, match="same shape"):
        loop.run(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="backend"):
        fl.ClosedLoopKernel(V0, make_controller(V0.inertia), backend="fortran")
    with pytest.raises(RuntimeError, match="compiled"):
        loop.load(X0, 0)


# ---------------------------------------------------------------- the navigated state in the 5 ms loop
def _nav_errors(n, scale=50.0, seed=3):
    """A seeded navigation-error stream of n samples, ``scale`` x the default sizes (so it shows)."""
    from rlv_igc.navigation.navstate import NAVIGATION_ERROR, Navigator

    return scale * Navigator(NAVIGATION_ERROR, DT, seed).ahead(n)


@needs_cc
def test_kernel_matches_reference_lockstep_with_a_navigation_error():
    fast, ref = _pair()
    n = 400
    Tc, Tcd = _command(n)
    a, b, xa, xb = _lockstep(fast, ref, n, Tc, Tcd, x_err=_nav_errors(n))
    _assert_rows_close(a, b, LOCKSTEP_REL)
    inc_a, inc_b = xa - b[:, fl.RECORD_SLICES["x"]], xb - b[:, fl.RECORD_SLICES["x"]]
    np.testing.assert_allclose(inc_a, inc_b, rtol=0, atol=LOCKSTEP_REL * np.abs(inc_b).max(axis=0).max())


@needs_cc
def test_a_zero_navigation_error_is_the_truth_bit_for_bit():
    n = 300
    Tc, Tcd = _command(n)
    runs = []
    for x_err in (None, np.zeros((n, 12))):
        k = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, "tuned"), verbose=False)
        k.reset(X0)
        runs.append(k.run(Tc, Tcd, x_err=x_err).raw.copy())
    assert np.array_equal(runs[0], runs[1])


@needs_cc
def test_the_loop_regulates_the_navigated_attitude_not_the_truth():
    # a constant 0.5 deg error on the navigated alpha: the controller drives the navigated alpha
    # to the command, so the truth settles 0.5 deg below it; the record keeps the truth
    n = 4000                                      # 20 s
    Tc = np.tile([ALPHA0, 0.0, 0.0], (n, 1))
    Tcd = np.zeros((n, 3))
    E = np.zeros((n, 12))
    E[:, 6] = math.radians(0.5)
    out = {}
    for name, x_err in (("truth", None), ("biased", E)):
        k = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, "tuned"), verbose=False)
        k.reset(X0)
        res = k.run(Tc, Tcd, x_err=x_err)
        assert res.ok
        out[name] = fl.record_views(res.raw)["x"][:, 6]
    last = slice(-400, None)                      # the last 2 s
    tol = math.radians(0.03)                      # the loop's tracking accuracy (tolerances.py)
    assert np.abs(out["truth"][last] - ALPHA0).max() < tol
    assert np.abs(out["biased"][last] - (ALPHA0 - math.radians(0.5))).max() < tol


def test_navigation_error_input_is_checked_and_leaves_the_kernel_as_it_was():
    loop = fl.ClosedLoopKernel(V0, make_controller(V0.inertia, "tuned"), backend="numpy")
    loop.reset(X0)
    Tc, Tcd = _command(3)
    with pytest.raises(ValueError, match=r"x_err must have shape \(3, 12\)"):
        loop.run(Tc, Tcd, x_err=np.zeros((2, 12)))
    bad = np.zeros((3, 12))
    bad[1, 6] = np.nan
    with pytest.raises(NonFiniteError, match="x_err"):
        loop.run(Tc, Tcd, x_err=bad)
    assert loop.k == 0 and np.array_equal(loop.x, X0)
