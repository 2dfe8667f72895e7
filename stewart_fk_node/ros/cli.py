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
The command lines of the node and the sim, without importing rclpy, numpy or onnxruntime.

``--help`` and the checks that need no DDS answer at once.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from typing import Iterator, List, Sequence

EXECUTORS = ('single', 'events')


def strip_ros_args(argv: Sequence[str]) -> List[str]:
    """
    Return ``argv`` without its ROS arguments, as ``rclpy.utilities.remove_ros_args`` does.

    ROS arguments run from each ``--ros-args`` to the next ``--`` or to the end.
    """
    kept: List[str] = []
    inside = False
    for arg in argv:
        if arg == '--ros-args':
            inside = True
        elif inside and arg == '--':
            inside = False
        elif not inside:
            kept.append(arg)
    return kept


def params_files_of(argv: Sequence[str]) -> List[str]:
    """Return the files of every ``--params-file F`` among the ROS arguments of ``argv``."""
    files: List[str] = []
    inside = False
    for k, arg in enumerate(argv):
        if arg == '--ros-args':
            inside = True
        elif inside and arg == '--':
            inside = False
        elif inside and arg == '--params-file' and k + 1 < len(argv):
            files.append(argv[k + 1])
    return files


def make_parser(prog: str, description: str,
                default_executor: str = 'single') -> argparse.ArgumentParser:
    """Return the options every node executable takes (``--executor``, ``--no-dds-profile``)."""
    parser = argparse.ArgumentParser(
        prog=prog, description=description,
        epilog='ROS arguments follow --ros-args, e.g. --ros-args --params-file F '
               '-r joint_states:=/hw/joint_states -p NAME:=VALUE.')
    parser.add_argument('--executor', choices=EXECUTORS, default=default_executor,
                        help='rclpy executor (default %(default)s; docs/benchmarks.md compares '
                             'them)')
    add_dds_profile_option(parser)
    return parser


def add_dds_profile_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-dds-profile`` (the opt-out of the bundled Fast DDS profile) to ``parser``."""
    parser.add_argument('--no-dds-profile', action='store_true',
                        help='do not apply the bundled Fast DDS profile (fastdds_profile.xml, '
                             'applied only when no Fast DDS XML of your own is configured)')


@contextlib.contextmanager
def exit_on_sigint(message: str, code: int = 130) -> Iterator[None]:
    """
    Make Ctrl-C print ``message`` and end the process at once while inside.

    Loading the solver, onnxruntime and rclpy takes a moment: a Ctrl-C meanwhile ends the
    process with one line, not a traceback from inside an import. Nothing here needs
    cleaning up.
    """
    def stop(signum, frame) -> None:
        print(message, file=sys.stderr, flush=True)
        os._exit(code)

    previous = signal.signal(signal.SIGINT, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
