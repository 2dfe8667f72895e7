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
Seeded random JointState contents for fuzzing the node and the pipeline.

Each message is (names, positions): valid motion samples mixed with every kind of bad input
(random, missing, extra or duplicate names, wrong counts, NaN, inf, huge, tiny and negative
values, reachable-looking but inconsistent lengths), reproducible from the seed.
"""

from __future__ import annotations

import math
import time
from typing import Dict, Iterator, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from stewart_fk_node.core import Geometry, inverse_kinematics
from stewart_fk_node.core.transforms import quaternion_to_rpy

Message = Tuple[List[str], List[float]]

KINDS = ('valid', 'shuffled', 'random_names', 'missing', 'extra', 'duplicate', 'count',
         'nan', 'inf', 'huge', 'tiny', 'negative', 'noise', 'empty')


def messages(geometry: Geometry, names: Sequence[str], count: int, seed: int
             ) -> Iterator[Tuple[str, Message]]:
    """Yield ``count`` (kind, message) pairs; about a third are valid poses."""
    rng = np.random.default_rng(seed)
    names = list(names)
    n = len(names)
    poses = geometry.random_poses(count, rng)
    valid = inverse_kinematics(geometry, poses)
    for k in range(count):
        good = valid[k].tolist()
        kind = KINDS[int(rng.integers(len(KINDS)))] if rng.random() > 0.3 else 'valid'
        if kind == 'valid':
            yield kind, (list(names), good)
        elif kind == 'shuffled':
            order = rng.permutation(n)
            yield kind, ([names[i] for i in order], [good[i] for i in order])
        elif kind == 'random_names':
            yield kind, ([f'j{int(v)}' for v in rng.integers(0, 1000, n)], good)
        elif kind == 'missing':
            drop = int(rng.integers(n))
            yield kind, (names[:drop] + names[drop + 1:], good[:drop] + good[drop + 1:])
        elif kind == 'extra':
            yield kind, (names + ['gripper'], good + [0.0])
        elif kind == 'duplicate':
            yield kind, (names[:-1] + [names[0]], good)
        elif kind == 'count':
            m = int(rng.integers(0, 2 * n + 1))
            yield kind, (list(names), rng.uniform(-1, 1, m).tolist())
        elif kind in ('nan', 'inf'):
            bad = list(good)
            bad[int(rng.integers(n))] = math.nan if kind == 'nan' else -math.inf * rng.choice(
                [-1, 1])
            yield kind, (list(names), bad)
        elif kind == 'huge':
            yield kind, (list(names), (rng.choice([-1, 1], n) * 10.0 ** rng.uniform(
                3, 300, n)).tolist())
        elif kind == 'tiny':
            yield kind, (list(names), (rng.choice([-1, 1], n) * 10.0 ** rng.uniform(
                -300, -10, n)).tolist())
        elif kind == 'negative':
            yield kind, (list(names), (-geometry.home_lengths * rng.uniform(
                0.5, 3.0, n)).tolist())
        elif kind == 'noise':
            yield kind, (list(names), (np.asarray(good) + rng.normal(
                0, 10.0 ** rng.uniform(-6, -0.5), n)).tolist())
        else:
            yield kind, ([], [])


class Report(NamedTuple):
    """
    What a fuzz run found; it passes when ``problems`` is empty.

    :ivar messages: inputs sent; ``kinds``: how many of each kind.
    :ivar poses: poses solved (pipeline) or received (live node).
    :ivar expected_poses: poses the pipeline solves of the same sequence offline.
    :ivar rejected: inputs rejected before solving; ``failures``: solves that failed.
    :ivar max_residual_m: the largest max |l_i(pose) - input_i| of a pose, m (pipeline).
    :ivar problems: each violation, described (at most 20 kept, ``problem_count`` all).
    """

    messages: int
    kinds: Dict[str, int]
    poses: int
    expected_poses: int
    rejected: int
    failures: int
    max_residual_m: float
    problems: List[str]
    problem_count: int
    seconds: float


class _Problems(list):
    def __init__(self) -> None:
        super().__init__()
        self.count = 0

    def add(self, text: str) -> None:
        self.count += 1
        if len(self) < 20:
            self.append(text)


def _pose_problem(geometry: Geometry, pose: np.ndarray) -> str:
    """Return why a published pose (roll, pitch, yaw rad, x, y, z m) is wrong, or ''."""
    if not np.all(np.isfinite(pose)):
        return f'non-finite pose {pose.tolist()}'
    if not geometry.in_workspace(pose):  # the bounds the solver holds its poses to
        return f'pose outside the workspace {pose.tolist()}'
    return ''


def check_pipeline(pipeline, count: int, seed: int, tolerance_m: float = 1e-8) -> Report:
    """
    Run ``count`` seeded messages through an :class:`FKPipeline`; check every outcome.

    A solved pose must be finite, inside the workspace and reproduce its input (max leg
    residual <= ``tolerance_m``, whatever came before); a valid or shuffled input must be
    solved; anything else must be rejected or failed with a message.
    """
    geometry = pipeline.geometry
    configured = list(pipeline.joint_names)
    problems = _Problems()
    kinds: Dict[str, int] = dict.fromkeys(KINDS, 0)
    solved = 0
    worst = 0.0
    start = time.perf_counter()
    for k, (kind, (names, positions)) in enumerate(messages(geometry, configured, count,
                                                            seed)):
        kinds[kind] += 1
        cycle = pipeline.process(names, positions, k)
        if cycle.success:
            solved += 1
            pose = np.asarray(cycle.result.pose, dtype=float)
            why = _pose_problem(geometry, pose)
            if not why and (sorted(names) != sorted(configured)
                            or len(positions) != len(names)):
                why = 'solved an input whose names or count are not the configured legs'
            if not why:
                ordered = [positions[names.index(n)] for n in configured]
                residual = float(np.max(np.abs(inverse_kinematics(geometry, pose)
                                               - ordered)))
                worst = max(worst, residual)
                if residual > tolerance_m:
                    why = f'pose does not solve its input (residual {residual:.3g} m)'
            if why:
                problems.add(f'message {k} ({kind}): {why}')
        elif kind in ('valid', 'shuffled'):
            problems.add(f'message {k} ({kind}) not solved: {cycle.message}')
        elif not cycle.message:
            problems.add(f'message {k} ({kind}) refused without a message')
    stats = pipeline.stats
    return Report(count, kinds, solved, solved, stats.total_rejected, stats.total_failures,
                  worst, list(problems), problems.count, time.perf_counter() - start)


class _LiveRig:
    """The node and a probe in one rclpy context of their own: publish, spin, collect poses."""

    def __init__(self, domain_id: Optional[int], burst: int) -> None:
        import rclpy
        from geometry_msgs.msg import PoseStamped
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from stewart_fk_node.ros.node import StewartFKNode
        self._rclpy = rclpy
        self._message = JointState
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.executor = SingleThreadedExecutor(context=self.context)
        self._nodes = []
        self.poses: List[PoseStamped] = []
        try:
            self.node = StewartFKNode(context=self.context, parameter_overrides=[
                Parameter('input.queue_depth', value=max(1000, 2 * burst))])
            self._nodes.append(self.node)
            probe = rclpy.create_node('fuzz_probe', context=self.context)
            self._nodes.append(probe)
        except BaseException:
            self.close()
            raise
        for each in self._nodes:
            self.executor.add_node(each)
        probe.create_subscription(PoseStamped, 'platform_pose', self.poses.append, 10 * burst)
        self._pub = probe.create_publisher(JointState, 'joint_states', QoSProfile(
            depth=2 * burst, reliability=ReliabilityPolicy.RELIABLE))
        self._node_pose_pubs = [pub for pub in self.node.publishers
                                if pub.topic_name.endswith('platform_pose')]

    def matched(self) -> bool:
        """Whether the probe's publisher and subscriber both see the node."""
        return self._pub.get_subscription_count() > 0 and all(
            pub.get_subscription_count() > 0 for pub in self._node_pose_pubs)

    def handled(self) -> int:
        """Return how many inputs the node has solved, failed or rejected."""
        stats = self.node.pipeline.stats
        return stats.total_solves + stats.total_failures + stats.total_rejected

    def publish(self, names: Sequence[str], positions: Sequence[float], sec: int) -> None:
        """Publish one JointState stamped ``sec``."""
        msg = self._message(name=list(names), position=[float(v) for v in positions])
        msg.header.stamp.sec = sec
        self._pub.publish(msg)

    def spin_until(self, condition, timeout: float) -> bool:
        """Spin until ``condition()`` or ``timeout`` s; return ``condition()``."""
        deadline = time.monotonic() + timeout
        while not condition() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
        return condition()

    def close(self) -> None:
        """Destroy the nodes and the context."""
        for each in self._nodes:
            self.executor.remove_node(each)
            each.destroy_node()
        self.executor.shutdown()
        self._rclpy.try_shutdown(context=self.context)


