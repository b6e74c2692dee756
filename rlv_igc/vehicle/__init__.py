"""The vehicle: data with provenance, aerodynamics, atmosphere, moments, inertia, path constraints.

Everything about the vehicle itself, below the equations of motion (Fig. 1: the
plant's data). :func:`load_vehicle` reads ``rlv_igc/data/vehicle.toml`` (every
number with a source or the word *surrogate*), or your own file in SI or US
units (:mod:`~rlv_igc.vehicle.units`; the fields are :mod:`~rlv_igc.vehicle.schema`).
:data:`WINGED_CONE_VEHICLE_PATH` is an alternative vehicle (not the default)
whose moment tables come from a public source, NASA's winged cone
(:mod:`~rlv_igc.vehicle.wingedcone`); :func:`trim_and_authority` gives the
pitch trim and the surfaces' moment reach along a flight;
:func:`realistic_vehicle` flies it with hydraulic actuators and reaction-control
jets (:mod:`~rlv_igc.vehicle.effectors`, beyond the paper).
:func:`deck_from_csv` turns a CSV of coefficients into an aero deck
(:mod:`~rlv_igc.vehicle.deck`, loaded on first use so that ``python -m
rlv_igc.vehicle.deck`` runs it cleanly).
"""

import importlib


from rlv_igc.vehicle.model import (
    Vehicle, HeatingModel, load_vehicle, load_actuators, DEFAULT_VEHICLE_PATH, ACTUATORS_PATH,
    EXPECTED_UNITS, load_rcs, RCS_PATH,
)
from rlv_igc.vehicle.rcs import ReactionControl, N_JETS
from rlv_igc.vehicle.aero import (
    BettsAero, TableAero, ScaledAero, load_aero_table, DEFAULT_TABLE_PATH, FULL_TABLE_PATH,
)
from rlv_igc.vehicle.actuators import SecondOrderActuators
from rlv_igc.vehicle.atmosphere import ExponentialAtmosphere, PerturbedAtmosphere
from rlv_igc.vehicle.moments import MomentModel, TableMomentModel, SURFACES, N_SURFACES
from rlv_igc.vehicle.constraints import (
    heat_rate, dynamic_pressure, normal_load, path_constraints, lift_drag,
)
from rlv_igc.vehicle.inertia import inertia_matrix, perturbed_inertia
from rlv_igc.vehicle.data_dir import DATA_DIR
from rlv_igc.vehicle.schema import VEHICLE_FIELDS, DECK_TABLES, render_markdown as render_schema
from rlv_igc.vehicle.wingedcone import WINGED_CONE_VEHICLE_PATH, WINGED_CONE_DECK_PATH
from rlv_igc.vehicle.authority import (Authority, trim_and_authority, history_authority,
                                      realised_moments)
from rlv_igc.vehicle.effectors import (JET_SCHEDULES, SCHEDULE_SOURCES, effector_sources,
                                       jet_schedule, realistic_vehicle)

__all__ = [
    "Vehicle", "HeatingModel", "load_vehicle", "load_actuators", "DEFAULT_VEHICLE_PATH",
    "ACTUATORS_PATH", "load_rcs", "RCS_PATH", "ReactionControl", "N_JETS",
    "EXPECTED_UNITS",
    "BettsAero", "TableAero", "ScaledAero", "load_aero_table", "DEFAULT_TABLE_PATH", "FULL_TABLE_PATH",
    "ExponentialAtmosphere", "PerturbedAtmosphere", "MomentModel", "TableMomentModel", "SURFACES", "N_SURFACES",
    "heat_rate", "dynamic_pressure", "normal_load", "path_constraints", "lift_drag",
    "inertia_matrix", "perturbed_inertia", "DATA_DIR", "SecondOrderActuators",
    "VEHICLE_FIELDS", "DECK_TABLES", "render_schema", "deck_from_csv", "deck_to_csv",
    "WINGED_CONE_VEHICLE_PATH", "WINGED_CONE_DECK_PATH", "Authority", "trim_and_authority", "history_authority",
    "realised_moments",
    "JET_SCHEDULES", "jet_schedule", "realistic_vehicle", "SCHEDULE_SOURCES", "effector_sources",
]


def __getattr__(name):
    if name in ("deck_from_csv", "deck_to_csv"):
        return getattr(importlib.import_module("rlv_igc.vehicle.deck"), name)
    raise AttributeError(f"module 'rlv_igc.vehicle' has no attribute {name!r}")
