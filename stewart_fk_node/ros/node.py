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
stewart_fk_node: JointState in, PoseStamped, solver stats and diagnostics out.

A thin ROS shell over :class:`stewart_fk_node.pipeline.FKPipeline`: convert, solve, convert,
publish. Parameters come from :data:`stewart_fk_node.params.PARAMS`.
"""

from __future__ import annotations

import gc
import time
from typing import Any, Dict, List, Optional, Sequence

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.lifecycle import LifecycleState, Node as LifecycleNode, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from sensor_msgs.msg import JointState

from .cli import params_files_of
from .inputs import decode_joint_state, InputClock
from .markers import MARKER_PERIOD_S, PlatformMarkers
from .parameters import check_parameters, declare_from_table, report_params_file
from .process import run_node
from .publishers import NodeOutputs
from .threads import pin_process, set_realtime_priority
from ..cycle.fast_path import CycleKind, SerializedCycle
from ..cycle.outputs import OutputPlan
from ..params.table import hardware_id_of
from ..params.topics import JOINT_STATES
from ..pipeline import FKPipeline
from ..pipeline.diagnostics import (diagnostic_fields, LEVEL_OK, LEVEL_WARN, stats_status_name,
                                    status_name)
from ..pipeline.stamps import InputStamps
from ..wire import cdr


class FKShell:
    """
    The forward kinematics node's work, in the steps of a managed node's life.

    :meth:`declare` (at construction), :meth:`configure` (geometry, model, pipeline, the
    compiled kernels), :meth:`activate` (subscription, publishers, diagnostics timer),
    :meth:`deactivate` and :meth:`cleanup` undo the last two. :class:`StewartFKNode` runs the
    first three at once; :class:`StewartFKLifecycleNode` on its transitions.

    :ivar pipeline: the pipeline while configured, else None.
    :ivar outputs: the publishers while active (:class:`NodeOutputs`), else None.
    :ivar serialized_cycle: the compiled cycle while configured (:class:`SerializedCycle`),
        else None.
    :ivar input_subscription: the JointState subscription while active, else None (its
        callback is :meth:`on_joint_state`).
    """

    def declare(self, params_files: Sequence[str] = ()) -> None:
        """
        Declare the node's state, the parameter table, and the parameter callbacks.

        :param params_files: the ``--params-file`` files the node was started with: one none
            of whose sections applies to this node's name is warned about.
        """
        # The whole state of the shell; configure() and activate() fill it in.
        self.pipeline: Optional[FKPipeline] = None
        self.outputs: Optional[NodeOutputs] = None
        self.serialized_cycle: Optional[SerializedCycle] = None
        self._plan: Optional[OutputPlan] = None
        self._markers: Optional[PlatformMarkers] = None
        self._input_clock: Optional[InputClock] = None  # input.stamp on the node's clock
        self._joint_states = cdr.JointStateReader()
        self.input_subscription = None
        self._diag_timer = None
        self._active = False
        self._last_input_ns: Optional[int] = None  # monotonic
        self._period_start_ns = 0
        self._values = declare_from_table(self)
        for path in params_files:
            report_params_file(self, path)
        self.add_on_set_parameters_callback(check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

    def configure(self) -> None:
        """
        Build the geometry, the network and the pipeline from the parameters.

        :raises ValueError: for a bad configuration (the message names the parameter).
        """
        values = self._values
        self.pipeline = pipeline = FKPipeline.from_params(values)
        for note in (pipeline.guess_note, getattr(pipeline.initial_guess, 'reference_note', '')):
            if note:  # no network, onnxruntime serves, or unchecked
                self.get_logger().warning(note)
        info = getattr(pipeline.initial_guess, 'reference_info', '')
        if info:  # onnxruntime absent: nothing to check against
            self.get_logger().info(info)
        self._input_clock = InputClock(self, InputStamps(values['input.stamp'],
                                                         values['input.max_stamp_age']))
        self._markers = PlatformMarkers(pipeline.geometry, values['frame_id'])
        self._plan = OutputPlan.of(
            values['frame_id'], values['platform_frame_id'], pipeline.estimates.variances_m2,
            stats_status_name(self.display_name), self.hardware_id,
            (self._markers.template, self._markers.offsets), MARKER_PERIOD_S)
        self.serialized_cycle = SerializedCycle(pipeline, self._joint_states, self._plan,
                                                self._input_clock.stamps.code)
        geometry = pipeline.geometry
        self.get_logger().info(
            f'{geometry.n_legs} legs (fingerprint {geometry.fingerprint()}), joints '
            f'{pipeline.joint_names}, {pipeline.length_mode} input, frame '
            f"'{values['frame_id']}', initial guess: {_guess_kind(pipeline.initial_guess)}")

    def activate(self) -> None:
        """Create the publishers, the subscription and the diagnostics timer."""
        values = self._values
        self.outputs = NodeOutputs(
            self, self.pipeline, self._plan, self._markers, values['frame_id'],
            values['platform_frame_id'], stats_status_name(self.display_name),
            self.hardware_id, values['tf.publish'])
        # input.queue_depth is the default; qos_overrides./joint_states.subscription.* win.
        qos = QoSProfile(depth=values['input.queue_depth'],
                         reliability=qos_profile_sensor_data.reliability,
                         durability=qos_profile_sensor_data.durability,
                         history=qos_profile_sensor_data.history)
        # Inputs DDS reports lost on the way (the transport's drops) are counted, not
        # silent; those a full queue replaces DDS does not report (docs/design.md).
        self.input_subscription = self.create_subscription(
            JointState, JOINT_STATES.name, self.on_joint_state, qos, raw=True,
            qos_overriding_options=QoSOverridingOptions.with_default_policies(),
            event_callbacks=SubscriptionEventCallbacks(message_lost=self._on_lost))
        self._last_input_ns = None
        self._period_start_ns = time.monotonic_ns()
        self._diag_timer = self.create_timer(values['diagnostics.period'],
                                             self._on_diagnostics_timer)
        self._active = True
        self.get_logger().info(_interface_line(self.input_subscription, self.outputs))

    def deactivate(self) -> None:
        """
        Destroy the subscription, the publishers and the timer: nothing in, nothing out.

        An event the executor took before (an input, a timer tick) may still be handled after
        this: each callback begins by checking that the outputs it needs are there.
        """
        self._active = False
        outputs, self.outputs = self.outputs, None
        self.destroy_timer(self._diag_timer)
        self.destroy_subscription(self.input_subscription)
        outputs.destroy()

    def cleanup(self) -> None:
        """Release the pipeline, the model and the serialized path."""
        self.pipeline = None
        self.serialized_cycle = None
        self._plan = None

    @property
    def display_name(self) -> str:
        """Return the name in the status names: the fully qualified one, without the '/'."""
        return self.get_fully_qualified_name().lstrip('/')

    @property
    def hardware_id(self) -> str:
        """Return the diagnostics' hardware_id: the parameter's, else from the namespace."""
        return hardware_id_of(self._values, self.get_namespace())

    @property
    def parameter_values(self) -> Dict[str, Any]:
        """Return the table's parameters in force now, by dotted name (a copy)."""
        return dict(self._values)

    # -- parameters -------------------------------------------------------------------------

    def _apply_parameters(self, parameters: List[Parameter]) -> None:
        for parameter in parameters:
            if parameter.name == 'use_sim_time' and self.pipeline is not None:
                self._input_clock.follow_sim_time()
            if parameter.name in self._values:
                self._values[parameter.name] = parameter.value
            if self.pipeline is not None:  # else configure() takes the new value
                self.pipeline.configure(parameter.name, parameter.value)
            if parameter.name == 'diagnostics.period' and self._active:
                self._diag_timer.cancel()
                self.destroy_timer(self._diag_timer)
                self._diag_timer = self.create_timer(parameter.value,
                                                     self._on_diagnostics_timer)

    # -- the cycle --------------------------------------------------------------------------

    def on_joint_state(self, raw: bytes) -> None:
        """
        Answer one serialized JointState: the input subscription's callback.

        Every input goes through here, from DDS or handed in (a test, an in-process driver).
        """
        # Raw in, serialized out: in the steady state one compiled call writes every wanted
        # output (cycle.fast_path), stamped as input.stamp says; the rest goes the general
        # way: decode, process, publish.
        outputs = self.outputs
        if outputs is None:
            # Taken before a deactivate, handled after it (both executors run transitions
            # and callbacks on one thread): dropped, as an inactive node drops its input.
            return
        try:
            clock = self._input_clock
            # Under /clock the compiled cycle cannot read the ROS clock: it is handed it.
            receipt_ns = clock.receipt_ns(raw) if clock.receipt_from_ros else -1
            serialized = self.serialized_cycle
            run = serialized.run(raw, receipt_ns)
            self._last_input_ns = time.monotonic_ns()
            kind = run.kind
            if kind is CycleKind.MISS:
                self._general(raw, receipt_ns)
                return
            if serialized.by_node != clock.stamps.last_by_node:
                clock.follow_stamping(serialized.by_node)
            if kind is CycleKind.WRITTEN:
                outputs.publish_written()
            else:  # read, and solved past a failed warm cycle
                outputs.publish_cycle(run.stamp_ns, run.cycle, run.velocities)
        except _rclpy.RCLError:
            # SIGINT shut the context down while this cycle ran: its outputs go nowhere.
            if self.context.ok():
                raise

    def _general(self, raw: bytes, receipt_ns: int) -> None:
        """Decode, solve and publish a message the compiled cycle did not read."""
        decoded, problem = decode_joint_state(self._joint_states, raw)
        if decoded is None:  # counted as malformed, nothing published but its stats
            cycle = self.pipeline.reject('malformed', problem)
            if self._plan.wanted('stats'):
                self.outputs.publish_stats(0, 0, cycle)  # no stamp to copy
            return
        sec, nanosec, names, positions, velocities = decoded
        stamp_ns = sec * 1_000_000_000 + nanosec
        clock = self._input_clock
        by_node = clock.stamps.by_node(raw)
        clock.follow_stamping(by_node)
        if by_node:
            stamp_ns = receipt_ns if receipt_ns >= 0 else clock.now_ns()
        elif clock.stamps.watching_age:  # the first input comes this way
            clock.check_age(stamp_ns, clock.now_ns())
        cycle = self.pipeline.process(names, positions, stamp_ns, by_node)
        # For these names if the pipeline matched them, else disarmed: the names (and so the
        # leg order) may change from one message to the next.
        self.serialized_cycle.arm()
        self.outputs.publish_cycle(stamp_ns, cycle, velocities)

    def _on_lost(self, info) -> None:
        """Count the inputs DDS reports lost, while there is a pipeline to count them."""
        pipeline = self.pipeline
        if pipeline is not None:
            pipeline.stats.record_lost(info.total_count_change)

    def _on_diagnostics_timer(self) -> None:
        if self.outputs is None:  # a tick taken before a deactivate
            return
        try:
            self._publish_diagnostics()
        except _rclpy.RCLError:
            if self.context.ok():
                raise

    def _publish_diagnostics(self) -> None:
        # Encoded to CDR directly: built as rclpy message objects (a KeyValue a key) the status
        # would stall the executor thread, and so the next input, once per period.
        now_ns = time.monotonic_ns()
        period_s = max((now_ns - self._period_start_ns) * 1e-9, 1e-9)
        self._period_start_ns = now_ns
        since = None if self._last_input_ns is None else (now_ns - self._last_input_ns) * 1e-9
        pipeline = self.pipeline
        level, message, values = diagnostic_fields(
            pipeline.stats.snapshot(), period_s, since,
            self._values['diagnostics.stale_timeout'], pipeline.solver.threshold_m,
            pipeline.solver.tolerance_m, self._values['diagnostics.condition_warn'],
            pipeline.auto_threshold, self._input_clock.stamps.source)
        if pipeline.guess_note and level == LEVEL_OK:
            level = LEVEL_WARN
            message = f'{message}; {pipeline.guess_note}'
        clock_ns = self.get_clock().now().nanoseconds
        stamps = self._input_clock.stamps
        if since is not None and not stamps.last_by_node and stamps.watching_age:
            # The compiled path reads no clock: the last input's arrival on the node's clock.
            self._input_clock.check_age(pipeline.stats.last_stamp_ns or 0,
                                        clock_ns - (now_ns - self._last_input_ns))
        sec, nanosec = divmod(clock_ns, 1_000_000_000)
        self.outputs.diagnostics.publish(cdr.diagnostic_array(
            sec, nanosec, '', level[0], status_name(self.display_name), message,  # one byte
            self.hardware_id, values))


