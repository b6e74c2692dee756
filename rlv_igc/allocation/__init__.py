"""Control allocation, Sect. 3.4: the two-stage problem (34) for eight surfaces.

``two_stage`` the common API and result type, ``active_set`` the fast
numba SLS solver, ``cvxpy_reference`` the cvxpy reference, ``attainable``
the reach along a direction (an LP, cross-axis coupling included), ``jets`` the
reaction-control jets as extra columns (beyond the paper).
"""

from rlv_igc.allocation.two_stage import (
    Status, AllocationResult, allocate_active_set, allocate_cvxpy, ATTAIN_RTOL, MAX_ITERATIONS,
    rate_limited_box,
)
from rlv_igc.allocation.active_set import (
    sls_solve, check_inputs, reduce_problem, finish_allocation, rate_box, STATUS_OPTIMAL,
    STATUS_MAX_ITER,
    ERR_NONE, ERR_NONFINITE, ERR_ORDER,
)
from rlv_igc.allocation.cvxpy_reference import (
    solve_two_stage, CLARABEL_SETTINGS, RETRY_SETTINGS, PIN_DUAL,
)
from rlv_igc.allocation.attainable import attainable_moment
from rlv_igc.allocation.jets import augment_with_jets, jet_rates
from rlv_igc.allocation.sweeps import allocation_sweep_data, NAMED_SWEEPS, named_sweep

__all__ = [
    "Status", "AllocationResult", "allocate_active_set", "allocate_cvxpy", "ATTAIN_RTOL",
    "MAX_ITERATIONS", "rate_limited_box", "rate_box", "sls_solve", "check_inputs", "reduce_problem",
    "finish_allocation",
    "STATUS_OPTIMAL", "STATUS_MAX_ITER", "ERR_NONE", "ERR_NONFINITE", "ERR_ORDER",
    "solve_two_stage", "CLARABEL_SETTINGS", "RETRY_SETTINGS", "PIN_DUAL",
    "allocation_sweep_data", "NAMED_SWEEPS", "named_sweep", "attainable_moment",
    "augment_with_jets", "jet_rates",
]
