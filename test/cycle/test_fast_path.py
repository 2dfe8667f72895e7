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

"""The node's compiled serialized path against its general path, message by message."""

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistStamped
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from ros_harness import joint_state, pose_vector
from stewart_fk_node.core import inverse_kinematics, paper_preset
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.cycle.fast_path import (CycleKind, names_pattern, RUN_MISS, RUN_WRITTEN,
                                             SerializedCycle)
from stewart_fk_node.cycle.outputs import MARKERS_PERIOD_NS, OutputPlan
from stewart_fk_node.guess.network import load_initial_guess
from stewart_fk_node.pipeline import FKPipeline
from stewart_fk_node.wire import cdr
from visualization_msgs.msg import MarkerArray

NAMES = [f'leg_{i + 1}' for i in range(6)]


def _messages():
    """Return serialized JointStates: steady motion broken by each change the node meets."""
    geometry = paper_preset()
    rate = 500.0
    smooth, _ = sample('eq23', geometry, np.arange(600) / rate)
    jumps, _ = sample('steps', geometry, np.arange(600) / rate)
    out = []
    clock = [0]

    def add(positions, names=NAMES, frame='', velocity=(), stamp=None, **edit):
        clock[0] += 2_000_000
        ns = clock[0] if stamp is None else stamp
        msg = joint_state(names, positions, sec=ns // 1_000_000_000,
                          nanosec=ns % 1_000_000_000)
        msg.header.frame_id = frame
        msg.velocity = [float(v) for v in velocity]
        out.append(serialize_message(msg))

    for row in smooth[:200]:
        add(row)
    for row in jumps[:300]:  # steps: input jumps, cold starts
        add(row)
    order = [3, 0, 5, 1, 4, 2]
    for row in smooth[200:260]:  # the same legs under names in another order
        add([row[k] for k in order], names=[NAMES[k] for k in order])
    for row in smooth[260:300]:
        add(row, frame='base_link_of_a_long_name')  # the names move in the message
    for row in smooth[300:340]:
        add(row, velocity=np.full(6, 0.01))
    add(smooth[340], velocity=np.full(5, 0.01))  # velocities of the wrong count
    add(smooth[340], velocity=[math.inf] + [0.01] * 5)
    add([math.nan] + list(smooth[340, 1:]))
    add(smooth[341])
    add(smooth[342] + 1.0)  # no pose reaches these lengths
    add(smooth[343])
    add(list(smooth[344]) + [0.1])  # 7 positions for 6 names
    add(smooth[345], names=NAMES[:5] + ['leg_x'])
    out.append(out[-3][:len(out[-3]) - 10])  # cut short
    for row in smooth[346:400]:
        add(row)
    add(smooth[400], stamp=clock[0])  # repeated stamp
    add(smooth[401], stamp=clock[0] - 10_000_000)  # backwards
    for row in smooth[402:600]:
        add(row)
    return out


OUTPUTS = ('pose', 'cov', 'twist', 'stats', 'markers')
# The estimates' stated accuracy (core.estimates): J+ within 2 rho, rho <= 1e-3.
TWIST_RTOL = 2e-3
COVARIANCE_RTOL = 4e-3


def _capture(node):
    """Return every output's published bytes, by output, caught at the node's publishers."""
    out = {name: [] for name in OUTPUTS}
    for name in OUTPUTS:
        getattr(node.outputs, name).publish = out[name].append
        node.outputs.plan.want(name, True)  # as while subscribed
    node.outputs.plan.control[MARKERS_PERIOD_NS] = 0  # every pose: comparable one by one
    return out


def _values(raw):
    status = deserialize_message(raw, DiagnosticArray).status[0]
    return status, {kv.key: kv.value for kv in status.values}


