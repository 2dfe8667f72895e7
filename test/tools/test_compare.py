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

"""Replay against a reference run or a true pose: --compare, --truth-topic, --report."""

import json
import math

from bags import read_topic
import numpy as np
import pytest
from stewart_fk_node.core import paper_preset
from stewart_fk_node.core.trajectories import sample
from stewart_fk_node.core.transforms import rpy_to_quaternion
from stewart_fk_node.testing import replay_and_compare
from stewart_fk_node.tools.bag_io import typestore, write_joint_state_bag
from stewart_fk_node.tools.compare import compare_runs, PoseReport
from stewart_fk_node.tools.replay_main import main

REPORT_KEYS = {'passed', 'compared', 'missing', 'extra', 'status_changes', 'max_position_m',
               'p99_position_m', 'max_angle_rad', 'p99_angle_rad'}
START_NS = 1_700_000_000 * 10**9


def _replay(*argv):
    return main([str(a) for a in argv] + ['--no-progress'])


@pytest.fixture
def run(tmp_path):
    """Write an input bag (1 s of eq23) and replay it: (tmp_path, in, reference)."""
    write_joint_state_bag(tmp_path / 'in', seconds=1.0, start_ns=START_NS)
    assert _replay(tmp_path / 'in', tmp_path / 'ref') == 0
    return tmp_path, tmp_path / 'in', tmp_path / 'ref'


def test_the_same_code_against_its_own_output_passes(run, capsys):
    tmp_path, in_bag, ref = run
    report = tmp_path / 'r.json'
    assert _replay(in_bag, tmp_path / 'again', '--compare', ref, '--report', report) == 0
    data = json.loads(report.read_text())
    assert REPORT_KEYS <= set(data) and data['passed'] is True
    assert data['compared'] == 500 and data['missing'] == data['extra'] == 0
    assert data['max_position_m'] <= 1e-9 and data['max_angle_rad'] <= 1e-9
    assert 'PASSED against the reference: 500 compared' in capsys.readouterr().out


def test_a_loosened_tolerance_moves_the_poses_and_fails(run, capsys):
    tmp_path, in_bag, ref = run
    loose = tmp_path / 'loose.yaml'
    loose.write_text('/**:\n  ros__parameters:\n    solver.tolerance: 1.0e-4\n')
    report = tmp_path / 'r.json'
    assert _replay(in_bag, tmp_path / 'out', '--compare', ref, '--params-file', loose,
                   '--report', report) == 1
    data = json.loads(report.read_text())
    assert data['passed'] is False and data['max_position_m'] > 1e-6
    assert data['p99_position_m'] <= data['max_position_m']
    assert 'FAILED against the reference' in capsys.readouterr().out
    # the same deviation passes within tolerances that allow it
    assert _replay(in_bag, tmp_path / 'out2', '--compare', ref, '--params-file', loose,
                   '--position-tolerance', '1e-3', '--angle-tolerance', '1e-2') == 0


def test_a_reference_short_of_five_poses_reports_them_extra(run):
    tmp_path, in_bag, ref = run
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Writer
    short = tmp_path / 'short'
    with AnyReader([ref]) as reader, Writer(short, version=9) as writer:
        poses = [c for c in reader.connections if c.topic == '/platform_pose']
        conn = writer.add_connection('/platform_pose', poses[0].msgtype, typestore=typestore())
        for k, (_, timestamp, raw) in enumerate(reader.messages(connections=poses)):
            if k >= 5:
                writer.write(conn, timestamp, raw)
    report = tmp_path / 'r.json'
    assert _replay(in_bag, tmp_path / 'out', '--compare', short, '--report', report) == 0
    data = json.loads(report.read_text())
    assert (data['compared'], data['extra'], data['missing']) == (495, 5, 0)
    assert data['compared'] + data['extra'] == 500 and data['passed']


