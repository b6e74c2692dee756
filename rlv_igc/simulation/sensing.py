"""The boundary between the truth and the flight software in the closed loop (issue 18).

:class:`Sensing` is the only place of :func:`rlv_igc.simulation.closed_loop.fly`
where the truth vehicle meets the flight software, and it meets it as
arrays only:

* **truth side** (here): after every stretch of the 5 ms loop (a guidance
  interval, or one 0.1 s period when the limiter or the terminal feedback
  reads the sensed load), the true
  aerodynamic specific force in body axes at each recorded truth sample
  (:func:`rlv_igc.dynamics.specific_force.aerodynamic_specific_force` on
  the *truth* vehicle) and the true body rates go through the IMU model
  (:class:`rlv_igc.navigation.Imu`); the truth states go through the
  navigation error (:class:`rlv_igc.navigation.Navigator`);
* **flight software**: the estimator
  (:class:`rlv_igc.navigation.AeroScaleEstimator`, nominal vehicle) sees
  the IMU's output and the navigated states; the guidance gets the
  navigated state and the estimates ``K_L, K_D``.

Why in Python from the recorded samples and not as an extra output of the
generated C truth: the compiled 5 ms loop already writes the full truth
state of every sample into the flight's record buffer, and the specific
force is a closed-form function of that state (lift and drag of eqs.
(4)-(6), one rotation), so one vectorised numpy evaluation per guidance
interval (200 samples), IMU and estimator included, costs about 2 ms (a
few percent of a flight's wall time, 1.4 s of a 725 s Case-1 flight; with
the limiter on, one evaluation per 0.1 s period costs about 0.7 ms, 4 s of
a dispersed flight, measured with cProfile in issue 18) and
leaves the kernel, its record layout and the C generator (which another
change parameterises) untouched; an extra output of the generated C would
cost nearly nothing but would change the kernel's interface. The estimates
are needed only at the re-plans (every 1 s), so batching an interval
changes nothing the guidance sees: the re-plan at ``t_i`` uses the
samples before ``t_i``. For the same reason the estimator runs lazily:
:meth:`Sensing.sense` measures (IMU, navigation, the sensed load factor
the limiter reads every 0.1 s) and keeps the measurements; the estimator
filters all of them at once when an estimate is read (the re-plan's
keywords, :attr:`Sensing.estimates`, the record). The filter is a
recursion over samples, so one call on the whole stretch gives the same
numbers as ten on its 0.1 s periods (tested bit for bit), at a tenth of
the calls (5.7 of a dispersed flight's 29 CPU-seconds were the estimator
called every period, cProfile, 2026-12-24). The navigation error of each stretch is drawn
before it is flown (:meth:`Sensing.x_error`), so the attitude loop inside
it sees the same navigated state as the sensing afterwards.
"""

import functools
import inspect

import numpy as np

from rlv_igc.dynamics.specific_force import aerodynamic_specific_force
from rlv_igc.navigation import NAVIGATION_ERROR, NAVIGATION_GRADE, AeroScaleEstimator, Imu, Navigator

__all__ = ["Sensing", "accepts_aero_scales"]


def accepts_aero_scales(guidance):
    """Whether ``guidance.resolve`` takes the ``lift_scale`` and ``drag_scale`` keywords."""
    resolve = getattr(guidance, "resolve", None)
    resolve = getattr(resolve, "__func__", resolve)      # a bound method: its function
    try:
        return _takes_scales(resolve)
    except TypeError:                                     # unhashable: read it uncached
        return _takes_scales.__wrapped__(resolve)


@functools.lru_cache(maxsize=64)
def _takes_scales(function):
    """Read once per function (the flight software asks at every guidance step)."""
    try:
        params = inspect.signature(function).parameters
    except (TypeError, ValueError):
        return False
    return "lift_scale" in params and "drag_scale" in params


