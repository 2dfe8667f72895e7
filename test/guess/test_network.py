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

"""The initial-guess network: training, the ONNX export, onnxruntime, and its use."""

import json
import math

import numpy as np
import pytest
from stewart_fk_node.core import FKSolver, inverse_kinematics, paper_preset, symmetric_geometry
from stewart_fk_node.guess import network
from stewart_fk_node.guess.network import (bundled_model_path, load_initial_guess, META_CHECK,
                                           NetworkGuess)
from stewart_fk_node.tools.mlp import train, training_data, validation_errors
from stewart_fk_node.tools.train import to_onnx, train_model
from stewart_fk_node.tools.train_main import main as train_main


# stewart_fk_train writes ONNX with the onnx package: pip-only (no rosdep key), so a system
# ROS 2 install without it skips what trains, and still runs what loads a model.
NEEDS_ONNX = 'onnx (pip install onnx) writes the trained model; the ROS route may lack it'


@pytest.fixture(scope='module')
def small_model(tmp_path_factory):
    pytest.importorskip('onnx', reason=NEEDS_ONNX)
    geometry = paper_preset()
    network, metadata, _ = train_model(geometry, samples=60, hidden=8, seed=3)
    path = tmp_path_factory.mktemp('model') / 'small.onnx'
    path.write_bytes(to_onnx(network, metadata).SerializeToString())
    return network, str(path)


def test_onnx_graph_matches_numpy_forward_pass(small_model):
    network, path = small_model
    guess = NetworkGuess(path)
    inputs, _ = training_data(paper_preset(), 500, seed=9)
    np.testing.assert_allclose(guess.predict(inputs), network.predict(inputs), atol=1e-6,
                               rtol=0)
    np.testing.assert_allclose(guess(inputs[0]), network.predict(inputs[:1])[0], atol=1e-6)


def test_metadata_records_geometry_and_training(small_model):
    _, path = small_model
    meta = NetworkGuess(path).metadata
    assert meta['geometry_fingerprint'] == paper_preset().fingerprint()
    for key in ('workspace_min', 'workspace_max', 'units', 'samples', 'seed', 'validation',
                'hidden_units'):
        assert key in meta
    assert meta['samples'] == '60' and meta['seed'] == '3' and meta['hidden_units'] == '8'


def test_levenberg_marquardt_fits_the_training_set():
    geometry = paper_preset()
    inputs, poses = training_data(geometry, 100, seed=0)
    network, info = train(inputs, poses, hidden=25, seed=0)
    assert info['mse_normalised'] < 1e-3
    errors = validation_errors(network, geometry)
    # a guess good to about a degree / a centimetre RMS, as the paper's 6-25-6 network
    assert errors['rms_angle_deg'] < 1.5 and errors['rms_position_mm'] < 15.0


def test_fingerprint_mismatch_is_refused(small_model):
    _, path = small_model
    other = symmetric_geometry(home_length=0.75)
    guess, note = load_initial_guess(path, other)
    assert guess is None
    assert 'trained for geometry' in note and other.fingerprint() in note
    bundled, note = load_initial_guess('', other)
    assert bundled is None and 'the bundled model' in note


@pytest.mark.parametrize('content, message', [
    (b'not an onnx file at all', 'not a valid ONNX model'),
    (b'', 'not a valid ONNX model'),
])
def test_corrupt_file_is_refused(tmp_path, content, message):
    path = tmp_path / 'bad.onnx'
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message):
        NetworkGuess(str(path))


