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


"""
One JointState-to-pose cycle without ROS: :class:`FKPipeline` and what it counts.

The node and the replay tool both run it; the compiled cycle (:mod:`stewart_fk_node.cycle`)
works on its solver and track and hands it every kernel result.
"""

from .fk_pipeline import FKPipeline  # noqa: F401
from .legs import LegMatcher  # noqa: F401
from .outcome import Cycle, FAILURE_STATUSES, REJECT_REASONS  # noqa: F401
from .pose_estimates import (PoseEstimates, Twist, TWIST_FROM_POSES,  # noqa: F401
                             TWIST_FROM_VELOCITY)
from .statistics import percentile, Statistics  # noqa: F401
