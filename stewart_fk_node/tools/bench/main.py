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
stewart_fk_bench: reproduce the paper's tables and compare solvers on this machine.

The command line only: the sections are in :mod:`.tables` (the paper's tables, solver
comparisons), :mod:`.load` (the node under load) and :mod:`.fuzz`.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Callable, NamedTuple, Sequence

from .cold_floor import cold_floor_section
from .face import face_section
from .report import machine_line, Output, write_section
from .tables import (accuracy_section, auto_threshold_section, branch_section, fuzz_section,
                     network_section, node_steps_section, replay_section, table3_section,
                     table4_section, table5_section, TOLERANCE_M)
from ...core import paper_preset


def _fuzz(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Output) -> int:
    if args.fuzz < 1:
        parser.error('--fuzz must be >= 1')
    text, problems = fuzz_section(args.fuzz, max(10_000, args.fuzz // 10), args.seed)
    out(text)
    return 1 if problems else 0


def _soak(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Output) -> int:
    from .load import soak_sections, stall_section
    out(stall_section())
    for section in soak_sections(0.1 if args.quick else 1.0):
        out(section)
    return 0


def _systems(args: argparse.Namespace, parser: argparse.ArgumentParser) -> tuple:
    """Return the --systems keys, checked against what this machine can run."""
    from .load import available_systems, SYSTEMS
    if args.systems is None:
        return tuple(SYSTEMS)
    systems = tuple(key.strip() for key in args.systems.split(',') if key.strip())
    unknown = [key for key in systems if key not in SYSTEMS]
    if unknown or not systems:
        parser.error(f'--systems: unknown {unknown or "(none given)"}; the keys are '
                     f'{", ".join(SYSTEMS)}')
    runnable = available_systems(systems)  # probes SCHED_FIFO once
    left_out = [key for key in systems if key not in runnable]
    if left_out:
        parser.error(f'--systems: this machine cannot run {left_out} (pinned ones '
                     'need 2 CPUs, real-time ones the right to SCHED_FIFO)')
    return systems


def _node(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Output) -> int:
    from .load import node_section
    seconds = args.node_seconds or (3.0 if args.quick else 10.0)
    if not seconds > 0 or not args.node_rate > 0:
        parser.error('--node-seconds and --node-rate must be > 0')
    systems = _systems(args, parser)
    from .load import OUTPUT_SETS
    output_sets = tuple(key.strip() for key in args.outputs.split(',') if key.strip())
    if not output_sets or any(key not in OUTPUT_SETS for key in output_sets):
        parser.error(f'--outputs: sets of {", ".join(OUTPUT_SETS)}, got {args.outputs!r}')
    if args.compare_harness:
        out(node_section(args.node_rate, seconds, args.rounds or 1,
                         ('relay_raw', 'node_events') if args.systems is None else systems,
                         ('current', 'former')))
    else:
        out(node_section(args.node_rate, seconds, args.rounds or 1, systems,
                         output_sets=output_sets))
    return 0


def _tables(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Output) -> int:
    rounds = args.rounds or (1 if args.quick else 3)
    if rounds < 1:
        parser.error('--rounds must be >= 1')
    seconds = 2.0 if args.quick else 10.0
    count = 100 if args.quick else 400
    with_scipy = not args.no_scipy
    if with_scipy:
        try:
            import scipy  # noqa: F401
        except ImportError:
            print('scipy is not installed: Table 5 runs without it', file=sys.stderr)
            with_scipy = False
    geometry = paper_preset()
    out(accuracy_section(geometry, count, args.seed))
    out(table3_section(geometry, count, args.seed, rounds))
    out(face_section(geometry, seconds, 5 * count, rounds, args.seed + 5))
    out(cold_floor_section(geometry, 5 * count, args.seed + 3, rounds, TOLERANCE_M))
    out(node_steps_section(geometry, 4.0 if args.quick else 20.0, rounds))
    out(network_section(geometry, 10_000 if args.quick else 100_000, args.seed))
    out(table4_section(geometry, seconds, rounds))
    for trajectory in ('actuators_1_3', 'eq23'):
        out(table5_section(geometry, trajectory, seconds, rounds, with_scipy))
    out(auto_threshold_section(6.0 if args.quick else 30.0))
    out(branch_section(300 if args.quick else 1500, args.seed))
    out(replay_section(4.0 if args.quick else 20.0))
    return 0


def _calibration(args: argparse.Namespace, parser: argparse.ArgumentParser,
                 out: Output) -> int:
    from .calibration import calibration_section
    out(calibration_section(args.quick))
    return 0


def _fleet(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Output) -> int:
    from .fleet import fleet_section
    out(fleet_section(4 if args.quick else 8, 10.0 if args.quick else 120.0, args.rounds or 2))
    return 0


def _startup(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Output) -> int:
    from .startup import startup_section
    if args.baseline and not os.access(args.baseline, os.X_OK):
        parser.error(f'--baseline: {args.baseline!r} is not an executable Python')
    rounds = args.rounds or (2 if args.quick else 5)
    first_rounds = 1 if args.quick else 3
    out(startup_section(rounds, args.baseline, first_rounds))
    return 0


class Mode(NamedTuple):
    """
    One of the bench's modes: its option, its --markdown section and what it runs.

    :ivar key: the section of the markdown file (report.SECTIONS).
    :ivar chosen: whether the options choose it (at most one does: options.py groups them).
    :ivar run: (args, parser, out) -> exit status; it writes its tables to ``out``.
    """

    key: str
    chosen: Callable[[argparse.Namespace], bool]
    run: Callable[[argparse.Namespace, argparse.ArgumentParser, Output], int]


# In options.py's order; the paper's tables when no other mode is chosen.
MODES = (
    Mode('node', lambda args: args.node, _node),
    Mode('fuzz', lambda args: args.fuzz is not None, _fuzz),
    Mode('soak', lambda args: args.soak, _soak),
    Mode('fleet', lambda args: args.fleet, _fleet),
    Mode('calibration', lambda args: args.calibration, _calibration),
    Mode('startup', lambda args: args.startup, _startup),
    Mode('tables', lambda args: True, _tables),
)


def run(args: argparse.Namespace, parser: argparse.ArgumentParser, argv: Sequence[str]) -> int:
    """
    Run the benchmark the options of :mod:`.options` choose (the paper's tables default).

    :param argv: the command line's arguments, for the command line the tables are written
        with.
    """
    out = Output()
    out(machine_line() + '\n')
    mode = next(mode for mode in MODES if mode.chosen(args))
    key, code = mode.key, mode.run(args, parser, out)
    if args.markdown:
        command = ' '.join(['stewart_fk_bench', *_without_markdown(list(argv))])
        variant = f'{args.node_rate:g} Hz' if args.node else ''
        if args.node and args.outputs != 'pose':
            variant += f', outputs {args.outputs}'
        write_section(args.markdown, key, command, out.text, variant)
        print(f'stewart_fk_bench: wrote the {key!r} section of {args.markdown}')
    return code


def _without_markdown(argv: Sequence[str]) -> list:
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
