# Copyright 2026 stewart_fk_node developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The numerical core: numpy, C extensions built from Cython (the per-cycle kernel), no ROS."""

from .batch import BatchResult  # noqa: F401
from .engine import StepRule  # noqa: F401
from .geometry import (Geometry, paper_preset, POSE_NAMES, POSE_UNITS,  # noqa: F401
                       symmetric_geometry)
from .kinematics import (euler_rate_matrix, inverse_kinematics, jacobian,  # noqa: F401
                         leg_lengths, Residual, rotation_matrix)
from .methods import Method  # noqa: F401
from .results import FKResult, Status  # noqa: F401
from .solvers import FKSolver, solve_once  # noqa: F401
