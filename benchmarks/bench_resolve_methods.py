"""Warm re-solve methods side by side on the re-solves of one flight (issue 20, sect. 2).

Run::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_resolve_methods.py [--case 1] [--quick]
        [--slow-every 35] [--profile] [--only NAME ...]

What it does:

1. flies a named flight (default ``case1/+0.3``, fixed clock) and records
   every on-line re-solve as the guidance posed it: the NLP parameters
   ``p`` (time, predicted state, TAEM interface, K_L, K_D), the guess (the
   previous solution shifted to the new window, packed as the NLP vector
   ``w0``), the previous multipliers and the IPOPT solution the flight used
   (the reference);
2. solves that same sequence with each method, interleaved (at every
   recorded re-solve, each method in turn, the order rotated), so that the
   other load on the shared cores hits all methods alike;
3. prints per method: median, p90 and worst wall time of the solver call,
   median process CPU time, the failures (not converged: a method's own
   status *and* an independent check of the constraints at its result),
   and the agreement with the reference -- max ``|d alpha*|``, ``|d sigma*|``
   of the commanded attitude over the first guidance period (deg) and max
   ``|d J|`` (cost units).

Timings are of the solver call only (``w0`` and the multipliers are
prepared beforehand for every method alike); the on-line guidance adds the
guess interpolation and the ``Solution`` (measured separately, "outside
the solver"). Methods too slow to run on every re-solve (``--slow-every
k``) run on every k-th one; their rows say on how many.

Methods
-------
``ipopt-warm``: IPOPT's multiplier warm start (``WARM_OPTIONS``; alone, the re-solve before the Newton one);
``ipopt-probing``: the same + ``mu_oracle probing``; ``newton``: the
active-set Newton re-solve of :mod:`rlv_igc.gpm.newton` with the warm IPOPT
where it does not converge (``method="newton"``); ``sqp-<qp>``: casadi
``sqpmethod`` (exact Hessian) with a conic plugin, warm-started from the
shifted previous primal and dual; ``fatrop``: with ``structure_detection
auto`` (refused: the GPM has no stage structure) and ``none``, on one re-solve; ``mesh (K, N)``: the same problems
on a coarser on-line mesh (guess and multipliers interpolated onto it);
``rti-ipopt``/``rti-sqp-<qp>``: one iteration from the shifted previous
solution, its KKT residual measured, a full warm IPOPT solve where the
residual exceeds ``RTI_KKT_TOL`` (an accepted step is counted apart: it is
never a converged solve). Results: ``benchmarks/RESULTS_resolve_methods.md``.
"""

import argparse
import contextlib
import io
import os
import re
import sys
import tempfile
import time

import casadi as ca
import numpy as np

from rlv_igc import gpm
from rlv_igc.gpm.newton import NEWTON_STATUS, WarmNewton
from rlv_igc.machine import cpu_model, load_average
from rlv_igc.simulation import closed_loop
from rlv_igc.simulation.runs import named_flight_case

#: constraint and bound violation (scaled NLP units) above which a result
#: is not a solution, whatever its solver says (IPOPT's constr_viol_tol is 1e-4,
#: its tol 1e-8 on the scaled NLP)
FEAS_TOL = 1e-6
#: KKT residual (max of scaled primal and dual infeasibility) above which an
#: RTI step is replaced by a full solve
RTI_KKT_TOL = 1e-4
_DEG = 180.0 / np.pi
#: conic plugins tried in sqpmethod. Left out after trials on this NLP (474
#: variables, 517 constraints): qrqp (one SQP iteration had not returned after
#: 5 min), proxqp (0.45-1.3 s per QP, not converged in its iteration limit),
#: osqp (--quick run: 22 s CPU per re-solve, 10 SQP iterations, 3 of 3 failed)
SQP_QPS = ("daqp", "highs", "qpoases", "hpipm")


