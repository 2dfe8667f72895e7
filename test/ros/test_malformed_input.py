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
Raw JointState bytes: the node decodes exactly what rclpy's deserializer decodes.

Every truncation of a valid message, every 4-byte word set to a hostile count, and random
bytes, each followed by a valid message: a payload rclpy refuses is counted ``malformed``
and publishes nothing; one it takes is not malformed; the valid message after each is
answered, on the compiled path and the general one alike.
"""

import random
import struct

import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from ros_harness import joint_state
from sensor_msgs.msg import JointState
from stewart_fk_node.core import inverse_kinematics, paper_preset

NAMES = [f'leg_{i + 1}' for i in range(6)]
POSE = np.array([0.03, -0.02, 0.05, 0.01, -0.02, 0.22])
HOSTILE = (0x7FFFFFFF, 0xFFFFFFFF, 0x80000000, 1 << 20)
# (velocities, efforts, frame_id) of the valid message the payloads are made from.
SHAPES = [(0, 0, ''), (6, 0, 'rig'), (0, 3, 'ab'), (6, 6, 'base')]


def _valid(velocities, efforts, frame_id, sec=5, nanosec=0):
    msg = joint_state(NAMES, inverse_kinematics(paper_preset(), POSE), sec, nanosec)
    msg.velocity = [0.0] * velocities
    msg.effort = [1.0] * efforts
    msg.header.frame_id = frame_id
    return serialize_message(msg)


def mutations(length, seed=3, random_count=300):
    """Return functions of a valid message: its truncations, hostile words, random bytes."""
    made = [lambda good, k=k: good[:k] for k in range(length)]
    for k in range(0, length - 3, 4):
        for value in HOSTILE + (length,):
            made.append(lambda good, k=k, value=value: good[:k] + struct.pack('<I', value)
                        + good[k + 4:])
    rng = random.Random(seed)
    for _ in range(random_count):
        noise = bytes(rng.randrange(256) for _ in range(rng.randrange(1, length + 20)))
        made.append(lambda good, noise=noise: noise)
    return made


def rclpy_decodes(raw):
    try:
        deserialize_message(raw, JointState)
    except Exception:  # rmw's RMWError, or the message module's own refusal
        return False
    return True


@pytest.mark.slow
@pytest.mark.parametrize('shape', SHAPES)
def test_the_node_refuses_exactly_what_rclpy_refuses(graph, make_node, shape):
    node = make_node()
    published = []
    node.outputs.pose.publish = published.append  # the bytes the node would send
    good = _valid(*shape)
    stats = node.pipeline.stats
    disagree, answered, refused = [], 0, 0
    made = mutations(len(good))
    for mutate in made:
        raw = mutate(good)
        malformed = stats.rejected.get('malformed', 0)
        before = len(published)
        node.on_joint_state(raw)
        counted = stats.rejected.get('malformed', 0) > malformed
        decodes = rclpy_decodes(raw)
        refused += not decodes
        if counted == decodes or (not decodes and len(published) > before):
            disagree.append(raw)
        before = len(published)
        node.on_joint_state(good)  # keeps the compiled path armed, and must be answered
        answered += len(published) == before + 1
    assert disagree == []
    assert refused > 100 and answered == len(made)


@pytest.mark.slow
def test_raw_bytes_through_dds_publish_no_pose_rclpy_cannot_decode(graph, make_node):
    # As a driver would send them: each payload made from a message stamped its own second,
    # then a valid one stamped (1, its index); every pose maps back to what it answers.
    node = make_node()
    poses = graph.poses()
    pub = graph.probe.create_publisher(JointState, 'joint_states',
                                       QoSProfile(depth=1000,
                                                  reliability=ReliabilityPolicy.RELIABLE))
    graph.wait_for_subscriber(pub)
    shape = (6, 3, 'rig')
    decodable = {}  # the stamp bytes of each payload -> whether rclpy decodes one such
    made = mutations(len(_valid(*shape)), random_count=100)
    good = set()

    def answered():
        return sum((p.header.stamp.sec, p.header.stamp.nanosec) in good for p in poses)

    for k, mutate in enumerate(made):
        raw = mutate(_valid(*shape, sec=1000 + k))
        stamp = raw[4:12]
        decodable[stamp] = decodable.get(stamp, False) or rclpy_decodes(raw)
        pub.publish(raw)
        pub.publish(_valid(*shape, sec=1, nanosec=k))
        good.add((1, k))
        # Paced by the answers: the node's input is best effort, as for a driver.
        graph.spin_until(lambda: answered() == len(good), timeout=2.0)
    assert answered() >= 0.99 * len(made), (answered(), len(made))
    for pose in poses:
        stamp = (pose.header.stamp.sec, pose.header.stamp.nanosec)
        if stamp not in good:
            assert decodable.get(struct.pack('<iI', *stamp), True), stamp
    # Fast DDS itself drops many of them (no encapsulation header, too short): those that
    # arrive and rclpy cannot decode are counted.
    assert node.pipeline.stats.rejected.get('malformed', 0) > 0


# A valid 6-leg message (no velocities) whose last 3 bytes are missing: its effort sequence's
# count is 1 byte long. rclpy refuses it, and its 154- and 155-byte versions; with all 4 bytes
# of the count (156) it is a message with no efforts.
CUT = bytes.fromhex(
    '0001000000d2496b982e0200010000000000000006000000060000006c65675f310040e1060000006c65'
    '675f32000000060000006c65675f33000000060000006c65675f34000000060000006c65675f3500ece0'
    '060000006c65675f36000000060000001e8f36455bcbcb3fd3bce3141dc9c53f1e8f36455bcbcb3fd3bc'
    'e3141dc9c53fd3bce3141dc9c53fd3bce3141dc9c53f0000000000')


def _cut_bag(path, raw, whole):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from stewart_fk_node.tools.bag_io import typestore
    writer = Writer(str(path), version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    connection = writer.add_connection('/joint_states', 'sensor_msgs/msg/JointState',
                                       typestore=typestore())
    for k, payload in enumerate([whole] * 5 + [raw, whole]):
        writer.write(connection, 10**9 * (k + 1), payload)
    writer.close()


@pytest.mark.parametrize('missing', [3, 2, 1], ids=['153', '154', '155'])
def test_a_message_cut_inside_its_effort_count_is_refused_on_every_path(graph, make_node, tmp_path,
                                                                        missing):
    from stewart_fk_node.cycle.replay_batch import CycleBatch
    from stewart_fk_node.tools.replay_main import main as replay_main
    raw = CUT + b'\0' * (3 - missing)
    whole = CUT + b'\0' * 3
    assert len(raw) == 156 - missing and not rclpy_decodes(raw) and rclpy_decodes(whole)
    node = make_node()
    published = []
    node.outputs.pose.publish = published.append
    stats = node.pipeline.stats
    for _ in range(3):
        node.on_joint_state(whole)  # the first goes the general way and arms the compiled one
    assert len(published) == 3 and node.serialized_cycle.armed_layout() is not None
    # Many messages per compiled call (the replay's): it stops before the cut one.
    run = CycleBatch(node.serialized_cycle, 8).run([whole, raw, whole], [-1] * 3)
    assert (run.count, run.missed) == (1, True)
    malformed = stats.rejected.get('malformed', 0)
    node.on_joint_state(raw)  # the compiled path's turn, armed for this layout
    assert stats.rejected.get('malformed', 0) == malformed + 1 and len(published) == 3
    # A bag holding it: refused with one line naming it, nothing written.
    _cut_bag(tmp_path / 'in', raw, whole)
    assert replay_main([str(tmp_path / 'in'), str(tmp_path / 'out'), '--no-progress']) == 2
    assert not (tmp_path / 'out').exists()
