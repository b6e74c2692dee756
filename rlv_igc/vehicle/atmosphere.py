"""Atmosphere model: exponential density and a constant speed of sound.

The density law is Betts' (Practical Methods for Optimal Control and
Estimation Using Nonlinear Programming, 2nd ed., SIAM 2010, sect. 6.1,
p. 248), ``rho = rho0 * exp(-h / h_r)``; its numbers live in
``rlv_igc/data/vehicle.toml``. Betts' model has no temperature, so the
speed of sound (needed only for the Mach number of a gridded aero deck)
is a documented *surrogate*: a constant (see the data file).

Works on numpy values and on casadi symbols.
"""

from dataclasses import dataclass

from rlv_igc import backend as bk

__all__ = ["ExponentialAtmosphere"]


@dataclass(frozen=True)
class ExponentialAtmosphere:
    """Exponential atmosphere ``rho = rho0 exp(-h / h_r)``.

    Parameters
    ----------
    rho0 : float
        Sea-level density, slug/ft^3.
    h_r : float
        Density scale height, ft.
    a_sound : float
        Speed of sound, ft/s (constant; a surrogate, see the data file).

    Examples
    --------
    >>> atm = ExponentialAtmosphere(0.002378, 23800.0, 1000.0)
    >>> round(float(atm.density(23800.0) / atm.density(0.0)), 6)
    0.367879
    >>> float(atm.mach(0.0, 2000.0))
    2.0
    >>> float(atm.speed_of_sound(150000.0))
    1000.0
    """

    rho0: float
    h_r: float
    a_sound: float

    def __post_init__(self):
        for name in ("rho0", "h_r", "a_sound"):
            v = getattr(self, name)
            if not (v > 0.0):
                raise ValueError(f"{name} must be positive; found {v}")

    def density(self, h):
        """Air density at altitude ``h`` (ft), slug/ft^3."""
        return self.rho0 * bk.exp(-h / self.h_r)

    def speed_of_sound(self, h):
        """Speed of sound at altitude ``h`` (ft), ft/s (constant surrogate)."""
        return self.a_sound + 0.0 * h

    def mach(self, h, V):
        """Mach number of speed ``V`` (ft/s) at altitude ``h`` (ft)."""
        return V / self.speed_of_sound(h)
