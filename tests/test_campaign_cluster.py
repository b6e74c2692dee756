"""A real multi-process Dask cluster (issue 20, section 5): ``campaign --scheduler`` outlives deaths.

Each test starts a ``dask scheduler`` and two ``dask worker`` processes
(``--nworkers 1 --nthreads 1``: a nanny and its worker process each) on
127.0.0.1, as subprocesses of this Python, and runs ``python -m rlv_igc
campaign --scheduler tcp://127.0.0.1:PORT`` on them as a subprocess. The runs
are baseline runs cut at :data:`T_FINAL` (``--guidance offline``: the
off-line plan tracked, no re-solve; ~0.3 core-seconds each), so a campaign of
:data:`N` runs takes seconds once each worker has made its Step-1 plan.

* One worker is killed outright (SIGKILL to its nanny and worker process)
  while the scheduler has one of the campaign's tasks on it: the campaign
  ends with exactly :data:`N` rows, indices ``0 .. N-1`` once each, the lost
  task flown again by the other worker.
* The scheduler is killed mid-campaign: the command stops within seconds
  with one line naming the lost scheduler and exit code 2, the rows it
  stored intact; a new scheduler on the same address, two new workers and the
  same command again fly only the missing runs.

Every row then equals the same run flown alone in this process
(:func:`rlv_igc.campaign.run_one`) at the resolutions of ``tests/tolerances.py``.
Every process is killed (its whole process group) when a test ends, passed or not.
"""

import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from rlv_igc.campaign import CampaignSpec, ResultStore, run_one
from tests.tolerances import assert_row_replays

ROOT = Path(__file__).resolve().parent.parent

#: Runs per campaign: enough that a death lands mid-campaign, few enough to stay cheap.
N = 10
#: Time limit of each flight, s: a baseline run to 300 s (or to its path violation) costs ~0.3
#: core-seconds against ~0.8 for a full one.
T_FINAL = 300.0
#: Hard limit of each wait of a test (a cluster's start, a campaign's rows, an exit), s: a
#: hang fails instead of blocking CI. A fresh checkout compiles the numba kernels in each worker first (~1 min).
WAIT_S = 300.0


def _env():
    path = str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")
    return dict(os.environ, PYTHONPATH=path, PYTHONUNBUFFERED="1")


class Cluster:
    """The scheduler, worker and campaign processes of one test; :meth:`close` kills them all."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.procs = []

    def spawn(self, name, argv):
        """``python -m argv`` in a process group of its own, its output in ``tmp/name.log``."""
        with open(self.tmp / f"{name}.log", "w") as log:
            p = subprocess.Popen([sys.executable, "-m", *argv], cwd=ROOT, env=_env(),
                                 stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                 start_new_session=True)
        p.name = name
        self.procs.append(p)
        return p

    def log(self, p):
        return (self.tmp / f"{p.name}.log").read_text(errors="replace")

    def until(self, what, ready, alive=None, poll=0.05):
        """Poll ``ready()`` until truthy (return it); fail after WAIT_S or when ``alive`` ends."""
        deadline = time.monotonic() + WAIT_S
        while time.monotonic() < deadline:
            got = ready()
            if got:
                return got
            if alive is not None and alive.poll() is not None:
                pytest.fail(f"{what}: {alive.name} ended first:\n{self.log(alive)[-3000:]}")
            time.sleep(poll)
        pytest.fail(f"{what}: not within {WAIT_S:.0f} s")

    def scheduler(self, port, name="scheduler"):
        """A scheduler on 127.0.0.1:``port``, returned once it accepts connections."""
        p = self.spawn(name, ["distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard"])

        def listening():
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1.0).close()
                return True
            except OSError:
                return False

        self.until(f"scheduler on port {port}", listening, alive=p)
        return p

    def worker(self, address, name):
        """A nanny with one single-threaded worker process, named ``name``."""
        return self.spawn(name, ["distributed.cli.dask_worker", address, "--name", name,
                                 "--nworkers", "1", "--nthreads", "1", "--host", "127.0.0.1",
                                 "--no-dashboard", "--local-directory", str(self.tmp / name),
                                 "--death-timeout", "60"])

    def campaign(self, address, out, name="campaign"):
        """``python -m rlv_igc campaign --scheduler address``: N baseline runs into ``out``."""
        return self.spawn(name, ["rlv_igc", "campaign", "--runs", str(N), "--out", str(out),
                                 "--guidance", "offline", "--t-final", str(T_FINAL),
                                 "--scheduler", address])

    def kill(self, p):
        """SIGKILL the process group of ``p`` (a nanny with its worker process): no clean-up."""
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(30)

    def wait(self, p):
        """The exit code of ``p``; a process still running after WAIT_S fails the test."""
        try:
            return p.wait(WAIT_S)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{p.name} did not end within {WAIT_S:.0f} s:\n{self.log(p)[-3000:]}")

    def close(self):
        for p in self.procs:
            self.kill(p)


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    try:
        yield c
    finally:
        c.close()


@pytest.fixture(scope="module")
def alone():
    """``alone(settings)``: runs 0..N-1 of a store's settings, flown one by one here (once)."""
    cache = {}

    def rows(settings):
        key = repr(sorted(settings.items()))
        if key not in cache:
            spec = CampaignSpec.from_settings(settings)
            cache[key] = [run_one(spec, i) for i in range(N)]
        return cache[key]

    return rows


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _client(address, workers):
    """A client of the test's own on the cluster, once ``workers`` workers have registered."""
    from dask.distributed import Client

    c = Client(address, timeout=30)
    c.wait_for_workers(workers, timeout=WAIT_S)
    return c


