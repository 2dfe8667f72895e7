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
stewart_fk_replay: solve every JointState of a rosbag2 bag offline and write the poses.

Reads sqlite3 or mcap bags with ``rosbags`` (no ROS runtime), runs each message through the
node's :class:`~stewart_fk_node.pipeline.FKPipeline` with the node's parameter file, and
writes ``platform_pose`` (PoseStamped, the input's stamps) and the per-cycle solver stats to
the output bag. The output is written under a temporary name and renamed only when complete.
"""

from __future__ import annotations

import csv
import itertools
import os
import shutil
import sys
import time
from typing import Dict, Optional, Tuple

from ..core.transforms import rpy_to_quaternion
from ..cycle.fast_path import CycleKind, SerializedCycle
from ..cycle.outputs import OutputPlan
from ..cycle.replay_batch import CycleBatch
from ..params.table import hardware_id_of, NODE_NAME
from ..params.topics import TF
from ..pipeline import Cycle, FKPipeline
from ..pipeline.diagnostics import stats_array, stats_status_name
from ..pipeline.stamps import InputStamps
from ..wire import cdr

JOINT_STATE = 'sensor_msgs/msg/JointState'
POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'
DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'
STATS_STATUS_NAME = stats_status_name(NODE_NAME)  # the node's, without a namespace


class ReplayError(Exception):
    """A bag or configuration problem: reported in one line, exit code 2."""


def _topic(name: str) -> str:
    return name if name.startswith('/') else '/' + name


class _Progress:
    """A progress bar on stderr when it is a terminal, at most every 0.2 s."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = max(total, 1)
        self.enabled = enabled and sys.stderr.isatty()
        self._last = 0.0

    def update(self, done: int, final: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not final and now - self._last < 0.2:
            return
        self._last = now
        share = min(done / self.total, 1.0)
        bar = '#' * int(30 * share)
        sys.stderr.write(f'\r[{bar:<30}] {100 * share:5.1f} % {done}/{self.total} messages')
        if final:
            sys.stderr.write('\n')
        sys.stderr.flush()


def check_configuration(values: Dict) -> None:
    """
    Build the pipeline once, so that a bad configuration is one error before any bag.

    :raises ReplayError: naming the parameter.
    """
    _pipeline(values)


def _pipeline(values: Dict) -> FKPipeline:
    """Build the node's pipeline from parameter values; notes go to stderr."""
    try:
        pipeline = FKPipeline.from_params(values)
    except ValueError as exc:
        raise ReplayError(f'configuration: {exc}') from None
    for line in (pipeline.guess_note, getattr(pipeline.initial_guess, 'reference_note', '')):
        if line:
            print(f'stewart_fk_replay: {line}', file=sys.stderr)
    return pipeline


def _input_connections(reader, in_bag: str, input_topic: str) -> list:
    """Return the bag's JointState connections on ``input_topic``, or a ReplayError."""
    wanted = _topic(input_topic)
    connections = [c for c in reader.connections if c.topic == wanted]
    if not connections:
        topics = sorted({c.topic for c in reader.connections})
        raise ReplayError(f'bag {in_bag!r} has no topic {wanted} (topics: {topics})')
    wrong = [c.msgtype for c in connections if c.msgtype != JOINT_STATE]
    if wrong:
        raise ReplayError(f'topic {wanted} in {in_bag!r} holds {wrong[0]}, not {JOINT_STATE}')
    return connections


class _Output:
    """The output bag's connections (and the CSV) and what one cycle writes to them."""

    def __init__(self, writer, typestore, values: Dict, pose_topic: str,
                 stats_topic: str, csv_handle=None) -> None:
        self._writer = writer
        self._pose = writer.add_connection(_topic(pose_topic), POSE_STAMPED,
                                           typestore=typestore)
        self._stats = writer.add_connection(_topic(stats_topic), DIAGNOSTIC_ARRAY,
                                            typestore=typestore)
        self._tf = (writer.add_connection(TF.name, TF.msg_type, typestore=typestore)
                    if values['tf.publish'] else None)
        # The compiled cycle's slots the bag takes, and the plan that holds them.
        self._connections = {name: connection for name, connection in (
            ('pose', self._pose), ('tf', self._tf), ('stats', self._stats))
            if connection is not None}
        self._plan: Optional[OutputPlan] = None
        self._frame_id = values['frame_id']
        self._platform_frame_id = values['platform_frame_id']
        self._hardware_id = hardware_id_of(values, '/')
        self._csv = csv.writer(csv_handle) if csv_handle is not None else None
        if self._csv is not None:
            self._csv.writerow(CSV_COLUMNS)
        self.poses = 0

    def serialized_cycle(self, pipeline: FKPipeline, reader: cdr.JointStateReader,
                         stamps: InputStamps) -> Optional[SerializedCycle]:
        """Return the node's compiled cycle writing this bag's outputs (None with a CSV)."""
        if self._csv is not None:
            return None  # the CSV's rows come from the general way's cycle
        plan = OutputPlan.of(self._frame_id, self._platform_frame_id,
                             pipeline.estimates.variances_m2, STATS_STATUS_NAME,
                             self._hardware_id)
        for name in self._connections:
            plan.want(name, True)
        self._plan = plan
        self.targets = plan.targets(self._connections)
        return SerializedCycle(pipeline, reader, plan, stamps.code)

    def write_batch(self, batch: CycleBatch, count: int, timestamps: list) -> None:
        """Write what the compiled cycle wrote for the batch's first ``count`` messages."""
        batch.write(count, timestamps, self.targets, self._writer.write)
        self.poses += count

    def write(self, timestamp: int, sec: int, nanosec: int, cycle: Cycle,
              threshold_m: float) -> None:
        """Write the cycle's pose and /tf (when solved) and its stats, stamped like the input."""
        if cycle.success:
            roll, pitch, yaw, x, y, z = cycle.result.pose
            pose7 = (x, y, z, *rpy_to_quaternion(roll, pitch, yaw))
            self._writer.write(self._pose, timestamp,
                               cdr.pose_stamped(sec, nanosec, self._frame_id, pose7))
            if self._tf is not None:
                self._writer.write(self._tf, timestamp, cdr.tf_message(
                    sec, nanosec, self._frame_id, self._platform_frame_id, pose7))
            self.poses += 1
        self._writer.write(self._stats, timestamp, stats_array(
            sec, nanosec, STATS_STATUS_NAME, self._hardware_id, cycle, threshold_m))
        if self._csv is not None:
            self._csv.writerow(_csv_row(sec, nanosec, cycle, threshold_m))


class _NoBag:
    """An output that writes nothing: the compiled cycle with no output wanted."""

    targets: list = []

    def __init__(self) -> None:
        self.poses = 0

    def serialized_cycle(self, pipeline: FKPipeline, reader: cdr.JointStateReader,
                         stamps: InputStamps) -> SerializedCycle:
        """Return the node's compiled cycle, writing no output but the pose it always does."""
        plan = OutputPlan.of('', '', pipeline.estimates.variances_m2)
        return SerializedCycle(pipeline, reader, plan, stamps.code)

    def write_batch(self, batch: CycleBatch, count: int, timestamps: list) -> None:
        """Count the batch's written messages."""
        self.poses += count

    def write(self, timestamp: int, sec: int, nanosec: int, cycle: Cycle,
              threshold_m: float) -> None:
        """Count a solved cycle."""
        self.poses += cycle.success


# One row per input (--csv): its stamp, the pose (empty when none), and the solve.
CSV_COLUMNS = ('stamp_s', 'x_m', 'y_m', 'z_m', 'roll_rad', 'pitch_rad', 'yaw_rad', 'status',
               'iterations', 'factorizations', 'solve_time_us', 'residual_max_m',
               'threshold_m')


def _csv_row(sec: int, nanosec: int, cycle: Cycle, threshold_m: float) -> list:
    stamp = f'{sec}.{nanosec:09d}'
    result = cycle.result
    if result is None:
        return [stamp, '', '', '', '', '', '', f'rejected:{cycle.reject}', 0, 0, '', '',
                f'{threshold_m:g}']
    roll, pitch, yaw, x, y, z = result.pose
    pose = [repr(v) for v in (x, y, z, roll, pitch, yaw)] if cycle.success else [''] * 6
    return [stamp, *pose, result.status.value, result.iterations, result.factorizations,
            f'{cycle.solve_time_s * 1e6:.2f}', f'{result.residual_max_m:.3g}',
            f'{threshold_m:g}']


def _decode(joint_states: cdr.JointStateReader, typestore, raw: bytes, msgtype: str):
    """Return (sec, nanosec, names, positions) of one serialized JointState."""
    decoded = joint_states.read(raw)  # fast path: little-endian CDR
    if decoded is None:
        msg = typestore.deserialize_cdr(raw, msgtype)
        return (msg.header.stamp.sec, msg.header.stamp.nanosec, list(msg.name),
                msg.position.tolist())
    return decoded[:4]


def _solve_all(messages, pipeline: FKPipeline, output: _Output, bar: _Progress,
               stamps: InputStamps, typestore, compiled: bool = True) -> int:
    """
    Solve each (connection, timestamp, raw) of ``messages``, writing each; return how many.

    The messages' raw CDR goes to the node's compiled cycle, many messages per call
    (:class:`CycleBatch`), which writes the pose, /tf and stats bytes that go into the bag as
    they are; what it does not take goes the general way, as in the node. Where
    ``input.stamp`` stamps an input on arrival, the bag's receive time stands for it.
    Without ``compiled`` (and for the CSV) every message takes the general way; with the
    threshold tuner, one message per call.
    """
    joint_states = cdr.JointStateReader()
    serialized = output.serialized_cycle(pipeline, joint_states, stamps) if compiled else None
    general = _General(typestore, joint_states, pipeline, output, stamps, serialized)
    if serialized is None:
        count = 0
        for connection, timestamp, raw in messages:
            count += 1
            general.solve(connection, timestamp, raw)
            if bar.enabled and not count & 255:  # it redraws at most every 0.2 s anyway
                bar.update(count)
        return count
    batch = CycleBatch(serialized, 1 if pipeline.auto_threshold else 64)
    header_only = stamps.mode == 'header'
    count = 0
    while True:
        chunk = list(itertools.islice(messages, batch.size))
        if not chunk:
            return count
        _solve_chunk(chunk, batch, general, output, header_only)
        count += len(chunk)
        if bar.enabled:
            bar.update(count)


def solve_messages(pipeline: FKPipeline, messages, stamps: InputStamps, typestore) -> int:
    """
    Solve each (connection, timestamp, raw) of ``messages`` as the replay does, writing nothing.

    The pipeline's statistics hold the result (the sweep's table); return how many.
    """
    return _solve_all(messages, pipeline, _NoBag(), _Progress(0, False), stamps, typestore)


def _solve_chunk(chunk: list, batch: CycleBatch, general: '_General', output: _Output,
                 header_only: bool) -> None:
    """Solve the (connection, timestamp, raw) messages of ``chunk`` in order."""
    raws = [raw for _, _, raw in chunk]
    timestamps = [timestamp for _, timestamp, _ in chunk]
    receipts = [-1] * len(chunk) if header_only else timestamps
    first = 0
    while first < len(chunk):
        run = batch.run(raws[first:], receipts[first:])
        last = run.last
        written = run.count if last.kind is CycleKind.WRITTEN else max(run.count - 1, 0)
        output.write_batch(batch, written, timestamps[first:first + written])
        if run.count and last.kind is not CycleKind.WRITTEN:  # solved past a failed warm cycle
            sec, nanosec = divmod(last.stamp_ns, 1_000_000_000)
            output.write(timestamps[first + run.count - 1], sec, nanosec, last.cycle,
                         general.pipeline.solver.threshold_m)
        first += run.count
        if run.missed:
            general.solve(*chunk[first])
            first += 1


class _General:
    """The general way for one message: decode, the pipeline, re-arm the compiled cycle."""

    def __init__(self, typestore, joint_states: cdr.JointStateReader, pipeline: FKPipeline,
                 output: _Output, stamps: InputStamps,
                 serialized: Optional[SerializedCycle]) -> None:
        self.typestore = typestore
        self.joint_states = joint_states
        self.pipeline = pipeline
        self.output = output
        self.stamps = stamps
        self.serialized = serialized

    def solve(self, connection, timestamp: int, raw: bytes) -> None:
        """Solve one message the general way and write its outputs."""
        sec, nanosec, names, positions = _decode(self.joint_states, self.typestore, raw,
                                                 connection.msgtype)
        by_node = self.stamps.by_node(raw)
        if by_node:
            sec, nanosec = divmod(timestamp, 1_000_000_000)
        pipeline = self.pipeline
        cycle = pipeline.process(names, positions, sec * 1_000_000_000 + nanosec, by_node)
        if self.serialized is not None:
            self.serialized.arm()
        self.output.write(timestamp, sec, nanosec, cycle, pipeline.solver.threshold_m)


def _typestore():
    """Load the bag library and return its Jazzy type store (its first call imports them all)."""
    from rosbags.rosbag2 import Reader, Writer  # noqa: F401 (loaded here, not per bag)
    from rosbags.typesys import get_typestore, Stores
    return get_typestore(Stores.ROS2_JAZZY)


def _replay_into(partial: str, in_bag: str, pipeline: FKPipeline, values: Dict,
                 options: Dict, typestore) -> Tuple[int, int]:
    """Write the whole output to ``partial``; return (messages, poses) or a ReplayError."""
    from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
    try:
        reader = Reader(in_bag)
        reader.open()
    except (ReaderError, OSError, ValueError) as exc:
        raise ReplayError(f'cannot read bag {in_bag!r}: {exc}') from None
    messages = 0
    try:
        connections = _input_connections(reader, in_bag, options['input_topic'])
        total = sum(c.msgcount for c in connections)
        if not total:
            raise ReplayError(f'bag {in_bag!r} holds no message on '
                              f"{_topic(options['input_topic'])}")
        bar = _Progress(total, options['progress'])
        plugin = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
        writer = Writer(partial, version=9, storage_plugin=plugin[options['storage']])
        writer.open()
        csv_handle = open(options['csv'] + '.partial', 'w', newline='',
                          encoding='utf-8') if options['csv'] else None
        try:
            output = _Output(writer, typestore, values,
                             options['pose_topic'], options['stats_topic'], csv_handle)
            messages = _solve_all(reader.messages(connections=connections), pipeline, output,
                                  bar, InputStamps(values['input.stamp'], 0.0), typestore,
                                  options.get('compiled', True))
        finally:
            writer.close()
            if csv_handle is not None:
                csv_handle.close()
        bar.update(messages, final=True)
    except ReplayError:
        raise
    except (ReaderError, WriterError, OSError) as exc:
        raise ReplayError(f'bag {in_bag!r} is truncated or corrupt after {messages} '
                          f'messages: {exc}') from None
    except Exception as exc:  # a message rosbags cannot decode: corrupt data
        raise ReplayError(f'bag {in_bag!r} is corrupt after {messages} messages '
                          f'({type(exc).__name__}: {exc})') from None
    finally:
        reader.close()
    if messages < total:
        raise ReplayError(f'bag {in_bag!r} is truncated: {messages} of {total} messages')
    return messages, output.poses


def replay(in_bag: str, out_bag: str, values: Dict, input_topic: str = 'joint_states',
           pose_topic: str = 'platform_pose',
           stats_topic: str = 'stewart_fk_node/solver_stats', storage: str = 'mcap',
           progress: bool = True, csv_path: str = '', compiled: bool = True) -> Dict:
    """
    Solve every JointState of ``in_bag`` on ``input_topic``; write ``out_bag`` (and the CSV).

    ``compiled`` False takes the general way for every message (the reference the compiled
    cycle is held to).

    :return: the summary figures: ``seconds`` from opening the bags to closing them,
        ``startup_seconds`` before (the pipeline, the bag library's first load).
    :raises ReplayError: for a missing or unreadable bag, a missing topic, another message
        type, or an output that exists; no partial output is left behind.
    """
    began = time.perf_counter()
    pipeline = _pipeline(values)
    typestore = _typestore()
    for path in (out_bag, csv_path):
        if path and os.path.exists(path):
            raise ReplayError(f'output {path!r} exists: choose a new path')
    options = {'input_topic': input_topic, 'pose_topic': pose_topic,
               'stats_topic': stats_topic, 'storage': storage, 'progress': progress,
               'csv': csv_path, 'compiled': compiled}
    # Written under a temporary folder, in a folder of the output's own name (rosbags names
    # the data file after it), and moved into place only when whole.
    name = os.path.basename(out_bag.rstrip(os.sep))
    scratch = f'{out_bag.rstrip(os.sep)}.partial-{os.getpid()}'
    partial = os.path.join(scratch, name)
    start = time.perf_counter()
    try:
        messages, solved = _replay_into(partial, in_bag, pipeline, values, options, typestore)
        _name_as_rosbag2(partial, name)
        os.rename(partial, out_bag)
        if csv_path:
            os.rename(csv_path + '.partial', csv_path)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
        if csv_path and os.path.exists(csv_path + '.partial'):
            os.remove(csv_path + '.partial')
    seconds = time.perf_counter() - start
    stats = pipeline.stats.snapshot()
    return {'messages': messages, 'poses': solved, 'failures': stats.failures_by_status,
            'rejected': stats.rejected_by_reason, 'seconds': seconds,
            'startup_seconds': start - began, 'rate': messages / seconds if seconds > 0 else 0.0}


def _name_as_rosbag2(bag: str, name: str) -> None:
    """Rename the data file NAME.ext to NAME_0.ext, as rosbag2 names its first file."""
    for ext in ('.mcap', '.db3'):
        old = os.path.join(bag, name + ext)
        if os.path.exists(old):
            os.rename(old, os.path.join(bag, f'{name}_0{ext}'))
            metadata = os.path.join(bag, 'metadata.yaml')
            with open(metadata, encoding='utf-8') as handle:
                text = handle.read()
            with open(metadata, 'w', encoding='utf-8') as handle:
                handle.write(text.replace(f' {name}{ext}\n', f' {name}_0{ext}\n'))


def format_summary(summary: Dict) -> str:
    """Return the end-of-run summary."""
    failures = {k: v for k, v in summary['failures'].items() if v}
    rejected = {k: v for k, v in summary['rejected'].items() if v}
    return (f"{summary['messages']} messages, {summary['poses']} poses, failures "
            f'{failures or 0}, rejected {rejected or 0}, in {summary["seconds"]:.2f} s '
            f"({summary['rate']:.0f} messages/s; start-up {summary['startup_seconds']:.2f} s)")