class StewartFKNode(FKShell, Node):
    """
    The forward kinematics node: configured and active from its construction.

    :raises ValueError: for a bad configuration (the message names the parameter).
    """

    def __init__(self, params_files: Sequence[str] = (), **kwargs) -> None:
        Node.__init__(self, 'stewart_fk_node', **kwargs)
        self.declare(params_files or params_files_of(kwargs.get('cli_args') or ()))
        self.configure()
        self.activate()


class StewartFKLifecycleNode(FKShell, LifecycleNode):
    """
    The same node, managed (``--lifecycle``): unconfigured until told otherwise.

    configure builds the geometry, loads the model and the compiled kernels; activate
    subscribes and publishes; deactivate stops both; cleanup and shutdown release everything.
    A bad configuration fails the configure transition with the reason in the log.
    """

    def __init__(self, params_files: Sequence[str] = (), **kwargs) -> None:
        LifecycleNode.__init__(self, 'stewart_fk_node', **kwargs)
        self.declare(params_files or params_files_of(kwargs.get('cli_args') or ()))
        self.get_logger().info('unconfigured: configure and activate me through '
                               f'{self.get_fully_qualified_name()}/change_state')

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build the pipeline; FAILURE (and unconfigured) for a bad configuration."""
        try:
            self.configure()
        except ValueError as exc:
            self.get_logger().error(f'configuration error: {exc}')
            self.cleanup()
            return TransitionCallbackReturn.FAILURE
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Subscribe and publish."""
        self.activate()
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the input and the outputs."""
        self.deactivate()
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Release the pipeline."""
        self.cleanup()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Release everything, from whichever state."""
        if self._active:
            self.deactivate()
        self.cleanup()
        return TransitionCallbackReturn.SUCCESS


def _interface_line(subscription, outputs: NodeOutputs) -> str:
    """Return the resolved topics and the input's QoS, for the log at start."""
    qos = subscription.qos_profile
    reliability = 'best effort' if qos.reliability == ReliabilityPolicy.BEST_EFFORT \
        else 'reliable'
    return (f'listening on {subscription.topic_name} ({reliability}, depth {qos.depth}), '
            f'publishing {outputs.topics}')


