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
Everything the node publishes, and how one cycle's result becomes its messages.

Every output goes out as CDR bytes: rclpy's message objects cost more CPU than the solve
(docs/design.md). In the steady state the compiled cycle has written them into the plan's
slots (:meth:`NodeOutputs.publish_written`); otherwise they are encoded here from the
pipeline's :class:`Cycle` (:meth:`NodeOutputs.publish_cycle`), with the same layouts.
"""

from __future__ import annotations

from typing import Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistStamped
import numpy as np
from rclpy.event_handler import PublisherEventCallbacks, QoSPublisherMatchedInfo
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.qos_overriding_options import QoSOverridingOptions
from visualization_msgs.msg import MarkerArray

from .markers import PlatformMarkers
from ..core.transforms import rpy_to_quaternion
from ..cycle.outputs import markers_due, OutputPlan, WRITTEN
from ..params.topics import (DIAGNOSTICS, MARKERS, PLATFORM_POSE, PLATFORM_POSE_COV,
                             PLATFORM_TWIST, SOLVER_STATS, TF)
from ..pipeline import Cycle, FKPipeline
from ..pipeline.diagnostics import stats_array
from ..wire import cdr


class NodeOutputs:
    """
    The node's publishers and writers, from its activation to its deactivation.

    The optional outputs (covariance, twist, stats, markers) are computed only while
    subscribed: the publishers' matched events set what the plan writes (asking rcl for
    subscriber counts every cycle cost more than the solve).

    :param node: the node that owns the publishers.
    :param pipeline: the pipeline whose cycles are published.
    :param plan: the compiled cycle's slots (what is wanted is set on it here).
    :param markers: the markers' writer.
    :param frame_id: the base frame; ``platform_frame_id`` the platform's (/tf).
    :param stats_name: the per-cycle status' name; ``hardware_id`` its id.
    :param tf_publish: publish /tf (``tf.publish``) when tf2_msgs is installed.
    """

    def __init__(self, node: Node, pipeline: FKPipeline, plan: OutputPlan,
                 markers: PlatformMarkers, frame_id: str, platform_frame_id: str,
                 stats_name: str, hardware_id: str, tf_publish: bool) -> None:
        self._node = node
        self._pipeline = pipeline
        self.plan = plan
        self._markers = markers
        self._stats_name = stats_name
        self._hardware_id = hardware_id
        self._pose_writer = cdr.PoseStampedWriter(frame_id)
        self._tf_writer = cdr.TFMessageWriter(frame_id, platform_frame_id)
        self._cov_writer = cdr.PoseWithCovarianceWriter(frame_id)
        self._twist_writer = cdr.TwistStampedWriter(frame_id)
        qos = QoSOverridingOptions.with_default_policies()
        self.pose = node.create_publisher(PoseStamped, PLATFORM_POSE.name, 10,
                                          qos_overriding_options=qos)
        plan.want('pose', True)
        self.cov = self._optional('cov', PoseWithCovarianceStamped, PLATFORM_POSE_COV.name)
        self.twist = self._optional('twist', TwistStamped, PLATFORM_TWIST.name)
        self.stats = self._optional('stats', DiagnosticArray, SOLVER_STATS.name)
        self.diagnostics = node.create_publisher(DiagnosticArray, DIAGNOSTICS.name, 10,
                                                 qos_overriding_options=qos)
        self.markers = self._optional('markers', MarkerArray, MARKERS.name)
        self.tf = self._tf_publisher() if tf_publish else None
        plan.want('tf', self.tf is not None)
        self._slots = [(slot, plan.starts[slot], publisher) for slot, publisher in plan.targets(
            {'pose': self.pose, 'tf': self.tf, 'cov': self.cov, 'twist': self.twist,
             'stats': self.stats, 'markers': self.markers})]

    def _optional(self, key: str, msg_type, topic: str):
        """Publish ``topic`` (the plan's slot ``key``) while subscribed."""
        def matched(info: QoSPublisherMatchedInfo) -> None:
            self.plan.want(key, info.current_count > 0)

        publisher = self._node.create_publisher(
            msg_type, topic, 10, event_callbacks=PublisherEventCallbacks(matched=matched),
            qos_overriding_options=QoSOverridingOptions.with_default_policies())
        self.plan.want(key, publisher.get_subscription_count() > 0)
        return publisher

    def _tf_publisher(self):
        """Return the /tf publisher, or None (tf2_msgs not installed)."""
        try:
            from tf2_msgs.msg import TFMessage
        except ImportError:
            self._node.get_logger().info(
                'TF off: tf2_msgs is not installed here (the pip route has no tf2_msgs '
                'wheel; a system ROS 2 has it); set tf.publish false to say nothing')
            return None
        # tf2_ros' TransformBroadcaster: reliable, volatile, depth 100.
        return self._node.create_publisher(TFMessage, TF.name, QoSProfile(depth=100))

    @property
    def topics(self) -> str:
        """Return the resolved names of the main outputs, for the log at start."""
        return ', '.join(publisher.topic_name for publisher in (
            self.pose, self.cov, self.twist, self.stats, self.diagnostics))

    def destroy(self) -> None:
        """Destroy every publisher: nothing goes out any more."""
        for publisher in (self.pose, self.cov, self.twist, self.stats, self.diagnostics,
                          self.markers, self.tf):
            if publisher is not None:
                self._node.destroy_publisher(publisher)

    def publish_written(self) -> None:
        """Publish what the compiled cycle wrote into the plan's slots."""
        # Once per message: a plain loop (a list of the written ones costs more).
        lengths = self.plan.slots[:, WRITTEN].tolist()
        buffer = self.plan.buffer
        for slot, start, publisher in self._slots:
            length = lengths[slot]
            if length:
                publisher.publish(buffer[start:start + length].tobytes())

    def publish_cycle(self, stamp_ns: int, cycle: Cycle, velocities: Sequence[float]) -> None:
        """Publish a cycle of the general way: its pose and estimates if solved, its stats."""
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        plan = self.plan
        if cycle.success:
            quaternion = self._publish_pose(sec, nanosec, cycle.result.pose)
            # The estimates cost a Jacobian at the pose: only while subscribed.
            want_cov, want_twist = plan.wanted('cov'), plan.wanted('twist')
            if want_cov or want_twist:
                self._publish_estimates(sec, nanosec, cycle, quaternion, velocities,
                                        want_cov, want_twist)
        if plan.wanted('stats'):
            self.publish_stats(sec, nanosec, cycle)

    def publish_stats(self, sec: int, nanosec: int, cycle: Cycle) -> None:
        """Publish one cycle's ``~/solver_stats`` (only while subscribed: checked by callers)."""
        self.stats.publish(stats_array(sec, nanosec, self._stats_name, self._hardware_id, cycle,
                                       self._pipeline.threshold_m))

    def _publish_pose(self, sec: int, nanosec: int, pose: Sequence[float]) -> tuple:
        """Publish a solved pose (and its /tf, markers when due); return its quaternion."""
        roll, pitch, yaw, x, y, z = pose
        quaternion = rpy_to_quaternion(roll, pitch, yaw)
        self.pose.publish(self._pose_writer.write(sec, nanosec, x, y, z, *quaternion))
        if self.tf is not None:
            self.tf.publish(self._tf_writer.write(sec, nanosec, x, y, z, *quaternion))
        if self.plan.wanted('markers') and markers_due(self.plan.control):  # as compiled
            self.markers.publish(self._markers.update(pose, sec, nanosec))
        return quaternion

    def _publish_estimates(self, sec: int, nanosec: int, cycle: Cycle, quaternion: tuple,
                           velocities: Sequence[float], want_cov: bool,
                           want_twist: bool) -> None:
        # At a singular J there is no estimate (inf entries): nothing is published, as the
        # compiled cycle does (core.estimates.NO_C).
        pose = cycle.result.pose
        pinv: Optional[np.ndarray] = None
        if want_cov:
            pinv, _ = self._pipeline.estimates.sensitivity(pose)
            covariance = self._pipeline.estimates.covariance(pose, pinv).ravel()
            if np.all(np.isfinite(covariance)):
                self.cov.publish(self._cov_writer.write(
                    sec, nanosec, (pose[3], pose[4], pose[5], *quaternion),
                    covariance.tolist()))
        if not want_twist:
            return
        twist = self._pipeline.twist(cycle, velocities, pinv)
        if twist is not None and np.isfinite(np.concatenate(twist[:2])).all():
            self.twist.publish(self._twist_writer.write(sec, nanosec, twist.linear.tolist(),
                                                        twist.angular.tolist()))
