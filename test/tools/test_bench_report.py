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

"""The benchmark's markdown file: one section per mode, each replaced by its latest run."""

import subprocess
import sys

import pytest
from stewart_fk_node.tools.bench.command import MODES, parse, without_markdown
from stewart_fk_node.tools.bench.node_process import SYSTEMS
from stewart_fk_node.tools.bench.report import SECTIONS, table, write_section


def test_a_section_replaces_only_its_own_and_keeps_the_order(tmp_path):
    path = str(tmp_path / 'docs' / 'benchmarks.md')
    write_section(path, 'node', 'stewart_fk_bench --node', 'machine: A\n\nnode run 1')
    write_section(path, 'tables', 'stewart_fk_bench', 'machine: B\n\ntables run 1')
    write_section(path, 'node', 'stewart_fk_bench --node --node-rate 2000',
                  'machine: C\n\nnode run 2')
    text = open(path).read()
    assert text.startswith('# Benchmarks\n')
    assert 'node run 1' not in text and 'node run 2' in text and 'tables run 1' in text
    assert text.index(SECTIONS['tables']) < text.index(SECTIONS['node'])
    assert 'Command: `stewart_fk_bench --node --node-rate 2000`' in text
    assert text.count('<!-- bench: node -->') == 1 and text.count('<!-- end: node -->') == 1
    assert list(tmp_path.joinpath('docs').iterdir()) == [tmp_path / 'docs' / 'benchmarks.md']


def test_variants_of_a_mode_stand_side_by_side(tmp_path):
    path = str(tmp_path / 'b.md')
    write_section(path, 'node', 'bench --node --node-rate 2000', '2 kHz run', '2000 Hz')
    write_section(path, 'node', 'bench --node', '500 Hz run', '500 Hz')
    write_section(path, 'tables', 'bench', 'tables run')
    write_section(path, 'node', 'bench --node', '500 Hz again', '500 Hz')
    text = open(path).read()
    assert '2 kHz run' in text and '500 Hz again' in text and '500 Hz run' not in text
    assert text.index('tables run') < text.index('500 Hz again') < text.index('2 kHz run')
    assert f"## {SECTIONS['node']}, 500 Hz" in text


def test_an_unknown_section_is_refused(tmp_path):
    with pytest.raises(ValueError, match='key: one of'):
        write_section(str(tmp_path / 'b.md'), 'speed', 'x', 'y')
    assert not (tmp_path / 'b.md').exists()


@pytest.mark.parametrize('argv, kept', [
    (['--node', '--markdown', 'docs/b.md', '--node-rate', '2000'],
     ['--node', '--node-rate', '2000']),
    (['--markdown=docs/b.md', '--quick'], ['--quick']),
    ([], []),
])
def test_the_command_line_of_a_section_leaves_out_the_file(argv, kept):
    assert without_markdown(argv) == kept


def test_a_table_pads_its_columns():
    text = table('T', ['a', 'long header'], [[1, 2], ['wide cell', 3]])
    assert text.splitlines() == ['T', '', '| a         | long header |',
                                 '|-----------|-------------|', '| 1         | 2           |',
                                 '| wide cell | 3           |']


@pytest.mark.parametrize('argv, key', [([], 'tables'), (['--quick'], 'tables'),
                                       (['--node'], 'node'), (['--startup'], 'startup'),
                                       (['--calibration'], 'calibration')])
def test_each_mode_writes_its_own_section(argv, key):
    mode, _ = parse(argv)
    assert mode.key == key
    assert key in SECTIONS
    assert [m.key for m in MODES] == list(SECTIONS)  # one section per mode, in its order


@pytest.mark.parametrize('argv', [['--node', '--startup'], ['--calibration', '--startup'],
                                  ['--startup', '--node', '--node-rate', '2000']])
def test_two_modes_at_once_are_refused(argv, capsys):
    with pytest.raises(SystemExit) as refused:
        parse(argv)
    assert refused.value.code == 2
    assert 'one mode per run' in capsys.readouterr().err


@pytest.mark.parametrize('argv, owner', [
    (['--startup', '--node-rate', '2000'], 'an option of --node, not of --startup'),
    (['--node-seconds', '5'], 'an option of --node, not of the tables'),
    (['--node', '--seed', '3'], 'an option of the tables (no mode), not of --node'),
    (['--node', '--systems=relay_raw', '--no-scipy'], '--no-scipy is an option of the tables'),
])
def test_an_option_of_another_mode_is_refused_by_name(argv, owner, capsys):
    with pytest.raises(SystemExit) as refused:
        parse(argv)
    assert refused.value.code == 2 and owner in capsys.readouterr().err


@pytest.mark.parametrize('argv, message', [
    (['--node', '--node-seconds', '0'], '--node-seconds and --node-rate must be > 0'),
    (['--node', '--node-rate', '-500'], '--node-seconds and --node-rate must be > 0'),
    (['--node', '--outputs', 'pose,covariance'], "--outputs: unknown ['covariance']; the keys "
                                                 'are pose, stats, cov_twist, all'),
    (['--node', '--systems', ' , '], '--systems: unknown (none given)'),
])
def test_the_node_mode_refuses_values_it_cannot_run(argv, message, capsys):
    done = subprocess.run([sys.executable, '-m', 'stewart_fk_node.tools.bench.command', *argv],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and message in done.stderr
    assert 'Traceback' not in done.stderr


@pytest.mark.parametrize('argv, sets, systems', [
    (['--node'], ('pose',), None), (['--node', '--outputs', 'stats,all'], ('stats', 'all'), None),
    (['--node', '--systems', 'node_events,relay_raw'], ('pose',), ('node_events', 'relay_raw')),
])
def test_the_node_mode_reads_its_lists_in_order(argv, sets, systems):
    _, args = parse(argv)
    assert args.output_sets == sets
    assert args.system_keys == (systems or tuple(SYSTEMS))


def test_each_mode_lists_its_own_options_only(capsys):
    with pytest.raises(SystemExit):
        parse(['--node', '--help'])
    node = capsys.readouterr().out
    assert '--node-rate' in node and '--systems' in node and '--quick' in node
    assert '--no-scipy' not in node and '--seed' not in node
    with pytest.raises(SystemExit):
        parse(['--help'])
    overview = capsys.readouterr().out
    assert all(mode.flag in overview for mode in MODES if mode.flag)
    assert '--seed' in overview and '--node-rate' not in overview
    assert 'stewart_fk_bench MODE --help' in overview
