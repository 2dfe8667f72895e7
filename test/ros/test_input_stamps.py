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

"""Drivers as they are: unstamped JointState, and stamps from another clock (input.stamp)."""

import os
import signal
import subprocess
import sys

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistStamped
import numpy as np
import pytest
from rclpy.clock import ClockType
from rclpy.serialization import serialize_message
from ros_harness import joint_state, values
from rosgraph_msgs.msg import Clock
from stewart_fk_node.core import paper_preset
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.cycle.fast_path import RUN_WRITTEN
from stewart_fk_node.pipeline.stamps import InputStamps

NAMES = [f'leg_{i + 1}' for i in range(6)]
BIN = os.path.join(sys.prefix, 'lib', 'stewart_fk_node')


def _raw(positions, sec=0, nanosec=0):
    return serialize_message(joint_state(NAMES, positions, sec, nanosec))


def _motion(count, rate=500.0):
    displacements, _ = sample('eq23', paper_preset(), np.arange(count) / rate)
    return displacements


# -- the rules, without ROS ------------------------------------------------------------------

@pytest.mark.parametrize('mode, stamped, unstamped', [
    ('header', False, False), ('receipt', True, True), ('auto', False, True)])
def test_which_inputs_the_node_stamps(mode, stamped, unstamped):
    stamps = InputStamps(mode, 1.0)
    position = _motion(1)[0]
    assert stamps.by_node(_raw(position, sec=7)) is stamped
    assert stamps.by_node(_raw(position)) is unstamped
    assert stamps.by_node(_raw(position, sec=0, nanosec=1)) is stamped  # 1 ns is a stamp


def test_auto_says_once_that_the_driver_does_not_stamp_and_shows_its_choice():
    stamps = InputStamps('auto', 1.0)
    assert stamps.note(False) is None and stamps.source == 'auto: header'
    line = stamps.note(True)
    assert 'does not stamp' in line and 'receipt' not in stamps.mode
    assert stamps.source == 'auto: receipt'
    assert stamps.note(True) is None  # once
    assert InputStamps('receipt', 1.0).note(True) is None  # asked for: nothing to say
    assert InputStamps('header', 1.0).source == 'header'


def test_a_stamp_from_another_clock_is_reported_once_with_its_offset():
    stamps = InputStamps('auto', 1.0)
    clock = 1_800_000_000_000_000_000
    assert stamps.age_warning(clock - 900_000_000, clock) is None  # 0.9 s: within
    assert stamps.age_warning(0, clock) is None  # unstamped: never far
    warning = stamps.age_warning(42_000_000_000, clock)
    assert "the driver's stamps are -1799999958.000 s from the node's clock" in warning
    assert stamps.age_warning(42_000_000_000, clock) is None  # once
    assert InputStamps('auto', 0.0).age_warning(42, clock) is None  # 0 = never


@pytest.mark.parametrize('mode, age, name', [('now', 1.0, 'input.stamp'),
                                             ('auto', -1.0, 'input.max_stamp_age')])
def test_bad_settings_name_the_parameter(mode, age, name):
    with pytest.raises(ValueError, match=name):
        InputStamps(mode, age)


# -- the node ------------------------------------------------------------------------------

def _drive(graph, pub, count, stamp=lambda k: (0, 0), period_s=0.002):
    """Publish ``count`` inputs of the eq23 motion at about 1 / period_s Hz."""
    for k, position in enumerate(_motion(count)):
        pub.publish(_raw(position, *stamp(k)))
        graph.spin_for(period_s)


@pytest.mark.slow
def test_an_unstamped_driver_gets_poses_stamped_on_arrival_and_diagnostics_ok(graph, make_node):
    node = make_node(**{'diagnostics.period': 0.25})
    run, compiled = node.serialized_cycle.run, []

    def counted(raw, receipt_ns=-1):
        out = run(raw, receipt_ns)
        compiled.append(out is RUN_WRITTEN)
        return out

    node.serialized_cycle.run = counted
    arrivals = []  # (pose stamp ns, the probe's clock when the pose came)
    clock = graph.probe.get_clock()
    graph.probe.create_subscription(PoseStamped, 'platform_pose', lambda msg: arrivals.append(
        (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec, clock.now().nanoseconds)),
        100)
    twists = graph.collect(TwistStamped, 'platform_twist')
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    _drive(graph, pub, 500)
    graph.spin_for(0.6)
    assert len(arrivals) >= 490
    stamps = [s for s, _ in arrivals]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))  # strictly increasing
    # Stamped on arrival, by the node's clock: within the time the pose took to reach the
    # probe (the harness's one executor thread under load: up to ~0.2 s seen on a busy
    # machine), where the driver's stamp (0) would be decades off.
    assert max(abs(received - s) for s, received in arrivals) < 1_000_000_000
    assert sum(compiled) >= 480  # the compiled cycle stamped them
    moving = [t for t in twists[5:] if abs(t.twist.angular.x) > 1e-3]
    assert moving and all(np.isfinite(t.twist.angular.x) for t in moving)
    running = [d.status[0] for d in diagnostics if int(values(d.status[0])['inputs']) > 0]
    assert running and all(s.level == DiagnosticStatus.OK for s in running), \
        [s.message for s in running]
    assert {values(s)['stamp_source'] for s in running} == {'auto: receipt'}
    assert all(values(s)['stamps_repeated'] == '0' for s in running)


