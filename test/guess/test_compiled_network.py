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

"""The network inside the compiled cold start, held to onnxruntime, the reference."""

import subprocess
import sys

import numpy as np
import pytest
from stewart_fk_node.core import FKSolver, inverse_kinematics, paper_preset
from stewart_fk_node.guess.network import (bundled_model_path, CompiledNetwork, load_initial_guess,
                                           NetworkGuess, probe_batch, reference_outputs)
from stewart_fk_node.guess.onnx_graph import mlp, read_model

NEEDS_ONNX = 'onnx (pip install onnx) writes models; the ROS route may lack it'


def _poses(geometry, count, seed=1):
    rng = np.random.default_rng(seed)
    low, high = geometry.workspace_min, geometry.workspace_max
    return low + (high - low) * rng.random((count, 6))


def _assert_equal_to_onnxruntime(path, geometry):
    compiled, _ = load_initial_guess(path, geometry)
    assert isinstance(compiled, CompiledNetwork) and compiled.reference_note == ''
    batch = inverse_kinematics(geometry, _poses(geometry, 500))
    np.testing.assert_allclose(compiled.predict(batch), NetworkGuess(path).predict(batch),
                               rtol=1e-12, atol=1e-15)


def test_the_bundled_model_is_recognized_and_equals_onnxruntime():
    model = read_model(bundled_model_path())
    weights = mlp(model)
    assert weights is not None and weights.w1.shape == (6, 25) and weights.w2.shape == (25, 6)
    _assert_equal_to_onnxruntime(bundled_model_path(), paper_preset())


@pytest.fixture(scope='module')
def trained(tmp_path_factory):
    pytest.importorskip('onnx', reason=NEEDS_ONNX)
    from stewart_fk_node.tools.train import to_onnx, train_model
    network, metadata, _ = train_model(paper_preset(), samples=60, hidden=9, seed=4)
    path = tmp_path_factory.mktemp('model') / 'fresh.onnx'
    path.write_bytes(to_onnx(network, metadata).SerializeToString())
    return str(path)


def test_a_freshly_trained_model_is_compiled_and_equals_onnxruntime(trained):
    _assert_equal_to_onnxruntime(trained, paper_preset())


def test_another_graph_runs_through_onnxruntime(trained, tmp_path):
    import onnx
    model = onnx.load(trained)
    for node in model.graph.node:
        if node.op_type == 'Sigmoid':
            node.op_type = 'Tanh'  # another network: not the one this package trains
    path = tmp_path / 'tanh.onnx'
    onnx.save(model, str(path))
    assert mlp(read_model(str(path))) is None
    guess, note = load_initial_guess(str(path), paper_preset())
    assert isinstance(guess, NetworkGuess) and note == ''


def test_a_compiled_network_that_differs_from_onnxruntime_is_not_used(trained):
    compiled, _ = load_initial_guess(trained, paper_preset())
    compiled.packed[-1] += 1e-6  # the last output offset: one weight off by a micron
    from stewart_fk_node.guess.network import held_to_reference
    guess = held_to_reference(compiled, paper_preset())
    assert isinstance(guess, NetworkGuess)
    assert 'differs from onnxruntime by' in guess.reference_note
    assert 'onnxruntime serves' in guess.reference_note


def test_the_reference_runs_in_a_child_process_that_refuses_a_bad_model(tmp_path):
    batch = probe_batch(paper_preset())
    expected = NetworkGuess(bundled_model_path()).predict(batch)
    np.testing.assert_array_equal(reference_outputs(bundled_model_path(), batch), expected)
    bad = tmp_path / 'bad.onnx'
    bad.write_bytes(b'\x08\x07not a model')
    with pytest.raises(RuntimeError):
        reference_outputs(str(bad), batch)


@pytest.mark.parametrize('content', [b'', b'\xff\xff\xff', b'\x0a\x05abc'])
def test_a_file_that_is_no_onnx_model_is_refused_naming_the_parameter(tmp_path, content):
    path = tmp_path / 'x.onnx'
    path.write_bytes(content)
    with pytest.raises(ValueError, match='initial_guess.model_path'):
        load_initial_guess(str(path), paper_preset())


def _same(a, b):
    assert (a.status, a.iterations, a.gnrmd_iterations, a.simplified_iterations,
            a.factorizations, a.guess, a.cold_start, a.jump) == \
        (b.status, b.iterations, b.gnrmd_iterations, b.simplified_iterations,
         b.factorizations, b.guess, b.cold_start, b.jump)
    np.testing.assert_allclose(a.pose, b.pose, rtol=0, atol=1e-12)