class Sensing:
    """IMU, navigation error and the on-board estimator of one flight.

    Parameters
    ----------
    case : Case
        Uses ``vehicle`` (the flight software's), ``plant_vehicle`` (the
        truth, for the specific force only), ``dt``, ``seed``,
        ``estimator`` and ``navigation_error``.
    n_samples : int
        Length of the flight's sample buffer.

    Attributes
    ----------
    estimates : ndarray, shape (n_samples, 2)
        ``[K_L, K_D]`` after each sample (NaN where not flown). Reading it
        (or :attr:`sensed`, or :meth:`resolve_keywords`) first runs the
        estimator on the samples measured since it last ran (:meth:`flush`).
    load_factor_sensed : ndarray, shape (n_samples,)
        The accelerometers' body-normal load factor ``-f_z / g0`` at each
        sample, g (what a sensed-load limiter may use; NaN where not flown).
    """

    def __init__(self, case, n_samples):
        self._truth = case.plant_vehicle                  # truth side only: never handed on
        self.imu = Imu(NAVIGATION_GRADE, case.dt, case.seed)
        self.nav = Navigator(NAVIGATION_ERROR, case.dt, case.seed, enabled=case.navigation_error)
        self.estimator = AeroScaleEstimator(case.vehicle, case.dt)
        self.use_estimates = bool(case.estimator)
        self._estimates = np.full((int(n_samples), 2), np.nan)
        self._sensed = np.zeros((int(n_samples), 2), dtype=bool)
        self.load_factor_sensed = np.full(int(n_samples), np.nan)
        self._g0 = float(case.vehicle.g0)
        self._pending = []              # (k0, x_nav, f_meas) measured, not yet filtered

    @property
    def estimates(self):
        """``[K_L, K_D]`` after each sample, shape (n_samples, 2) (NaN where not flown)."""
        self.flush()
        return self._estimates

    @property
    def sensed(self):
        """Whether each sample updated ``K_L``, ``K_D``, shape (n_samples, 2)."""
        self.flush()
        return self._sensed

    def flush(self):
        """Run the estimator on the samples measured since it last ran (one call for all)."""
        if not self._pending:
            return
        k0 = self._pending[0][0]
        if len(self._pending) == 1:
            _, x_nav, f_meas = self._pending[0]
        else:
            x_nav = np.concatenate([p[1] for p in self._pending])
            f_meas = np.concatenate([p[2] for p in self._pending])
        K = self.estimator.update(x_nav, f_meas)
        self._pending = []
        self._estimates[k0:k0 + K.shape[0]] = K
        self._sensed[k0:k0 + K.shape[0]] = self.estimator.last_sensed

    def set_truth(self, vehicle):
        """The truth vehicle changed in flight (a scheduled truth jump): its specific force from now on."""
        self._truth = vehicle

    def sense(self, x_true, k0):
        """Process the truth samples ``k0, k0 + 1, ...`` of one interval (rows of ``x_true``, (n, 12))."""
        x = np.asarray(x_true, dtype=float)
        if x.shape[0] == 0:
            return
        f_meas, _omega_meas = self.imu.measure(aerodynamic_specific_force(x, self._truth), x[:, 9:12])
        x_nav = self.nav.navigated(x)
        self.load_factor_sensed[k0:k0 + x.shape[0]] = -f_meas[:, 2] / self._g0
        if self._pending:               # the filter runs over consecutive samples only
            k_last, x_last, _ = self._pending[-1]
            if k0 != k_last + x_last.shape[0]:
                self.flush()
        self._pending.append((int(k0), x_nav, f_meas))

    def x_error(self, n):
        """The navigation error of the next ``n`` samples, (n, 12), or None (navigation ideal).

        The 5 ms loop adds it to the truth before its attitude controller and allocator see
        the state (:meth:`rlv_igc.simulation.fastloop.ClosedLoopKernel.run`); :meth:`sense`
        then navigates the same samples with the same rows.
        """
        return self.nav.ahead(n)

    def navigated_now(self, x_true):
        """The navigated state (12,) the guidance sees at the current sample."""
        return self.nav.current(x_true)

    def resolve_keywords(self, guidance):
        """``{"lift_scale": K_L, "drag_scale": K_D}`` for the re-plan, or ``{}`` (estimator off, or
        a guidance whose ``resolve`` does not take them yet)."""
        if not (self.use_estimates and accepts_aero_scales(guidance)):
            return {}
        self.flush()
        K_L, K_D = (float(v) for v in self.estimator.estimate)
        return {"lift_scale": K_L, "drag_scale": K_D}

    def record(self, history, n_rec, every, guidance):
        """Add ``lift_scale_est``, ``drag_scale_est`` to ``history`` and the final estimates to its summary.

        The final estimates are those after the last recorded sample ``n_rec - 1`` (the loop may
        have run on to the end of its interval past a stop).
        """
        est = self.estimates[:n_rec]
        history.channels["lift_scale_est"] = est[::every, 0].copy()
        history.channels["drag_scale_est"] = est[::every, 1].copy()
        last = est[-1] if n_rec > 0 else self.estimator.estimate
        K_L, K_D = (None if not np.isfinite(v) else float(v) for v in last)
        n_sensed = self.sensed[:n_rec].sum(axis=0)
        history.meta["summary"]["aero_scale_estimate"] = {
            "lift_scale": K_L, "drag_scale": K_D,
            "sensed_samples_lift": int(n_sensed[0]), "sensed_samples_drag": int(n_sensed[1]),
            "used_by_guidance": bool(self.use_estimates and guidance is not None and accepts_aero_scales(guidance)),
            "estimator": self.use_estimates, "navigation_error": bool(self.nav.enabled),
            "imu": self.imu.grade.name, "tau_s": self.estimator.tau}
