"""Command line: ``python -m rlv_igc <subcommand> ...`` (also ``rlv-igc``).

Subcommands live in :data:`COMMANDS`, a list of :class:`Command` entries
(name, one-line help, longer description, and the ``"module:function"``
paths of an ``add_arguments(parser)`` and a ``run(args) -> int``). The
functions are imported only when the parser is built, so a module can add
its subcommand with one line here, or at run time with :func:`register`.

Examples
--------
>>> [c.name for c in COMMANDS][:1]
['model']
>>> build_parser().prog
'rlv_igc'
"""

import argparse
import importlib
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from rlv_igc.errors import ConvergenceError, RlvIgcError

__all__ = ["Command", "COMMANDS", "register", "build_parser", "main", "sweep_stale_partials"]


@dataclass(frozen=True)
class Command:
    """One subcommand: its name, help text and where its code lives."""

    name: str
    help: str
    description: str
    add_arguments: str   # "module:function", called with the subparser
    run: str             # "module:function", called with the parsed args; returns an exit code


def _resolve(path):
    mod, _, fun = path.partition(":")
    return getattr(importlib.import_module(mod), fun)


COMMANDS = [
    Command(
        "model",
        "plot the vehicle model: CL, CD, L/D, path limits, an open-loop glide",
        "Write plots of CL, CD and L/D against alpha, the three path-constraint limits "
        "(formula, value, source) and a short open-loop glide at constant alpha and bank "
        "from the paper's initial state (Sect. 4) to DIR.",
        "rlv_igc.cli:_model_arguments", "rlv_igc.cli:_model_run"),
    Command(
        "trajectory",
        "solve the off-line reentry trajectory (Step 1 of Sect. 3.1) for a TAEM interface",
        "Solve the paper's reentry optimal control problem (Sect. 3.1) from the Sect. 4 initial "
        "state to the original or retargeted TAEM interface by the hp-adaptive GPM; write "
        "DIR/trajectory.npz (t, x (n x 8), u (n x 2), 1 s grid), DIR/summary.json (tf, cost, "
        "status, iterations, solve_time_s, mesh history, feasibility check) and plots. Exits 1 "
        "if the solve does not converge.",
        "rlv_igc.cli:_trajectory_arguments", "rlv_igc.cli:_trajectory_run"),
    Command(
        "simulate",
        "fly the integrated closed loop (Fig. 1): Case 1 or Case 2 of Sect. 4 on the 6-DOF model",
        "Fly on-line optimal feedback guidance (Steps 1-3 of Sect. 3.1), the smooth SOSM attitude "
        "controller with observers at 5 ms and the allocator (34) on the 6-DOF model over a rotating Earth, "
        "from the Sect. 4 initial state to the TAEM interface (Case 1) or with the retarget at "
        "t_r = 100 (1 + eps) s (Case 2). Writes DIR/summary.json (strict JSON: stop reason, terminal "
        "errors at the stop and at the h_f crossing, feedback count, solve times, path maxima, deflections, "
        "command jumps, tracking errors) and DIR/history.npz (every recorded sample, units in 'units'). "
        "Exits 1 unless the flight ends inside (35).",
        "rlv_igc.cli:_simulate_arguments", "rlv_igc.cli:_simulate_run"),
    Command(
        "campaign",
        "Monte Carlo campaign on Dask: dispersed truth, the default flight software, Parquet store",
        "Fly N dispersed runs of Case 1 or 2 (aero, moments, effectiveness, density bias and profile, "
        "inertia +-30 %, disturbance amplitude, entry state; rlv_igc.campaign.Dispersion) on the 6-DOF "
        "closed loop, one Dask task per run, on an embedded LocalCluster of K worker processes or on an "
        "existing cluster (--scheduler). Run i draws from numpy default_rng([S, i]) alone. Each finished "
        "run is one row of DIR/runs/*.parquet (summary keys flattened, the draws, seeds); rerunning the "
        "same command resumes, flying only the missing runs. Progress on stderr; exits 0 when every run "
        "is stored.",
        "rlv_igc.cli:_campaign_arguments", "rlv_igc.cli:_campaign_run"),
    Command(
        "reproduce",
        "the main job: run every reproduced part and write a report beside the paper's values",
        "Run the vehicle model, the off-line GPM trajectories to both TAEM interfaces with "
        "their feasibility check, warm re-solves, the theory checks of the paper's gains, the "
        "attitude loop and the allocator; write DIR/report.md, DIR/report.json and figures. "
        "Exits 1 if a solve fails or a trajectory misses the stop test (35).",
        "rlv_igc.cli:_reproduce_arguments", "rlv_igc.cli:_reproduce_run"),
]


def register(name, help, description, add_arguments, run):
    """Add a subcommand (``add_arguments``/``run`` as ``"module:function"``).

    Examples
    --------
    >>> register("model", "x", "x", "a:b", "a:c")
    Traceback (most recent call last):
    ...
    ValueError: subcommand 'model' is already registered
    """
    if any(c.name == name for c in COMMANDS):
        raise ValueError(f"subcommand {name!r} is already registered")
    COMMANDS.append(Command(name, help, description, add_arguments, run))


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``rlv_igc model: error: ... (see rlv_igc model --help)``, exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser():
    """The argparse parser with every registered subcommand."""
    parser = _Parser(
        prog="rlv_igc",
        description="rlv-igc: integrated guidance and control of a reusable launch vehicle in reentry "
                    "(an executable reproduction). Units: ft, slug, s; angles in degrees on the command line.")
    from rlv_igc import __version__

    parser.add_argument("--version", action="version", version=f"rlv_igc {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the Python traceback of an error instead of one line")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", required=True)
    for c in COMMANDS:
        p = sub.add_parser(c.name, help=c.help, description=c.description)
        _resolve(c.add_arguments)(p)
        for opt, kw in _COMMON.items():      # every subcommand: --vehicle, --quiet, --force
            if not any(opt in a.option_strings for a in p._actions):
                p.add_argument(opt, **kw)
        p.set_defaults(_run=c.run)
    return parser


_COMMON = {
    "--vehicle": dict(metavar="TOML", default=None,
                      help="vehicle data file (default: the shipped surrogate rlv_igc/data/vehicle.toml)"),
    "--quiet": dict(action="store_true", help="print nothing on stderr but errors (no stage lines, no progress)"),
    "--force": dict(action="store_true",
                    help="replace a non-empty --out directory that is not an earlier rlv_igc output"),
}

#: Subcommands whose --out is a resumable store, not replaced atomically.
RESUMABLE = {"campaign"}

