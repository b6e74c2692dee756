"""Gauss pseudospectral transcription of an ``OptimalControlProblem``.

For segment k with N LG points and ``h = (tf - t0)/2 * (b_{k+1} - b_k)/2``
(Benson et al. 2006, eqs. (12)-(15); Huntington 2007, ch. 4):

    sum_j D_ij X_j - h f(X_i, U_i, t_i) = 0,          i = 1..N  (defects)
    X_end - X_start - h sum_i w_i f(X_i, U_i, t_i) = 0          (quadrature)
    J = phi(X_0, t0, X_f, tf) + sum_k h sum_i w_i L(X_i, U_i, t_i).

Neighbouring segments share their break-point state, which enforces
continuity. p is an NLP parameter and every bound is a run-time argument,
so a re-solve rebuilds nothing.

How the NLP is built (issue 13)
-------------------------------
Everything nonlinear in the GPM happens at one LG point at a time: F_i =
h f(x_i, u_i, t_i, p) / x_scale, the path constraints G_i and the Lagrange
term w_i h L_i, functions of ``z_i = [t0, tf, x_i, u_i]`` only (``t_i`` and
h are linear in t0, tf). The rest is linear with constant coefficients: the
D matrices, the quadrature weights, the end-point differences. So:

* once per problem (``_node_functions``, ``_boundary_functions``, cached on
  the problem object and reused by every mesh, mesh iteration and
  transcription): SX casadi Functions of one LG point -- values, cost, the
  exact Jacobian nonzeros, the cost gradient, and the upper-triangle
  nonzeros of the Hessian of ``sigma J + mu1' (-F) + mu2' (-w F) + nu' G`` --
  and the same for the events and the Mayer cost; a few ms in all;
* per mesh (``_build``): numpy index arithmetic gives, for every nonzero of
  the NLP's gradient, constraint Jacobian and Lagrangian Hessian, its
  position and its source; the outer casadi graph is MX: one ``map`` call of
  each node function over all LG points, and three kinds of assembly:

  - the constant part -- ``D_ij`` (j != i) of the defects -- is one sparse
    DM ``L``: the defects are ``B1 + L w`` (their diagonal ``D_ii X_i`` is
    in the node function, whose first block is ``D_ii x~_i - F_i`` with D_ii
    as node data), and ``L`` plus the +-1 of the quadratures' ``X_end -
    X_0`` is added to the gathered Jacobian (disjoint entries, so exact);
  - the columns of one LG point's state and control, and of X_0 and X_end,
    get nonzeros from that point (or the boundary) alone. The node and
    boundary derivative functions return their (t0, tf), state and control
    (X_0, X_end) blocks as separate outputs, and with the variables laid out
    ``[t0, tf, X (node major), U (LG point major)]`` the blocks X_0, x of LG
    points 0, 1, ..., X_end, u of LG points 0, 1, ... are already the
    derivative's column-major nonzeros: each is a whole mapped output, taken
    with no index list (``_assemble``; the order is checked);
  - only the (t0, tf) columns collect entries from every LG point: a gather,
    after the entries a segment's LG points share (the quadrature rows) or
    all share (the (t0, tf) block of the Hessian) are summed by a product
    with the constant 0/1 segment-sum matrix or a row sum.

  These are handed to ``nlpsol`` as ``grad_f``, ``jac_g`` and ``hess_lag``,
  so casadi differentiates nothing at build time; ``no_nlp_grad``
  (``DEFAULT_OPTIONS``) keeps it from building the one derivative it would
  otherwise still make, by reverse AD of the whole MX graph, for the
  parameter multipliers nobody reads. The NLP -- every value, derivative and
  sparsity, so every IPOPT iterate -- is bit for bit the one of the earlier
  all-gather assembly; only its construction is cheaper.

Exact derivatives and sparsity are those of the former monolithic SX graph
(``tests/test_gpm_derivatives.py`` compares them with casadi's own AD).
Measured on one core of an "Intel(R) Xeon(R) Processor" (2 shared cores):
Betts' shuttle reentry with q <= 70, 22 segments, 1372 variables, from the
straight-line guess: NLP + IPOPT construction 1.02 s -> 0.042 s CPU, the 44
IPOPT iterations 0.50 s -> 0.44 s; per call g 0.22 -> 0.21 ms, Jacobian 0.56
-> 0.62 ms, Hessian 0.78 -> 0.54 ms (casadi's t_proc_*).

Build time of a cold hp-adaptive solve (issue 13). "Build" is everything
counted in ``build_time``: the node functions (first mesh iteration of a new
problem), ``_build``, the default bounds and the ``nlpsol`` construction of
each mesh iteration; "IPOPT" the solver calls (``wall_time``); the rest
(guess interpolation, Solution, error estimates) is neither. Process CPU
time (``time.perf_counter`` pointed at ``time.process_time``), ``taskset -c
0``, medians of 7 cold solves from the straight-line guess of
``tests/test_betts.py``, a fresh problem each (``benchmarks/bench_gpm.py
--sections 1``), on one core of an "Intel(R) Xeon(R) Processor". Build share
of the whole solve, without the heat limit from a 4x4 / 10x6 start, and with
q <= 70:

====================================  =========  =========  ==========  ==========
assembly                              4x4        10x6       q70, 4x4    q70, 10x6
====================================  =========  =========  ==========  ==========
monolithic SX graph (before issue 13)  39-40 %    39 %       28-29 %     28-29 %
all-gather, no ``nlp_grad``            30-31 %    30 %       21 %        20 %
blocks (above)                         27 %       27 %       18-19 %     18 %
====================================  =========  =========  ==========  ==========

(the last two rows interleaved in one session, load 0.5-2.3; the whole
solve 0.12-0.13 s, 0.19-0.21 s, 0.33-0.35 s, 0.33 s with the machine
quiet). One build of the final 20-segment mesh of the 4x4 run (1488
variables, 21,008 Jacobian and 6,460 Hessian nonzeros) went from 11.8-12.8
to 9.5-9.6 ms, one of a 10 x 6 mesh from 6.5-6.9 to 5.5-5.8 ms (the fastest
of 60). What is left is casadi's cost per element -- converting the index
lists (~40 ns an entry: the sparsity patterns of the Jacobian, the Hessian
and ``L``, the values of ``L``) and creating each intermediate pattern (~20
ns an entry per MX operation) -- plus ~25-75 us per MX operation, 0.8 ms
per ``nlpsol`` (IPOPT's option registry) and ~4 ms of symbolic node and
boundary functions once per problem. The IPOPT iterates are the same bit
for bit; a call costs a little more: the Jacobian 0.56 -> 0.62 ms (the
vertical concatenation of the blocks and the sum with ``L``), the Hessian
0.64 -> 0.67 ms (Python call included, 22-segment q <= 70 mesh).

Alternatives measured and not kept: the issue's one SX Function per
collocation degree (defects, quadrature, path of a whole segment, mapped over
the segments of that degree) costs a symbolic segment Hessian per degree
(~35 ms each; hp meshes use up to ten degrees: 0.43 s of build for the whole
q <= 70 solve against 0.13 s with node functions); the same mapped MX graph
differentiated by casadi's MX AD (``graph="MX"`` here, kept as an independent
reference) builds 5-7 times slower (the 2-mesh Step-1 solve of
``rlv_igc.guidance.solve_offline``: 0.40-0.48 s of build against 0.07 s) and
evaluates the Jacobian 13-16 times slower; each derivative as one product
of a constant sparse matrix with all sources (no gathers): casadi builds a
sparse-matrix product node slowly (11 ms for 16k nonzeros), slower than the
gathers; the constant Jacobian entries as a separate DM added to the
gathered nonzeros: no gain on its own (it pays once the gathers go); ``L``
assembled from per-degree DM blocks by ``diagcat``: casadi's DM
concatenation in Python costs as much as the lists (1.0 against 1.2 ms).

References
----------
G. T. Huntington, "Advancement and analysis of a Gauss pseudospectral
transcription for optimal control problems", PhD thesis, MIT, 2007.
"""