# ----------------------------------------------------------------- recording
class _Recorder:
    """Wraps ``OnlineGuidance.transcription.solve`` of the flight's guidance."""

    def __init__(self):
        self.records, self.guidance = [], None

    def factory(self, base):
        rec = self

        class Recording(base):
            def __init__(self, *a, **kw):
                super().__init__(*a, **kw)          # priming solves are not recorded
                rec.guidance = self
                tr = self.transcription
                solve = tr.solve

                def recording_solve(p=None, guess=None, *, warm_start_multipliers=False,
                                    bounds=None, raise_on_failure=False, method="ipopt"):
                    src = guess.solution if isinstance(guess, gpm.Guess) else guess
                    warm = bool(warm_start_multipliers) and tr._same_structure(src)
                    w0 = tr._pack_guess(guess)
                    sol = solve(p=p, guess=guess, warm_start_multipliers=warm_start_multipliers,
                                bounds=bounds, raise_on_failure=raise_on_failure, method=method)
                    rec.records.append({"p": np.array(p, dtype=float), "guess": guess, "w0": w0,
                                        "warm": warm, "lam_x0": src.nlp["lam_x"].copy(),
                                        "lam_g0": src.nlp["lam_g"].copy(), "ref": sol})
                    return sol
                tr.solve = recording_solve
        return Recording


def record_flight(name, t_final=None):
    """Fly the named flight; return (its History, the guidance, the recorded re-solves)."""
    # flown by IPOPT alone: the recorded references are IPOPT's converged
    # solutions, against which every method's agreement is measured
    case = named_flight_case(name).replace(resolver="ipopt")
    if t_final is not None:
        case = case.replace(t_final=t_final)
    rec = _Recorder()
    base = closed_loop.OnlineGuidance
    closed_loop.OnlineGuidance = rec.factory(base)
    try:
        hist = closed_loop.fly(case)
    finally:
        closed_loop.OnlineGuidance = base
    return hist, rec.guidance, rec.records


# ------------------------------------------------------------------- methods
def _kkt(tr, jac_fg, res, p, bounds):
    """(primal, dual) infeasibility of a result, scaled NLP units (inf norms)."""
    lbw, lbg, ubw, ubg = bounds
    w = np.array(res["x"]).ravel()
    lam_g, lam_x = np.array(res["lam_g"]).ravel(), np.array(res["lam_x"]).ravel()
    _, gf, g, jg = jac_fg(w, p)
    g = np.array(g).ravel()
    pr = max(np.max(np.maximum(lbg - g, 0) + np.maximum(g - ubg, 0), initial=0.0),
             np.max(np.maximum(lbw - w, 0) + np.maximum(w - ubw, 0), initial=0.0))
    du = np.array(gf).ravel() + np.array(ca.mtimes(jg.T, lam_g)).ravel() + lam_x
    return float(pr), float(np.max(np.abs(du)))


