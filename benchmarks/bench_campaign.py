"""Campaign cost: core-seconds per run (on-line, baseline, full flight) and 1 against 2 workers.

Flies runs of the committed store ``case1-online`` again (seed 20261213,
the same draws: :func:`rlv_igc.campaign.run_one` of its spec), on-line
and as the off-line baseline (``guidance="offline"``, same draws), and
measures each run's **core-seconds**: the process's CPU time, user +
system, its children's included (a compiler it starts), around the one
call, after a warm-up run in the same process (imports, the numba
kernels, the once-per-process Step-1 solve, the first truth model). A
*full flight* is an on-line run that flies to the h_f crossing
(``taem_reached`` or ``taem_missed``). Then the embedded ``LocalCluster``
flies the same indices on 1 and on 2 worker processes (wall time, start-up
included; the speed-up is their ratio).

``--compare DIR`` measures a second checkout (e.g. a worktree of main) in
the same minutes: one long-lived measuring process per checkout, the runs
interleaved (checkout A run i, checkout B run i, ...), so that the load
of a shared machine falls on both alike. Medians are printed with the CPU
model and the load average; timings are never asserted in tests.

Usage::

    python benchmarks/bench_campaign.py [--indices 0-3] [--store case1-online] [--cluster-runs 4] [--cluster-t-final 1500]
                                        [--compare /path/to/other/checkout] [--compare-first] [--json FILE]
                                        [--resolver newton|ipopt]
"""

import argparse
import dataclasses
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve()
#: the committed store whose draws are flown again (``--store``; the measuring processes read it here)
STORE = os.environ.get("RLV_IGC_BENCH_STORE", "case1-online")
FULL = ("taem_reached", "taem_missed")


def _cpu():
    """CPU seconds (user + system) of this process and of its waited-for children."""
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def _spec(guidance="online", t_final=None):
    """The committed store's spec (its ``campaign.json``), on-line or as the baseline."""
    from rlv_igc.campaign import CampaignSpec
    from rlv_igc.vehicle.data_dir import DATA_DIR

    settings = json.loads((Path(DATA_DIR) / "campaigns" / STORE / "campaign.json").read_text())
    spec = CampaignSpec.from_settings(settings)
    kw = {"guidance": guidance}
    if t_final is not None:
        kw["t_final"] = float(t_final)
    resolver = os.environ.get("RLV_IGC_BENCH_RESOLVER")
    if resolver and "resolver" in {f.name for f in dataclasses.fields(spec)}:
        kw["resolver"] = resolver          # a checkout from before the Newton re-solve has IPOPT only
    return dataclasses.replace(spec, **kw)


def serve():
    """Measuring process: warm up, then one JSON line per ``KIND INDEX`` line read from stdin."""
    from rlv_igc.campaign import run_one

    specs = {"online": _spec("online"), "offline": _spec("offline")}
    t0 = time.perf_counter()
    run_one(_spec("online", t_final=20.0), 0)             # warm-up: numba, Step 1, NLP, truth model
    print(json.dumps({"ready": True, "warmup_s": time.perf_counter() - t0}), flush=True)
    for line in sys.stdin:
        kind, index = line.split()
        c0, w0 = _cpu(), time.perf_counter()
        row = run_one(specs[kind], int(index))
        cpu, wall = _cpu() - c0, time.perf_counter() - w0
        print(json.dumps({"kind": kind, "index": int(index), "cpu_s": cpu, "wall_s": wall,
                          "stop_reason": row.get("stop_reason"), "error": row.get("error"),
                          "flight_time_s": row.get("flight_time_s"), "feedback_count": row.get("feedback_count"),
                          "meets": row.get("meets_taem_tolerance")}), flush=True)


def cluster(runs, workers, t_final):
    """Wall time of ``runs`` on-line runs (indices 0..runs-1, time limit ``t_final``) on ``workers`` processes."""
    from rlv_igc.campaign import run_campaign

    spec = dataclasses.replace(_spec("online", t_final=t_final), runs=int(runs))
    with tempfile.TemporaryDirectory(prefix="rlv_igc_bench_campaign_") as d:
        t0 = time.perf_counter()
        store = run_campaign(spec, Path(d) / "store", workers=workers)
        wall = time.perf_counter() - t0
        n = len(store.indices())
    return {"workers": workers, "runs": n, "wall_s": wall}


class Checkout:
    """A long-lived measuring process running the package of one checkout."""

    def __init__(self, label, root):
        self.label, self.root = label, str(Path(root).resolve())
        env = dict(os.environ, PYTHONPATH=self.root)
        env.setdefault("RLV_IGC_CACHE", tempfile.mkdtemp(prefix=f"rlv_igc_bench_{label}_"))
        self.proc = subprocess.Popen([sys.executable, str(HERE), "--serve"], cwd=self.root, env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.ready = self._read()

    def _read(self):
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the measuring process of {self.label} ({self.root}) ended")
        return json.loads(line)

    def measure(self, kind, index):
        self.proc.stdin.write(f"{kind} {index}\n")
        self.proc.stdin.flush()
        out = self._read()
        out["checkout"] = self.label
        return out

    def close(self):
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def _cluster_in(root, runs, workers, t_final):
    env = dict(os.environ, PYTHONPATH=str(Path(root).resolve()))
    out = subprocess.run([sys.executable, str(HERE), "--cluster", str(runs), str(workers), str(t_final)],
                         cwd=root, env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _median(xs):
    xs = sorted(xs)
    n = len(xs)
    return float("nan") if n == 0 else (xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2]))


