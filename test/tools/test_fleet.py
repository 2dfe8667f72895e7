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

"""Many bags at once: --output-dir, --jobs, a dask.distributed cluster, and bad bags among them."""

import sys

from bags import read_topic, write_bag
import pytest
from stewart_fk_node.tools.replay_main import main

TOPICS = ('/platform_pose', '/tf', '/stewart_fk_node/solver_stats')


def _fleet(tmp_path, count=3, seconds=0.4):
    bags = []
    for k, trajectory in zip(range(count), ('eq23', 'all_axes', 'steps', 'actuators_1_3')):
        path = tmp_path / 'fleet' / f'run{k}'
        write_bag(path, trajectory=trajectory, seconds=seconds)
        bags.append(str(path))
    return bags


def _messages(bag):
    """Return every output message by topic, decoded; of the stats all but the time taken."""
    out = {topic: [(t, repr(msg)) for t, msg in read_topic(bag, topic)] for topic in TOPICS[:2]}
    out[TOPICS[2]] = [(t, msg.header, msg.status[0].level, msg.status[0].message,
                       [(kv.key, kv.value) for kv in msg.status[0].values
                        if kv.key != 'solve_time_us'])
                      for t, msg in read_topic(bag, TOPICS[2])]
    return out


def _singles(tmp_path, bags):
    """Replay each bag alone, the one-bag form: the reference."""
    out = {}
    for bag in bags:
        name = bag.rsplit('/', 1)[-1]
        assert main([bag, str(tmp_path / 'single' / name), '--no-progress']) == 0
        out[name] = _messages(tmp_path / 'single' / name)
    return out


@pytest.mark.parametrize('jobs', ['1', '2', '0'])
def test_each_bag_of_a_batch_equals_its_one_process_replay(tmp_path, capsys, jobs):
    bags = _fleet(tmp_path)
    assert main(['--output-dir', str(tmp_path / 'out'), *bags, '--jobs', jobs,
                 '--no-progress']) == 0
    out = capsys.readouterr().out
    assert 'stewart_fk_replay: 3 of 3 bags written, 600 messages, 600 poses in ' in out
    for name in ('run0', 'run1', 'run2'):
        assert f'stewart_fk_replay: {name}: 200 messages, 200 poses' in out
    reference = _singles(tmp_path, bags)
    for name, messages in reference.items():
        assert _messages(tmp_path / 'out' / name) == messages, name


@pytest.mark.slow
def test_the_batch_on_a_dask_cluster_equals_the_local_run(tmp_path, capsys):
    pytest.importorskip('distributed', reason='dask.distributed (requirements/cluster.txt; '
                        'no rosdep key) runs --scheduler')
    from distributed import LocalCluster
    bags = _fleet(tmp_path, count=4, seconds=0.2)
    with LocalCluster(n_workers=2, threads_per_worker=1, host='127.0.0.1',
                      dashboard_address=None, processes=True) as cluster:
        assert main(['--output-dir', str(tmp_path / 'out'), *bags, '--scheduler',
                     cluster.scheduler_address, '--no-progress']) == 0
    assert '4 of 4 bags written, 400 messages' in capsys.readouterr().out
    for name, messages in _singles(tmp_path, bags).items():
        assert _messages(tmp_path / 'out' / name) == messages, name


def test_bad_bags_are_reported_by_name_and_the_others_still_written(tmp_path, capsys):
    from rosbags.rosbag2 import StoragePlugin, Writer
    good = _fleet(tmp_path, count=2, seconds=0.2)
    truncated = tmp_path / 'fleet' / 'truncated'
    write_bag(truncated, seconds=0.4, storage='mcap')
    data = next(truncated.glob('*.mcap'))
    data.write_bytes(data.read_bytes()[:len(data.read_bytes()) // 2])
    empty = tmp_path / 'fleet' / 'empty'
    writer = Writer(str(empty), version=9, storage_plugin=StoragePlugin.SQLITE3)
    writer.open()
    from bags import TYPESTORE
    writer.add_connection('/joint_states', 'sensor_msgs/msg/JointState', typestore=TYPESTORE)
    writer.close()
    missing = tmp_path / 'fleet' / 'missing'
    bags = [good[0], str(truncated), str(empty), str(missing), good[1]]
    assert main(['--output-dir', str(tmp_path / 'out'), *bags, '--jobs', '2',
                 '--no-progress']) == 1
    out = capsys.readouterr().out
    assert 'truncated: failed: cannot read bag' in out
    assert "empty: failed: bag '" in out and 'holds no message on /joint_states' in out
    assert 'missing: failed: cannot read bag' in out
    assert '2 of 5 bags written' in out and 'failed: ' in out.splitlines()[-1]
    assert sorted(p.name for p in (tmp_path / 'out').iterdir()) == ['run0', 'run1']


@pytest.mark.parametrize('argv, message', [
    (['a', 'b', '--jobs', '2'], 'give IN_BAG OUT_BAG, or --output-dir'),
    (['a', 'b', 'c'], 'give IN_BAG OUT_BAG, or --output-dir'),
    (['--output-dir', 'd', 'a', '--csv', 'x.csv'], '--csv writes one file'),
])
def test_the_two_forms_are_told_apart(argv, message, capsys):
    with pytest.raises(SystemExit) as stopped:
        main(argv)
    assert stopped.value.code == 2 and message in capsys.readouterr().err


def test_two_inputs_of_one_name_and_a_missing_dask_are_clear_errors(tmp_path, capsys,
                                                                    monkeypatch):
    bags = _fleet(tmp_path, count=1, seconds=0.1)
    write_bag(tmp_path / 'other' / 'run0', seconds=0.1)
    assert main(['--output-dir', str(tmp_path / 'out'), bags[0],
                 str(tmp_path / 'other' / 'run0'), '--no-progress']) == 2
    assert 'would both write' in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, 'distributed', None)  # as if not installed
    assert main(['--output-dir', str(tmp_path / 'out2'), *bags, '--scheduler',
                 'tcp://127.0.0.1:1', '--no-progress']) == 2
    assert 'pip install "stewart_fk_node[cluster]"' in capsys.readouterr().err
