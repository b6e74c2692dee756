"""Sect. 4 Case 1 with the winged-cone moment tables: the numbers of book/wingedcone_moments.md.

Flies Case 1 (+30 % inertia, the named flight ``case1/+0.3``'s options) four times: the default
(surrogate) vehicle and the winged-cone vehicle (rlv_igc/data/vehicle_wingedcone.toml, in the
truth and in the controller), each with ideal surfaces (the paper's) and with the hydraulic
actuator set (rlv_igc/data/actuators/hydraulic.toml); prints each flight's summary and the trim
and moment authority along it (rlv_igc.vehicle.history_authority). About 8 min on one core.

``--jets`` flies, beyond the paper, the winged cone with the hydraulic actuators and the
reaction-control jets (rlv_igc/data/rcs/orbiter_aft.toml: the Orbiter's aft jets and entry
hand-overs) and, as a labelled sensitivity (not the Orbiter's schedule), the same jets kept on
every axis to Mach 1 (``--only roll_kept`` / ``pitch_kept``: one axis kept, the others the
Orbiter's); prints the jets' block of the summary (peak torque, time used, hand-over
times) and the surfaces' peak rates and time rate-limited. Both flights of one named flight take
about 50 s on one core (compiled kernel).
``--flight case1/-0.3`` (or ``case2/+0.3``...) picks another named flight.

    python tools/wingedcone_case1.py
    python tools/wingedcone_case1.py --jets [--flight case1/+0.3] [--only orbiter|mach1|...]
"""

import argparse

import numpy as np

from rlv_igc.simulation.engine import run
from rlv_igc.simulation.runs import NAMED_FLIGHTS, flight_case
from rlv_igc.vehicle import (JET_SCHEDULES, WINGED_CONE_VEHICLE_PATH, history_authority,
                             jet_schedule, load_actuators, load_vehicle)


def flights():
    act, _ = load_actuators()
    kw = dict(NAMED_FLIGHTS["case1/+0.3"])
    kw.pop("case")
    for name, path in (("surrogate", None), ("wingedcone", WINGED_CONE_VEHICLE_PATH)):
        for surfaces in ("ideal", "hydraulic"):
            v = load_vehicle(path)
            if surfaces == "hydraulic":
                v = v.replace(actuators=act)
            yield name, surfaces, v, run(flight_case(1, vehicle=v, truth_vehicle=v,
                                                     name=f"case1/+0.3/{name}/{surfaces}", **kw))


def jet_sets():
    """The Orbiter's jets and hand-overs, and the sensitivities (not the Orbiter's schedule):
    every axis kept to Mach 1; only the roll, only the pitch axis kept (the others the Orbiter's)."""
    for label in JET_SCHEDULES:
        yield label, jet_schedule(label)


def jet_flights(flight="case1/+0.3", only=None):
    """The winged cone, hydraulic actuators and jets: ``(label, vehicle, History)``."""
    act, _ = load_actuators()
    kw = dict(NAMED_FLIGHTS[flight])
    case = kw.pop("case")
    for label, jets in jet_sets():
        if label != only and (only is not None or label not in ("orbiter", "mach1")):
            continue
        v = load_vehicle(WINGED_CONE_VEHICLE_PATH).replace(actuators=act, rcs=jets)
        h = run(flight_case(case, vehicle=v, truth_vehicle=v,
                            name=f"{flight}/wingedcone/hydraulic/rcs-{label}", **kw))
        yield label, v, h


