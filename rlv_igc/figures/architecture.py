"""Fig. 1: the integrated guidance and control architecture, drawn from the package's own structure.

Panel (a) is the signal flow of the paper's Fig. 1: the off-line Step 1
plan, the on-line feedback guidance (GPM re-solves every Delta T,
retargeting), the commands alpha*, sigma* and their rates to the outer
(attitude) SOSM loop with its observer, omega* to the inner (rate) loop,
the moment M to the allocation (34), the eight deflections delta to the
6-DOF vehicle over a rotating Earth, and the measured state back. Each
block names the module and the function or class of ``rlv_igc`` that
implements it (:data:`BLOCKS`); each signal arrow names the module that
wires it (:data:`SIGNALS`): the loop module of :data:`WIRING` that reaches
both ends through its imports. Panel (b) is the software layer: the same
modules placed by their rank (:data:`rlv_igc.layers.RANK`) with an arrow
for every direct import between them, all read from the source by
:func:`rlv_igc.layers.import_graph`. A renamed or removed module, class or
import changes the figure or makes :func:`fig1_architecture` raise
:class:`ArchitectureError`.

Examples
--------
>>> d = fig1_architecture(draw=False)
>>> [b["module"] for b in d["blocks"]][:2]
['rlv_igc.guidance.offline', 'rlv_igc.guidance.online']
>>> ("rlv_igc.simulation.fastloop", "rlv_igc.allocation.two_stage") in d["software_edges"]
True
"""

import numpy as np

from rlv_igc.errors import RlvIgcError
from rlv_igc.layers import PACKAGE_ROOT, RANK, defined_names, import_graph, reaches, unit
from rlv_igc.figures import styled

__all__ = ["BLOCKS", "SIGNALS", "WIRING", "SOFTWARE_EXTRA", "ArchitectureError", "fig1_architecture"]

DPI = 150


class ArchitectureError(RlvIgcError, LookupError):
    """A block, signal or import of Fig. 1 is not found in the package source."""


#: The blocks of the paper's Fig. 1: key, text, implementing module, the symbol it defines, (x, y) in
#: panel (a), and the modules it ``uses`` besides (checked and drawn in panel (b)). One class,
#: ``AttitudeController``, runs both loops of Sect. 3.3 in one ``step``.
BLOCKS = (
    {"key": "offline", "text": "Step 1: off-line\noptimal trajectory (GPM)",
     "module": "rlv_igc.guidance.offline", "symbol": "solve_offline", "xy": (1.3, 3.0)},
    {"key": "online", "text": "Steps 2–3: on-line feedback\nguidance (GPM re-solve\nevery ΔT, retargeting)",
     "module": "rlv_igc.guidance.online", "symbol": "OnlineGuidance.resolve", "xy": (4.6, 3.0)},
    {"key": "outer", "text": "outer loop (attitude Θ):\nSOSM (23) + observer (22)",
     "module": "rlv_igc.control.controller", "symbol": "AttitudeController.step", "xy": (7.9, 3.0),
     "uses": ("rlv_igc.control.observers", "rlv_igc.control.sosm")},
    {"key": "inner", "text": "inner loop (rate ω):\nSOSM (25) + observer (24)",
     "module": "rlv_igc.control.controller", "symbol": "AttitudeController.step", "xy": (11.2, 3.0),
     "uses": ("rlv_igc.control.observers", "rlv_igc.control.sosm")},
    {"key": "allocation", "text": "control allocation (34)\ntwo stages, 8 surfaces",
     "module": "rlv_igc.allocation.two_stage", "symbol": "allocate_active_set", "xy": (11.2, 0.9)},
    {"key": "vehicle", "text": "6-DOF vehicle over a\nrotating Earth (1)–(12)",
     "module": "rlv_igc.dynamics.six_dof", "symbol": "six_dof_rhs", "xy": (6.2, 0.9)},
)

#: The loop modules that connect the blocks, lowest first: the 5 ms loop, then the guidance loop.
WIRING = ("rlv_igc.simulation.fastloop", "rlv_igc.simulation.closed_loop")

#: The signals of the paper's Fig. 1: (from block, to block, what flows).
SIGNALS = (
    ("offline", "online", "reference plan\n(warm start)"),
    ("online", "outer", r"$\alpha^*, \sigma^*, \dot\alpha^*, \dot\sigma^*$"),
    ("outer", "inner", r"$\omega^*$"),
    ("inner", "allocation", r"$M$"),
    ("allocation", "vehicle", r"$\delta$ (8 surfaces)"),
    ("vehicle", "online", r"measured $h, \theta, \phi, V, \gamma, \chi$"),
    ("vehicle", "outer", r"measured $\Theta, \omega$"),
)

