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
The ``stewart_fk_bench`` executable: one mode per run, each a class with its own options.

``stewart_fk_bench [MODE] [options]``: the mode's flag (:data:`MODES`; none: the paper's
tables) chooses which options exist, as ros2cli gives each verb its class: an option of
another mode is refused by name, and ``stewart_fk_bench MODE --help`` lists that mode's own.
Each run imports what it measures when it runs, so ``--help`` answers at once.
"""

from __future__ import annotations

import argparse
import sys
from typing import Dict, List, Optional, Sequence

from .report import machine_line, Output, write_section


class Mode:
    """
    One benchmark mode (a subclass per mode; its docstring is its line in ``--help``).

    :cvar flag: the option that chooses it ('' for the default mode).
    :cvar key: its section of the markdown file (``report.SECTIONS``).
    """

    flag = ''
    key = ''

    @property
    def summary(self) -> str:
        """Return the line of ``--help`` that says what this mode measures."""
        return ' '.join(type(self).__doc__.split()).rstrip('.')

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add this mode's own options (none by default)."""

    def check(self, args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
        """Refuse option values this mode cannot run with (``parser.error``)."""

    def variant(self, args: argparse.Namespace) -> str:
        """Name the run kept beside this mode's others in the markdown file ('' for one)."""
        return ''

    def run(self, args: argparse.Namespace, out: Output) -> None:
        """Measure, writing each table to ``out``."""
        raise NotImplementedError


class Tables(Mode):
    """The paper's tables (Section IV) and what the compiled solver costs (the default)."""

    key = 'tables'

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument('--seed', type=int, default=0, help='seed of the random poses')
        parser.add_argument('--no-scipy', action='store_true',
                            help='leave scipy.optimize.root out of Table 5')

    def run(self, args: argparse.Namespace, out: Output) -> None:
        from . import costs, paper
        from ...core import paper_preset
        rounds = args.rounds or (1 if args.quick else 3)
        seconds = 2.0 if args.quick else 10.0
        count = 100 if args.quick else 400
        geometry, seed = paper_preset(), args.seed
        out(paper.accuracy_section(geometry, count, seed))
        out(paper.table3_section(geometry, count, seed, rounds))
        out(costs.face_section(geometry, seconds, 5 * count, rounds, seed + 5))
        out(costs.cold_floor_section(geometry, 5 * count, seed + 3, rounds, paper.TOLERANCE_M))
        out(paper.table4_section(geometry, seconds, rounds))
        for trajectory in ('actuators_1_3', 'eq23'):
            out(paper.table5_section(geometry, trajectory, seconds, rounds, not args.no_scipy))
        out(costs.replay_section(4.0 if args.quick else 20.0))


class Node(Mode):
    """The node under load beside a bare rclpy relay (driver, system, listener: 3 processes)."""

    flag = '--node'
    key = 'node'

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument('--node-rate', type=float, default=500.0,
                            help='JointState rate, Hz (default %(default)s)')
        parser.add_argument('--node-seconds', type=float, default=None,
                            help='seconds per run (default 10, quick 3; a long run, e.g. '
                                 '600, shows memory growth in its RSS columns)')
        parser.add_argument('--systems', metavar='KEY,...', default=None,
                            help='only these systems, in this order (e.g. relay_raw,'
                                 'node_events,relay_raw_realtime,node_realtime; default all '
                                 'this machine can run)')
        parser.add_argument('--outputs', metavar='SET,...', default='pose',
                            help='measure the node with the listener subscribed to each of '
                                 'these sets of outputs: pose, stats, cov_twist, all '
                                 '(default %(default)s)')

    def check(self, args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
        from .node_process import available_systems, OUTPUT_SETS, SYSTEMS
        if not args.node_rate > 0 or not (args.node_seconds is None or args.node_seconds > 0):
            parser.error('--node-seconds and --node-rate must be > 0')
        args.output_sets = _keys(parser, '--outputs', args.outputs, OUTPUT_SETS)
        args.system_keys = _keys(parser, '--systems', args.systems, SYSTEMS)
        left_out = [key for key in args.system_keys
                    if key not in available_systems(args.system_keys)]
        if args.systems and left_out:
            parser.error(f'--systems: this machine cannot run {left_out} (pinned ones '
                         'need 2 CPUs, real-time ones the right to SCHED_FIFO)')

    def variant(self, args: argparse.Namespace) -> str:
        outputs = '' if args.outputs == 'pose' else f', outputs {args.outputs}'
        return f'{args.node_rate:g} Hz{outputs}'

    def run(self, args: argparse.Namespace, out: Output) -> None:
        from .node_process import node_section
        seconds = args.node_seconds or (3.0 if args.quick else 10.0)
        out(node_section(args.node_rate, seconds, args.rounds or 1, args.system_keys,
                         output_sets=args.output_sets))


def _keys(parser: argparse.ArgumentParser, option: str, text: Optional[str],
          known: Dict[str, object]) -> tuple:
    """Return the keys of ``known`` the comma-separated ``text`` names (None: all of them)."""
    if text is None:
        return tuple(known)
    keys = tuple(key.strip() for key in text.split(',') if key.strip())
    unknown = [key for key in keys if key not in known]
    if unknown or not keys:
        parser.error(f'{option}: unknown {unknown or "(none given)"}; the keys are '
                     f'{", ".join(known)}')
    return keys


class Calibration(Mode):
    """stewart_fk_calibrate on platforms built off their drawings: fit time, held-out errors."""

    flag = '--calibration'
    key = 'calibration'

    def run(self, args: argparse.Namespace, out: Output) -> None:
        from .calibration import calibration_section
        out(calibration_section(args.quick))


class Startup(Mode):
    """The command to ready and the memory then, the node beside a bare rclpy relay."""

    flag = '--startup'
    key = 'startup'

    def run(self, args: argparse.Namespace, out: Output) -> None:
        from .node_process import startup_section
        out(startup_section(args.rounds or (2 if args.quick else 5), 1 if args.quick else 3))


# In the markdown file's order; the first is the default.
MODES = (Tables(), Node(), Calibration(), Startup())


def _add_common(parser: argparse.ArgumentParser) -> None:
    """Add the options every mode takes."""
    parser.add_argument('--quick', action='store_true',
                        help='short runs (the tables: under 30 s) for a smoke check')
    parser.add_argument('--rounds', type=int, default=None,
                        help="interleaved rounds per comparison (default: the mode's)")
    parser.add_argument('--markdown', metavar='FILE', default=None,
                        help="also write this run's tables into FILE (e.g. "
                             'docs/benchmarks.md), replacing the section of this mode only')


def make_parser(mode: Mode) -> argparse.ArgumentParser:
    """Return the options of ``mode`` (the default mode's also list every mode's flag)."""
    parser = argparse.ArgumentParser(
        prog='stewart_fk_bench' + (f' {mode.flag}' if mode.flag else ''), allow_abbrev=False,
        description=("Reproduce the paper's tables (Section IV) and compare solvers on this "
                     f'machine, printing markdown tables. This mode: {mode.summary}.'),
        epilog=None if mode.flag else 'Each mode has its own options: stewart_fk_bench '
                                      'MODE --help.')
    if mode.flag:
        parser.add_argument(mode.flag, action='store_true', help=argparse.SUPPRESS)
    else:
        modes = parser.add_argument_group('modes (one per run; none: the tables)')
        for other in MODES:
            if other.flag:
                modes.add_argument(other.flag, action='store_true', help=other.summary)
    _add_common(parser)
    mode.add_arguments(parser.add_argument_group(f'{mode.flag or "the tables"} options'))
    return parser


class _Names:
    """Takes a mode's add_argument calls and keeps only the option strings."""

    def __init__(self) -> None:
        self.options: List[str] = []

    def add_argument(self, *names: str, **_: object) -> None:
        self.options += [name for name in names if name.startswith('-')]


def _options_of(mode: Mode) -> List[str]:
    """Return the option strings ``mode`` adds of its own."""
    names = _Names()
    mode.add_arguments(names)
    return names.options


_OWNER: Dict[str, Mode] = {option: mode for mode in MODES for option in _options_of(mode)}


def parse(argv: Sequence[str]) -> tuple:
    """Parse a command line: the mode and its options, or exit 2 with a line that says why."""
    given = {arg.split('=', 1)[0] for arg in argv if arg.startswith('--')}
    chosen = [mode for mode in MODES if mode.flag and mode.flag in given] or [MODES[0]]
    mode = chosen[0]
    parser = make_parser(mode)
    if len(chosen) > 1:
        parser.error(f'{" and ".join(mode.flag for mode in chosen)}: one mode per run')
    for arg in argv:
        owner = _OWNER.get(arg.split('=', 1)[0])
        if owner is not None and owner is not mode:
            parser.error(f'{arg.split("=", 1)[0]} is an option of '
                         f'{owner.flag or "the tables (no mode)"}, not of '
                         f'{mode.flag or "the tables"}')
    args = parser.parse_args(argv)
    mode.check(args, parser)
    return mode, args


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the options, then run the mode they choose."""
    argv = sys.argv[1:] if argv is None else list(argv)
    mode, args = parse(argv)
    out = Output()
    out(machine_line() + '\n')
    mode.run(args, out)
    if args.markdown:
        command = ' '.join(['stewart_fk_bench', *without_markdown(argv)])
        write_section(args.markdown, mode.key, command, '\n'.join(out), mode.variant(args))
        print(f'stewart_fk_bench: wrote the {mode.key!r} section of {args.markdown}')
    return 0


def without_markdown(argv: Sequence[str]) -> List[str]:
    """Return the command line without --markdown and its file (the section's command)."""
    kept, skip = [], False
    for arg in argv:
        if skip:
            skip = False
        elif arg == '--markdown':
            skip = True
        elif not arg.startswith('--markdown='):
            kept.append(arg)
    return kept


if __name__ == '__main__':
    sys.exit(main())
