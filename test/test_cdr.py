"""The hand-written CDR of the replay's output types equals rosbags' bytes."""

import random

from rosbags.typesys import get_typestore, Stores
from stewart_fk_node import cdr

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
        sec, nanosec, got_names, got_pos, got_vel = cdr.joint_state(raw)
        assert (sec, nanosec) == (msg.header.stamp.sec, msg.header.stamp.nanosec)
        assert got_names == names and got_pos == pos.tolist() and got_vel == vel.tolist()


def test_truncated_joint_state_is_an_error():
    import numpy as np
    import pytest
    msg = T['sensor_msgs/msg/JointState'](_header(1, 2, 'f'), ['a', 'b'], np.ones(2),
                                          np.zeros(0), np.zeros(0))
    raw = bytes(TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
    for cut in range(0, len(raw) - 8, 3):
        with pytest.raises(ValueError):
            cdr.joint_state(raw[:cut])
