"""Write the book's API reference pages (book/api/*.md) from each subpackage's ``__all__``.

    python tools/render_api_pages.py          # rewrite the pages
    python tools/render_api_pages.py --check  # exit 1 if a page is out of date

One page per subpackage: the module docstring, a summary table
(``autosummary``) of what ``__all__`` exports, then each export rendered
by Sphinx autodoc from its numpydoc docstring (``sphinx.ext.napoleon``).
The public API is what ``__all__`` says, the one source of truth; for
:mod:`rlv_igc.figures`, which exports modules, each module's public
functions. A constant's documentation is its ``#:`` comment in the module
that defines it. ``tests/test_api_reference.py`` fails on a stale page.
"""

import importlib
import inspect
import pkgutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
API_DIR = ROOT / "book" / "api"

#: page stem -> (title, modules documented on it, paper sections it implements)
PAGES = {
    "rlv_igc": ("rlv_igc, errors and paper: the package, its exceptions and the paper's numbers",
                ("rlv_igc", "rlv_igc.errors", "rlv_igc.paper"), "§4, Table 1"),
    "vehicle": ("rlv_igc.vehicle: the vehicle model", ("rlv_igc.vehicle",), "§2, §3.4, §4"),
    "dynamics": ("rlv_igc.dynamics: the equations of motion", ("rlv_igc.dynamics",),
                 "§2, §3.3, eqs. (1)-(12), (17)-(19)"),
    "gpm": ("rlv_igc.gpm: the Gauss pseudospectral solver", ("rlv_igc.gpm",), "§3.1"),
    "guidance": ("rlv_igc.guidance: reentry guidance", ("rlv_igc.guidance",), "§3.1"),
    "navigation": ("rlv_igc.navigation: what the flight software knows", ("rlv_igc.navigation",),
                   "beyond the paper"),
    "control": ("rlv_igc.control: the attitude controller", ("rlv_igc.control",),
                "§3.3, eqs. (13)-(25)"),
    "allocation": ("rlv_igc.allocation: control allocation", ("rlv_igc.allocation",),
                   "§3.4, eq. (34)"),
    "theory": ("rlv_igc.theory: Lemma 1, Lemma 2 and Theorem 1", ("rlv_igc.theory",),
               "§3.2, Appendix"),
    "simulation": ("rlv_igc.simulation: cases, the closed loop and the named runs",
                   ("rlv_igc.simulation",), "§4"),
    "campaign": ("rlv_igc.campaign: Monte Carlo campaigns", ("rlv_igc.campaign",),
                 "beyond the paper"),
    "figures": ("rlv_igc.figures: the figure functions", None, "the book's figures"),
}


#: page stem -> the chapter of the book that uses it most (linked from the page)
CHAPTERS = {
    "rlv_igc": "/notebooks/results", "vehicle": "/notebooks/vehicle_model",
    "dynamics": "/notebooks/vehicle_model", "gpm": "/notebooks/guidance",
    "guidance": "/notebooks/guidance", "navigation": "/book/robust_guidance",
    "control": "/notebooks/attitude_control", "allocation": "/notebooks/allocation",
    "theory": "/notebooks/theory", "simulation": "/notebooks/results",
    "campaign": "/notebooks/campaign", "figures": "/book/users_guide",
}


def _figure_modules():
    import rlv_igc.figures as figs

    return ["rlv_igc.figures"] + sorted(f"rlv_igc.figures.{m.name}"
                                        for m in pkgutil.iter_modules(figs.__path__))


def public_names(modname):
    """The names a module exports: its ``__all__``, else its public functions and classes."""
    mod = importlib.import_module(modname)
    if hasattr(mod, "__all__"):
        return [n for n in mod.__all__ if n != "__version__"]
    return [n for n, v in vars(mod).items()
            if not n.startswith("_") and (inspect.isfunction(v) or inspect.isclass(v))
            and getattr(v, "__module__", None) == modname]


def _kind(obj):
    if inspect.ismodule(obj):
        return "module"
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj) and (inspect.isfunction(obj) or inspect.isbuiltin(obj)
                          or hasattr(obj, "py_func") or hasattr(obj, "__wrapped__")):
        return "function"
    return "data"


def _attr_doc(modname, name):
    """The ``#:`` comment (or string after) of ``name`` in ``modname`` or its submodules."""
    from sphinx.pycode import ModuleAnalyzer

    mod = importlib.import_module(modname)
    candidates = [modname]
    if hasattr(mod, "__path__"):
        candidates += [f"{modname}.{m.name}" for m in pkgutil.iter_modules(mod.__path__)]
    for cand in candidates:
        try:
            docs = ModuleAnalyzer.for_module(cand).find_attr_docs()
        except Exception:  # noqa: BLE001 - a module without source has no comments
            continue
        if ("", name) in docs:
            return list(docs[("", name)])
    return []


