"""The result of a GPM solve: trajectory, costates, Hamiltonian, statistics.

Costates come from the KKT multipliers by the GPM covector mapping
(Benson et al. 2006, Theorem 1; Garg et al. 2010): at the LG points
``lambda_i = -(Lambda_i / w_i + Lambda_F)`` and ``lambda(tf) = -Lambda_F``,
where Lambda_i are the (unscaled) multipliers of the collocation defects
and Lambda_F those of the Gauss-quadrature final-state equation of the
segment. The minus sign is casadi's: its Lagrangian is ``f + lam_g' g``
with the defects written ``D X - h f``. The Hamiltonian is
``H = L + lambda' f`` (Pontryagin, minimum form).

References
----------
D. Garg, M. Patterson, W. Hager, A. Rao, D. Benson, G. Huntington, "A
unified framework for the numerical solution of optimal control problems
using pseudospectral methods", Automatica 46(11), 1843-1851, 2010.
"""

import numpy as np

from rlv_igc.errors import ConvergenceError, DomainError, NonFiniteError
from rlv_igc.gpm.nodes import _barycentric_matrix, _lg_support, lg_interpolation_matrix

__all__ = ["Solution", "OUTSIDE_MODES"]

#: what ``Solution.interpolate`` does with a time outside ``[t0, tf]``:
#: raise ``DomainError`` (default), evaluate at the nearest end ("clip"), or
#: continue the end segment's polynomials ("extrapolate").
OUTSIDE_MODES = ("raise", "clip", "extrapolate")
#: times this close to the window (relative to max(|t0|, |tf|, tf - t0)) count
#: as inside: the rounding of ``t0 + (tau + 1) (tf - t0) / 2`` at tau = 1
_WINDOW_RTOL = 1e-12


def _kernel_matrix(n, kind, points):
    """:func:`rlv_igc.gpm.nodes.lg_interpolation_matrix` by the numba kernel (numpy's operations
    and order: the same numbers), numpy's own past the kernel's row length."""
    from rlv_igc.gpm._kernels import PAIRWISE_BLOCK, barycentric_matrix

    s, b = _lg_support(n, kind)
    return (barycentric_matrix if s.size <= PAIRWISE_BLOCK else _barycentric_matrix)(s, b, points)


