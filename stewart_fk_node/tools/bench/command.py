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
The ``stewart_fk_bench`` executable: one mode per run, each with its own options.

``stewart_fk_bench [MODE] [options]``: the mode's flag (:data:`.modes.MODES`; none: the
paper's tables) chooses which options exist, so an option of another mode is refused by
name, and ``stewart_fk_bench MODE --help`` lists that mode's own.
"""

from __future__ import annotations

import argparse
import sys
from typing import Dict, List, Optional, Sequence

from .modes import Mode, MODES
from .report import machine_line, Output, write_section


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
                     'machine, printing markdown tables: ' + mode.summary + '.'),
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


def choose(argv: Sequence[str]) -> Mode:
    """
    Pick the mode the command line's flags name (the default mode without one).

    :raises ValueError: for two modes at once.
    """
    given = {arg.split('=', 1)[0] for arg in argv if arg.startswith('--')}
    chosen = [mode for mode in MODES if mode.flag and mode.flag in given]
    if len(chosen) > 1:
        raise ValueError(f'{" and ".join(mode.flag for mode in chosen)}: one mode per run')
    return chosen[0] if chosen else MODES[0]


def parse(argv: Sequence[str]) -> tuple:
    """Parse a command line: the mode and its options, or exit 2 with a line that says why."""
    try:
        mode = choose(argv)
    except ValueError as exc:
        make_parser(MODES[0]).error(str(exc))
    parser = make_parser(mode)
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
    code = mode.run(args, out)
    if args.markdown:
        command = ' '.join(['stewart_fk_bench', *without_markdown(argv)])
        write_section(args.markdown, mode.key, command, out.text, mode.variant(args))
        print(f'stewart_fk_bench: wrote the {mode.key!r} section of {args.markdown}')
    return code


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
