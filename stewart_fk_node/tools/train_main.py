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


"""The ``stewart_fk_train`` executable: its options (``--help`` at once), then :mod:`.train`."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Optional, Sequence


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='stewart_fk_train',
        description='Train the 6-25-6 initial-guess network (Levenberg-Marquardt, numpy) for '
                    'a geometry and write one ONNX model with the normalisation inside and '
                    'the geometry fingerprint in its metadata.')
    parser.add_argument('-o', '--output', default='stewart_fk_initial_guess.onnx',
                        help='the .onnx file to write (default %(default)s)')
    parser.add_argument('--params-file', help='node parameters YAML giving the geometry '
                        '(default: the paper preset)')
    parser.add_argument('--samples', type=int, default=2000,
                        help='training poses drawn in the workspace (default %(default)s)')
    parser.add_argument('--hidden', type=int, default=25,
                        help='hidden sigmoid units (default %(default)s)')
    parser.add_argument('--seed', type=int, default=0, help='seed (default %(default)s)')
    parser.add_argument('--sweep', action='store_true',
                        help='print the Table 2 analog (5 ... 30 hidden units) and exit')
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Train and write the model (or print the Table 2 sweep)."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.samples < 10:
        parser.error('--samples must be >= 10')
    if args.hidden < 1:
        parser.error('--hidden must be >= 1')
    from ..params.table import defaults, geometry_from_params
    from ..params.file import load_params_file, warn_on_stderr
    from .train import keep_verdict, META_FINGERPRINT, sweep, to_onnx, train_model
    values = defaults()
    try:
        if args.params_file:
            values.update(load_params_file(args.params_file,
                                           warn=warn_on_stderr('stewart_fk_train')))
        geometry = geometry_from_params(values)
    except ValueError as exc:
        print(f'stewart_fk_train: {exc}', file=sys.stderr)
        return 2
    if args.sweep:
        print(sweep(geometry, args.samples, args.seed))
        return 0
    try:
        import onnx  # noqa: F401 (to_onnx needs it: say so before training, not after)
    except ImportError:
        print('stewart_fk_train: writing the model needs the onnx package: '
              'pip install onnx (requirements/dev.txt pins the tested version)', file=sys.stderr)
        return 2
    start = time.perf_counter()
    network, metadata, info = train_model(geometry, args.samples, args.hidden, args.seed)
    model = to_onnx(network, metadata)
    with open(args.output, 'wb') as handle:
        handle.write(model.SerializeToString())
    checked = keep_verdict(args.output, geometry)
    e = metadata['validation']
    print(f'wrote {args.output}: {args.hidden} hidden units, {args.samples} samples, seed '
          f"{args.seed}, {info['epochs']} epochs in {info['seconds']:.2f} s (total "
          f"{time.perf_counter() - start:.2f} s); validation RMS {e['rms_angle_deg']:.3f} deg "
          f"/ {e['rms_position_mm']:.2f} mm; geometry {metadata[META_FINGERPRINT]}; {checked}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
