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
The initial-guess network from its ONNX file (Section III.A).

The network stewart_fk_train writes is recognized from its graph and evaluated by compiled
code inside the cold start (:class:`CompiledNetwork`, :mod:`..core.cold_start`); onnxruntime stays
the reference: at load the two run on a probe batch in a child process (so that the node's
own process never loads onnxruntime), and where they differ beyond 1e-9 onnxruntime serves.
Any other graph runs through onnxruntime (:class:`NetworkGuess`: one InferenceSession with
one thread, a preallocated input). A model carries the fingerprint of the geometry it was
trained for and is refused for any other. Every guess is refined by the solver, never
published as is.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import importlib.util
import json
import os
import subprocess
import sys
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .onnx_graph import mlp, read_model
from ..core import cold_start, Geometry

INPUT_NAME = 'displacements'
OUTPUT_NAME = 'pose'
BUNDLED_MODEL = 'paper_preset.onnx'
# Keys of the model's metadata_props.
META_FINGERPRINT = 'geometry_fingerprint'
# The probe's verdict, kept in the file by whoever wrote it (stewart_fk_train): JSON with the
# key of what was checked (:func:`check_key`) and the largest relative difference found.
META_CHECK = 'compiled_check'
# The compiled network's reading of a file: a kept verdict holds while this stays.
CHECK_VERSION = 1
# The compiled network serves when it equals onnxruntime on the probe batch to this (relative).
REFERENCE_RTOL = 1e-9
PROBE_SEED = 20
PROBE_SIZE = 64


def bundled_model_path() -> str:
    """Return the path of the model shipped for the paper preset."""
    return str(importlib.resources.files('stewart_fk_node') / 'models' / BUNDLED_MODEL)


class NetworkGuess:
    """
    Callable displacements (m) -> pose guess (rad, m) from an ONNX model.

    :param path: the .onnx file.
    :raises ValueError: when the file is missing or not a valid model of this kind.
    """

    kind = 'onnxruntime'  # how it runs, for the logs

    def __init__(self, path: str) -> None:
        if not os.path.isfile(path):
            raise ValueError(f'initial_guess.model_path: no such file {path!r}')
        if not onnxruntime_installed():
            raise ValueError(f'initial_guess.model_path: {path!r} is not a network '
                             'stewart_fk_train writes, so only onnxruntime can run it, and '
                             'onnxruntime is not installed (pip install onnxruntime)')
        import onnxruntime  # not needed by the core or by the replay of an unguessed run
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        options.execution_mode = onnxruntime.ExecutionMode.ORT_SEQUENTIAL
        options.log_severity_level = 3
        try:
            self._session = onnxruntime.InferenceSession(
                path, sess_options=options, providers=['CPUExecutionProvider'])
        except Exception as exc:  # onnxruntime raises its own types for corrupt files
            raise ValueError(f'initial_guess.model_path: {path!r} is not a valid ONNX model '
                             f'({type(exc).__name__}: {str(exc).splitlines()[0][:200]})'
                             ) from None
        inputs = self._session.get_inputs()
        outputs = self._session.get_outputs()
        if ([i.name for i in inputs] != [INPUT_NAME] or [o.name for o in outputs]
                != [OUTPUT_NAME]):
            raise ValueError(f'initial_guess.model_path: {path!r} has inputs '
                             f'{[i.name for i in inputs]} and outputs '
                             f'{[o.name for o in outputs]}, expected [{INPUT_NAME!r}] and '
                             f'[{OUTPUT_NAME!r}]')
        self.metadata: Dict[str, str] = dict(
            self._session.get_modelmeta().custom_metadata_map)
        if META_FINGERPRINT not in self.metadata:
            raise ValueError(f'initial_guess.model_path: {path!r} has no '
                             f'{META_FINGERPRINT} metadata: not trained by stewart_fk_train')
        self.path = path
        self.fingerprint = self.metadata[META_FINGERPRINT]
        self.n_legs = int(self.metadata.get('n_legs', '6'))
        self._input = np.zeros((1, self.n_legs))
        self._feeds = {INPUT_NAME: self._input}
        self._outputs = [OUTPUT_NAME]
        self.reference_note = ''  # why onnxruntime serves a network that could be compiled
        self.reference_info = ''

    def fits(self, geometry: Geometry) -> bool:
        """Whether the model was trained for this geometry (fingerprint)."""
        return self.fingerprint == geometry.fingerprint()

    def __call__(self, displacements: Sequence[float]) -> Optional[Sequence[float]]:
        """Return the guessed pose, or None when the network's output is not finite."""
        self._input[0, :] = displacements
        pose = self._session.run(self._outputs, self._feeds)[0][0]
        if not np.all(np.isfinite(pose)):
            return None
        return pose.tolist()

    def predict(self, displacements: np.ndarray) -> np.ndarray:
        """Return guesses for a batch (m, n) -> (m, 6)."""
        batch = np.ascontiguousarray(displacements, dtype=np.float64)
        return self._session.run(self._outputs, {INPUT_NAME: batch})[0]