#: Ranges of the numeric options (dest -> (low, high, low_open, high_open, unit)); checked for every
#: subcommand that has the option, before any work (exit 2). NaN and infinity are refused for every float.
# surrogate: sanity bounds of the command line, not physics (a positive truth inertia (1 + F) I, angles
# within one turn, counts >= 1); the state options take the reentry problem's own box (_state_ranges).
RANGES = {
    "alpha": (-90.0, 90.0, False, False, "deg"), "sigma": (-180.0, 180.0, False, False, "deg"),
    "t_final": (0.0, 1e5, True, False, "s"), "tol": (0.0, 1.0, True, True, ""),
    "inertia_error": (-0.9, 2.0, False, False, "(truth inertia (1 + F) I)"),
    "record_every": (1, 100000, False, False, "samples"), "seed": (0, 2 ** 63 - 1, False, False, ""),
    "runs": (1, 10 ** 7, False, False, "runs"), "workers": (1, 4096, False, False, "processes"),
    "chi0": (-360.0, 360.0, False, False, "deg"), "lon0": (-360.0, 360.0, False, False, "deg"),
    "path_margin": (0.0, 1.0, False, True, "(fraction of each path limit)"),
    "density_uncertainty": (0.0, 1.0, False, True, "(relative CL, CD uncertainty)"),
}


def _state_ranges():
    """Ranges of the initial-state and TAEM options: the state box of the reentry problem (one source)."""
    from rlv_igc.guidance import ocp

    h = (0.0, ocp._H_MAX, True, False, "ft")
    v = (ocp._V_MIN, ocp._V_MAX, False, False, "ft/s")
    g = (-math.degrees(ocp._GAMMA_MAX), math.degrees(ocp._GAMMA_MAX), True, True, "deg")
    lat = (-math.degrees(ocp._LAT_MAX), math.degrees(ocp._LAT_MAX), True, True, "deg")
    return {"h0": h, "hf": h, "V0": v, "Vf": v, "gamma0": g, "gammaf": g, "lat0": lat}


class UsageError(RlvIgcError, ValueError):
    """A command-line argument is out of range or inconsistent (exit 2)."""


def _option(dest):
    return "--" + dest.replace("_", "-")


def check_arguments(args):
    """Refuse NaN/infinite floats and out-of-range numbers of :data:`RANGES` (raises :class:`UsageError`).

    Examples
    --------
    >>> check_arguments(argparse.Namespace(t_final=10.0, seed=1))
    >>> check_arguments(argparse.Namespace(t_final=-1.0))
    Traceback (most recent call last):
    ...
    rlv_igc.cli.UsageError: --t-final must be in (0, 100000] s; found -1.0
    """
    for dest, v in vars(args).items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if isinstance(v, float) and not math.isfinite(v):
            raise UsageError(f"{_option(dest)} must be a finite number; found {v}")
        ranges = {**RANGES, **_state_ranges()} if dest in ("h0", "hf", "V0", "Vf", "gamma0", "gammaf", "lat0") \
            else RANGES
        if dest in ranges:
            lo, hi, lo_open, hi_open, unit = ranges[dest]
            if (v < lo or v > hi or (lo_open and v == lo) or (hi_open and v == hi)):
                rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
                raise UsageError(f"{_option(dest)} must be in {rng}{' ' + unit if unit else ''}; found {v}")


# --- output directories -----------------------------------------------------------

#: The record of a finished run, written last into every output directory.
RUN_RECORD = "run.json"


def check_out_dir(text, resumable=False, force=False):
    """Check an ``--out`` path before any work; returns it as an absolute :class:`~pathlib.Path`.

    Refused (:class:`UsageError`, exit 2): ``""``, a path that exists and
    is not a directory, the current directory or one of its parents, and
    (unless ``resumable`` or ``force``) a non-empty directory that holds no
    :data:`RUN_RECORD` of an earlier rlv_igc run. Whether the place is
    writable is checked when the work directory is made
    (:class:`OutputDir`).

    Examples
    --------
    >>> check_out_dir("")
    Traceback (most recent call last):
    ...
    rlv_igc.cli.UsageError: --out must name a directory; found an empty string
    """
    import os

    if not str(text).strip():
        raise UsageError("--out must name a directory; found an empty string")
    p = Path(os.path.abspath(os.path.expanduser(str(text))))
    if p.exists() and not p.is_dir():
        raise UsageError(f"--out {text} exists and is not a directory; expected a directory (or a new path)")
    real, cwd = p.resolve(), Path.cwd().resolve()
    if not resumable and (real == cwd or real in cwd.parents):
        raise UsageError(f"--out {text} is the current directory or holds it; name a results folder inside it")
    if not resumable and not force and p.is_dir():
        try:
            entries = [e.name for e in p.iterdir()]
        except OSError as e:
            raise UsageError(f"cannot read --out {text}: {e.strerror}") from None
        if entries and RUN_RECORD not in entries:
            raise UsageError(f"--out {text} is a non-empty directory that is not an earlier rlv_igc output "
                             f"(no {RUN_RECORD}); choose a new path or add --force to replace it")
    return p


#: Written into a partial folder as soon as it is made: who writes it (pid, host, boot, pid
#: namespace, process start), so that a later run can tell the folder of a killed run from a
#: running one (:func:`sweep_stale_partials`). Removed before the folder is moved into place.
PARTIAL_MARKER = ".rlv_igc-partial.json"

#: A partial folder without a readable :data:`PARTIAL_MARKER` (an older rlv_igc, or a run killed
#: right after making it) counts as abandoned once nothing in it has changed for this long, hours.
STALE_PARTIAL_HOURS = 24.0


def _proc_stat(pid):
    """State and start (ticks after boot) of ``pid``; None if unknown."""
    try:
        text = Path(f"/proc/{int(pid)}/stat").read_text()
        fields = text[text.rindex(")") + 2:].split()      # the name, in parentheses, may hold spaces
        return fields[0], int(fields[19])                  # fields 3 and 22 of proc(5)
    except (OSError, ValueError, IndexError):
        return None


def _read_or_none(path, link=False):
    import os

    try:
        return os.readlink(path) if link else Path(path).read_text().strip()
    except OSError:
        return None


