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
``stewart_fk_bench --calibration``: the calibration on platforms and motions it was not made on.

Each row is a seeded platform (the paper's, or one with every joint moved off the symmetric
layout by centimetres), built off its drawing by a normal error, recorded with a tracker at
100 Hz beside legs at 500 Hz (:func:`bag_io.write_tracker_bag`), then read, paired, fitted
and checked on held-out pairs by ``stewart_fk_calibrate``'s own
:func:`~stewart_fk_node.tools.calibrate_main.fit_recording`. The fit's time is the
``least_squares`` call alone.
"""

from __future__ import annotations

import tempfile
from typing import List

import numpy as np

from .report import table
from ...core import Geometry, paper_preset
from ...core.geometry import perturbed

TRACKER_NOISE_M = 2e-5
TRACKER_NOISE_RAD = 3.5e-5
BUILD_ERROR_M = 5e-4


def _irregular(seed: int) -> Geometry:
    """Return the paper's layout with every joint moved by up to 3 cm (a platform not seen)."""
    paper = paper_preset()
    rng = np.random.default_rng(seed)
    base = paper.base_points + rng.uniform(-0.03, 0.03, paper.base_points.shape)
    base[:, 2] = paper.base_points[:, 2]
    platform = paper.platform_points + rng.uniform(-0.03, 0.03, paper.platform_points.shape)
    platform[:, 2] = 0.0
    home = np.linalg.norm(platform - base, axis=1)
    return Geometry(base, platform, home, paper.workspace_min, paper.workspace_max)


def _row(label: str, nominal: Geometry, motion: str, seconds: float, seed: int) -> list:
    from ..calibrate_main import fit_recording
    from ..calibration_data import CalibrationError, pair, read_recording
    from ..calibration_fit import CalibrationModel
    from ..calibration_report import summary
    from ..bag_io import DEFAULT_NAMES, write_tracker_bag
    true = perturbed(nominal, BUILD_ERROR_M, seed)
    with tempfile.TemporaryDirectory() as tmp:
        write_tracker_bag(f'{tmp}/in', true, seconds=seconds, trajectory=motion,
                          position_noise_m=TRACKER_NOISE_M, angle_noise_rad=TRACKER_NOISE_RAD,
                          seed=seed)
        data = pair(*read_recording(f'{tmp}/in', '/tracker_pose', '/joint_states',
                                    DEFAULT_NAMES))
    fitted = len(data.stamps_ns) - len(data.stamps_ns) // 5
    try:
        done = fit_recording(data, CalibrationModel(nominal))
    except CalibrationError as exc:
        return [label, motion, fitted, '', '', '', '', f'refused: {str(exc).split(";")[0]}']
    before, after = summary(done.errors['before']), summary(done.errors['after'])
    noise = TRACKER_NOISE_M * np.sqrt(3.0)
    return [label, motion, fitted, f'{done.fit_s:.2f}',
            f"{before['rms_position_m'] * 1e3:.3f}", f"{after['rms_position_m'] * 1e3:.4f}",
            f"{after['rms_position_m'] / noise:.2f}x",
            f"{before['rms_position_m'] / after['rms_position_m']:.0f}x better"]


def calibration_section(quick: bool) -> str:
    """Return the calibration table: fit time and held-out errors, per platform and motion."""
    seconds = 5.0 if quick else 25.0  # 2000 fitted pairs at 100 Hz in the full run
    rows: List[list] = []
    platforms = [('paper', paper_preset())] + [(f'irregular {s}', _irregular(s))
                                               for s in ((11,) if quick else (11, 12, 13))]
    for k, (label, nominal) in enumerate(platforms):
        for motion in ('all_axes', 'steps') if k == 0 else ('all_axes',):
            rows.append(_row(label, nominal, motion, seconds, seed=k + 1))
    return table(
        f'Calibration from a tracker recording ({seconds:g} s: legs 500 Hz, tracker 100 Hz '
        f'with {TRACKER_NOISE_M * 1e3:g} mm / {TRACKER_NOISE_RAD:g} rad noise; each platform '
        f'built off its drawing by N(0, {BUILD_ERROR_M * 1e3:g} mm); every 5th pair held out, '
        "solved by FKSolver; noise = the tracker's 3-axis RMS)",
        ['platform', 'motion', 'fitted pairs', 'fit s', 'held-out RMS before mm',
         'after mm', 'after / noise', 'result'], rows)
