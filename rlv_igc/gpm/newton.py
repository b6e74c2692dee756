"""Active-set Newton warm re-solve of a GPM NLP (issue 20, sect. 2).

A receding-horizon re-solve starts next to a solution: the previous plan
shifted by one guidance period, with its multipliers. There the set of
active inequality constraints rarely changes (in the 706 re-solves of the
named flight ``case1/+0.3`` it changes in 47), and a KKT point of the NLP
with that working set is the solution of the *equality*-constrained
problem

    min f(w)  s.t.  g_i(w) = b_i  for i in A (the equalities and the
    inequalities active at the start, at the bound their multiplier
    points to),

which Newton's method on its KKT conditions solves in one to three steps:

    [ H + d_w I     J_A^T  ] [ dw        ]     [ grad f ]
    [   J_A       -d_c I   ] [ lambda_A  ] = - [ g_A - b_A ]

(H the Hessian of the Lagrangian, J_A the active rows of the constraint
Jacobian; the inactive rows carry ``lambda_i = 0``). The regularised
matrix is quasi-definite when H is positive definite on the null space of
J_A, so it is factorised without pivoting by QDLDL (the LDL^T of OSQP) on
a fixed sparsity pattern, its ordering and elimination tree computed once;
two steps of iterative refinement with the unregularised matrix make the
step exact to rounding.

A result is a converged solve only if it passes the same first-order test
whatever the start (:meth:`WarmNewton.solve` checks it at the returned
point, independently of how it was reached):

* stationarity ``|grad f + J^T lambda|_inf <= tol`` and, for the working
  set, ``|g_A - b_A|_inf <= tol`` (scaled NLP units; IPOPT's ``tol`` is
  1e-8 on its own scaling);
* every constraint and variable bound satisfied to ``tol``: the inactive
  constraints are feasible (an inequality that became violated means the
  working set changed);
* every multiplier of an active inequality has the sign of its bound (a
  wrong sign means the constraint would leave the working set);
* the factorised matrix has exactly ``|A|`` negative pivots (inertia: the
  Hessian is positive definite on the working set's tangent space, so the
  point is a strict local minimum with that working set, not a saddle).

Anything else -- the working set changed, a variable bound is active at
the start, too many steps, a wrong inertia, a non-finite value -- is a
failure with a named status, and the caller solves with IPOPT instead
(:meth:`rlv_igc.gpm.GaussPseudospectral.solve` with ``method="newton"``):
the Newton step never replaces a converged solve by a guess.

The Newton iterates are the NLP's own derivatives (the transcription's
exact ``jac_g`` and ``hess_lag``), generated as C by casadi and compiled
once per NLP into the cache of :mod:`rlv_igc.compiler` (2-3 s; 9-20x
faster to evaluate than casadi's virtual machine, which is the fallback
without a C compiler and gives the same numbers), so a converged
Newton result and IPOPT's converged result are the same KKT point up to
the solvers' tolerances (``tests/test_gpm_newton.py``).

Measured (``benchmarks/RESULTS_resolve_methods.md``, AMD EPYC, 2 cores):
on the 706 re-solves of ``case1/+0.3``, 678 converged by Newton, median
5.2 ms against IPOPT's 22.0 ms on a quiet machine (9.0 ms with the
derivatives in casadi's virtual machine), commanded attitude within 9e-5
deg of IPOPT's over the next guidance period; Case 1 and Case 2 and eight
paired campaign draws fly to the same outcomes.
"""

import hashlib
import re
import time

import casadi as ca
import numpy as np
import scipy.sparse as sp

from rlv_igc.compiler import compile_library, compiler_available
from rlv_igc.errors import DomainError

__all__ = ["WarmNewton", "NewtonResult", "NEWTON_STATUS", "NEWTON_FAILURES"]