class CompiledNetwork:
    """
    The network stewart_fk_train writes, evaluated by compiled code.

    Each guess is one :func:`cold_start.network_guess` call.

    :ivar packed: its weights as ``_cold_start.cold_cycle`` takes them: the solver's cold start
        is one compiled call with it.
    :ivar reference_note: why onnxruntime could not check it at load, else '' (a warning).
    :ivar reference_info: that the check was skipped as onnxruntime is absent, else ''.
    """

    kind = 'compiled'  # how it runs, for the logs

    def __init__(self, path: str, metadata: Dict[str, str], weights) -> None:
        self.path = path
        self.metadata = dict(metadata)
        self.fingerprint = _fingerprint(path, self.metadata)
        self.n_legs = weights.in_offset.size
        self.packed = cold_start.pack(weights.in_offset, weights.in_scale, weights.w1,
                                      weights.b1, weights.w2, weights.b2, weights.out_scale,
                                      weights.out_offset)
        self.reference_note = ''
        self.reference_info = ''
        # How it was held to onnxruntime at load: 'the model file' (its kept verdict), 'the
        # probe' (a child process now), '' (earlier in this process, or not at all).
        self.checked_by = ''
        self._out = np.zeros(6)
        self._scratch = np.zeros(self.n_legs)

    def fits(self, geometry: Geometry) -> bool:
        """Whether the model was trained for this geometry (fingerprint)."""
        return self.fingerprint == geometry.fingerprint()

    def __call__(self, displacements: Sequence[float]) -> Optional[Sequence[float]]:
        """Return the guessed pose, or None when the network's output is not finite."""
        x = np.ascontiguousarray(displacements, dtype=np.float64)
        if not cold_start.network_guess(self.packed, x, self._out, self._scratch):
            return None
        return self._out.tolist()

    def predict(self, displacements: np.ndarray) -> np.ndarray:
        """Return guesses for a batch (m, n) -> (m, 6) (rows that are not finite as they come)."""
        batch = np.ascontiguousarray(displacements, dtype=np.float64)
        out = np.zeros((batch.shape[0], 6))
        for row, x in enumerate(batch):
            cold_start.network_guess(self.packed, x, out[row], self._scratch)
        return out


def _fingerprint(path: str, metadata: Dict[str, str]) -> str:
    if META_FINGERPRINT not in metadata:
        raise ValueError(f'initial_guess.model_path: {path!r} has no {META_FINGERPRINT} '
                         'metadata: not trained by stewart_fk_train')
    return metadata[META_FINGERPRINT]


def onnxruntime_installed() -> bool:
    """Whether onnxruntime can be imported here (without importing it)."""
    try:
        return importlib.util.find_spec('onnxruntime') is not None
    except (ImportError, ValueError):  # a None placeholder in sys.modules: blocked
        return False


def probe_batch(geometry: Geometry) -> np.ndarray:
    """Return the displacements (m) both evaluations of a network are held equal on."""
    from ..core import inverse_kinematics
    rng = np.random.default_rng(PROBE_SEED)
    low, high = geometry.workspace_min, geometry.workspace_max
    poses = low + (high - low) * rng.random((PROBE_SIZE, 6))
    return inverse_kinematics(geometry, poses)


def reference_outputs(path: str, batch: np.ndarray) -> np.ndarray:
    """
    Run the model with onnxruntime on ``batch`` in a child process; return its outputs.

    :raises RuntimeError: when the child cannot (onnxruntime missing, the model refused).
    """
    batch = np.ascontiguousarray(batch, dtype='<f8')
    done = subprocess.run(
        [sys.executable, '-m', 'stewart_fk_node.guess.onnx_probe', path, str(batch.shape[1])],
        input=batch.tobytes(), capture_output=True, timeout=120, check=False)
    if done.returncode != 0:
        raise RuntimeError(done.stderr.decode(errors='replace').strip().splitlines()[-1:]
                           or f'exit {done.returncode}')
    return np.frombuffer(done.stdout, dtype='<f8').reshape(batch.shape[0], 6)


# The probe's largest difference by model file (path, size, mtime) and weights: a process
# that loads the same model again (a fleet worker's next bag) does not run the child again.
_CHECKED: Dict[tuple, float] = {}


def checked_models() -> Dict[tuple, float]:
    """Return the models this process checked against onnxruntime (for worker processes)."""
    return dict(_CHECKED)


def forget_checks() -> None:
    """Forget this process's verdicts: the next load of each model checks it again."""
    _CHECKED.clear()


def trust_checked(checked: Dict[tuple, float]) -> None:
    """Take another process's checks of the same model files (a worker's initializer)."""
    _CHECKED.update(checked)


