"""Speed of the reentry guidance NLP (issue 3, item 5): cold, warm, retarget.

Run: ``.venv/bin/python benchmarks/bench_guidance.py [--quick]``.

Measures, on this machine (CPU model printed):

* cold solves: the off-line Step-1 solve with hp refinement, and one solve
  of the online-mesh NLP from the simulated initial guess (median of runs);
* warm re-solves as the online guidance uses them
  (:class:`rlv_igc.guidance.OnlineGuidance`): the current state sampled
  along the optimal trajectory every ``DT`` s is the NLP parameter and the
  previous solution, shifted in time, the guess (primal + multipliers);
  also with a small seeded perturbation of the state, as tracking errors
  of the attitude loop would give;
* the first re-solve after a retarget (original -> retarget TAEM at
  ``t_r = 100 (1 + eps)``, Sect. 4, Case 2, eps seeded) and the ones after;
* the split of IPOPT's time between function evaluations (casadi
  ``t_proc_nlp_*``) and the rest (linear solver + IPOPT's own work);
* knobs: online mesh size, exact vs limited-memory Hessian, mu strategy,
  warm-start bound push, the active-set Newton re-solve (``resolver``).

The paper's figures (Sect. 4): 0.4-1.85 s per re-solve, mean 0.5806 s,
3.1316 s for the first solve after the retarget. Targets of issue 3:
median warm re-solve <= 30 ms, slowest incl. retarget <= 300 ms, cold <= 2 s.
"""

import argparse
import platform
import time

import numpy as np

from rlv_igc import gpm
from rlv_igc import guidance as G
from rlv_igc.vehicle import load_vehicle
from rlv_igc.machine import cpu_model