#: status of a converged Newton re-solve (a success, like IPOPT's Solve_Succeeded)
NEWTON_STATUS = "Newton_Converged"
#: statuses of a Newton attempt that is not a solve (IPOPT is used instead)
NEWTON_FAILURES = ("Newton_No_Multipliers", "Newton_Max_Iter",
                   "Newton_Factorization_Failed", "Newton_Wrong_Inertia", "Newton_Not_Finite",
                   "Newton_Infeasible", "Newton_Wrong_Sign")
#: KKT tolerance, scaled NLP units (stationarity and working-set feasibility)
NEWTON_TOL = 1e-9
#: largest number of Newton steps before giving up
NEWTON_MAX_ITER = 8
#: |multiplier| above which an inequality of the start is taken as active
ACTIVE_TOL = 1e-9
#: primal and dual regularisation d_w, d_c of the factorised matrix
REGULARIZATION = 1e-6
#: iterative refinement steps with the unregularised matrix
REFINEMENT_STEPS = 2
#: working-set updates (drop wrong-sign, add violated inequalities) before giving up
MAX_SET_CHANGES = 1
#: compiler flags of the generated derivatives (no fast-math: IEEE arithmetic, the
#: same values as casadi's virtual machine)
NEWTON_CFLAGS = ("-O2", "-fPIC", "-shared")
#: version of the generated derivative code (hashed into its library's name)
NEWTON_GENERATOR = "newton-1"


class NewtonResult(dict):
    """A Newton attempt: ``x, f, g, lam_g, lam_x`` (as casadi's nlpsol result)
    and ``success, status, iterations, kkt, wall_time``."""