def check_key(compiled: CompiledNetwork, geometry: Geometry) -> str:
    """Return what a verdict is about: the weights as read, the geometry, the reader."""
    digest = hashlib.sha256(compiled.packed.tobytes())
    digest.update(f'{CHECK_VERSION} {geometry.fingerprint()}'.encode())
    return digest.hexdigest()


def probe_verdict(compiled: CompiledNetwork, geometry: Geometry) -> Dict[str, object]:
    """
    Run the probe now: the metadata entry :data:`META_CHECK` that keeps its verdict.

    :raises RuntimeError: when onnxruntime cannot run (see :func:`reference_outputs`).
    """
    batch = probe_batch(geometry)
    expected = reference_outputs(compiled.path, batch)
    scale = np.maximum(np.abs(expected), 1e-300)
    worst = float(np.max(np.abs(compiled.predict(batch) - expected) / scale))
    return {'key': check_key(compiled, geometry), 'max_relative_difference': worst}


def _kept_verdict(compiled: CompiledNetwork, geometry: Geometry) -> Optional[float]:
    """Return the difference the file's kept verdict found, if it is about these weights."""
    try:
        kept = json.loads(compiled.metadata.get(META_CHECK, ''))
        worst, key = float(kept['max_relative_difference']), kept['key']
    except (ValueError, KeyError, TypeError):
        return None
    return worst if key == check_key(compiled, geometry) else None


def held_to_reference(compiled: CompiledNetwork, geometry: Geometry):
    """
    Return the compiled network if it equals onnxruntime on the probe, else onnxruntime's.

    A verdict is kept per model file, weights and geometry (in this process, and in the file
    when stewart_fk_train wrote it): a model is probed once.
    """
    status = os.stat(compiled.path)
    key = (os.path.abspath(compiled.path), status.st_size, status.st_mtime_ns,
           compiled.packed.tobytes(), geometry.fingerprint())
    worst = _CHECKED.get(key)
    if worst is None:  # checked when the file was written, for the weights it holds
        worst = _kept_verdict(compiled, geometry)
        compiled.checked_by = 'the model file' if worst is not None else ''
    if worst is None and not onnxruntime_installed():
        compiled.reference_info = (f'initial-guess model {compiled.path}: onnxruntime is not '
                                   'installed, so the load-time check of the compiled network '
                                   'against it is skipped (pip install onnxruntime to check)')
        return compiled
    if worst is None:
        try:
            worst = probe_verdict(compiled, geometry)['max_relative_difference']
            compiled.checked_by = 'the probe'
        except (RuntimeError, OSError, subprocess.SubprocessError, ValueError) as exc:
            compiled.reference_note = (f'initial-guess model {compiled.path}: onnxruntime '
                                       f'could not check the compiled network ({exc}); it '
                                       'serves unchecked')
            return compiled
    _CHECKED[key] = worst
    if worst <= REFERENCE_RTOL:
        return compiled
    guess = NetworkGuess(compiled.path)
    guess.reference_note = (f'initial-guess model {compiled.path}: the compiled network '
                            f'differs from onnxruntime by {worst:.3g} (relative) on the probe '
                            f'batch, more than {REFERENCE_RTOL:g}: onnxruntime serves')
    return guess


def load_initial_guess(model_path: str, geometry: Geometry, compiled: bool = True
                       ) -> Tuple[Optional[object], str]:
    """
    Load the model for ``geometry``: (the guess, '') or (None, why not).

    '' selects the bundled model, used only when it fits. A model for another geometry is
    refused with a message (cold starts from the workspace centre). The network
    stewart_fk_train writes is compiled (:class:`CompiledNetwork`) unless ``compiled`` is
    False or onnxruntime disagrees with it; the guess's ``reference_note`` then says why.

    :raises ValueError: when an explicit ``model_path`` is missing or not a valid model.
    """
    explicit = bool(model_path)
    path = model_path if explicit else bundled_model_path()
    if not explicit and not os.path.isfile(path):
        return None, f'no bundled model at {path}: cold starts from the workspace centre'
    if not os.path.isfile(path):
        raise ValueError(f'initial_guess.model_path: no such file {path!r}')
    model = read_model(path)
    weights = mlp(model) if compiled else None
    guess = (CompiledNetwork(path, model.metadata, weights) if weights is not None
             else NetworkGuess(path))
    if not guess.fits(geometry):
        which = path if explicit else 'the bundled model'
        return None, (f'initial-guess model {which} was trained for geometry '
                      f'{guess.fingerprint}, not this one ({geometry.fingerprint()}): cold '
                      'starts from the workspace centre')
    if weights is not None and weights.in_offset.size != geometry.n_legs:
        return None, (f'initial-guess model {path} takes {weights.in_offset.size} inputs, '
                      f'not {geometry.n_legs}: cold starts from the workspace centre')
    if isinstance(guess, CompiledNetwork):
        guess = held_to_reference(guess, geometry)
    return guess, ''
