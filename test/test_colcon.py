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

"""Build the package with colcon (as on a ROS 2 machine) and run what `ros2 run` executes."""

import os
import shutil
import subprocess
import sys

from package_info import executables
import pytest

# Seconds each, several processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.slow

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
IGNORE = shutil.ignore_patterns('.venv*', 'build', 'install', 'log', '.git', '__pycache__',
                                '*.egg-info', '.pytest_cache')


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    ws = tmp_path_factory.mktemp('colcon_ws')
    shutil.copytree(ROOT, ws / 'src' / 'stewart_fk_node', ignore=IGNORE)
    colcon = shutil.which('colcon', path=os.path.dirname(sys.executable))
    assert colcon, 'colcon is not installed next to this Python'
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep
               + os.environ.get('PATH', ''))
    done = subprocess.run([colcon, 'build', '--base-paths', 'src'], cwd=ws, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return ws


def _in_workspace(ws, command):
    """Run ``command`` after sourcing the workspace's setup.sh (like a ROS user's shell)."""
    script = f'. "{ws}/install/setup.sh" && {command}'
    return subprocess.run(['sh', '-c', script], cwd=ws, capture_output=True, text=True,
                          timeout=120)


def test_colcon_installs_the_ros2_run_executables(workspace):
    lib = workspace / 'install' / 'stewart_fk_node' / 'lib' / 'stewart_fk_node'
    for name in executables():
        assert os.access(lib / name, os.X_OK), name
    share = workspace / 'install' / 'stewart_fk_node' / 'share'
    assert (share / 'ament_index' / 'resource_index' / 'packages' / 'stewart_fk_node').exists()
    assert (share / 'stewart_fk_node' / 'package.xml').exists()
    assert (share / 'stewart_fk_node' / 'config' / 'stewart_fk.yaml').exists()
    assert (share / 'stewart_fk_node' / 'config' / 'fastdds_profile.xml').exists()
    assert (share / 'stewart_fk_node' / 'config' / 'own_platform_example.yaml').exists()
    assert (share / 'stewart_fk_node' / 'launch' / 'stewart_fk.launch.py').exists()
    assert (share / 'stewart_fk_node' / 'models' / 'paper_preset.onnx').exists()


def test_installed_node_help_runs_from_the_install_space(workspace):
    exe = workspace / 'install' / 'stewart_fk_node' / 'lib' / 'stewart_fk_node' / \
        'stewart_fk_node'
    done = _in_workspace(workspace, f'"{exe}" --help')
    assert done.returncode == 0, done.stderr
    assert 'usage: stewart_fk_node' in done.stdout
    where = _in_workspace(workspace, f'"{sys.executable}" -c "import os, stewart_fk_node.'
                          'guess.network as g; print(g.__file__); '
                          'print(os.path.isfile(g.bundled_model_path())); '
                          'import stewart_fk_node.ros.process as r; '
                          'print(os.path.isfile(r.DDS_PROFILE))"')
    assert where.returncode == 0, where.stderr
    module_path, has_model, has_profile = where.stdout.split()
    assert str(workspace / 'install') in module_path
    assert has_model == 'True' and has_profile == 'True'