def print_jets(label, v, h):
    s = h.meta["summary"]
    j, a = s["rcs"], s["actuator"]
    print(f"== jets {label}: {s['stop_reason']} at t = {s['flight_time_s']:.2f} s {s['message'][:150]}")
    print(f"   (35) met: {s['meets_taem_tolerance']}; error at stop {s['terminal_error']['at_stop']}; "
          f"at the h_f crossing {s['terminal_error']['at_h_f_crossing']}")
    print(f"   path max {s['path_max']}")
    for k in ("torque_limit_ftlbf", "qbar_handover_psf", "mach_handover", "peak_torque_ftlbf",
              "time_used_s", "time_at_limit_s", "first_used_s", "last_used_s", "handover_s",
              "impulse_ftlbfs"):
        print(f"   jets {k} (roll, pitch, yaw): {j[k]}")
    print(f"   surfaces: max deflection {s['max_deflection_deg']:.2f} deg; peak rates "
          f"{[round(x, 2) for x in a['peak_rate_deg_s']]} deg/s; rate-limited "
          f"{[round(x, 3) for x in a['time_rate_limited_s']]} s; allocation at the rate box "
          f"{[round(x, 3) for x in a['time_allocation_rate_limited_s']]} s")
    t, c = h.t, h.channels
    for tt in (0, 5, 10, 15, 18, 20, 22, 24, 30, 60, 120, 300, 600):
        i = np.searchsorted(t, tt)
        if i >= t.size:
            break
        print(f"   t = {t[i]:6.1f} s: alpha {np.rad2deg(c['alpha'][i]):6.2f} (cmd "
              f"{np.rad2deg(c['alpha_cmd'][i]):6.2f}) sigma {np.rad2deg(c['sigma'][i]):7.2f} (cmd "
              f"{np.rad2deg(c['sigma_cmd'][i]):7.2f}) beta {np.rad2deg(c['beta'][i]):6.2f} deg; "
              f"qbar {c['dynamic_pressure'][i]:6.1f} psf; M_cmd {np.round(c['M_cmd'][i] / 1e3, 1)}, "
              f"M {np.round(c['M'][i] / 1e3, 1)}, M_rcs {np.round(c['M_rcs'][i] / 1e3, 1)} kft*lbf")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jets", action="store_true", help="the flights with reaction-control jets")
    ap.add_argument("--flight", default="case1/+0.3", help="named flight (with --jets)")
    ap.add_argument("--only", choices=("orbiter", "mach1", "roll_kept", "pitch_kept"),
                    help="one jet set (with --jets; default: orbiter and mach1)")
    args = ap.parse_args()
    if args.jets:
        for label, v, h in jet_flights(args.flight, args.only):
            print_jets(label, v, h)
        return
    for name, surfaces, v, h in flights():
        s = h.meta["summary"]
        print(f"== {name}, {surfaces} surfaces: {s['stop_reason']} at t = {s['flight_time_s']:.1f} s "
              f"{s['message'][:120]}")
        print(f"   (35) met: {s['meets_taem_tolerance']}; error at stop {s['terminal_error']['at_stop']}")
        print(f"   max deflection {s['max_deflection_deg']:.2f} deg; peak rates "
              f"{[round(x, 1) for x in s['actuator']['peak_rate_deg_s']]} deg/s")
        t, a = history_authority(h, v, every=max(1, h.t.size // 400))
        I = np.array([v.Ixx, v.Iyy, v.Izz])
        print(f"   pitch trim {np.nanmin(a.delta_trim_deg):.2f} .. {np.nanmax(a.delta_trim_deg):.2f} deg; "
              f"trimmable {int(a.trimmable.sum())}/{t.size}")
        for ax, nm in enumerate("xyz"):
            hi = a.reach_max[:, ax] - a.M_base[:, ax]
            use = np.abs(a.demand_use[:, ax])
            print(f"   {nm}: surface reach {hi.min():.3g} .. {hi.max():.3g} ft*lbf ({(hi / I[ax]).min():.3g} .. "
                  f"{(hi / I[ax]).max():.3g} rad/s^2 about the nominal inertia); |M_cmd| max "
                  f"{np.abs(h.channels['M_cmd'][:, ax]).max():.3g}; share used max {np.nanmax(use):.3f} "
                  f"at t = {t[np.nanargmax(use)]:.1f} s")


if __name__ == "__main__":
    main()
