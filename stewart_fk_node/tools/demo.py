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
stewart_fk_demo: the main job on the embedded default (paper preset, bundled network).

Starts stewart_fk_node in its own process (as a launch file would), runs the simulated driver
in this one, and prints a live status line: input rate, error against the true pose,
iterations and solve time; then a summary. Ends after --duration or on Ctrl-C.
"""

from __future__ import annotations

import argparse
import math
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from .plot import plot_run, Run
from ..core.transforms import quaternion_to_rpy
from ..ros.process import apply_dds_profile, quiet_sigint
from ..ros.sim import SimNode

Stamp = Tuple[int, int]


def _vector(msg: PoseStamped) -> np.ndarray:
    q, p = msg.pose.orientation, msg.pose.position
    return np.array([*quaternion_to_rpy(q.x, q.y, q.z, q.w), p.x, p.y, p.z])


def _ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


class Monitor(Node):
    """Pairs each solved pose with the sim's true pose by stamp; keeps the figures."""

    def __init__(self, record: bool = False, **kwargs) -> None:
        super().__init__('stewart_fk_demo_monitor', **kwargs)
        self.run = Run() if record else None  # every pose and stats, for --plot
        self._truth: Dict[Stamp, np.ndarray] = {}
        self.poses = 0
        self.max_angle_err = 0.0
        self.max_position_err = 0.0
        self.iterations: List[int] = []
        self.simplified_iterations: List[int] = []
        self.solve_us: List[float] = []
        self.failures = 0
        self.last_failure = ''
        self.create_subscription(PoseStamped, 'platform_pose', self._on_pose, 100)
        self.create_subscription(PoseStamped, 'platform_pose_true', self._on_truth, 100)
        self.create_subscription(DiagnosticArray, 'stewart_fk_node/solver_stats',
                                 self._on_stats, 100)

    @staticmethod
    def _key(msg) -> Stamp:
        return msg.header.stamp.sec, msg.header.stamp.nanosec

    def _on_truth(self, msg: PoseStamped) -> None:
        self._truth[self._key(msg)] = _vector(msg)
        if len(self._truth) > 5000:  # poses never answered: drop the oldest
            for key in sorted(self._truth)[:1000]:
                del self._truth[key]

    def _on_pose(self, msg: PoseStamped) -> None:
        self.poses += 1
        if self.run is not None:
            self.run.add_pose(_ns(msg), msg.pose.position, msg.pose.orientation)
        truth = self._truth.pop(self._key(msg), None)
        if truth is None:
            return
        err = np.abs(_vector(msg) - truth)
        self.max_angle_err = max(self.max_angle_err, float(err[:3].max()))
        self.max_position_err = max(self.max_position_err, float(err[3:].max()))

    def _on_stats(self, msg: DiagnosticArray) -> None:
        status = msg.status[0]
        values = {kv.key: kv.value for kv in status.values}
        if self.run is not None:
            self.run.add_stats(_ns(msg), values)
        if values.get('iterations'):
            self.iterations.append(int(values['iterations']))
            self.simplified_iterations.append(int(values['simplified_iterations']))
            self.solve_us.append(float(values['solve_time_us']))
        if status.level != status.OK:
            self.failures += 1
            self.last_failure = status.message

    def line(self, elapsed: float, sent: int, rate: float) -> str:
        """Return the one-line status."""
        recent = self.solve_us[-1000:]
        its = self.iterations[-1000:]
        simp = self.simplified_iterations[-1000:]
        solve = (f'{np.median(recent):5.1f} us (p99 {np.percentile(recent, 99):5.1f})'
                 if recent else '   - ')
        return (f't {elapsed:5.1f} s | rate {rate:6.1f} Hz | poses {self.poses}/{sent} | '
                f'error {self.max_position_err * 1e3:.1e} mm, '
                f'{math.degrees(self.max_angle_err):.1e} deg | iterations '
                f'{np.mean(its) if its else 0:.2f} '
                f'(simplified {np.mean(simp) if simp else 0:.2f})'
                f' | solve {solve} | failures {self.failures}')


def _node_command(params_file: Optional[str], dds_profile: bool = True) -> List[str]:
    command = [sys.executable, '-m', 'stewart_fk_node.ros.node_main']
    if not dds_profile:
        command.append('--no-dds-profile')
    command += ['--ros-args', '--log-level', 'warn']
    if params_file:
        command += ['--params-file', params_file]
    return command


def _wait_for_node(executor, sim: SimNode, monitor: Monitor,
                   node_proc: subprocess.Popen) -> str:
    """Spin until the node and the sim see each other; return '' or why they did not."""
    deadline = time.monotonic() + 30.0
    while not sim.subscribed() or monitor.count_publishers('platform_pose') == 0:
        executor.spin_once(timeout_sec=0.05)
        if node_proc.poll() is not None:
            return f'the node exited ({node_proc.returncode})'
        if time.monotonic() > deadline:
            return 'the node did not connect in 30 s'
    # Discovery is two-way: give the node's publishers time to match the monitor too.
    settle = time.monotonic() + 1.0
    while time.monotonic() < settle:
        executor.spin_once(timeout_sec=0.05)
    return ''