def test_truncated_model_is_refused(tmp_path):
    data = open(bundled_model_path(), 'rb').read()
    path = tmp_path / 'truncated.onnx'
    path.write_bytes(data[:len(data) // 2])
    with pytest.raises(ValueError, match='initial_guess.model_path'):
        NetworkGuess(str(path))


def test_missing_file_is_refused():
    with pytest.raises(ValueError, match='no such file'):
        load_initial_guess('/nonexistent/model.onnx', paper_preset())


def test_foreign_model_without_metadata_is_refused(tmp_path, small_model):
    onnx = pytest.importorskip('onnx', reason=NEEDS_ONNX)
    _, path = small_model
    model = onnx.load(path)
    del model.metadata_props[:]
    foreign = tmp_path / 'foreign.onnx'
    foreign.write_bytes(model.SerializeToString())
    with pytest.raises(ValueError, match='geometry_fingerprint'):
        NetworkGuess(str(foreign))


def test_bundled_model_fits_the_paper_preset_and_seeds_10k_solves():
    geometry = paper_preset()
    guess, note = load_initial_guess('', geometry)
    assert guess is not None and note == ''
    rng = np.random.default_rng(77)
    poses = geometry.random_poses(10_000, rng)
    inputs = inverse_kinematics(geometry, poses)
    solver = FKSolver(geometry, warm_start=False, initial_guess=guess)
    network_starts = 0
    for pose, disp in zip(poses, inputs):
        result = solver.solve(disp)
        assert result.success, (pose, result)
        network_starts += result.guess == 'network'
        np.testing.assert_allclose(result.pose, pose, atol=1e-7)
    assert network_starts == len(poses)  # the network's guess never needed the fallback
    # How good the guess is (docs/design.md): ~2.5 mm and ~0.3 degree RMS, where a 6-25-6
    # network trained on 2000 poses saturates.
    error = np.asarray(guess.predict(inputs)) - poses
    assert np.degrees(np.sqrt(np.mean(error[:, :3] ** 2))) < 0.4
    assert 1e3 * np.sqrt(np.mean(error[:, 3:] ** 2)) < 3.0


def test_training_command_reproduces_the_bundled_model(tmp_path, monkeypatch):
    pytest.importorskip('onnx', reason=NEEDS_ONNX)
    out = tmp_path / 'again.onnx'
    assert train_main(['-o', str(out)]) == 0
    inputs, _ = training_data(paper_preset(), 200, seed=5)
    again = NetworkGuess(str(out))
    bundled = NetworkGuess(bundled_model_path())
    # The kept verdict names the weights by their hash: the same on this CPU only; each
    # file's is about its own weights.
    for guess in (again, bundled):
        network.forget_checks()  # none checked in this process
        compiled, _ = load_initial_guess(guess.path, paper_preset())
        assert compiled.checked_by == 'the model file'
        assert json.loads(guess.metadata.pop(META_CHECK))['max_relative_difference'] <= 1e-9
    assert_same_metadata(again.metadata, bundled.metadata)
    # Another CPU's BLAS sums in another order: the same training to rounding, not to the bit.
    np.testing.assert_allclose(again.predict(inputs), bundled.predict(inputs), atol=1e-8)


def assert_same_metadata(got: dict, expected: dict, rtol: float = 1e-9) -> None:
    """Hold two models' metadata equal: texts exactly, every number within ``rtol``."""
    assert sorted(got) == sorted(expected)
    for key in expected:
        assert_close_tree(_parsed(got[key]), _parsed(expected[key]), rtol, key)


def _parsed(text: str):
    try:
        return json.loads(text)
    except ValueError:
        return text


def assert_close_tree(got, expected, rtol: float, where: str) -> None:
    """Compare nested JSON values: floats to ``rtol``, everything else exactly."""
    if isinstance(expected, float) or isinstance(got, float):
        assert math.isclose(got, expected, rel_tol=rtol, abs_tol=1e-300), where
    elif isinstance(expected, dict):
        assert sorted(got) == sorted(expected), where
        for key in expected:
            assert_close_tree(got[key], expected[key], rtol, f'{where}.{key}')
    elif isinstance(expected, list):
        assert len(got) == len(expected), where
        for i, (a, b) in enumerate(zip(got, expected)):
            assert_close_tree(a, b, rtol, f'{where}[{i}]')
    else:
        assert got == expected, where


@pytest.mark.parametrize('got, expected, equal', [
    ('{"p99": 7.595662763118142e-05}', '{"p99": 7.595662763229764e-05}', True),
    ('{"p99": 7.6e-05}', '{"p99": 7.5e-05}', False),
    ('["a", 1]', '["a", 2]', False),
    ('abc', 'abd', False),
])
def test_metadata_comparison_tolerates_rounding_only(got, expected, equal):
    if equal:
        assert_same_metadata({'validation': got}, {'validation': expected})
    else:
        with pytest.raises(AssertionError):
            assert_same_metadata({'validation': got}, {'validation': expected})


def test_training_command_rejects_bad_arguments(tmp_path, capsys):
    with pytest.raises(SystemExit):
        train_main(['--samples', '3'])
    params = tmp_path / 'p.yaml'
    params.write_text('stewart_fk_node:\n  ros__parameters:\n    geometry.home_length: 0.1\n')
    assert train_main(['--params-file', str(params), '-o', str(tmp_path / 'x.onnx')]) == 2
    assert 'geometry.home_length' in capsys.readouterr().err
