"""Tolerances by meaning: one rule for every recomputed float the tests compare.

The rule
--------
A float that a test recomputes (a store row flown again, a figure array
against ``tests/data/reference``, a compiled kernel against its Python
reference, a number printed or glued in the book) is compared at the
*resolution of the quantity it is*, never at a count of rounding digits::

    |got - want| <= abs + rel * |want|          (Resolution.abs, Resolution.rel)

``abs`` is the quantity's physical resolution in its own unit (1e-3 ft/s of
a terminal speed error, 0.05 psf of a dynamic pressure); it is also the
floor that makes a near-zero value (a miss of 5e-8 ft/s at the h_f
crossing, a shortfall of 1e-9 ft*lbf) compare as the zero it is. ``rel``
is used only where the meaning is relative (a moment against the demand
scale, a dimensionless ratio). Counts, stop reasons, flags, seeds and the
uniform draws compare exactly (:data:`EXACT`). A figure's array with no
physical resolution of its own (a Lyapunov function, a Bode magnitude) is
compared at a fraction of its plotted range (``tools/make_reference.py``).

Why: IPOPT, MUMPS and BLAS round differently from one CPU to the next
(vector width, FMA, thread count, ``OPENBLAS_CORETYPE``); the generated C
truth and numpy order their sums differently. Every digit below a
quantity's resolution is machine noise, so a test that compares those
digits fails on a new machine with the same physical answer (issue 21:
``terminal_error.at_h_f_crossing.V_ftps`` 5.2e-7 against a stored 4.9e-8
ft/s). Every resolution below is still far below a physically different
answer, so the tests keep failing where they should: 0.01 ft/s on a
terminal error, a different stop reason, a count off by one
(``tests/test_tolerances.py`` shows each).

What a different machine gets: exactly these tolerances. The committed
stores and reference arrays record the CPU and BLAS they were made with
(``provenance.json``, ``tests/data/reference/machine.json``); a machine
that differs from it passes when it agrees to the resolutions here.
"""

import re
from dataclasses import dataclass

import numpy as np

__all__ = ["Resolution", "RESOLUTION", "EXACT", "resolution", "within", "assert_close", "approx",
           "store_column_kind", "assert_row_replays", "LOCKSTEP_REL"]


@dataclass(frozen=True)
class Resolution:
    """The resolution of one kind of quantity: ``|got - want| <= abs + rel * |want|``.

    Attributes
    ----------
    abs : float
        Physical resolution (and near-zero floor), in ``unit``.
    rel : float
        Relative part (dimensionless), 0 where the meaning is absolute.
    unit : str
    why : str
        One line: why this is the resolution.
    """

    abs: float
    rel: float
    unit: str
    why: str


#: Quantities compared exactly: integers, strings, flags and the uniform draws (bit-exact PCG64).
EXACT = "exact"

#: Compiled (numba twin, generated C with its own operation order) against the Python reference,
#: sample for sample from the same state: relative to each channel's scale. A wrong coefficient,
#: sign or index moves a channel by >= 1e-6 of its scale; FMA and summation order by ~1e-14 per
#: operation, ~1e-11 after the SOSM's fractional powers and the allocator's active-set solves.
LOCKSTEP_REL = 1e-9

