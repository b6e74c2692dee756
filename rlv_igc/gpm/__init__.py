"""A general-purpose Gauss pseudospectral method (GPM) on casadi + IPOPT.

Legendre-Gauss collocation with the final state from Gauss quadrature
(Benson et al., JGCD 29(6), 2006; the method of GPOPS), on a multi-segment
mesh with hp-adaptive refinement, exact sparse derivatives, fast warm
re-solves, and costates from the KKT multipliers. Independent of the
vehicle: the reentry problem is built on it in ``rlv_igc.guidance``.

Examples
--------
>>> import numpy as np
>>> from rlv_igc import gpm
>>> ocp = gpm.OptimalControlProblem(
...     1, 1, lambda x, u, t, p: u, x0_bounds=(1.0, 1.0), tf_bounds=(1.0, 1.0),
...     lagrange=lambda x, u, t, p: (x**2 + u**2) / 2)
>>> sol = gpm.solve(ocp, mesh=gpm.Mesh.uniform(1, 8))
>>> sol.success, bool(abs(sol.cost - np.tanh(1.0) / 2) < 1e-6)
(True, True)
"""

from rlv_igc.gpm.driver import REFINE_OPTIONS, solve
from rlv_igc.gpm.guess import Guess
from rlv_igc.gpm.mesh import Mesh
from rlv_igc.gpm.nodes import (barycentric_weights, differentiation_matrix,
                               integration_matrix, interpolation_matrix, lg_nodes)
from rlv_igc.gpm.problem import OptimalControlProblem
from rlv_igc.gpm.refine import estimate_errors, path_violations, refine_mesh
from rlv_igc.gpm.solution import Solution
from rlv_igc.gpm.newton import NEWTON_STATUS, WarmNewton
from rlv_igc.gpm.transcription import (DEFAULT_OPTIONS, METHODS, SUCCESS_STATUSES, WARM_OPTIONS,
                                       GaussPseudospectral)

__all__ = [
    "OptimalControlProblem", "Mesh", "GaussPseudospectral", "Guess", "Solution",
    "solve", "estimate_errors", "path_violations", "refine_mesh", "lg_nodes", "barycentric_weights",
    "interpolation_matrix", "differentiation_matrix", "integration_matrix",
    "DEFAULT_OPTIONS", "WARM_OPTIONS", "SUCCESS_STATUSES", "REFINE_OPTIONS", "METHODS",
    "WarmNewton", "NEWTON_STATUS",
]
