"""Figures of book/paper_gains.md, from rlv_igc.simulation.gain_study.

    PYTHONPATH=. python tools/paper_gains_figures.py [--out book/_static/paper_gains] [--no-flights]

Without ``--no-flights`` it also flies the rough integrated loop (6-DOF truth,
on-line guidance every 1 s) for four gain sets, about 2-3 minutes of wall time.
"""

import argparse
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rlv_igc.control import ObserverGains  # noqa: E402
from rlv_igc.figures import STYLE  # noqa: E402
from rlv_igc.simulation import gain_study as gs  # noqa: E402
from rlv_igc.vehicle import load_vehicle  # noqa: E402

DEG = math.pi / 180.0


def observer_figure(out):
    fig, ax = plt.subplots(1, 2, figsize=(8.5, 3.6))
    P = gs.PAPER_OBSERVER
    for dt, c in ((0.005, "C3"), (0.001, "C1"), (0.0005, "C2")):
        m = gs.observer_limit_cycle(P, dt, t_final=12.0, window=0.5, series=True)
        ax[0].plot(m["t"] - m["t"][0], m["z2"] / 0.02, c, label=f"paper, dt = {dt * 1e3:g} ms")
    m = gs.observer_limit_cycle(ObserverGains(k1=0.9), 0.005, t_final=12.0, window=0.5, series=True)
    ax[0].plot(m["t"] - m["t"][0], m["z2"] / 0.02, "C0", label="k1 = 0.9, 5 ms")
    m = gs.observer_limit_cycle(P, 0.005, t_final=12.0, window=0.5, series=True, observer_cls=gs.ImplicitObserver)
    ax[0].plot(m["t"] - m["t"][0], m["z2"] / 0.02, "k--", label="paper, implicit Euler, 5 ms")
    ax[0].set_xlabel("t (s, last 0.5 s of 12 s)")
    ax[0].set_ylabel("z2 / dF")
    ax[0].set_title("Sampled observer on a constant dF = 0.02")
    ax[0].legend(fontsize=8)
    rows = []
    for dt in (0.005, 0.002, 0.001, 0.0005):
        m = gs.observer_limit_cycle(P, dt, t_final=12.0, window=3.0)
        p = gs.euler_limit_cycle_prediction(P, dt)
        rows.append((dt, m["a_e2"], p["a_e2"], m["period_s"] / dt, p["period_samples"]))
    r = np.array(rows)
    ax[1].loglog(r[:, 0] * 1e3, r[:, 1], "o-", label="measured e2 amplitude")
    ax[1].loglog(r[:, 0] * 1e3, r[:, 2], "s--", label="describing function")
    ax[1].set_xlabel("dt (ms)")
    ax[1].set_ylabel("e2 amplitude")
    ax[1].set_title("Limit cycle: amplitude prop. to dt, period ~25 samples")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "observer_limit_cycle.png", dpi=110)
    plt.close(fig)
    return [{"dt": a, "a_e2": b, "a_e2_pred": c, "period_samples": d, "period_pred": e} for a, b, c, d, e in rows]


NAMES = ("paper", "paper_fixed", "tuned", "lemma2")


def step_figure(out):
    I = load_vehicle().inertia
    fig, ax = plt.subplots(figsize=(6, 3.6))
    res = {}
    for name in NAMES + ("paper_implicit",):
        t, e = gs.step_response(gs.build_controller(I, name), [0, 0, 0.3 * DEG], t_final=4.0, t_step=0.5,
                                disturbance=False, inertia_scale=1.0)
        togo = -e[:, 2]
        ax.plot(t, togo, label=name, ls="--" if name == "paper_implicit" else "-")
        res[name] = {"rho_1s": float(togo[int(round(1.0 / 0.005))]), "min": float(togo.min())}
    ax.axhline(0.0, color="k", lw=0.5)
    ax.axvline(1.0, color="k", lw=0.5, ls=":")
    ax.set_xlabel("time since a 0.3 deg bank-command step (s)")
    ax.set_ylabel("error still to go / step")
    ax.set_title("Control-oriented model, 5 ms")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "step_response.png", dpi=110)
    plt.close(fig)
    return res


def replan_figure(out):
    I = load_vehicle().inertia
    fig, ax = plt.subplots(figsize=(6, 3.6))
    res = {}
    cases = [(n, False) for n in NAMES] + [("paper", True)]
    for name, shift in cases:
        r = gs.replan_emulation(gs.build_controller(I, name), t_final=14.0, rate_ref_deg=(0.1, 0.0, 1.0),
                                shift_observer=shift)
        n = np.degrees(np.linalg.norm(r["jumps"], axis=1))
        label = name + (" + z1 shift" if shift else "")
        ax.semilogy(r["t_switch"], n, "o-", ms=3, label=label)
        res[label] = n.tolist()
    ax.set_xlabel("switch time (s)")
    ax.set_ylabel("|command jump| (deg)")
    ax.set_title("Re-plan from the measured attitude, 1 s delay (no 6-DOF)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "replan_emulation.png", dpi=110)
    plt.close(fig)
    return res


def flight_figure(out):
    from rlv_igc.guidance import solve_offline
    from rlv_igc.vehicle import load_vehicle
    v = load_vehicle()
    plan = solve_offline(v, "original")
    fig, ax = plt.subplots(1, 2, figsize=(8.5, 3.8))
    res = {}
    for name in NAMES:
        r = gs.fly(v, plan, gs.build_controller(v.inertia, name), inertia_scale=1.3, t_final=120.0,
                   record_every=2, resolve_every=1.0)
        ts = np.array([t for t, _ in r.switch_jumps])
        J = np.array([j for _, j in r.switch_jumps])
        ax[0].semilogy(ts, np.degrees(np.abs(J[:, 2])), ".-", ms=3, label=name)
        ax[1].plot(r.t, np.degrees(r.Theta[:, 1]), label=name)
        sm = gs.switch_map(r.t, r.Theta - r.Theta_cmd, ts, J)
        res[name] = {"stop": r.stop_reason, "t_stop": r.t_stop, "beta_max_deg": r.beta_max_deg,
                     "max_err_deg_after_20s": r.max_error_deg().tolist(),
                     "g_median_first8": float(np.nanmedian(sm["g"][:8])),
                     "rho_median_first8": float(np.nanmedian(sm["rho"][:8])),
                     "jump_ratio_first8": sm["ratio"][:8].tolist()}
    ax[0].set_xlabel("t (s)")
    ax[0].set_ylabel("|bank-command jump| at a plan switch (deg)")
    ax[0].legend(fontsize=8)
    ax[1].set_xlabel("t (s)")
    ax[1].set_ylabel("beta (deg)")
    ax[1].set_ylim(-30, 30)
    fig.suptitle("Rough integrated loop: 6-DOF truth, I_true = 1.3 I, guidance re-solved every 1 s")
    fig.tight_layout()
    fig.savefig(out / "flight.png", dpi=110)
    plt.close(fig)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="book/_static/paper_gains")
    ap.add_argument("--no-flights", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    plt.style.use(STYLE)  # the book's one style (rlv_igc/figures/rlv_igc.mplstyle)
    data = {"observer": observer_figure(out), "step": step_figure(out), "replan": replan_figure(out)}
    if not a.no_flights:
        data["flight"] = flight_figure(out)
    (out / "numbers.json").write_text(json.dumps(data, indent=1, default=float))
    print(json.dumps({k: v for k, v in data.items() if k != "replan"}, indent=1, default=float))


if __name__ == "__main__":
    main()
