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

"""stewart_fk_replay: offline solving of bags, and every kind of bad bag."""

import os
import re
import sqlite3

from bad_configs import for_door, REPLAY, write
from bags import NAMES, read_topic, TYPESTORE, write_bag
import numpy as np
import pytest
from ros_harness import pose_vector
from stewart_fk_node.core import paper_preset
from stewart_fk_node.guess.network import load_initial_guess
from stewart_fk_node.params.table import defaults
from stewart_fk_node.pipeline import FKPipeline
from stewart_fk_node.tools.replay_main import main


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_replay_writes_one_pose_per_input_with_its_stamp(tmp_path, storage, capsys):
    in_bag = tmp_path / 'in'
    out_bag = tmp_path / 'out'
    stamps, disp, poses = write_bag(in_bag, seconds=1.0, storage=storage)
    assert main([str(in_bag), str(out_bag), '--storage', storage, '--no-progress']) == 0
    summary = capsys.readouterr().out
    assert '500 messages, 500 poses' in summary
    assert re.search(r'in \d+\.\d\d s \(\d+ messages/s; start-up \d+\.\d\d s\)', summary)
    out = read_topic(out_bag, '/platform_pose')
    assert len(out) == len(stamps)
    values = defaults()
    guess, _ = load_initial_guess('', paper_preset())
    pipeline = FKPipeline(values, initial_guess=guess)  # the same code path, run directly
    for (timestamp, msg), stamp, row, pose in zip(out, stamps, disp, poses):
        assert timestamp == stamp
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == stamp
        assert msg.header.frame_id == 'stewart_base'
        direct = pipeline.process(NAMES, row.tolist())
        np.testing.assert_allclose(pose_vector(msg), direct.result.pose, atol=1e-12)
        np.testing.assert_allclose(pose_vector(msg), pose, atol=1e-7)
    stats = read_topic(out_bag, '/stewart_fk_node/solver_stats')
    assert len(stats) == len(stamps)
    keys = [kv.key for kv in stats[1][1].status[0].values]
    assert keys[:3] == ['iterations', 'gnrmd_iterations', 'simplified_iterations']


def test_replay_uses_the_params_file(tmp_path):
    names = ['a', 'b', 'c', 'd', 'e', 'f']
    in_bag = tmp_path / 'in'
    write_bag(in_bag, seconds=0.2, names=names)
    params = tmp_path / 'p.yaml'
    params.write_text('stewart_fk_node:\n  ros__parameters:\n'
                      f"    joint_names: {names}\n    frame_id: 'rig'\n")
    assert main([str(in_bag), str(tmp_path / 'out'), '--params-file', str(params),
                 '--no-progress']) == 0
    out = read_topic(tmp_path / 'out', '/platform_pose')
    assert len(out) == 100 and out[0][1].header.frame_id == 'rig'
    # without the params file the names are unknown: no pose, all rejected, still exit 0
    assert main([str(in_bag), str(tmp_path / 'out2'), '--no-progress']) == 0
    assert read_topic(tmp_path / 'out2', '/platform_pose') == []
    assert len(read_topic(tmp_path / 'out2', '/stewart_fk_node/solver_stats')) == 100


def _fails(capsys, argv, message):
    assert main(argv + ['--no-progress']) == 2
    err = capsys.readouterr().err
    assert message in err, err
    return err


def test_missing_bag(tmp_path, capsys):
    _fails(capsys, [str(tmp_path / 'nope'), str(tmp_path / 'out')], 'cannot read bag')
    assert not (tmp_path / 'out').exists()


def test_bag_without_the_topic(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.1, topic='/other')
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out')], 'has no topic /joint_states')
    assert not (tmp_path / 'out').exists()


def test_topic_of_another_type(tmp_path, capsys):
    from rosbags.rosbag2 import StoragePlugin, Writer
    writer = Writer(str(tmp_path / 'in'), version=9, storage_plugin=StoragePlugin.SQLITE3)
    writer.open()
    conn = writer.add_connection('/joint_states', 'std_msgs/msg/String', typestore=TYPESTORE)
    msg = TYPESTORE.types['std_msgs/msg/String']('hello')
    writer.write(conn, 1, TYPESTORE.serialize_cdr(msg, 'std_msgs/msg/String'))
    writer.close()
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out')],
           'holds std_msgs/msg/String')
    assert not (tmp_path / 'out').exists()


def test_existing_output_is_not_overwritten(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.1)
    (tmp_path / 'out').mkdir()
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out')], 'exists')