@pytest.mark.parametrize('warm_start, budget', [(False, 10), (True, 10), (True, 3)])
def test_the_compiled_cold_start_is_the_python_one(warm_start, budget):
    # The same cold starts, the same results: compiled network vs onnxruntime (called from
    # Python), and the compiled centre vs the Python centre (a guess that never answers);
    # with a budget of 3 and no jump test, warm cycles spend it all before a cold start.
    geometry = paper_preset()
    compiled, _ = load_initial_guess('', geometry)
    pairs = [(compiled, NetworkGuess(bundled_model_path())), (None, lambda legs: None)]
    disp = inverse_kinematics(geometry, _poses(geometry, 300, seed=warm_start))
    disp[::7] += 0.05  # jumps: failed warm cycles that go on cold
    for fast_guess, slow_guess in pairs:
        options = {'max_iterations': budget, 'warm_start': warm_start}
        if budget < 10:
            options['jump_threshold_m'] = 0.0
        fast = FKSolver(geometry, initial_guess=fast_guess, **options)
        slow = FKSolver(geometry, initial_guess=slow_guess, **options)
        guesses = set()
        for values in disp:
            result = fast.solve(values)
            _same(result, slow.solve(values))
            guesses.add((result.guess, result.status))
        assert len(guesses) > 1, guesses
        _same(fast.solve([float(v) for v in disp[0]]), slow.solve(disp[0]))  # a list too
        bad = fast.solve([np.nan] * 6)
        assert bad.input_error == slow.solve([np.nan] * 6).input_error != ''


def test_a_process_with_the_compiled_network_never_loads_onnxruntime():
    probe = ('import sys\n'
             'from stewart_fk_node.core import paper_preset, FKSolver\n'
             'from stewart_fk_node.guess.network import load_initial_guess\n'
             "guess, _ = load_initial_guess('', paper_preset())\n"
             'solver = FKSolver(paper_preset(), initial_guess=guess)\n'
             'print(type(guess).__name__, solver.solve([0.17] * 6).guess,'
             " 'onnxruntime' in sys.modules)\n")
    done = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ['CompiledNetwork', 'network', 'False']


def test_without_onnxruntime_the_check_is_skipped_and_another_graph_refused(
        trained, tmp_path, monkeypatch):
    import onnx
    from stewart_fk_node.guess import network
    network.forget_checks()  # no verdict kept from another test
    monkeypatch.setitem(sys.modules, 'onnxruntime', None)  # as where it is not installed
    assert not network.onnxruntime_installed()
    guess, note = load_initial_guess(trained, paper_preset())
    assert note == '' and guess.reference_note == ''
    assert 'onnxruntime is not installed' in guess.reference_info
    assert 'check' in guess.reference_info and 'skipped' in guess.reference_info
    model = onnx.load(trained)
    for node in model.graph.node:
        if node.op_type == 'Sigmoid':
            node.op_type = 'Tanh'
    path = tmp_path / 'tanh.onnx'
    onnx.save(model, str(path))
    with pytest.raises(ValueError, match=r'^initial_guess.model_path: .*\(pip install '
                                         r'onnxruntime\)'):
        load_initial_guess(str(path), paper_preset())


def test_a_verdict_kept_in_the_file_spares_the_probe_while_the_weights_are_the_same(
        trained, tmp_path, monkeypatch):
    import json
    import shutil
    from stewart_fk_node.guess import network
    from stewart_fk_node.tools.train import keep_verdict
    network.forget_checks()
    bundled, _ = load_initial_guess('', paper_preset())  # its verdict shipped with it
    assert bundled.checked_by == 'the model file' and bundled.reference_note == ''
    kept = json.loads(bundled.metadata[network.META_CHECK])
    fresh = network.probe_verdict(bundled, paper_preset())  # and it still holds
    assert fresh['key'] == kept['key']
    assert fresh['max_relative_difference'] <= network.REFERENCE_RTOL
    assert kept['max_relative_difference'] == pytest.approx(fresh['max_relative_difference'],
                                                            abs=1e-12)
    path = str(tmp_path / 'model.onnx')
    shutil.copy(trained, path)
    assert 'kept in the file' in keep_verdict(path, paper_preset())  # as stewart_fk_train does
    network.forget_checks()
    assert load_initial_guess(path, paper_preset())[0].checked_by == 'the model file'
    # Other weights under the same verdict: it is not about them, the probe runs.
    import onnx
    model = onnx.load(path)
    weights = next(t for t in model.graph.initializer if t.name == 'b2')
    weights.double_data[:] = [v + 1e-3 for v in onnx.numpy_helper.to_array(weights)]
    weights.ClearField('raw_data')
    onnx.save(model, path)
    network.forget_checks()
    guess, _ = load_initial_guess(path, paper_preset())
    assert guess.checked_by == 'the probe' and guess.reference_note == ''
