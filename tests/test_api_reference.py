"""The API reference pages (book/api/) are generated from the docstrings and are current.

``tools/render_api_pages.py`` writes one page per subpackage from its
``__all__``; the book builds them with Sphinx autodoc and napoleon under
``-W -n`` (``tests/test_book.py``). These checks need no build.
"""

import importlib
import json
import re
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(ROOT / "book" / "_ext"))

import render_api_pages as api  # noqa: E402
import rlv_igc_refs  # noqa: E402

SUBPACKAGES = ("vehicle", "dynamics", "gpm", "guidance", "navigation", "control", "allocation",
               "theory", "simulation", "campaign", "figures")


def test_the_pages_are_current():
    stale = [p.name for p, text in api.render_all().items()
             if not p.exists() or p.read_text(encoding="utf-8") != text]
    assert not stale, f"stale API pages {stale}: run python tools/render_api_pages.py"


def test_every_subpackage_has_a_page_in_the_reference_part():
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    ref = [p for p in toc["parts"] if p["caption"] == "Reference"]
    assert ref, "book/_toc.yml has no Reference part"
    files = [c["file"] for c in ref[0]["chapters"]]
    for sub in SUBPACKAGES + ("rlv_igc",):
        assert f"book/api/{sub}" in files, f"no reference page for {sub}"


@pytest.mark.parametrize("sub", [s for s in SUBPACKAGES if s != "figures"] + ["errors", "paper"])
def test_each_page_documents_all_of_the_public_api(sub):
    mod = importlib.import_module(f"rlv_igc.{sub}")
    page = (ROOT / "book" / "api" / f"{sub if sub not in ('errors', 'paper') else 'rlv_igc'}.md")
    text = page.read_text(encoding="utf-8")
    block = text.split(f".. automodule:: rlv_igc.{sub}\n", 1)[1].split("```", 1)[0]
    documented = set(re.findall(r"^\s*\.\. (?:auto(?:class|function|exception)|py:data):: (\w+)",
                                block, flags=re.M))
    missing = set(mod.__all__) - documented
    assert not missing, f"{page.name} does not document {sorted(missing)}"


def test_the_figure_modules_are_documented():
    text = (ROOT / "book" / "api" / "figures.md").read_text(encoding="utf-8")
    for name in ("model", "guidance", "theory", "control", "linear", "allocation", "campaign",
                 "closed_loop", "architecture"):
        assert f".. automodule:: rlv_igc.figures.{name}\n" in text


def test_a_constant_carries_the_comment_of_its_definition():
    # rlv_igc.paper.REPORTED has a #: comment in rlv_igc/paper.py
    doc = " ".join(api._attr_doc("rlv_igc.paper", "REPORTED"))
    assert "Table 1" in doc and ("1,818" in doc or "1818" in doc), doc


def test_the_resolver_imports_what_it_links_and_refuses_what_does_not_exist():
    obj, mod = rlv_igc_refs._lookup("rlv_igc.dynamics.rigid_body.euler_rhs")
    from rlv_igc.dynamics import euler_rhs

    assert obj is euler_rhs and mod == "rlv_igc.dynamics.rigid_body"
    missing = rlv_igc_refs._MISSING
    assert rlv_igc_refs._lookup("rlv_igc.dynamics.rigid_body.no_such_function")[0] is missing
    assert rlv_igc_refs._lookup("rlv_igc.no_such_module.x")[0] is rlv_igc_refs._MISSING
    # public names tried first: the subpackage's, then the package's
    assert rlv_igc_refs._public_names("rlv_igc.dynamics.rigid_body.euler_rhs",
                                      "rlv_igc.dynamics.rigid_body", "euler_rhs")[:2] == [
        "rlv_igc.dynamics.rigid_body.euler_rhs", "rlv_igc.dynamics.euler_rhs"]
    # an instance attribute set in the class's code, and one that is not
    assert rlv_igc_refs._instance_attribute("rlv_igc.guidance.OnlineGuidance.taem")[0] is None
    assert rlv_igc_refs._instance_attribute(
        "rlv_igc.guidance.OnlineGuidance.no_such_attribute")[0] is rlv_igc_refs._MISSING


def test_the_config_loads_the_reference_extensions():
    cfg = yaml.safe_load((ROOT / "book" / "_config.yml").read_text())
    ext = cfg["sphinx"]["extra_extensions"]
    assert {"sphinx.ext.autodoc", "sphinx.ext.autosummary", "sphinx.ext.napoleon"} <= set(ext)
    assert "rlv_igc_refs" in json.dumps(cfg["sphinx"]["local_extensions"])
