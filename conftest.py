"""Root conftest: headless plotting, and slow marks on long notebooks."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

# The notebooks' jupytext sources (notebooks/src/*.py) are scripts, not test
# modules: --doctest-modules must not import (and so run) them.
collect_ignore_glob = ["notebooks/src/*", "tools/*"]

# Notebooks that take more than ~20 s carry the 'slow' mark, so that
# ``python -m pytest -m "not slow"`` gives a quick run.
SLOW_NOTEBOOKS = {"theory.ipynb", "guidance.ipynb", "attitude_control.ipynb", "results.ipynb",
                  "allocation.ipynb",
                  "linear_analysis.ipynb", "robust_campaign.ipynb"}


def pytest_collection_modifyitems(config, items):
    import pytest

    for item in items:
        if item.fspath.basename in SLOW_NOTEBOOKS:
            item.add_marker(pytest.mark.slow)
