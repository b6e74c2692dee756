"""Run a campaign on Dask: one task per run, rows streamed to the store, resumable.

:func:`run_campaign` opens a :class:`dask.distributed.Client` -- on an
embedded ``LocalCluster`` of ``workers`` single-threaded worker processes
by default, or on an existing cluster at ``scheduler`` -- submits one task
:func:`run_one` per run index the store does not hold yet, and writes each
row to the :class:`~rlv_igc.campaign.store.ResultStore` the moment its
task finishes. A killed campaign rerun with the same settings flies only
the missing indices.

Per worker process, the nominal vehicle is loaded once (a module-level
cache), so the off-line Step-1 solve of the guidance (cached per vehicle
object by :func:`rlv_igc.simulation.closed_loop.offline_plan`, ~3 s) is
made once per worker and reused by all its runs; each run then builds its
own on-line NLP (the re-solve object holds the run's state). The truth
model is compiled once per vehicle, not per run: a run's dispersed
numbers, inertia and disturbance are runtime parameters of the generated
C (:mod:`rlv_igc.simulation.codegen`), so the first run of a worker finds
the library in the codegen cache (or compiles it once, ~1 s) and every
later run of that worker reuses the loaded model.

On an existing cluster (``scheduler``), a worker that dies mid-run costs
nothing but time: the scheduler gives its task to another worker, and the
client stores the one result it gets per run. A scheduler that dies stops
the campaign with a :class:`~rlv_igc.errors.ClusterError` (one line: how
many runs are stored, and that the same command resumes once a scheduler
and workers are back); the rows stored before stay as they are
(``tests/test_campaign_cluster.py`` kills both on a real cluster).

A script that calls :func:`run_campaign` with the embedded cluster must
guard its entry point with ``if __name__ == "__main__":`` (the worker
processes are spawned and re-import the main module);
``python -m rlv_igc campaign`` does.
"""

import math
import os
import socket
import sys
import time
import traceback
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache

from rlv_igc.campaign.dispersion import Dispersion, dispersed_case, draw, run_seed
from rlv_igc.campaign.failures import (CASE3_TABLES, EFFECTOR_SETS, FAILURE_TIME, case3_runs,
                                       effector_set_settings, failure_analysis, failure_case)
from rlv_igc.campaign.store import ResultStore, flatten
from rlv_igc.control.gains import PRESETS
from rlv_igc.errors import ClusterError, DataFileError, DomainError, InputTypeError, check_real
from rlv_igc.simulation import DEFAULT_SEED, FLIGHT_PRESET, PATH_MARGIN
from rlv_igc.simulation.case import (DENSITY_UNCERTAINTY, TERMINAL_MODES, check_integer,
                                     check_path_margin)

__all__ = ["CampaignSpec", "campaign_case", "run_one", "run_campaign", "nominal_vehicle", "progress_bar", "provenance"]