def _same_message(name, fast, general):
    """Assert that two published messages agree, to the accuracy each output states."""
    msg_type = {'pose': PoseStamped, 'cov': PoseWithCovarianceStamped, 'twist': TwistStamped,
                'markers': MarkerArray}.get(name)
    if msg_type is None:
        (a, a_values), (b, b_values) = _values(fast), _values(general)
        assert (a.level, a.name, a.message, a.hardware_id) == \
            (b.level, b.name, b.message, b.hardware_id)
        del a_values['solve_time_us'], b_values['solve_time_us']  # timings of two runs
        assert a_values == b_values
        return
    a, b = (deserialize_message(raw, msg_type) for raw in (fast, general))
    if name == 'markers':
        for x, y in zip(a.markers, b.markers):
            assert x.header == y.header and x.ns == y.ns
            np.testing.assert_allclose([(p.x, p.y, p.z) for p in x.points],
                                       [(p.x, p.y, p.z) for p in y.points], atol=1e-12)
        return
    assert a.header == b.header
    if name == 'pose':
        np.testing.assert_allclose(pose_vector(a), pose_vector(b), rtol=0, atol=1e-12)
    elif name == 'cov':
        np.testing.assert_allclose(pose_vector(a.pose), pose_vector(b.pose), atol=1e-12)
        reference = np.asarray(b.pose.covariance)
        error = np.abs(np.asarray(a.pose.covariance) - reference).max()
        assert error <= COVARIANCE_RTOL * np.abs(reference).max()
    else:
        twist = [np.array([v.x, v.y, v.z]) for v in (a.twist.linear, a.twist.angular)]
        reference = [np.array([v.x, v.y, v.z]) for v in (b.twist.linear, b.twist.angular)]
        error = np.linalg.norm(np.concatenate(twist) - np.concatenate(reference))
        assert error <= TWIST_RTOL * np.linalg.norm(np.concatenate(reference)) + 1e-15


def test_serialized_path_gives_the_general_paths_outputs_and_counts(graph, make_node):
    fast = make_node(**{'input.length_stddev': [1e-5, 2e-5, 1e-5, 3e-5, 1e-5, 2e-5]})
    general = make_node(**{'input.length_stddev': [1e-5, 2e-5, 1e-5, 3e-5, 1e-5, 2e-5]})
    general.serialized_cycle.run = lambda raw, receipt_ns=-1: RUN_MISS  # never the compiled call
    taken = []
    run = fast.serialized_cycle.run

    def counted(raw, receipt_ns=-1):
        out = run(raw, receipt_ns)
        taken.append(out is RUN_WRITTEN)
        return out

    fast.serialized_cycle.run = counted
    outputs = {id(node): _capture(node) for node in (fast, general)}
    messages = _messages()
    for k, raw in enumerate(messages):
        before = {id(node): {name: len(out) for name, out in outputs[id(node)].items()}
                  for node in (fast, general)}
        fast.on_joint_state(raw)
        general.on_joint_state(raw)
        for name in OUTPUTS:
            new = [outputs[id(node)][name][before[id(node)][name]:] for node in (fast, general)]
            assert len(new[0]) == len(new[1]), f'message {k}: {name} published {new}'
            for a, b in zip(*new):
                _same_message(name, a, b)
    assert sum(taken) > 0.8 * len(messages)  # the steady state took the compiled call
    published = outputs[id(fast)]
    assert all(len(published[name]) > 0.8 * len(messages) for name in OUTPUTS)
    snapshots = [_without_times(node.pipeline.stats.snapshot()) for node in (fast, general)]
    assert snapshots[0] == snapshots[1]
    counted_kinds = snapshots[0]
    assert counted_kinds.rejected_by_reason['non_finite'] == 1
    assert counted_kinds.rejected_by_reason['wrong_count'] == 1
    assert counted_kinds.rejected_by_reason['unknown_names'] == 1
    assert counted_kinds.rejected_by_reason['malformed'] == 1
    assert counted_kinds.stamps_repeated == 1 and counted_kinds.stamps_backwards == 1
    assert counted_kinds.input_jumps > 0
    assert counted_kinds.bad_velocities == 2
    assert counted_kinds.solves > 0.9 * len(messages)


