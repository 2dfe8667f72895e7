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
The ``stewart_fk_calibrate`` executable: a platform's geometry fitted to a tracker's poses.

``--help`` answers at once; a recording that cannot be calibrated from is one line and exit
2 with nothing written (:mod:`.calibration_data`, :mod:`.calibration`,
:mod:`.calibration_report`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Dict, NamedTuple, Optional, Sequence, TYPE_CHECKING

if TYPE_CHECKING:  # imported when a calibration runs, so that --help answers at once
    import numpy as np
    from .calibration_data import Pairs
    from .calibration_fit import CalibrationModel, Fit

PROG = 'stewart_fk_calibrate'
# Fewer fitted pairs per parameter than this (counting each leg's equation) is too few.
EQUATIONS_PER_PARAMETER = 3


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG, description='Fit the platform geometry (base points, platform points, home '
        'lengths) to measured poses of a tracker recorded beside the JointState stream, and '
        'write the parameters file with the calibrated geometry.')
    parser.add_argument('bag', metavar='IN_BAG', help='the recording (rosbag2)')
    parser.add_argument('--truth-topic', required=True, metavar='TOPIC',
                        help='the measured pose: PoseStamped, PoseWithCovarianceStamped or '
                             'TransformStamped of the platform in the base frame')
    parser.add_argument('--params-file', required=True, metavar='NOMINAL.yaml',
                        help="the node's parameters file with the nominal geometry, joint "
                             'names and length mode')
    parser.add_argument('-o', '--output', required=True, metavar='CALIBRATED.yaml',
                        help='the parameters file to write: NOMINAL with the geometry replaced')
    parser.add_argument('--input-topic', default='/joint_states',
                        help='the JointState topic (default %(default)s)')
    parser.add_argument('--node-name', default='/stewart_fk_node', metavar='/NS/NAME',
                        help='the node whose sections of the file apply (default %(default)s)')
    parser.add_argument('--fit-frames', action='store_true',
                        help="also fit the tracker's frame in the base frame and the marker's "
                             'frame in the platform frame (6 + 6 parameters)')
    parser.add_argument('--hold-out', type=int, default=5, metavar='K',
                        help='keep every K-th pair out of the fit to check it (default '
                             '%(default)s)')
    parser.add_argument('--loss', default='linear', choices=('linear', 'soft_l1', 'huber',
                                                             'cauchy'),
                        help='least-squares loss; robust ones bound outliers (default '
                             '%(default)s)')
    parser.add_argument('--report', metavar='FILE.json', help='write the report as JSON')
    parser.add_argument('--plot', metavar='FILE.png', help='draw the before/after errors')
    parser.add_argument('--force', action='store_true', help='overwrite the output file')
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Calibrate; return 0, or 2 with one line for a recording or file that cannot serve."""
    args = _parser().parse_args(argv)
    from .calibration_data import CalibrationError
    try:
        if args.hold_out < 2:
            raise CalibrationError(f'--hold-out must be >= 2, got {args.hold_out}')
        if os.path.exists(args.output) and not args.force:
            raise CalibrationError(f'{args.output} exists (--force overwrites it)')
        outcome = calibrate(args)
    except (CalibrationError, ValueError) as exc:
        print(f'{PROG}: error: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:  # an output that cannot be written
        print(f'{PROG}: error: {exc.filename or args.output}: {exc.strerror}', file=sys.stderr)
        return 2
    print(outcome)
    return 0


def _nominal(args):
    """Return (values, geometry) of the nominal parameters file."""
    from ..params.table import defaults, geometry_from_params, joint_names_of
    from ..params.file import load_params_file, warn_on_stderr
    values = defaults()
    values.update(load_params_file(args.params_file, args.node_name, warn=warn_on_stderr(PROG)))
    geometry = geometry_from_params(values)
    values['joint_names'] = joint_names_of(values, geometry.n_legs)
    return values, geometry


class Calibrated(NamedTuple):
    """A fit and its errors on the pairs held out of it (:func:`fit_recording`)."""

    result: Fit
    errors: Dict[str, np.ndarray]  # held_out_errors: 'before', 'after' (position m, angle rad)
    held_out: int
    fit_s: float  # the least_squares call alone


def fit_recording(data: Pairs, model: CalibrationModel, hold_out: int = 5,
                  loss: str = 'linear', tolerance_m: float = 1e-8) -> Calibrated:
    """
    Fit ``model`` to the pairs of ``data`` but every ``hold_out``-th; check it on those.

    :raises CalibrationError: for a recording that cannot be calibrated from: too few pairs
        or distinct poses, a fit that does not converge, combinations it cannot tell apart.
    """
    import numpy as np
    from . import calibration_report as report
    from .calibration_fit import DISTINCT_POSE, distinct_poses, fit
    from .calibration_data import CalibrationError
    count = len(data.stamps_ns)
    held = np.arange(count) % hold_out == hold_out - 1
    needed = EQUATIONS_PER_PARAMETER * model.size / model.nominal.n_legs
    if count - held.sum() < needed or held.sum() < 5:
        raise CalibrationError(f'too few pairs: {count} paired ({sum(data.dropped.values())} '
                               f'dropped), {needed:.0f} needed to fit and 5 to check')
    distinct = distinct_poses(data.poses[~held])
    if distinct < needed:
        raise CalibrationError(f'too few distinct poses: {distinct} (poses within '
                               f'{DISTINCT_POSE:g} m / rad count as one), {needed:.0f} needed; '
                               'record motion in every axis over the workspace')
    began = time.perf_counter()
    result = fit(model, data.poses[~held], data.values[~held], loss)
    fit_s = time.perf_counter() - began
    if result.status[0] == 0:
        raise CalibrationError(f'the fit did not converge ({result.status[1]}): outliers? '
                               'try --loss soft_l1')
    if result.unidentifiable:
        raise CalibrationError(
            f'the recording does not excite the geometry: {len(result.unidentifiable)} of '
            f'{len(model.names())} parameter combinations cannot be told apart (such as '
            f'{result.unidentifiable[0]}); record motion in every axis over the workspace')
    errors = report.held_out_errors(model, result, data.poses[held], data.values[held],
                                    tolerance_m)
    return Calibrated(result, errors, int(held.sum()), fit_s)


def calibrate(args: argparse.Namespace) -> str:
    """Read, pair, fit, check and write; return the summary printed on stdout."""
    from . import calibration_report as report
    from .calibration_fit import CalibrationModel
    from .calibration_data import pair, read_recording
    values, nominal = _nominal(args)
    data = pair(*read_recording(args.bag, args.truth_topic, args.input_topic,
                                values['joint_names']))
    model = CalibrationModel(nominal, values['input.length_mode'], args.fit_frames)
    done = fit_recording(data, model, args.hold_out, args.loss, values['solver.tolerance'])
    result, errors = done.result, done.errors
    fitted = model.geometry(result.params)
    calibrated = report.with_home_inside(fitted)
    widened = calibrated is not fitted
    document = {'pairs': len(data.stamps_ns), 'pairs_dropped': sum(data.dropped.values()),
                'pairs_dropped_by_reason': data.dropped, 'held_out': done.held_out,
                'condition_number': result.condition_number,
                'singular_values': result.singular_values.tolist(),
                'unidentifiable': result.unidentifiable,
                'workspace_widened': widened,
                'rms_residual_m': result.rms_residual_m,
                'before': report.summary(errors['before']),
                'after': report.summary(errors['after']),
                'parameters': report.parameters_table(model, result)}
    header = (f'# {os.path.basename(args.params_file)} with its geometry calibrated by '
              f'{PROG} from {os.path.basename(os.path.normpath(args.bag))}\n')
    text = report.calibrated_yaml(args.params_file, args.node_name, calibrated, header, widened)
    _write_whole(args.output, text)
    if args.report:
        _write_whole(args.report, json.dumps(document, indent=2) + '\n')
    if args.plot:
        report.plot(errors, args.plot)
    return _summary(args, document, nominal, calibrated)


def _write_whole(path: str, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file: whole or not at all."""
    partial = f'{path}.partial'
    with open(partial, 'w', encoding='utf-8') as handle:
        handle.write(text)
    os.replace(partial, path)


