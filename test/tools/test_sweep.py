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

"""stewart_fk_replay IN --sweep NAME=V1,V2,...: one bag solved once per value."""

import json

import pytest
from rclpy.parameter import Parameter
from stewart_fk_node.tools.bag_io import write_joint_state_bag
from stewart_fk_node.tools.replay_main import main
from stewart_fk_node.tools.sweep import parse_sweep, recommended, SweepRow
import yaml


def _replay(*argv):
    return main([str(a) for a in argv] + ['--no-progress'])


@pytest.fixture
def bag(tmp_path):
    write_joint_state_bag(tmp_path / 'in', seconds=1.0)
    return tmp_path / 'in'


def test_three_thresholds_give_three_rows_and_a_recommended_one(bag, tmp_path, capsys):
    report, png = tmp_path / 'sweep.json', tmp_path / 'sweep.png'
    # As a user types them: rcl's parameter files read 1e-5 as a double too.
    assert _replay(bag, '--sweep', 'solver.threshold=1e-5,1e-4,1e-3', '--report', report,
                   '--plot', png) == 0
    data = json.loads(report.read_text())
    assert data['parameter'] == 'solver.threshold'
    assert [row['value'] for row in data['rows']] == [1e-5, 1e-4, 1e-3]
    assert all(row['inputs'] == 500 and row['failures'] == 0 for row in data['rows'])
    assert data['recommended'] in (1e-5, 1e-4, 1e-3)
    out = capsys.readouterr().out
    assert out.count('(recommended)') == 1
    assert f"recommended solver.threshold = {data['recommended']}" in out
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_values_run_in_parallel_give_the_same_work(bag, tmp_path):
    rows = {}
    for jobs in ('1', '2'):
        path = tmp_path / f'{jobs}.json'
        assert _replay(bag, '--sweep', 'solver.max_iterations=1,10', '--jobs', jobs,
                       '--report', path) == 0
        rows[jobs] = [(r['value'], r['iterations_mean'], r['failures'])
                      for r in json.loads(path.read_text())['rows']]
    assert rows['1'] == rows['2']
    assert rows['1'][0][2] > 0 and rows['1'][1][2] == 0  # one iteration cannot converge


@pytest.mark.parametrize('name, value', [('solver.threshold', 1e-3),
                                         ('solver.auto_threshold', True),
                                         ('solver.max_iterations', 2)])
def test_a_row_counts_the_work_the_general_way_does(bag, name, value):
    # The row comes from the node's compiled cycle; its counts are those of the general way.
    import numpy as np
    from stewart_fk_node.core import paper_preset
    from stewart_fk_node.guess.network import load_initial_guess
    from stewart_fk_node.params.table import defaults
    from stewart_fk_node.pipeline import FKPipeline
    from stewart_fk_node.tools.sweep import read_inputs, solve_with
    from stewart_fk_node.wire import cdr
    values = {**defaults(), name: value}
    inputs = read_inputs(str(bag), 'joint_states')
    row = solve_with(values, inputs, value)
    guess = load_initial_guess('', paper_preset())[0]  # as the replay loads it
    reader, pipeline = cdr.JointStateReader(), FKPipeline(values, initial_guess=guess)
    cycles = []
    for _, raw, _ in inputs:
        sec, nanosec, names, positions, _ = reader.read(raw)
        cycles.append(pipeline.process(names, positions, sec * 1_000_000_000 + nanosec))
    iterations = [c.result.iterations for c in cycles]
    assert row.inputs == len(inputs) == 500
    assert row.failures == sum(not c.success for c in cycles)
    assert row.iterations_mean == pytest.approx(np.mean(iterations), abs=1e-12)
    assert row.iterations_max == max(iterations)
    assert row.factorizations_mean == pytest.approx(
        np.mean([c.result.factorizations for c in cycles]), abs=1e-12)
    assert 0 < row.solve_time_median_us <= row.solve_time_p99_us


@pytest.mark.parametrize('text, values', [
    ('solver.threshold=5e-5', [5e-5]), ('solver.threshold=1.0e-5, 2E-4', [1e-5, 2e-4]),
    ('solver.threshold=1', [1.0]), ('solver.max_iterations=3,0x10', [3, 16]),
    ('solver.auto_threshold=true,off', [True, False]),
])
def test_values_are_read_by_the_parameters_type_as_a_params_file_reads_them(text, values):
    name, got = parse_sweep(text)
    assert name == text.split('=')[0]
    assert got == values and [type(v) for v in got] == [type(v) for v in values]


@pytest.mark.parametrize('text', ['solver.tolerance=1.0', 'frame_id=a', 'solver.threshold=big',
                                  'solver.threshold=true', 'solver.max_iterations=1.5',
                                  'solver.max_iterations=0', 'solver.auto_threshold=1'])
def test_a_refused_value_reads_as_ros2_param_set_refuses_it(graph, make_node, text):
    name, value = text.split('=')
    with pytest.raises(ValueError) as caught:
        parse_sweep(text)
    node = make_node()
    refused = node.set_parameters([Parameter(name, value=yaml.safe_load(value))])[0]
    assert not refused.successful
    assert str(caught.value) == f'Setting parameter failed: {refused.reason}'


@pytest.mark.parametrize('argv, message', [
    (['--sweep', 'nothing=1'], '--sweep: NAME=V1,V2,... with NAME a solver parameter'),
    (['--sweep', 'diagnostics.period=1.0'], 'a solver parameter'),
    (['--sweep', 'solver.threshold=1.0e-4,1.0e-4'], 'values repeat'),
])
def test_what_cannot_be_swept_is_one_line(bag, capsys, argv, message):
    assert _replay(bag, *argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize('argv', [['out', '--sweep', 'solver.threshold=1.0e-4'],
                                  ['--plot', 'x.png']])
def test_sweep_options_in_the_wrong_place_are_usage_errors(bag, argv):
    with pytest.raises(SystemExit) as caught:
        _replay(bag, *argv)
    assert caught.value.code == 2


def _row(value, median, p99, failures=0):
    return SweepRow(value, 10, 1.0, 1, 0.1, median, p99, failures)


def test_the_recommended_value_is_the_fastest_without_failures():
    assert recommended([_row(1, 2.0, 9.0), _row(2, 3.0, 4.0)]) == 1
    assert recommended([_row(1, 2.0, 9.0, failures=1), _row(2, 3.0, 4.0)]) == 2
    assert recommended([_row(1, 2.04, 9.0), _row(2, 2.01, 4.0)]) == 2  # a tie: smaller p99
    assert recommended([_row(1, 2.0, 9.0, failures=3)]) is None