def _run_motion(executor, sim: SimNode, monitor: Monitor, interactive: bool) -> float:
    """Start the sim, print the status line until it ends, drain; return the seconds."""
    sim.start()
    start = last_print = time.monotonic()
    last_sent = 0
    while not sim.finished:
        executor.spin_once(timeout_sec=0.01)
        now = time.monotonic()
        if now - last_print >= 0.5:
            rate = (sim.sent - last_sent) / (now - last_print)
            last_sent, last_print = sim.sent, now
            text = monitor.line(now - start, sim.sent, rate)
            print('\r' + text if interactive else text, end='' if interactive else '\n',
                  flush=True)
    drain = time.monotonic() + 1.0
    while time.monotonic() < drain and monitor.poses < sim.sent - monitor.failures:
        executor.spin_once(timeout_sec=0.01)
    return time.monotonic() - start


def _stop(node_proc: subprocess.Popen) -> None:
    """Stop the node as Ctrl-C would; kill it if it does not end in 10 s."""
    if node_proc.poll() is None:
        node_proc.send_signal(signal.SIGINT)
        try:
            node_proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            node_proc.kill()


def run(args: argparse.Namespace) -> int:
    """Run sim + node for --duration seconds with a live status line (options of demo_main)."""
    apply_dds_profile(not args.no_dds_profile)  # for the sim here and the node it starts
    node_proc = subprocess.Popen(_node_command(args.params_file, not args.no_dds_profile))
    interrupted = quiet_sigint()  # Ctrl-C shuts the context down: the loops below end
    rclpy.init()
    executor = SingleThreadedExecutor()
    monitor = Monitor(record=bool(args.plot))
    overrides = [Parameter('rate', value=args.rate),
                 Parameter('trajectory', value=args.trajectory),
                 Parameter('duration', value=args.duration),
                 Parameter('node_params_file', value=args.params_file or '')]
    sim = SimNode(autostart=False, parameter_overrides=overrides)
    executor.add_node(monitor)
    executor.add_node(sim)
    interactive = sys.stdout.isatty()
    start = time.monotonic()
    try:
        if interrupted():
            raise ExternalShutdownException  # before init: no context was there to shut down
        problem = _wait_for_node(executor, sim, monitor, node_proc)
        if problem:
            print(f'stewart_fk_demo: {problem}', file=sys.stderr)
            return 1
        print(f'stewart_fk_demo: {args.trajectory} at {args.rate:g} Hz for '
              f'{args.duration:g} s (Ctrl-C stops)')
        start = time.monotonic()
        elapsed = _run_motion(executor, sim, monitor, interactive)
        if interactive:
            print()
        print(summary(monitor, sim.sent, elapsed))
        if args.plot:
            plot_run(monitor.run, args.plot, f'stewart_fk_demo: {args.trajectory} at '
                     f'{args.rate:g} Hz, {monitor.poses} poses')
            print(f'stewart_fk_demo: wrote {args.plot}')
        # Every input answered, and at least one pose: a run that solved nothing failed.
        return 1 if monitor.poses + monitor.failures < sim.sent or not monitor.poses else 0
    except (KeyboardInterrupt, ExternalShutdownException, _rclpy.RCLError) as exc:
        # RCLError: the shutdown came between an ok() check and the next wait set.
        if isinstance(exc, _rclpy.RCLError) and rclpy.ok():
            raise
        if interactive:
            print()
        print(summary(monitor, sim.sent, time.monotonic() - start) if sim.sent else
              'stopped before the motion started')
        return 0
    finally:
        executor.shutdown()
        sim.destroy_node()
        monitor.destroy_node()
        rclpy.try_shutdown()
        _stop(node_proc)


def summary(monitor: Monitor, sent: int, elapsed: float) -> str:
    """Return the end-of-run summary."""
    lines = [f'summary: {sent} inputs in {elapsed:.1f} s, {monitor.poses} poses, '
             f'{monitor.failures} failures'
             + (f' (last: {monitor.last_failure})' if monitor.failures else '')]
    if monitor.solve_us:
        solve = np.asarray(monitor.solve_us)
        lines.append(f'  max error against the true pose: {monitor.max_position_err * 1e3:.2e}'
                     f' mm, {math.degrees(monitor.max_angle_err):.2e} deg')
        lines.append(f'  iterations per cycle: mean {np.mean(monitor.iterations):.3f} '
                     f'(simplified Newton {np.mean(monitor.simplified_iterations):.3f}), max '
                     f'{max(monitor.iterations)}')
        lines.append(f'  solve time: median {np.median(solve):.1f} us, p99 '
                     f'{np.percentile(solve, 99):.1f} us, max {solve.max():.1f} us')
    return '\n'.join(lines)
