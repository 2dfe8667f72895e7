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

"""
stewart_fk_train: train the initial-guess network for a geometry and write the ONNX model.

The graph holds the normalisation, so the model maps displacements (m) to a pose (rad, m)
directly; its metadata records the geometry fingerprint, the workspace, units, sample count,
seed and validation errors. ``onnx`` is needed here only (training-only dependency).
"""

from __future__ import annotations

import json
from typing import Any, Dict

import numpy as np

from .mlp import Network, train, training_data, validation_errors
from ..core import Geometry
from ..guess.network import INPUT_NAME, META_FINGERPRINT, OUTPUT_NAME

OPSET = 17
IR_VERSION = 8


def to_onnx(network: Network, metadata: Dict[str, Any]):
    """Build the ONNX graph (double precision) with the normalisation inside it."""
    import onnx
    from onnx import helper, numpy_helper, TensorProto

    n_in = network.w1.shape[1]
    consts = {
        'in_offset': network.in_offset, 'in_scale': network.in_scale,
        'w1_t': network.w1.T, 'b1': network.b1, 'w2_t': network.w2.T, 'b2': network.b2,
        'out_scale': network.out_scale, 'out_offset': network.out_offset,
    }
    initializers = [numpy_helper.from_array(np.ascontiguousarray(v, dtype=np.float64), k)
                    for k, v in consts.items()]
    nodes = [
        helper.make_node('Sub', [INPUT_NAME, 'in_offset'], ['x0']),
        helper.make_node('Mul', ['x0', 'in_scale'], ['x']),
        helper.make_node('MatMul', ['x', 'w1_t'], ['h0']),
        helper.make_node('Add', ['h0', 'b1'], ['h1']),
        helper.make_node('Sigmoid', ['h1'], ['h']),          # eq. (6)
        helper.make_node('MatMul', ['h', 'w2_t'], ['y0']),
        helper.make_node('Add', ['y0', 'b2'], ['y1']),
        helper.make_node('Div', ['y1', 'out_scale'], ['y2']),
        helper.make_node('Add', ['y2', 'out_offset'], [OUTPUT_NAME]),
    ]
    graph = helper.make_graph(
        nodes, 'stewart_fk_initial_guess',
        [helper.make_tensor_value_info(INPUT_NAME, TensorProto.DOUBLE, ['batch', n_in])],
        [helper.make_tensor_value_info(OUTPUT_NAME, TensorProto.DOUBLE, ['batch', 6])],
        initializers)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid('', OPSET)],
                              producer_name='stewart_fk_train')
    model.ir_version = IR_VERSION
    for key, value in metadata.items():
        entry = model.metadata_props.add()
        entry.key = key
        entry.value = value if isinstance(value, str) else json.dumps(value)
    onnx.checker.check_model(model)
    return model


def keep_verdict(path: str, geometry: Geometry) -> str:
    """
    Hold the compiled network of the model at ``path`` to onnxruntime now, and keep the verdict.

    The verdict goes into the file's metadata (``initial_guess.META_CHECK``), so that the
    node's load need not run the probe again for these weights. Return a line for the log.
    """
    import onnx
    from ..guess.network import (CompiledNetwork, META_CHECK, onnxruntime_installed,
                                 probe_verdict)
    from ..guess.onnx_graph import mlp, read_model
    if not onnxruntime_installed():
        return 'onnxruntime is not installed: the node checks the network when it loads it'
    read = read_model(path)
    try:
        verdict = probe_verdict(CompiledNetwork(path, read.metadata, mlp(read)), geometry)
    except RuntimeError as exc:
        return f'onnxruntime could not check the network ({exc}): the node checks it at load'
    model = onnx.load(path)
    kept = [entry for entry in model.metadata_props if entry.key != META_CHECK]
    del model.metadata_props[:]
    model.metadata_props.extend(kept)
    entry = model.metadata_props.add()
    entry.key, entry.value = META_CHECK, json.dumps(verdict)
    onnx.save(model, path)
    worst = verdict['max_relative_difference']
    return f'held to onnxruntime: max relative difference {worst:.2g} (kept in the file)'


def train_model(geometry: Geometry, samples: int = 2000, hidden: int = 25, seed: int = 0):
    """Train for ``geometry``: (network, metadata dict)."""
    inputs, poses = training_data(geometry, samples, seed)
    network, info = train(inputs, poses, hidden=hidden, seed=seed)
    errors = validation_errors(network, geometry)
    metadata = {
        META_FINGERPRINT: geometry.fingerprint(),
        'n_legs': str(geometry.n_legs),
        'workspace_min': geometry.workspace_min.tolist(),
        'workspace_max': geometry.workspace_max.tolist(),
        'units': 'input: actuator displacements L_i (m); output: roll, pitch, yaw (rad), '
                 'x, y, z (m)',
        'samples': str(samples), 'seed': str(seed), 'hidden_units': str(hidden),
        'epochs': str(info['epochs']),
        'validation': errors,
    }
    return network, metadata, info


def sweep(geometry: Geometry, samples: int, seed: int) -> str:
    """Table 2 analog: validation error for 5 ... 30 hidden units."""
    paper = {5: '4.46', 10: '2.85', 15: '0.85', 20: '0.49', 25: '0.20', 30: '0.19'}
    lines = [f'Table 2 analog: {samples} samples, seed {seed}, 1000 validation poses', '',
             '| hidden | validation MSE (SI) | RMS angle deg | RMS position mm | '
             'max angle deg | max position mm | train s | paper MSE |',
             '|---|---|---|---|---|---|---|---|']
    for hidden in (5, 10, 15, 20, 25, 30):
        network, metadata, info = train_model(geometry, samples, hidden, seed)
        e = metadata['validation']
        lines.append(f"| {hidden} | {e['mse_si']:.3g} | {e['rms_angle_deg']:.3f} | "
                     f"{e['rms_position_mm']:.2f} | {e['max_angle_deg']:.2f} | "
                     f"{e['max_position_mm']:.1f} | {info['seconds']:.2f} | {paper[hidden]} |")
    return '\n'.join(lines) + '\n'
