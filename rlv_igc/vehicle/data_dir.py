"""Where the shipped vehicle data lives: ``rlv_igc/data/`` (package data of the wheel)."""

from pathlib import Path

__all__ = ["DATA_DIR"]

#: The directory of the shipped data files (``vehicle.toml``, aero tables).
DATA_DIR = Path(__file__).resolve().parent.parent / "data"
