"""The vehicle with realistic effectors (issue 19, beyond the paper): one definition for every user.

The paper's vehicle (the shipped default) has ideal surfaces and a constant,
*surrogate* control-effectiveness matrix. :func:`realistic_vehicle` is the
same vehicle with

* the winged cone's control-moment tables in Mach and alpha
  (:data:`~rlv_igc.vehicle.WINGED_CONE_VEHICLE_PATH`, NASA TM-102610's fits);
* the hydraulic-class second-order actuators with position and rate limits
  (:data:`~rlv_igc.vehicle.ACTUATORS_PATH`);
* the Shuttle Orbiter's aft reaction-control jets (:data:`~rlv_igc.vehicle.RCS_PATH`)
  with one of the hand-over schedules of :data:`JET_SCHEDULES`.

The paper's loop does not fly the winged cone on these actuators without jets,
nor with the Orbiter's own hand-overs (book/wingedcone_moments.md: the
rate-limited surfaces cannot give the moment rate the attitude loop asks
for). The default schedule, ``"pitch_kept"``, is the Orbiter's but for the
pitch jets, kept on to Mach 1 as the yaw jets are (the winged cone's pitch trim
moves over 17 to 39 deg on flaps limited to 5 deg/s): the smallest departure
from the Orbiter's schedule found to meet (35) in Case 1 and Case 2 at both
inertia signs. It is a *sensitivity*, not the Orbiter's schedule.

Examples
--------
>>> v = realistic_vehicle()
>>> v.rcs.qbar_handover.tolist(), v.rcs.mach_handover.tolist()
([10.0, 400.0, 400.0], [0.0, 1.0, 1.0])
>>> v.actuators is not None
True
>>> jet_schedule("orbiter").qbar_handover.tolist()
[10.0, 40.0, 400.0]
>>> jet_schedule("always")
Traceback (most recent call last):
...
rlv_igc.errors.DomainError: jet schedule must be one of ('orbiter', 'mach1', 'roll_kept', 'pitch_kept'); found 'always'
"""

from pathlib import Path

import numpy as np

from rlv_igc.errors import DomainError
from rlv_igc.vehicle.data_dir import DATA_DIR
from rlv_igc.vehicle.model import ACTUATORS_PATH, RCS_PATH, load_actuators, load_rcs, load_vehicle
from rlv_igc.vehicle.rcs import ReactionControl
from rlv_igc.vehicle.wingedcone import WINGED_CONE_DECK_PATH, WINGED_CONE_VEHICLE_PATH

__all__ = ["JET_SCHEDULES", "SCHEDULE_SOURCES", "jet_schedule", "realistic_vehicle",
           "effector_sources"]

#: The jets' hand-over schedules: the Orbiter's (``"orbiter"``, [SCOM] of the rcs file) and
#: three sensitivities, not the Orbiter's: every axis kept on to Mach 1 (``"mach1"``); the
#: roll or the pitch axis kept on to Mach 1, the others the Orbiter's (``"roll_kept"``,
#: ``"pitch_kept"``).
JET_SCHEDULES = ("orbiter", "mach1", "roll_kept", "pitch_kept")

#: Where each schedule departs from the Orbiter's (the source of its hand-overs).
SCHEDULE_SOURCES = {
    "orbiter": "the rcs file's hand-overs ([SCOM], the Orbiter's entry schedule)",
    "mach1": "surrogate: a sensitivity, not the Orbiter's schedule: every axis kept to Mach 1",
    "roll_kept": "surrogate: a sensitivity, not the Orbiter's schedule: the roll jets kept to "
                 "Mach 1, the others the Orbiter's",
    "pitch_kept": "surrogate: a sensitivity, not the Orbiter's schedule: the pitch jets kept to "
                  "Mach 1 as the yaw jets are, the others the Orbiter's; the smallest departure "
                  "found to meet (35) in Case 1 and Case 2 at both inertia signs "
                  "(book/wingedcone_moments.md)",
}

#: A q-bar hand-over no flight reaches (the vehicle's q-bar limit, 400 psf): the Mach one decides.
_NEVER_PSF = 400.0