class Solution:
    """Trajectory and diagnostics of one GPM solve.

    Attributes
    ----------
    success : bool
        True only if IPOPT converged (and, for ``solve``, the mesh met its
        tolerance). Never True for an infeasible or unconverged solve.
    status, message : str
        IPOPT return status (or a mesh status) and a readable reason.
    t : ndarray, shape (n_points,)
        Node times, s: t0, the LG points and break points of every segment, tf.
    x, u : ndarray, shapes (n_x, n_points), (n_u, n_points)
        States and controls at the nodes. Controls exist only at LG points;
        at t0, breaks and tf they are Lagrange-extrapolated and clipped.
    costate : ndarray, shape (n_x, n_points)
        Costate estimates lambda at the nodes (covector mapping).
    is_lg : ndarray of bool, shape (n_points,)
        True at LG (collocation) points, where costate and H are most accurate.
    cost, t0, tf : float
        Objective (unscaled) and the time window, s.
    x0, xf : ndarray, shape (n_x,)
        Initial and final states.
    p : ndarray, shape (n_p,)
        Parameter values of the solve.
    stats : dict
        ``iterations``, ``wall_time`` (s), ``return_status``,
        ``multiplier_warm_start`` and casadi's ``t_proc_*``/``t_wall_*``/``n_call_*``.
    mesh : Mesh
        Mesh of this solve.
    mesh_history : list of dict
        Per mesh iteration (filled by ``solve``): ``segments``, ``degrees``,
        ``max_error``, ``max_path_violation``, ``n_var``, ``n_con``,
        ``iterations``, ``wall_time``, ``build_time``, ``status``.
    mesh_converged : bool or None
        Set by ``solve``: the mesh met its tolerances. None for a single
        ``GaussPseudospectral.solve`` (not assessed).
    segment_errors, segment_path_violations : ndarray or None
        Set by ``solve``: ``estimate_errors`` and (with ``path_tol``)
        ``path_violations`` of this solution's segments.
    nlp : dict
        Raw scaled NLP primal/dual vectors ``w``, ``lam_x``, ``lam_g`` (used
        for warm starts on the same transcription).
    """

    def __init__(self, *, problem, mesh, p, t, x, u, costate, cost, success,
                 status, message, stats, nlp, source=None):
        self.problem, self.mesh = problem, mesh
        self.p = np.asarray(p, dtype=float).ravel()
        self.t, self.x, self.u = t, x, u
        self.costate, self.cost = costate, float(cost)
        self.success, self.status, self.message = bool(success), str(status), str(message)
        self.stats, self.nlp = stats, nlp
        self.is_lg = mesh.is_lg
        self.t0, self.tf = float(t[0]), float(t[-1])
        self.x0, self.xf = x[:, 0].copy(), x[:, -1].copy()
        self.mesh_history = []
        self.mesh_retry = None     # gpm.solve: the stall-rule retry, if it ran
        self.mesh_converged = None
        self.segment_errors = self.segment_path_violations = None
        self.source = source
        self._hamiltonian_values = None

    @property
    def hamiltonian(self):
        """``H = L + lambda' f`` at the nodes, ndarray of shape (n_points,).

        Computed on first use (a re-solve in flight never reads it) and kept.
        """
        if self._hamiltonian_values is None:
            self._hamiltonian_values = self._hamiltonian()
        return self._hamiltonian_values

    @hamiltonian.setter
    def hamiltonian(self, values):
        self._hamiltonian_values = values

    def _hamiltonian(self):
        pr = self.problem
        n = self.t.size
        pp = np.tile(self.p[:, None], (1, n))
        f = np.array(pr.mapped("dynamics", n)(self.x, self.u, self.t[None, :], pp))
        lag = np.array(pr.mapped("lagrange", n)(self.x, self.u, self.t[None, :], pp)).ravel()
        return lag + np.sum(self.costate * f, axis=0)

    def _local(self, t, outside="raise"):
        """Segment index and local tau of each time (``outside``: see ``interpolate``)."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        if outside not in OUTSIDE_MODES:
            raise ValueError(f"outside must be one of {OUTSIDE_MODES}; found {outside!r}")
        if not np.all(np.isfinite(t)):
            raise NonFiniteError(f"times must be finite; found {t[~np.isfinite(t)][:3].tolist()}")
        if outside == "clip":
            t = np.clip(t, self.t0, self.tf)
        elif outside == "raise" and t.size:
            tol = _WINDOW_RTOL * max(abs(self.t0), abs(self.tf), self.tf - self.t0)
            bad = (t < self.t0 - tol) | (t > self.tf + tol)
            if np.any(bad):
                tb = t[bad]
                raise DomainError(
                    f"time {float(tb[0])!r} s is outside the solution's window [t0, tf] = "
                    f"[{self.t0!r}, {self.tf!r}] s ({tb.size} of {t.size} times outside); pass "
                    "outside='clip' or 'extrapolate' to evaluate there")
        span = self.tf - self.t0
        tau = 2.0 * (t - self.t0) / span - 1.0 if span > 0 else np.zeros_like(t)
        seg = self.mesh.segment_of(tau)
        a, b = self.mesh.breaks[seg], self.mesh.breaks[seg + 1]
        return t, seg, 2.0 * (tau - a) / (b - a) - 1.0

    def interpolate(self, t, *, outside="raise"):
        """States and controls at times t by barycentric Lagrange interpolation.

        Within each segment the state is the degree-N polynomial through the
        segment start and its N LG points (it passes through the segment end
        too, by the Gauss quadrature identity); the control is the degree
        N - 1 polynomial through the LG points, clipped to the control bounds.

        Parameters
        ----------
        t : array_like, shape (k,)
            Times, s, finite.
        outside : {"raise", "clip", "extrapolate"}, optional
            A time outside ``[t0, tf]`` (by more than 1e-12 relative, the
            rounding of the node times): raise ``DomainError`` (default),
            evaluate at the nearest end ("clip"), or continue the polynomials
            of the end segment ("extrapolate"; unbounded growth far away).

        Returns
        -------
        x : ndarray, shape (n_x, k)
        u : ndarray, shape (n_u, k)

        Raises
        ------
        DomainError
            A time outside the window with ``outside="raise"``.
        NonFiniteError
            A NaN or infinite time.

        Examples
        --------
        >>> from rlv_igc import gpm
        >>> from rlv_igc.gpm.examples import linear_quadratic
        >>> sol = gpm.solve(linear_quadratic(), mesh=gpm.Mesh.uniform(1, 8))
        >>> x, u = sol.interpolate([0.0, 0.5, 1.0])
        >>> x.shape, bool(abs(x[0, 0] - 1.0) < 1e-12)
        ((1, 3), True)
        >>> sol.interpolate([1.5])
        Traceback (most recent call last):
        ...
        rlv_igc.errors.DomainError: time 1.5 s is outside the solution's window [t0, tf] = [0.0, 1.0] s (1 of 1 times outside); pass outside='clip' or 'extrapolate' to evaluate there
        >>> bool(abs(sol.interpolate([1.5], outside="clip")[0][0, 0] - sol.xf[0]) < 1e-9)
        True
        """
        from rlv_igc.gpm._kernels import locate      # numba, on first use

        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        if outside not in OUTSIDE_MODES:
            raise ValueError(f"outside must be one of {OUTSIDE_MODES}; found {outside!r}")
        seg, loc = np.empty(t.size, dtype=np.int64), np.empty(t.size)
        tol = (_WINDOW_RTOL * max(abs(self.t0), abs(self.tf), self.tf - self.t0) if outside == "raise"
               else -1.0)
        if locate(t, self.t0, self.tf, self.mesh.breaks, tol, outside == "clip", seg, loc):
            self._local(t, outside)                 # raises the error that names the bad times
        return self._evaluate(seg, loc, _kernel_matrix)

    def _interpolate_reference(self, t, *, outside="raise"):
        """:meth:`interpolate` with numpy's search and matrices: the readable reference of its kernels."""
        _, seg, loc = self._local(t, outside)
        return self._evaluate(seg, loc, lg_interpolation_matrix)

    def _evaluate(self, seg, loc, matrix):
        """States and controls at local ``loc`` of segments ``seg``; ``matrix(n, kind, points)``
        gives the interpolation matrices (both forms give the same numbers, bit for bit)."""
        x = np.empty((self.problem.n_x, seg.size))
        u = np.empty((self.problem.n_u, seg.size))
        if seg.size and (seg == seg[0]).all():
            groups = ((int(seg[0]), slice(None)),)          # one segment (most calls in flight)
        else:
            groups = ((int(s), seg == s) for s in np.unique(seg))
        for s, sel in groups:
            n = int(self.mesh.degrees[s])
            i = int(self.mesh.start[s])
            ls = loc[sel]
            x[:, sel] = self.x[:, i:i + n + 1] @ matrix(n, "state", ls).T
            u[:, sel] = self.u[:, i + 1:i + n + 1] @ matrix(n, "lg", ls).T
        lb, ub = self.problem.u_bounds
        return x, np.clip(u, lb[:, None], ub[:, None])

    def interpolate_costate(self, t, *, outside="raise"):
        """Costates at times t: Lagrange through segment start, LG points, end.

        Parameters
        ----------
        t : array_like, shape (k,)
            Times, s.
        outside : {"raise", "clip", "extrapolate"}, optional
            As in ``interpolate``.

        Returns
        -------
        ndarray, shape (n_x, k)
        """
        t, seg, loc = self._local(t, outside)
        lam = np.empty((self.problem.n_x, t.size))
        for s in np.unique(seg):
            sel = seg == s
            n = int(self.mesh.degrees[s])
            i = int(self.mesh.start[s])
            vals = np.concatenate((self.costate[:, i:i + n + 1],
                                   self._segment_end_costate(s)[:, None]), axis=1)
            lam[:, sel] = vals @ lg_interpolation_matrix(n, "costate", loc[sel]).T
        return lam

    def _segment_end_costate(self, s):
        return self.nlp["costate_end"][:, s]

    def raise_on_failure(self):
        """Raise ``ConvergenceError`` if the solve failed; return self otherwise."""
        if not self.success:
            raise ConvergenceError(
                f"GPM solve of {self.problem.name!r} failed: {self.status}: {self.message}")
        return self

    def __repr__(self):
        return (f"Solution(success={self.success}, status={self.status!r}, "
                f"cost={self.cost:.8g}, tf={self.tf:.6g}, mesh={self.mesh!r})")
