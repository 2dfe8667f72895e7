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
``python -m stewart_fk_node.guess.onnx_probe MODEL N``: onnxruntime's outputs for a probe batch.

Reads float64 rows of N displacements from stdin and writes the model's (rows, 6) outputs to
stdout, as raw little-endian float64: the reference the compiled network is held to at load
(:func:`stewart_fk_node.initial_guess.reference_outputs`), run in a process of its own so
that the node's process never loads onnxruntime.
"""

import sys

import numpy as np


def main() -> int:
    """Run the model on stdin's batch; write the outputs to stdout."""
    path, n = sys.argv[1], int(sys.argv[2])
    batch = np.frombuffer(sys.stdin.buffer.read(), dtype='<f8').reshape(-1, n)
    import onnxruntime  # here only: this process is the reference, not the node's
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = 1
    options.log_severity_level = 3
    try:
        session = onnxruntime.InferenceSession(path, sess_options=options,
                                               providers=['CPUExecutionProvider'])
        feed = {session.get_inputs()[0].name: np.ascontiguousarray(batch)}
        outputs = session.run(None, feed)[0]
    except Exception as exc:  # onnxruntime raises its own types
        print(f'onnx_probe: {type(exc).__name__}: {exc}', file=sys.stderr)
        return 2
    sys.stdout.buffer.write(np.ascontiguousarray(outputs, dtype='<f8').tobytes())
    return 0


if __name__ == '__main__':
    sys.exit(main())
