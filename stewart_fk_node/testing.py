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
Regression tests of one's own package: a recorded bag replayed and held against a reference.

``stewart_fk_replay IN OUT --compare REF`` as a function that returns the report as data,
for a pytest test in the user's package (the README has one to copy)::

    report = replay_and_compare('test/data/run1', 'test/data/run1_poses',
                                params_file='config/my_platform.yaml')
    assert report.passed, report.summary()
"""

from __future__ import annotations

import os
import tempfile
from typing import Optional
import warnings

from .tools.compare import PoseReport


def replay_and_compare(in_bag: str, reference_bag: str, params_file: Optional[str] = None,
                       position_tolerance_m: float = 1e-9, angle_tolerance_rad: float = 1e-9,
                       input_topic: str = 'joint_states', pose_topic: str = 'platform_pose',
                       stats_topic: str = 'stewart_fk_node/solver_stats') -> PoseReport:
    """
    Replay ``in_bag`` with the node's parameters and hold every pose against ``reference_bag``.

    The replay goes to a temporary folder, removed afterwards. What the parameters file says
    twice or names that the node does not have are warned about (``UserWarning``), as every
    loader of the project does.

    :raises ValueError: for a bad parameters file, a bag that cannot be read, or a reference
        without ``pose_topic`` (the message says which).
    """
    from .params.table import defaults
    from .params.file import load_params_file
    from .tools.compare import compare_runs, read_poses, read_statuses
    from .tools.replay import replay, ReplayError
    values = defaults()
    if params_file:
        values.update(load_params_file(
            params_file, warn=lambda text: warnings.warn(text, stacklevel=3)))
    reference = read_poses(reference_bag, pose_topic, 'reference bag')
    reference_solved = read_statuses(reference_bag, stats_topic)
    with tempfile.TemporaryDirectory(prefix='stewart_fk_replay_') as scratch:
        out = os.path.join(scratch, 'replayed')
        try:
            replay(in_bag, out, values, input_topic=input_topic, pose_topic=pose_topic,
                   stats_topic=stats_topic, progress=False)
        except ReplayError as exc:
            raise ValueError(str(exc)) from None
        return compare_runs(read_poses(out, pose_topic), reference, position_tolerance_m,
                            angle_tolerance_rad, read_statuses(out, stats_topic),
                            reference_solved)
