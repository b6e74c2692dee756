"""Build the book from scratch with its notebooks executed two at a time, then jupyter-book.

Usage (from the repository root)::

    python tools/build_book.py                          # -> _build/html
    python tools/build_book.py --path-output DIR --jobs 2 [-W -n --keep-going]

``jupyter-book build . --config book/_config.yml --toc book/_toc.yml`` builds
the same book, executing its notebooks one after the other (jupyter-cache in
``execute_notebooks: cache`` mode runs them in sequence, while Sphinx reads
the pages). This tool fills the same cache first, ``--jobs`` notebooks at a
time, with the same executor and the same settings as myst-nb's cache mode
(:func:`jupyter_cache.executors.utils.single_nb_execution` in the notebook's
folder, ``execute.timeout`` of ``book/_config.yml``, errors not allowed), then
runs ``jupyter-book build``, which finds every notebook in its cache and
executes none. The output is the same book: each page from a fresh execution
of the current code, with an empty cache (``rm -rf DIR/_build`` for a full
execution, as with jupyter-book itself).

A notebook that fails stops the tool before the build, with its traceback. The
tool then checks that jupyter-book executed no notebook itself (a cache miss
would mean the two read a notebook differently; the book would still be
right, only built at the old speed) and prints each notebook's execution time.
The first that tools lists is the one that runs longest, so the two jobs end
together.
"""

import argparse
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import nbformat
import yaml

ROOT = Path(__file__).resolve().parents[1]

#: Execution seconds of each notebook at the last measurement (2-core AMD EPYC,
#: 2026-12-24, one at a time): only the order in which they start, longest first.
#: A notebook not listed starts last.
LAST_SECONDS = {"notebooks/results.ipynb": 138, "notebooks/linear_analysis.ipynb": 74,
                "notebooks/robust_campaign.ipynb": 71, "notebooks/theory.ipynb": 65,
                "notebooks/attitude_control.ipynb": 61, "book/users_guide.md": 51,
                "notebooks/campaign.ipynb": 17, "notebooks/allocation.ipynb": 9,
                "notebooks/guidance.ipynb": 9, "notebooks/vehicle_model.ipynb": 5}


def toc_notebooks(toc_path):
    """The executable pages of the table of contents, as paths relative to the root."""
    from myst_nb.core.read import is_myst_markdown_notebook

    toc = yaml.safe_load(Path(toc_path).read_text())
    files = [toc["root"]]
    for part in toc.get("parts", [{"chapters": toc.get("chapters", [])}]):
        for ch in part["chapters"]:
            files.append(ch["file"])
            files += [s["file"] for s in ch.get("sections", [])]
    out = []
    for f in files:
        if (ROOT / (f + ".ipynb")).is_file():
            out.append(f + ".ipynb")
        elif (ROOT / (f + ".md")).is_file() and is_myst_markdown_notebook(
                (ROOT / (f + ".md")).read_text("utf8")):
            out.append(f + ".md")
    return out


def read_notebook(path):
    """The notebook as myst-nb reads it (``.ipynb``: nbformat; ``.md``: MyST-NB text notebook)."""
    from myst_nb.core.read import read_myst_markdown_notebook

    text = Path(path).read_text("utf8")
    if str(path).endswith(".md"):
        return read_myst_markdown_notebook(text, add_source_map=True, path=str(path))
    return nbformat.reads(text, as_version=nbformat.NO_CONVERT)


def _execute(path, timeout):
    """Worker: execute one notebook in its folder as myst-nb's cache mode does."""
    from jupyter_cache.executors.utils import single_nb_execution

    os.environ.pop("MPLBACKEND", None)   # else the kernel stores no figure images
    nb = read_notebook(path)
    res = single_nb_execution(nb, cwd=str(Path(path).parent), timeout=timeout,
                              allow_errors=False, meta_override=True)
    err = None if res.err is None else f"{res.err.__class__.__name__}\n{res.exc_string}"
    return path, nbformat.writes(nb), res.time, err


def fill_cache(cache_path, notebooks, jobs, timeout):
    """Execute the notebooks not yet in the jupyter-cache at ``cache_path``, ``jobs`` at a time.

    Returns ``{notebook: seconds}`` of those executed; raises SystemExit on a failure.
    """
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    cache = get_cache(str(cache_path))
    todo = []
    for nb in notebooks:
        try:
            cache.match_cache_notebook(read_notebook(ROOT / nb))
        except KeyError:
            todo.append(nb)
    todo.sort(key=lambda nb: -LAST_SECONDS.get(nb, 0))
    seconds, failed = {}, []
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(_execute, str(ROOT / nb), timeout) for nb in todo]
        for fut in as_completed(futures):
            path, text, t, err = fut.result()
            name = str(Path(path).relative_to(ROOT))
            if err is not None:
                failed.append((name, err))
                print(f"build_book: {name} FAILED after {t:.1f} s", flush=True)
                continue
            cache.cache_notebook_bundle(
                CacheBundleIn(nbformat.reads(text, as_version=4), path,
                              data={"execution_seconds": t}),
                check_validity=False, overwrite=True)
            seconds[name] = t
            print(f"build_book: {name} executed in {t:.1f} s", flush=True)
    if failed:
        for name, err in failed:
            print(f"--- {name}\n{err}", file=sys.stderr)
        raise SystemExit(f"build_book: {len(failed)} notebook(s) failed: "
                         f"{[n for n, _ in failed]}; the book was not built")
    return seconds


def timeout_of(config_path):
    """``execute.timeout`` of the book's configuration, s (jupyter-book's default 30)."""
    cfg = yaml.safe_load(Path(config_path).read_text())
    return int(cfg.get("execute", {}).get("timeout", 30))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--path-output", type=Path, default=ROOT,
                    help="output folder (the book goes to PATH/_build/html; default the root)")
    ap.add_argument("--config", default="book/_config.yml")
    ap.add_argument("--toc", default="book/_toc.yml")
    ap.add_argument("--jobs", type=int, default=2, help="notebooks executed at once (default 2)")
    a, extra = ap.parse_known_args(argv)
    if a.jobs < 1:
        ap.error(f"--jobs must be at least 1; found {a.jobs}")
    t0 = time.perf_counter()
    notebooks = toc_notebooks(ROOT / a.toc)
    cache_path = a.path_output / "_build" / ".jupyter_cache"
    seconds = fill_cache(cache_path, notebooks, a.jobs, timeout_of(ROOT / a.config))
    t1 = time.perf_counter()
    jb = Path(sys.executable).with_name("jupyter-book")
    cmd = [str(jb) if jb.exists() else "jupyter-book", "build", str(ROOT), "--config", a.config,
           "--toc", a.toc, "--path-output", str(a.path_output), *extra]
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    sys.stdout.write(res.stdout[-3000:])
    sys.stderr.write(res.stderr[-6000:])
    t2 = time.perf_counter()
    executed_by_jb = re.findall(r"Executing notebook using", res.stdout + res.stderr)
    print(f"build_book: {len(seconds)} notebook(s) executed, {a.jobs} at a time, in "
          f"{t1 - t0:.1f} s (their sum {sum(seconds.values()):.1f} s); jupyter-book "
          f"{t2 - t1:.1f} s; total {t2 - t0:.1f} s")
    # a cache miss: the book is still right (jupyter-book executed it), only built slower
    print(f"build_book: jupyter-book executed {len(executed_by_jb)} notebook(s) itself"
          + (" (not found in the cache: read differently?)" if executed_by_jb else ""))
    return res.returncode


if __name__ == "__main__":
    sys.exit(main())
