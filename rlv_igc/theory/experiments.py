"""The experiments of the theory chapter, as named values (one source for notebook, figures, tests).

Each constant is one input of a figure of ``notebooks/theory.ipynb``
(drawn by :mod:`rlv_igc.figures.theory`) and of the tests that check
its arrays.
"""

import math

__all__ = [
    "LEMMA2_DEMO_GAINS", "LEMMA2_DEMO_DELTA", "THEOREM1_DEMO_GAINS", "TRACES_T_FINAL",
    "SETTLING_T_FINAL", "REMARK3_GAINS", "REMARK3_STEPS", "REMARK3_T_FINAL", "ADMISSIBLE_JERK_MAX",
    "ADMISSIBLE_K4_FACTOR", "TRACES_LOG10_RANGE", "SETTLING_LOG10_RANGE",
]

#: Lemma 2 demonstration gains (k1, k2, k3, k4) and disturbance bounds
#: (delta1, delta2): they satisfy (15), so (14) converges in finite time
#: under the pointwise worst disturbance.
LEMMA2_DEMO_GAINS = (2.0, 2.0, 5.0, 30.0)
LEMMA2_DEMO_DELTA = (0.2, 0.5)
#: Theorem 1 demonstration gains (k1, k2, p) of system (16).
THEOREM1_DEMO_GAINS = (1.0, 1.0, 0.8)
#: Horizons (s) of the Lyapunov traces: (Lemma 2, Theorem 1).
TRACES_T_FINAL = (4.0, 20.0)
#: Horizons (s) of the settling-time-against-bound runs: (Lemma 2, Theorem 1).
SETTLING_T_FINAL = (6.0, 30.0)
#: log10 ranges of the sampled initial-state norms (traces; settling runs).
TRACES_LOG10_RANGE = (-1.0, 0.5)
SETTLING_LOG10_RANGE = (-2.0, 1.0)
#: Remark 3: gains (k1, k2), step sizes h (s) and horizon (s) of the jump study.
REMARK3_GAINS = (1.0, 1.0)
REMARK3_STEPS = (1e-2, 3e-3, 1e-3, 3e-4)
REMARK3_T_FINAL = 4.0
#: ASSUMED envelope of the commanded angular jerk ||I^-1 M_dot||, rad/s^3
#: (5 deg/s^3), for the inertia-error point of the admissible-region figure.
ADMISSIBLE_JERK_MAX = math.radians(5.0)
#: The repaired gains raise k4 to this factor times the smallest admissible k4.
ADMISSIBLE_K4_FACTOR = 1.1