def test_truncated_mcap(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.5, storage='mcap')
    data_file = next(p for p in (tmp_path / 'in').iterdir() if p.suffix == '.mcap')
    raw = data_file.read_bytes()
    data_file.write_bytes(raw[:len(raw) // 2])
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out')],
           f"cannot read bag {str(tmp_path / 'in')!r}: ")
    assert not (tmp_path / 'out').exists()
    assert not any(p.name.startswith('out.partial') for p in tmp_path.iterdir())


def test_corrupt_message_in_sqlite(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.2)
    db = next(p for p in (tmp_path / 'in').iterdir() if p.suffix == '.db3')
    con = sqlite3.connect(db)
    con.execute("UPDATE messages SET data = X'00010203' WHERE id = 50")
    con.commit()
    con.close()
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out')], 'corrupt')
    assert not (tmp_path / 'out').exists()
    assert not any(p.name.startswith('out.partial') for p in tmp_path.iterdir())


def test_garbage_sqlite_file(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.2)
    db = next(p for p in (tmp_path / 'in').iterdir() if p.suffix == '.db3')
    db.write_bytes(b'this is not a database' * 100)
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out')],
           f"cannot read bag {str(tmp_path / 'in')!r}: Cannot open database ")
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('body, problem', for_door(REPLAY))
def test_a_bad_params_file_stops_the_replay_naming_what(tmp_path, capsys, body, problem):
    write_bag(tmp_path / 'in', seconds=0.1)
    err = _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out'), '--params-file',
                          write(tmp_path, body)], problem)
    assert err.startswith('stewart_fk_replay: error: ') and len(err.strip().splitlines()) == 1
    assert os.path.exists(tmp_path / 'in') and not os.path.exists(tmp_path / 'out')


def test_a_params_file_for_another_node_name_stops_the_replay(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.1)
    params = tmp_path / 'p.yaml'
    params.write_text("/robot1/stewart_fk_node:\n  ros__parameters:\n    frame_id: 'a'\n")
    _fails(capsys, [str(tmp_path / 'in'), str(tmp_path / 'out'), '--params-file',
                    str(params)], 'no section applies to /stewart_fk_node')


def test_a_name_the_node_does_not_have_is_a_warning(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.1)
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters:\n    solver.threshhold: 1.0\n'
                      '    use_sim_time: true\n')
    assert main([str(tmp_path / 'in'), str(tmp_path / 'out'), '--params-file', str(params),
                 '--no-progress']) == 0
    err = capsys.readouterr().err
    assert err.startswith('stewart_fk_replay: warning: params file ') and \
        'not parameters of /stewart_fk_node (ignored, as rclpy ignores them): ' \
        'solver.threshhold\n' in err, err


def test_the_default_output_is_mcap_named_as_rosbag2_names_it(tmp_path):
    write_bag(tmp_path / 'in', seconds=0.2)
    assert main([str(tmp_path / 'in'), str(tmp_path / 'run1_poses'), '--no-progress']) == 0
    files = sorted(p.name for p in (tmp_path / 'run1_poses').iterdir())
    assert files == ['metadata.yaml', 'run1_poses_0.mcap']
    assert 'run1_poses_0.mcap' in (tmp_path / 'run1_poses' / 'metadata.yaml').read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['in', 'run1_poses']  # no scratch
    assert len(read_topic(tmp_path / 'run1_poses', '/platform_pose')) == 100


def test_tf_in_the_output_is_the_pose_of_each_input(tmp_path):
    write_bag(tmp_path / 'in', seconds=0.2)
    assert main([str(tmp_path / 'in'), str(tmp_path / 'out'), '--no-progress']) == 0
    poses = read_topic(tmp_path / 'out', '/platform_pose')
    tfs = read_topic(tmp_path / 'out', '/tf')
    assert len(tfs) == len(poses) == 100
    for (t_pose, pose), (t_tf, tf) in zip(poses, tfs):
        (transform,) = tf.transforms
        assert t_tf == t_pose and transform.header.stamp == pose.header.stamp
        assert (transform.header.frame_id, transform.child_frame_id) == (
            'stewart_base', 'stewart_platform')
        t, q = transform.transform.translation, transform.transform.rotation
        p, o = pose.pose.position, pose.pose.orientation
        assert (t.x, t.y, t.z, q.x, q.y, q.z, q.w) == (p.x, p.y, p.z, o.x, o.y, o.z, o.w)


def test_the_csv_has_a_row_per_input(tmp_path):
    import csv
    stamps, disp, poses = write_bag(tmp_path / 'in', seconds=0.2)
    assert main([str(tmp_path / 'in'), str(tmp_path / 'out'), '--csv',
                 str(tmp_path / 'run.csv'), '--no-progress']) == 0
    rows = list(csv.DictReader(open(tmp_path / 'run.csv')))
    assert len(rows) == len(stamps) == 100
    for row, stamp, pose in zip(rows, stamps, poses):
        assert row['stamp_s'] == f'{stamp // 10**9}.{stamp % 10**9:09d}'
        assert row['status'] == 'converged' and int(row['iterations']) >= 1
        got = [float(row[k]) for k in ('roll_rad', 'pitch_rad', 'yaw_rad', 'x_m', 'y_m', 'z_m')]
        np.testing.assert_allclose(got, pose, atol=1e-7)
        assert float(row['residual_max_m']) < 1e-8 and row['threshold_m'] == '0.0001'