def writer_record():
    """This process as a partial folder's writer (:data:`PARTIAL_MARKER`).

    Examples
    --------
    >>> import os
    >>> rec = writer_record()
    >>> rec["writer"], rec["pid"] == os.getpid(), _writer_gone(rec)
    ('rlv_igc', True, None)
    """
    import datetime
    import os
    import socket

    stat = _proc_stat(os.getpid())
    return {"writer": "rlv_igc", "pid": os.getpid(), "host": socket.gethostname(),
            "boot_id": _read_or_none("/proc/sys/kernel/random/boot_id"),
            "pid_namespace": _read_or_none("/proc/self/ns/pid", link=True),
            "start_ticks": None if stat is None else stat[1],
            "started_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}


def _writer_gone(rec):
    """Why writer ``rec`` has provably ended; None if it may still run.

    ``rec`` is a :func:`writer_record`. Only a writer on this host, in
    this boot's pid namespace, can be checked; for any other record (another machine sharing the folder,
    another container, a malformed record) the answer is None.
    """
    import os
    import socket

    pid, host = rec.get("pid"), rec.get("host")
    if type(pid) is not int or pid <= 0 or host != socket.gethostname():
        return None
    boot = _read_or_none("/proc/sys/kernel/random/boot_id")
    if rec.get("boot_id") and boot and rec["boot_id"] != boot:
        return f"its writer (pid {pid} on {host}) ran before this machine last booted"
    ns = _read_or_none("/proc/self/ns/pid", link=True)
    if rec.get("pid_namespace") != ns:
        return None                                  # another container's pid: cannot tell
    try:
        os.kill(pid, 0)                              # signal 0: does the pid exist?
    except ProcessLookupError:
        return f"its writer (pid {pid} on {host}) is gone"
    except PermissionError:
        pass                                         # it exists (another user's process)
    except OSError:
        return None
    stat = _proc_stat(pid)
    if stat is not None:
        if stat[0] in "ZXx":
            return f"its writer (pid {pid} on {host}) has exited"
        if rec.get("start_ticks") is not None and stat[1] != rec["start_ticks"]:
            return f"its writer (pid {pid} on {host}) is gone (the pid is another process now)"
    return None


def _newest_mtime(folder):
    """Newest mtime of ``folder`` and its contents (no links followed), s."""
    import os

    newest = os.lstat(folder).st_mtime
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            try:
                newest = max(newest, os.lstat(os.path.join(root, name)).st_mtime)
            except OSError:
                pass
    return newest


def sweep_stale_partials(target, stale_hours=STALE_PARTIAL_HOURS, now=None):
    """Remove partial folders that killed runs left beside ``target``.

    A candidate is a real directory (not a link) beside ``target`` named
    exactly as :class:`OutputDir` names its work folders,
    ``.NAME.partial-`` and the eight characters of :func:`tempfile.mkdtemp`.
    It is removed only if it is provably abandoned: its
    :data:`PARTIAL_MARKER` names a writer on this host that is no longer
    running (:func:`_writer_gone`: the pid is gone, a zombie, another
    process, or from an earlier boot), or it has no readable marker and
    nothing in it changed for ``stale_hours``. Everything else -- another
    name, a live writer, a writer on another host, a recent folder without
    a marker -- is left alone.

    Parameters
    ----------
    target : pathlib.Path
        The ``--out`` directory (absolute).
    stale_hours : float, optional
        Age after which a folder without a marker counts as abandoned, h.
    now : float, optional
        The current time (``time.time()``), s.

    Returns
    -------
    removed : list of (pathlib.Path, str)
        Each folder removed and why.
    failed : list of (pathlib.Path, str)
        Abandoned folders that could not be removed, and the error.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> (d / ".out.partial-abcd1234").mkdir()           # no marker, just made: kept
    >>> sweep_stale_partials(d / "out")
    ([], [])
    >>> sorted(p.name for p in d.iterdir())
    ['.out.partial-abcd1234']
    """
    import json
    import re
    import shutil
    import time

    now = time.time() if now is None else float(now)
    pattern = re.compile(re.escape(f".{target.name}.partial-") + r"[a-z0-9_]{8}")
    removed, failed = [], []
    try:
        entries = sorted(p for p in target.parent.iterdir() if pattern.fullmatch(p.name))
    except OSError:
        return removed, failed
    for p in entries:
        if p.is_symlink() or not p.is_dir():
            continue
        marker = p / PARTIAL_MARKER
        try:
            rec = json.loads(marker.read_text()) if marker.is_file() and not marker.is_symlink() else None
        except (OSError, ValueError):
            rec = None                              # half-written or unreadable: as if missing
        if isinstance(rec, dict) and rec.get("writer") == "rlv_igc":
            reason = _writer_gone(rec)
        else:
            try:
                age_h = (now - _newest_mtime(p)) / 3600.0
            except OSError:
                continue
            reason = (f"no writer record ({PARTIAL_MARKER}) and untouched for {age_h:.0f} h"
                      if age_h > stale_hours else None)
        if reason is None:
            continue
        errors = []

        def note(fn, path, info, errors=errors):
            errors.append(f"{getattr(info[1], 'strerror', None) or info[1]}: {path}")

        shutil.rmtree(p, onerror=note)
        if p.exists() or p.is_symlink():
            failed.append((p, errors[0] if errors else "still there"))
        else:
            removed.append((p, reason))
    return removed, failed


class OutputDir:
    """Write a run into a hidden sibling of ``--out`` and move it into place only when it finished.

    :meth:`open` first removes the abandoned partial folders of the same
    target that killed runs left behind (:func:`sweep_stale_partials`;
    what it removed is in :attr:`swept`), then makes ``.NAME.partial-XXXX``
    next to the target (same filesystem) with a :data:`PARTIAL_MARKER`
    naming this process; :meth:`commit` removes the marker, writes
    :data:`RUN_RECORD` and swaps the folder in (an earlier output is
    removed, so no stale file survives beside new ones); :meth:`abort` (an
    error, Ctrl-C, SIGTERM) deletes the partial folder and leaves the
    target as it was. A run killed outright (SIGKILL) leaves only the
    hidden ``.partial`` folder, never a complete-looking result, and the
    next run into the same ``--out`` removes it.
    """

    def __init__(self, target):
        self.target = target
        self.work = None
        self.swept = ([], [])

    def open(self):
        import os
        import shutil
        import tempfile

        from rlv_igc.outputs import write_json

        parent = self.target.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.swept = sweep_stale_partials(self.target)
            self.work = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.partial-", dir=parent))
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self.work, 0o777 & ~umask)        # mkdtemp makes it 0700; a results folder is not secret
            write_json(self.work / PARTIAL_MARKER, writer_record())
        except OSError as e:
            if self.work is not None:
                shutil.rmtree(self.work, ignore_errors=True)
                self.work = None
            raise UsageError(f"cannot write --out {self.target}: {e.strerror or e}") from None
        return self.work

    def commit(self, record):
        import os
        import shutil
        import signal
        import tempfile

        from rlv_igc.outputs import write_json

        (self.work / PARTIAL_MARKER).unlink(missing_ok=True)   # the writer's record is not part of the output
        record = dict(record, files=sorted(p.relative_to(self.work).as_posix()
                                           for p in self.work.rglob("*") if p.is_file()))
        write_json(self.work / RUN_RECORD, record)
        old = None
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            if self.target.exists():
                old = tempfile.mkdtemp(prefix=f".{self.target.name}.old-", dir=self.target.parent)
                os.rename(self.target, os.path.join(old, "d"))
            os.rename(self.work, self.target)
            self.work = None
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def abort(self):
        import shutil

        if self.work is not None:
            shutil.rmtree(self.work, ignore_errors=True)
            self.work = None


