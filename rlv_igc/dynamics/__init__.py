"""Equations of motion: eqs. (1)-(12) and the control-oriented model (17)-(19).

``translational`` (1)-(6) and the one open-loop integrator, ``rigid_body``
(7)-(9), ``kinematics`` (10)-(12), ``six_dof`` (the full truth model),
``control_oriented`` (17)-(19), ``states`` (the three state layouts and their
mapping).
"""

from rlv_igc.dynamics.states import (
    TRANSLATIONAL_STATE_NAMES, GUIDANCE_STATE_NAMES, GUIDANCE_CONTROL_NAMES, TRUTH_STATE_NAMES,
    TRUTH_INDEX, GUIDANCE_INDEX, guidance_state, truth_state,
)
from rlv_igc.dynamics.translational import (
    translational_rhs, gravity, integrate_translational, open_loop_glide,
)
from rlv_igc.dynamics.rigid_body import skew, euler_rhs, euler_coefficients, euler_rhs_expanded
from rlv_igc.dynamics.kinematics import (
    velocity_frame_rate, attitude_kinematics, body_rates_from_attitude_rates,
)
from rlv_igc.dynamics.six_dof import rotational_rhs, six_dof_rhs
from rlv_igc.dynamics.control_oriented import (
    COS_BETA_MIN, R_matrix, R_matrix_printed, R_det, check_beta, control_oriented_rhs,
    paper_disturbance, lumped_disturbance,
)

__all__ = [
    "TRANSLATIONAL_STATE_NAMES", "GUIDANCE_STATE_NAMES", "GUIDANCE_CONTROL_NAMES",
    "TRUTH_STATE_NAMES", "TRUTH_INDEX", "GUIDANCE_INDEX", "guidance_state", "truth_state",
    "translational_rhs", "gravity", "integrate_translational", "open_loop_glide", "skew",
    "euler_rhs", "euler_coefficients", "euler_rhs_expanded", "velocity_frame_rate",
    "attitude_kinematics", "body_rates_from_attitude_rates", "rotational_rhs", "six_dof_rhs",
    "COS_BETA_MIN", "R_matrix", "R_matrix_printed", "R_det", "check_beta",
    "control_oriented_rhs", "paper_disturbance", "lumped_disturbance",
]
