"""The campaign's result store: one Parquet row per run, written as runs finish, safe to kill.

Layout of ``DIR``::

    DIR/campaign.json          the campaign's settings (seed, case, dispersion, ...)
    DIR/runs/run-000042.parquet  one finished run (one row), written atomically
    DIR/runs/batch-*.parquet     many runs, folded together by :meth:`ResultStore.compact`

Each file appears whole or not at all (written to a temporary name in the
same folder, then :func:`os.replace`): a campaign killed at any instant
leaves a readable store, and a resumed campaign flies only the indices it
does not hold. :meth:`ResultStore.compact` folds the per-run files into one
batch file (written first, the per-run files removed after; a kill in
between leaves duplicates on disk that :meth:`ResultStore.read` drops, and
the next compaction removes). Reading needs only pyarrow
(``pyarrow.parquet.read_table(DIR/runs)`` reads the folder too).

A row is the run's ``summary.json`` dict flattened with dots
(``terminal_error.at_stop.h_ft``), plus ``index``, ``campaign_seed``,
``run_seed``, the draws as ``draw.<name>``, ``worker`` and ``error``
(None, or the traceback of a run that raised).
"""

import json
import os
import uuid
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

__all__ = ["ResultStore", "flatten"]


def flatten(d, prefix=""):
    """Flatten nested dicts with dotted keys.

    Examples
    --------
    >>> flatten({"a": 1, "b": {"c": 2.0, "d": {"e": None}}})
    {'a': 1, 'b.c': 2.0, 'b.d.e': None}
    """
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


class ResultStore:
    """A folder of Parquet files holding one row per finished run.

    Parameters
    ----------
    path : str or Path
        The campaign folder (created if needed).

    Examples
    --------
    >>> import tempfile
    >>> s = ResultStore(tempfile.mkdtemp())
    >>> s.write({"index": 0, "x": 1.5}); s.write({"index": 1, "x": None})
    >>> sorted(s.indices()), s.read().num_rows
    ([0, 1], 2)
    >>> s.compact(); len(list(s.runs.glob("*.parquet")))
    1
    """

    def __init__(self, path):
        self.path = Path(path)
        self.runs = self.path / "runs"
        self.runs.mkdir(parents=True, exist_ok=True)

    # --- settings -------------------------------------------------------------
    @property
    def settings_path(self):
        """``DIR/campaign.json``."""
        return self.path / "campaign.json"

    def settings(self):
        """The stored settings dict, or None."""
        p = self.settings_path
        return json.loads(p.read_text()) if p.exists() else None

    def check_settings(self, settings):
        """Store ``settings`` the first time; afterwards require the same ones (a resume).

        Raises
        ------
        ValueError
            The folder holds a campaign with other settings (``runs`` may differ).
        """
        old = self.settings()
        if old is None:
            self._atomic_text(self.settings_path, json.dumps(settings, indent=2, sort_keys=True) + "\n")
            return
        a = {k: v for k, v in old.items() if k != "runs"}
        b = {k: v for k, v in json.loads(json.dumps(settings)).items() if k != "runs"}
        if a != b:
            diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            raise ValueError(f"{self.path} holds a campaign with other settings (differing: {diff}); "
                             "use another --out or the same settings")
        if settings.get("runs", 0) > old.get("runs", 0):
            self._atomic_text(self.settings_path, json.dumps(settings, indent=2, sort_keys=True) + "\n")

    def _atomic_text(self, path, text):
        tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)

    # --- rows -----------------------------------------------------------------
    def _atomic_table(self, table, name):
        tmp = self.runs / f".{name}.{uuid.uuid4().hex}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, self.runs / name)

    def write(self, row):
        """Write one run's row (a flat dict with an int ``index``) as its own file."""
        index = int(row["index"])
        self._atomic_table(pa.Table.from_pylist([row]), f"run-{index:06d}.parquet")

    def _files(self):
        return sorted(p for p in self.runs.glob("*.parquet"))

    def indices(self):
        """The set of run indices the store holds."""
        out = set()
        for f in self._files():
            out.update(int(i) for i in pq.read_table(f, columns=["index"]).column("index").to_pylist())
        return out

    def read(self):
        """All rows as one ``pyarrow.Table``, one row per index (sorted by index)."""
        files = self._files()
        if not files:
            return pa.table({"index": pa.array([], pa.int64())})
        t = pa.concat_tables([pq.read_table(f) for f in files], promote_options="permissive")
        idx = t.column("index").to_pylist()
        seen, keep = set(), []
        for i, k in enumerate(idx):
            if k not in seen:
                seen.add(k)
                keep.append(i)
        t = t.take(pa.array(keep, pa.int64()))
        return t.take(pc.sort_indices(t, [("index", "ascending")]))

    def rows(self):
        """All rows as a list of dicts (sorted by index)."""
        return self.read().to_pylist()

    def compact(self):
        """Fold every file into one batch file (kill-safe; see the module docstring)."""
        files = self._files()
        if len(files) <= 1:
            return
        table = self.read()
        first, last = table.column("index")[0].as_py(), table.column("index")[-1].as_py()
        self._atomic_table(table, f"batch-{first:06d}-{last:06d}-{uuid.uuid4().hex[:8]}.parquet")
        for f in files:
            f.unlink()

