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

"""A bag played into the running node, recorded, equals the offline replay of that bag."""

import os
import subprocess
import sys
import threading

from bags import play, read_topic, Recorder, write_bag
from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import Harness, pose_vector
from sensor_msgs.msg import JointState
from stewart_fk_node.tools.replay_main import main as replay_main

# Seconds each, several processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.slow

NODE = os.path.join(sys.prefix, 'lib', 'stewart_fk_node', 'stewart_fk_node')


@pytest.mark.parametrize('trajectory', ['eq23', 'actuators_1_3'])
def test_live_node_matches_offline_replay(ros_domain_id, tmp_path, trajectory):
    in_bag = tmp_path / 'in'
    stamps, _, _ = write_bag(in_bag, trajectory=trajectory, seconds=1.0)
    offline = tmp_path / 'offline'
    assert replay_main([str(in_bag), str(offline), '--no-progress']) == 0

    # A deep input queue: on this shared 2-core machine a stall of the node must not drop
    # best-effort inputs (a drop makes the next cycle start cold, so poses differ by ~1e-8).
    params = tmp_path / 'params.yaml'
    params.write_text('stewart_fk_node:\n  ros__parameters:\n    input.queue_depth: 1000\n')
    graph = Harness(ros_domain_id)
    node = subprocess.Popen([NODE, '--ros-args', '--log-level', 'warn', '--params-file',
                             str(params)])
    recorded = tmp_path / 'recorded'
    try:
        recorder = Recorder(graph.probe, recorded, PoseStamped, 'platform_pose',
                            'geometry_msgs/msg/PoseStamped')
        pub = graph.probe.create_publisher(JointState, 'joint_states',
                                           QoSProfile(depth=100,
                                                      reliability=ReliabilityPolicy.RELIABLE))
        assert graph.spin_until(lambda: pub.get_subscription_count() > 0
                                and graph.probe.count_publishers('platform_pose') > 0, 30.0)
        graph.spin_for(1.0)  # the node's publisher matches the recorder too
        result = {}
        # The player has its own thread; the recorder writes from this one (sqlite's rule).
        player = threading.Thread(target=lambda: result.update(sent=play(in_bag, pub)))
        player.start()
        graph.spin_until(lambda: recorder.count >= len(stamps) and not player.is_alive(),
                         30.0)
        player.join()
        recorder.close()
        sent = result['sent']
    finally:
        node.terminate()
        node.wait(timeout=20)
        graph.close()
    assert sent == len(stamps)
    live = read_topic(recorded, '/platform_pose')
    reference = read_topic(offline, '/platform_pose')
    assert len(live) == len(reference) == len(stamps)  # one pose per input
    for (t_live, m_live), (t_ref, m_ref), stamp in zip(live, reference, stamps):
        assert t_live == t_ref == stamp
        np.testing.assert_allclose(pose_vector(m_live), pose_vector(m_ref), atol=1e-9, rtol=0)