RESOLUTION = {
    # (35) misses. At the h_f crossing (interpolated) h is 0 by construction and V, gamma are
    # continuous in rounding; at the stopping sample the closed loop's chattering carries
    # rounding to ~3e-3 ft, 2e-4 ft/s, 7e-7 deg (measured: the same rows flown on an Intel
    # Xeon and an AMD EPYC).
    "terminal_h_ft": Resolution(1e-2, 0.0, "ft", "(35) bound is 30 ft; 0.01 ft is 3e-4 of it"),
    "terminal_V_ftps": Resolution(1e-3, 0.0, "ft/s", "(35) bound is 3 ft/s; 1e-3 ft/s is 3e-4 of it"),
    "terminal_gamma_deg": Resolution(1e-5, 0.0, "deg", "(35) bound is 0.1 deg; 1e-5 deg is 1e-4 of it"),
    # Event times and a plan's node times: one 5 ms control sample (measured: 1.3e-5 s for the
    # h_f crossing of a replay, 9e-4 s for the final time of the retarget plan on another CPU).
    "time_s": Resolution(5e-3, 0.0, "s", "one 5 ms control sample (T_SAMPLE)"),
    # States of a trajectory (an IPOPT optimum, converged to 1e-8 scaled: another CPU may stop
    # at a neighbouring iterate; measured 0.33 ft, 0.017 ft/s, 1.1e-5 rad for the retarget plan).
    "altitude_ft": Resolution(1.0, 0.0, "ft", "1 ft of 80,000-260,000 ft"),
    "velocity_ftps": Resolution(0.1, 0.0, "ft/s", "0.1 ft/s of 2,000-25,000 ft/s"),
    "position_angle_rad": Resolution(5e-6, 0.0, "rad", "longitude/latitude: ~100 ft on the ground"),
    "path_angle_rad": Resolution(1e-5, 0.0, "rad", "gamma, chi: 6e-4 deg"),
    "attitude_angle_rad": Resolution(1e-4, 0.0, "rad", "alpha, sigma: 6e-3 deg, 1/5 of the SOSM's tracking"),
    "rate_degps": Resolution(1e-3, 0.0, "deg/s", "a plan rate: 1e-3 deg/s integrates to 1e-4 deg in 0.1 s"),
    # Surface deflections and held angles.
    "surface_angle_deg": Resolution(1e-3, 0.0, "deg", "1e-3 deg of a +-40 deg surface"),
    # SOSM tracking-error maxima chatter: a replay on another CPU moves them by 2e-4 deg.
    "tracking_error_deg": Resolution(1e-3, 0.0, "deg", "1/30 of the 0.03 deg tracking accuracy"),
    # Command jumps at a re-plan: zero to rounding with latency compensation, degrees without.
    "command_jump_deg": Resolution(1e-6, 0.0, "deg", "a real jump is > 0.1 deg; rounding gives 1e-14"),
    # Path quantities (eqs. 4-6), well below a thousandth of their limits 70 / 400 / 2.5
    # (measured between CPUs: 3e-4, 4.5e-3, 3.6e-5 for a plan; 2e-5, 1e-5, 6e-6 for a flight).
    "heat_rate": Resolution(0.01, 0.0, "Btu/ft^2/s", "1.4e-4 of the 70 Btu/ft^2/s limit"),
    "dynamic_pressure_psf": Resolution(0.05, 0.0, "psf", "1.25e-4 of the 400 psf limit"),
    "load_factor_g": Resolution(2e-4, 0.0, "g", "8e-5 of the 2.5 g limit"),
    # Moments (ft*lbf): relative to the demand scale; shortfalls are zero below 0.01 ft*lbf.
    "moment_ftlbf": Resolution(0.0, 1e-6, "ft*lbf", "1e-6 of the demand (the allocator's tolerance)"),
    "shortfall_ftlbf": Resolution(0.01, 0.0, "ft*lbf", "a real shortfall is > 1e2 ft*lbf; rounding 1e-9"),
    # Dimensionless. Ratios from the vehicle data alone (held-moment shares, cancel reach).
    "ratio": Resolution(1e-6, 1e-4, "1", "1e-4 of the ratio: three significant digits of a table"),
    # The share of an axis' authority the demand uses at its peak (a chattering maximum).
    "authority_ratio": Resolution(1e-4, 1e-3, "1", "printed to three decimals; 7e-6 between CPUs"),
    # How far the demand at one sample can be scaled inside the attainable set: its direction
    # carries the SOSM's chattering (the trim reach at the failure, ~74: 1.4 % from an Intel Xeon
    # to an AMD EPYC, 3.2 % with OpenBLAS's SandyBridge kernels).
    "reach": Resolution(0.0, 0.1, "1", "a reach factor to 10 %; another surface or mode moves it x2-x4"),
    "sample_fraction": Resolution(2e-3, 0.0, "1", "a few 0.1 s samples of a 725 s flight"),
    # The largest cut of the sensed-load limiter or terminal correction of a flight (issue 18):
    # it follows the sensed load's rate, which carries the SOSM's chattering.
    "command_cut_deg": Resolution(0.01, 1e-3, "deg", "0.01 deg or 0.1 % of a cut of up to 30 deg"),
    # The limiter acts on a 0.1 s grid (PathProtection.period): its first active period is
    # either the same on another CPU or a whole period away.
    "limiter_period_s": Resolution(0.1 + 1e-9, 0.0, "s", "one period of the limiter's 0.1 s grid"),
    # Counts of a flight's 5 ms samples or of its 0.1 s limiter and terminal periods: the stop
    # may move by one 5 ms sample ("time_s"), which moves such a count by one.
    "period_count": Resolution(1.0, 0.0, "1", "one sample or period of a flight's length"),
    # Periods in which the limiter acted: a threshold on the sensed load, which carries the
    # SOSM's chattering (~1,700 of ~7,000 periods in a dispersed flight).
    "active_period_count": Resolution(5.0, 0.02, "1", "2 % of the active periods, +-5"),
}


