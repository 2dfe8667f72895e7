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
An ONNX model's graph read without onnx or onnxruntime, and the network stewart_fk_train writes.

ONNX files are protobuf: :func:`read_model` decodes the few fields a graph of plain
operators needs (nodes, float64 initializers, the inputs, outputs and metadata). :func:`mlp`
recognizes the initial-guess network from the graph itself (input offset and scale, one
hidden layer with a sigmoid, a linear output, output scale and offset; eq. 6), whatever the
file or tensor names, and returns its weights; any other graph gives None.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Dict, Iterator, List, NamedTuple, Optional, Tuple

import numpy as np

_DOUBLE = 11  # TensorProto.DataType.DOUBLE


class Node(NamedTuple):
    """One NodeProto: its operator, inputs and outputs (no attributes: ``plain``)."""

    op_type: str
    inputs: Tuple[str, ...]
    outputs: Tuple[str, ...]
    plain: bool


@dataclass(frozen=True)
class Model:
    """What :func:`read_model` decodes of a ModelProto."""

    nodes: Tuple[Node, ...]
    initializers: Dict[str, np.ndarray]  # float64 ones, by name
    inputs: Tuple[str, ...]  # the graph's inputs that are not initializers
    outputs: Tuple[str, ...]
    metadata: Dict[str, str]


@dataclass(frozen=True)
class MlpWeights:
    """
    The initial-guess network, y = ((sigmoid((x - a) s W1 + b1) W2 + b2) / t) + c.

    :ivar in_offset: a (n), subtracted from the displacements (m).
    :ivar in_scale: s (n).
    :ivar w1: (n, h), the hidden layer's weights; ``b1`` (h) its biases.
    :ivar w2: (h, 6), the output layer's; ``b2`` (6).
    :ivar out_scale: t (6), divided by; ``out_offset`` c (6), added: the pose (rad, m).
    """

    in_offset: np.ndarray
    in_scale: np.ndarray
    w1: np.ndarray
    b1: np.ndarray
    w2: np.ndarray
    b2: np.ndarray
    out_scale: np.ndarray
    out_offset: np.ndarray


def _varint(data: bytes, at: int) -> Tuple[int, int]:
    value = shift = 0
    while True:
        if at >= len(data) or shift > 63:
            raise ValueError('truncated protobuf varint')
        byte = data[at]
        at += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, at


def _fields(data: bytes) -> Iterator[Tuple[int, int, object]]:
    """Yield (field number, wire type, value) of one protobuf message."""
    at = 0
    while at < len(data):
        key, at = _varint(data, at)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, at = _varint(data, at)
        elif wire == 1:
            value, at = data[at:at + 8], at + 8
        elif wire == 2:
            size, at = _varint(data, at)
            value, at = data[at:at + size], at + size
        elif wire == 5:
            value, at = data[at:at + 4], at + 4
        else:
            raise ValueError(f'protobuf wire type {wire} not supported')
        if at > len(data):
            raise ValueError('truncated protobuf field')
        yield field, wire, value


def _text(value) -> str:
    return bytes(value).decode('utf-8')


def _tensor(data: bytes) -> Tuple[str, Optional[np.ndarray]]:
    """Return (name, float64 array or None for another type) of a TensorProto."""
    name, dims, dtype, raw, doubles = '', [], 0, None, []
    for field, wire, value in _fields(data):
        if field == 1 and wire == 0:
            dims.append(value)
        elif field == 1 and wire == 2:  # packed dims
            at = 0
            while at < len(value):
                dim, at = _varint(value, at)
                dims.append(dim)
        elif field == 2:
            dtype = value
        elif field == 8:
            name = _text(value)
        elif field == 9:
            raw = bytes(value)
        elif field == 10 and wire == 2:
            doubles.extend(struct.unpack(f'<{len(value) // 8}d', value))
        elif field == 10 and wire == 1:
            doubles.append(struct.unpack('<d', value)[0])
    if dtype != _DOUBLE:
        return name, None
    values = np.frombuffer(raw, dtype='<f8') if raw is not None else np.array(doubles)
    count = int(np.prod(dims)) if dims else 1
    if values.size != count:
        raise ValueError(f'tensor {name!r}: {values.size} values for shape {dims}')
    return name, values.astype(np.float64).reshape(dims)