class Reporter:
    """Stage lines and progress bars on stderr (``--quiet``: nothing).

    Examples
    --------
    >>> import io
    >>> s = io.StringIO()
    >>> r = Reporter("model", stream=s)
    >>> r.stage("drawing")
    >>> print(s.getvalue(), end="")
    rlv_igc model: drawing
    """

    def __init__(self, command, quiet=False, stream=None, received=None):
        self.command, self.quiet = command, quiet
        self.stream = sys.stderr if stream is None else stream
        self._last = -1
        self._received = [] if received is None else received

    def _check(self):
        # a signal that a library caught (casadi turns KeyboardInterrupt inside IPOPT into a warning and a
        # stopped solve) still stops the run at the next stage or progress step
        if self._received:
            raise KeyboardInterrupt(f"signal {int(self._received[-1])}")

    def stage(self, text):
        self._check()
        if not self.quiet:
            self._end_bar()
            print(f"rlv_igc {self.command}: {text}", file=self.stream, flush=True)

    def bar(self, fraction, text="", width=30):
        """One progress bar: redrawn in place on a terminal, a line per 10 % otherwise."""
        self._check()
        if self.quiet:
            return
        f = min(1.0, max(0.0, float(fraction)))
        n = int(width * f)
        line = f"  [{'#' * n}{'.' * (width - n)}] {100 * f:5.1f} %  {text}"
        tty = getattr(self.stream, "isatty", lambda: False)()
        if tty:
            self.stream.write("\r" + line)
            self._last = 0
        elif int(10 * f) > self._last:
            self._last = int(10 * f)
            self.stream.write(line + "\n")
        self.stream.flush()

    def _end_bar(self):
        if self._last == 0 and getattr(self.stream, "isatty", lambda: False)():
            self.stream.write("\n")
        self._last = -1


def _compile_notice(rep):
    """A stage line when the numba kernels of the 5 ms loop and the allocator are not compiled yet."""
    from rlv_igc.allocation import active_set
    from rlv_igc.simulation import fastloop

    if not (_numba_cached(fastloop) and _numba_cached(active_set)):
        rep.stage("compiling the numba kernels of the 5 ms loop and the allocator (first run on this machine: "
                  "about a minute; cached afterwards) ...")


def _numba_cached(module):
    """True if numba's on-disk cache of ``module`` (a module object) holds compiled kernels."""
    f = Path(module.__file__)
    return any((f.parent / "__pycache__").glob(f"{f.stem}.*.nbi"))


