"""Figures of the control allocation (34): deflections along a moment sweep.

:func:`draw_allocation_sweep` plots the result of
:func:`rlv_igc.allocation.sweeps.allocation_sweep_data` (the sweeps
themselves are named in :data:`rlv_igc.allocation.sweeps.NAMED_SWEEPS`).
"""

import numpy as np
from rlv_igc.figures import styled


__all__ = ["draw_allocation_sweep"]


@styled
def draw_allocation_sweep(data, title=None):
    """Deflections (deg) and moment residual against the commanded moment; returns the figure.

    The dashed line is the reach, ``data["reach"]``: the largest moment along
    the axis that the surfaces produce with the other two moment components
    zero (cross-axis coupling included, :func:`rlv_igc.allocation.attainable_moment`).
    """
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.5, 3.4), constrained_layout=True)
    x = data["moment"] / 1e3
    for j, name in enumerate(data["surfaces"]):
        a1.plot(x, np.rad2deg(data["delta_as"][:, j]), label=name)
    a1.plot(x, np.rad2deg(data["delta_cvx"]), "k:", lw=1.2)
    a1.axvline(data["reach"] / 1e3, color="grey", ls="--", lw=0.8)
    a1.set_xlabel(f"commanded {data['axis']} moment (kft lbf)")
    a1.set_ylabel("deflection (deg)")
    a1.legend(ncol=4, fontsize=8)
    a2.plot(x, data["residual"] / 1e3)
    a2.axvline(data["reach"] / 1e3, color="grey", ls="--", lw=0.8, label="reach (coupling included)")
    a2.set_xlabel(f"commanded {data['axis']} moment (kft lbf)")
    a2.set_ylabel("moment residual (kft lbf)")
    a2.legend()
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    fig.suptitle(title or f"Allocation (34) of a {data['axis']} moment: active set (lines), cvxpy (dots)")
    return fig