@pytest.fixture
def cycle():
    pipeline = FKPipeline({})
    reader = cdr.JointStateReader()
    plan = OutputPlan.of('base', 'platform', pipeline.estimates.variances_m2)
    return pipeline, reader, SerializedCycle(pipeline, reader, plan)


def _without_times(stats):
    """Return a period's figures with the solve times left out (they differ run to run)."""
    return stats._replace(solve_time_mean_us=0.0, solve_time_p99_us=0.0, solve_time_max_us=0.0)


def _general(pipeline, reader, raw):
    sec, nanosec, names, positions, _ = reader.read(raw)
    return pipeline.process(names, positions, sec * 1_000_000_000 + nanosec)


def test_not_armed_until_the_pipeline_matched_the_names(cycle):
    pipeline, reader, serialized = cycle
    geometry = paper_preset()
    good = serialize_message(joint_state(NAMES, np.full(6, 0.17)))
    assert serialized.run(good) is RUN_MISS and not serialized.armed
    unknown = serialize_message(joint_state(NAMES[:5] + ['x'], np.full(6, 0.17)))
    _general(pipeline, reader, unknown)
    serialized.arm()
    assert not serialized.armed  # the reader holds names the pipeline refused
    assert _general(pipeline, reader, good).success
    serialized.arm()
    assert serialized.armed
    assert serialized.run(serialize_message(joint_state(NAMES, np.full(6, 0.171), sec=7))) \
        is RUN_WRITTEN
    written = serialized.plan.written()
    assert list(written) == ['pose']  # nothing else wanted
    msg = deserialize_message(written['pose'], PoseStamped)
    assert msg.header.stamp.sec == 7 and msg.header.frame_id == 'base'
    np.testing.assert_allclose(inverse_kinematics(geometry, pose_vector(msg)), 0.171,
                               atol=1e-7)
    # Other names in the same layout are not the armed bytes: nothing read or changed.
    other = serialize_message(joint_state(NAMES[::-1], np.full(6, 0.2)))
    inputs = pipeline.stats.inputs
    assert serialized.run(other) is RUN_MISS and pipeline.stats.inputs == inputs


def test_a_cold_start_is_solved_and_written_inside_the_compiled_call(cycle):
    pipeline, reader, serialized = cycle
    geometry = paper_preset()
    assert _general(pipeline, reader, serialize_message(
        joint_state(NAMES, np.full(6, 0.17)))).success
    serialized.arm()
    nan = serialize_message(joint_state(NAMES, [math.nan] + [0.17] * 5))
    rejected = serialized.run(nan)  # an input error: back to the solver, nothing solved
    assert rejected.kind == CycleKind.SOLVED and rejected.cycle.reject == 'non_finite'
    assert pipeline.solver.previous_pose is None
    for k, value in enumerate((0.17, 0.02)):  # without P_pre; then a jump from it
        assert serialized.run(serialize_message(joint_state(NAMES, np.full(6, value),
                                                            sec=5 + k))) is RUN_WRITTEN
        pose = pose_vector(deserialize_message(serialized.plan.written()['pose'], PoseStamped))
        np.testing.assert_allclose(inverse_kinematics(geometry, pose), value, atol=1e-7)
    snapshot = pipeline.stats.snapshot()
    assert snapshot.centre_cold_starts == 3 and snapshot.input_jumps == 1
    assert serialized.run(serialize_message(joint_state(NAMES, np.full(6, 0.0201)))) \
        is RUN_WRITTEN  # warm again, from the cold solution


