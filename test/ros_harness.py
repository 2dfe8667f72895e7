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

"""A real rclpy graph for tests: one context per test, spun until a condition holds."""

import time
from typing import NamedTuple

from geometry_msgs.msg import PoseStamped
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState


class Harness:
    """Context, executor, a JointState publisher and collectors for the node's outputs."""

    def __init__(self, domain_id: int) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes = []
        self._topics = set()
        self.probe = self.add(rclpy.create_node('test_probe', context=self.context))

    def add(self, node):
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def publisher(self, reliability=ReliabilityPolicy.RELIABLE, topic='joint_states'):
        return self.probe.create_publisher(
            JointState, topic, QoSProfile(depth=50, reliability=reliability))

    def collect(self, msg_type, topic, qos=50):
        bucket = []
        sub = self.probe.create_subscription(msg_type, topic, bucket.append, qos)
        self._topics.add(sub.topic_name)
        return bucket

    def poses(self, topic='platform_pose'):
        return self.collect(PoseStamped, topic)

    def spin_until(self, condition, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)
            if condition():
                return True
        return condition()

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def publish_until(self, publisher, msg, condition, timeout=10.0, every=0.1):
        """Publish ``msg`` every ``every`` s until ``condition`` (discovery may lag)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            publisher.publish(msg)
            if self.spin_until(condition, timeout=every):
                return True
        return condition()

    def wait_for_subscriber(self, publisher, timeout=10.0):
        assert self.spin_until(lambda: publisher.get_subscription_count() > 0, timeout), \
            'the node never subscribed'
        # ... and the in-process nodes' outputs have matched our collectors.
        outputs = [pub for node in self.nodes if node is not self.probe
                   for pub in node.publishers if pub.topic_name in self._topics]
        assert self.spin_until(lambda: all(p.get_subscription_count() > 0 for p in outputs),
                               timeout), 'the collectors never matched'

    def close(self):
        for node in self.nodes:
            self.executor.remove_node(node)
            node.destroy_node()
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)


def joint_state(names, positions, sec=1, nanosec=0):
    msg = JointState(name=list(names), position=[float(p) for p in positions])
    msg.header.stamp.sec = sec
    msg.header.stamp.nanosec = nanosec
    return msg


def pose_vector(msg):
    """Return (roll, pitch, yaw, x, y, z) of a PoseStamped (R = Rz Ry Rx)."""
    import math
    q = msg.pose.orientation
    roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    p = msg.pose.position
    return [roll, pitch, yaw, p.x, p.y, p.z]


def start_node(graph, namespace='', params_file=None, **params):
    """
    Add a StewartFKNode to the harness (the ``make_node`` fixture's factory).

    :param namespace: the node's namespace ('' for the root).
    :param params_file: a ``--params-file`` the node is started with, as from the command line.
    :param params: parameter overrides by dotted name.
    """
    from rclpy.parameter import Parameter
    from stewart_fk_node.ros.node import StewartFKNode
    overrides = [Parameter(k, value=v) for k, v in params.items()]
    cli_args = ['--ros-args', '--params-file', params_file] if params_file else None
    return graph.add(StewartFKNode(context=graph.context, namespace=namespace,
                                   cli_args=cli_args, parameter_overrides=overrides))


class RunningNode(NamedTuple):
    """A node in a harness, a driver publishing JointState to it, and its poses as caught."""

    node: object
    pub: object
    poses: list


def run_node(graph, **params):
    """Start a node (:func:`start_node`) with a driver it has matched and a pose catcher."""
    node = start_node(graph, **params)
    poses = graph.poses()
    pub = graph.publisher()
    graph.wait_for_subscriber(pub)
    return RunningNode(node, pub, poses)


def values(status):
    """Return a DiagnosticStatus's key/values as a dict."""
    return {kv.key: kv.value for kv in status.values}
