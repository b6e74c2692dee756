"""Every number in a data file carries a source or the word surrogate with a reason."""

import ast
import json
import tomllib
from pathlib import Path

import pytest

import rlv_igc.paper as paper

DATA = Path(paper.__file__).parent / "data"


def _leaves(node, path=""):
    """Yield (dotted path, table) for every {value, ...} table and flag bare numbers."""
    if isinstance(node, dict):
        if "value" in node:
            yield path, node
            return
        for k, v in node.items():
            yield from _leaves(v, f"{path}.{k}" if path else k)
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path, None          # a bare number: no room for a source
    elif isinstance(node, list) and any(isinstance(x, (int, float)) for x in node):
        yield path, None


def _ok_source(src):
    src = str(src).strip()
    if src.lower().startswith("surrogate"):
        reason = src[len("surrogate"):].lstrip(" :")
        return len(reason) >= 10
    return len(src) >= 10


@pytest.mark.parametrize("toml_file", sorted(DATA.glob("*.toml")), ids=lambda p: p.name)
def test_every_toml_number_has_source_and_unit(toml_file):
    raw = tomllib.loads(toml_file.read_text())
    n = 0
    for path, tab in _leaves(raw):
        assert tab is not None, f"{toml_file.name}: {path} is a bare number without unit and source"
        assert "unit" in tab, f"{toml_file.name}: {path} lacks a unit"
        assert _ok_source(tab.get("source", "")), f"{toml_file.name}: {path} lacks a source or surrogate reason"
        n += 1
    assert n >= 40


@pytest.mark.parametrize("json_file", sorted(DATA.glob("*.json")), ids=lambda p: p.name)
def test_every_json_table_has_source(json_file):
    raw = json.loads(json_file.read_text())
    assert _ok_source(raw.get("source", "")), f"{json_file.name} lacks a source"


def test_provenance_checker_catches_a_bare_number():
    bad = tomllib.loads('[a]\nx = 3.0\n[b.y]\nvalue = 1.0\nunit = "ft"\nsource = "surrogate"\n')
    found = {p: t for p, t in _leaves(bad)}
    assert found["a.x"] is None
    assert not _ok_source(found["b.y"]["source"])


def test_paper_constants_cite_the_paper():
    """Each constant of rlv_igc.paper has a comment citing the paper's section."""
    src = Path(paper.__file__).read_text()
    lines = src.splitlines()
    tree = ast.parse(src)
    for node in tree.body:
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
            name = node.targets[0].id
            if name.isupper() and name in paper.__all__:
                above = "\n".join(lines[max(0, node.lineno - 5):node.lineno - 1])
                assert "Sect." in above, f"paper.{name} lacks a 'Sect.' citation in the comment above it"