@dataclass(frozen=True)
class CampaignSpec:
    """The settings of a campaign (what ``campaign.json`` stores).

    Parameters
    ----------
    runs : int
        Number of runs (indices ``0 .. runs-1``).
    seed : int, optional
        Campaign seed; run ``i`` draws from ``default_rng([seed, i])``.
    case : {1, 2, 3}, optional
        Sect. 4 case; 3 is an effector-failure table of
        :mod:`rlv_igc.campaign.failures` (nominal truth, no draws).
    t_final : float, optional
        Time limit of each flight, s (1500).
    dispersion : Dispersion, optional
    preset : str, optional
        Gain preset (the flight preset, ``"tuned"``).
    vehicle : str, optional
        Vehicle data file (default: the shipped one).
    guidance : {"online", "offline"}, optional
        ``"online"`` (default: Steps 1-3, re-solves every second) or
        ``"offline"`` (the baseline: the off-line Step-1 plan tracked, no
        re-solve; same draws for the same seed and index).
    failures : {"stuck", "hardover"}, optional
        The Case-3 table (:data:`rlv_igc.campaign.CASE3_TABLES`): ``"stuck"``
        (default; runs 0..8) or ``"hardover"`` (runs 0..16: each surface at
        +40 deg, then at -40 deg). Only Case 3 takes another than the
        default; ``campaign.json`` records it when it is not ``"stuck"``
        (so the stores written before the field keep their settings).
    path_margin : float, optional
        The guidance's planning margin, :attr:`rlv_igc.simulation.Case.path_margin`:
        every run's guidance plans against its heat-rate, dynamic-pressure
        and load-factor limits lowered by this fraction (``0 <= path_margin
        < 1``; default :data:`rlv_igc.simulation.PATH_MARGIN`, 2 %). The
        truth's limits and the stop test's 2 % tolerance above them are
        unchanged. ``campaign.json`` records it when it is not the default.
    estimator : bool, optional
        :attr:`rlv_igc.simulation.Case.estimator`: the re-plans use the
        on-board estimates of ``K_L, K_D`` (default True). ``campaign.json``
        records ``True`` only: a store written before the estimator existed
        was flown without it, so its settings read back as ``False`` and its
        rows replay as they were flown (and a default campaign does not
        resume into such a store: the settings differ).
    navigation_error : bool, optional
        :attr:`rlv_igc.simulation.Case.navigation_error` (default False;
        ``campaign.json`` records ``True`` only).
    terminal : {"hold", "feedback"}, optional
        :attr:`rlv_igc.simulation.Case.terminal` of every run (default
        ``"feedback"``, as in Case). ``campaign.json`` records it when it is
        not ``"hold"``: the stores written before the field flew the last
        plan open loop, so a missing setting reads back as ``"hold"`` and
        their rows replay as they were flown.
    path_protection : bool, optional
        :attr:`rlv_igc.simulation.Case.path_protection` of every run (default
        True, as in Case); recorded when True: the stores written before the
        limiter existed read back as False and replay as they were flown.
    density_uncertainty : float, optional
        :attr:`rlv_igc.simulation.Case.density_uncertainty` of every run
        (default :data:`rlv_igc.simulation.DENSITY_UNCERTAINTY`, 0.10);
        recorded when not 0: the stores written before it existed read back
        as 0 and replay as they were flown.
    effectors : {None, "realistic"}, optional
        The vehicle's effectors (:data:`rlv_igc.campaign.EFFECTOR_SETS`;
        issue 19, beyond the paper): None (default) the vehicle file's;
        ``"realistic"`` :func:`rlv_igc.vehicle.realistic_vehicle` (the
        winged-cone moment tables, the hydraulic actuators and the jets of
        schedule ``jets``) in the truth and the flight software alike.
        ``vehicle`` must then be None. Recorded when not None, with the
        files it reads (:func:`rlv_igc.campaign.effector_set_settings`).
    jets : str, optional
        The jets' hand-over schedule of ``effectors="realistic"``
        (:data:`rlv_igc.vehicle.JET_SCHEDULES`, default ``"pitch_kept"``).
    resolver : {"newton", "ipopt"}, optional
        :attr:`rlv_igc.simulation.Case.resolver` of every run: how the
        on-line warm re-solves are solved (default ``"newton"``, the
        active-set Newton re-solve with IPOPT behind it; issue 20).
        Recorded when not ``"ipopt"``: the stores written before the field
        were flown by IPOPT alone, so a missing setting reads back as
        ``"ipopt"``, their rows replay as they were flown, and a default
        campaign does not resume into them (the settings differ).
    failure_time : float, optional
        Case 3: the time of the failure, s (default
        :data:`rlv_igc.campaign.FAILURE_TIME`, 100 s; e.g.
        :data:`rlv_igc.campaign.PEAK_QBAR_TIME`). Recorded when not the
        default or with ``effectors`` set (the stores written before the
        field keep their settings).

    Raises
    ------
    DomainError
        A setting out of its domain (a negative seed or run count, an
        unknown case, preset, guidance mode or table, ``path_margin``
        outside [0, 1)).
    InputTypeError
        A setting of the wrong type: a float seed (never truncated), a
        string for a number, a dict for the dispersion.
    NonFiniteError
        ``t_final`` NaN or infinite.

    Examples
    --------
    >>> CampaignSpec(4).settings()["case"]
    1
    >>> CampaignSpec(4, path_margin=0.06).settings()["path_margin"]
    0.06
    >>> CampaignSpec.from_settings(CampaignSpec(4, path_margin=0.06).settings()) == CampaignSpec(4, path_margin=0.06)
    True
    >>> CampaignSpec(4, path_margin=1.0)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: path_margin must be a finite fraction 0 <= path_margin < 1 of each path limit; found 1.0
    """

    runs: int
    seed: int = DEFAULT_SEED
    case: int = 1
    t_final: float = 1500.0
    dispersion: Dispersion = field(default_factory=Dispersion)
    preset: str = FLIGHT_PRESET
    vehicle: str = None
    guidance: str = "online"
    failures: str = "stuck"
    path_margin: float = PATH_MARGIN
    estimator: bool = True
    navigation_error: bool = False
    terminal: str = "feedback"
    path_protection: bool = True
    density_uncertainty: float = DENSITY_UNCERTAINTY
    effectors: str = None
    jets: str = "pitch_kept"
    failure_time: float = FAILURE_TIME
    resolver: str = "newton"

    def __post_init__(self):
        from rlv_igc.simulation.case import RESOLVERS
        from rlv_igc.vehicle import JET_SCHEDULES

        if not (isinstance(self.resolver, str) and self.resolver in RESOLVERS):
            raise DomainError(f"resolver must be one of {RESOLVERS}; found {self.resolver!r}")

        if not (self.effectors is None or (isinstance(self.effectors, str)
                                           and self.effectors in EFFECTOR_SETS)):
            raise DomainError(f"effectors must be None or one of {EFFECTOR_SETS}; "
                              f"found {self.effectors!r}")
        if not (isinstance(self.jets, str) and self.jets in JET_SCHEDULES):
            raise DomainError(f"jets must be one of {JET_SCHEDULES}; found {self.jets!r}")
        if self.effectors is None and self.jets != "pitch_kept":
            raise DomainError(f"jets={self.jets!r} is a schedule of effectors='realistic'; "
                              f"found effectors=None")
        if self.effectors is not None and self.case != 3:
            raise DomainError(f"effectors={self.effectors!r} is flown in Case 3 only (the dispersed "
                              f"truth of Cases 1-2 scales the surrogate vehicle); found "
                              f"case={self.case!r}")
        if self.effectors is not None and self.vehicle is not None:
            raise DomainError(f"effectors={self.effectors!r} flies the winged-cone vehicle "
                              f"file; vehicle must be None, found {self.vehicle!r}")
        object.__setattr__(self, "failure_time", check_real(
            "failure_time (s)", self.failure_time, low=0.0))
        if self.case != 3 and self.failure_time != FAILURE_TIME:
            raise DomainError(f"failure_time is a Case-3 setting; found case={self.case!r}")
        object.__setattr__(self, "density_uncertainty", check_real(
            "density_uncertainty", self.density_uncertainty, low=0.0, high=1.0, high_open=True))
        if not (isinstance(self.terminal, str) and self.terminal in TERMINAL_MODES):
            raise DomainError(f"terminal must be one of {TERMINAL_MODES}; found {self.terminal!r}")
        if not isinstance(self.path_protection, bool):
            raise DomainError(f"path_protection must be True or False; "
                              f"found {self.path_protection!r}")
        for name in ("estimator", "navigation_error"):
            if not isinstance(getattr(self, name), bool):
                raise DomainError(f"{name} must be True or False; found {getattr(self, name)!r}")
        object.__setattr__(self, "path_margin", check_path_margin(self.path_margin))
        if not (isinstance(self.guidance, str) and self.guidance in ("online", "offline")):
            raise DomainError(f"guidance must be 'online' or 'offline'; found {self.guidance!r}")
        object.__setattr__(self, "runs", check_integer("runs", self.runs))
        object.__setattr__(self, "seed", check_integer("seed", self.seed))
        object.__setattr__(self, "case", check_integer("case", self.case, 1))
        if self.case not in (1, 2, 3):
            raise DomainError(f"case must be 1, 2 or 3; found {self.case!r}")
        object.__setattr__(self, "t_final", check_real("t_final (s)", self.t_final, low=0.0, low_open=True))
        if not isinstance(self.dispersion, Dispersion):
            raise InputTypeError(f"dispersion must be a Dispersion; found {type(self.dispersion).__name__} "
                                 f"{self.dispersion!r:.60}")
        if not (isinstance(self.preset, str) and self.preset in PRESETS):
            raise DomainError(f"preset must be one of {sorted(PRESETS)}; found {self.preset!r}")
        if not (self.vehicle is None or isinstance(self.vehicle, (str, os.PathLike))):
            raise InputTypeError(f"vehicle must be None or the path of a vehicle file; found "
                                 f"{type(self.vehicle).__name__} {self.vehicle!r:.60}")
        if self.case == 3 and self.dispersion != Dispersion.none():
            raise ValueError("Case 3 flies the nominal truth: dispersion must be Dispersion.none() (--dispersion none)")
        if not (isinstance(self.failures, str) and self.failures in CASE3_TABLES):
            raise DomainError(f"failures must be one of {tuple(CASE3_TABLES)}; found {self.failures!r}")
        if self.case != 3 and self.failures != "stuck":
            raise DomainError(f"failures={self.failures!r} is a Case-3 table; found case={self.case!r}")
        if self.case == 3 and not self.failure_time < self.t_final:
            raise DomainError(f"failure_time must lie before t_final ({self.t_final} s); "
                              f"found {self.failure_time}")
        if self.case == 3 and self.runs > case3_runs(self.failures):
            raise ValueError(f"Case 3 ({self.failures!r} table) has {case3_runs(self.failures)} runs (no failure, "
                             f"then each failure mode on each surface); found runs={self.runs}")

    def settings(self):
        """JSON-able dict of the settings."""
        return {"runs": self.runs, "seed": int(self.seed), "case": int(self.case), "t_final": float(self.t_final),
                "dispersion": self.dispersion.to_dict(), "preset": self.preset,
                "vehicle": None if self.vehicle is None else str(self.vehicle), "guidance": self.guidance,
                **({} if self.failures == "stuck" else {"failures": self.failures}),
                **({} if self.path_margin == PATH_MARGIN else {"path_margin": self.path_margin}),
                **({"estimator": True} if self.estimator else {}),
                **({"navigation_error": True} if self.navigation_error else {}),
                **({} if self.terminal == "hold" else {"terminal": self.terminal}),
                **({"path_protection": True} if self.path_protection else {}),
                **({"density_uncertainty": self.density_uncertainty} if self.density_uncertainty
                   else {}),
                **({} if self.effectors is None else
                   {"effectors": effector_set_settings(self.effectors, self.jets)}),
                **({"failure_time": self.failure_time}
                   if self.case == 3 and (self.effectors is not None
                                          or self.failure_time != FAILURE_TIME) else {}),
                **({} if self.resolver == "ipopt" else {"resolver": self.resolver})}

    @classmethod
    def from_settings(cls, settings):
        """The spec a ``campaign.json`` dict (:meth:`settings`) describes (to replay or resume a store).

        Raises
        ------
        DataFileError
            ``settings`` is not a dict, lacks a setting or holds one the spec refuses.
        """
        if not isinstance(settings, dict):
            raise DataFileError(f"campaign settings must be a dict; found {type(settings).__name__}")
        try:
            return cls(settings["runs"], seed=settings["seed"], case=settings["case"], t_final=settings["t_final"],
                       dispersion=Dispersion.from_dict(settings["dispersion"]), preset=settings["preset"],
                       vehicle=settings.get("vehicle"), guidance=settings["guidance"],
                       failures=settings.get("failures", "stuck"),
                       path_margin=settings.get("path_margin", PATH_MARGIN),
                       # stores flown before the estimator existed replay as flown: off
                       estimator=settings.get("estimator", False),
                       navigation_error=settings.get("navigation_error", False),
                       terminal=settings.get("terminal", "hold"),
                       path_protection=settings.get("path_protection", False),
                       density_uncertainty=settings.get("density_uncertainty", 0.0),
                       **_effector_keywords(settings.get("effectors")),
                       failure_time=settings.get("failure_time", FAILURE_TIME),
                       # stores flown before the Newton re-solve replay as flown: IPOPT
                       resolver=settings.get("resolver", "ipopt"))
        except KeyError as e:
            raise DataFileError(f"campaign settings lack the setting {e.args[0]!r}") from None
        except (TypeError, ValueError) as e:
            raise DataFileError(f"campaign settings hold a value the spec refuses: {e}") from None