def jet_schedule(name="pitch_kept", jets=None):
    """The reaction-control jets with the hand-over schedule ``name``.

    Parameters
    ----------
    name : {"orbiter", "mach1", "roll_kept", "pitch_kept"}, optional
        :data:`JET_SCHEDULES` (default ``"pitch_kept"``).
    jets : ReactionControl, optional
        Torque limits and weights (default: :func:`~rlv_igc.vehicle.load_rcs`'s,
        the Orbiter's aft jets).

    Returns
    -------
    ReactionControl
        The same torque limits and weights; a kept axis hands over at Mach 1
        only.

    Raises
    ------
    DomainError
        For a name not in :data:`JET_SCHEDULES`.
    """
    if not (isinstance(name, str) and name in JET_SCHEDULES):
        raise DomainError(f"jet schedule must be one of {JET_SCHEDULES}; found {name!r}")
    if jets is None:
        jets, _ = load_rcs()
    q, m = jets.qbar_handover.copy(), jets.mach_handover.copy()
    kept = {"orbiter": (), "mach1": (0, 1, 2), "roll_kept": (0,), "pitch_kept": (1,)}[name]
    for axis in kept:
        q[axis], m[axis] = _NEVER_PSF, 1.0
    return ReactionControl(jets.torque_limit, np.asarray(q), np.asarray(m), jets.weight)


def realistic_vehicle(jets="pitch_kept"):
    """The winged-cone moment tables, hydraulic actuators and reaction-control jets (beyond the paper).

    Parameters
    ----------
    jets : str or None, optional
        A schedule of :data:`JET_SCHEDULES` (default ``"pitch_kept"``), or
        None for no jets (the loop does not fly that vehicle:
        book/wingedcone_moments.md).

    Returns
    -------
    Vehicle
        Fly it in the truth and in the flight software alike
        (``flight_case(..., vehicle=v, truth_vehicle=v)``).
    """
    act, _ = load_actuators()
    v = load_vehicle(WINGED_CONE_VEHICLE_PATH).replace(actuators=act)
    return v if jets is None else v.replace(rcs=jet_schedule(jets))


def _relative(path):
    """A data file's path relative to the repository (``rlv_igc/data/...``)."""
    return str(Path(path).resolve().relative_to(DATA_DIR.parent.parent))


def effector_sources(jets="pitch_kept"):
    """Every data set of :func:`realistic_vehicle`'s effectors with its file and source.

    Read through the loaders from the data files' ``source`` fields (nothing is
    retyped): the moment tables of the winged-cone deck (tables with the same
    source in one row), the vehicle file's rate-damping constants and
    position limits, the actuator file and the jets' file, and the jets'
    hand-over schedule ``jets``.

    Parameters
    ----------
    jets : str, optional
        A schedule of :data:`JET_SCHEDULES` (default ``"pitch_kept"``).

    Returns
    -------
    list of dict
        One per data set: ``effector`` ("moments", "surfaces", "actuators" or
        "jets"), ``data`` (the table or field names, comma-separated),
        ``file`` (relative to the repository), ``source`` (the citation or
        "surrogate: <reason>" as in the file) and ``kind`` ("source",
        "source, part surrogate" where the source's numbers are, in part,
        a surrogate's, e.g. split over more surfaces than the source has,
        or "surrogate").

    Examples
    --------
    >>> rows = effector_sources()
    >>> sorted({r["effector"] for r in rows})
    ['actuators', 'jets', 'moments', 'surfaces']
    >>> [(r["data"], r["kind"]) for r in rows if r["file"].endswith("hydraulic.toml")][2]
    ('rate_limit', 'surrogate')
    """
    if not (isinstance(jets, str) and jets in JET_SCHEDULES):
        raise DomainError(f"jet schedule must be one of {JET_SCHEDULES}; found {jets!r}")
    v = load_vehicle(WINGED_CONE_VEHICLE_PATH)
    table = v.moments.table
    rows = []

    def add(effector, names, path, source):
        text = str(source)
        kind = ("surrogate" if text.lower().startswith("surrogate") else
                "source, part surrogate" if "surrogate" in text.lower() else "source")
        rows.append({"effector": effector, "data": ", ".join(names), "file": _relative(path),
                     "source": text, "kind": kind})

    grouped = {}
    for name in table.names:
        if name in ("CL", "CD"):
            continue                                          # forces: not an effector
        grouped.setdefault(table.table_sources.get(name, table.source), []).append(name)
    for src, names in grouped.items():
        add("moments", names, WINGED_CONE_DECK_PATH, src)
    for k in ("Cl_p", "Cl_r", "Cm_q", "Cn_p", "Cn_r"):      # rate damping, constants
        add("moments", [k], WINGED_CONE_VEHICLE_PATH, v.sources[f"moments.{k}"])
    for k in ("delta_min", "delta_max"):
        add("surfaces", [k], WINGED_CONE_VEHICLE_PATH, v.sources[f"surfaces.{k}"])
    _, act = load_actuators()
    for k, src in act.items():
        add("actuators", [k.split(".", 1)[1]], ACTUATORS_PATH, src)
    _, rcs = load_rcs()
    for k, src in rcs.items():
        add("jets", [k.split(".", 1)[1]], RCS_PATH, src)
    add("jets", [f"schedule {jets!r}"], Path(__file__), SCHEDULE_SOURCES[jets])
    return rows
