"""The Jazzy main() idiom shared by the node and the simulated driver."""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.task import Future


EXECUTORS = ('single', 'events')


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
    than a ``spin_once()`` loop (README, "The node under load").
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


def run_node(prog: str, description: str, make_node: Callable[[], Node],
             args: Optional[Sequence[str]] = None, default_executor: str = 'single') -> int:
    """
    Parse ``--help``, init rclpy, spin the node until Ctrl-C, SIGTERM or ``node.done``.

    :return: 0, or 2 with a one-line error for a bad configuration (ValueError).
    """
    argv = list(sys.argv if args is None else args)
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument('--executor', choices=EXECUTORS, default=default_executor,
                        help='rclpy executor (default %(default)s; see the README benchmarks)')
    options = parser.parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    rclpy.init(args=argv)
    node = None
    executor = make_executor(options.executor)  # after init: it takes the default context
    try:
        node = make_node()
        executor.add_node(node)
        # Nodes that end by themselves complete a Future ``done``; the others never do.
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
        return 2
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
