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
stewart_fk_replay's command line: one bag (:mod:`.replay`) or many (:mod:`.fleet`).

``--help`` answers before the solver and the bag library load.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='stewart_fk_replay',
        usage='%(prog)s IN_BAG OUT_BAG [--compare REF_BAG] [--truth-topic TOPIC] [options]\n'
              '       %(prog)s IN_BAG --sweep NAME=V1,V2,... [--jobs N] [--plot FILE.png]\n'
              '       %(prog)s --output-dir DIR IN_BAG [IN_BAG ...] [--jobs N] '
              '[--scheduler ADDRESS] [options]',
        description='Solve every sensor_msgs/JointState of a rosbag2 bag (sqlite3, mcap or a '
                    "bare .mcap file) with the node's solver and parameters; write "
                    'platform_pose (PoseStamped, stamps of the inputs), /tf and the per-cycle '
                    'solver stats to a new bag. With --output-dir, many bags in parallel, one '
                    'output bag each.')
    parser.add_argument('bags', nargs='+', metavar='BAG',
                        help='IN_BAG OUT_BAG, or the input bags with --output-dir')
    parser.add_argument('--params-file', help="the node's parameters YAML")
    parser.add_argument('--input-topic', default='joint_states',
                        help='JointState topic (default %(default)s)')
    parser.add_argument('--pose-topic', default='platform_pose',
                        help='output pose topic (default %(default)s)')
    parser.add_argument('--stats-topic', default='stewart_fk_node/solver_stats',
                        help='output solver stats topic (default %(default)s)')
    parser.add_argument('--storage', choices=('sqlite3', 'mcap'), default='mcap',
                        help="output storage (default %(default)s, rosbag2's default)")
    parser.add_argument('--csv', metavar='FILE', default='',
                        help='also one CSV row per input: stamp, pose, status, iterations, '
                             'factorizations, solve time, residual, threshold (one bag)')
    parser.add_argument('--output-dir', metavar='DIR', default='',
                        help='many bags: each input bag to DIR/<its name>')
    parser.add_argument('--jobs', type=int, default=1,
                        help='--output-dir: bags in N local processes (default 1; 0 = one '
                             'per CPU)')
    parser.add_argument('--scheduler', metavar='ADDRESS', default='',
                        help='--output-dir: the bags on this dask.distributed cluster '
                             '(e.g. tcp://10.0.0.5:8786); its workers need this package and '
                             'DIR (pip install "stewart_fk_node[cluster]")')
    parser.add_argument('--compare', metavar='REF_BAG', default='',
                        help="hold every pose against REF_BAG's (an earlier replay or a "
                             'recording), by input stamp: exit 1 when one differs beyond the '
                             'tolerances, is missing, or its status changed')
    parser.add_argument('--truth-topic', metavar='TOPIC', default='',
                        help='hold every pose against a true pose (PoseStamped or '
                             'PoseWithCovarianceStamped) of the input bag, at its stamp')
    parser.add_argument('--position-tolerance', metavar='M', type=float, default=None,
                        help='--compare/--truth-topic: position error allowed, m (compare: '
                             'default 1e-9; truth: reported only unless given)')
    parser.add_argument('--angle-tolerance', metavar='RAD', type=float, default=None,
                        help='--compare/--truth-topic: angle error allowed, rad (as above)')
    parser.add_argument('--sweep', metavar='NAME=V1,V2,...', default='',
                        help='with one IN_BAG: solve it once per value of a settable solver '
                             'parameter (values as ros2 param set reads them); a table per '
                             'value and the recommended one (--jobs runs values in parallel)')
    parser.add_argument('--plot', metavar='FILE.png', default='',
                        help='--sweep: also draw the table into FILE.png')
    parser.add_argument('--report', metavar='FILE.json', default='',
                        help='also write the comparison or the sweep as JSON')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')
    return parser


