"""The active-set Newton warm re-solve (rlv_igc.gpm.newton, issue 20): the
same KKT point as IPOPT, published optima, the first-order test checked
independently, and a failed attempt handed to IPOPT."""

import casadi as ca
import numpy as np
import pytest

from rlv_igc import gpm
from rlv_igc import guidance as G
from rlv_igc.errors import DomainError, UnknownNameError
from rlv_igc.gpm import examples as ex
from rlv_igc.gpm.newton import ACTIVE_TOL, NEWTON_FAILURES, NEWTON_STATUS, WarmNewton
from rlv_igc.vehicle import load_vehicle


@pytest.fixture(scope="module")
def brach():
    tr = gpm.GaussPseudospectral(ex.brachistochrone(), gpm.Mesh.uniform(4, 6))
    return tr, tr.solve(p=[10.0])


def kkt_residual(tr, sol):
    """(stationarity, primal infeasibility) of a Solution's NLP vector and
    multipliers, from the transcription's casadi graph differentiated here
    (MX AD of f and g: not the exact derivative functions Newton uses)."""
    w, p = tr._nlp["x"], tr._nlp["p"]
    lam = ca.MX.sym("lam", tr.n_con)
    grad = ca.gradient(tr._nlp["f"] + ca.dot(lam, tr._nlp["g"]), w)
    lag_grad = ca.Function("lg", [w, p, lam], [grad, tr._nlp["g"]])
    gl, g = lag_grad(sol.nlp["w"], sol.p, sol.nlp["lam_g"])
    lbw, lbg, ubw, ubg = tr._default_bounds
    g = np.asarray(g).ravel()
    stat = np.max(np.abs(np.asarray(gl).ravel() + sol.nlp["lam_x"]))
    prim = max(np.max(np.maximum(lbg - g, 0.0)), np.max(np.maximum(g - ubg, 0.0)))
    return float(stat), float(prim)


def test_newton_resolve_reaches_the_published_optimum(brach):
    """A new final x from the previous optimum and its multipliers: Newton
    converges, to the closed-form brachistochrone time and IPOPT's point."""
    tr, sol0 = brach
    newton = tr.solve(p=[9.5], guess=sol0, warm_start_multipliers=True, method="newton")
    ipopt = tr.solve(p=[9.5], guess=sol0, warm_start_multipliers=True)
    assert newton.success and newton.status == NEWTON_STATUS, newton.message
    assert newton.stats["method"] == "newton" and ipopt.stats["method"] == "ipopt"
    assert newton.tf == pytest.approx(ex.brachistochrone_time(9.5, 5.0), rel=1e-6)
    np.testing.assert_allclose(newton.nlp["w"], ipopt.nlp["w"], atol=1e-6)
    # both converged (IPOPT to tol 1e-8, Newton to 1e-9, scaled NLP): the same cost to
    # 10x their tolerances, not to rounding
    assert newton.cost == pytest.approx(ipopt.cost, rel=1e-7)
    stat, prim = kkt_residual(tr, newton)
    assert stat < 1e-8 and prim < 1e-8
    assert newton.stats["iterations"] >= 1


def test_a_failed_attempt_is_solved_by_ipopt(brach):
    """A Newton that may take no step cannot reach the new optimum: IPOPT
    solves, and the stats say so (the attempt's time is in the wall time)."""
    tr, sol0 = brach
    keep = tr._newton_solver
    tr._newton_solver = WarmNewton(tr, max_iter=0)
    try:
        sol = tr.solve(p=[9.5], guess=sol0, warm_start_multipliers=True, method="newton")
    finally:
        tr._newton_solver = keep
    assert sol.success and sol.status == "Solve_Succeeded"
    assert sol.stats["method"] == "ipopt" and sol.stats["newton_status"] == "Newton_Max_Iter"
    assert sol.tf == pytest.approx(ex.brachistochrone_time(9.5, 5.0), rel=1e-6)


def test_newton_needs_multipliers(brach):
    """A cold start (no multipliers) is IPOPT's, and Newton says why it did not run."""
    tr, sol0 = brach
    cold = tr.solve(p=[9.5], guess=sol0, method="newton")
    assert cold.success and cold.stats["method"] == "ipopt" and cold.stats["newton_status"] is None
    lbw, lbg, ubw, ubg = tr._default_bounds
    out = WarmNewton(tr).solve(np.array([9.5]), sol0.nlp["w"], None, None, lbw, lbg, ubw, ubg)
    assert not out["success"] and out["status"] == "Newton_No_Multipliers"
    assert out["status"] in NEWTON_FAILURES