import re
import signal
import threading
import time

import casadi as ca
import numpy as np

from rlv_igc.errors import DimensionError, DomainError, NonFiniteError, UnknownNameError
from rlv_igc.gpm.guess import Guess
from rlv_igc.gpm.mesh import Mesh
from rlv_igc.gpm.newton import NEWTON_STATUS, WarmNewton
from rlv_igc.gpm.nodes import differentiation_matrix, lg_nodes
from rlv_igc.gpm.problem import OptimalControlProblem, _bounds, _intersect
from rlv_igc.gpm.solution import Solution

__all__ = ["GaussPseudospectral", "DEFAULT_OPTIONS", "WARM_OPTIONS", "SUCCESS_STATUSES", "METHODS"]

#: casadi nlpsol options used unless overridden: a silent IPOPT; record_time
#: keeps casadi's t_proc_total/t_wall_total in the stats. ``no_nlp_grad`` with
#: ``calc_lam_p`` off: casadi does not build (by reverse AD through the whole
#: MX graph) the Lagrangian-gradient function it would use only for the
#: parameter multipliers lam_p, which nothing here reads: nlpsol construction
#: 8.0 -> 2.0 ms for Betts' shuttle on 1488 variables, and one fewer
#: evaluation per solve (issue 13).
DEFAULT_OPTIONS = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                   "record_time": True, "calc_lam_p": False, "no_nlp_grad": True}
#: extra options of the multiplier warm-start solver (IPOPT manual,
#: "warm_start_*"; pushes kept small so the old point is not moved away).
#: The adaptive barrier update cut the median warm re-solve of Betts' shuttle
#: reentry from 9 to 3 IPOPT iterations (benchmarks/bench_gpm.py).
#: ``warm_start_same_structure`` is NOT set: it fails with
#: Unrecoverable_Exception here, as casadi issue #3666 reports.
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.mu_init": 1e-6,
    "ipopt.mu_strategy": "adaptive",
}
#: solvers of :meth:`GaussPseudospectral.solve` (``method``; the on-line
#: guidance's ``resolver``, its default first: ``rlv_igc.simulation.RESOLVERS``)
METHODS = ("newton", "ipopt")
#: IPOPT return statuses counted as converged.
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: statuses after which IPOPT's iteration counter is meaningless (no iterations ran)
_EXCEPTION_STATUSES = ("Unrecoverable_Exception", "Invalid_Option", "Invalid_Problem_Definition",
                       "NonIpopt_Exception_Thrown", "Insufficient_Memory", "Internal_Error",
                       "Not_Enough_Degrees_Of_Freedom")


def _check_method(method):
    if method not in METHODS:
        raise UnknownNameError(f"method must be one of {METHODS}; found {method!r}")