def main(argv=None):
    """Entry point: parse ``argv`` (default ``sys.argv[1:]``) and run; returns the exit code.

    Exit codes: 0 success; 1 a solver did not converge or a result misses
    its test (its status is printed); 2 a user error (one line on stderr);
    130/143 interrupted by SIGINT/SIGTERM (nothing half-written is left).
    """
    import contextlib
    import datetime
    import os
    import signal
    import time

    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    out = made = quiet = None
    received = []

    def on_signal(signum, frame):           # SIGINT/SIGTERM: unwind (clean up, exit 130/143)
        received.append(signum)
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {}
    if _main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, on_signal)
    started = datetime.datetime.now(datetime.timezone.utc)
    t0 = time.perf_counter()
    try:
        check_arguments(args)
        args.report = Reporter(args.command, args.quiet, received=received)
        if getattr(args, "out", None) is not None:
            resumable = args.command in RESUMABLE
            target = check_out_dir(args.out, resumable=resumable, force=args.force)
            if resumable:                     # a store that resumes: checked, created, never replaced
                if not target.exists():
                    made = target              # removed again if the run fails before writing into it
                try:
                    target.mkdir(parents=True, exist_ok=True)
                except OSError as e:
                    raise UsageError(f"cannot write --out {args.out}: {e.strerror or e}") from None
                if not os.access(target, os.W_OK | os.X_OK):
                    raise UsageError(f"cannot write --out {args.out}: permission denied")
                args.out_dir = target
            else:
                out = OutputDir(target)
                args.out_dir = out.open()
                if not args.quiet:
                    for p, why in out.swept[0]:
                        print(f"rlv_igc {args.command}: removed {p}, the partial output of an earlier run "
                              f"that was killed: {why}", file=sys.stderr)
                    for p, why in out.swept[1]:
                        print(f"rlv_igc {args.command}: could not remove {p}, the partial output of a "
                              f"killed run: {why}", file=sys.stderr)
        quiet = open(os.devnull, "w") if args.quiet else None
        with contextlib.redirect_stderr(quiet) if quiet else contextlib.nullcontext():
            code = int(_resolve(args._run)(args) or 0)
        if received:                        # a library (casadi's IPOPT callback) swallowed the interrupt
            raise KeyboardInterrupt(signal.Signals(received[-1]).name)
        if out is not None:
            from rlv_igc import __version__
            from rlv_igc.machine import git_commit

            out.commit({"rlv_igc": __version__, "command": args.command, "argv": argv, "exit_code": code,
                        "complete": True, "started_utc": started.isoformat(timespec="seconds"),
                        "finished_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                        "wall_time_s": time.perf_counter() - t0, "git_commit": git_commit()})
            if not args.quiet:
                print(f"rlv_igc {args.command}: wrote {out.target}", file=sys.stderr)
        if code and getattr(args, "failure", None):    # last, so that it is the line a user sees
            print(f"rlv_igc {args.command}: {args.failure}", file=sys.stderr)
        return code
    except KeyboardInterrupt as e:
        _clean(out, made)
        term = (bool(received) and received[-1] == signal.SIGTERM) or "SIGTERM" in str(e) or \
            f"signal {int(signal.SIGTERM)}" in str(e)
        return _interrupted(args, term)
    except ConvergenceError as e:           # a solver that did not converge: exit 1, its status
        _clean(out, made)
        if received:                        # a library turned the signal into its own error
            return _interrupted(args, received[-1] == signal.SIGTERM)
        if args.debug:
            raise
        print(f"rlv_igc {args.command}: solver did not converge: {_one_line(e)}", file=sys.stderr)
        return 1
    except (RlvIgcError, ValueError, OSError) as e:   # a user error: one line, exit 2
        _clean(out, made)
        if received:
            return _interrupted(args, received[-1] == signal.SIGTERM)
        if args.debug:
            raise
        print(f"rlv_igc {args.command}: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except BaseException:
        _clean(out, made)
        if received and not args.debug:
            return _interrupted(args, received[-1] == signal.SIGTERM)
        raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if quiet is not None:
            quiet.close()


def _interrupted(args, term):
    """The one line and exit code (130 SIGINT, 143 SIGTERM) of an interrupted run."""
    # CPython (3.11) marks a KeyboardInterrupt that leaves an exec() of a string as unhandled,
    # even one caught later (scipy's lazy imports exec strings): the process then kills itself
    # with SIGINT at exit (status -2) whatever main returns. An exec() of a string that ends
    # normally clears the mark (pythonrun.c, run_eval_code_obj).
    exec("pass", {})
    where = ""
    if getattr(args, "out", None) is not None:
        where = ("; finished runs are stored, rerun the same command to resume" if args.command in RESUMABLE
                 else f"; {args.out} left as it was")
    print(f"rlv_igc {args.command}: interrupted ({'SIGTERM' if term else 'SIGINT'}){where}", file=sys.stderr)
    return 143 if term else 130


def _clean(out, made):
    """After a failed run: drop the partial folder, and a store folder this run made if it is still empty."""
    if out is not None:
        out.abort()
    if made is not None:
        try:
            made.rmdir()
        except OSError:
            pass


def _main_thread():
    import threading

    return threading.current_thread() is threading.main_thread()


def _one_line(exc):
    """The message of ``exc`` on one line (its first line, type if empty)."""
    text = str(exc).strip()
    if isinstance(exc, OSError) and exc.filename is not None:
        text = f"{exc.strerror or text}: {exc.filename}"
    return text.splitlines()[0] if text else type(exc).__name__


def finite_float(text):
    """argparse type: a finite float (NaN and infinity are refused).

    Examples
    --------
    >>> finite_float("1.5")
    1.5
    >>> finite_float("nan")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a finite number; found 'nan'
    """
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number; found {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a finite number; found {text!r}")
    return v


def _format_argument(p):
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png", dest="fmt",
                   help="figure file format: png (150 dpi), svg or pdf (default png)")


def _vehicle(args):
    from rlv_igc.vehicle import load_vehicle

    return load_vehicle(args.vehicle)


# --- model --------------------------------------------------------------------

def _model_arguments(p):
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created; an earlier output there is replaced when the run finishes)")
    p.add_argument("--alpha", type=finite_float, default=30.0, metavar="DEG", help="glide angle of attack, deg (30)")
    p.add_argument("--sigma", type=finite_float, default=60.0, metavar="DEG", help="glide bank angle, deg (60)")
    p.add_argument("--t-final", type=finite_float, default=2000.0, metavar="S",
                   help="longest glide, s; it stops earlier at V = 2500 ft/s or h = 0 (2000)")
    _format_argument(p)


def _model_run(args):
    import math as m

    from rlv_igc.figures.model import write_model

    vehicle = _vehicle(args)
    lo, hi = m.degrees(vehicle.alpha_min), m.degrees(vehicle.alpha_max)
    if not lo <= args.alpha <= hi:
        raise UsageError(f"--alpha must be within the vehicle's range [{lo:g}, {hi:g}] deg; found {args.alpha:g}")
    args.report.stage(f"vehicle {vehicle.name!r}: aerodynamics, path limits, open-loop glide ...")
    paths = write_model(args.out_dir, vehicle, args.alpha, args.sigma, args.t_final, fmt=args.fmt)
    for name, path in paths.items():
        print(f"{name}: {Path(args.out) / path.name}")
    return 0


def _guidance():
    import rlv_igc.guidance
    return rlv_igc.guidance


# --- trajectory ---------------------------------------------------------------

_X0_OPTIONS = (("h0", "ft", "initial altitude"), ("lon0", "deg", "initial longitude"),
               ("lat0", "deg", "initial latitude"), ("V0", "ft/s", "initial velocity"),
               ("gamma0", "deg", "initial flight-path angle"), ("chi0", "deg", "initial heading"))
_TAEM_OPTIONS = (("hf", "ft", "TAEM altitude h_f"), ("Vf", "ft/s", "TAEM velocity V_f"),
                 ("gammaf", "deg", "TAEM flight-path angle gamma_f"))


def _trajectory_arguments(p):
    p.add_argument("--taem", choices=sorted(_guidance().TAEM_INTERFACES), default="original",
                   help="TAEM interface of Sect. 4: original (80 kft, 2500 ft/s, -5 deg) or "
                        "retarget (80 kft, 2000 ft/s, -6 deg); --hf/--Vf/--gammaf override its entries")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created; an earlier output there is replaced when the run finishes)")
    p.add_argument("--cost", choices=_guidance().COSTS, default="min_final_latitude",
                   help="cost functional (default: the paper's minimum final latitude)")
    p.add_argument("--tol", type=finite_float, default=1e-5, help="mesh tolerance of the hp refinement (1e-5)")
    g = p.add_argument_group("initial state (default: Sect. 4's 183,330 ft, 60.43 deg E, 14.55 deg N, "
                             "17,147 ft/s, -0.30 deg, 57.51 deg)")
    for name, unit, what in _X0_OPTIONS:
        g.add_argument(f"--{name}", type=finite_float, default=None, metavar=unit.upper().replace("/", "_"),
                       help=f"{what}, {unit}")
    g = p.add_argument_group("TAEM interface (default: that of --taem)")
    for name, unit, what in _TAEM_OPTIONS:
        g.add_argument(f"--{name}", type=finite_float, default=None, metavar=unit.upper().replace("/", "_"),
                       help=f"{what}, {unit}")
    p.add_argument("--ipopt-log", metavar="FILE", default=None,
                   help="write IPOPT's iteration log to FILE (each mesh iteration's solve "
                        "overwrites it; to diagnose a solve that fails or is slow)")
    _format_argument(p)


def ipopt_log_options(text):
    """casadi ``nlpsol`` options writing IPOPT's iteration log to the file ``text``.

    The options of ``trajectory --ipopt-log``. IPOPT flushes the file after
    each iteration. Refused (:class:`UsageError`): an empty path, a directory,
    a missing parent or a parent that is not a directory.

    Examples
    --------
    >>> sorted(ipopt_log_options("ipopt.log"))
    ['ipopt.file_print_level', 'ipopt.output_file']
    >>> ipopt_log_options("no/such/dir/ipopt.log")
    Traceback (most recent call last):
    ...
    rlv_igc.cli.UsageError: --ipopt-log no/such/dir/ipopt.log: its folder no/such/dir does not exist
    """
    path = Path(text)
    if not text or path.is_dir():
        raise UsageError(f"--ipopt-log must name a file; found {text!r}"
                         + (" (a directory)" if text else ""))
    parent = path.parent
    if not parent.is_dir():
        what = "is not a directory" if parent.exists() else "does not exist"
        raise UsageError(f"--ipopt-log {text}: its folder {parent} {what}")
    return {"ipopt.output_file": str(path.resolve()), "ipopt.file_print_level": 5}


def trajectory_problem(args):
    """``(x6, taem)``: the initial state and TAEM interface (internal units) of ``trajectory``'s options.

    Examples
    --------
    >>> x6, taem = trajectory_problem(argparse.Namespace(taem="original", h0=150000.0, Vf=2400.0))
    >>> float(x6[0]), taem.round(4).tolist()
    (150000.0, [80000.0, 2400.0, -0.0873])
    """
    import numpy as np

    from rlv_igc.guidance import taem_interface
    from rlv_igc.paper import INITIAL_STATE

    x6 = np.array(INITIAL_STATE, dtype=float)
    for i, (name, unit, _) in enumerate(_X0_OPTIONS):
        v = getattr(args, name, None)
        if v is not None:
            x6[i] = np.deg2rad(v) if unit == "deg" else v
    taem = taem_interface(args.taem).copy()
    for i, (name, unit, _) in enumerate(_TAEM_OPTIONS):
        v = getattr(args, name, None)
        if v is not None:
            taem[i] = np.deg2rad(v) if unit == "deg" else v
    if not taem[0] < x6[0]:
        raise UsageError(f"the TAEM altitude h_f = {taem[0]:g} ft must be below the initial altitude "
                         f"h0 = {x6[0]:g} ft")
    if not taem[1] < x6[3]:
        raise UsageError(f"the TAEM velocity V_f = {taem[1]:g} ft/s must be below the initial velocity "
                         f"V0 = {x6[3]:g} ft/s")
    return x6, taem


def _taem_name(args):
    custom = any(getattr(args, n, None) is not None for n, _, _ in _TAEM_OPTIONS)
    return f"custom (from {args.taem})" if custom else args.taem


def _trajectory_run(args):
    import numpy as np

    from rlv_igc.figures.guidance import summary_data, write_trajectory
    from rlv_igc.guidance import augmented_initial_state, check_feasibility, solve_offline
    from rlv_igc.outputs import write_json

    vehicle = _vehicle(args)
    x6, taem = trajectory_problem(args)
    x0 = augmented_initial_state(x6, vehicle=vehicle)
    log = getattr(args, "ipopt_log", None)
    opts = None if log is None else ipopt_log_options(log)
    rep = args.report
    rep.stage(f"Step 1: off-line GPM solve to h_f = {taem[0]:.0f} ft, V_f = {taem[1]:.0f} ft/s, "
              f"gamma_f = {np.rad2deg(taem[2]):.2f} deg (hp-adaptive, up to 8 mesh iterations) ...")
    named = _taem_name(args) == args.taem          # Sect. 4's interface by its name, else the array
    sol = solve_offline(vehicle, args.taem if named else taem, x0=x0, cost=args.cost, tol=args.tol,
                        options=opts)
    problem = {"initial_state": {"h_ft": x6[0], "lon_deg": np.rad2deg(x6[1]), "lat_deg": np.rad2deg(x6[2]),
                                 "V_ft_s": x6[3], "gamma_deg": np.rad2deg(x6[4]), "chi_deg": np.rad2deg(x6[5]),
                                 "alpha_deg": np.rad2deg(x0[6]), "sigma_deg": np.rad2deg(x0[7])},
               "taem_interface": {"h_ft": taem[0], "V_ft_s": taem[1], "gamma_deg": np.rad2deg(taem[2])},
               "vehicle": vehicle.name}
    print(f"status {sol.status}, tf {sol.tf:.2f} s, final latitude {np.rad2deg(sol.xf[2]):.4f} deg, "
          f"{sol.stats['total_iterations']} IPOPT iterations, {sol.stats['solve_time_s']:.2f} s")
    if not sol.success:                     # no trajectory.npz that looks like a result: the summary only
        write_json(args.out_dir / "summary.json",
                   {**summary_data(sol, _taem_name(args), args.cost), "message": sol.message, **problem})
        print(f"{Path(args.out) / 'summary.json'}")
        args.failure = f"solver did not converge: {sol.status}: {sol.message}"
        return 1
    rep.stage("feasibility check: re-simulating the optimal controls with eqs. (1)-(6) ...")
    extra = {"feasibility": check_feasibility(sol, vehicle, taem).summary(), **problem}
    rep.stage(f"writing trajectory.npz, solution.npz, summary.json, trajectory.{args.fmt} ...")
    paths = write_trajectory(args.out_dir, sol, vehicle, _taem_name(args), args.cost, extra=extra, fmt=args.fmt)
    for name, path in paths.items():
        print(f"{name}: {Path(args.out) / path.name}")
    return 0


# --- reproduce ------------------------------------------------------------------

def _reproduce_arguments(p):
    p.add_argument("--out", default="results", metavar="DIR",
                   help="output directory (default: results; an earlier output there is replaced at the end)")
    _format_argument(p)


def _reproduce_run(args):
    from rlv_igc.reproduce import reproduce

    vehicle = None if args.vehicle is None else _vehicle(args)
    _compile_notice(args.report)
    data = reproduce(args.out_dir, vehicle=vehicle, fmt=args.fmt, log=args.report.stage)
    print((args.out_dir / "report.md").read_text())
    return 0 if data["ok"] else 1


# --- simulate -------------------------------------------------------------------

def _simulate_arguments(p):
    p.add_argument("--case", type=int, choices=(1, 2), default=1, help="Sect. 4 case: 1 original TAEM, 2 retarget")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created; an earlier output there is replaced when the run finishes)")
    p.add_argument("--clock", choices=("fixed", "measured"), default="fixed",
                   help="guidance clock: fixed 1 s (deterministic) or measured solve times (as in the paper)")
    p.add_argument("--seed", type=int, default=20261213, help="seed of Case 2's retarget time (20261213)")
    p.add_argument("--inertia-error", type=finite_float, default=0.3, metavar="F",
                   help="truth inertia (1 + F) I, e.g. +0.3 or -0.3 (Sect. 4; default +0.3)")
    p.add_argument("--preset", default=None, choices=sorted(_presets()),
                   help="gain preset (default: the flight preset, 'tuned')")
    p.add_argument("--no-latency-compensation", action="store_true",
                   help="solve from the state at t_i, as printed in the paper (commands jump at plan switches)")
    p.add_argument("--t-final", type=finite_float, default=1500.0, metavar="S", help="time limit, s (1500)")
    p.add_argument("--record-every", type=int, default=2, metavar="K",
                   help="record every K-th 5 ms sample in history.npz (default 2: 10 ms)")
    p.add_argument("--warm-start", metavar="FILE", default=None,
                   help="the Step-1 plan from a saved solution (solution.npz of `trajectory --out DIR`, or DIR) "
                        "instead of solving it; it must target the case's first TAEM interface")
    p.add_argument("--truth-scale", type=truth_scales, default={}, metavar="K=F,...",
                   help="fly one corner of the truth: multipliers on the truth only (the guidance, controller "
                        "and allocator keep the nominal vehicle), any of CL, CD, density (a uniform factor "
                        "1 + bias), moments (base moment coefficients), effectiveness (control effectiveness "
                        "B), e.g. CL=1.1,density=1.15 (rlv_igc.campaign.corner_draws)")
    _estimator_argument(p)