SEED = 20261213  # the project's recorded seed (tests/conftest.py)
PAPER_MEAN, PAPER_MAX, PAPER_RETARGET = 0.5806, 1.85, 3.1316  # s, Sect. 4
FUN_KEYS = ("nlp_f", "nlp_g", "nlp_grad", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")



def split(stats):
    """(function-evaluation seconds, total IPOPT seconds) of one solve, wall clock."""
    fun = sum(stats.get(f"t_wall_{k}", 0.0) for k in FUN_KEYS)
    return fun, stats.get("t_wall_total", stats["wall_time"])


def run_along(vehicle, ref, *, mesh, dt, perturb=0.0, rng=None, retarget_at=None, options=None,
              warm_options=None):
    """Re-solve along ref every dt s; return per-solve records."""
    og = G.OnlineGuidance(vehicle, ref, mesh=mesh, options=options, warm_options=warm_options)
    scale = np.array([100.0, 1e-5, 1e-5, 5.0, 1e-4, 1e-4, 2e-3, 5e-3])  # ft, rad, rad, ft/s, rad...
    recs = []
    t_end = ref.tf - 3.0 * dt
    for tk in np.arange(dt, t_end, dt):
        # the state "measured" now: the last plan (or the reference) at tk
        src = og.last if og.last.t0 <= tk <= og.last.tf else ref
        xk = src.interpolate([tk])[0][:, 0]
        if perturb:
            xk = xk + perturb * scale * rng.standard_normal(8)
        taem = None
        is_rt = False
        if retarget_at is not None and tk >= retarget_at and not np.array_equal(
                og.taem, G.taem_interface("retarget")):
            taem, is_rt = "retarget", True
        if tk >= og.last.tf - dt:
            break
        start, cpu = time.perf_counter(), time.process_time()
        sol = og.resolve(tk, xk, taem=taem)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        fun, tot = split(sol.stats)
        recs.append({"t": tk, "wall": wall, "cpu": cpu, "it": sol.stats["iterations"],
                     "ok": sol.success, "fun": fun, "ipopt": tot, "retarget": is_rt, "tf": sol.tf})
    return recs


def report(name, recs):
    w = np.array([r["wall"] for r in recs])
    c = np.array([r["cpu"] for r in recs])
    it = np.array([r["it"] for r in recs])
    fails = sum(not r["ok"] for r in recs)
    fun = sum(r["fun"] for r in recs)
    tot = sum(r["ipopt"] for r in recs)
    print(f"  {name:34s} n={len(recs):4d} median {1e3 * np.median(w):7.1f} ms  mean "
          f"{1e3 * w.mean():7.1f} ms  max {1e3 * w.max():7.1f} ms  iters med {np.median(it):4.1f} "
          f"max {it.max():3d}  failed {fails}  fun-eval share {100 * fun / max(tot, 1e-12):4.1f} %")
    k = int(np.argmax(w))
    print(f"  {'':34s}        slowest at t = {recs[k]['t']:.0f} s ({recs[k]['it']} it); "
          f"CPU: median {1e3 * np.median(c):7.1f} ms  max {1e3 * c.max():7.1f} ms"
          f"  (process CPU time, less sensitive to other load on the cores)")
    return w, c


def main(quick=False):
    rng = np.random.default_rng(SEED)
    v = load_vehicle()
    print(f"CPU: {cpu_model()}  ({platform.python_implementation()} {platform.python_version()}, "
          f"seed {SEED})")
    try:
        with open("/proc/loadavg") as f:
            print(f"load average at start: {f.read().split()[0]} on {len(__import__('os').sched_getaffinity(0))} cores"
                  " (wall times below include any other load)")
    except OSError:
        pass
    dt = 10.0 if quick else 2.0
    n_cold = 1 if quick else 3

    print("\n== cold solves ==")
    offl = []
    for _ in range(n_cold):
        start = time.perf_counter()
        ref = G.solve_offline(v, "original")
        offl.append(time.perf_counter() - start)
    print(f"  offline Step 1 (hp, tol 1e-5): median {np.median(offl):.2f} s, "
          f"{len(ref.mesh_history)} mesh iterations, final mesh {ref.mesh_history[-1]['segments']} "
          f"segments, {ref.stats['total_iterations']} IPOPT iterations, status {ref.status}")
    x0 = G.augmented_initial_state(vehicle=v)
    p = G.parameter_vector(0.0, x0, "original")
    guess = G.initial_guess(v, x0, "original")
    tr = gpm.GaussPseudospectral(G.reentry_ocp(v), gpm.Mesh.uniform(*G.ONLINE_MESH))
    cold = []
    for _ in range(n_cold + 2):
        s = tr.solve(p=p, guess=guess)
        cold.append(s.stats["wall_time"])
    print(f"  one cold NLP, online mesh {G.ONLINE_MESH} from the simulated guess: median "
          f"{1e3 * np.median(cold):.0f} ms ({s.stats['iterations']} it, {s.status}); NLP build "
          f"{tr.build_time:.2f} s (once, off line)  [target cold <= 2 s: ratio "
          f"{np.median(offl) / 2.0:.2f} (offline) / {np.median(cold) / 2.0:.3f} (single NLP)]")

    print("\n== warm re-solves along the optimal trajectory (original TAEM), every "
          f"{dt:g} s ==")
    mesh = gpm.Mesh.uniform(*G.ONLINE_MESH)
    w_exact, c_exact = report(f"online mesh {G.ONLINE_MESH}, exact", run_along(v, ref, mesh=mesh, dt=dt))
    w_pert, c_pert = report("  + state perturbation (seeded)",
                    run_along(v, ref, mesh=mesh, dt=dt, perturb=1.0, rng=rng))

    print("\n== retarget (Sect. 4, Case 2) ==")
    t_r = 100.0 * (1.0 + rng.uniform(0.0, 1.0))
    recs = run_along(v, ref, mesh=mesh, dt=dt, retarget_at=t_r)
    first = [r for r in recs if r["retarget"]]
    w_rt, c_rt = report(f"retarget at t_r = {t_r:.1f} s, all", recs)
    if first:
        r = first[0]
        print(f"  first re-solve after the retarget CPU time: {1e3 * r['cpu']:.1f} ms")
        after = [q["wall"] for q in recs if q["t"] > r["t"]][:5]
        print(f"  first re-solve after the retarget: {1e3 * r['wall']:.1f} ms ({r['it']} it, ok "
              f"{r['ok']}, new tf {r['tf']:.1f} s); next five: "
              f"{', '.join(f'{1e3 * a:.1f}' for a in after)} ms")

    print("\n== against the targets and the paper ==")
    med = float(np.median(w_exact))
    slow = float(max(w_exact.max(), w_rt.max(), w_pert.max()))
    rt = first[0]["wall"] if first else float("nan")
    print(f"  median warm {1e3 * med:.1f} ms (target 30 ms: {med / 0.030:.2f}x); slowest incl. "
          f"retarget {1e3 * slow:.1f} ms (target 300 ms: {slow / 0.300:.2f}x)")
    cmed = float(np.median(c_exact))
    cslow = float(max(c_exact.max(), c_rt.max(), c_pert.max()))
    print(f"  CPU time: median warm {1e3 * cmed:.1f} ms ({cmed / 0.030:.2f}x of 30 ms); slowest "
          f"{1e3 * cslow:.1f} ms ({cslow / 0.300:.2f}x of 300 ms)")
    print(f"  ratio to the paper: mean {np.mean(w_exact) / PAPER_MEAN:.4f} of 0.5806 s, max "
          f"{w_exact.max() / PAPER_MAX:.4f} of 1.85 s, first after retarget {rt / PAPER_RETARGET:.4f} "
          f"of 3.1316 s")

    print("\n== profile: where IPOPT's time goes (warm re-solves, exact run) ==")
    recs = run_along(v, ref, mesh=mesh, dt=dt * 2)
    fun = {k: 0.0 for k in FUN_KEYS}
    tot = wall_resolve = 0.0
    og = G.OnlineGuidance(v, ref, mesh=mesh)
    for r in recs:
        xk = ref.interpolate([r["t"]])[0][:, 0]
        s = og.resolve(r["t"], xk)
        for k in FUN_KEYS:
            fun[k] += s.stats.get(f"t_wall_{k}", 0.0)
        tot += s.stats.get("t_wall_total", 0.0)
        wall_resolve += s.stats["resolve_wall_time"]
    fsum = sum(fun.values())
    print("  " + ", ".join(f"{k} {100 * fun[k] / tot:.1f} %" for k in FUN_KEYS))
    print(f"  function evaluations {100 * fsum / tot:.1f} % of IPOPT time; the rest "
          f"({100 * (1 - fsum / tot):.1f} %) is MUMPS factorisation/solves and IPOPT's own "
          f"bookkeeping; outside IPOPT (guess interpolation, Solution with costates and "
          f"Hamiltonian) {100 * (wall_resolve - tot) / wall_resolve:.1f} % of the re-solve wall time")

    print("\n== knobs of IPOPT alone, and the Newton re-solve (warm re-solves along the "
          "trajectory, configurations interleaved) ==")
    # Round robin over the configurations at every state, so that load from
    # other processes on the 2 cores hits all of them alike.
    knobs = {
        f"IPOPT alone: mesh {G.ONLINE_MESH}, exact Hessian": {},
        "resolver newton (the package's default)": dict(resolver="newton"),
        "mesh (6, 4)": dict(mesh=gpm.Mesh.uniform(6, 4)),
        "mesh (10, 5)": dict(mesh=gpm.Mesh.uniform(10, 5)),
        "mesh (16, 5)": dict(mesh=gpm.Mesh.uniform(16, 5)),
        "limited-memory Hessian": dict(options={"ipopt.hessian_approximation": "limited-memory"},
                                       warm_options={"ipopt.hessian_approximation": "limited-memory"}),
        "mu_strategy adaptive": dict(options={"ipopt.mu_strategy": "adaptive"},
                                     warm_options={"ipopt.mu_strategy": "adaptive"}),
        "warm bound push 1e-6": dict(warm_options={"ipopt.warm_start_bound_push": 1e-6,
                                                   "ipopt.warm_start_mult_bound_push": 1e-6}),
        "warm mu_init 1e-3": dict(warm_options={"ipopt.mu_init": 1e-3}),
        "no multiplier warm start": dict(warm_start_multipliers=False),
        "MUMPS pivtol 1e-8": dict(options={"ipopt.mumps_pivtol": 1e-8},
                                  warm_options={"ipopt.mumps_pivtol": 1e-8}),
    }
    ogs, recs, plan0 = {}, {}, {}
    for name, kw in knobs.items():
        # the IPOPT knobs act on IPOPT alone (the Newton re-solve would take most solves)
        ogs[name] = G.OnlineGuidance(v, ref, **{"mesh": mesh, "resolver": "ipopt", **kw})
        recs[name] = []
        plan0[name] = (ogs[name].last.tf, ogs[name].last.xf[2])
    for tk in np.arange(dt * 2, ref.tf - 6.0 * dt, dt * 2):
        xk = ref.interpolate([tk])[0][:, 0]
        for name, og in ogs.items():
            start, cpu = time.perf_counter(), time.process_time()
            sol = og.resolve(tk, xk)
            wall, cpu = time.perf_counter() - start, time.process_time() - cpu
            fun, tot = split(sol.stats)
            recs[name].append({"t": tk, "wall": wall, "cpu": cpu, "it": sol.stats["iterations"],
                               "ok": sol.success, "fun": fun, "ipopt": tot, "retarget": False,
                               "tf": sol.tf})
    for name in knobs:
        report(name, recs[name])
    print("  accuracy of the online meshes: the t = 0 plan on each mesh against the offline optimum "
          f"(tf {ref.tf:.3f} s, lat(tf) {np.rad2deg(ref.xf[2]):.5f} deg)")
    for name, (tf, lat) in plan0.items():
        print(f"  {name:34s} tf {tf:9.3f} s, lat(tf) {np.rad2deg(lat):.5f} deg")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer re-solves (smoke run)")
    main(ap.parse_args().quick)
