"""Integrated closed loop (Fig. 1): real-time factor of Case 1 and where the time goes.

Runs Case 1 (+30 % inertia, tuned preset, latency compensation) with the
``fixed`` 1 s guidance clock, and optionally the paper-faithful
``measured``-clock run (Delta T_i = the solve's own wall time, Remark 1),
whose feedback count and update times are printed beside the paper's
(1,818 updates, mean 0.5806 s). Timings are medians over ``--repeats``
and are never asserted in tests.

Usage::

    python benchmarks/bench_closed_loop.py [--repeats 1] [--measured] [--resolver ipopt]

``--resolver``: ``newton`` (the default), the warm re-solves by the
active-set Newton of :mod:`rlv_igc.gpm.newton` (IPOPT where it does not
converge), or ``ipopt`` alone (before issue 20).
"""

import argparse
import cProfile
import pstats
import time

import numpy as np

from rlv_igc.machine import cpu_model, load_average
from rlv_igc.paper import REPORTED
from rlv_igc.simulation import flight_case
from rlv_igc.simulation.case import RESOLVERS
from rlv_igc.simulation.closed_loop import fly, offline_plan, guidance_vehicle


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--measured", action="store_true", help="also fly the measured-clock Case 1")
    ap.add_argument("--profile", action="store_true", help="cProfile one fixed-clock flight")
    ap.add_argument("--resolver", choices=RESOLVERS, default=RESOLVERS[0],
                    help="how the warm re-solves are solved (default: the package's, newton)")
    args = ap.parse_args()
    print(f"CPU: {cpu_model()}; load average {load_average()}; resolver {args.resolver}")
    case = flight_case(1, inertia_error=0.3).replace(resolver=args.resolver)
    t0 = time.perf_counter()
    offline_plan(guidance_vehicle(case.vehicle, case.path_margin), case.taem)
    print(f"Step 1 (off-line GPM, once per process): {time.perf_counter() - t0:.2f} s")
    fly(case.replace(t_final=20.0))          # warm: numba, C library, NLP
    walls, solves = [], []
    for _ in range(args.repeats):
        h = fly(case)
        s = h.meta["summary"]
        walls.append(s["wall_time_s"])
        solves.append(float(np.sum(h.meta["updates"]["solve_time"])))
    wall, solve = float(np.median(walls)), float(np.median(solves))
    ft = s["flight_time_s"]
    print(f"Case 1, fixed clock: flight {ft:.1f} s, wall {wall:.2f} s (median of {args.repeats}), "
          f"real-time factor {ft / wall:.1f}x; {s['feedback_count']} re-solves take {solve:.2f} s "
          f"({100 * solve / wall:.0f} %), the rest (5 ms loop, commands, recording, prediction) "
          f"{wall - solve:.2f} s = {1e6 * (wall - solve) / (ft / case.dt):.1f} us per 5 ms sample")
    print(f"  stop: {s['stop_reason']}; at the h_f crossing |dV| = {s['terminal_error']['at_h_f_crossing']['V_ftps']:.2e} "
          f"ft/s, |dgamma| = {s['terminal_error']['at_h_f_crossing']['gamma_deg']:.2e} deg "
          f"(paper, Table 1: {REPORTED['terminal_error']['V_ft_s']} ft/s, {REPORTED['terminal_error']['gamma_deg']} deg)")
    if args.profile:
        pr = cProfile.Profile()
        pr.enable()
        fly(case)
        pr.disable()
        pstats.Stats(pr).sort_stats("cumulative").print_stats(18)
    if args.measured:
        m = fly(case.replace(clock="measured"))
        sm = m.meta["summary"]
        st = sm["solve_time_s"]
        p = REPORTED
        print(f"Case 1, measured clock: stop {sm['stop_reason']}, {sm['feedback_count']} updates "
              f"(paper {p['feedback_updates']}), update time mean {st['mean']:.4f} s (paper {p['resolve_time_s']['mean']}), "
              f"median {st['median']:.4f} s, max {st['max']:.4f} s (paper {p['resolve_time_s']['min']}-"
              f"{p['resolve_time_s']['max']} s); ratio of means {st['mean'] / p['resolve_time_s']['mean']:.3f}")


if __name__ == "__main__":
    main()
