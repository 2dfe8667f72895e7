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

"""The Jazzy main() idiom shared by the node and the simulated driver."""

from __future__ import annotations

import argparse
import contextlib
import faulthandler
import math
import os
import signal
import sys
import threading
import time
from typing import Callable, Iterator, Mapping, Optional, Sequence, Tuple

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.task import Future

from .cli import make_parser, strip_ros_args


DDS_PROFILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'fastdds_profile.xml')
# What Jazzy's Fast DDS (2.x) reads for the user's XML; 3.x names the variable FASTDDS_.
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'
_USER_XML_VARIABLES = (PROFILE_VARIABLE, 'FASTDDS_DEFAULT_PROFILES_FILE',
                       'RMW_FASTRTPS_USE_QOS_FROM_XML')
_USER_XML_FILES = ('DEFAULT_FASTRTPS_PROFILES.xml', 'DEFAULT_FASTDDS_PROFILES.xml')
_FASTDDS_RMWS = ('rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')


def choose_dds_profile(environ: Mapping[str, str], cwd: str, enabled: bool = True,
                       profile: str = DDS_PROFILE) -> Tuple[Optional[str], str]:
    """
    Decide whether this process takes the bundled Fast DDS profile (``fastdds_profile.xml``).

    Only where it overrides nothing the user chose: Fast DDS is the middleware
    (``RMW_IMPLEMENTATION`` unset, Jazzy's default, or a Fast DDS one) and no XML of theirs is
    in force (the variables Fast DDS and rmw_fastrtps read, a default-named file in ``cwd``).

    :param profile: the bundled file (a parameter for the tests).
    :return: the file to export in ``FASTRTPS_DEFAULT_PROFILES_FILE`` (None: leave the
        environment alone) and a one-line note saying which and why, for the log.
    """
    if not enabled:
        return None, 'DDS profile: not applied (--no-dds-profile)'
    if environ.get(PROFILE_VARIABLE) == profile:
        return None, f'DDS profile: {profile} (inherited)'
    if not os.path.isfile(profile):
        # Fast DDS would log an XML error and go on with its defaults: say it plainly instead.
        return None, f'DDS profile: not applied ({profile} is missing from the installation)'
    rmw = environ.get('RMW_IMPLEMENTATION', '')
    if rmw and rmw not in _FASTDDS_RMWS:
        return None, f'DDS profile: not applied (RMW_IMPLEMENTATION={rmw} is not Fast DDS)'
    for variable in _USER_XML_VARIABLES:
        if environ.get(variable):
            return None, f"DDS profile: not applied ({variable} is set: the user's XML stands)"
    for name in _USER_XML_FILES:
        if os.path.isfile(os.path.join(cwd, name)):
            return None, f'DDS profile: not applied ({name} in the working directory stands)'
    return profile, f'DDS profile: {profile} (reliable writers: 10 ms NACK suppression)'


def apply_dds_profile(enabled: bool = True) -> str:
    """
    Export the bundled Fast DDS profile for this process if :func:`choose_dds_profile` says so.

    Call it before ``rclpy.init``: Fast DDS reads its XML when the first participant is made.
    Processes this one starts inherit the variable; so ``enabled=False`` (``--no-dds-profile``)
    also drops the bundled profile when it came from a parent process of ours, else the child
    would take it anyway (a user's own XML stays).

    :return: the note of :func:`choose_dds_profile`.
    """
    path, note = choose_dds_profile(os.environ, os.getcwd(), enabled)
    if path is not None:
        os.environ[PROFILE_VARIABLE] = path
    elif not enabled and os.environ.get(PROFILE_VARIABLE) == DDS_PROFILE:
        del os.environ[PROFILE_VARIABLE]
    return note


def make_executor(kind: str, context: Optional[rclpy.Context] = None):
    """Return a SingleThreadedExecutor ('single') or rclpy's EventsExecutor ('events')."""
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def spin_until(executor, done: Optional[Future] = None,
               seconds: Optional[float] = None) -> None:
    """
    Spin until ``done`` completes, ``seconds`` pass or the context shuts down.

    Not ``spin()``: EventsExecutor's ``spin()`` and ``spin_until_future_complete()`` without
    a timeout here delivered nothing and held a core busy. With a timeout the latter
    dispatches in C++ without returning to Python per message: less CPU and lower latency
    than a ``spin_once()`` loop (docs/benchmarks.md, the node under load).
    """
    done = done or Future()
    deadline = math.inf if seconds is None else time.monotonic() + seconds
    try:
        while executor.context.ok() and not done.done():
            left = deadline - time.monotonic()
            if left <= 0.0:
                return
            executor.spin_until_future_complete(done, timeout_sec=min(left, 0.5))
    except ExternalShutdownException:
        pass  # the context was shut down (SIGINT, SIGTERM): the end, as documented
    except _rclpy.RCLError:
        # Shut down between the loop's ok() and the default executor building its next wait
        # set, rclpy raises this instead ("the given context is not valid"; seen once on
        # SIGTERM in the bench's relay): the same end. Any other RCLError is an error.
        if executor.context.ok():
            raise