def test_a_cold_start_goes_back_to_the_solver_when_the_guess_runs_in_python():
    # A guess onnxruntime serves is called from Python: the solver takes the cold start,
    # with the velocities of the same bytes (the node never decodes twice).
    calls = []

    def guess(measured):
        calls.append(measured)
        return None  # then the centre

    pipeline = FKPipeline({}, initial_guess=guess)
    reader = cdr.JointStateReader()
    serialized = SerializedCycle(pipeline, reader, OutputPlan.of(
        'base', 'platform', pipeline.estimates.variances_m2))
    assert _general(pipeline, reader, serialize_message(
        joint_state(NAMES, np.full(6, 0.17)))).success
    serialized.arm()
    msg = joint_state(NAMES, np.full(6, 0.02))  # a jump: solved cold
    msg.velocity = [0.5, -0.25, 1e-3, 0.0, 2.0, -7.5]
    run = serialized.run(serialize_message(msg))
    assert run.kind == CycleKind.SOLVED and run.cycle.success and run.cycle.result.cold_start
    assert run.velocities == list(msg.velocity) and run.stamp_ns == 1_000_000_000
    assert len(calls) == 2  # the first message's cold start, and this one's


COMPILED_FACES = {  # each compiled module's constants, and the modules that name them
    'stewart_fk_node.core._kernel': ('stewart_fk_node.core.kernel',),
    'stewart_fk_node.core._cold_start': ('stewart_fk_node.core.cold_start',),
    'stewart_fk_node.core._estimates': ('stewart_fk_node.core.estimates',),
    'stewart_fk_node.cycle._outputs': ('stewart_fk_node.cycle.outputs',),
    'stewart_fk_node.cycle._fast_path': ('stewart_fk_node.cycle.fast_path',
                                         'stewart_fk_node.pipeline.stamps'),
}


@pytest.mark.parametrize('compiled', sorted(COMPILED_FACES))
def test_the_python_faces_name_the_compiled_codes_and_layouts(compiled):
    import importlib
    constants = importlib.import_module(compiled).constants()
    named = {}
    for face in COMPILED_FACES[compiled]:
        module = importlib.import_module(face)
        named.update({name: getattr(module, name) for name in constants if hasattr(module, name)})
    assert named == constants


def test_the_compiled_cycle_takes_the_cycle_arrays_in_their_order(cycle):
    from stewart_fk_node.core.kernel import KernelArrays
    from stewart_fk_node.cycle._fast_path import CompiledCycle
    from stewart_fk_node.cycle.fast_path import CycleArrays
    kernel = CycleArrays._fields.index('legs')
    assert CycleArrays._fields[kernel:kernel + len(KernelArrays._fields)] == KernelArrays._fields
    assert CycleArrays._fields[-3:] == ('net', 'start_pose', 'cold_flags')
    serialized = cycle[2]
    arrays = serialized.arrays
    assert serialized.compiled.arrays == tuple(arrays)
    for field in ('slots', 'order', 'legs'):  # another dtype in any place is refused
        wrong = arrays._replace(**{field: np.zeros((2, 2), dtype=np.float32)})
        with pytest.raises(ValueError):
            CompiledCycle(tuple(wrong))


def test_names_changed_while_an_optional_output_was_subscribed(graph, make_node):
    # Names that change change the leg order, and the compiled way must not read the old
    # names in the new order, whichever outputs are wanted meanwhile.
    geometry = paper_preset()
    node = make_node()
    published = []
    node.outputs.pose.publish = published.append
    pose = np.array([0.02, -0.01, 0.03, 0.01, 0.02, 0.21])
    lengths = inverse_kinematics(geometry, pose)
    order = [5, 4, 3, 2, 1, 0]

    def message(names, sec):
        by_name = dict(zip(NAMES, lengths))
        return serialize_message(joint_state(names, [by_name[n] for n in names], sec=sec))

    node.on_joint_state(message(NAMES, 1))
    node.on_joint_state(message(NAMES, 2))
    node.outputs.plan.want('stats', True)  # a subscriber came
    node.on_joint_state(message([NAMES[k] for k in order], 3))
    node.outputs.plan.want('stats', False)  # ... and went
    node.on_joint_state(message(NAMES, 4))
    node.on_joint_state(message(NAMES, 5))
    assert len(published) == 5
    for data in published:
        np.testing.assert_allclose(pose_vector(deserialize_message(data, PoseStamped)), pose,
                                   atol=1e-7)


