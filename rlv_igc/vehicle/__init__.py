"""The vehicle: data with provenance, aerodynamics, atmosphere, moments, inertia, path constraints.

Everything about the vehicle itself, below the equations of motion (Fig. 1: the
plant's data). :func:`load_vehicle` reads ``rlv_igc/data/vehicle.toml`` (every
number with a source or the word *surrogate*).
"""

from rlv_igc.vehicle.model import (
    Vehicle, HeatingModel, load_vehicle, DEFAULT_VEHICLE_PATH, EXPECTED_UNITS,
)
from rlv_igc.vehicle.aero import (
    BettsAero, TableAero, ScaledAero, load_aero_table, DEFAULT_TABLE_PATH, FULL_TABLE_PATH,
)
from rlv_igc.vehicle.atmosphere import ExponentialAtmosphere, PerturbedAtmosphere
from rlv_igc.vehicle.moments import MomentModel, TableMomentModel, SURFACES, N_SURFACES
from rlv_igc.vehicle.constraints import (
    heat_rate, dynamic_pressure, normal_load, path_constraints, lift_drag,
)
from rlv_igc.vehicle.inertia import inertia_matrix, perturbed_inertia
from rlv_igc.vehicle.data_dir import DATA_DIR

__all__ = [
    "Vehicle", "HeatingModel", "load_vehicle", "DEFAULT_VEHICLE_PATH", "EXPECTED_UNITS",
    "BettsAero", "TableAero", "ScaledAero", "load_aero_table", "DEFAULT_TABLE_PATH", "FULL_TABLE_PATH",
    "ExponentialAtmosphere", "PerturbedAtmosphere", "MomentModel", "TableMomentModel", "SURFACES", "N_SURFACES",
    "heat_rate", "dynamic_pressure", "normal_load", "path_constraints", "lift_drag",
    "inertia_matrix", "perturbed_inertia", "DATA_DIR",
]
