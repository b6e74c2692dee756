"""``Solution.interpolate`` (its segment search in numba) against its readable reference.

The flight software interpolates the active plan several times per 0.1 s
(commands, the latency predictor, the terminal predictor, the next warm
start). ``interpolate`` finds each time's segment and local tau in a numba
kernel (:func:`rlv_igc.gpm._kernels.locate`: the numpy of ``Solution._local``
cost more than the interpolation itself) and then forms the same
interpolation matrices and products as ``Solution._interpolate_reference``.
The two must agree **bit for bit**: a robust closed loop that re-plans
every second carries a last-bit change of its plan's interpolant into
its path maxima (a first version that summed the barycentric formula in
its own order moved ``case2-robust`` run 1's load-factor maximum by 1e-3
and its limiter's cuts by 10 %, and no committed store replayed). They are
compared on a mixed-degree mesh, at random times, at the node times,
outside the window in every mode, and on errors.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlv_igc import gpm
from rlv_igc.errors import DomainError, NonFiniteError
from rlv_igc.gpm import examples as ex

MESH = gpm.Mesh([-1.0, -0.6, 0.1, 0.5, 1.0], [3, 7, 5, 4])


@pytest.fixture(scope="module")
def solution():
    sol = gpm.GaussPseudospectral(ex.orbit_raising(), MESH).solve()
    assert sol.success, sol.status
    return sol


def _same(a, b):
    for p, q in zip(a, b):
        assert p.shape == q.shape
        np.testing.assert_array_equal(p, q)


def test_the_kernel_equals_the_reference_at_the_nodes_and_between(solution):
    s = solution
    t = np.concatenate([s.t, np.linspace(s.t0, s.tf, 257), [s.t0, s.tf]])
    x, u = s.interpolate(t)
    _same((x, u), s._interpolate_reference(t))
    # at the node times the interpolant takes the node values (to the rounding of t -> tau)
    np.testing.assert_allclose(x[:, :s.t.size], s.x, rtol=1e-12, atol=1e-12)


@settings(deadline=None, max_examples=80)
@given(st.lists(st.floats(-0.2, 1.2, allow_nan=False), min_size=0, max_size=40),
       st.sampled_from(["clip", "extrapolate"]))
def test_the_kernel_equals_the_reference_at_any_time(solution, fractions, outside):
    s = solution
    t = s.t0 + np.asarray(fractions, dtype=float) * (s.tf - s.t0)
    a = s.interpolate(t, outside=outside)
    assert a[0].shape == (s.problem.n_x, t.size) and a[1].shape == (s.problem.n_u, t.size)
    _same(a, s._interpolate_reference(t, outside=outside))


@pytest.mark.parametrize("t, error", [([0.5, np.nan], NonFiniteError), ([np.inf], NonFiniteError),
                                      ("after", DomainError), ("before", DomainError)])
def test_the_kernel_raises_the_references_errors(solution, t, error):
    s = solution
    t = {"after": [s.tf + 1.0], "before": [s.t0, s.t0 - 1.0]}.get(t, t) if isinstance(t, str) else t
    with pytest.raises(error) as fast:
        s.interpolate(t)
    with pytest.raises(error) as ref:
        s._interpolate_reference(t)
    assert str(fast.value) == str(ref.value)
    with pytest.raises(ValueError, match="outside must be one of"):
        s.interpolate([s.t0], outside="wrap")


def test_a_time_rounded_past_the_end_is_inside(solution):
    # t0 + (tau + 1)(tf - t0)/2 at tau = 1 may round past tf: within 1e-12 relative it counts as tf
    s = solution
    t = s.tf * (1.0 + 1e-14) if s.tf > 0 else s.tf + 1e-14
    x, _ = s.interpolate([t])
    np.testing.assert_allclose(x[:, 0], s.xf, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("outside", ["raise", "clip", "extrapolate"])
def test_locate_equals_local(solution, outside):
    from rlv_igc.gpm._kernels import locate

    s = solution
    lo, hi = (0.0, 1.0) if outside == "raise" else (-0.3, 1.3)
    t = s.t0 + np.random.default_rng(20261213).uniform(lo, hi, 500) * (s.tf - s.t0)
    t = np.concatenate([t, s.t, [s.tf * (1 + 1e-14)] if outside == "raise" else []])
    seg, loc = np.empty(t.size, dtype=np.int64), np.empty(t.size)
    tol = 1e-12 * max(abs(s.t0), abs(s.tf), s.tf - s.t0) if outside == "raise" else -1.0
    assert locate(t, s.t0, s.tf, s.mesh.breaks, tol, outside == "clip", seg, loc) == 0
    _, seg_ref, loc_ref = s._local(t, outside)
    np.testing.assert_array_equal(seg, seg_ref)
    np.testing.assert_array_equal(loc, loc_ref)


@pytest.mark.parametrize("kind", ["state", "lg", "costate"])
def test_the_barycentric_kernel_is_numpys_to_the_last_bit(kind):
    # every degree of the package's meshes and beyond (the row sums take numpy's pairwise
    # order: below 8 terms, 8 accumulators up to 128), points anywhere and on the supports
    from rlv_igc.gpm._kernels import barycentric_matrix
    from rlv_igc.gpm.nodes import _barycentric_matrix, _lg_support

    rng = np.random.default_rng(20261213)
    for n in range(1, 41):
        s, b = _lg_support(n, kind)
        for x in (rng.uniform(-1.0, 1.0, 1), rng.uniform(-1.0, 1.0, 37), s.copy(), rng.uniform(-1.5, 1.5, 5)):
            with np.errstate(divide="ignore", invalid="ignore"):   # the reference divides a row
                ref = _barycentric_matrix(s, b, x)                   # it then overwrites (a hit)
            np.testing.assert_array_equal(barycentric_matrix(s, b, x), ref)


def test_a_segment_past_the_kernels_block_uses_numpy():
    # a degree >= PAIRWISE_BLOCK: numpy's own matrices (its pairwise sum splits such rows)
    from rlv_igc.gpm._kernels import PAIRWISE_BLOCK

    sol = gpm.GaussPseudospectral(ex.linear_quadratic(), gpm.Mesh([-1.0, 0.0, 1.0], [4, PAIRWISE_BLOCK])).solve()
    assert sol.success, sol.status
    t = np.linspace(sol.t0, sol.tf, 50)
    _same(sol.interpolate(t), sol._interpolate_reference(t))