def test_padding_bytes_between_names_do_not_leave_the_compiled_call(cycle):
    # Fast CDR need not clear the padding after each name's NUL: same names, other bytes.
    pipeline, reader, serialized = cycle
    assert _general(pipeline, reader, serialize_message(
        joint_state(NAMES, np.full(6, 0.17)))).success
    serialized.arm()
    names_at, names_bytes, _ = reader.names_layout  # offset, raw, names
    pattern = names_pattern(names_bytes, names_at)
    padding = names_at + np.flatnonzero(pattern < 0)
    assert padding.size == 5 * 2  # between six names: 'leg_k' + NUL, 10 bytes, padded to 12
    raw = bytearray(serialize_message(joint_state(NAMES, np.full(6, 0.1701))))
    raw[padding[0]:padding[0] + 1] = b'\xa5'
    for at in padding[1:]:
        raw[at] = 0x66
    assert serialized.run(bytes(raw)) is RUN_WRITTEN
    raw[names_at + 8] ^= 1  # a name's byte: not the armed names
    assert serialized.run(bytes(raw)) is RUN_MISS


def _jumping_messages():
    """Return serialized JointStates with input jumps, branch-guard retries and a failure."""
    geometry = paper_preset()
    steps, _ = sample('steps', geometry, np.arange(1500) / 500.0)  # a jump every 0.5 s
    smooth, _ = sample('eq23', geometry, np.arange(200) / 500.0)  # moving: the guard's
    rows = list(steps) + list(smooth) + [smooth[-1] + 1.0] + list(steps[:50])  # unreachable
    return [serialize_message(joint_state(NAMES, row, sec=1, nanosec=2_000_000 * k))
            for k, row in enumerate(rows)]


@pytest.mark.slow
@pytest.mark.parametrize('network', [False, True], ids=['centre', 'network'])
@pytest.mark.parametrize('params', [{}, {'solver.auto_threshold': True},
                                    {'solver.branch_guard_ratio': 1e-3}],
                         ids=['defaults', 'tuner', 'branch_guard'])
def test_cold_starts_inside_the_compiled_call_are_counted_as_the_general_way(network, params):
    geometry = paper_preset()
    guess = load_initial_guess('', geometry)[0] if network else None
    fast, general = (FKPipeline(params, initial_guess=guess) for _ in range(2))
    for pipeline in (fast, general):
        if pipeline.threshold.tuner is not None:  # the same costs: the same thresholds follow
            pipeline.threshold.tuner.step_costs = (1e-6, 3e-6)
    reader = cdr.JointStateReader()
    serialized = SerializedCycle(fast, reader, OutputPlan.of(
        'base', 'platform', fast.estimates.variances_m2))
    general_reader = cdr.JointStateReader()
    written = 0
    for raw in _jumping_messages():
        run = serialized.run(raw)
        if run.kind is CycleKind.MISS:
            _general(fast, reader, raw)
            serialized.arm()
        written += run is RUN_WRITTEN
        cycle = _general(general, general_reader, raw)
        if run is RUN_WRITTEN:  # the same pose as the general way's
            pose = pose_vector(deserialize_message(serialized.plan.written()['pose'],
                                                   PoseStamped))
            np.testing.assert_allclose(pose, cycle.result.pose, rtol=0, atol=1e-12)
        assert fast.solver.threshold_m == general.solver.threshold_m
    snapshots = [_without_times(pipeline.stats.snapshot()) for pipeline in (fast, general)]
    assert snapshots[0] == snapshots[1]
    assert (snapshots[0].network_guesses if network else snapshots[0].centre_cold_starts) >= 6
    assert snapshots[0].failures_by_status['max_iterations'] + snapshots[0].failures_by_status[
        'no_descent'] + snapshots[0].failures_by_status['outside_workspace'] >= 1
    assert (snapshots[0].branch_jumps if 'solver.branch_guard_ratio' in params
            else snapshots[0].input_jumps) >= 5
    assert written > 0.9 * len(_jumping_messages())
