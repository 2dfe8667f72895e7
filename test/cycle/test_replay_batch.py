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

"""CycleBatch: many messages per compiled call, each as SerializedCycle.run takes it."""

import numpy as np
import pytest
from stewart_fk_node.cycle.fast_path import CycleKind, SerializedCycle
from stewart_fk_node.cycle.outputs import OutputPlan, SLOT_NAMES
from stewart_fk_node.cycle.replay_batch import CycleBatch
from stewart_fk_node.guess.network import load_initial_guess
from stewart_fk_node.pipeline import FKPipeline
from stewart_fk_node.wire import cdr
from test_fast_path import _messages, _same_message, _without_times

WRITTEN_SLOTS = ('pose', 'cov', 'twist', 'stats')


def _setup(guess):
    pipeline = FKPipeline({}, initial_guess=guess)
    reader = cdr.JointStateReader()
    plan = OutputPlan.of('base', 'platform', pipeline.estimates.variances_m2, 'stats', 'hw')
    for name in WRITTEN_SLOTS:
        plan.want(name, True)
    return pipeline, reader, SerializedCycle(pipeline, reader, plan)


def _general(pipeline, reader, serialized, raw):
    try:
        sec, nanosec, names, positions, _ = reader.read(raw)
    except ValueError:  # cut short: the node rejects it as malformed
        return ('malformed',)
    cycle = pipeline.process(names, positions, sec * 1_000_000_000 + nanosec)
    serialized.arm()
    return ('general', cycle.success, cycle.reject)


def _one_by_one(guess, messages):
    pipeline, reader, serialized = _setup(guess)
    targets = serialized.plan.targets({name: name for name in SLOT_NAMES})
    seen = []
    for raw in messages:
        run = serialized.run(raw)
        if run.kind is CycleKind.MISS:
            seen.append((_general(pipeline, reader, serialized, raw), {}))
        elif run.kind is CycleKind.WRITTEN:
            seen.append(((CycleKind.WRITTEN,), dict(serialized.plan.written_to(targets))))
        else:
            seen.append(((CycleKind.SOLVED, run.cycle.success, run.cycle.reject), {}))
    return seen, pipeline.stats.snapshot()


def _batched(guess, messages, size):
    pipeline, reader, serialized = _setup(guess)
    batch = CycleBatch(serialized, size)
    targets = serialized.plan.targets({name: name for name in SLOT_NAMES})
    seen = []
    first = 0
    while first < len(messages):
        chunk = messages[first:first + size]
        run = batch.run(chunk, [-1] * len(chunk))
        for k in range(run.count):
            last = run.last if k == run.count - 1 else None
            if last is None or last.kind is CycleKind.WRITTEN:
                written = {name: bytes(data) for name, data in batch.written_to(k, targets)}
                seen.append(((CycleKind.WRITTEN,), written))
            else:
                seen.append(((CycleKind.SOLVED, last.cycle.success, last.cycle.reject), {}))
        first += run.count
        if run.missed:
            seen.append((_general(pipeline, reader, serialized, messages[first]), {}))
            first += 1
        assert run.count or run.missed
    return seen, pipeline.stats.snapshot(), batch


@pytest.mark.parametrize('size', [1, 7, 64])
@pytest.mark.parametrize('network', [False, True], ids=['centre', 'network'])
def test_each_message_is_what_the_one_message_cycle_makes_of_it(size, network):
    guess = load_initial_guess('', FKPipeline({}).geometry)[0] if network else None
    messages = _messages()
    expected, expected_stats = _one_by_one(guess, messages)
    got, stats, _ = _batched(guess, messages, size)
    assert len(got) == len(expected) == len(messages)
    kinds = {what[0] for what, _ in expected}
    assert {CycleKind.WRITTEN, CycleKind.SOLVED, 'general'} <= kinds
    for k, ((what, written), (want, want_written)) in enumerate(zip(got, expected)):
        assert what == want, k
        assert sorted(written) == sorted(want_written), k
        for name in written:
            _same_message(name, written[name], want_written[name])
    assert _without_times(stats) == _without_times(expected_stats)


def test_a_batch_stops_before_a_message_of_another_layout_and_after_a_cold_start():
    messages = _messages()
    pipeline, reader, serialized = _setup(None)
    batch = CycleBatch(serialized, 64)
    run = batch.run(messages[:10], [-1] * 10)
    assert (run.count, run.missed) == (0, True)  # not armed yet
    _general(pipeline, reader, serialized, messages[0])
    run = batch.run(messages[1:11], [-1] * 10)
    assert (run.count, run.last.kind, run.missed) == (10, CycleKind.WRITTEN, False)
    run = batch.run(messages[200:264], [-1] * 64)  # the steps: the first is a jump
    assert run.count == 1 and run.last.kind is CycleKind.WRITTEN and not run.missed
    assert pipeline.stats.snapshot().input_jumps == 1
    assert batch.run([], []).count == 0


def test_outputs_are_views_until_the_next_run_and_the_size_is_checked():
    with pytest.raises(ValueError, match='size'):
        CycleBatch(_setup(None)[2], 0)
    got, _, batch = _batched(None, _messages()[:80], 64)
    pose = SLOT_NAMES.index('pose')
    views = batch.written_to(0, [(pose, 'pose')])
    assert len(views) == 1 and isinstance(views[0][1], memoryview)
    assert np.frombuffer(views[0][1], np.uint8).size == len(got[-1][1]['pose'])
    targets = [(SLOT_NAMES.index(name), name) for name in WRITTEN_SLOTS]
    calls = []
    batch.write(2, [11, 12], targets, lambda *call: calls.append(call))
    expected = [(name, stamp, bytes(data)) for k, stamp in ((0, 11), (1, 12))
                for name, data in batch.written_to(k, targets)]
    assert [(name, stamp, bytes(data)) for name, stamp, data in calls] == expected
    assert {'pose', 'stats'} <= {name for name, _, _ in calls}


def test_the_compiled_batch_stops_at_bounds_outside_its_data():
    _, _, serialized = _setup(None)
    serialized.compiled.names_at = 0  # any armed layout: the bounds are checked first
    out = np.zeros(1024, dtype=np.uint8)
    tables = [np.zeros((2, len(SLOT_NAMES)), dtype=np.int64) for _ in range(2)]
    ints = np.zeros((2, 16), dtype=np.int64)
    floats = np.zeros((2, 6))
    for bounds in ([[0, 11]], [[-1, 4]], [[5, 2]]):
        count = serialized.compiled.run_batch(
            bytes(10), np.array(bounds, dtype=np.int64), np.full(1, -1, dtype=np.int64), out,
            *tables, ints, floats)
        assert count == 0, bounds
