"""Plants of the sampled engine: the truth models the flight software does not see.

A plant holds its own state, answers :meth:`measure` with what the
flight software is allowed to see (here the attitude and the body
rates), and advances one sample under a zero-order hold on its input
with classical RK4, its disturbances evaluated at the RK4 stage times.

* :class:`ControlOrientedPlant` -- eqs. (17)-(18): the attitude-only plant
  (moments act directly; no guidance, no allocation).
"""

import numpy as np

from rlv_igc.dynamics.control_oriented import control_oriented_rhs
from rlv_igc.dynamics.rigid_body import euler_rhs
from rlv_igc.errors import NonFiniteError

__all__ = ["ControlOrientedPlant", "make_plant"]


class ControlOrientedPlant:
    """The control-oriented model (17)-(18) as a truth plant.

    Parameters
    ----------
    case : Case
        Supplies the initial ``Theta0, omega0``, the truth inertia
        ``(1 + f) I_truth``, the nominal inertia (for the truth ``dF2`` of
        eq. (21) that the inner observer should estimate) and the
        disturbances.

    Attributes
    ----------
    channels : tuple of str
        What :meth:`step` reports per sample: ``dF1_true`` (rad/s) and
        ``dF2_true`` (rad/s^2), the truth lumped disturbances of (20)-(21).
    """

    channels = ("dF1_true", "dF2_true")

    def __init__(self, case):
        self.Theta = np.array(case.Theta0, dtype=float)
        self.omega = np.array(case.omega0, dtype=float)
        self.I_true = case.truth_inertia
        self.I_nominal = np.asarray(case.vehicle.inertia, dtype=float)
        self.disturbance = case.disturbance

    def measure(self):
        """``(Theta, omega)``: attitude (rad) and body rates (rad/s), copies."""
        return self.Theta.copy(), self.omega.copy()

    def _rhs(self, Theta, omega, M, t):
        d = self.disturbance
        return control_oriented_rhs(Theta, omega, M, self.I_true,            # eqs. (17)-(18)
                                    dF=d.kinematic_at(t, Theta, omega) if d.kinematic else None,
                                    dD=d.moment_at(t) if d.moment else None)

    def step(self, t, M, dt):
        """Advance from ``t`` to ``t + dt`` with ``M`` held; return the truth disturbances.

        Raises
        ------
        NonFiniteError
            If the state becomes non-finite (the state is left as before the call).
        """
        Theta, omega = self.Theta, self.omega
        k1 = self._rhs(Theta, omega, M, t)
        # truth dF2 of eq. (21): k1's omega_dot minus the nominal model's
        diag = {"dF1_true": self.disturbance.kinematic_at(t, Theta, omega),
                "dF2_true": k1[1] - euler_rhs(omega, M, self.I_nominal)}
        k2 = self._rhs(Theta + 0.5 * dt * k1[0], omega + 0.5 * dt * k1[1], M, t + 0.5 * dt)
        k3 = self._rhs(Theta + 0.5 * dt * k2[0], omega + 0.5 * dt * k2[1], M, t + 0.5 * dt)
        k4 = self._rhs(Theta + dt * k3[0], omega + dt * k3[1], M, t + dt)
        Theta_n = Theta + dt / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        omega_n = omega + dt / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        if not (np.all(np.isfinite(Theta_n)) and np.all(np.isfinite(omega_n))):
            raise NonFiniteError(f"plant state became non-finite at t = {t:.3f} s")
        self.Theta, self.omega = Theta_n, omega_n
        return diag


_PLANTS = {"control_oriented": ControlOrientedPlant}


def make_plant(case):
    """The plant object of ``case.plant``."""
    return _PLANTS[case.plant](case)