class WarmNewton:
    """Active-set Newton re-solves of one :class:`~rlv_igc.gpm.GaussPseudospectral` NLP.

    Parameters
    ----------
    transcription : gpm.GaussPseudospectral
        Built with exact derivatives (``graph="SX"``, the default).
    tol, max_iter, active_tol, regularization : float, int, float, float, optional
        See :data:`NEWTON_TOL`, :data:`NEWTON_MAX_ITER`, :data:`ACTIVE_TOL`,
        :data:`REGULARIZATION`.
    compiled : bool or None, optional
        Evaluate the derivatives from generated C (True), by casadi's virtual
        machine (False), or from C when a compiler is available and works
        (None, the default). The attribute ``compiled`` says which.

    Raises
    ------
    DomainError
        The transcription has no exact derivative functions (``graph="MX"``).
    RuntimeError
        ``compiled=True`` without a C compiler, or the compiler failed.
    """

    def __init__(self, transcription, *, tol=NEWTON_TOL, max_iter=NEWTON_MAX_ITER,
                 active_tol=ACTIVE_TOL, regularization=REGULARIZATION, compiled=None):
        d = transcription._derivatives
        if not d:
            raise DomainError("WarmNewton needs the transcription's exact derivatives "
                              "(graph='SX'); found a transcription without them")
        self.tol, self.max_iter = float(tol), int(max_iter)
        self.active_tol, self.delta = float(active_tol), float(regularization)
        w, p = transcription._nlp["x"], transcription._nlp["p"]
        n, m = transcription.n_var, transcription.n_con
        lam = ca.MX.sym("lam_g", m)
        f, gf = d["grad_f"](w, p)
        g, jac = d["jac_g"](w, p)
        hess = d["hess_lag"](w, p, 1.0, lam)            # upper triangle
        self._first = ca.Function("newton_first", [w, p], [f, gf, g, jac])
        self._hess = ca.Function("newton_hess", [w, p, lam], [hess])
        # True if the derivatives are evaluated from compiled C; seconds spent compiling
        self.compiled, self.compile_seconds = False, 0.0
        if compiled or (compiled is None and compiler_available()):
            try:
                self._first, self._hess, self.compile_seconds = _compile(self._first, self._hess)
                self.compiled = True
            except RuntimeError:
                if compiled:
                    raise                     # asked for C: say why there is none
        self.n, self.m = n, m
        jc, jr = (np.array(a) for a in jac.sparsity().get_ccs())   # colptr, rows
        hc, hr = (np.array(a) for a in hess.sparsity().get_ccs())
        j_cols = np.repeat(np.arange(n), np.diff(jc))
        h_cols = np.repeat(np.arange(n), np.diff(hc))
        self._j_rows, self._j_cols = jr, j_cols
        self._h_rows, self._h_cols = hr, h_cols
        # the KKT matrix's upper triangle: H (upper), d_w I, J^T (rows j, columns n + i), diag
        diag = np.arange(n + m)
        rows = np.concatenate((hr, diag, j_cols))
        cols = np.concatenate((h_cols, diag, n + jr))
        keys = cols * (n + m) + rows
        uniq = np.unique(keys)
        self._pos_h = np.searchsorted(uniq, keys[:hr.size])
        self._pos_d = np.searchsorted(uniq, keys[hr.size:hr.size + n + m])
        self._pos_j = np.searchsorted(uniq, keys[hr.size + n + m:])
        u_cols, u_rows = uniq // (n + m), uniq % (n + m)
        indptr = np.concatenate(([0], np.cumsum(np.bincount(u_cols, minlength=n + m))))
        self._k_rows, self._k_cols = u_rows.astype(np.int64), u_cols.astype(np.int64)
        self._k = sp.csc_matrix((np.zeros(uniq.size), u_rows.astype(np.int32),
                                 indptr.astype(np.int32)), shape=(n + m,) * 2)
        self._ldl = None
        from rlv_igc.gpm._kernels import symmetric_product   # numba, on first use
        self._product = symmetric_product
        one = np.ones(1)
        symmetric_product(np.zeros(1, np.int64), np.zeros(1, np.int64), one, one, np.empty(1))
        # (called once here: numba compiles or loads it now, not in the first timed re-solve)
        # zero-copy evaluation: casadi writes the nonzeros into these arrays
        self._w, self._p = np.zeros(n), np.zeros(transcription.problem.n_p)
        self._lam = np.zeros(m)
        self._f, self._gf, self._g = np.zeros(1), np.zeros(n), np.zeros(m)
        self._jnz, self._hnz = np.zeros(jr.size), np.zeros(hr.size)
        self._eval_first = _buffered(self._first, (self._w, self._p),
                                     (self._f, self._gf, self._g, self._jnz))
        self._eval_hess = _buffered(self._hess, (self._w, self._p, self._lam), (self._hnz,))

    def _matrix(self, active, fixed, delta):
        """The KKT matrix (upper triangle) at the current evaluation, into ``self._k``.

        Inactive constraint rows become ``lambda_i = 0`` (a 1 on the
        diagonal), fixed variables ``dw_i = 0`` (their rows and columns
        zero, a 1 on the diagonal).
        """
        data = self._k.data
        data[:] = 0.0
        data[self._pos_h] = np.where(fixed[self._h_rows] | fixed[self._h_cols], 0.0, self._hnz)
        dg = np.concatenate((np.where(fixed, 1.0, delta), np.where(active, -delta, 1.0)))
        data[self._pos_d] += dg
        data[self._pos_j] = np.where(active[self._j_rows] & ~fixed[self._j_cols], self._jnz, 0.0)
        return self._k

    def _symmetric_product(self, data, x):
        """K x for the symmetric K whose upper triangle has values ``data`` on the pattern."""
        y = np.empty(x.size)
        self._product(self._k_rows, self._k_cols, data, x, y)
        return y

    def _factor(self, k):
        """Factorise (numerically; the pattern's symbolic analysis is kept)."""
        import qdldl
        if self._ldl is None:
            self._ldl = qdldl.Solver(k, upper=True)
        else:
            self._ldl.update(k, upper=True)

    def solve(self, p, x0, lam_g0, lam_x0, lbx, lbg, ubx, ubg):
        """One warm re-solve; never raises on a failed attempt (see the status).

        Parameters
        ----------
        p : ndarray, shape (n_p,)
        x0, lam_g0, lam_x0 : ndarray
            The start (scaled NLP vector) and the previous multipliers.
        lbx, lbg, ubx, ubg : ndarray
            Variable and constraint bounds.

        Returns
        -------
        NewtonResult
            ``success`` True only with :data:`NEWTON_STATUS` (module
            docstring's test passed at ``x``); otherwise a status of
            :data:`NEWTON_FAILURES`.
        """
        start = time.perf_counter()
        out = self._solve(p, x0, lam_g0, lam_x0, lbx, lbg, ubx, ubg)
        out["wall_time"] = time.perf_counter() - start
        return out

    def _fail(self, status, it, kkt=np.nan):
        return NewtonResult(success=False, status=status, iterations=it, kkt=float(kkt))

    def _solve(self, p, x0, lam_g0, lam_x0, lbx, lbg, ubx, ubg):
        if lam_g0 is None or lam_x0 is None:
            return self._fail("Newton_No_Multipliers", 0)
        n, m = self.n, self.m
        # variables held at a bound: fixed ones (lbx == ubx) and those whose
        # bound multiplier is active; they sit at the bound, dw = 0
        fix_eq = lbx == ubx
        eq = lbg == ubg
        # the working set from the start's multipliers and slacks: a bound is
        # taken as active where its multiplier exceeds both ACTIVE_TOL and the
        # slack at x0 (complementarity lambda * slack ~ mu: at an interior-point
        # solution the active bounds have lambda >> slack, the others lambda << slack)
        self._w[:] = x0
        self._p[:] = p
        self._eval_first()
        g0 = self._g
        at_lo = ~fix_eq & (lam_x0 < -self.active_tol) & (-lam_x0 > x0 - lbx)
        at_up = ~fix_eq & (lam_x0 > self.active_tol) & (lam_x0 > ubx - x0)
        fixed = fix_eq | at_lo | at_up
        bound = np.where(at_up, ubx, lbx)
        lo = ~eq & (lam_g0 < -self.active_tol) & (-lam_g0 > g0 - lbg)
        up = ~eq & (lam_g0 > self.active_tol) & (lam_g0 > ubg - g0)
        active = eq | lo | up
        b = np.where(up, ubg, lbg)
        w, lam = self._w, self._lam
        stale = bool(np.any(w[fixed] != bound[fixed]))   # the evaluation is at x0 until projected
        w[fixed] = bound[fixed]
        lam[:] = np.where(active, lam_g0, 0.0)
        jr, jcol = self._j_rows, self._j_cols
        tol, kkt, changes, factored = self.tol, np.inf, 0, False
        for it in range(self.max_iter + 1):
            if it > 0 or stale:
                self._eval_first()
            gf, g, jnz = self._gf, self._g, self._jnz
            rd = gf + np.bincount(jcol, jnz * lam[jr], minlength=n)    # grad f + J^T lambda
            lam_x = np.where(fixed, -rd, 0.0)                          # the bounds' multipliers
            rd = np.where(fixed, 0.0, rd)
            rp = np.where(active, g - b, 0.0)
            kkt = max(np.max(np.abs(rd)), np.max(np.abs(rp)))
            if not np.isfinite(kkt):
                return self._fail("Newton_Not_Finite", it)
            if kkt <= tol and factored:
                # a KKT point of the working set: is it one of the NLP's?
                wrong = (lo & (lam > 0.0)) | (up & (lam < 0.0))      # would leave the set
                loose = (at_lo & (lam_x > 0.0)) | (at_up & (lam_x < 0.0))  # a bound would be left
                below, above = ~active & (g < lbg - tol), ~active & (g > ubg + tol)
                x_lo, x_up = ~fixed & (w < lbx - tol), ~fixed & (w > ubx + tol)
                if not (wrong.any() or loose.any() or below.any() or above.any()
                        or x_lo.any() or x_up.any()):
                    break
                if changes == MAX_SET_CHANGES:
                    return self._fail("Newton_Wrong_Sign" if (wrong.any() or loose.any())
                                      else "Newton_Infeasible", it, kkt)
                changes += 1                  # one primal-dual working-set update, then on
                lo, up = (lo & ~wrong) | below, (up & ~wrong) | above
                active = eq | lo | up
                b = np.where(up, ubg, lbg)
                lam[~active] = 0.0
                at_lo, at_up = (at_lo & ~loose) | x_lo, (at_up & ~loose) | x_up
                fixed = fix_eq | at_lo | at_up
                bound = np.where(at_up, ubx, lbx)
                w[:] = np.where(fixed, bound, w)
                self._eval_first()            # at the (projected) point
                rd = gf + np.bincount(jcol, jnz * lam[jr], minlength=n)
                lam_x = np.where(fixed, -rd, 0.0)
                rp = np.where(active, g - b, 0.0)
            if it == self.max_iter:
                return self._fail("Newton_Max_Iter", it, kkt)
            self._eval_hess()
            k = self._matrix(active, fixed, self.delta)
            try:
                self._factor(k)
            except (ValueError, RuntimeError):
                self._ldl = None
                return self._fail("Newton_Factorization_Failed", it, kkt)
            factored = True
            if kkt <= tol:        # already a KKT point of the set: check it (next pass)
                continue
            rhs = -np.concatenate((gf, rp))
            k0 = k.data.copy()
            k0[self._pos_d] -= np.concatenate((np.where(fixed, 0.0, self.delta),
                                               np.where(active, -self.delta, 0.0)))
            step = self._ldl.solve(rhs)
            for _ in range(REFINEMENT_STEPS):      # with the unregularised matrix
                step = step + self._ldl.solve(rhs - self._symmetric_product(k0, step))
            if not np.all(np.isfinite(step)):
                return self._fail("Newton_Not_Finite", it, kkt)
            w += np.where(fixed, 0.0, step[:n])
            lam[:] = np.where(active, step[n:], 0.0)
        # inertia of the last factorisation: |A| negative pivots
        if int(np.count_nonzero(self._ldl.factors()[1] < 0.0)) != int(active.sum()):
            return self._fail("Newton_Wrong_Inertia", it, kkt)
        if np.any(w < lbx - tol) or np.any(w > ubx + tol):
            return self._fail("Newton_Infeasible", it, kkt)
        return NewtonResult(success=True, status=NEWTON_STATUS, iterations=it, kkt=float(kkt),
                            x=w.copy(), f=float(self._f[0]), g=g.copy(), lam_g=lam.copy(),
                            lam_x=lam_x, set_changes=changes)


