"""tools/build_book.py: which pages it executes ahead of jupyter-book, in what order.

The build itself (notebooks two at a time into jupyter-book's cache, then
``jupyter-book build``, which must execute none itself) is the ``built_book``
fixture of ``tests/conftest.py``, checked by ``tests/test_book.py`` (slow).
"""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("build_book", ROOT / "tools" / "build_book.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_executable_page_of_the_toc_is_executed_ahead():
    tool = _tool()
    pages = tool.toc_notebooks(ROOT / "book" / "_toc.yml")
    toc_text = (ROOT / "book" / "_toc.yml").read_text()
    ipynb = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "notebooks").glob("*.ipynb")
                   if f"file: notebooks/{p.stem}\n" in toc_text)
    assert sorted(p for p in pages if p.endswith(".ipynb")) == ipynb
    assert "book/users_guide.md" in pages            # a MyST-NB text notebook
    assert "book/errata.md" not in pages and "book/intro.md" not in pages   # plain pages
    # the order hint names only pages that exist (a renamed notebook would start last)
    assert set(tool.LAST_SECONDS) <= set(pages)


def test_notebooks_are_read_as_myst_nb_reads_them():
    tool = _tool()
    nb = tool.read_notebook(ROOT / "book" / "users_guide.md")
    assert nb.metadata["kernelspec"]["name"] == "python3"
    assert any(c.cell_type == "code" for c in nb.cells)
    assert "source_map" in nb.metadata           # as myst-nb's own reader adds it


def test_bad_jobs_is_refused():
    with pytest.raises(SystemExit):
        _tool().main(["--jobs", "0"])