def _indices(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(x) for x in text.split(",")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--indices", default="0-3", help="run indices of the store (default 0-3)")
    ap.add_argument("--store", default=None,
                    help="committed store whose draws and settings are flown (default case1-online; "
                         "e.g. case1-robust for the default robust scheme)")
    ap.add_argument("--compare", default=None, help="a second checkout to measure in the same minutes")
    ap.add_argument("--cluster-runs", type=int, default=4, help="runs flown on 1 and on 2 workers (0: skip)")
    ap.add_argument("--cluster-t-final", type=float, default=1500.0, help="time limit of those runs, s")
    ap.add_argument("--compare-first", action="store_true", help="measure the --compare checkout first in each pair")
    ap.add_argument("--resolver", default=None, choices=("newton", "ipopt"),
                    help="the warm re-solves (default: the store's own, IPOPT for the committed stores; "
                         "ignored by a checkout without the choice)")
    ap.add_argument("--json", default=None, help="write every measurement to this file")
    ap.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--cluster", nargs=3, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.store:                     # the measuring and cluster processes read it from the environment
        global STORE
        STORE = os.environ["RLV_IGC_BENCH_STORE"] = args.store
    if args.resolver:
        os.environ["RLV_IGC_BENCH_RESOLVER"] = args.resolver
    if args.serve:
        return serve()
    if args.cluster:
        runs, workers, t_final = args.cluster
        print(json.dumps(cluster(int(runs), int(workers), float(t_final))))
        return None

    from rlv_igc.machine import cpu_model, load_average

    here_root = HERE.parent.parent
    roots = [("this", here_root)] + ([("compare", Path(args.compare))] if args.compare else [])
    if args.compare_first:
        roots.reverse()
    print(f"CPU: {cpu_model()}, {os.cpu_count()} cores; load average at start {load_average():.2f}; "
          f"store {STORE}, re-solves {args.resolver or 'as the store was flown'}")
    loads = [load_average()]
    checkouts = [Checkout(label, root) for label, root in roots]
    for c in checkouts:
        print(f"  {c.label}: {c.root} (warm-up {c.ready['warmup_s']:.1f} s)")
    rows = []
    for kind in ("offline", "online"):
        for i in _indices(args.indices):
            for c in checkouts:                   # interleaved: the same minutes for every checkout
                r = c.measure(kind, i)
                rows.append(r)
                loads.append(load_average())
                print(f"  {c.label:8s} {kind:8s} run {i}: {r['cpu_s']:6.2f} core-s ({r['wall_s']:6.2f} s wall), "
                      f"{r['stop_reason']} at {r['flight_time_s']} s, {r['feedback_count']} re-solves", flush=True)
    for c in checkouts:
        c.close()
    clusters = []
    if args.cluster_runs > 0:
        for workers in (1, 2):
            for label, root in roots:
                r = _cluster_in(root, args.cluster_runs, workers, args.cluster_t_final)
                r["checkout"] = label
                clusters.append(r)
                loads.append(load_average())
                print(f"  {label:8s} cluster: {r['runs']} runs (t_final {args.cluster_t_final:g} s) on {workers} "
                      f"worker(s): {r['wall_s']:.1f} s wall", flush=True)
    print(f"\nCPU: {cpu_model()}; load average during the runs {min(loads):.2f}-{max(loads):.2f} "
          f"(1-minute; the machine is shared)")
    print(f"{'checkout':10s} {'on-line':>22s} {'baseline':>22s} {'full flight to h_f':>24s}")
    summary = {}
    for label, _ in roots:
        mine = [r for r in rows if r["checkout"] == label]
        on = [r["cpu_s"] for r in mine if r["kind"] == "online"]
        off = [r["cpu_s"] for r in mine if r["kind"] == "offline"]
        full = [r["cpu_s"] for r in mine if r["kind"] == "online" and r["stop_reason"] in FULL]
        summary[label] = {"online": _median(on), "offline": _median(off), "full": _median(full),
                          "online_mean": sum(on) / max(len(on), 1), "n": len(on), "n_full": len(full)}
        s = summary[label]
        print(f"{label:10s} {s['online']:8.2f} (mean {s['online_mean']:6.2f}) {s['offline']:13.2f} "
              f"{s['full']:18.2f} (n={s['n_full']})   core-s per run, medians of {s['n']}")
    for label, _ in roots:
        w = {r["workers"]: r["wall_s"] for r in clusters if r["checkout"] == label}
        if 1 in w and 2 in w:
            print(f"{label:10s} 1 against 2 workers: {w[1]:.1f} s against {w[2]:.1f} s wall, "
                  f"speed-up {w[1] / w[2]:.2f}x")
    if args.json:
        Path(args.json).write_text(json.dumps({"cpu": cpu_model(), "loads": loads, "rows": rows,
                                               "clusters": clusters, "summary": summary}, indent=2) + "\n")
    return summary


if __name__ == "__main__":
    main()
