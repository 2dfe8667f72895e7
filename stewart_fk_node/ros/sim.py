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
stewart_fk_sim: a simulated platform driver.

Publishes sensor_msgs/JointState on ``joint_states`` at ``rate`` Hz (timer-paced) from one of
the trajectories of :mod:`stewart_fk_node.core.trajectories`, and the true pose on
``platform_pose_true`` with the same stamp. Geometry and joint parameters are the node's; with
``true_geometry_error_m`` the simulated platform is built off that geometry, and with
``tracker.rate`` a tracker measures its pose on ``tracker_pose`` (a calibration recording).
"""

from __future__ import annotations

import math
from typing import Any, Dict

from geometry_msgs.msg import PoseStamped
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from sensor_msgs.msg import JointState

from .parameters import declare_from_table
from ..core import FKSolver, Geometry, Status
from ..core.geometry import perturbed
from ..core.trajectories import outside_workspace, sample, TRAJECTORIES
from ..core.transforms import rpy_to_quaternion
from ..params.file import read_params_file
from ..params.table import geometry_from_params, joint_names_of, NODE_NAME
from ..params.topics import SIM_PARAMS
from ..wire import cdr

# The node's parameters the driver takes too (by these prefixes): the platform it simulates.
NODE_PARAMETERS = ('geometry.', 'workspace.', 'joint_names', 'input.length_mode')


def true_poses(geometry: Geometry, trajectory: str, times: np.ndarray):
    """
    Displacements and poses; poses of joint-space motions by a tight FK solve.

    :raises ValueError: naming ``trajectory`` when the motion leaves the workspace bounds of
        ``geometry`` (the node would publish no pose there).
    """
    disp, poses = sample(trajectory, geometry, times)
    if poses is None:
        solver = FKSolver(geometry, tolerance_m=1e-12, max_iterations=50)
        results = [solver.solve(d) for d in disp]
        # A pose outside the bounds is still the legs' pose: it says where the motion went.
        poses = np.array([r.pose if r.success or r.status is Status.OUTSIDE_WORKSPACE
                          else (math.nan,) * 6 for r in results])
    where = outside_workspace(geometry, poses, times)
    if where is not None:
        raise ValueError(f'trajectory: {trajectory!r} leaves the workspace of this platform '
                         f'({where}); choose another (one of {sorted(TRAJECTORIES)}) or widen '
                         'workspace.min/max')
    return disp, poses


class SimNode(Node):
    """The simulated driver node."""

    def __init__(self, autostart: bool = True, **kwargs) -> None:
        super().__init__('stewart_fk_sim', **kwargs)
        sim: Dict[str, Any] = {}
        for name, (default, description) in SIM_PARAMS.items():
            sim[name] = self.declare_parameter(
                name, default, ParameterDescriptor(description=description,
                                                   read_only=True)).value
        values = declare_from_table(self, NODE_PARAMETERS, self._node_file(sim))
        if sim['trajectory'] not in TRAJECTORIES:
            raise ValueError(f'trajectory: one of {sorted(TRAJECTORIES)}, got '
                             f"{sim['trajectory']!r}")
        if not sim['rate'] > 0.0:
            raise ValueError(f"rate: must be > 0 Hz, got {sim['rate']}")
        if sim['reliability'] not in ('reliable', 'best_effort'):
            raise ValueError(f"reliability: 'reliable' or 'best_effort', got "
                             f"{sim['reliability']!r}")
        self.geometry = geometry_from_params(values)
        # The platform as built: its drawing (the node's file) off by a normal error.
        self.true_geometry = perturbed(self.geometry, float(sim['true_geometry_error_m']),
                                       int(sim['true_geometry_seed'])) \
            if sim['true_geometry_error_m'] > 0.0 else self.geometry
        self._names = joint_names_of(values, self.geometry.n_legs)
        self._length_mode = values['input.length_mode']
        self._rate = float(sim['rate'])
        self._duration = float(sim['duration'])
        self._trajectory = sim['trajectory']
        self._noise = float(sim['noise_stddev'])
        self._rng = np.random.default_rng(int(sim['seed']))
        self._frame_id = sim['frame_id']
        # One trajectory period ahead (20 s covers every motion's period), computed once.
        self._block = int(round(20.0 * self._rate))
        self._times = np.arange(self._block) / self._rate
        self._disp, self._poses = true_poses(self.true_geometry, self._trajectory, self._times)
        if self._length_mode == 'length':
            self._disp = self._disp + self.true_geometry.home_lengths
        reliability = (ReliabilityPolicy.RELIABLE if sim['reliability'] == 'reliable'
                       else ReliabilityPolicy.BEST_EFFORT)
        self._joint_pub = self.create_publisher(
            JointState, 'joint_states', QoSProfile(depth=10, reliability=reliability))
        self._true_pub = self.create_publisher(PoseStamped, 'platform_pose_true', 10)
        # Serialized messages, the bytes rclpy would make (test_cdr): a driver's cost per
        # message is on the 2 cores the node under test runs on (the demo).
        self._joint_writer = cdr.JointStateWriter(self._names)
        self._true_writer = cdr.PoseStampedWriter(self._frame_id)
        self._true_pose7 = [(x, y, z, *rpy_to_quaternion(roll, pitch, yaw))
                            for roll, pitch, yaw, x, y, z in self._poses.tolist()]
        self.last_sample = None  # (sec, nanosec, k) of the JointState published last
        self._tracker = _Tracker(self, sim) if sim['tracker.rate'] > 0.0 else None
        self.sent = 0
        self.finished = False
        self.done = Future()  # completes after `duration`
        self._timer = self.create_timer(1.0 / self._rate, self._tick, autostart=autostart)
        self.get_logger().info(
            f"publishing '{self._trajectory}' at {self._rate:g} Hz as {self._length_mode}s "
            f'of {self._names}')

    def _node_file(self, sim: Dict[str, Any]) -> Dict[str, Any]:
        """Return what the node's file gives the node beside this sim (its namespace)."""
        if not sim['node_params_file']:
            return {}
        node_name = self.get_namespace().rstrip('/') + '/' + NODE_NAME
        given = read_params_file(sim['node_params_file'], node_name)
        for duplicate in given.duplicate_warnings():
            self.get_logger().warning(duplicate)
        warning = given.stray_warning()
        if warning:  # the node gets the defaults too, and says the same
            self.get_logger().warning(warning)
        return given.values

    def true_pose(self, k: int) -> np.ndarray:
        """Return the true pose of sample ``k`` of the trajectory's block."""
        return self._poses[k]

    @property
    def joint_names(self) -> list:
        """Return the JointState names it publishes, in leg order."""
        return list(self._names)

    def start(self) -> None:
        """Start publishing (when created with ``autostart=False``)."""
        self._timer.reset()

    def subscribed(self) -> bool:
        """Whether a subscriber of joint_states is matched."""
        return self._joint_pub.get_subscription_count() > 0

    def _tick(self) -> None:
        if self._duration and self.sent >= self._duration * self._rate:
            self.finished = True
            self._timer.cancel()
            self.done.set_result(self.sent)
            return
        k = self.sent % self._block
        sec, nanosec = divmod(self.get_clock().now().nanoseconds, 1_000_000_000)
        positions = self._disp[k]
        if self._noise:
            positions = positions + self._rng.normal(0.0, self._noise, positions.shape)
        self._joint_pub.publish(self._joint_writer.write(sec, nanosec, positions.tolist()))
        self._true_pub.publish(self._true_writer.write(sec, nanosec, *self._true_pose7[k]))
        self.last_sample = (sec, nanosec, k)
        self.sent += 1


