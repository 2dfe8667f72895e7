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
stewart_fk_plot: a replayed or recorded run at a glance, as a PNG (matplotlib).

The pose against time, the iterations and the solve time against time with the threshold in
force, and the solve-time histogram, from a bag's ``/platform_pose`` and
``/stewart_fk_node/solver_stats`` (what ``stewart_fk_replay`` writes, or ``ros2 bag record``
of a live node); ``stewart_fk_demo --plot`` draws its own run the same way.
"""

from __future__ import annotations

from typing import Dict, List, Sequence

import numpy as np

from ..core.transforms import quaternion_to_rpy

POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'
DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'


class Run:
    """A run's poses and per-cycle stats by stamp, gathered one message at a time."""

    def __init__(self) -> None:
        self.pose_ns: List[int] = []
        self.poses: List[Sequence[float]] = []  # roll, pitch, yaw (rad), x, y, z (m)
        self.stats_ns: List[int] = []
        self.iterations: List[float] = []
        self.solve_us: List[float] = []
        self.threshold_m: List[float] = []

    def add_pose(self, stamp_ns: int, position, orientation) -> None:
        """Add a pose from a PoseStamped's position and orientation."""
        self.pose_ns.append(stamp_ns)
        self.poses.append((*quaternion_to_rpy(orientation.x, orientation.y, orientation.z,
                                              orientation.w),
                           position.x, position.y, position.z))

    def add_stats(self, stamp_ns: int, values: Dict[str, str]) -> None:
        """Add one ~/solver_stats status's values (a rejected input has none: skipped)."""
        if not values.get('iterations'):
            return
        self.stats_ns.append(stamp_ns)
        self.iterations.append(float(values['iterations']))
        self.solve_us.append(float(values['solve_time_us']))
        self.threshold_m.append(float(values['threshold_m']))


def read_bag(path: str, pose_topic: str = '/platform_pose',
             stats_topic: str = '/stewart_fk_node/solver_stats') -> Run:
    """
    Read a run from a bag (a folder or a bare .mcap file).

    :raises ValueError: for a bag that cannot be read or holds neither topic.
    """
    from rosbags.rosbag2 import Reader, ReaderError
    from rosbags.typesys import get_typestore, Stores
    store = get_typestore(Stores.ROS2_JAZZY)
    run = Run()
    try:
        with Reader(path) as reader:
            wanted = [c for c in reader.connections if (c.topic, c.msgtype) in (
                (pose_topic, POSE_STAMPED), (stats_topic, DIAGNOSTIC_ARRAY))]
            if not wanted:
                topics = sorted({c.topic for c in reader.connections})
                raise ValueError(f'bag {path!r} has neither {pose_topic} nor {stats_topic} '
                                 f'(topics: {topics})')
            for connection, _, raw in reader.messages(connections=wanted):
                msg = store.deserialize_cdr(raw, connection.msgtype)
                stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                if connection.msgtype == POSE_STAMPED:
                    run.add_pose(stamp, msg.pose.position, msg.pose.orientation)
                elif msg.status:
                    run.add_stats(stamp, {kv.key: kv.value for kv in msg.status[0].values})
    except (ReaderError, OSError) as exc:
        raise ValueError(f'cannot read bag {path!r}: {exc}') from None
    return run


def plot_run(run: Run, path: str, title: str) -> None:
    """Draw ``run`` into the PNG ``path``."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    start = min(run.pose_ns[:1] + run.stats_ns[:1]) if (run.pose_ns or run.stats_ns) else 0
    figure, axes = plt.subplots(3, 2, figsize=(12, 10), constrained_layout=True)
    figure.suptitle(title)
    _pose_panels(axes[0], run, start)
    _solver_panels(axes[1], run, start)
    _histogram(axes[2][0], run)
    _summary(axes[2][1], run)
    figure.savefig(path, dpi=100)
    plt.close(figure)


def _pose_panels(row, run: Run, start: int) -> None:
    t = (np.asarray(run.pose_ns) - start) * 1e-9
    poses = np.asarray(run.poses).reshape(-1, 6)
    for k, name in enumerate(('x', 'y', 'z')):
        row[0].plot(t, poses[:, 3 + k] * 1e3, label=name)
    for k, name in enumerate(('roll', 'pitch', 'yaw')):
        row[1].plot(t, np.degrees(poses[:, k]), label=name)
    for axis, what in zip(row, ('position (mm)', 'orientation (deg)')):
        axis.set_title(f'platform {what.split()[0]}')
        axis.set(xlabel='time (s)', ylabel=what)
        axis.legend(loc='upper right')
        axis.grid(alpha=0.3)


def _solver_panels(row, run: Run, start: int) -> None:
    t = (np.asarray(run.stats_ns) - start) * 1e-9
    iterations = np.asarray(run.iterations)
    row[0].plot(t, iterations, '.', markersize=2, alpha=0.3, label='each input')
    if iterations.size >= 10:
        window = max(1, min(100, iterations.size // 10))
        mean = np.convolve(iterations, np.ones(window) / window, mode='valid')
        row[0].plot(t[window - 1:], mean, color='tab:orange', label=f'mean of {window}')
    row[0].set_title('iterations per input')
    row[0].set(xlabel='time (s)', ylabel='iterations')
    row[0].legend(loc='upper right')
    row[1].plot(t, run.solve_us, '.', markersize=2, label='solve time')
    row[1].set_yscale('log')
    row[1].set_title('solve time and threshold in force')
    row[1].set(xlabel='time (s)', ylabel='solve time (us, log)')
    threshold = row[1].twinx()
    threshold.step(t, run.threshold_m, color='tab:red', where='post', label='threshold')
    threshold.set_yscale('log')
    threshold.set_ylabel('threshold epsilon_max (m)')
    lines = row[1].get_legend_handles_labels()
    more = threshold.get_legend_handles_labels()
    row[1].legend(lines[0] + more[0], lines[1] + more[1], loc='upper right')
    for axis in row:
        axis.grid(alpha=0.3)


def _histogram(axis, run: Run) -> None:
    solve = np.asarray(run.solve_us)
    if solve.size:
        top = np.percentile(solve, 99.5)
        axis.hist(np.clip(solve, 0, top), bins=60, color='tab:blue')
        for q, style in ((50, '--'), (99, ':')):
            axis.axvline(np.percentile(solve, q), color='k', linestyle=style,
                         label=f'p{q} {np.percentile(solve, q):.1f} us')
        axis.legend(loc='upper right')
    axis.set_title('solve time histogram (clipped at p99.5)')
    axis.set(xlabel='solve time (us)', ylabel='inputs')
    axis.grid(alpha=0.3)


def _summary(axis, run: Run) -> None:
    axis.axis('off')
    solve = np.asarray(run.solve_us)
    lines = [f'poses: {len(run.poses)}', f'inputs with stats: {len(run.stats_ns)}']
    if solve.size:
        lines += [f'iterations: mean {np.mean(run.iterations):.3f}, max '
                  f'{int(max(run.iterations))}',
                  f'solve time: median {np.median(solve):.1f} us, p99 '
                  f'{np.percentile(solve, 99):.1f} us, max {solve.max():.1f} us']
    axis.text(0.02, 0.95, '\n'.join(lines), va='top', family='monospace')
