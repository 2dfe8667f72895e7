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

"""The node with real rclpy: poses, names, bad inputs, parameters, diagnostics, QoS."""

import importlib.util
import math
import re
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
import package_info
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.clock import ClockType
from rclpy.qos import qos_profile_sensor_data, ReliabilityPolicy
from rclpy.serialization import serialize_message
from ros_harness import joint_state, pose_vector, values
from stewart_fk_node.core import inverse_kinematics, paper_preset


NAMES = [f'leg_{i + 1}' for i in range(6)]
POSE = np.array([0.03, -0.02, 0.05, 0.01, -0.02, 0.22])


def test_pose_out_with_the_input_stamp(graph, running_node):
    _, pub, poses = running_node
    disp = inverse_kinematics(paper_preset(), POSE)
    pub.publish(joint_state(NAMES, disp, sec=42, nanosec=123))
    assert graph.spin_until(lambda: poses)
    msg = poses[0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (42, 123)
    assert msg.header.frame_id == 'stewart_base'
    np.testing.assert_allclose(pose_vector(msg), POSE, atol=1e-6)


@pytest.mark.node_params(**{'input.length_mode': 'length', 'frame_id': 'base_link'})
def test_names_in_another_order_and_length_mode(graph, running_node):
    _, pub, poses = running_node
    geometry = paper_preset()
    lengths = inverse_kinematics(geometry, POSE) + geometry.home_lengths
    order = [3, 0, 5, 1, 4, 2]
    pub.publish(joint_state([NAMES[i] for i in order], lengths[order]))
    assert graph.spin_until(lambda: poses)
    assert poses[0].header.frame_id == 'base_link'
    np.testing.assert_allclose(pose_vector(poses[0]), POSE, atol=1e-6)


@pytest.mark.parametrize('reliability', [ReliabilityPolicy.RELIABLE,
                                         ReliabilityPolicy.BEST_EFFORT])
def test_reliable_and_best_effort_drivers_connect(graph, make_node, reliability):
    make_node()
    poses = graph.poses()
    pub = graph.publisher(reliability)
    graph.wait_for_subscriber(pub)
    disp = inverse_kinematics(paper_preset(), POSE)
    for k in range(20):
        pub.publish(joint_state(NAMES, disp, sec=k + 1))
        graph.spin_for(0.01)
    assert graph.spin_until(lambda: len(poses) >= 15)


BAD_INPUTS = {
    'wrong_count': (NAMES, [0.1] * 5),
    'unknown_names': (NAMES[:5] + ['gripper'], [0.1] * 6),
    'missing_names': (NAMES[:5], [0.1] * 5),
    'duplicate_names': (NAMES[:5] + ['leg_1'], [0.1] * 6),
    'non_finite': (NAMES, [0.1] * 5 + [math.nan]),
    'non_finite_inf': (NAMES, [0.1] * 5 + [math.inf]),
    'unreachable': (NAMES, [0.1] * 5 + [-5.0]),
    'malformed': None,  # the bytes of a JointState cut short, as a foreign writer might send
}


def _bad_message(kind, good):
    if kind == 'malformed':
        return serialize_message(joint_state(NAMES, good, sec=2))[:-30]
    names, positions = BAD_INPUTS[kind]
    return joint_state(names, positions, sec=2)


@pytest.mark.parametrize('kind', sorted(BAD_INPUTS))
def test_bad_input_publishes_nothing_and_is_counted(graph, make_node, kind):
    make_node(**{'diagnostics.period': 0.2})
    poses = graph.poses()
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    good = inverse_kinematics(paper_preset(), POSE)
    pub.publish(joint_state(NAMES, good, sec=1))
    assert graph.spin_until(lambda: len(poses) == 1)
    pub.publish(_bad_message(kind, good))
    assert graph.spin_until(lambda: len(stats) >= 2)
    graph.spin_for(0.1)
    assert len(poses) == 1  # nothing published for the bad input
    assert stats[1].status[0].level == DiagnosticStatus.ERROR
    reason = kind.replace('_inf', '')
    assert reason in stats[1].status[0].message
    # The next good input is solved again, from a cold start.
    pub.publish(joint_state(NAMES, good, sec=3))
    assert graph.spin_until(lambda: len(poses) == 2 and len(stats) >= 3)
    assert values(stats[2].status[0])['cold_start'] == 'True'
    np.testing.assert_allclose(pose_vector(poses[1]), POSE, atol=1e-6)

    def counted():
        return any(values(d.status[0]).get(f'rejected.{reason}') == '1' for d in diagnostics)
    assert graph.spin_until(counted, timeout=5.0)
    warned = [d.status[0] for d in diagnostics if values(d.status[0]).get(
        f'rejected.{reason}') == '1']
    assert warned[0].level == DiagnosticStatus.WARN
    assert re.search(rf'0 failed, 1 rejected of \d inputs \({reason}\): ', warned[0].message)


def test_corrupted_bytes_never_raise_and_publish_only_exact_poses(graph, make_node):
    # 3,000 seeded corruptions of a valid message straight into the subscription callback
    # (bit flips, cuts, spliced garbage): the callback never raises, and every pose it
    # publishes solves the input as rmw's own deserializer reads the same bytes.
    import random
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    node = make_node()
    published = []
    node.outputs.pose.publish = published.append  # the bytes the node would send
    rng = random.Random(11)
    geometry = paper_preset()
    good = serialize_message(joint_state(NAMES, inverse_kinematics(geometry, POSE), sec=5))
    solved = []
    for _ in range(3000):
        raw = bytearray(good)
        kind = rng.randrange(3)
        if kind == 0:
            for _ in range(rng.randint(1, 4)):
                raw[rng.randrange(len(raw))] ^= 1 << rng.randrange(8)
        elif kind == 1:
            raw = raw[:rng.randrange(len(raw))]
        else:
            at = rng.randrange(len(raw))
            raw[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
        before = len(published)
        node.on_joint_state(bytes(raw))
        if len(published) > before:
            solved.append((bytes(raw), published[-1]))
    assert len(solved) > 100  # many corruptions hit only padding, the stamp or a value
    for raw, data in solved:
        msg = deserialize_message(raw, JointState)
        pose = np.array(pose_vector(deserialize_message(data, PoseStamped)))
        assert geometry.in_workspace(pose)
        by_name = dict(zip(msg.name, msg.position))
        measured = np.array([by_name[name] for name in NAMES])
        np.testing.assert_allclose(inverse_kinematics(geometry, pose), measured, atol=1e-7)
    assert node.pipeline.stats.snapshot().rejected_by_reason['malformed'] > 0


def test_big_endian_input_is_solved(graph, make_node):
    # The fast reader takes little-endian CDR; others go through rmw's deserializer.
    from rosbags.typesys import get_typestore, Stores
    make_node()
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    disp = inverse_kinematics(paper_preset(), POSE)
    msg = t['sensor_msgs/msg/JointState'](
        t['std_msgs/msg/Header'](t['builtin_interfaces/msg/Time'](7, 8), ''), NAMES,
        np.asarray(disp, dtype=float), np.zeros(0), np.zeros(0))
    raw = bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState', little_endian=False))
    assert raw[1] == 0  # big-endian
    pub.publish(raw)
    assert graph.spin_until(lambda: poses)
    assert (poses[0].header.stamp.sec, poses[0].header.stamp.nanosec) == (7, 8)
    np.testing.assert_allclose(pose_vector(poses[0]), POSE, atol=1e-6)


def test_non_converging_solve_is_a_failure(graph, make_node):
    make_node(**{'solver.max_iterations': 1, 'diagnostics.period': 0.2})
    poses = graph.poses()
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    far = inverse_kinematics(paper_preset(), paper_preset().workspace_max * 0.9)
    pub.publish(joint_state(NAMES, far))
    assert graph.spin_until(lambda: stats)
    assert stats[0].status[0].message.startswith('max_iterations')
    assert graph.spin_until(lambda: any(
        values(d.status[0]).get('failures.max_iterations') == '1' for d in diagnostics))
    err = [d.status[0] for d in diagnostics
           if values(d.status[0]).get('failures.max_iterations') == '1'][0]
    assert err.level == DiagnosticStatus.ERROR  # inputs came, none solved
    assert poses == []


def _set(graph, name, value, type_):
    client = graph.probe.create_client(SetParameters, 'stewart_fk_node/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    field = {ParameterType.PARAMETER_DOUBLE: 'double_value',
             ParameterType.PARAMETER_INTEGER: 'integer_value',
             ParameterType.PARAMETER_BOOL: 'bool_value',
             ParameterType.PARAMETER_STRING: 'string_value'}[type_]
    request = SetParameters.Request(parameters=[ParameterMsg(
        name=name, value=ParameterValue(type=type_, **{field: value}))])
    future = client.call_async(request)
    assert graph.spin_until(future.done)
    return future.result().results[0]


def test_parameter_set_and_refusal_through_the_service(graph, make_node):
    node = make_node()
    ok = _set(graph, 'solver.threshold', 5e-4, ParameterType.PARAMETER_DOUBLE)
    assert ok.successful
    assert node.pipeline.solver.threshold_m == 5e-4
    ok = _set(graph, 'solver.max_iterations', 20, ParameterType.PARAMETER_INTEGER)
    assert ok.successful and node.pipeline.solver.max_iterations == 20
    refused = _set(graph, 'solver.tolerance', -1.0, ParameterType.PARAMETER_DOUBLE)
    assert not refused.successful and refused.reason
    assert node.pipeline.solver.tolerance_m == 1e-8
    refused = _set(graph, 'geometry.base_radius', 1.0, ParameterType.PARAMETER_DOUBLE)
    assert not refused.successful and 'read-only' in refused.reason
    refused = _set(graph, 'solver.threshold', 'big', ParameterType.PARAMETER_STRING)
    assert not refused.successful


@pytest.mark.parametrize('name, value, type_', [
    ('solver.tolerance', 1.0, ParameterType.PARAMETER_DOUBLE),
    ('frame_id', 'other', ParameterType.PARAMETER_STRING),
    ('solver.threshold', 'big', ParameterType.PARAMETER_STRING),
])
def test_the_refusals_are_those_the_readme_shows(graph, make_node, name, value, type_):
    make_node()
    refused = _set(graph, name, value, type_)
    assert not refused.successful
    readme = (package_info.ROOT / 'README.md').read_text()
    assert f'Setting parameter failed: {refused.reason}\n' in readme, refused.reason


def test_parameters_the_node_does_not_own_pass_through(graph, make_node):
    node = make_node()
    ok = _set(graph, 'use_sim_time', True, ParameterType.PARAMETER_BOOL)
    assert ok.successful, ok.reason
    assert node.get_parameter('use_sim_time').value is True
    assert node.get_clock().clock_type == ClockType.ROS_TIME
    assert node.get_clock().ros_time_is_active  # /clock drives it now


def test_threshold_change_takes_effect_next_cycle(graph, make_node):
    make_node()
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    disp = inverse_kinematics(paper_preset(), POSE)
    pub.publish(joint_state(NAMES, disp))
    assert graph.spin_until(lambda: stats)
    assert _set(graph, 'solver.threshold', 2e-3, ParameterType.PARAMETER_DOUBLE).successful
    pub.publish(joint_state(NAMES, disp))
    assert graph.spin_until(lambda: len(stats) >= 2)
    assert values(stats[1].status[0])['threshold_m'] == '0.002'


def test_diagnostics_content_and_stale(graph, make_node):
    make_node(**{'diagnostics.period': 0.2, 'diagnostics.stale_timeout': 0.3,
                 'diagnostics.hardware_id': 'rig_7'})
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    assert graph.spin_until(lambda: diagnostics)
    first = diagnostics[0].status[0]
    assert first.level == DiagnosticStatus.STALE and 'no input' in first.message
    assert first.name == 'stewart_fk_node: forward kinematics'
    assert first.hardware_id == 'rig_7'
    disp = inverse_kinematics(paper_preset(), POSE)
    count = len(diagnostics)
    for k in range(30):
        pub.publish(joint_state(NAMES, disp, sec=k + 1))
        graph.spin_for(0.01)
    assert graph.spin_until(lambda: any(d.status[0].level == DiagnosticStatus.OK
                                        for d in diagnostics[count:]))
    ok = [d.status[0] for d in diagnostics[count:] if d.status[0].level == DiagnosticStatus.OK][0]
    kv = values(ok)
    for key in ('input_rate_hz', 'inputs_lost', 'solves', 'failures', 'rejected',
                'gnrmd_iterations_mean', 'gnrmd_iterations_max', 'simplified_iterations_mean',
                'network_guesses',
                'solve_time_mean_us', 'solve_time_p99_us', 'solve_time_max_us',
                'max_residual_m', 'threshold_m', 'tolerance_m', 'failures.no_descent',
                'rejected.unknown_names'):
        assert key in kv, key
    assert kv['threshold_m'] == '0.0001' and kv['tolerance_m'] == '1e-08'
    assert float(kv['input_rate_hz']) > 0
    # no more input: STALE again
    assert graph.spin_until(lambda: diagnostics[-1].status[0].level == DiagnosticStatus.STALE,
                            timeout=3.0)


def test_network_guess_counted_on_cold_start(graph, make_node):
    make_node(**{'diagnostics.period': 0.2})
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    pub.publish(joint_state(NAMES, inverse_kinematics(paper_preset(), POSE)))
    assert graph.spin_until(lambda: stats)
    assert values(stats[0].status[0])['guess'] == 'network'
    assert graph.spin_until(lambda: any(values(d.status[0]).get('network_guesses') == '1'
                                        for d in diagnostics))


def test_sensor_data_qos_used_for_input(graph, make_node):
    make_node()
    infos = graph.probe.get_subscriptions_info_by_topic('joint_states')
    assert graph.spin_until(lambda: graph.probe.get_subscriptions_info_by_topic(
        'joint_states'))
    infos = graph.probe.get_subscriptions_info_by_topic('joint_states')
    assert infos[0].qos_profile.reliability == qos_profile_sensor_data.reliability


def test_model_for_another_geometry_warns_and_falls_back_to_the_centre(graph, make_node):
    from stewart_fk_node.core import symmetric_geometry
    make_node(**{'geometry.home_length': 0.75, 'diagnostics.period': 0.2})
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    disp = inverse_kinematics(symmetric_geometry(home_length=0.75), POSE)
    pub.publish(joint_state(NAMES, disp))
    assert graph.spin_until(lambda: poses and stats)
    assert values(stats[0].status[0])['guess'] == 'centre'
    np.testing.assert_allclose(pose_vector(poses[0]), POSE, atol=1e-6)
    assert graph.spin_until(lambda: any(d.status[0].level == DiagnosticStatus.WARN
                                        for d in diagnostics))
    warn = [d.status[0] for d in diagnostics if d.status[0].level == DiagnosticStatus.WARN][0]
    assert 'trained for geometry' in warn.message


def test_pose_with_covariance_from_the_leg_noise(graph, make_node):
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from stewart_fk_node.core.uncertainty import (length_variances, pose_covariance,
                                                  pose_sensitivity)
    make_node(**{'input.length_stddev': [1e-4, 2e-4, 1e-4, 2e-4, 1e-4, 3e-4]})
    covs = graph.collect(PoseWithCovarianceStamped, 'platform_pose_cov')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    geometry = paper_preset()
    pub.publish(joint_state(NAMES, inverse_kinematics(geometry, POSE), sec=5))
    assert graph.spin_until(lambda: covs)
    msg = covs[0]
    assert msg.header.stamp.sec == 5 and msg.header.frame_id == 'stewart_base'
    np.testing.assert_allclose(pose_vector(msg.pose), POSE, atol=1e-6)
    sens, _ = pose_sensitivity(geometry, POSE)
    expected = pose_covariance(sens, POSE, length_variances(
        [1e-4, 2e-4, 1e-4, 2e-4, 1e-4, 3e-4], 6))
    np.testing.assert_allclose(np.reshape(msg.pose.covariance, (6, 6)), expected,
                               rtol=1e-5, atol=1e-16)


def test_twist_from_velocities_and_from_successive_poses(graph, make_node):
    from geometry_msgs.msg import TwistStamped
    from stewart_fk_node.core.uncertainty import pose_sensitivity, twist_from_rates
    make_node()
    twists = graph.collect(TwistStamped, 'platform_twist')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    geometry = paper_preset()
    rates = np.array([0.01, -0.02, 0.015, 0.0, 0.005, -0.01])
    msg = joint_state(NAMES, inverse_kinematics(geometry, POSE), sec=1)
    msg.velocity = rates.tolist()
    pub.publish(msg)
    assert graph.spin_until(lambda: twists)
    sens, _ = pose_sensitivity(geometry, POSE)
    linear, angular = twist_from_rates(sens, POSE, rates)
    got = twists[0].twist
    np.testing.assert_allclose([got.linear.x, got.linear.y, got.linear.z], linear, atol=1e-9)
    np.testing.assert_allclose([got.angular.x, got.angular.y, got.angular.z], angular,
                               atol=1e-9)
    # without velocities: from two successive solutions and their stamps (10 ms apart)
    velocity = np.array([0.0, 0.0, 0.1, 0.02, 0.0, 0.0])  # yaw rate 0.1 rad/s, x 2 cm/s
    for k, t in enumerate((2.0, 2.01)):
        pose = POSE + velocity * (t - 2.0)
        pub.publish(joint_state(NAMES, inverse_kinematics(geometry, pose), sec=2,
                                nanosec=int(round((t - 2.0) * 1e9))))
        graph.spin_for(0.05)
    # t = 2.0 s pairs with the pose at 1 s (no motion), t = 2.01 s with t = 2.0 s
    assert graph.spin_until(lambda: len(twists) == 3)
    assert abs(twists[1].twist.linear.x) < 1e-9
    got = twists[2].twist
    np.testing.assert_allclose([got.linear.x, got.linear.y, got.linear.z], [0.02, 0, 0],
                               atol=1e-6)
    np.testing.assert_allclose(got.angular.z, 0.1, rtol=1e-3)


def test_condition_number_in_stats_and_a_warning(graph, make_node):
    make_node(**{'diagnostics.period': 0.2, 'diagnostics.condition_warn': 1.5})
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    msg = joint_state(NAMES, inverse_kinematics(paper_preset(), POSE))
    msg.velocity = [0.0] * 3  # a wrong count: ignored, counted
    pub.publish(msg)
    assert graph.spin_until(lambda: stats)
    assert float(values(stats[0].status[0])['condition']) > 1.5

    def warned():
        return any(d.status[0].level == DiagnosticStatus.WARN
                   and 'condition number' in d.status[0].message for d in diagnostics)
    assert graph.spin_until(warned, timeout=5.0)


def test_auto_threshold_switched_on_at_run_time(graph, make_node):
    node = make_node(**{'diagnostics.period': 0.2})
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    client = graph.probe.create_client(SetParameters, 'stewart_fk_node/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    request = SetParameters.Request(parameters=[ParameterMsg(
        name='solver.auto_threshold', value=ParameterValue(
            type=ParameterType.PARAMETER_BOOL, bool_value=True))])
    future = client.call_async(request)
    assert graph.spin_until(future.done)
    assert future.result().results[0].successful
    assert node.pipeline.auto_threshold
    assert graph.spin_until(lambda: any(values(d.status[0]).get('auto_threshold') == 'True'
                                        for d in diagnostics))