def _compile(*functions):
    """The functions generated as C, compiled once (cached), loaded: (functions..., seconds).

    The exported names carry the source's hash (``newton_first_<hash>``), so the
    libraries of two NLPs loaded in one process never share a symbol."""
    cg = ca.CodeGenerator("rlv_newton.c", {"with_header": False, "casadi_real": "double"})
    for f in functions:
        cg.add(f)
    source = cg.dump()
    key = hashlib.sha256(source.encode()).hexdigest()[:16]
    names = [f.name() for f in functions]
    source = re.sub(r"\b(" + "|".join(map(re.escape, names)) + r")(?=\b|_)", rf"\1_{key}", source)
    so, seconds = compile_library(source, prefix="rlv_newton", tag=NEWTON_GENERATOR,
                                  flags=NEWTON_CFLAGS, what="the Newton re-solve's derivatives")
    return (*(ca.external(f"{n}_{key}", str(so)) for n in names), seconds)


def _buffered(function, args, results):
    """A call of ``function`` reading ``args`` and writing ``results`` in place (numpy arrays)."""
    buf, evaluate = function.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    for i, r in enumerate(results):
        buf.set_res(i, memoryview(r))

    def call():
        evaluate()
        return buf          # (the buffer must outlive every call)
    call.buffer = buf
    return call