def _entries(modname):
    mod = importlib.import_module(modname)
    out = []
    for name in public_names(modname):
        obj = getattr(mod, name)
        out.append((name, _kind(obj)))
    return out


def _first_line(modname):
    doc = inspect.getdoc(importlib.import_module(modname)) or ""
    return doc.strip().split("\n\n")[0].replace("\n", " ")


def _submodules(modname):
    mod = importlib.import_module(modname)
    if not hasattr(mod, "__path__"):
        return []
    return [f"{modname}.{m.name}" for m in pkgutil.iter_modules(mod.__path__)
            if not m.name.startswith("_") and m.name != "__main__"]


def _documented_modules():
    mods = set()
    for _, modules, _ in PAGES.values():
        mods.update(modules or _figure_modules())
    return mods


def _reexports_block():
    """The top-level entry points: links to where each is documented (documenting them
    twice would give each class two descriptions)."""
    import rlv_igc

    lines = [".. rubric:: Entry points re-exported by ``rlv_igc``", "",
             ".. list-table::", "   :header-rows: 1", "", "   * - name", "     - documented in"]
    for name, modname in rlv_igc._EXPORTS.items():
        public = ".".join(modname.split(".")[:2])
        role = "class" if inspect.isclass(getattr(rlv_igc, name)) else "func"
        lines += [f"   * - ``rlv_igc.{name}``", f"     - :{role}:`{public}.{name}`"]
    return lines + [""]


def _module_block(modname):
    lines = [f".. automodule:: {modname}", ""]
    if modname == "rlv_igc":
        return lines + _reexports_block()
    entries = [(n, k) for n, k in _entries(modname) if k != "module"]
    code = [(n, k) for n, k in entries if k != "data"]
    data = [n for n, k in entries if k == "data"]
    if code:
        lines += [".. rubric:: Summary", "", ".. autosummary::", "   :nosignatures:", ""]
        lines += [f"   {n}" for n, _ in code] + [""]
    for name, kind in code:
        if kind == "class":
            lines += [f".. autoclass:: {name}", "   :members:", ""]
        elif kind == "exception":
            lines += [f".. autoexception:: {name}", ""]
        else:
            lines += [f".. autofunction:: {name}", ""]
    if data:
        lines += [".. rubric:: Constants", ""]
    for name in data:
        # the #: comment where the constant is defined (autodata would show its type's docstring)
        lines += [f".. py:data:: {name}", ""]
        lines += ["   " + d if d.strip() else "" for d in _attr_doc(modname, name)] + [""]
    return lines


def _modules_block(modname):
    """The submodules, each a ``py:module`` target (what ``:mod:`` roles in the docstrings name)."""
    subs = [m for m in _submodules(modname) if m not in _documented_modules()]
    if not subs:
        return []
    lines = ["```{eval-rst}", ".. rubric:: Modules", ""]
    for sub in subs:
        lines += [f".. py:module:: {sub}", "", f"``{sub}``", f"   {_first_line(sub)}", ""]
    return lines + ["```", ""]


def _contained(lines):
    """The lines inside a ``rlv-api`` container (book/_static/rlv_igc.css wraps its examples)."""
    return [".. container:: rlv-api", ""] + [("   " + x) if x else "" for x in lines]


def render_page(stem):
    """The text of ``book/api/<stem>.md``."""
    title, modules, paper = PAGES[stem]
    if modules is None:
        modules = _figure_modules()
    head = [f"# {title}", "",
            "<!-- generated by tools/render_api_pages.py from the docstrings; do not edit -->", "",
            f"Generated from the docstrings (numpydoc) of the public API. Paper: {paper}; "
            f"in this book: {{doc}}`{CHAPTERS[stem]}`. "
            "Equation numbers in the docstrings are the paper's; where the package departs "
            "from a printed equation, {doc}`../errata` says why.", ""]
    body = []
    for modname in modules:
        if len(modules) > 1:
            body += [f"## `{modname}`", ""]
        body += ["```{eval-rst}", *_contained(_module_block(modname)), "```", ""]
    for modname in modules:
        body += _modules_block(modname)
    text = "\n".join(head + body)
    while "\n\n\n" in text:
        text = text.replace("\n\n\n", "\n\n")
    return text.rstrip("\n") + "\n"


def render_all():
    """page path -> text, for every page of :data:`PAGES`."""
    return {API_DIR / f"{stem}.md": render_page(stem) for stem in PAGES}


if __name__ == "__main__":
    pages = render_all()
    if "--check" in sys.argv[1:]:
        stale = [p for p, t in pages.items()
                 if not p.exists() or p.read_text(encoding="utf-8") != t]
        for p in stale:
            print(f"{p}: OUT OF DATE (run python tools/render_api_pages.py)")
        raise SystemExit(1 if stale else 0)
    API_DIR.mkdir(exist_ok=True)
    for p, t in pages.items():
        p.write_text(t, encoding="utf-8")
        print(f"wrote {p}")
