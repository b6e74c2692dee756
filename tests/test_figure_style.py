"""One matplotlib style for the whole book: every figure function draws under it.

The style file ``rlv_igc/figures/rlv_igc.mplstyle`` ships with the package;
:func:`rlv_igc.figures.styled` applies it around a figure function and leaves
the caller's rcParams as they were.
"""

import importlib
import inspect
import pkgutil
import re

import rlv_igc.figures as figures


def _figure_functions():
    """(module, name, function) of every public function of rlv_igc.figures that draws."""
    draws = re.compile(r"\bplt\.|_plt\(\)|\b_fig\(|\b_figure\(|\b_draw\(")
    out = []
    for info in pkgutil.iter_modules(figures.__path__):
        mod = importlib.import_module(f"rlv_igc.figures.{info.name}")
        for name, f in vars(mod).items():
            if (name.startswith("_") or not inspect.isfunction(f)
                    or f.__module__ != mod.__name__):
                continue
            if draws.search(inspect.getsource(inspect.unwrap(f))):
                out.append((info.name, name, f))
    return out


def test_the_style_file_ships_with_the_package():
    import tomllib
    from pathlib import Path

    assert figures.STYLE.is_file()
    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    assert "figures/*.mplstyle" in pyproject["tool"]["setuptools"]["package-data"]["rlv_igc"]


def test_every_figure_function_is_styled():
    found = _figure_functions()
    assert len(found) >= 30, [n for _, n, _ in found]
    unstyled = [f"{m}.{n}" for m, n, f in found if not getattr(f, "__rlv_igc_styled__", False)]
    assert not unstyled, f"figure functions without @styled: {unstyled}"


def test_the_style_is_readable_in_print():
    import matplotlib

    rc = matplotlib.rc_params_from_file(figures.STYLE, use_default_template=False)
    sizes = [rc[k] for k in ("font.size", "axes.labelsize", "axes.titlesize",
                             "xtick.labelsize", "ytick.labelsize", "legend.fontsize")]
    assert all(9 <= float(s) <= 11 for s in sizes), sizes
    assert rc["lines.linewidth"] >= 1.2
    colours = rc["axes.prop_cycle"].by_key()["color"]
    assert colours[:4] == ["#0072B2", "#E69F00", "#009E73", "#D55E00"]  # Okabe & Ito


def test_a_styled_function_draws_in_the_style_and_restores_the_callers():
    import matplotlib
    import matplotlib.pyplot as plt

    @figures.styled
    def draw():
        fig, ax = plt.subplots()
        (line,) = ax.plot([0, 1], [0, 1])
        return fig, line, ax.xaxis.label.get_size()

    with matplotlib.rc_context({"lines.linewidth": 0.5, "axes.labelsize": 6}):
        fig, line, label_size = draw()
        assert matplotlib.rcParams["lines.linewidth"] == 0.5   # restored
    plt.close(fig)
    assert line.get_linewidth() == 1.5 and label_size == 10
    assert line.get_color() == "#0072B2"
    assert draw.__name__ == "draw" and draw.__rlv_igc_styled__


def test_an_unstyled_figure_function_is_found(monkeypatch):
    # the check above is shown to catch a figure function without @styled
    from rlv_igc.figures import allocation

    monkeypatch.setattr(allocation, "draw_allocation_sweep",
                        inspect.unwrap(allocation.draw_allocation_sweep))
    found = {f"{m}.{n}": f for m, n, f in _figure_functions()}
    assert not getattr(found["allocation.draw_allocation_sweep"], "__rlv_igc_styled__", False)


def test_no_figure_function_draws_wider_than_the_page_column_allows():
    """Shown 660 px wide (the book's text column in a 1280-px window, measured in Chromium), a
    figure W in wide reads its 9-pt text at 9 * 660 / (96 W) pt: 7 pt or more needs
    W <= 8.84 in; 8.5 in leaves a margin. The browser test of the built book measures the
    same on every figure; this catches a literal width early."""
    import re
    from pathlib import Path

    wide = []
    for path in sorted(Path(figures.__file__).parent.glob("*.py")):
        for m in re.finditer(r"figsize=\(\s*([0-9.]+)\s*[,*]", path.read_text()):
            if float(m.group(1)) > 8.5:
                wide.append(f"{path.name}: {m.group(0)}")
    assert not wide, wide