def _density_keyword(args):
    """``{"density_uncertainty": U}`` when ``--density-uncertainty`` was given, else ``{}``."""
    u = getattr(args, "density_uncertainty", None)
    return {} if u is None else {"density_uncertainty": u}


def _estimator_argument(p):
    from rlv_igc.simulation.case import RESOLVERS

    p.add_argument("--estimator", choices=("on", "off"), default="on",
                   help="on (default): the on-line re-plans use the on-board estimates of the lift and drag "
                        "multipliers K_L, K_D (rlv_igc.navigation); off: the nominal model (an ablation; the "
                        "estimates are still recorded)")
    p.add_argument("--navigation-error", choices=("on", "off"), default="off",
                   help="on: the flight software (guidance, estimator, limiter, terminal feedback, the 5 ms "
                        "attitude controller and allocator) sees the navigated state, the truth plus a seeded "
                        "navigation error (rlv_igc.navigation.Navigator); off (default): the truth state")
    p.add_argument("--terminal", choices=("feedback", "hold"), default="feedback",
                   help="feedback (default): the terminal predictor-corrector about the last plan down to the "
                        "h_f crossing (rlv_igc.guidance.terminal); hold: the last plan open loop once the "
                        "re-solves stop, as in the paper (an ablation)")
    p.add_argument("--density-uncertainty", type=float, default=None, metavar="U",
                   help="the coefficients' relative uncertainty the re-plans allow for: their "
                        "dynamic-pressure and heat-rate limits are lowered by 1 - U and sqrt(1 - U), "
                        "with the density read as min(K_L, K_D); 0 <= U < 1 (default 0.10, "
                        "rlv_igc.simulation.DENSITY_UNCERTAINTY; book/errata.md G5)")
    p.add_argument("--path-protection", choices=("on", "off"), default="on",
                   help="on (default): the sensed-load limiter on alpha and sigma between "
                        "re-solves (rlv_igc.guidance.protection); off: none (an ablation)")
    p.add_argument("--resolver", choices=RESOLVERS, default=RESOLVERS[0],
                   help="how the warm re-solves are solved: newton (default; the active-set "
                        "Newton re-solve, IPOPT where it does not converge, rlv_igc.gpm.newton) "
                        "or ipopt (IPOPT alone: the stores flown before 2026-12-24)")