@pytest.mark.slow
@pytest.mark.node_params(**{'input.stamp': 'header', 'diagnostics.period': 0.25})
def test_header_mode_keeps_the_zero_stamps_and_counts_them_repeated(graph, running_node):
    _, pub, poses = running_node
    diagnostics = graph.collect(DiagnosticArray, '/diagnostics')
    _drive(graph, pub, 200)
    graph.spin_for(0.6)
    assert len(poses) >= 190
    assert {(p.header.stamp.sec, p.header.stamp.nanosec) for p in poses} == {(0, 0)}
    running = [d.status[0] for d in diagnostics if int(values(d.status[0])['inputs']) > 0]
    assert running and all(s.level == DiagnosticStatus.WARN for s in running)
    assert {values(s)['stamp_source'] for s in running} == {'header'}
    assert sum(int(values(s)['stamps_repeated']) for s in running) >= 180


def test_receipt_mode_stamps_a_stamped_driver_on_arrival_with_sim_time(graph, make_node):
    node = make_node(**{'input.stamp': 'receipt', 'use_sim_time': True})
    assert node.get_clock().clock_type == ClockType.ROS_TIME
    clock_pub = graph.probe.create_publisher(Clock, '/clock', 10)
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    at = Clock(clock=Time(sec=4242, nanosec=5))
    assert graph.spin_until(lambda: clock_pub.publish(at) or node.get_clock().now()
                            .nanoseconds == 4242 * 10**9 + 5, timeout=10.0)
    for k, position in enumerate(_motion(20)):
        pub.publish(_raw(position, sec=7, nanosec=k))
        graph.spin_for(0.01)
    assert graph.spin_until(lambda: len(poses) >= 20)
    assert {(p.header.stamp.sec, p.header.stamp.nanosec) for p in poses} == {(4242, 5)}


@pytest.mark.slow
def test_the_node_logs_an_unstamped_driver_and_a_foreign_clock_once(graph, tmp_path):
    proc = subprocess.Popen([os.path.join(BIN, 'stewart_fk_node')], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        pub = graph.publisher()
        graph.wait_for_subscriber(pub, timeout=60.0)
        poses = graph.poses()
        assert graph.spin_until(lambda: graph.probe.count_subscribers('platform_pose') > 0)
        _drive(graph, pub, 50)  # unstamped
        _drive(graph, pub, 50, stamp=lambda k: (100, k * 2_000_000))  # time since boot
        graph.spin_for(0.5)
    finally:
        proc.send_signal(signal.SIGINT)
        out = proc.communicate(timeout=30)[0]
    assert out.count('does not stamp its JointState') == 1, out
    warned = [line for line in out.splitlines() if "the driver's stamps are" in line]
    assert len(warned) == 1 and 'WARN' in warned[0], out
    assert " s from the node's clock (input.max_stamp_age 1 s)" in warned[0]
    booted = [p for p in poses if p.header.stamp.sec == 100]
    assert len(booted) >= 45  # the poses keep the driver's stamps


def test_replay_stamps_an_unstamped_bag_with_its_receive_times(tmp_path):
    from bags import read_topic
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import get_typestore, Stores
    from stewart_fk_node.tools.replay_main import main as replay
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Writer(tmp_path / 'in', version=9) as writer:
        connection = writer.add_connection('/joint_states', 'sensor_msgs/msg/JointState',
                                           typestore=typestore)
        for k, position in enumerate(_motion(20)):
            writer.write(connection, 1_700_000_000_000_000_000 + k * 2_000_000,
                         _raw(position))
    for mode, expected in (('auto', [(1_700_000_000, k * 2_000_000) for k in range(20)]),
                           ('header', [(0, 0)] * 20)):
        params = tmp_path / f'{mode}.yaml'
        params.write_text(f"/**:\n  ros__parameters:\n    input.stamp: '{mode}'\n")
        out = tmp_path / f'out_{mode}'
        assert replay([str(tmp_path / 'in'), str(out), '--params-file', str(params),
                       '--no-progress']) == 0
        poses = read_topic(out, '/platform_pose')
        assert [(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in poses] == expected