def test_jumps_counted_in_stats_and_diagnostics(graph, make_node):
    # A ratio below 1 makes the branch guard fire on any motion (the core tests show it never
    # does at the default on the paper's motions); every pose is still published.
    make_node(**{'diagnostics.period': 0.2, 'solver.branch_guard_ratio': 0.5})
    stats = graph.collect(DiagnosticArray, 'stewart_fk_node/solver_stats')
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    heave = np.array([0, 0, 0, 0, 0, 1.0])
    for k, pose in enumerate([POSE, POSE + 0.05 * heave, POSE + 0.051 * heave]):
        pub.publish(joint_state(NAMES, inverse_kinematics(paper_preset(), pose), sec=k + 1))
        assert graph.spin_until(lambda: len(stats) > k)
    assert [values(s.status[0])['jump'] for s in stats] == ['', 'input', 'branch']
    assert graph.spin_until(lambda: len(poses) == 3)
    np.testing.assert_allclose(pose_vector(poses[2]), POSE + 0.051 * heave, atol=1e-6)

    def counted():
        return any(d.status[0].level == DiagnosticStatus.WARN
                   and 'branch jumps' in d.status[0].message
                   and values(d.status[0])['input_jumps'] == '1'
                   and values(d.status[0])['branch_jumps'] == '1' for d in diagnostics)
    assert graph.spin_until(counted, timeout=5.0)