def _check_comparisons(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Refuse comparison options that cannot work, before anything is replayed."""
    from .compare import is_finite_tolerance
    wanted = args.compare or args.truth_topic
    if args.output_dir and (wanted or args.report):
        parser.error('--compare, --truth-topic and --report go with IN_BAG OUT_BAG')
    if args.report and not (wanted or args.sweep):
        parser.error('--report writes a comparison or a sweep: give --compare, --truth-topic '
                     'or --sweep')
    if args.plot and not args.sweep:
        parser.error('--plot draws a sweep: give --sweep')
    for name in ('position_tolerance', 'angle_tolerance'):
        value = getattr(args, name)
        if value is not None and not is_finite_tolerance(value):
            parser.error(f"--{name.replace('_', '-')} must be a finite value >= 0")


def _compare(args: argparse.Namespace, reference, truth) -> int:
    """Hold the replay's poses against the reference and the truth; print, report, exit."""
    import json
    from .compare import compare_runs, compare_truth, read_poses, read_statuses
    now = read_poses(args.bags[1], args.pose_topic)
    now_solved = read_statuses(args.bags[1], args.stats_topic)
    reports = {}
    if reference is not None:
        poses, solved = reference
        reports['compare'] = compare_runs(
            now, poses, 1e-9 if args.position_tolerance is None else args.position_tolerance,
            1e-9 if args.angle_tolerance is None else args.angle_tolerance, now_solved, solved)
    if truth is not None:
        reports['truth'] = compare_truth(now, truth, list(now_solved), args.position_tolerance,
                                         args.angle_tolerance)
    for report in reports.values():
        print(f'stewart_fk_replay: {report.summary()}')
    if args.report:
        data = {kind: report.as_dict() for kind, report in reports.items()}
        with open(args.report, 'w', encoding='utf-8') as handle:
            json.dump(next(iter(data.values())) if len(data) == 1 else data, handle, indent=2)
    return 0 if all(report.passed for report in reports.values()) else 1


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line entry point."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.sweep:
        return _sweep(parser, args)
    if args.output_dir:
        if args.csv:
            parser.error('--csv writes one file: it goes with IN_BAG OUT_BAG, not --output-dir')
    elif len(args.bags) != 2 or args.jobs != 1 or args.scheduler:
        parser.error('give IN_BAG OUT_BAG, or --output-dir DIR IN_BAG [IN_BAG ...] (with '
                     '--jobs or --scheduler)')
    _check_comparisons(parser, args)
    from .replay_fleet import FleetError, run_batch
    from .replay import check_configuration, format_summary, replay, ReplayError
    from ..params.table import defaults
    from ..params.file import load_params_file, warn_on_stderr
    values = defaults()
    options = {'input_topic': args.input_topic, 'pose_topic': args.pose_topic,
               'stats_topic': args.stats_topic, 'storage': args.storage}
    try:
        if args.params_file:
            values.update(load_params_file(args.params_file,
                                           warn=warn_on_stderr('stewart_fk_replay')))
        if args.output_dir:
            check_configuration(values)  # a bad configuration stops the batch before any bag
            return run_batch(args.bags, args.output_dir, values, options, args.jobs,
                             args.scheduler, not args.no_progress)
        reference, truth = _references(args)
        summary = replay(args.bags[0], args.bags[1], values, progress=not args.no_progress,
                         csv_path=args.csv, **options)
    except (ReplayError, FleetError, ValueError) as exc:
        print(f'stewart_fk_replay: error: {exc}', file=sys.stderr)
        return 2
    print(f'stewart_fk_replay: {format_summary(summary)} -> {args.bags[1]}')
    if reference is None and truth is None:
        return 0
    return _compare(args, reference, truth)


def _sweep(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``IN_BAG --sweep NAME=V1,...``: the table, the recommended value, the report and plot."""
    if len(args.bags) != 1 or args.output_dir or args.compare or args.truth_topic or args.csv:
        parser.error('--sweep takes one IN_BAG (no OUT_BAG, --output-dir, --compare, '
                     '--truth-topic or --csv)')
    import json
    from .replay import ReplayError
    from .sweep import parse_sweep, plot, recommended, report, sweep, table
    from ..params.table import defaults
    from ..params.file import load_params_file, warn_on_stderr
    try:
        name, candidates = parse_sweep(args.sweep)
        values = defaults()
        if args.params_file:
            values.update(load_params_file(args.params_file,
                                           warn=warn_on_stderr('stewart_fk_replay')))
        rows = sweep(args.bags[0], values, name, candidates, args.input_topic, args.jobs)
    except (ReplayError, ValueError) as exc:
        print(f'stewart_fk_replay: error: {exc}', file=sys.stderr)
        return 2
    print(table(name, rows), end='')
    best = recommended(rows)
    print(f'stewart_fk_replay: recommended {name} = {best}' if best is not None else
          f'stewart_fk_replay: no value of {name} solved every input')
    if args.report:
        with open(args.report, 'w', encoding='utf-8') as handle:
            json.dump(report(name, rows), handle, indent=2)
    if args.plot:
        plot(name, rows, args.plot)
    return 0


def _references(args: argparse.Namespace):
    """Read what the poses are held against, before the replay: a bad one stops it."""
    from .compare import read_poses, read_statuses
    reference = truth = None
    if args.compare:
        reference = (read_poses(args.compare, args.pose_topic, 'reference bag'),
                     read_statuses(args.compare, args.stats_topic))
    if args.truth_topic:
        truth = read_poses(args.bags[0], args.truth_topic, 'input bag')
    return reference, truth


if __name__ == '__main__':
    sys.exit(main())
