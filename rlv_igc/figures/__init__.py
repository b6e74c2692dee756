"""Figure functions: each returns its data and, on request, draws it.

The numeric core of rlv_igc never imports this subpackage; figures read
results and never recompute physics. One module per topic.

Every public function that draws is wrapped by :func:`styled`, so all the
book's figures share one matplotlib style, :data:`STYLE`
(``rlv_igc.mplstyle``, shipped with the package): 9-11 pt text, 1.5 pt
data lines and a colour-blind-safe colour cycle.
"""

import functools
from pathlib import Path

__all__ = ["STYLE", "Table", "styled"]

#: The matplotlib style file of every figure of the book.
STYLE = Path(__file__).with_name("rlv_igc.mplstyle")


def _legend_below(fig, axes, ncol=3):
    """One legend for the whole figure, below its panels, at the style's size (no repeats)."""
    import numpy as np

    entries = {}
    for a in np.ravel(axes):
        for h, lab in zip(*a.get_legend_handles_labels()):
            entries.setdefault(lab, h)
    fig.legend(list(entries.values()), list(entries), loc="outside lower center", ncol=ncol)


def styled(func):
    """Run a figure function under the book's matplotlib style :data:`STYLE`.

    The style holds while the figure is drawn (``matplotlib.style.context``)
    and the caller's rcParams are restored afterwards. The function's
    arguments and return value pass through unchanged.

    Parameters
    ----------
    func : callable
        A function that draws a matplotlib figure.

    Returns
    -------
    callable
        The wrapped function; its ``__rlv_igc_styled__`` attribute is True.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        import matplotlib.style

        with matplotlib.style.context(STYLE):
            return func(*args, **kwargs)

    wrapper.__rlv_igc_styled__ = True
    return wrapper


class Table:
    """A table of results for a notebook: Markdown in the book, aligned text elsewhere.

    Returned as a cell's last value, IPython shows it as a Markdown table
    (``_repr_markdown_``; the book renders it) and records its aligned plain
    text as ``text/plain`` (``repr``), which is what nbval compares.

    Parameters
    ----------
    header : sequence of str
        Column titles, with their units.
    rows : sequence of sequences
        One sequence of cells per row, formatted by the caller (each cell is
        shown as ``str(cell)``); every row has ``len(header)`` cells.

    Raises
    ------
    DimensionError
        A row with another number of cells than the header.

    Examples
    --------
    >>> t = Table(["quantity", "value, ft"], [["h", "183,330"], ["h_f", "80,000"]])
    >>> print(repr(t))
    quantity  value, ft
    h         183,330
    h_f       80,000
    >>> print(t._repr_markdown_())
    | quantity | value, ft |
    |---|---|
    | h | 183,330 |
    | h_f | 80,000 |
    """

    def __init__(self, header, rows):
        from rlv_igc.errors import DimensionError

        self.header = [str(h) for h in header]
        self.rows = [[str(c) for c in row] for row in rows]
        for i, row in enumerate(self.rows):
            if len(row) != len(self.header):
                raise DimensionError(f"row {i} has {len(row)} cells; expected "
                                     f"{len(self.header)}, one per column {self.header}")

    def _repr_markdown_(self):
        def line(cells):
            return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

        return "\n".join([line(self.header), "|" + "---|" * len(self.header)]
                         + [line(r) for r in self.rows])

    def __repr__(self):
        table = [self.header, *self.rows]
        widths = [max(len(r[k]) for r in table) for k in range(len(self.header))]
        return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip()
                         for r in table)