def _errors(stats) -> str:
    """Say one geometry's held-out errors in a few words."""
    if stats['rms_position_m'] is None:
        return f"none solved ({stats['unsolved']} unsolved)"
    unsolved = f", {stats['unsolved']} unsolved" if stats['unsolved'] else ''
    return (f"RMS {stats['rms_position_m'] * 1e3:.3f} mm, max "
            f"{stats['max_position_m'] * 1e3:.3f} mm, angle RMS {stats['rms_angle_rad']:.3g} rad"
            f'{unsolved}')


def _summary(args, document, nominal, calibrated) -> str:
    dropped = ', '.join(f'{v} {k}' for k, v in document['pairs_dropped_by_reason'].items()
                        if v)
    return '\n'.join([
        f"{document['pairs']} pairs ({dropped or 'none'} dropped), {document['held_out']} "
        f"held out; condition number {document['condition_number']:.3g}",
        f"held-out pose error with the nominal geometry: {_errors(document['before'])}",
        f"held-out pose error calibrated: {_errors(document['after'])}",
        f'wrote {args.output}: geometry fingerprint {nominal.fingerprint()} -> '
        f'{calibrated.fingerprint()}, so a network trained for the nominal geometry no longer '
        'applies; train one for it:',
        f'  stewart_fk_train --params-file {args.output} -o calibrated.onnx   # then set '
        'initial_guess.model_path'] + ([
            'the calibrated home pose lies just outside workspace.min/max: the file widens '
            f'them to {_bounds(calibrated)} so that the node solves the platform at rest']
            if document['workspace_widened'] else []))


def _bounds(geometry) -> str:
    return (f'{[round(v, 6) for v in geometry.workspace_min.tolist()]} .. '
            f'{[round(v, 6) for v in geometry.workspace_max.tolist()]}')


if __name__ == '__main__':
    sys.exit(main())
