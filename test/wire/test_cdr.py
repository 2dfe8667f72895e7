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

"""The hand-written CDR (node and replay) equals rosbags' and rclpy's bytes."""

import math
import random

import numpy as np
import pytest
from rosbags.typesys import get_typestore, Stores
from stewart_fk_node.wire import cdr

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types


def _header(sec, nanosec, frame):
    return T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](sec, nanosec), frame)


def _text(rng):
    return ''.join(rng.choice('abc_: é') for _ in range(rng.randint(0, 9)))


def test_pose_stamped_bytes_equal_rosbags():
    rng = random.Random(1)
    for _ in range(300):
        sec, nanosec = rng.randint(-2**31, 2**31 - 1), rng.randint(0, 2**32 - 1)
        frame = _text(rng)
        v = [rng.uniform(-1e3, 1e3) for _ in range(7)]
        msg = T['geometry_msgs/msg/PoseStamped'](_header(sec, nanosec, frame), T[
            'geometry_msgs/msg/Pose'](T['geometry_msgs/msg/Point'](*v[:3]),
                                      T['geometry_msgs/msg/Quaternion'](*v[3:])))
        expected = bytes(TS.serialize_cdr(msg, 'geometry_msgs/msg/PoseStamped'))
        assert cdr.pose_stamped(sec, nanosec, frame, tuple(v)) == expected


def test_diagnostic_array_bytes_equal_rosbags():
    rng = random.Random(2)
    for _ in range(300):
        sec, nanosec = rng.randint(0, 2**31 - 1), rng.randint(0, 10**9 - 1)
        frame, name, message, hw = (_text(rng) for _ in range(4))
        level = rng.randint(0, 3)
        values = [(_text(rng), _text(rng)) for _ in range(rng.randint(0, 10))]
        status = T['diagnostic_msgs/msg/DiagnosticStatus'](
            level, name, message, hw, [T['diagnostic_msgs/msg/KeyValue'](k, v)
                                       for k, v in values])
        msg = T['diagnostic_msgs/msg/DiagnosticArray'](_header(sec, nanosec, frame), [status])
        expected = bytes(TS.serialize_cdr(msg, 'diagnostic_msgs/msg/DiagnosticArray'))
        assert cdr.diagnostic_array(sec, nanosec, frame, level, name, message, hw,
                                    values) == expected


