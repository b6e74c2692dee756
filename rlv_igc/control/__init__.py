"""Attitude control, Sect. 3.3: observers (22)/(24), SOSM laws (23)/(25), gains.

``observers`` the super-twisting disturbance observers, ``sosm`` the
multivariable power terms, ``differentiator`` Levant's differentiator for
omega*_dot, ``controller`` the sampled double loop, ``gains`` the presets.
"""

from rlv_igc.control.sosm import pow_vec, pow_rows, lemma2_rhs, theorem1_rhs
from rlv_igc.control.observers import ObserverGains, DisturbanceObserver
from rlv_igc.control.differentiator import LEVANT_LAMBDAS, LevantDifferentiator
from rlv_igc.control.gains import (
    ControllerGains, TUNED_GAINS, TUNED_OUTER_OBSERVER_GAINS, TUNED_INNER_OBSERVER_GAINS,
    LEMMA2_DELTA2_OUTER, LEMMA2_DELTA2_INNER, LEMMA2_OUTER_OBSERVER_GAINS,
    LEMMA2_INNER_OBSERVER_GAINS, PAPER_FIXED_OUTER_OBSERVER_GAINS, PRESETS,
)
from rlv_igc.control.controller import (
    SAMPLE_TIME, ControllerState, AttitudeController, make_controller,
)

__all__ = [
    "pow_vec", "pow_rows", "lemma2_rhs", "theorem1_rhs", "ObserverGains", "DisturbanceObserver",
    "LEVANT_LAMBDAS", "LevantDifferentiator", "ControllerGains", "TUNED_GAINS",
    "TUNED_OUTER_OBSERVER_GAINS", "TUNED_INNER_OBSERVER_GAINS", "LEMMA2_DELTA2_OUTER",
    "LEMMA2_DELTA2_INNER", "LEMMA2_OUTER_OBSERVER_GAINS", "LEMMA2_INNER_OBSERVER_GAINS",
    "PAPER_FIXED_OUTER_OBSERVER_GAINS", "PRESETS", "SAMPLE_TIME", "ControllerState",
    "AttitudeController", "make_controller",
]
