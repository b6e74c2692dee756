"""The browser checks of the book (tests/browser.py) fail on broken pages.

A small book is built in tmp_path with the real jupyter-book 1.x and the
book's bundled MathJax: one good page, and one page per defect the checks
must catch -- display math inside a paragraph (the old form of the theory
page's Theorem 1 section), a missing image, a TeX error, a dead anchor, a
dead file, links that do not land on what they name, a notebook page whose
first visible cell is an import, a code line cut off at 1280 px, figures
without a numbered caption (a bare image, a figure directive without a
caption, a notebook cell's image output) and a numbered figure that the text
never cites. The checks of the real book (tests/test_book.py) are these same
functions.
"""

import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.browser import (Chromium, holds_item, internal_link_target, link_problems, named_items,
                           render_problems, shown_text_pt)

ROOT = Path(__file__).resolve().parents[1]

PAGES = {
    "good": r"""
        # A good page

        Inline math $\lambda_{\max}(P)$ and a display in its own paragraph:

        $$\dot V\le-cV^{a},\qquad c=\frac{p\,\lambda_{\min}(Q)}{\lambda_{\max}(P)} .$$

        The next sentence is text. A price in code is fine: `$HOME`.
        {numref}`fig-dot` is a numbered, captioned figure.

        ```{figure} dot.png
        :name: fig-dot

        **A dot.** A captioned figure.
        ```

        (fig2a)=
        ## Fig. 2(a): update times

        The paper's Fig. 2(a) is here.

        ## Table 1 and Fig. 4

        Paper's Fig. 4: (a) heat rate, (b) dynamic pressure, (d) the control moments.
        """,
    # the old theory page: $$ ... $$ at the end of a paragraph, text after it
    "raw_math": r"""
        # Raw display math

        With $\|z_1\|\le\|Z\|$:
        $$\dot V\le-cV^{a},\qquad c=\frac{p\,\lambda_{\min}(Q)}{\lambda_{\max}(P)} .$$
        (47) with $\theta_{1,2}=0$ is valid but smaller; $\lambda_{\min}(P)$.
        """,
    "missing_image": """
        # Missing image

        <img src="nowhere.png" alt="gone">
        """,
    "tex_error": r"""
        # TeX error

        Here $x^1^2$ and $\nosuchmacro{x}$ are broken.
        """,
    # a bare image, and a figure directive without a caption (Sphinx does not number it)
    "uncaptioned_figure": """
        # Figures without a numbered caption

        ![a dot](dot.png)

        ```{figure} dot.png
        :name: fig-no-caption
        ```
        """,
    # numbered and captioned, but the text never cites it
    "uncited_figure": """
        # A figure that the text does not cite

        ```{figure} dot.png
        :name: fig-uncited

        **A dot** that nobody refers to.
        ```
        """,
    # numbered, captioned and cited, but drawn 20 in wide at 100 dpi: shown at the
    # column's width its 9-pt text reads at less than 7 pt
    "small_text_figure": """
        # A figure too wide for the page

        {numref}`fig-wide` is too wide.

        ```{figure} wide.png
        :name: fig-wide

        **A wide figure** with text too small to read.
        ```
        """,
    "dead_links": """
        # Dead links

        <a href="good.html#no-such-section">a dead anchor</a> and
        <a href="no_such_page.html">a dead file</a>.
        """,
    "wrong_claims": """
        # Links that do not hold what they name

        A link {ref}`Fig. 2(b) <fig2a>` to the Fig. 2(a) section, and a link
        [Fig. 5](good.md) to a page without Fig. 5.

        | paper item | where |
        |---|---|
        | Fig. 7 | {doc}`good` |
        | Fig. 4(d) | {doc}`good` |
        | Table 1 | {doc}`good` |
        """,
}


#: Notebook pages (code cells): name -> list of (source, tags). The good one has an
#: 88-character line (the longest tests/test_notebooks_style.py allows) and its
#: import hidden; the broken ones open with a visible import, or hold a line
#: too wide for the page.
NOTEBOOKS = {
    "good_notebook": [("import math", ["hide-input"]),
                      ("x = math.pi  # " + "an 88-character line, the longest allowed ".ljust(73, "."),
                       [])],
    "import_first": [("import numpy as np\nx = np.arange(3)", []), ("y = 2 * x", [])],
    "wide_code": [("import math", ["hide-input"]),
                  ("print(" + ", ".join(f"math.sqrt({k})" for k in range(12)) + ")", [])],
}


def _notebook(cells, outputs=None):
    """A notebook page; ``outputs``: cell index -> stored outputs (the book does not execute)."""
    import nbformat

    nb = nbformat.v4.new_notebook(metadata={
        "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
        "language_info": {"name": "python"}})
    nb.cells = [nbformat.v4.new_markdown_cell("# A notebook page")] + [
        nbformat.v4.new_code_cell(src, metadata={"tags": tags},
                                  outputs=(outputs or {}).get(i, []))
        for i, (src, tags) in enumerate(cells)]
    return nbformat.writes(nb)