def truth_scales(text):
    """Parse ``--truth-scale`` (``"CL=1.1,density=1.15"``) into a dict; argparse's type (bad: exit 2).

    Examples
    --------
    >>> truth_scales("CL=1.1, density=1.15")
    {'CL': 1.1, 'density': 1.15}
    >>> truth_scales("CL=0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: truth scale CL must be a finite number > 0; found 0.0
    """
    from rlv_igc.campaign.dispersion import TRUTH_SCALES, corner_draws

    out = {}
    for item in (t.strip() for t in text.split(",")):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq:
            raise argparse.ArgumentTypeError(f"expected NAME=FACTOR pairs separated by commas "
                                             f"(names {', '.join(TRUTH_SCALES)}); found {item!r}")
        if key in out:
            raise argparse.ArgumentTypeError(f"{key} is given twice")
        try:
            out[key] = float(val)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{key} must be a number; found {val.strip()!r}") from None
    try:
        corner_draws(**out)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None
    return out


def _presets():
    from rlv_igc.control.gains import PRESETS
    return PRESETS


def _simulate_run(args):
    import json

    import numpy as np

    from rlv_igc.errors import VehicleMismatchError
    from rlv_igc.guidance import TAEM_SLICE, load_solution, solve_offline, taem_interface
    from rlv_igc.outputs import write_json
    from rlv_igc.simulation import flight_case
    from rlv_igc.simulation.closed_loop import fly, guidance_vehicle

    rep = args.report
    kw = {} if args.preset is None else {"preset": args.preset}
    vehicle = _vehicle(args)
    if args.truth_scale:
        from rlv_igc.campaign.dispersion import corner_draws, truth_vehicle
        kw["truth_vehicle"] = truth_vehicle(vehicle, corner_draws(**args.truth_scale))
    case = flight_case(args.case, inertia_error=args.inertia_error, clock=args.clock, seed=args.seed,
                       latency_compensation=not args.no_latency_compensation, vehicle=vehicle,
                       record_every=args.record_every, t_final=args.t_final,
                       estimator=args.estimator == "on", navigation_error=args.navigation_error == "on",
                       terminal=args.terminal, path_protection=args.path_protection == "on",
                       resolver=args.resolver, **_density_keyword(args), **kw)
    gv = guidance_vehicle(vehicle, case.path_margin, case.density_uncertainty)
    target = taem_interface(case.taem)
    plan = None
    if args.warm_start is not None:           # a bad file is a user error before any output
        path = Path(args.warm_start)
        path = path / "solution.npz" if path.is_dir() else path
        try:
            plan = load_solution(path, vehicle, problem_vehicle=gv)
        except VehicleMismatchError:
            if gv is vehicle:
                raise
            plan = load_solution(path, gv)      # a plan of the guidance's own model (lowered path limits)
        if not plan.success:
            raise UsageError(f"--warm-start {path} holds a failed solve ({plan.status}); expected a converged one")
        if not np.allclose(plan.p[TAEM_SLICE], target, rtol=0.0, atol=1e-9):
            raise UsageError(f"--warm-start {path} targets TAEM {plan.p[TAEM_SLICE].round(4).tolist()}; case {args.case} "
                             f"starts towards {target.round(4).tolist()} (h_f ft, V_f ft/s, gamma_f rad)")
    rep.stage(f"{case.name}, preset {case.preset}, clock {case.clock}, seed {case.seed}, vehicle {vehicle.name!r}")
    if plan is not None:
        rep.stage(f"Step 1: the off-line plan from {path}")
    else:
        rep.stage("Step 1: off-line GPM solve (hp-adaptive) ...")
        plan = solve_offline(gv, case.taem)
        if not plan.success:
            raise ConvergenceError(f"the off-line Step-1 solve failed: {plan.status}: {plan.message}")
    _compile_notice(rep)
    rep.stage("flying: on-line guidance every 1 s, attitude control and allocation every 5 ms, 6-DOF truth "
              "(the C truth model is compiled on the first run for a vehicle) ...")
    h0, hf = float(plan.x0[0]), float(target[0])

    def progress(t, h):
        rep.bar((h0 - h) / (h0 - hf), f"t = {t:7.1f} s  h = {h:9.0f} ft")

    h = fly(case, offline=plan, progress=progress)
    rep.stage(f"flight ended: {h.meta['summary']['stop_reason']} at t = {h.meta['summary']['flight_time_s']:.1f} s; "
              "writing summary.json, history.npz ...")
    summary = h.meta["summary"]
    summary = {**summary, "vehicle": vehicle.name, "warm_start": None if args.warm_start is None else str(path),
               "truth_scale": dict(args.truth_scale)}
    write_json(args.out_dir / "summary.json", summary)
    arrays = dict(h.channels, t=h.t, **h.meta["updates"])
    np.savez_compressed(args.out_dir / "history.npz", units=json.dumps(h.meta["units"]), **arrays)
    te = summary.get("terminal_error", {})
    from rlv_igc.outputs import dumps
    print(dumps({"stop_reason": summary["stop_reason"], "terminal_error": te,
                 "feedback_count": summary["feedback_count"], "wall_time_s": summary["wall_time_s"],
                 "resolve_budget": summary["resolve_budget"]}, indent=1))
    return 0 if summary["meets_taem_tolerance"] else 1


