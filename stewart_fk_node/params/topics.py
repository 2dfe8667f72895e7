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
The node's topics as data: the names the node creates them under, and the README's table.

Relative names, so namespaces and remaps work; ``~/`` is private to the node's name.
"""

from __future__ import annotations

from typing import NamedTuple


# The simulated driver's motions (core.trajectories.TRAJECTORIES), named here so that the
# command lines list them without loading the numerical core.
TRAJECTORY_NAMES = ('actuators_1_3', 'all_axes', 'eq23', 'steps')


# The simulated driver's own parameters: name -> (default, meaning).
SIM_PARAMS = {
    'rate': (500.0, 'publish rate (Hz)'),
    'trajectory': ('eq23', f'one of {list(TRAJECTORY_NAMES)}, within the workspace of the '
                           "node's platform (the paper's motions mapped onto it)"),
    'duration': (0.0, 'stop after this many seconds (0: run until stopped)'),
    'noise_stddev': (0.0, 'Gaussian noise added to each position (m)'),
    'seed': (0, 'seed of the noise'),
    'reliability': ('reliable', "QoS of joint_states: 'reliable' or 'best_effort'"),
    'frame_id': ('stewart_base', 'frame of the true pose'),
    'true_geometry_error_m': (0.0, 'the simulated platform differs from its file: every '
                              'joint coordinate and home length off by a normal error of '
                              'this size (m)'),
    'true_geometry_seed': (0, 'the seed of that error'),
    'tracker.rate': (0.0, 'Hz of a measured pose on tracker_pose (PoseStamped, base frame), '
                          '0 = none'),
    'tracker.position_noise_m': (2e-5, 'its noise per axis (m)'),
    'tracker.angle_noise_rad': (3.5e-5, 'its noise per angle (rad)'),
    'node_params_file': ('', "the node's parameters file: the platform (geometry, "
                             'joint_names, input.length_mode) from the sections that apply '
                             'to stewart_fk_node in this namespace'),
}


class Topic(NamedTuple):
    """
    One topic of ``stewart_fk_node``.

    :ivar name: as the node creates it.
    :ivar msg_type: the ROS 2 message type.
    :ivar direction: 'in' or 'out'.
    :ivar meaning: one line for the README.
    """

    name: str
    msg_type: str
    direction: str
    meaning: str


JOINT_STATES = Topic(
    'joint_states', 'sensor_msgs/msg/JointState', 'in',
    'actuator values in `position` (m), matched to legs by name (`joint_names`); optional '
    '`velocity`; sensor-data QoS, so reliable and best-effort drivers both connect')
PLATFORM_POSE = Topic(
    'platform_pose', 'geometry_msgs/msg/PoseStamped', 'out',
    'one per solved input, stamped like it, in `frame_id`')
PLATFORM_POSE_COV = Topic(
    'platform_pose_cov', 'geometry_msgs/msg/PoseWithCovarianceStamped', 'out',
    'the pose with its covariance from the actuator noise `input.length_stddev` (first '
    "order; within 0.4 % of the exact Jacobian's), while subscribed")
PLATFORM_TWIST = Topic(
    'platform_twist', 'geometry_msgs/msg/TwistStamped', 'out',
    'velocity in base-frame axes: linear = rate of the platform origin, angular = angular '
    "velocity; from the input's `velocity` (within 0.2 %), else from pose differences; "
    'while subscribed')
SOLVER_STATS = Topic(
    '~/solver_stats', 'diagnostic_msgs/msg/DiagnosticArray', 'out',
    'one per input, stamped like it, while subscribed: the keys below')
MARKERS = Topic(
    '~/markers', 'visualization_msgs/msg/MarkerArray', 'out',
    'the legs (LINE_LIST B_i -> R A_i + Q) and the base and platform outlines in `frame_id`, '
    'at most 30 a second, while subscribed')
TF = Topic(
    '/tf', 'tf2_msgs/msg/TFMessage', 'out',
    '`frame_id` -> `platform_frame_id` per pose, stamped like the input (where tf2_msgs is '
    'installed; `tf.publish`)')
DIAGNOSTICS = Topic(
    '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', 'out',
    "one status every `diagnostics.period`, diagnostic_updater's conventions: the keys below")

TOPICS = (JOINT_STATES, PLATFORM_POSE, PLATFORM_POSE_COV, PLATFORM_TWIST, SOLVER_STATS,
          MARKERS, TF, DIAGNOSTICS)


def render_markdown() -> str:
    """Return the README's topic table."""
    lines = ['| topic | type | direction | meaning |', '| --- | --- | --- | --- |']
    lines += [f'| `{t.name}` | {t.msg_type} | {t.direction} | {t.meaning} |' for t in TOPICS]
    return '\n'.join(lines) + '\n'