def _with_truth(path, seconds=1.0, msgtype='geometry_msgs/msg/PoseStamped'):
    """Write JointState and the true pose at the same stamps (eq23)."""
    from rosbags.rosbag2 import Writer
    store = typestore()
    types = store.types
    times = np.arange(0.0, seconds, 0.002)
    disp, poses = sample('eq23', paper_preset(), times)
    with Writer(path, version=9) as writer:
        joints = writer.add_connection('/joint_states', 'sensor_msgs/msg/JointState',
                                       typestore=store)
        truth = writer.add_connection('/platform_pose_true', msgtype, typestore=store)
        for k, (row, pose) in enumerate(zip(disp, poses)):
            stamp = START_NS + k * 2_000_000
            header = types['std_msgs/msg/Header'](
                types['builtin_interfaces/msg/Time'](stamp // 10**9, stamp % 10**9), 'base')
            msg = types['sensor_msgs/msg/JointState'](header, [f'leg_{i + 1}' for i in range(6)],
                                                      row, np.zeros(0), np.zeros(0))
            writer.write(joints, stamp, store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
            q = rpy_to_quaternion(*pose[:3])
            geometry = types['geometry_msgs/msg/Pose'](
                types['geometry_msgs/msg/Point'](*pose[3:]),
                types['geometry_msgs/msg/Quaternion'](*q))
            if msgtype.endswith('PoseStamped'):
                true = types[msgtype](header, geometry)
            else:
                true = types[msgtype](header, types['geometry_msgs/msg/PoseWithCovariance'](
                    geometry, np.zeros(36)))
            writer.write(truth, stamp, store.serialize_cdr(true, msgtype))


@pytest.mark.parametrize('msgtype', ['geometry_msgs/msg/PoseStamped',
                                     'geometry_msgs/msg/PoseWithCovarianceStamped'])
def test_every_pose_against_the_true_pose(tmp_path, msgtype):
    _with_truth(tmp_path / 'in', msgtype=msgtype)
    report = tmp_path / 'truth.json'
    assert _replay(tmp_path / 'in', tmp_path / 'out', '--truth-topic', 'platform_pose_true',
                   '--report', report) == 0
    data = json.loads(report.read_text())
    assert data['kind'] == 'truth' and data['compared'] == 500 and data['missing'] == 0
    assert data['max_position_m'] <= 1e-7 and data['max_angle_rad'] <= 1e-6
    assert _replay(tmp_path / 'in', tmp_path / 'out2', '--truth-topic', 'platform_pose_true',
                   '--position-tolerance', '1e-12') == 1  # held when a tolerance is given


@pytest.mark.parametrize('args, message', [
    (['--compare', '{in}'], "reference bag '{in}' has no topic /platform_pose"),
    (['--truth-topic', 'nothing'], "input bag '{in}' has no topic /nothing"),
    (['--truth-topic', 'joint_states'],
     'holds sensor_msgs/msg/JointState, not geometry_msgs/msg/PoseStamped or'),
    (['--compare', '{tmp}/absent'], "cannot read reference bag '{tmp}/absent'"),
])
def test_what_cannot_be_compared_stops_before_anything_is_written(run, capsys, args, message):
    tmp_path, in_bag, _ = run
    fill = {'in': str(in_bag), 'tmp': str(tmp_path)}
    assert _replay(in_bag, tmp_path / 'out', *[a.format(**fill) for a in args]) == 2
    err = capsys.readouterr().err
    assert message.format(**fill) in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('args, message', [
    (['--report', 'r.json'], '--report writes a comparison'),
    (['--compare', 'ref', '--position-tolerance', 'nan'], '--position-tolerance must be'),
    (['--compare', 'ref', '--angle-tolerance', '-1'], '--angle-tolerance must be'),
])
def test_bad_comparison_options_are_usage_errors(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as caught:
        _replay(tmp_path / 'in', tmp_path / 'out', *args)
    assert caught.value.code == 2 and message in capsys.readouterr().err


def _pose(angle=0.0, x=0.0):
    q = rpy_to_quaternion(angle, 0.0, 0.0)
    return np.array([x, 0.0, 0.2, *q])


def test_missing_poses_and_status_changes_fail_extra_ones_do_not():
    reference = {1: _pose(), 2: _pose(), 3: _pose()}
    assert compare_runs({1: _pose(), 2: _pose(), 3: _pose(), 4: _pose()}, reference).passed
    missing = compare_runs({1: _pose(), 2: _pose()}, reference)
    assert missing.missing == 1 and not missing.passed
    changed = compare_runs({1: _pose(), 2: _pose(), 3: _pose()}, reference,
                           now_solved={1: True, 2: True, 3: True, 4: False},
                           reference_solved={1: True, 2: True, 3: True, 4: True})
    assert changed.status_changes == 1 and not changed.passed


def test_the_errors_are_the_distance_and_the_rotation_angle():
    report = compare_runs({1: _pose(angle=1e-6, x=3e-9)}, {1: _pose()})
    assert isinstance(report, PoseReport)
    assert math.isclose(report.max_position_m, 3e-9, rel_tol=1e-6)
    assert math.isclose(report.max_angle_rad, 1e-6, rel_tol=1e-6)  # small angles exactly
    flipped = compare_runs({1: -_pose()}, {1: _pose()})  # -q is the same rotation
    assert flipped.max_angle_rad < 1e-12


def test_the_testing_api_returns_the_report_for_a_users_test(run):
    tmp_path, in_bag, ref = run
    report = replay_and_compare(str(in_bag), str(ref))
    assert report.passed and report.compared == 500, report.summary()
    loose = tmp_path / 'loose.yaml'
    loose.write_text('/**:\n  ros__parameters:\n    solver.tolerance: 1.0e-8\n'
                     '    solver.tolerance: 1.0e-4\n')
    with pytest.warns(UserWarning, match=r'solver.tolerance is given twice .*\(lines 3 and 4\)'):
        assert not replay_and_compare(str(in_bag), str(ref), params_file=str(loose)).passed
    with pytest.raises(ValueError, match='reference bag'):
        replay_and_compare(str(in_bag), str(in_bag))
    assert len(read_topic(ref, '/platform_pose')) == 500