def _check_poses(geometry: Geometry, poses, problems: _Problems, start: int) -> int:
    """Add a problem for each received pose from ``start`` on that is wrong; return the end."""
    for msg in poses[start:]:
        q = msg.pose.orientation
        p = msg.pose.position
        why = _pose_problem(geometry, np.array([*quaternion_to_rpy(q.x, q.y, q.z, q.w),
                                                p.x, p.y, p.z]))
        if why:
            problems.add(f'pose of stamp {msg.header.stamp.sec}: {why}')
    return len(poses)


def check_live_node(count: int, seed: int, domain_id: Optional[int] = None,
                    burst: int = 50) -> Report:
    """
    Publish ``count`` seeded JointStates to a :class:`StewartFKNode` in this process.

    Real rclpy: its own context (on ``domain_id``, else ROS_DOMAIN_ID), the node with a
    queue deep enough for a burst, a reliable publisher and a pose subscriber. Bursts of
    ``burst`` messages, each awaited until the node has handled all of it, so nothing may
    be dropped: the poses received must be exactly those the pipeline solves of the same
    sequence offline, each finite and inside the workspace.
    """
    from stewart_fk_node.guess.network import load_initial_guess
    from stewart_fk_node.params.table import defaults
    from stewart_fk_node.pipeline import FKPipeline

    rig = _LiveRig(domain_id, burst)
    try:
        if not rig.spin_until(rig.matched, 20.0):
            raise RuntimeError('the node and the probe never matched')
        geometry = rig.node.pipeline.geometry
        offline = FKPipeline(defaults(), initial_guess=load_initial_guess('', geometry)[0])
        problems = _Problems()
        kinds: Dict[str, int] = dict.fromkeys(KINDS, 0)
        expected = checked = 0
        start = time.perf_counter()
        for k, (kind, (names, positions)) in enumerate(messages(
                geometry, rig.node.pipeline.joint_names, count, seed)):
            kinds[kind] += 1
            expected += offline.process(names, positions, k).success
            rig.publish(names, positions, k)
            if k % burst == burst - 1 or k == count - 1:
                if not rig.spin_until(lambda: rig.handled() == k + 1, 30.0):
                    problems.add(f'the node handled {rig.handled()} of {k + 1} messages')
                    break
                checked = _check_poses(geometry, rig.poses, problems, checked)
        rig.spin_until(lambda: len(rig.poses) >= expected, 30.0)
        rig.executor.spin_once(timeout_sec=0.3)  # and nothing more comes
        _check_poses(geometry, rig.poses, problems, checked)
        if len(rig.poses) != expected:
            problems.add(f'{len(rig.poses)} poses received, {expected} expected')
        stats = rig.node.pipeline.stats
        return Report(count, kinds, len(rig.poses), expected, stats.total_rejected,
                      stats.total_failures, float('nan'), list(problems), problems.count,
                      time.perf_counter() - start)
    finally:
        rig.close()