# --- campaign -------------------------------------------------------------------

def _campaign_arguments(p):
    p.add_argument("--runs", type=int, required=True, metavar="N", help="number of runs")
    p.add_argument("--out", required=True, metavar="DIR", help="campaign folder (created; reused to resume)")
    p.add_argument("--workers", type=int, default=None, metavar="K",
                   help="worker processes of the embedded LocalCluster (default: the machine's cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of an existing Dask scheduler (e.g. tcp://host:8786) instead of the embedded cluster")
    p.add_argument("--seed", type=int, default=20261213, metavar="S", help="campaign seed (20261213)")
    p.add_argument("--case", type=int, choices=(1, 2, 3), default=1,
                   help="Sect. 4 case (1); 3: the effector-failure table (Case 1, nominal truth; run 0 no failure, "
                        "runs 1-8 one surface stuck at t = 100 s; use --runs 9 --dispersion none; see --failures)")
    p.add_argument("--failures", choices=("stuck", "hardover", "all"), default="stuck",
                   help="Case-3 table: stuck (default; 9 runs: each surface stuck where it is at t = 100 s) or "
                        "hardover (17 runs: run 0 no failure, runs 1-8 each surface driven to +40 deg and held "
                        "there at t = 100 s, runs 9-16 to -40 deg; use --runs 17 --dispersion none) or all "
                        "(25 runs: run 0, then stuck, +40 deg, -40 deg on each surface)")
    p.add_argument("--effectors", default=None, metavar="SET",
                   help="Case 3 only: the vehicle's effectors, 'realistic' (rlv_igc.vehicle.realistic_vehicle: "
                        "winged-cone moment tables, hydraulic actuators, reaction-control jets; beyond the "
                        "paper) instead of the vehicle file's (default)")
    p.add_argument("--jets", default=None, metavar="SCHEDULE",
                   help="with --effectors realistic: the jets' hand-over schedule "
                        "(rlv_igc.vehicle.JET_SCHEDULES; default pitch_kept)")
    p.add_argument("--failure-time", type=float, default=None, metavar="S",
                   help="Case 3: time of the failure, s (default 100; the realistic vehicle's peak-qbar "
                        "time is rlv_igc.campaign.PEAK_QBAR_TIME)")
    p.add_argument("--t-final", type=float, default=1500.0, metavar="S", help="time limit of each flight, s (1500)")
    p.add_argument("--dispersion", choices=("full", "paper", "none"), default="full",
                   help="full: every dispersion at its default width (rlv_igc.campaign.Dispersion); paper: the "
                        "paper's uncertainty classes only (inertia +-30 %%, disturbance amplitude); none: nominal truth")
    p.add_argument("--guidance", choices=("online", "offline"), default="online",
                   help="online: Steps 1-3, a re-solve every second (default); offline: the baseline, the off-line "
                        "Step-1 plan tracked by the same controller and allocator, no re-solve (same draws)")
    p.add_argument("--baseline", action="store_const", const="offline", dest="guidance",
                   help="same as --guidance offline")
    p.add_argument("--path-margin", type=float, default=None, metavar="F",
                   help="planning margin: the guidance plans against its heat-rate, dynamic-pressure and "
                        "load-factor limits lowered by this fraction, 0 <= F < 1 (default 0.02, "
                        "rlv_igc.simulation.PATH_MARGIN); the truth's limits and the stop test are unchanged")
    _estimator_argument(p)


def _campaign_run(args):
    import os
    import signal
    import sys

    from rlv_igc.campaign import CampaignSpec, Dispersion, progress_bar, run_campaign

    def _term(signum, frame):       # SIGTERM: unwind (close the cluster), finished rows are already stored
        raise KeyboardInterrupt(f"signal {signum}")

    signal.signal(signal.SIGTERM, _term)
    workers = args.workers or max(1, len(os.sched_getaffinity(0)))
    vkw = {} if args.vehicle is None else {"vehicle": str(Path(args.vehicle).resolve())}
    if vkw:
        _vehicle(args)                      # a bad vehicle file is a user error before any cluster starts
    mkw = {} if args.path_margin is None else {"path_margin": args.path_margin}
    if args.effectors is not None:
        mkw["effectors"] = args.effectors
    if args.jets is not None:
        mkw["jets"] = args.jets
    if args.failure_time is not None:
        mkw["failure_time"] = args.failure_time
    spec = CampaignSpec(args.runs, seed=args.seed, case=args.case, t_final=args.t_final,
                        dispersion={"full": Dispersion, "paper": Dispersion.paper, "none": Dispersion.none}[args.dispersion](),
                        guidance=args.guidance, failures=args.failures, estimator=args.estimator == "on",
                        navigation_error=args.navigation_error == "on", terminal=args.terminal,
                        path_protection=args.path_protection == "on", **_density_keyword(args),
                        resolver=args.resolver, **vkw, **mkw)
    bar = progress_bar(sys.stderr)

    def log(message):
        bar.end_line()
        print(message, file=sys.stderr, flush=True)

    try:
        store = run_campaign(spec, args.out_dir, workers=workers, scheduler=args.scheduler, progress=bar, log=log)
    finally:
        bar.end_line()                      # an error's one line starts a line of its own
    rows = [r for r in store.rows() if r["index"] < spec.runs]
    ok = sum(bool(r.get("meets_taem_tolerance")) for r in rows)
    errors = sum(r.get("error") is not None for r in rows)
    print(f"campaign: {len(rows)}/{spec.runs} runs stored in {store.path}; {ok} meet (35), {errors} raised")
    return 0 if len(rows) == spec.runs else 1