TF_INSTALLED = importlib.util.find_spec('tf2_msgs') is not None


def test_the_node_creates_exactly_the_documented_topics(graph, make_node):
    from stewart_fk_node.params.topics import TOPICS
    make_node()
    standard = {'/rosout', '/parameter_events'}

    def resolved(name):
        return '/stewart_fk_node/' + name[2:] if name.startswith('~/') else '/' + name.lstrip('/')

    expected = {(t.direction, resolved(t.name), t.msg_type) for t in TOPICS
                if t.name != '/tf' or TF_INSTALLED}

    def found():
        probe = graph.probe
        outs = probe.get_publisher_names_and_types_by_node('stewart_fk_node', '/')
        ins = probe.get_subscriber_names_and_types_by_node('stewart_fk_node', '/')
        return {(direction, name, kind) for direction, listed in (('out', outs), ('in', ins))
                for name, kinds in listed if name not in standard for kind in kinds}

    assert graph.spin_until(lambda: found() == expected), found() ^ expected


def test_the_standard_qos_overrides_set_the_input_and_outputs(graph, make_node):
    node = make_node(**{
        'qos_overrides./joint_states.subscription.reliability': 'reliable',
        'qos_overrides./joint_states.subscription.depth': 7,
        'qos_overrides./platform_pose.publisher.depth': 3})
    assert node.input_subscription.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert node.input_subscription.qos_profile.depth == 7
    assert node.outputs.pose.qos_profile.depth == 3
    assert graph.spin_until(lambda: graph.probe.get_subscriptions_info_by_topic(
        '/joint_states'))
    info = graph.probe.get_subscriptions_info_by_topic('/joint_states')[0]
    assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    # read-only, as rclpy declares them; and listed like every other parameter
    assert node.describe_parameter(
        'qos_overrides./joint_states.subscription.depth').read_only


