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


"""The ``stewart_fk_plot`` executable: its options (``--help`` at once), then :mod:`.plot`."""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Plot a bag's run into a PNG."""
    parser = argparse.ArgumentParser(
        prog='stewart_fk_plot',
        description='Plot a replayed or recorded run: the pose, iterations and solve time '
                    'against time with the threshold in force, and the solve-time histogram.')
    parser.add_argument('bag', metavar='BAG', help='a bag folder or a bare .mcap file')
    parser.add_argument('-o', '--output', default='stewart_fk_run.png',
                        help='the PNG to write (default %(default)s)')
    parser.add_argument('--pose-topic', default='/platform_pose')
    parser.add_argument('--stats-topic', default='/stewart_fk_node/solver_stats')
    args = parser.parse_args(argv)
    from .plot import plot_run, read_bag
    try:
        run = read_bag(args.bag, args.pose_topic, args.stats_topic)
    except ValueError as exc:
        print(f'stewart_fk_plot: error: {exc}', file=sys.stderr)
        return 2
    if not run.poses and not run.stats_ns:
        print(f'stewart_fk_plot: error: {args.bag!r} holds no pose and no solved input',
              file=sys.stderr)
        return 2
    plot_run(run, args.output, f'{args.bag}: {len(run.poses)} poses')
    print(f'stewart_fk_plot: wrote {args.output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