def _guess_kind(guess) -> str:
    """Return how cold starts begin, for the log at start."""
    if guess is None:
        return 'workspace centre'
    return f'network ({guess.kind})'


def settle_process(node: FKShell) -> None:
    """
    Apply what the node's parameters ask of its whole process, after the node is made.

    Not in the node's constructor: binding CPUs, SCHED_FIFO and freezing the collector act on
    every thread and object of the process, so only the executable that owns the process
    does them (:func:`main`), once every thread the node needs (DDS, onnxruntime) exists.

    :raises ValueError: naming ``cpu_affinity`` or ``realtime_priority`` (see
        :mod:`.threads`).
    """
    values = node.parameter_values
    # Every object made so far (modules, onnxruntime, numpy) lives as long as the node: keep
    # the garbage collector from rescanning them: its full collections stalled cycles.
    gc.collect()
    gc.freeze()
    cpus = values['cpu_affinity']
    if cpus:
        pin_process(cpus)
        node.get_logger().info(f'all threads on CPU {list(cpus)} (cpu_affinity)')
    priority = values['realtime_priority']
    if priority:
        set_realtime_priority(priority)
        node.get_logger().info(f'all threads at SCHED_FIFO priority {priority} '
                               '(realtime_priority)')


def run(args: Sequence[str], options) -> int:
    """Run the node with the options :mod:`.node_main` parsed (``args``: the whole argv)."""
    kind = StewartFKLifecycleNode if options.lifecycle else StewartFKNode
    files = params_files_of(args)
    return run_node('stewart_fk_node', '', lambda: kind(params_files=files), args,
                    settle=settle_process, options=options)