def test_descriptors_carry_the_constraints_a_range_cannot_say():
    from stewart_fk_node.params.table import BY_NAME
    from stewart_fk_node.ros.parameters import descriptor_of
    assert descriptor_of(BY_NAME['input.length_mode']).additional_constraints == \
        'one of: displacement, length'
    assert descriptor_of(BY_NAME['geometry.base_points']).additional_constraints.startswith(
        '3n values')
    assert descriptor_of(BY_NAME['solver.tolerance']).floating_point_range[0].to_value == 1e-2


@pytest.mark.node_params(**{'input.ignore_unknown_joints': True})
def test_an_aggregate_joint_state_with_other_joints_when_asked(graph, running_node):
    _, pub, poses = running_node
    names = ['gripper'] + NAMES[::-1] + ['wrist']
    disp = inverse_kinematics(paper_preset(), POSE)
    positions = [0.5] + list(disp[::-1]) + [-0.5]
    for sec in (1, 2, 3):
        pub.publish(joint_state(names, positions, sec=sec))
    assert graph.spin_until(lambda: len(poses) == 3)
    for msg in poses:
        np.testing.assert_allclose(pose_vector(msg), POSE, atol=1e-6)


@pytest.mark.timing
def test_markers_draw_the_legs_of_the_solved_pose_at_a_viewers_rate(graph, make_node):
    from stewart_fk_node.core.kinematics import platform_joints
    from visualization_msgs.msg import Marker, MarkerArray
    make_node()
    markers = graph.collect(MarkerArray, 'stewart_fk_node/markers')
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    assert graph.spin_until(lambda: graph.probe.count_publishers('/stewart_fk_node/markers'))
    graph.spin_for(0.5)  # the node's matched event
    geometry = paper_preset()
    disp = inverse_kinematics(geometry, POSE)
    start = time.monotonic()
    for sec in range(1, 101):  # 100 inputs in far less than a second
        pub.publish(joint_state(NAMES, disp, sec=sec))
        graph.spin_for(0.002)
    assert graph.spin_until(lambda: len(poses) == 100)
    elapsed = time.monotonic() - start
    assert 1 <= len(markers) <= elapsed * 30 + 2
    legs, base, platform = markers[-1].markers
    assert [(m.ns, m.id) for m in (legs, base, platform)] == [('legs', 0), ('base', 0),
                                                              ('platform', 0)]
    assert legs.type == Marker.LINE_LIST and base.type == platform.type == Marker.LINE_STRIP
    assert all(m.header.frame_id == 'stewart_base' for m in markers[-1].markers)
    points = np.array([[p.x, p.y, p.z] for p in legs.points])
    joints = platform_joints(geometry, POSE)
    np.testing.assert_allclose(points[0::2], geometry.base_points, atol=1e-12)
    np.testing.assert_allclose(points[1::2], joints, atol=1e-6)
    outline = np.array([[p.x, p.y, p.z] for p in platform.points])
    np.testing.assert_allclose(outline, np.vstack([joints, joints[:1]]), atol=1e-6)
    assert len(base.points) == 7
