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


"""The ``stewart_fk_bench`` executable: its options (``--help`` at once), then :mod:`.main`."""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence


def make_parser() -> argparse.ArgumentParser:
    """Return the bench's options."""
    parser = argparse.ArgumentParser(
        prog='stewart_fk_bench',
        description="Reproduce the paper's tables (Section IV) and compare solvers on this "
                    'machine, printing markdown tables.')
    # One mode per run (the paper's tables without one); each writes its own section.
    modes = parser.add_mutually_exclusive_group()
    parser.add_argument('--quick', action='store_true',
                        help='short runs (under 30 s) for a smoke check')
    parser.add_argument('--rounds', type=int, default=None,
                        help='interleaved rounds per stream comparison (default 3, quick 1)')
    parser.add_argument('--seed', type=int, default=0, help='seed of the random poses')
    parser.add_argument('--no-scipy', action='store_true',
                        help='leave scipy.optimize.root out of Table 5')
    modes.add_argument('--node', action='store_true',
                       help='instead: the node under load from another process, beside a '
                            'bare rclpy relay (driver, system and listener in separate '
                            'processes)')
    parser.add_argument('--node-rate', type=float, default=500.0,
                        help='--node: JointState rate, Hz (default %(default)s)')
    parser.add_argument('--node-seconds', type=float, default=None,
                        help='--node: seconds per run (default 10, quick 3)')
    parser.add_argument('--compare-harness', action='store_true',
                        help='--node: the serialized relay and the node, each measured with '
                             'the current harness and the former one (message-object driver, '
                             'executor listener)')
    parser.add_argument('--systems', metavar='KEY,...', default=None,
                        help='--node: only these systems, in this order (keys of '
                             'load.SYSTEMS, e.g. relay_raw,node_events,'
                             'relay_raw_realtime,node_realtime; default all this machine can '
                             'run)')
    parser.add_argument('--outputs', metavar='SET,...', default='pose',
                        help='--node: measure the node with the listener subscribed to each of '
                             'these sets of outputs: pose, stats, cov_twist, all (default '
                             '%(default)s)')
    modes.add_argument('--fuzz', type=int, metavar='N', default=None,
                       help='instead: N seeded fuzz messages through the pipeline and N/10 '
                            '(at least 10,000) through the node in this process (its '
                            'ROS_DOMAIN_ID); exit status 1 on any problem')
    modes.add_argument('--soak', action='store_true',
                       help='instead: the node stopped for a moment under load, then the long '
                            'load runs, node and bare relay at 500 Hz for 10 min and at 2 kHz '
                            'for 2 min (--quick: a tenth)')
    modes.add_argument('--fleet', action='store_true',
                       help='instead: replay a set of bags with 1 and 2 local workers and on '
                            'a local dask cluster (--quick: fewer, shorter bags)')
    modes.add_argument('--calibration', action='store_true',
                       help='instead: stewart_fk_calibrate on seeded platforms built off their '
                            'drawings, recorded with a noisy tracker: fit time and held-out '
                            'errors (--quick: shorter recordings)')
    modes.add_argument('--startup', action='store_true',
                       help='instead: the command to "listening on" and the memory then, the '
                            'node beside a bare rclpy relay, later and first starts (no '
                            'caches)')
    parser.add_argument('--baseline', metavar='PYTHON', default=None,
                        help='--startup: also the node of the install this Python runs (e.g. '
                             "an earlier version's venv/bin/python), in the same rounds")
    parser.add_argument('--markdown', metavar='FILE', default=None,
                        help="also write this run's tables into FILE (e.g. "
                             'docs/benchmarks.md), replacing the section of this mode only')
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the options, then run the benchmark they choose."""
    argv = sys.argv[1:] if argv is None else list(argv)
    options = make_parser()
    args = options.parse_args(argv)
    from .main import run
    return run(args, options, argv)


if __name__ == '__main__':
    sys.exit(main())