# A SIGINT this soon after the first is the same request: ``ros2 launch`` forwards its own
# SIGINT to a process group that the terminal's Ctrl-C reached already.
REPEATED_SIGINT_S = 5.0


def quiet_sigint(prog: str = '',
                 repeat_window_s: float = REPEATED_SIGINT_S) -> Callable[[], bool]:
    """
    Make Ctrl-C end rclpy's spin without a KeyboardInterrupt; call before ``rclpy.init``.

    rclpy's handler, installed by ``init``, shuts the context down and then calls the Python
    handler it found. Python's own raises KeyboardInterrupt wherever the main thread is:
    inside rclpy's pybind11 calls (``take_message`` while messages arrive) it surfaced as a
    RuntimeError traceback and exit code 1. This handler only takes note; the shutdown ends
    the spin. A SIGINT within ``repeat_window_s`` of the first is the same request (the
    terminal's and ``ros2 launch``'s); a later one ends a process that does not stop, at
    once, with one line and exit code 130.

    :return: a function telling whether SIGINT has arrived (also before ``rclpy.init``).
    """
    first = []

    def on_sigint(signum, frame):
        now = time.monotonic()
        if not first:
            first.append(now)
        elif now - first[0] > repeat_window_s:
            print(f'{prog or "stewart_fk_node"}: interrupted again while stopping: exiting '
                  'now', file=sys.stderr, flush=True)
            os._exit(130)

    signal.signal(signal.SIGINT, on_sigint)
    return lambda: bool(first)


def end_process_quietly(code: int) -> int:
    """
    Return ``code`` for ``sys.exit``, with SIGINT ignored from now on.

    The interpreter puts the default SIGINT action back while it finalizes, so a repeated
    Ctrl-C (``ros2 launch`` forwards one) that came then would kill the ending process
    (exit -2). Only the executables call this, as the last thing their ``main`` does.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return code


# How long the teardown after the spin (executor, node, context) may take. It takes well under
# a second; rarely, under fast input, the middleware's node teardown never returned, and a
# node that does not end is worse than one that ends without finishing it.
TEARDOWN_S = 3.0


@contextlib.contextmanager
def teardown_deadline(prog: str, code: int, seconds: float = TEARDOWN_S) -> Iterator[None]:
    """End the process with ``code`` and one line if what is inside takes over ``seconds``."""
    def expire() -> None:
        print(f'{prog}: the middleware did not finish tearing the node down in {seconds:g} s: '
              'exiting without it', file=sys.stderr, flush=True)
        os._exit(code)

    timer = threading.Timer(seconds, expire)
    timer.daemon = True
    timer.start()
    # The backstop, should the hang hold the GIL (the timer above then never runs):
    # faulthandler's own thread needs none; it prints where the process hung and exits 1.
    faulthandler.dump_traceback_later(seconds + 2.0, exit=True)
    try:
        yield
    finally:
        timer.cancel()
        faulthandler.cancel_dump_traceback_later()


def run_node(prog: str, description: str, make_node: Callable[[], Node],
             args: Optional[Sequence[str]] = None, default_executor: str = 'single',
             settle: Optional[Callable[[Node], None]] = None,
             options: Optional[argparse.Namespace] = None) -> int:
    """
    Parse ``--help``, init rclpy, spin the node until Ctrl-C, SIGTERM or ``node.done``.

    :param settle: called with the node before the spin, for what acts on the whole process
        (CPU binding, scheduling); its ValueError is a configuration error like the node's.
    :param options: the options parsed already (by :func:`.cli.make_parser` and more), else
        parsed here from ``args``.

    :return: 0, or 2 with a one-line error for a bad configuration (ValueError).
    """
    argv = list(sys.argv if args is None else args)
    code = 0
    if options is None:
        parser = make_parser(prog, description, default_executor)
        options = parser.parse_args(strip_ros_args(argv)[1:])
    profile_note = apply_dds_profile(not options.no_dds_profile)
    interrupted = quiet_sigint(prog)
    rclpy.init(args=argv)
    node = None
    executor = make_executor(options.executor)  # after init: it takes the default context
    try:
        node = make_node()
        node.get_logger().info(profile_note)
        if settle is not None:
            settle(node)
        executor.add_node(node)
        # Nodes that end by themselves complete a Future ``done``; the others never do.
        # A Ctrl-C before init found no context to shut down: it ends the run here.
        if not interrupted():
            spin_until(executor, getattr(node, 'done', None))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        # SIGINT/SIGTERM shut the context down between the executor's ok() check and its
        # next wait set: that is a clean shutdown too. Any other rcl error is not.
        if rclpy.ok():
            raise
    except ValueError as exc:
        print(f'{prog}: configuration error: {exc}', file=sys.stderr)
        code = 2
    finally:
        with teardown_deadline(prog, code):
            executor.shutdown()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    return code
