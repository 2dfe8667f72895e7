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

"""stewart_fk_plot: a run's PNG from a replayed bag, and the errors of a bad one."""

import struct

from bags import write_bag
from stewart_fk_node.tools.plot import read_bag
from stewart_fk_node.tools.plot_main import main as plot
from stewart_fk_node.tools.replay_main import main as replay


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
    width, height = struct.unpack('>II', data[16:24])  # the IHDR chunk
    return width, height, len(data)


def test_a_replayed_run_is_drawn(tmp_path, capsys):
    write_bag(tmp_path / 'in', trajectory='all_axes', seconds=2.0)
    assert replay([str(tmp_path / 'in'), str(tmp_path / 'out'), '--no-progress']) == 0
    run = read_bag(str(tmp_path / 'out'))
    assert len(run.poses) == len(run.stats_ns) == 1000
    assert all(1 <= k <= 10 for k in run.iterations) and min(run.solve_us) > 0
    assert set(run.threshold_m) == {1e-4}
    assert plot([str(tmp_path / 'out'), '-o', str(tmp_path / 'run.png')]) == 0
    width, height, size = _png_size(tmp_path / 'run.png')
    assert (width, height) == (1200, 1000) and size > 50_000  # drawn, not blank
    assert 'wrote' in capsys.readouterr().out


def test_a_bag_without_the_run_is_a_clear_error(tmp_path, capsys):
    write_bag(tmp_path / 'in', seconds=0.1)  # JointStates only
    assert plot([str(tmp_path / 'in'), '-o', str(tmp_path / 'x.png')]) == 2
    assert 'has neither /platform_pose nor /stewart_fk_node/solver_stats' in (
        capsys.readouterr().err)
    assert plot([str(tmp_path / 'missing'), '-o', str(tmp_path / 'x.png')]) == 2
    assert 'cannot read bag' in capsys.readouterr().err
    assert not (tmp_path / 'x.png').exists()
