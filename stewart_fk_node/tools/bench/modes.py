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
The bench's modes, one class each, as ros2cli gives each verb its class.

A mode has the flag that chooses it (the paper's tables, the default, have none), its
section of the markdown file, its own options and its run. :mod:`.command` parses a command
line with the chosen mode's options only. Each run imports what it measures when it runs,
so ``--help`` answers at once.
"""

from __future__ import annotations

import argparse

from .report import Output


class Mode:
    """
    One benchmark mode (a subclass per mode).

    :cvar flag: the option that chooses it ('' for the default mode).
    :cvar key: its section of the markdown file (``report.SECTIONS``).
    :cvar summary: one line for ``--help``.
    """

    flag = ''
    key = ''
    summary = ''

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add this mode's own options (none by default)."""

    def check(self, args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
        """Refuse option values this mode cannot run with (``parser.error``)."""

    def variant(self, args: argparse.Namespace) -> str:
        """Name the run kept beside this mode's others in the markdown file ('' for one)."""
        return ''

    def run(self, args: argparse.Namespace, out: Output) -> int:
        """Measure, writing each table to ``out``; return the exit status."""
        raise NotImplementedError


class Tables(Mode):
    """The paper's tables (Section IV) and the solver comparisons."""

    key = 'tables'
    summary = "the paper's tables (Section IV) and the solver comparisons (the default)"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument('--seed', type=int, default=0, help='seed of the random poses')
        parser.add_argument('--no-scipy', action='store_true',
                            help='leave scipy.optimize.root out of Table 5')

    def run(self, args: argparse.Namespace, out: Output) -> int:
        from . import tables
        from .cold_floor import cold_floor_section
        from .face import face_section
        from ...core import paper_preset
        rounds = args.rounds or (1 if args.quick else 3)
        seconds = 2.0 if args.quick else 10.0
        count = 100 if args.quick else 400
        geometry, seed = paper_preset(), args.seed
        out(tables.accuracy_section(geometry, count, seed))
        out(tables.table3_section(geometry, count, seed, rounds))
        out(face_section(geometry, seconds, 5 * count, rounds, seed + 5))
        out(cold_floor_section(geometry, 5 * count, seed + 3, rounds, tables.TOLERANCE_M))
        out(tables.node_steps_section(geometry, 4.0 if args.quick else 20.0, rounds))
        out(tables.network_section(geometry, 10_000 if args.quick else 100_000, seed))
        out(tables.table4_section(geometry, seconds, rounds))
        for trajectory in ('actuators_1_3', 'eq23'):
            out(tables.table5_section(geometry, trajectory, seconds, rounds, not args.no_scipy))
        out(tables.replay_section(4.0 if args.quick else 20.0))
        return 0


class Node(Mode):
    """The node under load from other processes, beside a bare rclpy relay."""

    flag = '--node'
    key = 'node'
    summary = ('the node under load from another process, beside a bare rclpy relay (driver, '
               'system and listener in separate processes)')

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument('--node-rate', type=float, default=500.0,
                            help='JointState rate, Hz (default %(default)s)')
        parser.add_argument('--node-seconds', type=float, default=None,
                            help='seconds per run (default 10, quick 3; a long run, e.g. '
                                 '600, shows memory growth in its RSS columns)')
        parser.add_argument('--systems', metavar='KEY,...', default=None,
                            help='only these systems, in this order (keys of load.SYSTEMS, '
                                 'e.g. relay_raw,node_events,relay_raw_realtime,'
                                 'node_realtime; default all this machine can run)')
        parser.add_argument('--outputs', metavar='SET,...', default='pose',
                            help='measure the node with the listener subscribed to each of '
                                 'these sets of outputs: pose, stats, cov_twist, all '
                                 '(default %(default)s)')

    def check(self, args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
        from .load import available_systems, OUTPUT_SETS, SYSTEMS
        if (args.node_seconds is not None and not args.node_seconds > 0) \
                or not args.node_rate > 0:
            parser.error('--node-seconds and --node-rate must be > 0')
        args.output_sets = tuple(key.strip() for key in args.outputs.split(',') if key.strip())
        if not args.output_sets or any(key not in OUTPUT_SETS for key in args.output_sets):
            parser.error(f'--outputs: sets of {", ".join(OUTPUT_SETS)}, got {args.outputs!r}')
        if args.systems is None:
            args.system_keys = tuple(SYSTEMS)
            return
        keys = tuple(key.strip() for key in args.systems.split(',') if key.strip())
        unknown = [key for key in keys if key not in SYSTEMS]
        if unknown or not keys:
            parser.error(f'--systems: unknown {unknown or "(none given)"}; the keys are '
                         f'{", ".join(SYSTEMS)}')
        left_out = [key for key in keys if key not in available_systems(keys)]
        if left_out:
            parser.error(f'--systems: this machine cannot run {left_out} (pinned ones '
                         'need 2 CPUs, real-time ones the right to SCHED_FIFO)')
        args.system_keys = keys

    def variant(self, args: argparse.Namespace) -> str:
        outputs = '' if args.outputs == 'pose' else f', outputs {args.outputs}'
        return f'{args.node_rate:g} Hz{outputs}'

    def run(self, args: argparse.Namespace, out: Output) -> int:
        from .load import node_section
        seconds = args.node_seconds or (3.0 if args.quick else 10.0)
        out(node_section(args.node_rate, seconds, args.rounds or 1, args.system_keys,
                         output_sets=args.output_sets))
        return 0


class Fleet(Mode):
    """A set of bags replayed by one and by two local workers."""

    flag = '--fleet'
    key = 'fleet'
    summary = 'replay a set of bags with 1 and 2 local workers (--quick: fewer, shorter bags)'

    def run(self, args: argparse.Namespace, out: Output) -> int:
        from .fleet import fleet_section
        out(fleet_section(4 if args.quick else 8, 10.0 if args.quick else 120.0,
                          args.rounds or 2))
        return 0


class Calibration(Mode):
    """stewart_fk_calibrate on seeded platforms built off their drawings."""

    flag = '--calibration'
    key = 'calibration'
    summary = ('stewart_fk_calibrate on seeded platforms built off their drawings, recorded '
               'with a noisy tracker: fit time and held-out errors (--quick: shorter recordings)')

    def run(self, args: argparse.Namespace, out: Output) -> int:
        from .calibration import calibration_section
        out(calibration_section(args.quick))
        return 0


class Startup(Mode):
    """The command to "listening on", and the memory then."""

    flag = '--startup'
    key = 'startup'
    summary = ('the command to "listening on" and the memory then, the node beside a bare '
               'rclpy relay, later and first starts (no caches)')

    def run(self, args: argparse.Namespace, out: Output) -> int:
        from .startup import startup_section
        out(startup_section(args.rounds or (2 if args.quick else 5), 1 if args.quick else 3))
        return 0


# In the markdown file's order; the first is the default.
MODES = (Tables(), Node(), Fleet(), Calibration(), Startup())
