"""Executable theory, Sect. 3.2 and Appendix: Lemma 1, Lemma 2, Theorem 1.

``lemmas`` the gain conditions and constants, ``lyapunov`` the Lyapunov
functions, sampled checks and simulations.
"""

from rlv_igc.theory.lemmas import (
    lemma1_time_bound, Lemma2Check, check_lemma2, lemma2_matrices, lemma2_decay, Theorem1Check,
    check_theorem1, theorem1_matrices, theorem1_exponent, theorem1_best_c,
    lemma2_admissible_region, paper_dD_rate_max, paper_observer_delta2, lemma2_gain_fixes,
)
from rlv_igc.theory.lyapunov import (
    pow_rows, sample_states, lemma2_V, lemma2_gradient, lemma2_Vdot, lemma2_Vdot_worst,
    lemma2_Vdot_bound, theorem1_V, theorem1_Vdot, theorem1_Vdot_bound, SimResult,
    simulate_lemma2, simulate_theorem1, settling_times, remark3_jump, remark3_step_jumps,
    theorem1_time_bound, lemma2_time_bound, lemma2_sampled_margin, verify_lemma2_samples,
    verify_theorem1_samples,
)
from rlv_igc.theory.experiments import (
    LEMMA2_DEMO_GAINS, LEMMA2_DEMO_DELTA, THEOREM1_DEMO_GAINS, TRACES_T_FINAL, SETTLING_T_FINAL,
    REMARK3_GAINS, REMARK3_STEPS, REMARK3_T_FINAL, ADMISSIBLE_JERK_MAX, ADMISSIBLE_K4_FACTOR,
    TRACES_LOG10_RANGE, SETTLING_LOG10_RANGE,
)

__all__ = [
    "lemma1_time_bound", "Lemma2Check", "check_lemma2", "lemma2_matrices", "lemma2_decay",
    "Theorem1Check", "check_theorem1", "theorem1_matrices", "theorem1_exponent",
    "theorem1_best_c", "lemma2_admissible_region", "paper_dD_rate_max", "paper_observer_delta2",
    "lemma2_gain_fixes", "pow_rows", "sample_states", "lemma2_V", "lemma2_gradient",
    "lemma2_Vdot", "lemma2_Vdot_worst", "lemma2_Vdot_bound", "theorem1_V", "theorem1_Vdot",
    "theorem1_Vdot_bound", "SimResult", "simulate_lemma2", "simulate_theorem1",
    "settling_times", "remark3_jump", "remark3_step_jumps", "theorem1_time_bound",
    "lemma2_time_bound", "lemma2_sampled_margin", "verify_lemma2_samples",
    "verify_theorem1_samples", "LEMMA2_DEMO_GAINS", "LEMMA2_DEMO_DELTA", "THEOREM1_DEMO_GAINS",
    "TRACES_T_FINAL", "SETTLING_T_FINAL", "REMARK3_GAINS", "REMARK3_STEPS", "REMARK3_T_FINAL",
    "ADMISSIBLE_JERK_MAX", "ADMISSIBLE_K4_FACTOR", "TRACES_LOG10_RANGE", "SETTLING_LOG10_RANGE",
]