def test_a_bound_that_would_be_left_is_released(brach):
    """The start marks the first LG point's x >= 0 bound active (IPOPT's
    multiplier -0.0044 at a slack of 6e-7); with it held, the bound's
    multiplier comes out with the wrong sign, so the working-set update
    releases it and Newton converges to the free optimum, with a valid
    sign on every bound still held."""
    tr, sol0 = brach
    lbw, lbg, ubw, ubg = tr._default_bounds
    lx0, w0 = sol0.nlp["lam_x"], sol0.nlp["w"]
    start = (lbw != ubw) & (lx0 < -ACTIVE_TOL) & (-lx0 > w0 - lbw)   # held at the start
    assert start.sum() >= 1                                          # (the x >= 0 bound)
    sol = tr.solve(p=[10.0], guess=sol0, warm_start_multipliers=True, method="newton")
    assert sol.success and sol.stats["method"] == "newton", sol.stats
    # released: no multiplier left on it, and the point strictly inside the bound
    assert np.all(sol.nlp["lam_x"][start] == 0.0) and np.all(sol.nlp["w"][start] > lbw[start])
    held_lo = (lbw != ubw) & (sol.nlp["lam_x"] != 0.0)
    assert np.all(sol.nlp["lam_x"][held_lo] <= 0.0)
    np.testing.assert_allclose(sol.nlp["w"], sol0.nlp["w"], atol=1e-5)


def test_bad_method_names_are_refused(brach):
    tr, sol0 = brach
    with pytest.raises(UnknownNameError, match="method must be one of"):
        tr.solve(p=[9.5], guess=sol0, method="sqp")


def test_newton_needs_exact_derivatives():
    tr = gpm.GaussPseudospectral(ex.brachistochrone(), gpm.Mesh.uniform(2, 4), graph="MX")
    with pytest.raises(DomainError, match="exact derivatives"):
        WarmNewton(tr)


# --- the reentry re-solves ---------------------------------------------------------

@pytest.fixture(scope="module")
def reentry():
    vehicle = load_vehicle()
    ref = G.solve_offline(vehicle, "original")
    return (ref, G.OnlineGuidance(vehicle, ref, resolver="ipopt"),
            G.OnlineGuidance(vehicle, ref, resolver="newton"))


def test_reentry_resolves_agree_with_ipopt(reentry):
    """Along the Step-1 optimum, the on-line re-solves by Newton and by IPOPT
    command the same attitude over the next guidance period (to 1e-4 deg,
    far below the 5 ms loop's tracking errors of ~1e-3 deg), with the same
    final time, and the Newton results pass an independent KKT check."""
    ref, ipopt, newton = reentry
    for tk in (30.0, 31.0, 32.0, 200.0, 201.0):
        xk = ref.interpolate([tk])[0][:, 0]
        a, b = ipopt.resolve(tk, xk), newton.resolve(tk, xk)
        assert a.success and b.success, (a.message, b.message)
        t = tk + np.linspace(0.0, 1.0, 11)
        ca_, cb = ipopt.commands(t), newton.commands(t)
        assert np.rad2deg(np.max(np.abs(ca_.alpha - cb.alpha))) < 1e-4
        assert np.rad2deg(np.max(np.abs(ca_.sigma - cb.sigma))) < 1e-4
        assert b.tf == pytest.approx(a.tf, abs=1e-3)
        if b.stats["method"] == "newton":
            stat, prim = kkt_residual(newton.transcription, b)
            assert stat < 1e-7 and prim < 1e-7
    methods = [h["method"] for h in newton.history]
    assert methods.count("newton") >= 3, methods        # measured: 5 of 5
    assert set(h["method"] for h in ipopt.history) == {"ipopt"}


def test_newton_is_the_default_resolver(reentry):
    """Since issue 20 the on-line guidance and the flight cases solve warm
    re-solves by Newton unless told otherwise."""
    from rlv_igc.simulation.case import RESOLVERS
    from rlv_igc.simulation.runs import named_flight_case
    assert reentry[2].resolver == "newton" and RESOLVERS[0] == "newton"
    assert named_flight_case("case1/+0.3").resolver == "newton"


def test_resolver_names_are_checked(reentry):
    ref = reentry[0]
    with pytest.raises(UnknownNameError, match="resolver must be one of"):
        G.OnlineGuidance(load_vehicle(), ref, resolver="fast", prime=False)
    from rlv_igc.simulation.runs import named_flight_case
    with pytest.raises(DomainError, match="resolver"):
        named_flight_case("case1/+0.3").replace(resolver="fast")