def _effector_keywords(recorded):
    """``effectors`` and ``jets`` of a recorded ``"effectors"`` block (None: the file's)."""
    if recorded is None:
        return {}
    if not isinstance(recorded, dict):
        raise TypeError(f"the effectors setting must be a dict; found {recorded!r:.60}")
    return {"effectors": recorded["set"], "jets": recorded["jets"]}


@lru_cache(maxsize=None)
def nominal_vehicle(path=None, effectors=None, jets="pitch_kept"):
    """The nominal vehicle, loaded once per process (so Step 1 is solved once per worker).

    ``effectors="realistic"``: :func:`rlv_igc.vehicle.realistic_vehicle` ``(jets)``
    (``path`` must be None).
    """
    from rlv_igc.vehicle import load_vehicle, realistic_vehicle

    if effectors is None:
        return load_vehicle(path)
    if effectors != "realistic" or path is not None:
        raise DomainError(f"effectors must be None or 'realistic' (with no vehicle file); "
                          f"found {effectors!r}, {path!r}")
    return realistic_vehicle(jets)


def campaign_case(spec, index):
    """The :class:`~rlv_igc.simulation.Case` that run ``index`` of ``spec`` flies.

    Case 1/2: :func:`~rlv_igc.campaign.dispersed_case` of the run's draws
    (:func:`~rlv_igc.campaign.draw` of ``(spec.seed, index)``); Case 3: the
    table's :func:`~rlv_igc.campaign.failure_case`. Both carry the spec's
    time limit, preset, guidance mode, planning margin ``path_margin`` and
    ``resolver``.

    Examples
    --------
    >>> c = campaign_case(CampaignSpec(4, path_margin=0.06), 2)
    >>> c.path_margin, c.seed == run_seed(20261213, 2), c.plant_vehicle.n_max == c.vehicle.n_max
    (0.06, True, True)
    """
    return _campaign_case(spec, index).replace(resolver=spec.resolver)


