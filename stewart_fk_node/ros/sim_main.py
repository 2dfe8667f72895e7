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


"""The ``stewart_fk_sim`` executable: its options (``--help`` at once), then :mod:`.sim`."""

from __future__ import annotations

import sys
from typing import Optional, Sequence

from .cli import make_parser, strip_ros_args
from ..params.topics import SIM_PARAMS

PROG = 'stewart_fk_sim'

DESCRIPTION = (
    'Simulated Stewart platform driver: publishes joint_states (sensor_msgs/JointState) at a '
    'rate from a trajectory, and platform_pose_true. Parameters (--ros-args -p NAME:=VALUE): '
    + '; '.join(f'{k} ({d}, default {v!r})' for k, (v, d) in SIM_PARAMS.items())
    + '; and the geometry / joint_names / input.length_mode parameters of stewart_fk_node.')


def main(args: Optional[Sequence[str]] = None) -> int:
    """Parse the options, then run the simulated driver."""
    argv = list(sys.argv if args is None else args)
    options = make_parser(PROG, DESCRIPTION).parse_args(strip_ros_args(argv)[1:])
    from .process import end_process_quietly, run_node
    from .sim import SimNode
    return end_process_quietly(run_node(PROG, DESCRIPTION, SimNode, argv, options=options))


if __name__ == '__main__':
    sys.exit(main())
