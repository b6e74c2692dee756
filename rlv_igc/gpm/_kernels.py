"""numba kernels of the Newton re-solve (:mod:`rlv_igc.gpm.newton`), imported on first use
(importing :mod:`rlv_igc.gpm` does not import numba)."""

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
