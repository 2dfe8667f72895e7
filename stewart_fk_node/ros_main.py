"""The Jazzy main() idiom shared by the node and the simulated driver."""

from __future__ import annotations

import argparse
import sys
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node


EXECUTORS = ('single', 'events')


def make_executor(kind: str):
    """Return a SingleThreadedExecutor ('single') or rclpy's EventsExecutor ('events')."""
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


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
        done = getattr(node, 'done', None)  # a Future for nodes that end by themselves
        # spin_once in a loop: EventsExecutor.spin() delivered no message here.
        while rclpy.ok() and not (done is not None and done.done()):
            executor.spin_once(timeout_sec=0.1)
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
