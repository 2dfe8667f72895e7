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

"""stewart_fk_node's own options: --help, --check-params, --precompile, Ctrl-C at start."""

import os
import subprocess
import sys

from bad_configs import CHECK, for_door, parameter_of, refused_parameter, write
import package_info
import pytest
from stewart_fk_node.ros.cli import strip_ros_args
from stewart_fk_node.ros.node_main import main

ROOT = str(package_info.ROOT)
EXAMPLE = os.path.join(ROOT, 'config', 'own_platform_example.yaml')


@pytest.mark.parametrize('argv, kept', [
    (['n', '--ros-args', '-p', 'a:=1', '--', '--precompile'], ['n', '--precompile']),
    (['n', '--check-params', 'f', '--ros-args', '-r', 'x:=y'], ['n', '--check-params', 'f']),
    (['n', '--ros-args', '-p', 'a:=1', '--ros-args', '-p', 'b:=2'], ['n']),
])
def test_ros_arguments_are_left_to_rclpy(argv, kept):
    assert strip_ros_args(argv) == kept


def test_help_answers_without_rclpy_numba_or_onnxruntime():
    code = ('import sys\nfrom stewart_fk_node.ros.node_main import main\n'
            'try:\n    main(["stewart_fk_node", "--help"])\nexcept SystemExit as e:\n'
            '    assert e.code == 0\n'
            'print(sorted({m.split(".")[0] for m in sys.modules} & '
            '{"rclpy", "numba", "onnxruntime", "numpy"}))')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert '--check-params FILE' in done.stdout and '--precompile' in done.stdout
    assert done.stdout.strip().splitlines()[-1] == '[]'


def test_check_params_reports_the_example_platform(capsys):
    assert main(['stewart_fk_node', '--check-params', EXAMPLE]) == 0
    out = capsys.readouterr().out
    assert '6 legs, geometry b95bb0414524291d' in out
    assert "joints ['actuator_1', 'actuator_2'" in out and 'length input' in out
    assert 'the workspace centre: solved in' in out
    assert 'the home pose (all displacements 0): solved in' in out
    assert "  input.length_mode: 'length'" in out and '  solver.tolerance: 1.0e-08' in out
    assert 'initial guess: workspace centre (initial-guess model the bundled model' in out


def test_check_params_of_the_default_config_uses_the_bundled_network(capsys):
    assert main(['stewart_fk_node', '--check-params',
                 os.path.join(ROOT, 'config', 'stewart_fk.yaml')]) == 0
    assert 'initial guess: network ' in capsys.readouterr().out


def _check_fails(capsys, path, problem):
    assert main(['stewart_fk_node', '--check-params', path]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    assert captured.err.startswith('stewart_fk_node: configuration error: ')
    assert problem in captured.err, captured.err
    assert len(captured.err.strip().splitlines()) == 1
    return captured.err


@pytest.mark.parametrize('body, problem', for_door(CHECK))
def test_a_bad_file_is_a_configuration_error_naming_what(tmp_path, capsys, body, problem):
    err = _check_fails(capsys, write(tmp_path, body), problem)
    assert refused_parameter(err) == parameter_of(body), err


def test_a_missing_file_is_a_configuration_error(tmp_path, capsys):
    path = str(tmp_path / 'params.yaml')
    _check_fails(capsys, path, f"params file '{path}': No such file")


def test_precompile_is_accepted_for_old_scripts_and_loads_nothing():
    code = ('import sys\nfrom stewart_fk_node.ros.node_main import main\n'
            'assert main(["stewart_fk_node", "--precompile"]) == 0\n'
            'print(sorted({m.split(".")[0] for m in sys.modules} & '
            '{"rclpy", "numba", "onnxruntime", "numpy"}))')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0 and done.stderr == '', done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines == ['stewart_fk_node: nothing to precompile: the solver was compiled when '
                     'the package was built', '[]']


def test_ctrl_c_before_the_node_started_ends_with_one_line():
    code = ('import os, signal, time\nfrom stewart_fk_node.ros.cli import exit_on_sigint\n'
            'with exit_on_sigint("stewart_fk_node: interrupted before the node started"):\n'
            '    os.kill(os.getpid(), signal.SIGINT)\n    time.sleep(30)\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 130
    assert done.stderr.strip() == 'stewart_fk_node: interrupted before the node started'
    assert done.stdout == ''


@pytest.mark.slow
def test_a_network_trained_for_ones_platform_is_taken(tmp_path, capsys):
    model = tmp_path / 'own.onnx'
    done = subprocess.run([sys.executable, '-m', 'stewart_fk_node.tools.train_main',
                           '--params-file',
                           EXAMPLE, '-o', str(model)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    params = tmp_path / 'own.yaml'
    params.write_text(open(EXAMPLE).read().replace("initial_guess.model_path: ''",
                                                   f"initial_guess.model_path: '{model}'"))
    assert main(['stewart_fk_node', '--check-params', str(params)]) == 0
    assert f'initial guess: network {model}' in capsys.readouterr().out