def test_foxgloves_reader_decodes_the_output_and_its_writer_feeds_the_replay(tmp_path):
    pytest.importorskip('mcap', reason="Foxglove's mcap library (pip only, no rosdep key) is "
                        'the outside reader here')
    from mcap.reader import make_reader
    from mcap.writer import Writer as McapWriter
    write_bag(tmp_path / 'in', seconds=0.1)
    assert main([str(tmp_path / 'in'), str(tmp_path / 'out'), '--no-progress']) == 0
    with open(tmp_path / 'out' / 'out_0.mcap', 'rb') as handle:
        topics = [channel.topic for _, channel, _ in make_reader(handle).iter_messages()]
    assert topics.count('/platform_pose') == topics.count('/tf') == 50
    # A bare .mcap file, as Foxglove's library writes it, is a bag the replay reads.
    joint_states = read_topic(tmp_path / 'in', '/joint_states')
    bare = tmp_path / 'bare.mcap'
    with open(bare, 'wb') as handle:
        writer = McapWriter(handle)
        writer.start(profile='ros2')
        schema = writer.register_schema('sensor_msgs/msg/JointState', 'ros2msg', _msgdef())
        channel = writer.register_channel('/joint_states', 'cdr', schema)
        for timestamp, msg in joint_states:
            data = bytes(TYPESTORE.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
            writer.add_message(channel, log_time=timestamp, data=data, publish_time=timestamp)
        writer.finish()
    assert main([str(bare), str(tmp_path / 'from_bare'), '--no-progress']) == 0
    assert len(read_topic(tmp_path / 'from_bare', '/platform_pose')) == 50


def _msgdef():
    """Return the ros2msg schema text of JointState with its dependencies, as MCAP wants it."""
    text, _ = TYPESTORE.generate_msgdef('sensor_msgs/msg/JointState')
    return text.encode()


def _mixed_bag(path):
    """Write a bag of what a replay meets: motion, steps, unstamped inputs, bad messages."""
    from rosbags.rosbag2 import Writer
    from stewart_fk_node.core.trajectories import sample
    from stewart_fk_node.tools.bag_io import typestore
    store = typestore()
    types = store.types
    smooth, _ = sample('eq23', paper_preset(), np.arange(400) / 500.0)
    steps, _ = sample('steps', paper_preset(), np.arange(400) / 500.0)
    rows = list(smooth) + list(steps)
    names = [f'leg_{i + 1}' for i in range(6)]
    with Writer(path, version=9) as writer:
        conn = writer.add_connection('/joint_states', 'sensor_msgs/msg/JointState',
                                     typestore=store)
        for k, row in enumerate(rows):
            stamp = 0 if 300 <= k < 320 else 1_700_000_000 * 10**9 + k * 2_000_000
            position = np.array(row, dtype=float)
            if k % 97 == 50:
                position[2] = np.nan  # rejected, then a cold start
            header = types['std_msgs/msg/Header'](
                types['builtin_interfaces/msg/Time'](stamp // 10**9, stamp % 10**9), '')
            msg = types['sensor_msgs/msg/JointState'](header, names if k % 211 else names[::-1],
                                                      position, np.zeros(0), np.zeros(0))
            writer.write(conn, 1_700_000_000 * 10**9 + k * 2_000_000,
                         store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
    return len(rows)


def test_the_compiled_replay_writes_what_the_general_way_writes(tmp_path):
    from stewart_fk_node.tools.replay import replay
    count = _mixed_bag(tmp_path / 'in')
    fast = replay(str(tmp_path / 'in'), str(tmp_path / 'fast'), defaults(), progress=False)
    slow = replay(str(tmp_path / 'in'), str(tmp_path / 'slow'), defaults(), progress=False,
                  compiled=False)
    assert fast['messages'] == slow['messages'] == count
    assert 0 < fast['poses'] == slow['poses'] < count  # the NaN inputs are rejected
    for topic in ('/platform_pose', '/tf', '/stewart_fk_node/solver_stats'):
        got, expected = read_topic(tmp_path / 'fast', topic), read_topic(tmp_path / 'slow', topic)
        assert len(got) == len(expected) > 0, topic
        for (t_fast, m_fast), (t_slow, m_slow) in zip(got, expected):
            assert t_fast == t_slow
            if topic == '/platform_pose':
                assert m_fast.header.stamp == m_slow.header.stamp
                np.testing.assert_allclose(pose_vector(m_fast), pose_vector(m_slow),
                                           atol=1e-12, rtol=0)
            elif topic == '/tf':
                assert m_fast.transforms[0].header.stamp == m_slow.transforms[0].header.stamp
            else:
                fast_status, slow_status = m_fast.status[0], m_slow.status[0]
                assert (fast_status.level, fast_status.message) == \
                    (slow_status.level, slow_status.message)
                fast_values = {kv.key: kv.value for kv in fast_status.values}
                slow_values = {kv.key: kv.value for kv in slow_status.values}
                fast_values.pop('solve_time_us')  # a time, measured each way
                slow_values.pop('solve_time_us')
                assert fast_values == slow_values