def _campaign_case(spec, index):
    if spec.case == 3:
        return failure_case(nominal_vehicle(spec.vehicle, spec.effectors, spec.jets), index,
                            failure_time=spec.failure_time, t_final=spec.t_final, preset=spec.preset,
                            guidance=spec.guidance, table=spec.failures, path_margin=spec.path_margin,
                            estimator=spec.estimator, navigation_error=spec.navigation_error,
                            terminal=spec.terminal, path_protection=spec.path_protection,
                            density_uncertainty=spec.density_uncertainty)
    return dispersed_case(nominal_vehicle(spec.vehicle), draw(spec.dispersion, spec.seed, index), case=spec.case,
                          seed=run_seed(spec.seed, index), wavelengths=spec.dispersion.density_wavelengths,
                          t_final=spec.t_final, preset=spec.preset, record_every=100, guidance=spec.guidance,
                          path_margin=spec.path_margin, estimator=spec.estimator,
                          navigation_error=spec.navigation_error, terminal=spec.terminal,
                          path_protection=spec.path_protection,
                          density_uncertainty=spec.density_uncertainty)


def run_one(spec, index):
    """Fly run ``index`` of ``spec``; return its store row (flat dict). Never raises for a failed flight.

    The row holds ``index``, ``campaign_seed``, ``run_seed``, the draws
    (``draw.<name>``), the flattened summary of
    :func:`rlv_igc.simulation.closed_loop.fly`, ``worker`` (host:pid) and
    ``error`` (None, or the traceback when the run raised; then
    ``stop_reason`` is ``"error"`` and ``meets_taem_tolerance`` False).
    """
    from rlv_igc.simulation.closed_loop import fly

    t0 = time.perf_counter()
    row = {"index": int(index), "campaign_seed": int(spec.seed), "run_seed": run_seed(spec.seed, index)}
    if spec.case != 3:
        draws = draw(spec.dispersion, spec.seed, index)
        row.update({f"draw.{k}": float(v) for k, v in draws.items()})
    try:
        case = campaign_case(spec, index)
        hist = fly(case)
        row.update(flatten(hist.meta["summary"]))
        if spec.case == 3:
            row.update(flatten(failure_analysis(hist), "analysis."))
        row["error"] = None
    except Exception:  # a run that raises is a result too (recorded, not retried)
        row.update({"stop_reason": "error", "meets_taem_tolerance": False, "error": traceback.format_exc()[-4000:]})
    row["task_time_s"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def provenance():
    """Where a campaign's rows come from: package version, git commit, library versions (``provenance.json``).

    The commit is ``$RLV_IGC_GIT_COMMIT`` if set (a campaign flown from an
    exported snapshot of a commit), else ``git rev-parse HEAD`` of the
    package's checkout (with ``"dirty": True`` when it has uncommitted
    changes), else None. ``machine`` is
    :func:`rlv_igc.machine.numerical_machine` (CPU, BLAS, IPOPT, thread
    settings): a replay elsewhere rounds differently and agrees at the
    quantities' resolutions, not to the last digit.

    Examples
    --------
    >>> sorted(provenance())[:3]
    ['dask', 'dirty', 'git_commit']
    """
    import platform
    import subprocess

    import dask
    import numpy

    import rlv_igc

    commit, dirty = os.environ.get("RLV_IGC_GIT_COMMIT"), None
    if commit is None:
        here = os.path.dirname(os.path.abspath(rlv_igc.__file__))
        try:
            commit = subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True,
                                    check=True, timeout=10).stdout.strip() or None
            dirty = bool(subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                                        capture_output=True, text=True, timeout=10).stdout.strip())
        except (OSError, subprocess.SubprocessError):
            commit = None
    else:
        dirty = False
    from rlv_igc.machine import numerical_machine

    return {"package_version": rlv_igc.__version__, "git_commit": commit, "dirty": dirty,
            "python": platform.python_version(), "numpy": numpy.__version__, "dask": dask.__version__,
            "machine": numerical_machine()}