def test_campaigns_record_the_resolver_and_old_stores_replay_by_ipopt():
    """A campaign records the resolver unless it is IPOPT: the stores flown
    before the Newton re-solve have no such setting, read back as IPOPT's
    and replay as they were flown (and a default campaign does not resume
    into them)."""
    import json
    from pathlib import Path

    from rlv_igc.campaign import CampaignSpec
    from rlv_igc.campaign.runner import campaign_case

    assert CampaignSpec(4).settings()["resolver"] == "newton"
    old = CampaignSpec(4, resolver="ipopt").settings()
    assert "resolver" not in old and CampaignSpec.from_settings(old).resolver == "ipopt"
    assert CampaignSpec.from_settings(CampaignSpec(4).settings()) == CampaignSpec(4)
    assert campaign_case(CampaignSpec(4, resolver="ipopt"), 1).resolver == "ipopt"
    assert campaign_case(CampaignSpec(4), 1).resolver == "newton"
    stored = Path(__file__).resolve().parents[1] / "rlv_igc/data/campaigns/case1-robust/campaign.json"
    assert CampaignSpec.from_settings(json.loads(stored.read_text())).resolver == "ipopt"
    with pytest.raises(DomainError, match="resolver must be one of"):
        CampaignSpec(4, resolver="fast")


@pytest.mark.skipif(not __import__("rlv_igc.compiler").compiler.compiler_available(),
                    reason="no C compiler")
def test_compiled_derivatives_give_the_virtual_machines_numbers(reentry):
    """The generated-C derivatives (the default with a compiler) and casadi's
    virtual machine take the same Newton decisions to the same point on the
    reentry re-solves (IEEE arithmetic, no fast-math: equal to 1e-12 relative,
    measured bit-equal)."""
    ref, _, newton = reentry
    tr = newton.transcription
    compiled, vm = WarmNewton(tr), WarmNewton(tr, compiled=False)
    assert compiled.compiled and not vm.compiled
    lbw, lbg, ubw, ubg = tr._default_bounds
    for tk in (30.0, 200.0):
        xk = ref.interpolate([tk])[0][:, 0]
        sol = newton.resolve(tk, xk)
        w0, lam_g, lam_x = sol.nlp["w"], sol.nlp["lam_g"], sol.nlp["lam_x"]
        p = np.array(sol.p, dtype=float)
        a = compiled.solve(p, w0 * (1 + 1e-6), lam_g, lam_x, lbw, lbg, ubw, ubg)
        b = vm.solve(p, w0 * (1 + 1e-6), lam_g, lam_x, lbw, lbg, ubw, ubg)
        assert (a["status"], a["iterations"]) == (b["status"], b["iterations"])
        assert a["success"], a["status"]
        np.testing.assert_allclose(a["x"], b["x"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(a["lam_g"], b["lam_g"], rtol=1e-10, atol=1e-12)


def test_compiled_true_without_a_compiler_says_so(brach, monkeypatch, tmp_path):
    """``compiled=True`` needs a compiler: a RuntimeError naming it; the default
    falls back to the virtual machine."""
    tr, _ = brach
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("RLV_IGC_CACHE", str(tmp_path / "cache"))
    with pytest.raises(RuntimeError, match="no C compiler"):
        WarmNewton(tr, compiled=True)
    assert WarmNewton(tr).compiled is False


def test_the_symmetric_product_kernel_equals_scipys():
    """The numba K x of the refinement against the readable sparse reference."""
    import scipy.sparse as sp
    from rlv_igc.gpm._kernels import symmetric_product
    rng = np.random.default_rng(7)
    a = sp.random(60, 60, density=0.1, random_state=7, format="csc")
    ku = sp.triu(a + a.T + sp.identity(60), format="coo")
    x, y = rng.normal(size=60), np.empty(60)
    symmetric_product(ku.row.astype(np.int64), ku.col.astype(np.int64), ku.data, x, y)
    ref = ku @ x + ku.T @ x - ku.diagonal() * x
    np.testing.assert_allclose(y, ref, rtol=1e-13, atol=1e-13)


def test_importing_gpm_does_not_import_numba():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-c", "import sys, rlv_igc.gpm; print('numba' in sys.modules)"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_priming_builds_the_resolver_before_the_first_timed_re_solve(reentry):
    """The Newton re-solver (its compiled derivatives: seconds on a cold cache; its
    numba kernel: ~0.4 s at the first call) is built while the guidance is
    constructed, not inside the first timed re-solve (bench_guidance's slowest
    warm re-solve was the first one, 1,020 ms, before)."""
    from rlv_igc.gpm._kernels import symmetric_product
    _, ipopt, newton = reentry
    assert newton.transcription._newton_solver is not None
    assert ipopt.transcription._newton_solver is None
    assert symmetric_product.signatures           # the numba kernel compiled (or loaded) too
    with pytest.raises(UnknownNameError, match="method must be one of"):
        newton.transcription.prepare("sqp")