class GaussPseudospectral:
    """The GPM NLP of a problem on a fixed mesh, built once, solved many times.

    Parameters
    ----------
    problem : OptimalControlProblem
        Problem to transcribe.
    mesh : Mesh, optional
        Mesh; default ``Mesh.uniform(4, 8)``.
    options : dict, optional
        casadi ``nlpsol`` options merged over ``DEFAULT_OPTIONS``.
    warm_options : dict, optional
        Options merged over ``options`` and ``WARM_OPTIONS`` for the
        multiplier warm-start solver (built lazily on first use).
    graph : {"SX", "MX"}, optional
        Derivatives handed to IPOPT. "SX" (default): assembled from the SX
        node functions (module docstring): fastest to build and to evaluate.
        "MX": the same NLP expression, differentiated by casadi's MX AD when
        the solver is built -- an independent reference, slower on both
        counts (Betts' shuttle, 1372 variables: Jacobian 10-22 ms against
        0.6-1.7 ms per call, at various loads of the machine).

    Attributes
    ----------
    n_var, n_con : int
        NLP size.
    build_time : float
        Wall time of the NLP construction and of the IPOPT instances created
        so far (the cold one on the first cold solve, the multiplier
        warm-start one on the first warm solve), s.

    Examples
    --------
    >>> ocp = OptimalControlProblem(
    ...     1, 1, lambda x, u, t, p: u, x0_bounds=(1.0, 1.0),
    ...     tf_bounds=(1.0, 1.0), lagrange=lambda x, u, t, p: (x**2 + u**2) / 2)
    >>> tr = GaussPseudospectral(ocp, Mesh.uniform(1, 10))
    >>> sol = tr.solve()
    >>> sol.success, bool(abs(sol.cost - np.tanh(1.0) / 2) < 1e-8)
    (True, True)
    >>> sol2 = tr.solve(guess=sol, warm_start_multipliers=True)
    >>> sol2.stats["iterations"] < sol.stats["iterations"]
    True
    """

    def __init__(self, problem, mesh=None, *, options=None, warm_options=None, graph="SX"):
        if not isinstance(problem, OptimalControlProblem):
            raise TypeError("problem must be an OptimalControlProblem; found "
                            f"{type(problem).__name__}")
        mesh = Mesh.uniform(4, 8) if mesh is None else mesh
        if not isinstance(mesh, Mesh):
            raise TypeError(f"mesh must be a Mesh; found {type(mesh).__name__}")
        if graph not in ("SX", "MX"):
            raise ValueError(f"graph must be 'SX' or 'MX'; found {graph!r}")
        self.problem, self.mesh, self.graph = problem, mesh, graph
        self.options = {**DEFAULT_OPTIONS, **(options or {})}
        self.warm_options = {**self.options, **WARM_OPTIONS, **(warm_options or {})}
        start = time.perf_counter()
        self._build()
        self._solvers = {}  # IPOPT instances, created on first use (_solver_for)
        self._newton_solver = None  # the active-set Newton re-solver (_newton)
        self._default_bounds = self._bound_vectors(None)
        self.build_time = time.perf_counter() - start

    # ------------------------------------------------------------------ build
    def _build(self):
        """The NLP from the node functions by index arithmetic (module docstring)."""
        pr, m = self.problem, self.mesh
        nx, nu, ng, npts, nlg, ns = pr.n_x, pr.n_u, pr.n_g, m.n_points, m.n_lg, m.n_segments
        n_var = 2 + nx * npts + nu * nlg
        w = ca.MX.sym("w", n_var)
        p = ca.MX.sym("p", pr.n_p)
        nf, bf = _node_functions(pr), _boundary_functions(pr)
        deg, cx = m.degrees, np.arange(nx)
        seg = np.repeat(np.arange(ns), deg)                    # segment of each LG point l
        first = np.concatenate(([0], np.cumsum(deg)))          # first LG point of each segment
        loc = np.arange(nlg) - first[seg]                      # index of l in its segment
        lg = m.start[seg] + 1 + loc                            # node index of l
        self._lg = lg
        # constraint rows: per segment [defects (nx n), quadrature (nx)], path, boundary
        row0 = nx * (first[:-1] + np.arange(ns))
        n_dyn = nx * (nlg + ns)
        drow = row0[seg][:, None] + nx * loc[:, None] + cx      # (nlg, nx) defect rows
        qrow = (row0 + nx * deg)[:, None] + cx                  # (ns, nx) quadrature rows
        self._defect = [slice(int(r), int(r + nx * n)) for r, n in zip(row0, deg)]
        self._quad = [slice(int(r + nx * n), int(r + nx * (n + 1))) for r, n in zip(row0, deg)]
        self._path = slice(n_dyn, n_dyn + ng * nlg)
        row_b = n_dyn + ng * nlg
        self._event = slice(row_b, row_b + pr.n_e)
        n_con = row_b + bf.n_c
        self.n_var, self.n_con = int(n_var), int(n_con)
        col_x = 2 + nx * np.arange(npts)[:, None] + cx         # (npts, nx) columns of X
        # node variables z_l = [t0s, tfs, X[:, lg[l]], U[:, l]], data [half, tau, w]
        idx = np.vstack((np.zeros((1, nlg), np.int64), np.ones((1, nlg), np.int64), col_x[lg].T,
                         2 + nx * npts + nu * np.arange(nlg) + np.arange(nu)[:, None]))
        # linear terms: sum_{j != i} D_ij X_j of the defects (the diagonal D_ii X_i is
        # in the node function) and X_end - X_0 of the quadratures, as one constant
        # sparse matrix L (n_con x n_var): g = (node terms) + L w, and L is the
        # constant part of the Jacobian; per LG point l the row D[loc, :] of its
        # segment's matrix, padded to the largest degree
        n_sup = int(deg.max()) + 1
        dpad, wq = np.zeros((nlg, n_sup)), np.empty(nlg)
        for n in np.unique(deg):
            sel = np.flatnonzero(deg[seg] == n)
            d_n = differentiation_matrix(int(n))
            wq[sel] = lg_nodes(int(n))[1][loc[sel]]
            dpad[sel, :n + 1] = d_n[loc[sel]]
        dii = dpad[np.arange(nlg), loc + 1]
        sup = m.start[seg][:, None] + np.minimum(np.arange(n_sup), deg[seg][:, None])  # (nlg, n_sup)
        ends, starts = col_x[m.start[1:]], col_x[m.start[:-1]]  # (ns, nx) quadrature X_end - X_0
        keep = np.arange(n_sup) <= deg[seg][:, None]
        keep[np.arange(nlg), loc + 1] = False
        lin = _constant_matrix(
            (n_con, n_var), np.broadcast_to(drow[:, None, :], (nlg, n_sup, nx))[keep].ravel(),
            col_x[sup][keep].ravel(), np.repeat(dpad[keep], nx))
        ones_q = _constant_matrix((n_con, n_var), np.concatenate((qrow.ravel(), qrow.ravel())),
                                  np.concatenate((ends.ravel(), starts.ravel())),
                                  np.concatenate((np.ones(nx * ns), -np.ones(nx * ns))))
        half = 0.5 * np.diff(m.breaks)
        dat = _dm(np.vstack((half[seg], m.tau[lg], wq, dii)))
        ib = np.concatenate(([0, 1], col_x[0], col_x[-1]))
        z = ca.reshape(w[idx.ravel(order="F").tolist()], nf.n_z, nlg)
        zb = w[ib.tolist()]
        ones_seg = _segment_sums(seg, ns)                      # (nlg, ns): sum over a segment

        # g: node blocks B1 = D_ii X_i - F (defects), B2 = -w F (quadratures), G (path),
        # the events, plus L w
        b1, b2, gv = nf.val.map(nlg)(z, p, dat)
        ce = bf.val(zb, p)
        dyn = ca.vertcat(ca.vec(b1), ca.vec(ca.mtimes(b2, ones_seg)) + w[ends.ravel().tolist()]
                         - w[starts.ravel().tolist()])
        perm = np.empty(n_dyn, np.int64)
        perm[np.concatenate((drow.ravel(), qrow.ravel()))] = np.arange(n_dyn)
        g = ca.vertcat(dyn[perm.tolist()], ca.vec(gv), ce) + ca.mtimes(lin, w)
        f = ca.MX(ca.DM.zeros(1, 1))  # dense, as nlpsol requires
        if nf.has_cost:
            f = f + ca.sum2(nf.cost.map(nlg)(z, p, dat))
        if bf.has_cost:
            f = f + bf.cost(zb, p)
        self._nlp = {"x": w, "p": p, "f": f, "g": g}
        self._derivatives = {}
        if self.graph == "MX":  # casadi's own AD through the MX graph
            return

        # exact sparse derivatives: node and boundary nonzeros gathered into the
        # NLP's sparse Jacobian and Hessian; the nonzeros several LG points share
        # (t0/tf columns of the quadrature rows, the (t0, tf) Hessian block) are
        # first summed over their segment (or all points) by _node_values
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", n_con)
        l_ = np.arange(nlg)[:, None]
        jr, jc = nf.jac_rc
        rows_node = np.where(jr < nx, drow[l_, np.minimum(jr, nx - 1)],
                             np.where(jr < 2 * nx, qrow[seg[:, None], np.clip(jr - nx, 0, nx - 1)],
                                      n_dyn + ng * l_ + (jr - 2 * nx)))
        rows_b = row_b + bf.jac_rc[0]
        jac = _assemble((n_con, n_var), nf.jac.map(nlg)(z, p, dat), rows_node,
                        idx[jc[None, :], l_], bf.jac(zb, p), rows_b, ib[bf.jac_rc[1]],
                        ones_seg, seg, ns) + (lin + ones_q)  # disjoint entries
        fg, gi, gs, gv_, n_gv = ca.MX(ca.DM.zeros(1, 1)), [], [], [], 0
        if nf.has_cost:
            jv_, gnz = nf.grad.map(nlg)(z, p, dat)
            fg = fg + ca.sum2(jv_)
            gsum, _, gcol, gsrc, n_gv = _node_values(
                gnz, np.zeros((nlg, nf.grad_i.size), np.int64), idx[nf.grad_i[None, :], l_],
                ones_seg, seg, ns)
            gi.append(gcol)
            gs.append(gsrc)
            gv_ += gsum
        if bf.has_cost:
            jb, gbz = bf.grad(zb, p)
            fg = fg + jb
            gi.append(ib[bf.grad_i])
            gs.append(n_gv + np.arange(bf.grad_i.size))
            gv_.append(gbz)
        gi = np.concatenate([np.zeros(0, np.int64)] + gi)
        grad = _gather((n_var, 1), gi, np.zeros(gi.size, np.int64),
                       np.concatenate([np.zeros(0, np.int64)] + gs), ca.vertcat(ca.MX(0, 1), *gv_))
        mu1 = ca.reshape(lam_g[drow.ravel().tolist()], nx, nlg)
        mu2 = ca.reshape(lam_g[qrow[seg].ravel().tolist()], nx, nlg)
        nu_g = ca.reshape(lam_g[n_dyn:row_b], ng, nlg)
        hr, hc = nf.hess_rc
        r, c = idx[hr[None, :], l_], idx[hc[None, :], l_]
        rb, cb = ib[bf.hess_rc[0]], ib[bf.hess_rc[1]]
        hess = _assemble((n_var, n_var), nf.hess.map(nlg)(z, p, dat, lam_f, mu1, mu2, nu_g),
                         np.minimum(r, c), np.maximum(r, c),
                         bf.hess(zb, p, lam_f, lam_g[row_b:]), np.minimum(rb, cb),
                         np.maximum(rb, cb), ones_seg, seg, ns)
        self._derivatives = {
            "grad_f": ca.Function("gpm_grad_f", [w, p], [fg, ca.densify(grad)]),
            "jac_g": ca.Function("gpm_jac_g", [w, p], [g, jac]),
            "hess_lag": ca.Function("gpm_hess_l", [w, p, lam_f, lam_g], [hess])}

    def _objective(self):
        """The NLP objective f(w, p) as a Function (built on first use)."""
        if not hasattr(self, "_f_fun"):
            self._f_fun = ca.Function("gpm_f", [self._nlp["x"], self._nlp["p"]], [self._nlp["f"]])
        return self._f_fun

    def _solver_for(self, warm):
        """The cold (or multiplier warm-start) IPOPT instance, created on first
        use; its construction time is added to ``build_time``."""
        if warm not in self._solvers:
            start = time.perf_counter()
            name, opts = ("gpm_warm", self.warm_options) if warm else ("gpm", self.options)
            try:
                self._solvers[warm] = ca.nlpsol(name, "ipopt", self._nlp,
                                                {**self._derivatives, **opts})
            except RuntimeError as exc:
                raise _option_error(exc, opts) from None
            self.build_time += time.perf_counter() - start
        return self._solvers[warm]

    @property
    def _solver(self):
        return self._solver_for(False)

    def _unpack(self, w):
        """Unscaled x (all nodes), u (LG points) and (t0, tf) of an NLP vector."""
        pr, m = self.problem, self.mesh
        nx = pr.n_x
        xs = w[2:2 + nx * m.n_points].reshape(m.n_points, nx).T
        us = w[2 + nx * m.n_points:].reshape(m.n_lg, pr.n_u).T
        x = pr.x_scale[:, None] * xs + pr.x_shift[:, None]
        u = pr.u_scale[:, None] * us + pr.u_shift[:, None]
        return x, u, pr.t_scale * w[0], pr.t_scale * w[1]

    # ----------------------------------------------------------------- bounds
    def _bound_vectors(self, overrides):
        pr, m = self.problem, self.mesh
        ov = dict(overrides or {})
        unknown = set(ov) - {"x", "u", "x0", "xf", "t0", "tf", "path", "event"}
        if unknown:
            raise KeyError("bounds keys must be among x, u, x0, xf, t0, tf, path, event; "
                           f"found {sorted(unknown)}")
        get = {"x": (pr.x_bounds, pr.n_x), "u": (pr.u_bounds, pr.n_u),
               "t0": (pr.t0_bounds, 1), "tf": (pr.tf_bounds, 1),
               "path": (pr.path_bounds, pr.n_g), "event": (pr.event_bounds, pr.n_e)}
        b = {k: (_bounds(ov[k], n, k) if k in ov else v) for k, (v, n) in get.items()}
        b["x0"] = _intersect(b["x"], _bounds(ov["x0"], pr.n_x, "x0") if "x0" in ov
                             else pr.x0_bounds, "x0", "initial state")
        b["xf"] = _intersect(b["x"], _bounds(ov["xf"], pr.n_x, "xf") if "xf" in ov
                             else pr.xf_bounds, "xf", "final state")
        out = []
        for side in (0, 1):
            xb = np.tile(b["x"][side][:, None], (1, m.n_points))
            xb[:, 0], xb[:, -1] = b["x0"][side], b["xf"][side]
            xb = (xb - pr.x_shift[:, None]) / pr.x_scale[:, None]
            ub_ = np.tile(((b["u"][side] - pr.u_shift) / pr.u_scale)[:, None], (1, m.n_lg))
            tw = np.array([b["t0"][side][0], b["tf"][side][0]]) / pr.t_scale
            bw = np.concatenate((tw, xb.ravel(order="F"), ub_.ravel(order="F")))
            gb = np.zeros(self.n_con)
            gb[self._path] = np.tile(b["path"][side] / pr.path_scale, m.n_lg)
            gb[self._event] = b["event"][side] / pr.event_scale
            gb[-1] = 0.0 if side == 0 else np.inf
            out += [bw, gb]
        return out  # lbw, lbg, ubw, ubg

    # ------------------------------------------------------------------ guess
    def _default_guess(self, lbw, ubw):
        pr, m = self.problem, self.mesh
        mid = np.clip(0.0, lbw, ubw)
        both = np.isfinite(lbw) & np.isfinite(ubw)
        mid[both] = 0.5 * (lbw[both] + ubw[both])
        t0s, tfs = mid[0], mid[1]
        if not np.isfinite(ubw[1]):
            tfs = max(t0s, lbw[1]) + 1.0 / pr.t_scale
        nx = pr.n_x
        xb = mid[2:2 + nx * m.n_points].reshape(m.n_points, nx).T
        lam = 0.5 * (m.tau + 1.0)
        xg = xb[:, :1] * (1 - lam) + xb[:, -1:] * lam  # straight line x0 -> xf
        ug = mid[2 + nx * m.n_points:]
        return np.concatenate(([t0s, tfs], xg.ravel(order="F"), ug))

    def _pack_guess(self, guess):
        pr, m = self.problem, self.mesh
        t = guess.t0 + 0.5 * (m.tau + 1.0) * (guess.tf - guess.t0)
        x, u = guess.evaluate(t)
        if x.shape[0] != pr.n_x or u.shape[0] != pr.n_u:
            raise DimensionError(f"guess must have {pr.n_x} states and {pr.n_u} controls (problem "
                                 f"{pr.name!r}); found {x.shape[0]} and {u.shape[0]}")
        xs = (x - pr.x_shift[:, None]) / pr.x_scale[:, None]
        us = (u[:, self._lg] - pr.u_shift[:, None]) / pr.u_scale[:, None]
        return np.concatenate(([guess.t0 / pr.t_scale, guess.tf / pr.t_scale],
                               xs.ravel(order="F"), us.ravel(order="F")))

    # ------------------------------------------------------------------ solve
    def solve(self, p=None, guess=None, *, warm_start_multipliers=False,
              bounds=None, raise_on_failure=False, method="ipopt"):
        """Solve the NLP for parameters p from a guess; nothing is rebuilt.

        Parameters
        ----------
        p : array_like, shape (n_p,), optional
            Parameter values (required when n_p > 0).
        guess : Guess or Solution, optional
            Initial guess. A ``Solution`` of this same transcription is used
            exactly (its raw NLP vector); anything else is interpolated onto
            this mesh. Default: straight lines between the bound midpoints.
        warm_start_multipliers : bool or "interpolate", optional
            Also pass the guess solution's multipliers (lam_x0, lam_g0) to a
            second IPOPT instance with ``warm_start_init_point=yes``. Only
            possible when the guess comes from a solution of a transcription
            with the same mesh and problem; otherwise the cold solver is used
            and ``stats['multiplier_warm_start']`` is False. The primal guess
            is shifted to the new window, the multipliers are reused node by
            node (not shifted): a good start when the shift is small against
            the node spacing, as in receding-horizon re-solves.
            ``"interpolate"``: as True, and a solution of the same problem on
            *another* mesh gives multipliers too, mapped onto this mesh
            (``_interpolated_multipliers``): what ``solve`` does between mesh
            iterations.
        bounds : dict, optional
            Run-time bound overrides, keys among ``x, u, x0, xf, t0, tf, path,
            event``, each a pair (lb, ub) shaped as in the problem.
        raise_on_failure : bool, optional
            Raise ``ConvergenceError`` instead of returning a failed Solution.
        method : {"ipopt", "newton"}, optional
            ``"newton"``: with multipliers to warm-start from, first the
            active-set Newton re-solve of :mod:`rlv_igc.gpm.newton`; when it
            does not converge (its status in ``stats["newton_status"]``),
            IPOPT solves as with ``"ipopt"`` and ``wall_time`` includes
            the attempt. ``stats["method"]`` says which solved. Default
            ``"ipopt"``.

        Returns
        -------
        Solution

        Raises
        ------
        UnknownNameError
            ``method`` is not one of :data:`METHODS`.
        """
        _check_method(method)
        pr = self.problem
        if p is None and pr.n_p:
            raise DimensionError(f"p must have shape ({pr.n_p},); found None")
        p = np.zeros(0) if p is None else np.asarray(p, dtype=float).ravel()
        if p.shape != (pr.n_p,):
            raise DimensionError(f"p must have shape ({pr.n_p},); found {p.shape}")
        if not np.all(np.isfinite(p)):
            raise NonFiniteError(f"p must be finite; found {p.tolist()}")
        lbw, lbg, ubw, ubg = (self._default_bounds if bounds is None
                              else self._bound_vectors(bounds))
        src = guess
        if isinstance(guess, Guess) and guess.solution is not None:
            src = guess.solution
        same = isinstance(src, Solution) and self._same_structure(src)
        if guess is None:
            w0 = self._default_guess(lbw, ubw)
        elif isinstance(guess, Solution) and same:
            w0 = guess.nlp["w"]
        elif isinstance(guess, Solution):
            w0 = self._pack_guess(Guess.from_solution(guess))
        elif isinstance(guess, Guess):
            w0 = self._pack_guess(guess)
        else:
            raise TypeError(f"guess must be a Guess or a Solution; found {type(guess).__name__}")
        args = {"x0": w0, "p": p, "lbx": lbw, "ubx": ubw, "lbg": lbg, "ubg": ubg}
        use_warm = bool(warm_start_multipliers) and same
        if use_warm:
            args["lam_x0"], args["lam_g0"] = src.nlp["lam_x"], src.nlp["lam_g"]
        elif (isinstance(warm_start_multipliers, str) and warm_start_multipliers == "interpolate"
              and isinstance(src, Solution) and src.problem is pr
              and isinstance(src.source, GaussPseudospectral)):
            g = guess if isinstance(guess, Guess) else Guess.from_solution(guess)
            args["lam_x0"], args["lam_g0"] = self._interpolated_multipliers(g)
            use_warm = True
        attempt, newton_status = 0.0, None
        if method == "newton" and use_warm and self._derivatives:
            nres = self._newton().solve(p, w0, np.asarray(args["lam_g0"], dtype=float),
                                        np.asarray(args["lam_x0"], dtype=float), lbw, lbg, ubw, ubg)
            newton_status, attempt = nres["status"], nres["wall_time"]
            if nres["success"]:
                st = {"success": True, "return_status": NEWTON_STATUS,
                      "iter_count": nres["iterations"]}
                sol = self._solution(nres, st, p, attempt, use_warm)
                sol.stats.update(method="newton", newton_status=newton_status,
                                 newton_kkt=nres["kkt"])
                return sol
        solver = self._solver_for(use_warm)
        start = time.perf_counter()
        res = _interruptible(solver, args)
        wall = time.perf_counter() - start + attempt
        sol = self._solution(res, solver.stats(), p, wall, use_warm)
        sol.stats.update(method="ipopt", newton_status=newton_status)
        if raise_on_failure:
            sol.raise_on_failure()
        return sol

    def _interpolated_multipliers(self, guess):
        """(lam_x0, lam_g0) on this mesh from ``guess.solution`` on another mesh.

        The defect and quadrature multipliers invert the covector mapping of
        ``Solution`` with the old costate interpolant: ``Lambda_F = -lambda(end
        of segment)`` and ``Lambda_i = -w_i (lambda(t_i) + Lambda_F)``. Path and
        bound multipliers at LG points are quadrature-weighted densities: the
        old ones divided by their ``w_i h`` are interpolated linearly in time
        and multiplied by the new ``w_i h``. Bound multipliers of the first and
        last state and of (t0, tf), and the event multipliers, are copied;
        those of the other non-LG states are zero.
        """
        pr, m, old = self.problem, self.mesh, guess.solution
        om, otr = old.mesh, old.source
        nx, nu, ng = pr.n_x, pr.n_u, pr.n_g
        span = guess.tf - guess.t0
        t = guess.t0 + 0.5 * (m.tau + 1.0) * span
        told = np.clip(t + guess.time_shift, old.t0, old.tf)
        ends = np.array([m.segment_data(s)["end"] for s in range(m.n_segments)])
        lam = old.interpolate_costate(told)
        lam_end = old.interpolate_costate(told[ends[:-1]]) if m.n_segments > 1 else np.zeros((nx, 0))
        lam_end = np.concatenate((lam_end, old.costate[:, -1:]), axis=1)
        unscale = pr.cost_scale / pr.x_scale
        lam_g = np.zeros(self.n_con)
        for s in range(m.n_segments):
            d = m.segment_data(s)
            nu_s = -lam_end[:, s]
            mu = -d["w"][None, :] * (lam[:, d["nodes"][1:]] + nu_s[:, None])
            lam_g[self._defect[s]] = (mu / unscale[:, None]).T.ravel()
            lam_g[self._quad[s]] = nu_s / unscale

        def weights(mesh, t0, tf):  # w_i h of every LG point
            return np.concatenate([mesh.segment_data(s)["w"] * 0.5 * (tf - t0)
                                   * mesh.segment_data(s)["half"] for s in range(mesh.n_segments)])

        w_old, w_new = weights(om, old.t0, old.tf), weights(m, guess.t0, guess.tf)
        t_old, t_new = old.t[om.is_lg], told[m.is_lg]

        def density(values, k):  # (k x n_lg_old) node-major values -> this mesh
            v = values.reshape(om.n_lg, k).T / w_old
            return (np.array([np.interp(t_new, t_old, r) for r in v]).reshape(k, m.n_lg)
                    * w_new).T.ravel()

        if ng:
            lam_g[self._path] = density(old.nlp["lam_g"][otr._path], ng)
        lam_g[self._event] = old.nlp["lam_g"][otr._event]
        lam_g[-1] = old.nlp["lam_g"][-1]
        lx = old.nlp["lam_x"]
        lam_x = np.zeros(self.n_var)
        lam_x[:2] = lx[:2]
        xo = lx[2:2 + nx * om.n_points].reshape(om.n_points, nx).T
        xn = np.zeros((nx, m.n_points))
        xn[:, m.is_lg] = density(xo[:, om.is_lg].T.ravel(), nx).reshape(m.n_lg, nx).T
        xn[:, 0], xn[:, -1] = xo[:, 0], xo[:, -1]
        lam_x[2:2 + nx * m.n_points] = xn.T.ravel()
        lam_x[2 + nx * m.n_points:] = density(lx[2 + nx * om.n_points:], nu)
        return lam_x, lam_g

    def prepare(self, method="newton"):
        """Build the solver of ``method`` now, so that no timed solve pays for it.

        The Newton re-solver generates and compiles its derivatives (2-3 s
        on a machine whose cache does not hold them yet, ~0.1 s after); IPOPT's
        instances are built with the transcription. The time is added to
        :attr:`build_time`.

        Raises
        ------
        UnknownNameError
            ``method`` is not one of :data:`METHODS`.
        """
        _check_method(method)
        if method == "newton":
            self._newton()

    def _newton(self):
        """The active-set Newton re-solver of this NLP (built on first use)."""
        if self._newton_solver is None:
            start = time.perf_counter()
            self._newton_solver = WarmNewton(self)
            self.build_time += time.perf_counter() - start
        return self._newton_solver

    def _same_structure(self, sol):
        tr = sol.source
        return tr is self or (isinstance(tr, GaussPseudospectral)
                              and tr.problem is self.problem and self.mesh.same_as(tr.mesh))

    def _solution(self, res, st, p, wall, use_warm):
        pr, m = self.problem, self.mesh
        w = np.array(res["x"]).ravel()
        lam_g = np.array(res["lam_g"]).ravel()
        x, u_lg, t0, tf = self._unpack(w)
        # IPOPT's objective at w; a result without it (built by hand) is evaluated
        cost = pr.cost_scale * float(res["f"] if "f" in res else self._objective()(w, p))
        t = t0 + 0.5 * (m.tau + 1.0) * (tf - t0)
        u, lam, lam_end = self._controls_costates(u_lg, lam_g)
        status = st.get("return_status", "unknown")
        ok = bool(st.get("success", False)) and status in SUCCESS_STATUSES + (NEWTON_STATUS,)
        ok = ok and np.all(np.isfinite(w))
        iterations = -1 if status in _EXCEPTION_STATUSES else int(st.get("iter_count", -1))
        msg = ("converged" if ok and status == SUCCESS_STATUSES[0] else
               "converged (active-set Newton, KKT conditions checked)" if ok and status == NEWTON_STATUS else
               "converged only to IPOPT's acceptable_tol (looser than tol)" if ok else
               f"IPOPT did not converge ({status}) after {iterations} iterations"
               if iterations >= 0 else f"IPOPT did not converge ({status}); it stopped with an error")
        stats = {"iterations": iterations, "wall_time": wall,
                 "return_status": status, "multiplier_warm_start": use_warm,
                 "n_var": self.n_var, "n_con": self.n_con}
        stats.update({k: v for k, v in st.items()
                      if k.startswith(("t_proc_", "t_wall_", "n_call_"))})
        nlp = {"w": w, "lam_x": np.array(res["lam_x"]).ravel(), "lam_g": lam_g,
               "costate_end": lam_end}
        return Solution(problem=pr, mesh=m, p=p, t=t, x=x, u=u, costate=lam,
                        cost=cost, success=ok, status=status, message=msg,
                        stats=stats, nlp=nlp, source=self)

    def _controls_costates(self, u_lg, lam_g):
        """Controls at every node and covector-mapped costates (module docstring)."""
        pr, m = self.problem, self.mesh
        u = np.empty((pr.n_u, m.n_points))
        lam = np.empty((pr.n_x, m.n_points))
        lam_end = np.empty((pr.n_x, m.n_segments))
        u[:, self._lg] = u_lg
        col = 0
        unscale = pr.cost_scale / pr.x_scale
        for s in range(m.n_segments):
            d = m.segment_data(s)
            n = d["D"].shape[0]
            seg_u = u_lg[:, col:col + n]
            ends = d["ends"]
            ue = seg_u @ ends.T
            i = int(d["nodes"][0])
            u[:, i] = ue[:, 0]
            if s == m.n_segments - 1:
                u[:, -1] = ue[:, 1]
            mu = lam_g[self._defect[s]].reshape(n, pr.n_x).T * unscale[:, None]
            nu = lam_g[self._quad[s]] * unscale
            lam[:, i + 1:i + 1 + n] = -(mu / d["w"][None, :] + nu[:, None])
            lam[:, i] = -nu + mu @ d["D"][:, 0]
            lam_end[:, s] = -nu
            col += n
        lam[:, -1] = lam_end[:, -1]
        u = np.clip(u, pr.u_bounds[0][:, None], pr.u_bounds[1][:, None])
        return u, lam, lam_end