_KIND_OF_COLUMN = (
    # store columns of rlv_igc.campaign.run_one, first match wins
    (r"^draw\.", EXACT),
    (r"^(terminal_error\..*|taem)\.h_ft$", "terminal_h_ft"),
    (r"^(terminal_error\..*|taem)\.V_ftps$", "terminal_V_ftps"),
    (r"^(terminal_error\..*|taem)\.gamma_deg$", "terminal_gamma_deg"),
    (r"^protection\.first_active_t_s$", "limiter_period_s"),
    (r"(^|[._])t(ime)?_s$|runaway_s$", "time_s"),
    (r"^max_tracking_error_deg\.", "tracking_error_deg"),
    (r"^max_command_jump_deg\.", "command_jump_deg"),
    (r"^path_(max|limits)\.heat_rate$", "heat_rate"),
    (r"^path_(max|limits)\.dynamic_pressure$", "dynamic_pressure_psf"),
    (r"^path_(max|limits)\.load_factor$", "load_factor_g"),
    (r"shortfall_ftlbf", "shortfall_ftlbf"),
    (r"_fraction(_jets)?$", "sample_fraction"),
    (r"(held|drift|deflection)_deg$", "surface_angle_deg"),
    (r"authority_ratio\.\w+$", "authority_ratio"),
    (r"(trim|coupled)_reach(_jets)?$", "reach"),
    (r"(held_moment_ratio\.\w+|cancel_reach(_jets)?)$|^inertia_error$", "ratio"),
    (r"^aero_scale_estimate\.(lift|drag)_scale$", "ratio"),     # the estimates of K_L, K_D
    (r"^aero_scale_estimate\.tau_s$", EXACT),                   # the estimator's setting
    (r"^terminal\.last_(aero|drag)_scale$", "ratio"),           # the terminal predictor's K_L, K_D
    (r"^(protection\.max_cut_(alpha|sigma)|terminal\.max_delta_alpha)_deg$", "command_cut_deg"),
    (r"^resolve_budget\.(budget|interval)_s$", EXACT),         # settings of the budget
)


#: Integer columns compared at a resolution (the others, seeds, indices, the re-solve and
#: feedback counts, compare exactly): first match wins.
_KIND_OF_COUNT = (
    (r"^aero_scale_estimate\.sensed_samples_(lift|drag)$", "period_count"),
    (r"^(protection|terminal)\.updates$", "period_count"),
    (r"^protection\.active_updates$", "active_period_count"),
)


def store_count_kind(name):
    """The kind of an integer store column compared at a resolution, or ``EXACT``.

    Examples
    --------
    >>> store_count_kind("protection.active_updates"), store_count_kind("feedback_count")
    ('active_period_count', 'exact')
    """
    for pattern, kind in _KIND_OF_COUNT:
        if re.search(pattern, name):
            return kind
    return EXACT


def store_column_kind(name):
    """The kind of quantity a campaign-store column holds (a key of :data:`RESOLUTION` or ``EXACT``).

    Examples
    --------
    >>> store_column_kind("terminal_error.at_h_f_crossing.V_ftps")
    'terminal_V_ftps'
    >>> store_column_kind("analysis.max_shortfall_ftlbf.yaw"), store_column_kind("draw.CL_scale")
    ('shortfall_ftlbf', 'exact')
    """
    for pattern, kind in _KIND_OF_COLUMN:
        if re.search(pattern, name):
            return kind
    raise KeyError(f"no tolerance by meaning for store column {name!r}: add it to tests/tolerances.py")