def _node(data: bytes) -> Node:
    inputs: List[str] = []
    outputs: List[str] = []
    op_type, plain = '', True
    for field, _, value in _fields(data):
        if field == 1:
            inputs.append(_text(value))
        elif field == 2:
            outputs.append(_text(value))
        elif field == 4:
            op_type = _text(value)
        elif field in (5, 7) and value:  # attributes, or an operator domain of its own
            plain = False
    return Node(op_type, tuple(inputs), tuple(outputs), plain)


def _graph(data: bytes) -> Tuple[List[Node], Dict[str, np.ndarray], List[str], List[str]]:
    nodes, initializers, inputs, outputs = [], {}, [], []
    for field, _, value in _fields(data):
        if field == 1:
            nodes.append(_node(value))
        elif field == 5:
            name, array = _tensor(value)
            if array is not None:
                initializers[name] = array
        elif field in (11, 12):
            name = next((_text(v) for f, _, v in _fields(value) if f == 1), '')
            (inputs if field == 11 else outputs).append(name)
    return nodes, initializers, inputs, outputs


def read_model(path: str) -> Model:
    """
    Decode the graph of the ONNX model at ``path``.

    :raises ValueError: naming ``initial_guess.model_path``, for a file that is not one.
    """
    try:
        with open(path, 'rb') as handle:
            data = handle.read()
        graph, metadata = None, {}
        for field, _, value in _fields(data):
            if field == 7:
                graph = _graph(value)
            elif field == 14:
                entry = {f: _text(v) for f, _, v in _fields(value)}
                metadata[entry.get(1, '')] = entry.get(2, '')
    except (OSError, ValueError, UnicodeDecodeError, struct.error) as exc:
        raise ValueError(f'initial_guess.model_path: {path!r} is not a valid ONNX model '
                         f'({exc})') from None
    if graph is None:
        raise ValueError(f'initial_guess.model_path: {path!r} is not a valid ONNX model '
                         '(no graph)')
    nodes, initializers, inputs, outputs = graph
    return Model(tuple(nodes), initializers,
                 tuple(i for i in inputs if i not in initializers), tuple(outputs), metadata)


# The network's operators in order, each taking the previous node's output and one constant.
_MLP_OPS = ('Sub', 'Mul', 'MatMul', 'Add', 'Sigmoid', 'MatMul', 'Add', 'Div', 'Add')


def mlp(model: Model) -> Optional[MlpWeights]:
    """Return the weights when ``model`` is the network stewart_fk_train writes, else None."""
    nodes = model.nodes
    if len(model.inputs) != 1 or len(model.outputs) != 1 or \
            tuple(node.op_type for node in nodes) != _MLP_OPS:
        return None
    flowing = model.inputs[0]
    constants = []
    for node in nodes:
        if not node.plain or len(node.outputs) != 1 or not node.inputs \
                or node.inputs[0] != flowing:
            return None
        extra = node.inputs[1:]
        if len(extra) != (0 if node.op_type == 'Sigmoid' else 1):
            return None
        if extra:
            if extra[0] not in model.initializers:
                return None
            constants.append(model.initializers[extra[0]])
        flowing = node.outputs[0]
    if flowing != model.outputs[0]:
        return None
    return _shaped(*constants)


def _shaped(in_offset, in_scale, w1, b1, w2, b2, out_scale, out_offset
            ) -> Optional[MlpWeights]:
    """Return the weights when their shapes make an n-h-6 network, else None."""
    if w1.ndim != 2 or w2.ndim != 2:
        return None
    n, h = w1.shape
    vectors = [v.reshape(-1) for v in (in_offset, in_scale, b1, b2, out_scale, out_offset)]
    if [v.size for v in vectors] != [n, n, h, 6, 6, 6] or w2.shape != (h, 6):
        return None
    in_offset, in_scale, b1, b2, out_scale, out_offset = vectors
    return MlpWeights(in_offset, in_scale, np.ascontiguousarray(w1), b1,
                      np.ascontiguousarray(w2), b2, out_scale, out_offset)