def _derivative_functions(tr):
    """``jac_fg`` and a full symmetric ``hess_lag`` for sqpmethod from the
    transcription's exact derivatives (IPOPT gets the upper triangle)."""
    d = tr._derivatives
    w, p = tr._nlp["x"], tr._nlp["p"]
    lf, lg = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", tr.n_con)
    f, gf = d["grad_f"](w, p)
    g, jg = d["jac_g"](w, p)
    h = d["hess_lag"](w, p, lf, lg)
    jac_fg = ca.Function("nlp_jac_fg", [w, p], [f, gf, g, jg], ["x", "p"],
                         ["f", "grad_f_x", "g", "jac_g_x"])
    hess = ca.Function("nlp_hess_l", [w, p, lf, lg], [h + h.T - ca.diag(ca.diag(h))],
                       ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    return jac_fg, hess


def _qp_options(qp):
    o = {"error_on_fail": False}
    if qp == "qrqp":
        o.update(print_iter=False, print_header=False, print_info=False)
    elif qp == "osqp":
        o.update(osqp={"verbose": False, "eps_abs": 1e-9, "eps_rel": 1e-9, "max_iter": 20000,
                       "polish": True}, warm_start_primal=True, warm_start_dual=True)
    elif qp == "qpoases":
        o.update(printLevel="none", sparse=True)
    elif qp == "highs":
        o.update(highs={"output_flag": False})
    return o


def sqp_solver(tr, qp, max_iter=10):
    """casadi ``sqpmethod`` on the transcription's NLP with the conic plugin ``qp``."""
    jac_fg, hess = _derivative_functions(tr)
    return ca.nlpsol(f"sqp_{qp}_{max_iter}", "sqpmethod", tr._nlp, {
        "jac_fg": jac_fg, "hess_lag": hess, "qpsol": qp, "qpsol_options": _qp_options(qp),
        "hessian_approximation": "exact", "max_iter": max_iter, "print_header": False,
        "print_iteration": False, "print_status": False, "print_time": False,
        "error_on_fail": False, "calc_lam_p": False, "record_time": True})


class Method:
    """One re-solve method: ``prepare(r)`` (untimed) -> args; ``call(args)`` (timed).

    ``solver`` is used with multipliers, ``cold`` (if given) without (a
    retarget); ``rti``, if given, is the full solve ``rti(args) -> (res,
    stats, wall s, CPU s)`` called when a step's KKT residual is too large;
    ``every``: run on every k-th re-solve only; ``pack(r)``: the start on
    another transcription (x0, lam_x0, lam_g0).
    """

    def __init__(self, name, tr, solver, *, warm=True, rti=False, every=1, bounds=None,
                 pack=None, cold=None):
        self.name, self.tr, self.solver, self.warm, self.rti, self.every = \
            name, tr, solver, warm, rti, every
        self.bounds = tr._default_bounds if bounds is None else bounds
        self.pack, self.cold = pack, cold
        self.rows = []

    def prepare(self, r):
        lbw, lbg, ubw, ubg = self.bounds
        if self.pack is None:
            a = {"x0": r["w0"], "lam_x0": r["lam_x0"], "lam_g0": r["lam_g0"]}
        else:
            a = self.pack(r)
        a.update(p=r["p"], lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
        if not (self.warm and r["warm"]):   # a retarget: no multipliers (as the guidance)
            a.pop("lam_x0", None)
            a.pop("lam_g0", None)
        return a

    def call(self, a):
        solver = self.solver if (self.warm and "lam_g0" in a) or self.cold is None else self.cold
        c0, t0 = time.process_time(), time.perf_counter()
        res = solver(**a)
        return res, solver.stats(), time.perf_counter() - t0, time.process_time() - c0


class NewtonThenIpopt:
    """``method="newton"`` of ``GaussPseudospectral.solve`` as a solver callable:
    the active-set Newton re-solve, the warm IPOPT instance where it does not
    converge (the call's time includes the attempt)."""

    def __init__(self, tr, warm):
        self.newton, self.warm, self._stats, self.statuses = WarmNewton(tr), warm, {}, []

    def __call__(self, **a):
        out = self.newton.solve(a["p"], a["x0"], a.get("lam_g0"), a.get("lam_x0"), a["lbx"],
                                a["lbg"], a["ubx"], a["ubg"])
        self.statuses.append(out["status"])
        if out["success"]:
            self._stats = {"success": True, "return_status": NEWTON_STATUS,
                           "iter_count": out["iterations"]}
            return {k: out[k] for k in ("x", "f", "g", "lam_x", "lam_g")}
        res = self.warm(**a)
        self._stats = dict(self.warm.stats())
        return res

    def stats(self):
        return self._stats


# ----------------------------------------------------------------- agreement
def _solution(tr, res, st, p, ok):
    st = {**st, "success": ok, "return_status": "Solve_Succeeded" if ok else
          st.get("return_status", "failed"), "iter_count": st.get("iter_count", -1)}
    return tr._solution(res, st, p, 0.0, False)


def commands_over_period(sol, period):
    """alpha*, sigma* (deg) on 21 points of ``[t0, t0 + period]``."""
    t = sol.t0 + np.linspace(0.0, period, 21)
    x, _ = sol.interpolate(np.clip(t, sol.t0, sol.tf))
    return _DEG * x[6], _DEG * x[7]


def run_methods(records, methods, jac_fgs, period):
    """Solve every recorded re-solve with every method, interleaved; fill ``m.rows``."""
    for k, r in enumerate(records):
        active = [m for m in methods if k % m.every == 0]
        active = active[k % len(active):] + active[:k % len(active)]   # rotate the order
        prepared = [(m, m.prepare(r)) for m in active]
        a_ref, s_ref = commands_over_period(r["ref"], period)
        for m, a in prepared:
            res, st, wall, cpu = m.call(a)
            pr, du = _kkt(m.tr, jac_fgs[id(m.tr)], res, a["p"], m.bounds)
            own = bool(st.get("success", False))
            ok = own and pr <= FEAS_TOL and np.all(np.isfinite(np.array(res["x"])))
            full, step = False, {}
            if m.rti:   # one iteration: not converged by design; a full solve when the KKT is large
                kkt = max(pr, du)
                a_r, s_r = commands_over_period(_solution(m.tr, res, st, a["p"], True), period)
                step = {"kkt_step": kkt, "da_step": float(np.max(np.abs(a_r - a_ref))),
                        "ds_step": float(np.max(np.abs(s_r - s_ref)))}
                if kkt > RTI_KKT_TOL:
                    full = True
                    res, st, w2, c2 = m.rti(a)
                    wall, cpu = wall + w2, cpu + c2
                    pr, du = _kkt(m.tr, jac_fgs[id(m.tr)], res, a["p"], m.bounds)
                    ok = bool(st.get("success", False)) and pr <= FEAS_TOL
                else:
                    ok = True   # an accepted RTI step: its distance is reported, never called converged
            sol = _solution(m.tr, res, st, a["p"], ok)
            a_m, s_m = commands_over_period(sol, period)
            m.rows.append({**step, "wall": wall, "cpu": cpu, "ok": ok, "own": own, "full": full,
                           "status": str(st.get("return_status", "?")),
                           "iters": int(st.get("iter_count", -1)), "kkt": max(pr, du),
                           "da": float(np.max(np.abs(a_m - a_ref))),
                           "ds": float(np.max(np.abs(s_m - s_ref))),
                           "dJ": float(abs(sol.cost - r["ref"].cost))})


def rti_table(methods):
    """The RTI steps themselves (before any full solve): KKT residual and distance."""
    out = ["| RTI method | n | steps accepted (KKT <= %.0e) | median KKT | max KKT | median abs d alpha* deg "
           "| max abs d alpha* deg | median abs d sigma* deg | max abs d sigma* deg |" % RTI_KKT_TOL,
           "|---|---|---|---|---|---|---|---|---|"]
    for m in methods:
        if not (m.rti and m.rows):
            continue
        k = np.array([q["kkt_step"] for q in m.rows])
        da = np.array([q["da_step"] for q in m.rows])
        ds = np.array([q["ds_step"] for q in m.rows])
        out.append(f"| {m.name} | {len(k)} | {int(np.sum(k <= RTI_KKT_TOL))} | {np.median(k):.1e} "
                   f"| {k.max():.1e} | {np.median(da):.1e} | {da.max():.1e} | {np.median(ds):.1e} "
                   f"| {ds.max():.1e} |")
    return "\n".join(out)


def table(methods):
    """The markdown table of the methods' rows."""
    out = ["| method | n | median ms | p90 ms | worst ms | CPU median ms | iters (median) "
           "| failures | max abs d alpha* deg | max abs d sigma* deg | max abs dJ |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in methods:
        if not m.rows:
            continue
        w = 1e3 * np.array([q["wall"] for q in m.rows])
        c = 1e3 * np.array([q["cpu"] for q in m.rows])
        it = np.array([q["iters"] for q in m.rows])
        fails = sum(not q["ok"] for q in m.rows)
        good = [q for q in m.rows if q["ok"]]
        da = max((q["da"] for q in good), default=np.nan)
        ds = max((q["ds"] for q in good), default=np.nan)
        dj = max((q["dJ"] for q in good), default=np.nan)
        extra = ""
        if m.rti:
            extra = f" ({sum(q['full'] for q in m.rows)} full solves)"
        if fails:
            st = sorted({q["status"] for q in m.rows if not q["ok"]})
            extra += " [" + ", ".join(st) + "]"
        out.append(f"| {m.name} | {len(m.rows)} | {np.median(w):.1f} | {np.percentile(w, 90):.1f} "
                   f"| {w.max():.1f} | {np.median(c):.1f} | {np.median(it):.0f} | {fails}{extra} "
                   f"| {da:.2e} | {ds:.2e} | {dj:.2e} |")
    return "\n".join(out)


# --------------------------------------------------------------------- fatrop
def try_fatrop(tr, r):
    """fatrop on the GPM NLP: what ``structure_detection`` auto and none give."""
    lbw, lbg, ubw, ubg = tr._default_bounds
    eq = (np.asarray(lbg) == np.asarray(ubg)).tolist()
    out = []
    for sd in ("auto", "none"):
        try:
            buf, text = io.StringIO(), []
            try:
                with _quiet_fd(2) as f2, contextlib.redirect_stdout(buf), \
                        contextlib.redirect_stderr(buf):
                    try:
                        s = ca.nlpsol(f"fatrop_{sd}", "fatrop", tr._nlp, {
                            "structure_detection": sd, "equality": eq, "print_time": False,
                            "fatrop": {"print_level": 0}})
                    finally:
                        sys.stderr.flush()
                        f2.seek(0)
                        text.append(f2.read())
            finally:
                warn = re.findall(r"Structure detection error on row \d+\. ([^\"]*)",
                                  "".join(text) + buf.getvalue())
                if warn:
                    out.append(f"structure_detection={sd}: {len(warn)} rows refused by the "
                               f"detection, e.g. {warn[0]!r}")
            c0 = time.process_time()
            res = s(x0=r["w0"], p=r["p"], lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
            st = s.stats()
            dw = float(np.max(np.abs(np.array(res["x"]).ravel() - r["ref"].nlp["w"])))
            out.append(f"structure_detection={sd}: success {st.get('success')}, "
                       f"{st.get('iter_count')} iterations, {1e3 * (time.process_time() - c0):.0f} ms "
                       f"CPU, max |dw| to IPOPT {dw:.1e}")
        except RuntimeError as exc:
            msg = str(exc).split("Assertion", 1)[-1].split("Note that", 1)[0].strip()
            out.append(f"structure_detection={sd}: refused at construction: Assertion {msg[:400]}")
    return out


@contextlib.contextmanager
def _quiet_fd(fd):
    """Redirect an OS-level file descriptor (C libraries' output) to a temp file."""
    sys.stdout.flush()
    saved = os.dup(fd)
    with tempfile.TemporaryFile(mode="w+") as tmp:
        os.dup2(tmp.fileno(), fd)
        try:
            yield tmp
        finally:
            os.dup2(saved, fd)
            os.close(saved)


# -------------------------------------------------------------------- profile
def profile_ipopt(tr, records, n=40):
    """Where a warm IPOPT re-solve spends its time: casadi's t_proc_* and IPOPT's own timing."""
    lbw, lbg, ubw, ubg = tr._default_bounds
    s = ca.nlpsol("gpm_warm_timing", "ipopt", tr._nlp, {
        **tr._derivatives, **tr.warm_options, "ipopt.print_timing_statistics": "yes",
        "ipopt.print_level": 3})
    s0 = ca.nlpsol("gpm_warm_0", "ipopt", tr._nlp, {**tr._derivatives, **tr.warm_options,
                                                    "ipopt.max_iter": 0})
    keys = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")
    tot = {k: 0.0 for k in keys + ("total",)}
    zero, outside, its, texts = [], [], [], []
    sel = [r for r in records if r["warm"]][::max(1, len(records) // n)][:n]
    for r in sel:
        a = dict(x0=r["w0"], p=r["p"], lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, lam_x0=r["lam_x0"],
                 lam_g0=r["lam_g0"])
        buf = io.StringIO()
        with _quiet_fd(1) as f, contextlib.redirect_stdout(buf):
            s(**a)
            sys.stdout.flush()
            f.seek(0)
            texts.append(f.read() + buf.getvalue())
        st = s.stats()
        its.append(st["iter_count"])
        for k in keys + ("total",):
            tot[k] += st.get(f"t_proc_{k}", 0.0)
        c0 = time.process_time()
        s0(**a)
        zero.append(time.process_time() - c0)
        # outside the solver: the guess and the Solution, as OnlineGuidance.resolve does them
        prev = r["guess"]
        c0 = time.process_time()
        tr._pack_guess(prev)
        st_ = {**st, "success": True}
        tr._solution({"x": r["ref"].nlp["w"], "lam_g": r["ref"].nlp["lam_g"],
                      "lam_x": r["ref"].nlp["lam_x"], "f": 0.0}, st_, r["p"], 0.0, True)
        outside.append(time.process_time() - c0)
    agg = {}
    for t in texts:   # "Name.......: cpu (sys: .. wall: ..)" lines of print_timing_statistics
        t = t.split("Timing Statistics", 1)[-1] if "Timing Statistics" in t else ""
        for m_ in re.finditer(r"^\s*(\w+)\.+:\s+([0-9.]+)", t, re.M):
            agg[m_.group(1)] = agg.get(m_.group(1), 0.0) + float(m_.group(2))
    n_ = len(sel)
    lines = [f"{n_} warm re-solves, median {np.median(its):.0f} IPOPT iterations; per solve, "
             f"process CPU ms (casadi t_proc_*):"]
    lines.append("  " + ", ".join(f"{k} {1e3 * tot[k] / n_:.2f}" for k in keys)
                 + f"; all evaluations {1e3 * sum(tot[k] for k in keys) / n_:.2f} of "
                 f"{1e3 * tot['total'] / n_:.2f} in the solver call")
    lines.append(f"  IPOPT with max_iter 0 (set-up, initial evaluations, no iteration): median "
                 f"{1e3 * np.median(zero):.2f} ms CPU")
    lines.append(f"  outside the solver (guess packing + Solution with costates): median "
                 f"{1e3 * np.median(outside):.2f} ms CPU")
    if agg:
        top = sorted(agg.items(), key=lambda kv: -kv[1])[:14]
        lines.append("  IPOPT's print_timing_statistics, CPU ms per solve (1 ms resolution per "
                     "solve, averaged): " + ", ".join(f"{k} {1e3 * v / n_:.2f}" for k, v in top))
    return lines


# ----------------------------------------------------------------------- main
def build_methods(og, slow_every, meshes=((6, 5), (8, 4), (6, 4))):
    tr = og.transcription
    jac_fgs = {id(tr): _derivative_functions(tr)[0]}
    warm = tr._solver_for(True)
    cold = tr._solver_for(False)
    probing = ca.nlpsol("gpm_warm_probing", "ipopt", tr._nlp, {
        **tr._derivatives, **tr.warm_options, "ipopt.mu_oracle": "probing"})
    ms = [Method("ipopt-warm", tr, warm, cold=cold),
          Method("ipopt-warm + mu_oracle probing", tr, probing, cold=cold),
          Method("newton (active set; IPOPT where it fails)", tr, NewtonThenIpopt(tr, warm),
                 cold=cold)]
    notes = []
    for qp in SQP_QPS:
        try:
            with _quiet_fd(2), _quiet_fd(1), contextlib.redirect_stdout(io.StringIO()):
                s = sqp_solver(tr, qp)
        except RuntimeError as exc:
            notes.append(f"sqp-{qp}: refused at construction: "
                         + str(exc).strip().splitlines()[-1][:300])
            continue
        ms.append(Method(f"sqp-{qp}", tr, s, every=slow_every))
    # RTI: one iteration from the shifted previous solution, a full warm IPOPT solve on demand
    full = lambda a: _timed(warm if "lam_g0" in a else cold, a)   # noqa: E731
    ms.append(Method("rti-ipopt (1 IPOPT iteration)", tr, ca.nlpsol(
        "gpm_rti", "ipopt", tr._nlp, {**tr._derivatives, **tr.warm_options, "ipopt.max_iter": 1}),
        rti=full))
    try:
        ms.append(Method("rti-sqp-daqp (1 QP)", tr, sqp_solver(tr, "daqp", max_iter=1), rti=full,
                         every=slow_every))
    except RuntimeError as exc:
        notes.append(f"rti-sqp-daqp: {str(exc).strip().splitlines()[-1][:300]}")
    for K, N in meshes:
        trm = gpm.GaussPseudospectral(tr.problem, gpm.Mesh.uniform(K, N))
        jac_fgs[id(trm)] = _derivative_functions(trm)[0]

        def pack(r, trm=trm):
            g = r["guess"]
            lx, lg = trm._interpolated_multipliers(g)
            return {"x0": trm._pack_guess(g), "lam_x0": lx, "lam_g0": lg}
        ms.append(Method(f"mesh {(K, N)} ({trm.n_var} var)", trm, trm._solver_for(True),
                         pack=pack, cold=trm._solver_for(False)))
    return ms, jac_fgs, notes


def _timed(solver, a):
    c0, t0 = time.process_time(), time.perf_counter()
    res = solver(**a)
    return res, solver.stats(), time.perf_counter() - t0, time.process_time() - c0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flight", default="case1/+0.3", help="named flight (default case1/+0.3)")
    ap.add_argument("--quick", action="store_true", help="first 120 s of the flight only")
    ap.add_argument("--t-final", type=float, default=None, help="fly to this time only, s")
    ap.add_argument("--slow-every", type=int, default=35,
                    help="the SQP methods run on every k-th re-solve only (default 35)")
    ap.add_argument("--profile", action="store_true", help="profile the warm IPOPT re-solve")
    ap.add_argument("--only", nargs="+", default=None,
                    help="run only the methods whose names contain one of these strings")
    args = ap.parse_args(argv)
    print(f"CPU: {cpu_model()}; load average {load_average()}; "
          f"{len(os.sched_getaffinity(0))} cores")
    t0 = time.perf_counter()
    hist, og, records = record_flight(
        args.flight, t_final=120.0 if args.quick else args.t_final)
    s = hist.meta["summary"]
    print(f"{args.flight}: {len(records)} re-solves recorded "
          f"({sum(not r['warm'] for r in records)} without multipliers: retarget), stop "
          f"{s['stop_reason']}, flight {time.perf_counter() - t0:.0f} s wall")
    period = float(named_flight_case(args.flight).guidance_period)
    methods, jac_fgs, notes = build_methods(og, args.slow_every)
    if args.only:
        methods = [m for m in methods if any(o in m.name for o in args.only)]
    for n in notes:
        print("  " + n)
    if not args.only:
        for line in try_fatrop(og.transcription, records[len(records) // 2]):
            print("  fatrop " + line)
    t1 = time.perf_counter()
    run_methods(records, methods, jac_fgs, period)
    print(f"\nall methods, interleaved: {time.perf_counter() - t1:.0f} s wall; load average now "
          f"{load_average()}\n")
    print(table(methods))
    print()
    print(rti_table(methods))
    for m in methods:
        if isinstance(m.solver, NewtonThenIpopt):
            st = m.solver.statuses
            print(f"\n{m.name}: Newton attempts by status: "
                  + ", ".join(f"{k} {st.count(k)}" for k in sorted(set(st), key=st.count,
                                                                 reverse=True)))
    if args.profile:
        print("\nprofile of the warm IPOPT re-solve:")
        for line in profile_ipopt(og.transcription, records):
            print("  " + line)


if __name__ == "__main__":
    main()
