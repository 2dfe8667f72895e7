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
Poses of one run held against another's, or against a true pose: ``--compare``, ``--truth-topic``.

Poses are matched by their stamp (the input's); a true pose at another stamp is matched when it
lies within half an input period. Position error: the distance between the two origins (m);
angle error: the angle of the rotation between the two orientations (rad).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import math
from typing import Dict, Optional, Sequence

import numpy as np

POSE_TYPES = ('geometry_msgs/msg/PoseStamped', 'geometry_msgs/msg/PoseWithCovarianceStamped')
DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'


@dataclass(frozen=True)
class PoseReport:
    """
    One comparison of poses, by input stamp.

    :ivar kind: 'compare' (against a reference run) or 'truth' (against a true pose).
    :ivar compared: poses matched in both.
    :ivar missing: stamps with a reference (or true) pose and none now.
    :ivar extra: poses now without a reference (or true) one: reported, never a failure.
    :ivar status_changes: inputs solved in one run and not in the other (from the solver
        stats of both, where both have them).
    :ivar max_position_m: largest distance between matched origins (m); ``p99_position_m``.
    :ivar max_angle_rad: largest rotation angle between matched orientations (rad);
        ``p99_angle_rad``.
    :ivar position_tolerance_m: the tolerance held (None: reported only); likewise
        ``angle_tolerance_rad``.
    """

    kind: str
    compared: int
    missing: int
    extra: int
    status_changes: int
    max_position_m: float
    p99_position_m: float
    max_angle_rad: float
    p99_angle_rad: float
    position_tolerance_m: Optional[float]
    angle_tolerance_rad: Optional[float]

    @property
    def passed(self) -> bool:
        """Whether no pose is missing, no status changed and every error is within tolerance."""
        within = ((self.position_tolerance_m is None
                   or self.max_position_m <= self.position_tolerance_m)
                  and (self.angle_tolerance_rad is None
                       or self.max_angle_rad <= self.angle_tolerance_rad))
        if self.kind == 'truth':
            return within
        return within and not self.missing and not self.status_changes

    def as_dict(self) -> Dict:
        """Return the report as the JSON of ``--report`` writes it."""
        return {'passed': self.passed, **asdict(self)}

    def summary(self) -> str:
        """Return the report in one line."""
        what = 'the reference' if self.kind == 'compare' else 'the true pose'
        return (f"{'PASSED' if self.passed else 'FAILED'} against {what}: {self.compared} "
                f'compared, {self.missing} missing, {self.extra} extra, '
                f'{self.status_changes} status changes; position error max '
                f'{self.max_position_m:.3g} m (p99 {self.p99_position_m:.3g}), angle error '
                f'max {self.max_angle_rad:.3g} rad (p99 {self.p99_angle_rad:.3g})')


def read_poses(bag: str, topic: str, what: str = 'bag') -> Dict[int, np.ndarray]:
    """
    Return {header stamp (ns): [x, y, z, qx, qy, qz, qw]} of a pose topic of ``bag``.

    :raises ValueError: naming the bag, for a missing topic or one of another type.
    """
    poses: Dict[int, np.ndarray] = {}
    for msg in _messages(bag, topic, POSE_TYPES, what):
        pose = msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose
        p, q = pose.position, pose.orientation
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        poses[stamp] = np.array([p.x, p.y, p.z, q.x, q.y, q.z, q.w])
    return poses


def read_statuses(bag: str, topic: str) -> Dict[int, bool]:
    """Return {stamp (ns): solved} of a solver stats topic, {} where the bag has none."""
    try:
        messages = list(_messages(bag, topic, (DIAGNOSTIC_ARRAY,), 'bag'))
    except ValueError:
        return {}
    return {m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec:
            bool(m.status) and m.status[0].level == 0 for m in messages}


def _messages(bag: str, topic: str, types: Sequence[str], what: str):
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import ReaderError
    import pathlib
    name = '/' + topic.lstrip('/')
    try:
        with AnyReader([pathlib.Path(bag)]) as reader:
            connections = [c for c in reader.connections if c.topic == name]
            if not connections:
                raise ValueError(f'{what} {bag!r} has no topic {name} (topics: '
                                 f'{sorted({c.topic for c in reader.connections})})')
            wrong = [c.msgtype for c in connections if c.msgtype not in types]
            if wrong:
                raise ValueError(f'topic {name} in {what} {bag!r} holds {wrong[0]}, not '
                                 f"{' or '.join(types)}")
            for connection, _, raw in reader.messages(connections=connections):
                yield reader.deserialize(raw, connection.msgtype)
    except (ReaderError, OSError) as exc:
        raise ValueError(f'cannot read {what} {bag!r}: {exc}') from None
    except Exception as exc:  # rosbags' own errors for a corrupt bag
        if isinstance(exc, ValueError):
            raise
        raise ValueError(f'cannot read {what} {bag!r}: {type(exc).__name__}: {exc}') from None


def pose_errors(a: np.ndarray, b: np.ndarray):
    """
    Return (distances of the origins (m), rotation angles between them (rad)), per row.

    :param a: (m, 7) poses as x, y, z (m), qx, qy, qz, qw; ``b`` the same.
    """
    position = np.linalg.norm(a[:, :3] - b[:, :3], axis=1)
    qa, qb = a[:, 3:], b[:, 3:]
    qa = qa / np.linalg.norm(qa, axis=1, keepdims=True)
    qb = qb / np.linalg.norm(qb, axis=1, keepdims=True)
    # The relative rotation conj(qa) * qb: its vector part's length is sin(angle / 2).
    w = np.sum(qa * qb, axis=1)
    vector = (qa[:, 3:4] * qb[:, :3] - qb[:, 3:4] * qa[:, :3]
              - np.cross(qa[:, :3], qb[:, :3]))
    angle = 2.0 * np.arctan2(np.linalg.norm(vector, axis=1), np.abs(w))
    return position, angle


def _report(kind: str, now: Dict[int, np.ndarray], pairs: Dict[int, int], missing: int,
            extra: int, changes: int, position_tolerance_m, angle_tolerance_rad) -> PoseReport:
    if pairs:
        stamps = sorted(pairs)
        position, angle = pose_errors(np.array([now[s] for s in stamps]),
                                      np.array([pairs[s] for s in stamps]))
        figures = (float(position.max()), float(np.percentile(position, 99)),
                   float(angle.max()), float(np.percentile(angle, 99)))
    else:
        figures = (0.0, 0.0, 0.0, 0.0)
    return PoseReport(kind, len(pairs), missing, extra, changes, *figures,
                      position_tolerance_m, angle_tolerance_rad)


def compare_runs(now: Dict[int, np.ndarray], reference: Dict[int, np.ndarray],
                 position_tolerance_m: float = 1e-9, angle_tolerance_rad: float = 1e-9,
                 now_solved: Optional[Dict[int, bool]] = None,
                 reference_solved: Optional[Dict[int, bool]] = None) -> PoseReport:
    """Hold the poses ``now`` against those of a reference run, by stamp."""
    pairs = {stamp: reference[stamp] for stamp in now if stamp in reference}
    changes = 0
    if now_solved and reference_solved:
        changes = sum(now_solved[s] != reference_solved[s] for s in now_solved
                      if s in reference_solved)
    return _report('compare', now, pairs, sum(s not in now for s in reference),
                   sum(s not in reference for s in now), changes, position_tolerance_m,
                   angle_tolerance_rad)


def compare_truth(now: Dict[int, np.ndarray], truth: Dict[int, np.ndarray],
                  input_stamps: Sequence[int], position_tolerance_m: Optional[float] = None,
                  angle_tolerance_rad: Optional[float] = None) -> PoseReport:
    """
    Hold each pose ``now`` against the true pose at its stamp.

    A true pose at another stamp is taken when it is the nearest within half the median
    input period. ``missing``: inputs with a true pose and no pose now.
    """
    truth_stamps = np.array(sorted(truth), dtype=np.int64)
    inputs = np.array(sorted(input_stamps), dtype=np.int64)
    half = (np.median(np.diff(inputs)) / 2.0) if inputs.size > 1 else 0.0

    def nearest(stamp: int) -> Optional[int]:
        if stamp in truth:
            return stamp
        if not truth_stamps.size:
            return None
        k = int(np.searchsorted(truth_stamps, stamp))
        near = min((truth_stamps[j] for j in (k - 1, k) if 0 <= j < truth_stamps.size),
                   key=lambda t: abs(int(t) - stamp))
        return int(near) if abs(int(near) - stamp) <= half else None

    pairs = {}
    for stamp in now:
        match = nearest(stamp)
        if match is not None:
            pairs[stamp] = truth[match]
    missing = sum(1 for stamp in inputs.tolist()
                  if stamp not in now and nearest(stamp) is not None)
    return _report('truth', now, pairs, missing, len(now) - len(pairs), 0,
                   position_tolerance_m, angle_tolerance_rad)


def is_finite_tolerance(value: float) -> bool:
    """Whether a tolerance is a finite value >= 0."""
    return math.isfinite(value) and value >= 0.0
