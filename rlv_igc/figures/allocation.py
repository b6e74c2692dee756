"""Figures of the control allocation (34): deflections along a moment sweep.

:func:`draw_allocation_sweep` plots the result of
:func:`rlv_igc.allocation.sweeps.allocation_sweep_data` (the sweeps
themselves are named in :data:`rlv_igc.allocation.sweeps.NAMED_SWEEPS`).
"""

import numpy as np
from rlv_igc.figures import styled


__all__ = ["draw_allocation_sweep", "draw_rate_limited_sequence"]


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


@styled
def draw_rate_limited_sequence(without, with_jets=None):
    """Rate-limited allocation sample by sample: deflections in their box, moments, jets.

    Draws :func:`rlv_igc.allocation.sweeps.rate_limited_sequence_data`:
    (a) the deflections of the active set (lines) and of cvxpy (dots), and
    the position limit (black); (b) the total moment about each axis against
    the demand (dashed), surfaces alone and, if given, with the jets;
    (c) the jets' throttles. Returns the figure.
    """
    import matplotlib.pyplot as plt

    ncol = 3 if with_jets is not None else 2
    fig, ax = plt.subplots(1, ncol, figsize=(8.5, 3.4), constrained_layout=True)
    t = without["t"]
    d = np.rad2deg(without["delta_as"])
    for j, name in enumerate(without["surfaces"]):
        ax[0].plot(t, d[:, j], lw=1.0, label=name)
    ax[0].plot(t, np.rad2deg(without["delta_cvx"]), "k:", lw=1.0)
    ax[0].axhline(-40.0, color="k", lw=0.8)
    ax[0].set_ylim(-45.0, 25.0)
    ax[0].set_xlabel("time $t$ (s)")
    ax[0].set_ylabel("deflection (deg)")
    ax[0].set_title("(a) deflections, surfaces alone", loc="left", fontsize=9)
    ax[0].legend(ncol=4, fontsize=6, loc="upper right")
    colors = ("#2166ac", "#b2182b", "#1b7837")
    for i, (lab, c) in enumerate(zip(("roll", "pitch", "yaw"), colors)):
        ax[1].axhline(without["demand"][i] / 1e3, color=c, ls="--", lw=0.8)
        ax[1].plot(t, without["moment"][:, i] / 1e3, color=c, lw=1.0, label=f"{lab}, surfaces")
        if with_jets is not None:
            ax[1].plot(t, with_jets["moment"][:, i] / 1e3, color=c, lw=2.4, alpha=0.4,
                       label=f"{lab}, with jets")
    ax[1].set_xlabel("time $t$ (s)")
    ax[1].set_ylabel(r"total moment ($10^3$ ft$\cdot$lbf)")
    ax[1].set_title("(b) moments; demand dashed", loc="left", fontsize=9)
    ax[1].legend(fontsize=6)
    if with_jets is not None:
        u = with_jets["u_as"]
        for j in range(u.shape[1]):
            ax[2].plot(t, u[:, j], lw=1.0, label=with_jets["jet_axes"][j])
        ax[2].set_xlabel("time $t$ (s)")
        ax[2].set_ylabel("throttle (1)")
        ax[2].set_ylim(-1.05, 1.05)
        ax[2].set_title("(c) the jets' throttles", loc="left", fontsize=9)
        ax[2].legend(fontsize=7)
    for a in ax:
        a.grid(True, alpha=0.3)
    return fig