# ------------------------------------------------------------------- node functions
def _option_error(exc, opts):
    """The named error of an nlpsol construction that casadi or IPOPT refused over ``opts``.

    An unknown option name is an :class:`UnknownNameError`, a refused value
    a :class:`DomainError`; both list the options given. Any other
    construction error is returned as it is.
    """
    text = str(exc)
    given = {k: v for k, v in opts.items() if k not in DEFAULT_OPTIONS or DEFAULT_OPTIONS[k] != v}
    shown = ", ".join(f"{k}={v!r}" for k, v in given.items()) or "none"
    unknown = re.search(r"No such IPOPT option: (\S+)|Unknown option: (\S+)", text)
    if unknown:
        bad = unknown.group(1) or unknown.group(2)
        bad = f"ipopt.{bad}" if unknown.group(1) else bad
        return UnknownNameError(f"options: {bad!r} is not an IPOPT or casadi nlpsol option; "
                                f"options given (over DEFAULT_OPTIONS): {shown}")
    if "option" in text.lower() or "type mismatch" in text:
        why = re.search(r'Setting: "[^"]*" is not a valid setting for Option: \w+', text)
        why = why.group(0) if why else text.strip().splitlines()[-1].split(": ", 1)[-1]
        return DomainError(f"options: IPOPT refused a value ({why}); options given "
                           f"(over DEFAULT_OPTIONS): {shown}")
    return exc