#: Modules shown in panel (b) besides the blocks' and :data:`WIRING`: the GPM solver the guidance blocks call.
SOFTWARE_EXTRA = ("rlv_igc.gpm",)


def _short(module):
    return module.removeprefix("rlv_igc.")


def _wired_by(graph, a, b):
    """The first :data:`WIRING` module that is, or reaches, both modules ``a`` and ``b``."""
    for w in WIRING:
        if all(m == w or reaches(graph, w, m) for m in (a, b)):
            return w
    return None


@styled
def fig1_architecture(root=PACKAGE_ROOT, draw=True):
    """Fig. 1: the guidance and control loop, each block labelled by its module, from the package source.

    Parameters
    ----------
    root : path-like, optional
        The ``rlv_igc`` source tree to read (default: this package).
    draw : bool, optional

    Returns
    -------
    dict
        ``blocks`` (the :data:`BLOCKS` entries with the module's ``rank``),
        ``signals`` (dicts ``src``, ``dst``, ``label``, ``wired_by``: the
        :data:`WIRING` module that imports both ends), ``software_nodes``
        (module -> rank), ``software_edges`` (sorted ``(importer,
        imported)`` pairs: every direct import between the nodes) and
        ``"figure"`` if drawn.

    Raises
    ------
    ArchitectureError
        If a block's module or symbol, or a wiring module, is not in the
        source, or no wiring module connects the two ends of a signal.
    """
    graph = import_graph(root)
    blocks = []
    for b in BLOCKS:
        if b["module"] not in graph:
            raise ArchitectureError(f"Fig. 1 block {b['key']!r}: expected module {b['module']} in {root}; "
                                    f"it is not there (renamed or removed?)")
        if b["symbol"] not in defined_names(b["module"], root):
            raise ArchitectureError(f"Fig. 1 block {b['key']!r}: expected {b['symbol']} defined in "
                                    f"{b['module']}; found no such definition")
        for u in b.get("uses", ()):
            if u not in graph[b["module"]]:
                raise ArchitectureError(f"Fig. 1 block {b['key']!r}: expected {b['module']} to import {u}; "
                                        f"it imports {sorted(graph[b['module']])}")
        blocks.append({"uses": (), **b, "rank": RANK[unit(b["module"])]})
    for w in WIRING:
        if w not in graph:
            raise ArchitectureError(f"Fig. 1 wiring module {w} is not in {root}")
    by_key = {b["key"]: b for b in blocks}
    signals = []
    for src, dst, label in SIGNALS:
        a, b = by_key[src]["module"], by_key[dst]["module"]
        w = _wired_by(graph, a, b)
        if w is None:
            raise ArchitectureError(f"Fig. 1 signal {src} -> {dst}: expected a module of {WIRING} that imports "
                                    f"both {a} and {b}; found none")
        signals.append({"src": src, "dst": dst, "label": label, "wired_by": w})
    shown = [m for b in blocks for m in (b["module"], *b["uses"])] + list(WIRING) + list(SOFTWARE_EXTRA)
    nodes = {m: RANK[unit(m)] for m in dict.fromkeys(shown)}
    for m in nodes:
        if m not in graph:
            raise ArchitectureError(f"Fig. 1 (b): module {m} is not in {root}")
    edges = sorted((a, b) for a in nodes for b in graph[a] if b in nodes)
    out = {"blocks": blocks, "signals": signals, "software_nodes": nodes, "software_edges": edges}
    if draw:
        out["figure"] = _draw(out)
    return out


_WIRE_COLORS = {"rlv_igc.simulation.fastloop": "#b2182b", "rlv_igc.simulation.closed_loop": "#2166ac"}


def _box(ax, xy, w, h, text, sub, face):
    from matplotlib.patches import FancyBboxPatch

    x, y = xy
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.04,rounding_size=0.12",
                                fc=face, ec="0.25", lw=0.9, zorder=2))
    ax.text(x, y + 0.12, text, ha="center", va="center", fontsize=7.2, zorder=3)
    ax.text(x, y - h / 2 + 0.13, sub, ha="center", va="center", fontsize=6.2, family="monospace",
            color="0.15", zorder=3)


