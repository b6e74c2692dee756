"""The sampled closed-loop engine: Case, run, plants, History, named runs.

A simulation is tasks at rates: the 5 ms attitude loop (observers and
SOSM laws) reads the plant's measurement and holds its output over one
sample while the truth dynamics integrate (RK4). :class:`Case` is the
value that says what to run; :func:`run` returns a :class:`History`.
"""

from rlv_igc.simulation.case import PLANTS, Case, Command, Disturbance, kinematic_disturbance
from rlv_igc.simulation.engine import make_case_controller, run
from rlv_igc.simulation.history import History, Recorder
from rlv_igc.simulation.plants import ControlOrientedPlant, make_plant
from rlv_igc.simulation.runs import (
    NAMED_RUNS, RAMP_DURATION, RAMP_RATE, STEP_SIZE, THETA0, attitude_case, command, named_case,
    named_run, run_case,
)

__all__ = [
    "PLANTS", "Case", "Command", "Disturbance", "kinematic_disturbance", "run", "make_case_controller",
    "History", "Recorder", "ControlOrientedPlant", "make_plant", "NAMED_RUNS", "RAMP_DURATION",
    "RAMP_RATE", "STEP_SIZE", "THETA0", "attitude_case", "command", "named_case", "named_run",
    "run_case",
]