def _interruptible(solver, args):
    """``solver(**args)``; a SIGINT/SIGTERM whose Python handler ran inside IPOPT is raised again.

    casadi calls the handler between IPOPT iterations and turns the
    ``KeyboardInterrupt`` it raises into a warning and the status
    ``NonIpopt_Exception_Thrown``; without this the caller would go on (a
    retry, the next mesh iteration) as if nothing had been asked. Each
    Python-level handler is wrapped for the call's duration only (main
    thread only; signal handlers live there) and restored afterwards.
    """
    if threading.current_thread() is not threading.main_thread():
        return solver(**args)
    seen, old = [], {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        handler = signal.getsignal(sig)
        if callable(handler):
            def record(signum, frame, handler=handler):
                seen.append(signum)
                handler(signum, frame)
            old[sig] = handler
            signal.signal(sig, record)
    try:
        res = solver(**args)
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    if seen:
        raise KeyboardInterrupt(signal.Signals(seen[-1]).name)
    return res


class _Functions:
    """Value and exact-derivative casadi Functions of one block of the NLP.

    For outputs ``c = vertcat(c_1, ..., c_k)`` and a scalar cost J of local
    variables z (SX), parameters p and data d: ``val(z, p, d) -> (c_1..c_k)``;
    ``cost(z, p, d) -> J``; ``jac(z, p, d) -> nz(dc/dz)``; ``grad(z, p, d) ->
    (J, nz(dJ/dz))``; ``hess(z, p, d, sigma, lam_1..lam_k) -> nz(triu(d2(sigma
    J + sum lam_i' c_i)/dz2))``; the local (row, col) of those nonzeros in
    ``jac_rc``, ``grad_i``, ``hess_rc``. Separate functions, so that IPOPT's
    cost and gradient calls do not evaluate the constraints (a mapped call
    computes all outputs of its function); ``has_cost`` is False when J is
    structurally zero (then no cost term is built at all, and ``cost`` and
    ``grad`` are None).
    """

    def __init__(self, name, z, p, d, outputs, j, split):
        args = [z, p] + ([d] if d is not None else [])
        sigma = ca.SX.sym("sigma")
        lams = [ca.SX.sym(f"lam{i}", c.sparsity()) for i, c in enumerate(outputs)]
        c = ca.vertcat(*[ca.vec(o) for o in outputs])
        jac = ca.jacobian(c, z)
        grad = ca.jacobian(j, z)
        lag = sigma * j + sum(ca.dot(l, o) for l, o in zip(lams, outputs))
        hess = ca.triu(ca.hessian(lag, z)[0])
        self.n_z, self.n_c = int(z.numel()), int(c.numel())
        self.has_cost = bool(j.nnz() > 0 and not ca.SX(j).is_zero())
        self.val = ca.Function(f"{name}_val", args, outputs)
        # cost and gradient only for a cost that is there (None otherwise)
        self.cost = ca.Function(f"{name}_cost", args, [j]) if self.has_cost else None
        self.jac = ca.Function(f"{name}_jac", args, _column_blocks(jac, split))
        self.grad = (ca.Function(f"{name}_grad", args, [j, _column(grad)]) if self.has_cost
                     else None)
        self.hess = ca.Function(f"{name}_hess", args + [sigma, *lams], _column_blocks(hess, split))
        self.jac_rc = tuple(np.asarray(v, dtype=np.int64) for v in jac.sparsity().get_triplet())
        self.grad_i = np.asarray(grad.sparsity().get_triplet()[1], dtype=np.int64)
        self.hess_rc = tuple(np.asarray(v, dtype=np.int64) for v in hess.sparsity().get_triplet())


def _column(m):
    """The structural nonzeros of an SX matrix as a column (column-major order)."""
    return ca.reshape(m.nz[:], m.nnz(), 1) if m.nnz() else ca.SX(0, 1)


def _column_blocks(m, split):
    """``_column(m)`` cut into three columns: the nonzeros in the local columns
    ``[0, split[0])``, ``[split[0], split[1])`` and ``[split[1], ...)`` (the
    (t0, tf), state and control columns of a node function; (t0, tf), X_0 and
    X_end of the boundary one), each contiguous in column-major order."""
    colind = np.asarray(m.sparsity().colind())
    a, b = int(colind[split[0]]), int(colind[split[1]])
    col = _column(m)
    return [col[lo:hi] if hi > lo else ca.SX(0, 1) for lo, hi in ((0, a), (a, b), (b, m.nnz()))]


def _cache(problem):
    return problem.__dict__.setdefault("_gpm_functions", {})


def _node_functions(problem):
    """The functions of one LG point, built once per problem (module docstring).

    Local variables ``z = [t0s, tfs, x~, u~]`` (scaled), data ``d = [half,
    tau, w]`` (segment half-width, global LG point, quadrature weight);
    outputs ``-F`` and ``-w F`` with ``F = h f(x, u, t, p) / x_scale`` and ``h =
    (tf - t0) half / 2`` (their terms in the defects and the quadrature),
    ``G = g(x, u, t, p) / path_scale``, and cost ``J = w h L(x, u, t, p) / cost_scale``.
    """
    cache = _cache(problem)
    if "node" in cache:
        return cache["node"]
    pr = problem
    nx, nu = pr.n_x, pr.n_u
    z = ca.SX.sym("z", 2 + nx + nu)
    p = ca.SX.sym("p", pr.n_p)
    d = ca.SX.sym("d", 4)
    t0, tf = pr.t_scale * z[0], pr.t_scale * z[1]
    x = ca.DM(pr.x_scale) * z[2:2 + nx] + ca.DM(pr.x_shift)
    u = ca.DM(pr.u_scale) * z[2 + nx:] + ca.DM(pr.u_shift)
    t = t0 + 0.5 * (d[1] + 1.0) * (tf - t0)
    h = 0.5 * (tf - t0) * d[0]
    f = h * pr.dynamics_function(x, u, t, p) / ca.DM(pr.x_scale)
    g = pr.path_function(x, u, t, p) / ca.DM(pr.path_scale) if pr.n_g else ca.SX(0, 1)
    j = d[2] * h * pr.lagrange_function(x, u, t, p) / pr.cost_scale
    cache["node"] = _Functions("gpm_node", z, p, d, [d[3] * z[2:2 + nx] - f, -d[2] * f, g], j,
                               (2, 2 + nx))
    return cache["node"]


def _boundary_functions(problem):
    """Events, ``tfs - t0s >= 0`` and the Mayer cost over ``cost_scale`` in
    ``z = [t0s, tfs, X_0, X_end]`` (scaled), built once per problem."""
    cache = _cache(problem)
    if "boundary" in cache:
        return cache["boundary"]
    pr = problem
    nx = pr.n_x
    z = ca.SX.sym("z", 2 + 2 * nx)
    p = ca.SX.sym("p", pr.n_p)
    t0, tf = pr.t_scale * z[0], pr.t_scale * z[1]
    x0 = ca.DM(pr.x_scale) * z[2:2 + nx] + ca.DM(pr.x_shift)
    xf = ca.DM(pr.x_scale) * z[2 + nx:] + ca.DM(pr.x_shift)
    c = []
    if pr.n_e:
        c.append(pr.event_function(x0, t0, xf, tf, p) / ca.DM(pr.event_scale))
    c.append(z[1] - z[0])  # tf >= t0
    j = pr.mayer_function(x0, t0, xf, tf, p) / pr.cost_scale
    cache["boundary"] = _Functions("gpm_boundary", z, p, None, [ca.vertcat(*c)], j, (2, 2 + nx))
    return cache["boundary"]


def _dm(a):
    """A dense casadi DM of a numpy array, a 1-D one as a column (built from a
    flat list, which casadi converts faster than the array)."""
    a = np.asarray(a, dtype=float)
    a = a[:, None] if a.ndim == 1 else a
    return ca.DM(ca.Sparsity.dense(a.shape[0], a.shape[1]), a.ravel(order="F").tolist())


def _constant_matrix(shape, rows, cols, values):
    """The constant sparse DM with ``values[k]`` at (rows[k], cols[k]) (no
    entry given twice), from plain lists, which casadi converts fastest."""
    n_row, n_col = int(shape[0]), int(shape[1])
    keys = cols.astype(np.int64) * n_row + rows
    order = np.argsort(keys, kind="stable")
    keys = keys[order]
    colind = np.searchsorted(keys // n_row, np.arange(n_col + 1))
    sp = ca.Sparsity(n_row, n_col, colind.tolist(), (keys % n_row).tolist())
    return ca.DM(sp, values[order].tolist())


def _segment_sums(seg, n_segments):
    """The constant (n_lg, n_segments) 0/1 matrix S with S[l, seg[l]] = 1:
    ``B @ S`` sums the columns of B over the LG points of each segment."""
    colind = np.concatenate(([0], np.cumsum(np.bincount(seg, minlength=n_segments))))
    sp = ca.Sparsity(int(seg.size), int(n_segments), colind.tolist(), np.arange(seg.size).tolist())
    return ca.DM(sp, 1.0)


def _node_values(vals, rows, cols, ones_seg, seg, n_segments):
    """The nonzeros of a mapped node function, with their (row, col) targets.

    ``vals`` (k, n_lg) MX: local nonzero i of LG point l; ``rows``, ``cols``
    (n_lg, k): its target. A local nonzero whose target is the same for every
    LG point of a segment (the t0/tf columns of the quadrature rows) or of the
    mesh (the (t0, tf) block of the Hessian) is summed first (a product with
    the segment-sum matrix or a row sum), so that every target keeps a single
    source: returns (MX columns whose concatenation V holds the values; for
    each nonzero k of the result its target row, col and position in V; the
    length of V). The caller concatenates V once, with its other sources.
    """
    nlg, k = rows.shape
    keys = cols.astype(np.int64) * (int(rows.max(initial=0)) + 1) + rows
    same_all = np.all(keys == keys[:1], axis=0) if nlg > 1 else np.zeros(k, bool)
    first = np.concatenate(([0], np.cumsum(np.bincount(seg, minlength=n_segments))))[:-1]
    same_seg = np.all(keys == keys[first][seg], axis=0) & ~same_all if nlg > n_segments else \
        np.zeros(k, bool)
    if not np.any(same_all | same_seg):
        return [ca.vec(vals)], rows.ravel(), cols.ravel(), np.arange(k * nlg), k * nlg
    # vec(vals)[i + k l] is nonzero i of LG point l; the shared ones are left out
    single = np.flatnonzero(~np.tile(same_all | same_seg, nlg))
    parts, r_out, c_out, srcs = [ca.vec(vals)], [rows.ravel()[single]], [cols.ravel()[single]], [single]
    n_val = k * nlg
    ks = np.flatnonzero(same_seg)
    if ks.size:  # (len(ks), n_segments) sums, segment-major
        parts.append(ca.vec(ca.mtimes(vals[ks.tolist(), :], ones_seg)))
        r_out.append(rows[first][:, ks].ravel())
        c_out.append(cols[first][:, ks].ravel())
        srcs.append(n_val + np.arange(ks.size * n_segments))
        n_val += ks.size * n_segments
    ks = np.flatnonzero(same_all)
    if ks.size:
        parts.append(ca.sum2(vals[ks.tolist(), :]))
        r_out.append(rows[0, ks])
        c_out.append(cols[0, ks])
        srcs.append(n_val + np.arange(ks.size))
        n_val += ks.size
    return parts, np.concatenate(r_out), np.concatenate(c_out), np.concatenate(srcs), n_val


def _assemble(shape, node, rows, cols, bnd, b_rows, b_cols, ones_seg, seg, n_segments):
    """A sparse NLP derivative from the mapped node nonzeros and the boundary ones.

    ``node``: the three outputs of a mapped node derivative (``_column_blocks``),
    (k_j, n_lg) MX each: local nonzero i of LG point l in the (t0, tf), state
    and control columns of ``z = [t0s, tfs, x~, u~]``, in column-major order;
    ``rows``, ``cols`` (n_lg, k_0 + k_1 + k_2) their global targets. ``bnd``:
    the boundary's three blocks ((t0, tf), X_0, X_end columns), targets
    ``b_rows``, ``b_cols``. Only the (t0, tf) columns need a gather (their
    entries come from every LG point, summed where shared, see
    ``_node_values``): every other column belongs to one LG point or to the
    boundary, and the variable layout ``[t0, tf, X (node major), U (LG point
    major)]`` puts them in column-major order as the blocks X_0 (boundary), x
    of LG points 0, 1, ..., X_end (boundary), u of LG points 0, 1, ...: each
    block is all of one mapped output, taken without an index list. The
    order is checked.
    """
    n_row, n_col = int(shape[0]), int(shape[1])
    kh, kx = int(node[0].size1()), int(node[1].size1())
    bh, bx = int(bnd[0].numel()), int(bnd[1].numel())
    parts, keys = [], []
    # (t0, tf) columns: node entries (summed where shared) and boundary entries
    if kh or bh:
        hv, hrow, hcol, hsrc, n_hv = _node_values(node[0], rows[:, :kh], cols[:, :kh],
                                                  ones_seg, seg, n_segments)
        k_h, v_h = _gather_values(n_row, np.concatenate((hrow, b_rows[:bh])),
                                  np.concatenate((hcol, b_cols[:bh])),
                                  np.concatenate((hsrc, n_hv + np.arange(bh))),
                                  ca.vertcat(*[v for v in hv + [bnd[0]] if v.numel()]))
        parts.append(v_h)
        keys.append(k_h)
    blocks = ((bnd[1], b_rows[bh:bh + bx], b_cols[bh:bh + bx]),             # X_0
              (node[1], rows[:, kh:kh + kx], cols[:, kh:kh + kx]),          # x, LG point major
              (bnd[2], b_rows[bh + bx:], b_cols[bh + bx:]),                 # X_end
              (node[2], rows[:, kh + kx:], cols[:, kh + kx:]))              # u, LG point major
    for v, r, c in blocks:
        if v.numel():
            v = v.nz[:]  # a column of the nonzeros (a row, should v be one)
            parts.append(v if v.size2() == 1 else v.T)
            keys.append((c.astype(np.int64) * n_row + r).ravel())
    keys = np.concatenate(keys) if keys else np.zeros(0, np.int64)
    if np.any(np.diff(keys) <= 0):  # the layout promise above is broken
        raise AssertionError("GPM derivative blocks are not in column-major order")
    colind = np.searchsorted(keys // n_row, np.arange(n_col + 1))
    sp = ca.Sparsity(n_row, n_col, colind.tolist(), (keys % n_row).tolist())
    return ca.MX(sp, ca.vertcat(*parts)) if parts else ca.MX(sp)


def _gather_values(n_row, rows, cols, srcs, values):
    """Sorted unique keys ``col * n_row + row`` of the entries (rows[k], cols[k])
    and the MX column of their values ``values[srcs[k]]``, summed where several
    k share an entry (see ``_gather``)."""
    keys = cols.astype(np.int64) * n_row + rows
    order = np.argsort(keys, kind="stable")
    keys = keys[order]
    new = np.ones(keys.size, bool)
    new[1:] = keys[1:] != keys[:-1]
    uniq = keys[new]
    srcs = srcs[order]
    if np.all(new):
        return uniq, values[srcs.tolist()]
    n_val = int(values.numel())
    values = ca.vertcat(values, ca.MX(ca.DM.zeros(1, 1)))
    start = np.flatnonzero(new)
    cnt = np.diff(np.append(start, keys.size))
    out = 0
    for layer in range(int(cnt.max())):
        gidx = np.full(uniq.size, n_val, np.int64)
        has = cnt > layer
        gidx[has] = srcs[start[has] + layer]
        out = out + values[gidx.tolist()]
    return uniq, out


def _gather(shape, rows, cols, srcs, values):
    """The sparse MX matrix whose entry (rows[k], cols[k]) is ``values[srcs[k]]``,
    summed where several k share an entry (one gather per multiplicity; the
    callers leave none or a few). The index work is numpy's; casadi gets plain
    lists, which it converts far faster than numpy arrays."""
    n_row, n_col = int(shape[0]), int(shape[1])
    uniq, vals = _gather_values(n_row, rows, cols, srcs, values)
    colind = np.searchsorted(uniq // n_row, np.arange(n_col + 1))
    sp = ca.Sparsity(n_row, n_col, colind.tolist(), (uniq % n_row).tolist())
    return ca.MX(sp, vals)
