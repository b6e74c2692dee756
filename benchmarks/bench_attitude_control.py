"""Per-sample cost of the attitude controller and of the closed loop (17)-(18).

Median of several runs; prints the CPU model. The paper gives no timing
for the attitude loop; the budget is its 5 ms sampling period (Sect. 4),
so the ratio printed is (cost per sample) / 5 ms.

Run: .venv/bin/python benchmarks/bench_attitude_control.py
"""

import statistics
import time

import numpy as np

from rlv_igc.vehicle import load_vehicle
from rlv_igc.simulation import THETA0, command, run_case
from rlv_igc.control import SAMPLE_TIME, make_controller
from rlv_igc.machine import cpu_model



def bench_controller(n=2000, repeats=5):
    cmd = command("step")
    times = []
    for _ in range(repeats):
        c = make_controller(load_vehicle().inertia, "tuned")
        t0 = time.perf_counter()
        for k in range(n):
            th, thd = cmd(k * SAMPLE_TIME)
            c.step(k * SAMPLE_TIME, THETA0, np.zeros(3), th, thd)
        times.append((time.perf_counter() - t0) / n)
    return statistics.median(times)


def bench_closed_loop(t_final=5.0, repeats=3):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_case("tuned", "step", t_final, 0.3)
        times.append((time.perf_counter() - t0) / (t_final / SAMPLE_TIME))
    return statistics.median(times)


if __name__ == "__main__":
    print(f"CPU: {cpu_model()}")
    c = bench_controller()
    print(f"controller step: {c * 1e6:.0f} us per sample  (ratio to 5 ms: {c / SAMPLE_TIME:.3f})")
    s = bench_closed_loop()
    print(f"closed loop (controller + RK4 plant + records): {s * 1e6:.0f} us per sample "
          f"(ratio to 5 ms: {s / SAMPLE_TIME:.3f})")