def _workers(client):
    """Worker name -> (address, pid of its worker process: a row's ``worker`` is host:pid)."""
    pid = client.run(os.getpid)
    return {w["name"]: (a, pid[a]) for a, w in client.scheduler_info()["workers"].items()}


def _stored(out):
    """Index -> worker pid of the rows stored so far (each file appears whole: os.replace)."""
    got = {}
    for f in (out / "runs").glob("*.parquet"):
        try:
            t = pq.read_table(f, columns=["index", "worker"])
        except FileNotFoundError:       # compacted meanwhile
            continue
        for i, w in zip(t.column("index").to_pylist(), t.column("worker").to_pylist()):
            got[i] = int(w.rsplit(":", 1)[1])
    return got


def _assert_exactly_n(out):
    """The store holds exactly N rows, indices 0..N-1 once each, on disk and as read; its rows."""
    on_disk = pq.read_table(out / "runs").column("index").to_pylist()
    assert sorted(on_disk) == list(range(N)), f"on disk: {sorted(on_disk)}"
    rows = ResultStore(out).rows()
    assert [r["index"] for r in rows] == list(range(N))
    assert not list((out / "runs").glob(".*")), "temporary files left in the store"
    return rows


def _assert_rows_replay(rows, out, alone):
    """Each row equals its run flown alone (tests/tolerances.py: draws, counts exactly)."""
    for stored, again in zip(rows, alone(ResultStore(out).settings())):
        assert stored["error"] is None, stored["error"]
        assert_row_replays(stored, again)


@pytest.mark.slow
def test_a_worker_killed_mid_campaign_leaves_exactly_n_rows(cluster, tmp_path, alone):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    out = tmp_path / "camp"
    cluster.scheduler(port)
    nanny = {name: cluster.worker(address, name) for name in ("a", "b")}
    client = _client(address, 2)
    try:
        workers = _workers(client)
        a, pid_b = workers["a"][0], workers["b"][1]
        camp = cluster.campaign(address, out)

        def mid_campaign():         # rows stored, more to come, and a task on worker a now
            got = _stored(out)
            return got if 1 <= len(got) <= N - 3 and client.processing(workers=[a])[a] else None

        before = cluster.until("a stored row and a task on worker a", mid_campaign, alive=camp)
        cluster.kill(nanny["a"])
        code = cluster.wait(camp)
        log = cluster.log(camp)
        assert code == 0, log[-3000:]
        assert f"{N}/{N} runs stored" in log
        # the scheduler saw worker a die with campaign tasks on it ...
        died = [m for _, m in client.get_events(a) if m.get("action") == "remove-worker"]
        assert len(died) == 1 and not died[0]["expected"], died
        lost = sorted(int(k.rsplit("-", 1)[1]) for k in died[0]["processing-tasks"])
        assert lost, died
    finally:
        client.close()
    rows = _assert_exactly_n(out)
    by = {r["index"]: int(r["worker"].rsplit(":", 1)[1]) for r in rows}
    assert all(by[i] == pid_b for i in lost), (lost, by)          # ... that worker b flew again
    assert all(by[i] == p for i, p in before.items())             # the rows before it: kept as flown
    _assert_rows_replay(rows, out, alone)


@pytest.mark.slow
def test_a_killed_scheduler_stops_the_campaign_and_a_new_cluster_resumes_it(cluster, tmp_path,
                                                                            alone):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    out = tmp_path / "camp"
    scheduler = cluster.scheduler(port)
    old = [cluster.worker(address, name) for name in ("a", "b")]
    _client(address, 2).close()
    camp = cluster.campaign(address, out)
    cluster.until("two stored rows", lambda: len(_stored(out)) >= 2, alive=camp)
    cluster.kill(scheduler)
    code = cluster.wait(camp)
    log = cluster.log(camp)
    stored = _stored(out)
    assert 2 <= len(stored) < N, f"the campaign ended before the scheduler died: {len(stored)}"
    # one line, exit 2 (a hang fails at WAIT_S; the time it takes is not a test)
    assert code == 2, log[-3000:]
    assert "Traceback" not in log, log[-3000:]
    last = log.strip().splitlines()[-1]
    assert re.fullmatch(rf"rlv_igc campaign: error: lost the Dask scheduler {re.escape(address)} "
                        rf"mid-campaign \(FutureCancelledError: scheduler-connection-lost\); "
                        rf"{len(stored)} of {N} runs are stored in {re.escape(str(out))}; restart "
                        rf"the scheduler and its workers and rerun the same command to fly the "
                        rf"other {N - len(stored)}", last), last
    # the store is consistent: whole rows, none duplicated, readable
    assert ResultStore(out).indices() == set(stored)
    assert sorted(ResultStore(out).read().column("index").to_pylist()) == sorted(stored)
    assert not list((out / "runs").glob(".*")), "temporary files left in the store"

    # a new scheduler on the same address, two new workers, the same command
    for p in old:
        cluster.kill(p)
    cluster.scheduler(port, name="scheduler2")
    for name in ("c", "d"):
        cluster.worker(address, name)
    client = _client(address, 2)
    try:
        new = {pid for _, pid in _workers(client).values()}
    finally:
        client.close()
    again = cluster.campaign(address, out, name="campaign2")
    code = cluster.wait(again)
    log = cluster.log(again)
    assert code == 0, log[-3000:]
    assert f"{len(stored)} of {N} runs in {out}; flying {N - len(stored)}\n" in log
    rows = _assert_exactly_n(out)
    by = {r["index"]: int(r["worker"].rsplit(":", 1)[1]) for r in rows}
    assert all(by[i] == p for i, p in stored.items())                   # not flown again ...
    assert {by[i] for i in set(range(N)) - set(stored)} <= new          # ... only the missing ones
    _assert_rows_replay(rows, out, alone)