def _worker_package():
    import rlv_igc

    return rlv_igc.__file__


@contextmanager
def _client(workers, scheduler):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        c = Client(scheduler)
        try:
            yield c
        finally:
            _close(c)
        return
    with LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            Client(cl) as c:
        yield c


def _close(client):
    """Close ``client``; after a lost scheduler without the traceback of its cancelled reconnect."""
    import logging

    if client.status == "running":
        client.close()
        return
    chatter = logging.getLogger("distributed.client")      # the loss is the caller's one-line error
    level = chatter.level
    chatter.setLevel(logging.CRITICAL)
    try:
        client.close()
    finally:
        chatter.setLevel(level)


def _scheduler_lost(client, error=None):
    """True once ``client`` has lost its scheduler (it cancels every future then, ``error`` one)."""
    return client.status != "running" or getattr(error, "reason", None) == "scheduler-connection-lost"


def run_campaign(spec, out, *, workers=1, scheduler=None, progress=None, log=None):
    """Run (or resume) a campaign; return the store.

    Parameters
    ----------
    spec : CampaignSpec
    out : str or Path
        The campaign folder (:class:`ResultStore`).
    workers : int, optional
        Worker processes of the embedded ``LocalCluster`` (ignored with
        ``scheduler``).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``).
    progress : callable, optional
        ``progress(done, total, row)`` after each stored row (and once at
        the start with ``row=None``).
    log : callable, optional
        ``log(message)`` for one-line notices (default: nothing).

    Returns
    -------
    ResultStore

    Raises
    ------
    InputTypeError, DomainError
        ``spec`` not a CampaignSpec; ``workers`` not an int >= 1 (checked
        before the folder is touched).
    DataFileError
        A damaged ``campaign.json`` or batch file (a damaged per-run file is
        set aside and its run flown again; ``log`` says so).
    ClusterError
        The scheduler was lost mid-campaign (killed, or its host gone): the
        client cancels every task then. The rows finished before stay stored
        (the store is not compacted); the message says how many, and that the
        same command, once a scheduler and workers are back, flies the rest.
        A lost *worker* is not an error: the scheduler gives its task to
        another worker (a task whose workers die more than
        ``distributed.scheduler.allowed-failures`` times is logged as lost
        and left to a resume).
    """
    from dask.distributed import as_completed

    log = log or (lambda msg: None)
    if not isinstance(spec, CampaignSpec):
        raise InputTypeError(f"spec must be a CampaignSpec; found {type(spec).__name__}")
    if scheduler is None:
        workers = check_integer("workers", workers, 1)
    store = ResultStore(out)
    store.check_settings(spec.settings())
    prov = store.path / "provenance.json"
    if not prov.exists():       # the first session's; a resume keeps it (the settings check guards the rest)
        import json

        store._atomic_text(prov, json.dumps(provenance(), indent=2, sort_keys=True) + "\n")
    done = store.indices(set_aside_damaged=True, log=log) & set(range(spec.runs))
    todo = [i for i in range(spec.runs) if i not in done]
    if progress is not None:
        progress(len(done), spec.runs, None)
    if not todo:
        store.compact()
        return store
    log(f"campaign: {len(done)} of {spec.runs} runs in {store.path}; flying {len(todo)}")
    lost = None
    with _client(workers, scheduler) as client:
        try:
            pkgs = sorted(set(client.run(_worker_package).values()))
            log(f"campaign: scheduler {client.scheduler.address}, {len(client.scheduler_info()['workers'])} "
                f"workers, rlv_igc from {', '.join(pkgs)}")
            tag = uuid.uuid4().hex[:8]
            futures = [client.submit(run_one, spec, i, key=f"rlv_igc-run-{tag}-{i:06d}", pure=False)
                       for i in todo]
            n = len(done)
            for fut in as_completed(futures):
                try:
                    row = fut.result()
                except Exception as e:
                    if _scheduler_lost(client, e):  # every task is cancelled: stop, the rows stay
                        lost = e
                        break
                    # the task itself was lost (its workers died too often): leave it for a resume
                    log(f"campaign: task {fut.key} lost: {type(e).__name__}: {e}")
                    continue
                finally:
                    fut.release()
                store.write(row)
                n += 1
                if progress is not None:
                    progress(n, spec.runs, row)
        except OSError as e:                    # a call to the scheduler as it went away
            if not _scheduler_lost(client, e):
                raise
            lost = e
    if lost is not None:
        have = len(store.indices() & set(range(spec.runs)))
        what = f"the Dask scheduler {scheduler}" if scheduler else "the embedded Dask cluster's scheduler"
        again = "restart the scheduler and its workers and rerun" if scheduler else "rerun"
        raise ClusterError(f"lost {what} mid-campaign ({type(lost).__name__}: "
                           f"{getattr(lost, 'reason', None) or _first_line(lost)}); {have} of {spec.runs} runs "
                           f"are stored in {store.path}; {again} the same command to fly the other "
                           f"{spec.runs - have}")
    store.compact()
    return store


