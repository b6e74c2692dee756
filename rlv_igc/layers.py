"""The package's own structure: its import graph and the ranks of its layers (Fig. 1).

The package is a pipeline (``README.md``, *What is in the package*): the
base modules, then ``vehicle`` and ``gpm``, ``dynamics``, then
``guidance``, ``control`` and ``allocation`` side by side, ``theory``
beside the controller, the ``simulation`` engine, ``campaign``,
``figures``, and ``cli``/``reproduce`` on top. A module may import its own
subpackage and anything of a lower rank, never another unit of its own or
a higher rank.

This module is the one place that walks the source: :func:`import_graph`
reads every ``import`` statement (module level and inside functions) with
:mod:`ast`, without importing anything. ``tests/test_layers.py`` enforces
the ranks with it, and :mod:`rlv_igc.figures.architecture` draws Fig. 1
from it, so a renamed or removed module changes or breaks both. It
imports nothing of the package (rank 0).

Examples
--------
>>> g = import_graph()
>>> "rlv_igc.guidance.ocp" in g["rlv_igc.guidance.online"]
True
>>> layer_violations(g), import_cycles(g)
([], [])
"""

import ast
from pathlib import Path

__all__ = ["PACKAGE_ROOT", "RANK", "modules", "import_graph", "unit", "layer_violations",
           "import_cycles", "defined_names", "reaches"]

#: The directory of the installed ``rlv_igc`` package (what :func:`import_graph` walks by default).
PACKAGE_ROOT = Path(__file__).resolve().parent

#: Rank of each top-level unit of the package (lower = more basic).
RANK = {
    "errors": 0, "layers": 0, "backend": 0.1, "compiler": 0.1, "machine": 0.1, "paper": 0.1, "outputs": 0.1, "metrics": 0.2,
    "vehicle": 1, "gpm": 1,
    "dynamics": 2,
    "guidance": 3, "control": 3, "allocation": 3, "navigation": 3,
    "theory": 4,
    "simulation": 5,
    "campaign": 6,
    "figures": 7,
    "reproduce": 8, "cli": 8.5, "__main__": 9,
}


def modules(root=PACKAGE_ROOT):
    """``{dotted module name: source file}`` of every ``.py`` file under ``root``.

    A package's ``__init__.py`` is named after the package.

    Examples
    --------
    >>> m = modules()
    >>> m["rlv_igc.layers"].name, m["rlv_igc.gpm"].name
    ('layers.py', '__init__.py')
    """
    root = Path(root)
    mods = {}
    for f in sorted(root.rglob("*.py")):
        parts = ("rlv_igc",) + f.relative_to(root).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = f
    return mods


def import_graph(root=PACKAGE_ROOT):
    """``{module: set of rlv_igc modules it imports}`` for the package tree at ``root``.

    Parameters
    ----------
    root : path-like, optional
        A copy of the ``rlv_igc`` source tree (default: this package).

    Returns
    -------
    dict of str -> set of str
        Every module of the tree; an imported name resolves to the
        deepest module that holds it (``from rlv_igc.gpm import solve``
        counts as an import of ``rlv_igc.gpm``). Relative imports are
        resolved; ``import rlv_igc`` alone is not counted.

    Examples
    --------
    >>> sorted(import_graph()["rlv_igc.gpm.refine"])
    ['rlv_igc.errors', 'rlv_igc.gpm.mesh', 'rlv_igc.gpm.nodes']
    """
    mods = modules(root)
    graph = {}
    for name, f in mods.items():
        is_pkg = f.name == "__init__.py"
        deps = set()
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    pkg = name.split(".") if is_pkg else name.split(".")[:-1]
                    pkg = pkg[: len(pkg) - node.level + 1]
                    base = ".".join(pkg + ([base] if base else []))
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                if t and t != name and t != "rlv_igc":
                    deps.add(t)
        graph[name] = deps
    return graph


def unit(module):
    """The top-level unit of a dotted module name (``None`` for ``rlv_igc`` itself).

    Examples
    --------
    >>> unit("rlv_igc.guidance.online"), unit("rlv_igc")
    ('guidance', None)
    """
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def layer_violations(graph):
    """Imports of a unit of the same or a higher rank (other than one's own), as sorted strings.

    Examples
    --------
    >>> layer_violations({"rlv_igc.vehicle.x": {"rlv_igc.figures.model"}})
    ['rlv_igc.vehicle.x -> rlv_igc.figures.model (rank 1 imports rank 7)']
    """
    bad = []
    for a, deps in graph.items():
        ua = unit(a)
        if ua is None:
            continue
        if ua not in RANK:
            bad.append(f"{a}: unit {ua!r} has no rank in rlv_igc/layers.py (RANK)")
            continue
        for b in deps:
            ub = unit(b)
            if ub == ua or ub is None:
                continue
            if RANK.get(ub, 99) >= RANK[ua]:
                bad.append(f"{a} -> {b} (rank {RANK[ua]} imports rank {RANK.get(ub)})")
    return sorted(bad)


def import_cycles(graph):
    """Every import cycle between modules, as ``'a -> b -> a'`` strings.

    Examples
    --------
    >>> import_cycles({"a": {"b"}, "b": {"a"}})
    ['a -> b -> a']
    """
    cycles, state = [], {}

    def visit(v, stack):
        state[v] = 1
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if state.get(w) == 1:
                cycles.append(" -> ".join(stack[stack.index(w):] + [w]))
            elif w not in state:
                visit(w, stack)
        stack.pop()
        state[v] = 2

    for v in sorted(graph):
        if v not in state:
            visit(v, [])
    return cycles


def defined_names(module, root=PACKAGE_ROOT):
    """Names a module defines at its top level, and ``Class.method`` for its classes' methods.

    Read with :mod:`ast` (nothing is imported).

    Parameters
    ----------
    module : str
        Dotted module name, e.g. ``"rlv_igc.guidance.online"``.
    root : path-like, optional
        The package tree (default: this package).

    Returns
    -------
    set of str

    Raises
    ------
    KeyError
        If the tree has no such module.

    Examples
    --------
    >>> "OnlineGuidance.resolve" in defined_names("rlv_igc.guidance.online")
    True
    """
    mods = modules(root)
    if module not in mods:
        raise KeyError(f"no module {module!r} under {root}; found {len(mods)} modules")
    tree = ast.parse(mods[module].read_text(), str(mods[module]))
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
            if isinstance(node, ast.ClassDef):
                names |= {f"{node.name}.{b.name}" for b in node.body
                          if isinstance(b, (ast.FunctionDef, ast.AsyncFunctionDef))}
        elif isinstance(node, ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names


def reaches(graph, a, b):
    """Whether module ``a`` imports ``b``, directly or through other modules of ``graph``.

    Examples
    --------
    >>> reaches({"a": {"b"}, "b": {"c"}, "c": set()}, "a", "c")
    True
    """
    seen, todo = set(), [a]
    while todo:
        v = todo.pop()
        for w in graph.get(v, ()):
            if w == b:
                return True
            if w not in seen:
                seen.add(w)
                todo.append(w)
    return False