def _image_output(png):
    """A cell's figure as a bare output (``display_data`` with ``image/png``)."""
    import base64

    import nbformat

    return nbformat.v4.new_output("display_data", data={
        "image/png": base64.b64encode(png).decode(), "text/plain": "<Figure>"})


def _chromium():
    from tests.test_book import _chromium as find   # one rule: skip locally, fail on CI

    return find()


@pytest.fixture(scope="module")
def small_book(tmp_path_factory):
    """The small book, built (without -W: the broken pages warn) to HTML; returns the HTML dir."""
    src = tmp_path_factory.mktemp("small_book_src")
    for name, text in PAGES.items():
        (src / f"{name}.md").write_text(textwrap.dedent(text).lstrip())
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(1, 1))
    fig.gca().plot([0, 1], [0, 1])
    fig.savefig(src / "dot.png", dpi=100)       # shown at its 100 px: 9-pt text reads 9.4 pt
    plt.close(fig)
    fig = plt.figure(figsize=(20, 2))
    fig.gca().plot([0, 1], [0, 1])
    fig.savefig(src / "wide.png", dpi=100)      # 2,000 px, shown at the column's width
    plt.close(fig)
    for name, cells in NOTEBOOKS.items():
        (src / f"{name}.ipynb").write_text(_notebook(cells))
    # a notebook whose figure is a bare cell output, as the chapters had before issue 22
    (src / "bare_output.ipynb").write_text(_notebook(
        [("import math", ["hide-input"]), ("x = math.pi", [])],
        outputs={1: [_image_output((src / "dot.png").read_bytes())]}))
    shutil.copytree(ROOT / "book" / "_static" / "mathjax", src / "_static" / "mathjax")
    shutil.copy(ROOT / "book" / "_static" / "rlv_igc.css", src / "_static")  # the book's code font
    (src / "_config.yml").write_text(textwrap.dedent("""
        title: small
        execute: {execute_notebooks: "off"}
        sphinx:
          config:
            html_static_path: ["_static"]
            html_css_files: ["rlv_igc.css"]
            mathjax_path: "mathjax/tex-svg-full.js"
        """))
    (src / "_toc.yml").write_text("format: jb-book\nroot: good\nchapters:\n"
                                 + "".join(f"  - file: {n}\n"
                                           for n in [*PAGES, *NOTEBOOKS, "bare_output"]
                                           if n != "good"))
    jb = Path(sys.executable).with_name("jupyter-book")
    res = subprocess.run([str(jb), "build", str(src), "--path-output", str(src / "out")],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return src / "out" / "_build" / "html"


@pytest.fixture(scope="module")
def browser(small_book, tmp_path_factory):
    with Chromium(_chromium(), tmp_path_factory.mktemp("profile")) as c:
        yield c


def _check(browser, html, page):
    return browser.check((html / f"{page}.html").as_uri())


@pytest.mark.slow
def test_the_good_page_passes_every_check(browser, small_book):
    f = _check(browser, small_book, "good")
    assert f["mathjax"] and f["n_math"] >= 2
    assert render_problems(f) == []
    page = small_book / "good.html"
    assert link_problems(browser, small_book, {page: f["links"]}) == []


@pytest.mark.slow
def test_the_good_notebook_page_passes_every_check(browser, small_book):
    # an 88-character line fits a 1280-px window in the book's code font; the
    # hidden import is not the first cell the reader sees
    f = _check(browser, small_book, "good_notebook")
    assert render_problems(f) == [], render_problems(f)
    assert f["first_cell"].startswith("x = math.pi"), f["first_cell"]
    assert browser.window[0] == 1280


@pytest.mark.slow
def test_a_page_that_opens_with_an_import_is_caught(browser, small_book):
    problems = render_problems(_check(browser, small_book, "import_first"))
    assert problems == ["the first visible code cell is plumbing (an import): import numpy as np"], problems


@pytest.mark.slow
def test_a_code_line_cut_off_at_1280_px_is_caught(browser, small_book):
    problems = render_problems(_check(browser, small_book, "wide_code"))
    assert len(problems) == 1 and problems[0].startswith("code cut off at the right edge"), problems
    assert "print(math.sqrt(0), math.sqrt(1)" in problems[0]


@pytest.mark.slow
def test_the_good_page_counts_its_figure(browser, small_book):
    f = _check(browser, small_book, "good")
    assert f["figures"]["images"] == f["figures"]["numbered"] == 1, f["figures"]


@pytest.mark.slow
def test_figures_without_a_numbered_caption_are_caught(browser, small_book):
    f = _check(browser, small_book, "uncaptioned_figure")
    problems = render_problems(f)
    # the image's src is the copy in _images/
    assert len(problems) == 2 and all(p.startswith("figure without a numbered caption: ")
                                      and p.endswith("dot.png") for p in problems), problems
    assert f["figures"]["images"] == 2 and f["figures"]["numbered"] == 0


@pytest.mark.slow
def test_a_figure_whose_text_is_too_small_as_shown_is_caught(browser, small_book):
    f = _check(browser, small_book, "small_text_figure")
    problems = render_problems(f)
    assert len(problems) == 1 and problems[0].startswith("figure text too small as shown: its 9-pt"), \
        problems
    (size,) = f["figures"]["sizes"]
    assert size["natural"] == 2000 and abs(size["dpi"] - 100) < 0.1 and size["shown"] < 1000, size
    assert shown_text_pt(size) < 7.0 and problems[0].endswith("wide.png")
    # the good page's figure, shown at its natural size, reads at 9 * 100 / 96 pt
    (good,) = _check(browser, small_book, "good")["figures"]["sizes"]
    assert abs(shown_text_pt(good) - 9.375) < 0.1, good


@pytest.mark.slow
def test_a_figure_as_a_bare_cell_output_is_caught(browser, small_book):
    problems = render_problems(_check(browser, small_book, "bare_output"))
    assert len(problems) == 1 and problems[0].startswith("figure without a numbered caption: "), problems


@pytest.mark.slow
def test_a_figure_the_text_does_not_cite_is_caught(browser, small_book):
    f = _check(browser, small_book, "uncited_figure")
    problems = render_problems(f)
    assert len(problems) == 1, problems
    assert re.fullmatch(r"figure not referred to by its number in the text: "
                        r"Fig\. [\d.]+ \(#fig-uncited\)", problems[0]), problems
    assert f["figures"]["images"] == f["figures"]["numbered"] == 1


@pytest.mark.slow
def test_display_math_inside_a_paragraph_is_caught(browser, small_book):
    # MyST leaves "$$...$$" inside a paragraph as text: MathJax pairs the
    # wrong delimiters and the raw TeX of the following sentence shows.
    problems = render_problems(_check(browser, small_book, "raw_math"))
    assert any("unrendered TeX" in p and ("\\theta" in p or "\\lambda" in p or "$" in p) for p in problems), problems


@pytest.mark.slow
def test_a_missing_image_is_caught(browser, small_book):
    problems = render_problems(_check(browser, small_book, "missing_image"))
    assert any(p.startswith("image did not load: nowhere.png") for p in problems), problems


@pytest.mark.slow
def test_a_tex_error_is_caught(browser, small_book):
    problems = render_problems(_check(browser, small_book, "tex_error"))
    assert any(p.startswith("MathJax error") for p in problems), problems


@pytest.mark.slow
def test_a_dead_anchor_and_a_dead_file_are_caught(browser, small_book):
    page = small_book / "dead_links.html"
    f = _check(browser, small_book, "dead_links")
    problems = link_problems(browser, small_book, {page: f["links"]})
    assert any("no element with id 'no-such-section'" in p for p in problems), problems
    assert any("no_such_page.html: no file" in p for p in problems), problems


@pytest.mark.slow
def test_links_that_do_not_hold_what_they_name_are_caught(browser, small_book):
    page = small_book / "wrong_claims.html"
    f = _check(browser, small_book, "wrong_claims")
    problems = link_problems(browser, small_book, {page: f["links"]})
    text = "\n".join(problems)
    assert "'Fig. 2(b)' -> good.html#fig2a: the target does not name Fig. 2(b)" in text
    assert "'Fig. 5' -> good.html: the target does not name Fig. 5" in text
    assert "the target does not name Fig. 7" in text                # claimed by the table row
    assert "Fig. 4(d)" not in text and "Table 1" not in text        # these rows hold what they claim


# ------------------------------------------------------------ the naming rule (no browser)

@pytest.mark.parametrize("text, items", [
    ("Fig. 2(a), 2(b)", [("Fig.", 2, "a"), ("Fig.", 2, "b")]),
    ("Fig. 2a, 2b", [("Fig.", 2, "a"), ("Fig.", 2, "b")]),
    ("Fig. 1 a diagram", [("Fig.", 1, None)]),
    ("Figs. 4(a)–(c) and 5", [("Fig.", 4, "a"), ("Fig.", 4, "b"), ("Fig.", 4, "c"), ("Fig.", 5, None)]),
    ("Table 1; Lemma 2; eq. (34); Sect. 4",
     [("Table", 1, None), ("Lemma", 2, None), ("eq.", 34, None), ("Sect.", 4, None)]),
    ("no item here", []),
])
def test_named_items(text, items):
    assert named_items(text) == items


def test_holds_item_reads_panel_lists_after_the_figure():
    caption = "Paper's Fig. 4: (a) heat rate, (b) dynamic pressure, (c) load factor, and (d) the moments."
    assert holds_item(caption, ("Fig.", 4, "d"))
    assert holds_item(caption, ("Fig.", 4, None))
    assert not holds_item(caption, ("Fig.", 4, "e"))
    assert not holds_item(caption, ("Fig.", 2, "a"))
    assert holds_item("Paper's Fig. 2 (a), (b): update time", ("Fig.", 2, "b"))


def test_internal_link_target(tmp_path):
    page = tmp_path / "book" / "status.html"
    assert internal_link_target(tmp_path, page, "https://doi.org/x") is None
    assert internal_link_target(tmp_path, page, "../notebooks/results.html#fig-2") == (
        (tmp_path / "notebooks" / "results.html").resolve(), "fig-2")
    assert internal_link_target(tmp_path, page, "#top") == (page.resolve(), "top")