def test_joint_state_decoding_equals_rosbags():
    import numpy as np
    rng = random.Random(3)
    for _ in range(300):
        n = rng.randint(0, 8)
        names = [_text(rng) for _ in range(n)]
        pos = np.array([rng.uniform(-5, 5) for _ in range(rng.randint(0, 8))])
        vel = np.array([rng.uniform(-5, 5) for _ in range(rng.randint(0, 8))])
        eff = np.array([rng.uniform(-5, 5) for _ in range(rng.randint(0, 3))])
        msg = T['sensor_msgs/msg/JointState'](_header(rng.randint(0, 2**31 - 1),
                                                      rng.randint(0, 10**9 - 1), _text(rng)),
                                              names, pos, vel, eff)
        raw = bytes(TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
        sec, nanosec, got_names, got_pos, got_vel = cdr.JointStateReader().read(raw)
        assert (sec, nanosec) == (msg.header.stamp.sec, msg.header.stamp.nanosec)
        assert got_names == names and got_pos.tolist() == pos.tolist()
        assert got_vel == vel.tolist()


def test_truncated_joint_state_is_an_error():
    import numpy as np
    import pytest
    msg = T['sensor_msgs/msg/JointState'](_header(1, 2, 'f'), ['a', 'b'], np.ones(2),
                                          np.zeros(0), np.zeros(0))
    raw = bytes(TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
    for cut in range(0, len(raw) - 8, 3):
        with pytest.raises(ValueError):
            cdr.JointStateReader().read(raw[:cut])
    msg.effort = np.ones(3)
    raw = bytes(TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
    for cut in range(len(raw)):  # cut anywhere, effort included
        with pytest.raises(ValueError):
            cdr.JointStateReader().read(raw[:cut])


def _rclpy_joint_state(rng, names):
    from sensor_msgs.msg import JointState
    n = len(names) if rng.random() < 0.7 else rng.randint(0, 8)  # also counts that differ
    msg = JointState(name=names, position=[rng.uniform(-5, 5) for _ in range(n)],
                     velocity=[rng.uniform(-5, 5) for _ in range(rng.choice((0, n, 3)))],
                     effort=[rng.uniform(-5, 5) for _ in range(rng.choice((0, n)))])
    msg.header.stamp.sec = rng.randint(0, 2**31 - 1)
    msg.header.stamp.nanosec = rng.randint(0, 10**9 - 1)
    msg.header.frame_id = _text(rng)
    return msg


def test_reader_equals_rclpy_and_its_name_cache_never_changes_a_result():
    # The node reads rclpy's serialized messages: the reader must decode them exactly,
    # including when the names (cached) stay and the frame_id before them changes length.
    from rclpy.serialization import serialize_message
    rng = random.Random(4)
    reader = cdr.JointStateReader()
    name_sets = [[_text(rng) for _ in range(rng.randint(0, 8))] for _ in range(4)]
    for _ in range(2000):
        msg = _rclpy_joint_state(rng, rng.choice(name_sets))
        sec, nanosec, names, positions, velocities = reader.read(serialize_message(msg))
        assert (sec, nanosec, names) == (msg.header.stamp.sec, msg.header.stamp.nanosec,
                                         list(msg.name))
        assert positions.tolist() == list(msg.position)
        assert velocities == list(msg.velocity)


def test_pose_writer_decodes_in_rclpy_as_the_message():
    # Byte equality with rclpy does not hold: Fast CDR leaves its padding bytes unset.
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import deserialize_message
    rng = random.Random(5)
    for _ in range(50):
        frame = _text(rng)
        writer = cdr.PoseStampedWriter(frame)
        for _ in range(5):
            sec, nanosec = rng.randint(-2**31, 2**31 - 1), rng.randint(0, 2**32 - 1)
            v = [rng.uniform(-1e3, 1e3) for _ in range(7)]
            msg = PoseStamped()
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
            msg.header.frame_id = frame
            p, q = msg.pose.position, msg.pose.orientation
            p.x, p.y, p.z, q.x, q.y, q.z, q.w = v
            assert deserialize_message(writer.write(sec, nanosec, *v), PoseStamped) == msg


def test_reader_after_a_truncated_message_decodes_the_next_one_right():
    import numpy as np
    from rclpy.serialization import serialize_message
    rng = random.Random(6)
    reader = cdr.JointStateReader()
    names = ['a', 'bb', 'ccc']
    for _ in range(200):
        msg = _rclpy_joint_state(rng, names if rng.random() < 0.5 else ['x', 'y'])
        raw = serialize_message(msg)
        if rng.random() < 0.3:
            # rosbags' bytes end where the message does (rclpy's may carry spare bytes)
            exact = bytes(TS.serialize_cdr(T['sensor_msgs/msg/JointState'](
                _header(1, 2, msg.header.frame_id), list(msg.name), np.array(msg.position),
                np.array(msg.velocity), np.array(msg.effort)), 'sensor_msgs/msg/JointState'))
            with pytest.raises(ValueError):
                reader.read(exact[:rng.randint(0, len(exact) - 1)])
            continue
        _, _, got_names, positions, velocities = reader.read(raw)
        assert got_names == list(msg.name) and positions.tolist() == list(msg.position)
        assert velocities == list(msg.velocity)


def test_joint_state_bytes_equal_rosbags():
    import numpy as np
    rng = random.Random(4)
    for _ in range(300):
        names = [_text(rng) for _ in range(rng.randint(0, 8))]
        pos, vel, eff = ([rng.uniform(-5, 5) for _ in range(rng.randint(0, 8))]
                         for _ in range(3))
        sec, nanosec, frame = rng.randint(-2**31, 2**31 - 1), rng.randint(0, 2**32 - 1), \
            _text(rng)
        msg = T['sensor_msgs/msg/JointState'](_header(sec, nanosec, frame), names,
                                              np.array(pos), np.array(vel), np.array(eff))
        expected = bytes(TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
        assert cdr.joint_state(sec, nanosec, frame, names, pos, vel, eff) == expected


def test_joint_state_writer_equals_the_message_and_refuses_a_wrong_count():
    rng = random.Random(5)
    for _ in range(100):
        names = [_text(rng) for _ in range(rng.randint(1, 8))]
        frame = _text(rng)
        writer = cdr.JointStateWriter(names, frame)
        for _ in range(3):  # the reused buffer: each message as if serialized alone
            pos = [rng.uniform(-5, 5) for _ in names]
            sec, nanosec = rng.randint(0, 2**31 - 1), rng.randint(0, 10**9 - 1)
            assert writer.write(sec, nanosec, pos) == cdr.joint_state(sec, nanosec, frame,
                                                                      names, pos)
    with pytest.raises(ValueError, match='positions'):
        cdr.JointStateWriter(['a', 'b']).write(0, 0, [1.0])


def test_tf_message_bytes_equal_rosbags():
    from stewart_fk_node.wire.cdr import tf_message, TFMessageWriter
    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    transform = (0.1, -0.2, 0.25, 0.01, 0.02, 0.03, math.sqrt(1 - 0.0014))
    for frame, child in (('stewart_base', 'stewart_platform'), ('b', 'platform_of_7'), ('', 'x')):
        msg = t['tf2_msgs/msg/TFMessage']([t['geometry_msgs/msg/TransformStamped'](
            t['std_msgs/msg/Header'](t['builtin_interfaces/msg/Time'](12, 345), frame), child,
            t['geometry_msgs/msg/Transform'](t['geometry_msgs/msg/Vector3'](*transform[:3]),
                                             t['geometry_msgs/msg/Quaternion'](
                                                 *transform[3:])))])
        expected = bytes(store.serialize_cdr(msg, 'tf2_msgs/msg/TFMessage'))
        assert tf_message(12, 345, frame, child, transform) == expected
        writer = TFMessageWriter(frame, child)
        writer.write(1, 2, *([0.0] * 7))  # the buffer is reused: the next write stands alone
        assert writer.write(12, 345, *transform) == expected


@pytest.mark.parametrize('frame', ['stewart_base', 'b', '', 'frame_of_13ch'])
def test_covariance_and_twist_writers_equal_rosbags(frame):
    from stewart_fk_node.wire.cdr import PoseWithCovarianceWriter, TwistStampedWriter
    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    header = t['std_msgs/msg/Header'](t['builtin_interfaces/msg/Time'](7, 99), frame)
    pose7 = (0.1, -0.2, 0.25, 0.01, 0.02, 0.03, math.sqrt(1 - 0.0014))
    cov = [0.001 * k for k in range(36)]
    msg = t['geometry_msgs/msg/PoseWithCovarianceStamped'](header, t[
        'geometry_msgs/msg/PoseWithCovariance'](t['geometry_msgs/msg/Pose'](
            t['geometry_msgs/msg/Point'](*pose7[:3]),
            t['geometry_msgs/msg/Quaternion'](*pose7[3:])), np.array(cov)))
    writer = PoseWithCovarianceWriter(frame)
    writer.write(1, 2, [0.0] * 7, [1.0] * 36)  # the buffer is reused
    assert writer.write(7, 99, pose7, cov) == bytes(store.serialize_cdr(
        msg, 'geometry_msgs/msg/PoseWithCovarianceStamped'))
    linear, angular = (0.01, -0.02, 0.03), (0.4, 0.5, -0.6)
    twist = t['geometry_msgs/msg/TwistStamped'](header, t['geometry_msgs/msg/Twist'](
        t['geometry_msgs/msg/Vector3'](*linear), t['geometry_msgs/msg/Vector3'](*angular)))
    writer = TwistStampedWriter(frame)
    writer.write(1, 2, (9.0,) * 3, (9.0,) * 3)
    assert writer.write(7, 99, linear, angular) == bytes(store.serialize_cdr(
        twist, 'geometry_msgs/msg/TwistStamped'))