def _first_line(exc):
    text = str(exc).strip()
    return text.splitlines()[0] if text else "no message"


def progress_bar(stream=sys.stderr, width=30):
    """A ``progress(done, total, row)`` callable drawing one updating line on ``stream``.

    Its ``end_line()`` ends the line the bar is drawing (if any), so that a
    log line or an error written next starts a line of its own.

    Examples
    --------
    >>> import io
    >>> out = io.StringIO(); bar = progress_bar(out)
    >>> bar(0, 4, None); bar(1, 4, {"meets_taem_tolerance": True}); bar.end_line()
    >>> out.getvalue().count("\\n"), out.getvalue().split("\\r")[-1][:41]
    (1, '[#######.......................] 1/4 runs')
    >>> bar.end_line(); bar(4, 4, {}); out.getvalue().count("\\n")      # once per line
    2
    """
    start = time.perf_counter()
    state = {"ok": 0, "first": None, "open": False}

    def end_line():
        if state["open"]:
            stream.write("\n")
            stream.flush()
            state["open"] = False

    def show(done, total, row):
        if row is None:
            state["first"] = done
        elif row.get("meets_taem_tolerance"):
            state["ok"] += 1
        new = done - (state["first"] or 0)
        el = time.perf_counter() - start
        eta = el / new * (total - done) if new else math.nan
        bar = int(width * done / total) if total else width
        stream.write(f"\r[{'#' * bar}{'.' * (width - bar)}] {done}/{total} runs, {state['ok']} in (35) this session, "
                     f"{el:6.0f} s" + (f", ETA {eta:5.0f} s" if math.isfinite(eta) else ""))
        state["open"] = done != total
        if done == total:
            stream.write("\n")
        stream.flush()

    show.end_line = end_line
    return show