def _draw(d):
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8.5, 8.2), dpi=DPI, height_ratios=[1.0, 0.9],
                                 constrained_layout=True)
    w, h = 2.6, 1.25
    pos = {b["key"]: np.array(b["xy"], dtype=float) for b in d["blocks"]}
    for b in d["blocks"]:
        face = "#fbe3d6" if unit(b["module"]) == "guidance" else (
            "#dbe9f6" if unit(b["module"]) in ("control", "allocation") else "#e6e6e6")
        _box(a1, b["xy"], w, h, b["text"], f"{_short(b['module'])}\n.{b['symbol']}", face)
    for s in d["signals"]:
        p, q = pos[s["src"]], pos[s["dst"]]
        c = _WIRE_COLORS.get(s["wired_by"], "k")
        if abs(p[1] - q[1]) < 1e-9:                        # same row: horizontal
            sx = np.sign(q[0] - p[0])
            start, end, rad = p + [sx * w / 2, 0.0], q + [-sx * w / 2, 0.0], 0.0
            txt = (start + end) / 2 + [0, h / 2 + 0.3 if p[1] > 2.0 else 0.2]
        elif abs(p[0] - q[0]) < 1e-9:                      # same column: vertical
            sy = np.sign(q[1] - p[1])
            start, end, rad = p + [0, sy * h / 2], q + [0, -sy * h / 2], 0.0
            txt = (start + end) / 2 + [0.12, 0]
        else:                                              # feedback from the vehicle up to a block
            start = p + [(-0.6 if q[0] < p[0] else 0.6), h / 2]
            end = q + [0.0, -h / 2]
            rad = -0.25 if q[0] < p[0] else 0.25
            txt = (start + end) / 2 + [(-0.55 if q[0] < p[0] else 0.5), 0.0]
        a1.annotate("", xy=end, xytext=start, zorder=1,
                    arrowprops=dict(arrowstyle="-|>", color=c, lw=1.3, connectionstyle=f"arc3,rad={rad}"))
        a1.text(*txt, s["label"], fontsize=7, ha="center", va="center", color=c, zorder=4,
                bbox=dict(fc="white", ec="none", pad=0.5, alpha=0.85))
    for wm, c in _WIRE_COLORS.items():
        a1.plot([], [], color=c, lw=1.3, label=f"signal wired in {_short(wm)}")
    a1.legend(loc="lower left", fontsize=7, frameon=False)
    a1.set_xlim(-0.1, 12.6)
    a1.set_ylim(-0.1, 4.3)
    a1.set_aspect("equal")
    a1.axis("off")
    a1.set_title("(a) signal flow of the paper's Fig. 1; each block: the module and function that implement it",
                 loc="left", fontsize=9)

    # (b) the software layer: the same modules by rank (a module below the one of its own unit
    # that imports it), an arrow per direct import
    nodes, edges = d["software_nodes"], d["software_edges"]
    depth = dict.fromkeys(nodes, 0)
    for _ in nodes:                                        # longest chain of imports within a unit
        for a, b in edges:
            if unit(a) == unit(b):
                depth[b] = max(depth[b], depth[a] + 1)
    ranks = sorted(set(nodes.values()))
    pos = {}
    for r in ranks:                                        # the top module of each unit, spread along its row
        row = sorted(m for m in nodes if nodes[m] == r and depth[m] == 0)
        pos.update({m: ((i + 1) * 11.0 / (len(row) + 1), ranks.index(r)) for i, m in enumerate(row)})
    for m in sorted(nodes, key=depth.get):                 # the others stepped down-left of their importer
        if depth[m]:
            top = next(a for a, b in edges if b == m and unit(a) == unit(m) and depth[a] == 0)
            pos[m] = (pos[top][0] - 1.1 * depth[m], pos[top][1] - 0.34 * depth[m])
    txt = {m: a2.text(*p, _short(m), ha="center", va="center", fontsize=7.2, family="monospace", zorder=3,
                      bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.3", lw=0.8))
           for m, p in pos.items()}
    for a, b in edges:
        skip = unit(a) == unit(b) and depth[b] - depth[a] > 1
        a2.annotate("", xy=(1.0, 0.5) if skip else (0.5, 1.0), xycoords=txt[b], xytext=(0.5, 0.0),
                    textcoords=txt[a], arrowprops=dict(arrowstyle="-|>", color="0.35", lw=0.9, shrinkA=3, shrinkB=3,
                                                       connectionstyle=f"arc3,rad={-0.3 if skip else 0.0}"))
    for i, r in enumerate(ranks):
        a2.text(-0.2, i, f"rank {r:g}", ha="right", va="center", fontsize=7, color="0.35")
    a2.set_xlim(-1.3, 11.3)
    a2.set_ylim(-0.5, len(ranks) - 0.6)
    a2.axis("off")
    a2.set_title("(b) software layer: these modules by layer rank (rlv_igc.layers.RANK); "
                 "arrow = imports (read from the source)", loc="left", fontsize=9)
    return fig
