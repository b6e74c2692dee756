"""numba kernels of the Newton re-solve (:mod:`rlv_igc.gpm.newton`) and of
:meth:`rlv_igc.gpm.Solution.interpolate` (its search of the segments), imported on first use
(importing :mod:`rlv_igc.gpm` does not import numba)."""

import numpy as np
from numba import njit


@njit(cache=True)
def symmetric_product(rows, cols, data, x, y):
    """y = K x for the symmetric K whose upper triangle (``rows <= cols``) holds ``data``.

    The readable reference is ``K_u @ x + K_u.T @ x - diag(K_u) * x`` with the
    upper triangle ``K_u`` (``tests/test_gpm_newton.py``)."""
    y[:] = 0.0
    for k in range(data.size):
        r, c, v = rows[k], cols[k], data[k]
        y[r] += v * x[c]
        if r != c:
            y[c] += v * x[r]


@njit(cache=True)
def locate(t, t0, tf, breaks, tol, clip, seg, loc):
    """Segment ``seg[p]`` and local tau ``loc[p]`` of each time ``t[p]`` on a mesh of ``breaks``.

    Returns 0, or at the first bad time: 1 (not finite), 2 (outside ``[t0 - tol, tf + tol]``;
    checked only when ``tol >= 0`` and not ``clip``). ``clip`` evaluates a time outside at the
    nearest end. The readable reference is ``Solution._local``.
    """
    span = tf - t0
    last = breaks.size - 2
    for p in range(t.size):
        tp = t[p]
        if not np.isfinite(tp):
            return 1
        if clip:
            tp = min(max(tp, t0), tf)
        elif tol >= 0.0 and (tp < t0 - tol or tp > tf + tol):
            return 2
        tau = 2.0 * (tp - t0) / span - 1.0 if span > 0 else 0.0
        k = np.searchsorted(breaks, tau, side="right") - 1
        k = min(max(k, 0), last)
        seg[p] = k
        loc[p] = 2.0 * (tau - breaks[k]) / (breaks[k + 1] - breaks[k]) - 1.0
    return 0


#: longest row :func:`barycentric_matrix` sums (numpy's pairwise sum splits longer ones; a recursive
#: numba function cannot be cached, and no mesh of the package comes near 127 points a segment)
PAIRWISE_BLOCK = 128


@njit(cache=True)
def _pairwise_sum(a, n):
    """``a[:n].sum()`` in numpy's order for ``n <= PAIRWISE_BLOCK`` (numpy 2.x ``pairwise_sum``:
    a plain loop below 8 terms, else 8 accumulators), so the result is numpy's to the last bit."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[0], a[1], a[2], a[3]
    r4, r5, r6, r7 = a[4], a[5], a[6], a[7]
    i = 8
    while i < n - (n % 8):
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[i]
        i += 1
    return res


@njit(cache=True)
def barycentric_matrix(s, b, x):
    """The interpolation matrix ``M[p, j] = (b_j / (x_p - s_j)) / sum_i (b_i / (x_p - s_i))``.

    A point within 1e-300 of a support point takes its value (a one-hot row).
    The readable reference is :func:`rlv_igc.gpm.nodes._barycentric_matrix`
    (numpy); this is it operation for operation, the row sums in numpy's
    pairwise order, so the two agree bit for bit
    (``tests/test_gpm_interpolation_kernel.py``). At most
    :data:`PAIRWISE_BLOCK` support points.
    """
    k, m = x.size, s.size
    out = np.empty((k, m))
    c = np.empty(m)
    for p in range(k):
        hit = -1
        for j in range(m):
            d = x[p] - s[j]
            if abs(d) < 1e-300:
                hit = j
                d = 1.0
            c[j] = b[j] / d
        if hit >= 0:
            for j in range(m):
                out[p, j] = 0.0
            out[p, hit] = 1.0
            continue
        total = 0.0 + _pairwise_sum(c, m)
        for j in range(m):
            out[p, j] = c[j] / total
    return out
