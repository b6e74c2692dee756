"""Shared test settings: a headless matplotlib and a recorded seed."""

import os

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

SEED = 20261213  # recorded seed of every random test draw


def quiet(f, *args, **kw):
    """``f(*args, **kw)`` with warnings silenced (solver chatter the test does not assert on)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*args, **kw)


@pytest.fixture
def rng():
    """A numpy Generator seeded with the project's recorded SEED."""
    return np.random.default_rng(SEED)


@pytest.fixture(scope="session")
def built_book(tmp_path_factory):
    """The book built from scratch by the real jupyter-book 1.x, executing every notebook.

    The build runs as the README says (``tools/build_book.py``: the notebooks
    executed two at a time into jupyter-book's own cache, then ``jupyter-book
    build`` with ``-W``, a warning fails it), in a fresh output folder, so the
    cache starts empty and every notebook is executed by the current code.
    jupyter-book must find every notebook in that cache (it executes none
    itself: the two read each notebook alike). Used by ``tests/test_book.py``
    and ``tests/test_publish.py``; returns the ``_build/html`` folder.
    """
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    out = tmp_path_factory.mktemp("book")
    cmd = [sys.executable, str(root / "tools" / "build_book.py"), "--path-output", str(out),
           "-W", "-n", "--keep-going"]
    # Without MPLBACKEND (the suite sets it to Agg) each kernel selects the
    # inline backend; with Agg the executed notebooks would hold no figure images.
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    res = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=3600, env=env)
    assert res.returncode == 0, f"the book build failed:\n{res.stdout[-4000:]}\n{res.stderr[-4000:]}"
    assert (out / "_build" / ".jupyter_cache").is_dir(), "the build did not execute the notebooks (cache mode)"
    assert "jupyter-book executed 0 notebook(s) itself" in res.stdout, res.stdout[-2000:]
    return out / "_build" / "html"


@pytest.fixture()
def tree(tmp_path):
    """A copy of the package source (no data, no caches) to break on purpose (layers, Fig. 1)."""
    import shutil

    from rlv_igc.layers import PACKAGE_ROOT

    dst = tmp_path / "rlv_igc"
    shutil.copytree(PACKAGE_ROOT, dst, ignore=shutil.ignore_patterns("__pycache__", "data"))
    return dst