def resolution(kind):
    """The :class:`Resolution` of a kind (``KeyError`` naming the known kinds otherwise)."""
    try:
        return RESOLUTION[kind]
    except KeyError:
        raise KeyError(f"unknown quantity kind {kind!r}; known: {sorted(RESOLUTION)}") from None


def within(kind, got, want, *, scale=None):
    """True when ``got`` equals ``want`` at the resolution of ``kind`` (element-wise for arrays).

    Parameters
    ----------
    kind : str
        A key of :data:`RESOLUTION`, or ``EXACT``.
    got, want : float or array_like
    scale : float, optional
        The size the relative part refers to (e.g. a moment's demand scale);
        default ``|want|`` element-wise.

    Examples
    --------
    >>> within("terminal_V_ftps", 5.2e-7, 4.9e-8), within("terminal_V_ftps", 0.01, 0.0)
    (True, False)
    """
    if kind == EXACT:
        return bool(np.array_equal(np.asarray(got), np.asarray(want)))
    r = resolution(kind)
    g, w = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    if g.shape != w.shape or not np.array_equal(np.isfinite(g), np.isfinite(w)):
        return False
    fin = np.isfinite(w)
    if not np.array_equal(g[~fin], w[~fin], equal_nan=True):     # the same infinities and NaNs
        return False
    size = np.abs(w[fin]) if scale is None else float(scale)
    return bool(np.all(np.abs(g[fin] - w[fin]) <= r.abs + r.rel * size))


def assert_close(kind, got, want, what="", *, scale=None):
    """Assert :func:`within`, with a message naming the quantity, the difference and its resolution."""
    if within(kind, got, want, scale=scale):
        return
    if kind == EXACT:
        raise AssertionError(f"{what}: {got!r} != {want!r} (compared exactly)")
    r = resolution(kind)
    g, w = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    diff = np.nanmax(np.abs(g - w)) if g.shape == w.shape else float("nan")
    raise AssertionError(f"{what}: {got!r} vs {want!r}: |difference| {diff:.3g} {r.unit} > resolution of "
                         f"{kind} ({r.abs:g} {r.unit} + {r.rel:g} x |value|; {r.why})")


def approx(kind, want):
    """``pytest.approx(want)`` at the resolution of ``kind`` (for ``assert got == approx(...)``)."""
    import pytest

    r = resolution(kind)
    return pytest.approx(want, abs=r.abs, rel=r.rel)


_TIMING = {"wall_time_s", "task_time_s", "worker", "resolve_budget.worst_resolve_s",
           "resolve_budget.over_interval", "resolve_budget.timeouts"}   # wall-time counts
_NUMBER = re.compile(r"[-+]?\d+\.\d+(?:e[-+]?\d+)?")


def assert_row_replays(stored, again):
    """A campaign-store row flown again equals the stored one, each column at its resolution.

    Seeds, draws, the re-solve and feedback counts, the stop reason and the
    outcome compare exactly; the counts of samples and periods of a flight
    at :func:`store_count_kind`'s resolution;
    every float at :func:`store_column_kind`'s resolution (a physically
    different flight moves the path maxima and the terminal state by far
    more); the message's text exactly and its numbers to 1e-3 relative (it
    prints the path maxima it stopped on). Timings are not compared.
    """
    for k, v in stored.items():
        if k in _TIMING or k.startswith("solve_time_s"):
            continue
        w = again.get(k)
        if isinstance(v, float):
            assert isinstance(w, float), f"{k}: {w!r}, stored {v!r}"
            assert_close(store_column_kind(k), w, v, k)
        elif (isinstance(v, (int, np.integer)) and not isinstance(v, bool)
              and store_count_kind(k) != EXACT):
            assert isinstance(w, (int, np.integer)), f"{k}: {w!r}, stored {v!r}"
            assert_close(store_count_kind(k), float(w), float(v), k)
        elif isinstance(v, str) and k == "message":
            assert _NUMBER.sub("#", w) == _NUMBER.sub("#", v), k
            a, b = (np.array([float(x) for x in _NUMBER.findall(s)]) for s in (w, v))
            assert a.shape == b.shape and np.allclose(a, b, rtol=1e-3, atol=0), f"{k}: {w!r} vs {v!r}"
        else:
            assert w == v, f"{k}: {w!r}, stored {v!r} (compared exactly)"
