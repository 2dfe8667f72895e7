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


"""The ``stewart_fk_demo`` executable: its options (``--help`` without rclpy), then the demo."""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from ..params.topics import TRAJECTORY_NAMES
from ..ros.cli import add_dds_profile_option


def parse(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    """Return the demo's options (exit 2 with a usage line for a bad one)."""
    parser = argparse.ArgumentParser(
        prog='stewart_fk_demo',
        description='The main job: stewart_fk_node (own process) fed by the simulated driver '
                    'at 500 Hz on the paper preset with the bundled network, with a live '
                    'status line (rate, error against the true pose, iterations, solve time) '
                    'and a summary.')
    parser.add_argument('--duration', type=float, default=10.0,
                        help='seconds of motion (default %(default)s)')
    parser.add_argument('--trajectory', default=None, choices=TRAJECTORY_NAMES,
                        help="motion of the simulated driver (default eq23, the paper's; "
                             'all_axes with --params-file: it moves within the workspace '
                             "bounds, which the paper's motions may leave)")
    parser.add_argument('--rate', type=float, default=500.0,
                        help='JointState rate, Hz (default %(default)s)')
    parser.add_argument('--params-file', help='parameters for the node and the sim')
    parser.add_argument('--plot', metavar='FILE.png', default=None,
                        help='also draw the run (pose, iterations, solve time) into FILE.png')
    add_dds_profile_option(parser)
    args = parser.parse_args(argv)
    if not args.duration > 0 or not args.rate > 0:
        parser.error('--duration and --rate must be > 0')
    if args.params_file:
        from ..params.file import load_params_file, warn_on_stderr
        try:
            load_params_file(args.params_file, warn=warn_on_stderr('stewart_fk_demo'))
        except ValueError as exc:
            parser.error(f'--params-file: {exc}')
    if args.trajectory is None:
        args.trajectory = 'all_axes' if args.params_file else 'eq23'
    return args


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the options, then run the sim and the node with a live status line."""
    args = parse(argv)
    from .demo import run
    return run(args)


if __name__ == '__main__':
    sys.exit(main())
