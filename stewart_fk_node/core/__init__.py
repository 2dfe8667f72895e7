"""The numerical core: numpy, numba (the compiled per-cycle kernel) and no ROS."""

from .geometry import (Geometry, paper_preset, POSE_NAMES, POSE_UNITS,  # noqa: F401
                       symmetric_geometry)
from .kinematics import (euler_rate_matrix, inverse_kinematics, jacobian,  # noqa: F401
                         leg_lengths, Residual, rotation_matrix)
from .solvers import (FKResult, FKSolver, Method, solve_once, Status,  # noqa: F401
                      StepRule)
