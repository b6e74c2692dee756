"""rlv_igc: integrated guidance and control of a reusable launch vehicle in reentry.

An executable reproduction of *Integrated guidance and control for reusable
launch vehicle in reentry phase*, one subpackage per box of its Fig. 1:
:mod:`~rlv_igc.vehicle` -> :mod:`~rlv_igc.dynamics` -> :mod:`~rlv_igc.gpm` ->
:mod:`~rlv_igc.guidance` -> :mod:`~rlv_igc.control` -> :mod:`~rlv_igc.allocation`
-> :mod:`~rlv_igc.simulation`, with :mod:`~rlv_igc.theory` beside the
controller and :mod:`~rlv_igc.paper` holding every number taken from the
paper. Units inside the package are ft, slug, s and rad; degrees appear only
at the display edge.

The entry points a user reaches for first are re-exported here (loaded on
first use, so ``import rlv_igc`` stays light).

Examples
--------
>>> import rlv_igc as ri
>>> ri.load_vehicle().inertia[0, 0]
np.float64(434270.0)
"""

import importlib

__version__ = "0.1.0"

#: name -> module that defines it (lazy re-exports, PEP 562).
_EXPORTS = {
    "load_vehicle": "rlv_igc.vehicle.model",
    "solve_offline": "rlv_igc.guidance.offline",
    "OnlineGuidance": "rlv_igc.guidance.online",
    "AttitudeController": "rlv_igc.control.controller",
    "make_controller": "rlv_igc.control.controller",
    "allocate_active_set": "rlv_igc.allocation.two_stage",
    "allocate_cvxpy": "rlv_igc.allocation.two_stage",
    "Case": "rlv_igc.simulation.case",
    "run": "rlv_igc.simulation.engine",
}
_SUBPACKAGES = ("gpm", "vehicle", "dynamics", "guidance", "control", "allocation", "theory",
                "simulation", "paper")

__all__ = ["__version__", *_EXPORTS, *_SUBPACKAGES]


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    if name in _SUBPACKAGES:
        return importlib.import_module(f"rlv_igc.{name}")
    raise AttributeError(f"module 'rlv_igc' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