class _Tracker:
    """
    A tracker beside the driver: the platform's pose with noise on ``tracker_pose``.

    At ``tracker.rate`` it measures the sample the driver published last, stamped as that
    JointState (a tracker synchronised with the driver), with normal noise per axis
    (``tracker.position_noise_m``) and per roll, pitch and yaw (``tracker.angle_noise_rad``).
    """

    def __init__(self, sim: SimNode, params: Dict[str, Any]) -> None:
        if not params['tracker.position_noise_m'] >= 0.0 or \
                not params['tracker.angle_noise_rad'] >= 0.0:
            raise ValueError('tracker.position_noise_m, tracker.angle_noise_rad: must be >= 0')
        self._sim = sim
        self._noise = np.array([params['tracker.angle_noise_rad']] * 3
                               + [params['tracker.position_noise_m']] * 3)
        self._rng = np.random.default_rng(int(params['seed']) + 1)
        self._writer = cdr.PoseStampedWriter(params['frame_id'])
        self._pub = sim.create_publisher(PoseStamped, 'tracker_pose', 10)
        self._timer = sim.create_timer(1.0 / float(params['tracker.rate']), self._measure)

    def _measure(self) -> None:
        if self._sim.last_sample is None:
            return
        sec, nanosec, k = self._sim.last_sample
        roll, pitch, yaw, x, y, z = self._sim.true_pose(k) + self._rng.normal(0.0, self._noise)
        self._pub.publish(self._writer.write(sec, nanosec, x, y, z,
                                             *rpy_to_quaternion(roll, pitch, yaw)))
