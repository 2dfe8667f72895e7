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
The ``stewart_fk_node`` executable: its options, then the node.

``--help`` and ``--check-params`` answer without loading rclpy (and ``--help`` without numpy
or onnxruntime either); a Ctrl-C before the node started ends it with one line, not a
traceback.
"""

from __future__ import annotations

import sys
from typing import Optional, Sequence

from .cli import exit_on_sigint, make_parser, strip_ros_args

PROG = 'stewart_fk_node'
DESCRIPTION = (
    'Forward kinematics of a Stewart platform: subscribes joint_states '
    '(sensor_msgs/JointState), publishes platform_pose (PoseStamped), ~/solver_stats and '
    '/diagnostics. Parameters: config/stewart_fk.yaml lists them all; pass a file with '
    '--ros-args --params-file F.')


def _parser():
    parser = make_parser(PROG, DESCRIPTION, default_executor='events')
    parser.add_argument('--check-params', metavar='FILE',
                        help='check a parameters file as the node reads it (no DDS): exit 0, '
                             'or 2 with "configuration error: ..."')
    parser.add_argument('--node-name', metavar='/NS/NAME', default='/stewart_fk_node',
                        help='with --check-params: check the sections a node of this fully '
                             'qualified name gets (default %(default)s)')
    parser.add_argument('--precompile', action='store_true',
                        help='accepted for old scripts: the solver is compiled when the '
                             'package is built (one line, exit 0)')
    parser.add_argument('--lifecycle', action='store_true',
                        help='a managed node: unconfigured at start, driven through '
                             '~/change_state (configure, activate, deactivate, cleanup, '
                             'shutdown) and ~/get_state')
    return parser


def main(args: Optional[Sequence[str]] = None) -> int:
    """Parse the options; check the parameters or run the node."""
    argv = list(sys.argv if args is None else args)
    options = _parser().parse_args(strip_ros_args(argv)[1:])
    if options.precompile:
        print(f'{PROG}: nothing to precompile: the solver was compiled when the package was '
              'built')
        return 0
    with exit_on_sigint(f'{PROG}: interrupted before the node started'):
        if options.check_params:
            return _check(options.check_params, options.node_name)
        from .process import end_process_quietly
        from .node import run
    return end_process_quietly(run(argv, options))


def _check(path: str, node_name: str) -> int:
    from .check import check_params_file
    try:
        lines = check_params_file(path, node_name)
    except ValueError as exc:
        print(f'{PROG}: configuration error: {exc}', file=sys.stderr)
        return 2
    print('\n'.join(lines))
    return 0


if __name__ == '__main__':
    sys.exit(main())
