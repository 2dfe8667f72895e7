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
Every output of a converged warm cycle as CDR bytes, written by compiled code in one call.

The node's outputs have fixed layouts once the frames and the node's name are known: a
template per message in one buffer (a *slot*), into which the compiled cycle
(:func:`stewart_fk_node.cycle.fast_path.joint_state_cycle`, with :func:`write_estimates` and
:func:`write_others`) writes the stamp and the numbers of the wanted ones: the pose, /tf, the
pose with covariance, the twist, the per-cycle stats (their text values appended) and, when
due, the markers. The estimates
come from :mod:`stewart_fk_node.core.estimates` (the J+ that serves, see there).

``slots`` (int64, one row per slot, :data:`SLOT_NAMES` order): :data:`START` and
:data:`SIZE` (template bytes, or the capacity of the stats), :data:`DATA_AT` (absolute offset
of the numbers), :data:`WANT` (set by the caller) and :data:`WRITTEN` (bytes written this
cycle, 0 for none). ``control`` (int64): the entries named below.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

from numba import njit, types
import numpy as np

from ..core import clock, estimates, kernel
from ..diagnostics import LEVEL_OK, STATS_KEYS
from ..wire import cdr, text

POSE, TF, COV, TWIST, STATS, MARKERS = range(6)
SLOT_NAMES = ('pose', 'tf', 'cov', 'twist', 'stats', 'markers')
START, SIZE, DATA_AT, WANT, WRITTEN = range(5)

# control entries
MARKERS_DUE_NS = 0     # monotonic time from which the markers are due again
MARKERS_PERIOD_NS = 1  # their period
CONTROL_SIZE = 2

# The markers slot's offsets (relative to its start): three header stamps, the legs' points
# (B_i, then R A_i + Q, 24 bytes each) and the platform outline's (n + 1 points).
MARKER_STAMPS = 3
LEGS_POINTS = 3
PLATFORM_POINTS = 4

# The stats' fixed values in the steady state (Status.CONVERGED, a warm start).
_FALSE = np.frombuffer(b'False', dtype=np.uint8)
_TRUE = np.frombuffer(b'True', dtype=np.uint8)
_PREVIOUS = np.frombuffer(b'previous', dtype=np.uint8)
_NETWORK = np.frombuffer(b'network', dtype=np.uint8)
_CENTRE = np.frombuffer(b'centre', dtype=np.uint8)
_EMPTY = np.zeros(0, dtype=np.uint8)
_INPUT = np.frombuffer(b'input', dtype=np.uint8)
_BRANCH = np.frombuffer(b'branch', dtype=np.uint8)

# How a converged cycle started, as the stats say it (cold_start, guess, jump): WARM, or a
# cold start from cold.SOURCE_* s after a jump j (0 none, 1 input, 2 branch), 1 + s + 2 j.
WARM = 0
STATS_MESSAGE = 'converged'  # Status.CONVERGED's value
STATS_LEVEL = LEVEL_OK[0]
STATS_CAPACITY = 1024

_OUT = types.uint8[::1]
_I1 = types.int64[::1]
_I2 = types.int64[:, ::1]
_F1 = types.float64[::1]
_F2 = types.float64[:, ::1]
_TEXT = types.Array(types.uint8, 1, 'C', readonly=True)


@njit(types.void(_OUT, types.int64, types.int64, types.int64), cache=True, nogil=True)
def put_stamp(out, at, sec, nanosec):
    """Write builtin_interfaces/Time (int32 sec, uint32 nanosec) at ``at``."""
    for k in range(4):
        out[at + k] = (sec >> (8 * k)) & 0xFF
        out[at + 4 + k] = (nanosec >> (8 * k)) & 0xFF


@njit(types.void(_OUT, types.int64, _F1, types.int64, types.int64), cache=True, nogil=True)
def put_doubles(out, at, numbers, first, count):
    """Copy ``count`` doubles of ``numbers`` from ``first`` (little-endian) to ``at``."""
    raw = numbers.view(np.uint8)
    for k in range(8 * count):
        out[at + k] = raw[8 * first + k]


@njit(types.void(_OUT, types.int64, _F1, _F1), cache=True, nogil=True)
def put_pose7(out, at, pose, numbers):
    """Write x, y, z (m) and the quaternion x, y, z, w of eq. (2) of ``pose`` at ``at``."""
    numbers[0] = pose[3]
    numbers[1] = pose[4]
    numbers[2] = pose[5]
    numbers[3], numbers[4], numbers[5], numbers[6] = kernel.quaternion(pose[0], pose[1],
                                                                       pose[2])
    put_doubles(out, at, numbers, 0, 7)


@njit(types.void(_OUT, types.int64, _I1, _F2, _F1, types.int64, types.int64, _F1),
      cache=True, nogil=True)
def put_markers(out, start, offsets, legs, pose, sec, nanosec, numbers):
    """
    Write the stamps and the moving points of the markers slot at ``start``: R A_i + Q.

    ``numbers``: scratch of at least 3 (n + 1) doubles.
    """
    for k in range(MARKER_STAMPS):
        put_stamp(out, start + offsets[k], sec, nanosec)
    r = kernel._rotation(pose)
    n = legs.shape[0]
    for i in range(n):
        for row in range(3):
            numbers[3 * i + row] = (r[3 * row] * legs[i, 0] + r[3 * row + 1] * legs[i, 1]
                                    + r[3 * row + 2] * legs[i, 2] + pose[3 + row])
    for row in range(3):  # the outline is closed: the first joint again
        numbers[3 * n + row] = numbers[row]
    put_doubles(out, start + offsets[PLATFORM_POINTS], numbers, 0, 3 * (n + 1))
    for i in range(n):  # the second point of each leg's pair
        put_doubles(out, start + offsets[LEGS_POINTS] + 48 * i + 24, numbers, 3 * i, 3)


@njit(types.int64(_OUT, types.int64, types.int64, types.int64, types.int64, types.int64,
                  types.float64, types.float64, types.float64, _TEXT, _I1, types.int64),
      cache=True, nogil=True)
def put_stats_values(out, pos, gnrmd_iterations, simplified_iterations, factorizations,
                     solve_ns, worst, threshold, condition, keys, key_offsets, how):
    """
    Append the stats' key-value pairs of a converged cycle (STATS_KEYS order).

    ``how``: :data:`WARM`, or how the cold start began (see there).

    The same text as :func:`stewart_fk_node.diagnostics.stats_fields` (a test holds them):
    ``keys`` holds the keys' bytes back to back, key k from ``key_offsets[k]``.
    """
    for k in range(key_offsets.shape[0] - 1):
        pos = text.put_string(out, pos, keys[key_offsets[k]:key_offsets[k + 1]])
        data_at = text.begin_string(out, pos)
        if k == 0:
            pos = text.put_int(out, data_at, gnrmd_iterations + simplified_iterations)
        elif k == 1:
            pos = text.put_int(out, data_at, gnrmd_iterations)
        elif k == 2:
            pos = text.put_int(out, data_at, simplified_iterations)
        elif k == 3:
            pos = text.put_int(out, data_at, factorizations)
        elif k == 4:
            pos = text.put_number(out, data_at, solve_ns * 1e-3, 1, True)
        elif k == 5:
            pos = text.put_number(out, data_at, worst, 3, False)
        elif k == 6:
            pos = text.put_text(out, data_at, _TRUE if how != WARM else _FALSE)
        elif k == 7:
            if how == WARM:
                pos = text.put_text(out, data_at, _PREVIOUS)
            else:
                pos = text.put_text(out, data_at, _NETWORK if (how - 1) % 2 == 0 else _CENTRE)
        elif k == 8:
            pos = text.put_number(out, data_at, threshold, 6, False)
        elif k == 9:
            pos = text.put_number(out, data_at, condition, 4, False)
        else:
            jump = 0 if how == WARM else (how - 1) // 2
            pos = text.put_text(out, data_at, _INPUT if jump == 1 else
                                _BRANCH if jump == 2 else _EMPTY)
        pos = text.end_string(out, data_at, pos)
    return pos


# Where the writers keep their numbers in the ``numbers`` scratch: the pose's 7, the
# covariance's 36, the twist's 6; the markers reuse it from 0 once the others are written.
_POSE7 = 0
_COVARIANCE = 7
_TWIST = 43
_NUMBERS = 49

# rates_state of write_estimates: the message's velocities, in leg order in ``rates``.
RATES_VALID = 1
RATES_NONE = 0
RATES_BAD = -1  # of the wrong count or not finite: counted, and the twist from poses


@njit(types.void(_OUT, _I2, types.int64, types.int64, _F2, _F1, _F2, _F2, _F2, types.boolean,
                 types.int64, _F2, _F2, _F2, _I1, _F1), cache=True, nogil=True)
def write_estimates(buffer, slots, sec, nanosec, legs, pose, cols, jac, work, have_cols,
                    rates_state, per_leg, est, track, stamps, numbers):
    """
    Write the wanted covariance and twist slots of the solved ``pose`` (see the module).

    ``per_leg`` (2, n): the leg rates (m/s, leg order; valid when ``rates_state`` is
    :data:`RATES_VALID`), then the variances of the leg measurements (m^2). ``numbers``
    holds the pose's 7 doubles already.
    """
    n = legs.shape[0]
    want_cov = slots[COV, WANT] != 0
    want_twist = slots[TWIST, WANT] != 0
    which = estimates.NO_C
    if want_cov or (want_twist and rates_state == RATES_VALID):
        which = estimates.serving_pinv(legs, pose, cols, jac, have_cols, est, work)
    pinv = cols if which == estimates.SOLVER_C else est[n:2 * n]
    if want_cov and which != estimates.NO_C:
        estimates.covariance(pinv, pose, per_leg[1], work, numbers[_COVARIANCE:_TWIST])
        put_stamp(buffer, slots[COV, START] + 4, sec, nanosec)
        put_doubles(buffer, slots[COV, DATA_AT], numbers, _POSE7, 43)
        slots[COV, WRITTEN] = slots[COV, SIZE]
    if not want_twist:
        return
    twist = numbers[_TWIST:_NUMBERS]
    if rates_state == RATES_VALID:
        if which == estimates.NO_C:
            return
        estimates.twist_from_rates(pinv, pose, per_leg[0], twist)
    elif not estimates.twist_from_poses(track[0], track[1], estimates.track_interval(stamps),
                                        twist):
        return
    put_stamp(buffer, slots[TWIST, START] + 4, sec, nanosec)
    put_doubles(buffer, slots[TWIST, DATA_AT], numbers, _TWIST, 6)
    slots[TWIST, WRITTEN] = slots[TWIST, SIZE]


@njit(types.boolean(_I1), cache=True, nogil=True)
def markers_due(control):
    """Tell whether the markers are due now; if so, they are next due a period later."""
    now = clock.monotonic_ns()
    if now < control[MARKERS_DUE_NS]:
        return False
    control[MARKERS_DUE_NS] = now + control[MARKERS_PERIOD_NS]
    return True


@njit(types.void(_OUT, _I2, _I1, types.int64, types.int64, _F2, _F1, _TEXT, _I1, _I1, _F1,
                 types.int64, types.int64, types.int64, types.int64, types.float64,
                 types.float64, types.float64, types.int64), cache=True, nogil=True)
def write_others(buffer, slots, control, sec, nanosec, legs, pose, keys, key_offsets,
                 marker_offsets, numbers, gnrmd_iterations, simplified_iterations,
                 factorizations, solve_ns, worst, condition, threshold, how):
    """Write the wanted stats and, when due, the markers (see the module; ``how``: WARM)."""
    if slots[STATS, WANT] != 0:
        start = slots[STATS, START]
        put_stamp(buffer, start + 4, sec, nanosec)
        end = put_stats_values(buffer, slots[STATS, DATA_AT], gnrmd_iterations,
                               simplified_iterations, factorizations, solve_ns, worst,
                               threshold, condition, keys, key_offsets, how)
        slots[STATS, WRITTEN] = end - start
    if slots[MARKERS, WANT] != 0 and markers_due(control):
        put_markers(buffer, slots[MARKERS, START], marker_offsets, legs, pose, sec, nanosec,
                    numbers)
        slots[MARKERS, WRITTEN] = slots[MARKERS, SIZE]


class OutputPlan:
    """
    The slots of one node's outputs: their templates in one buffer, and the tables above.

    :param templates: per slot name, (template bytes, offset of its numbers in it): ``pose``,
        ``cov``, ``twist`` and ``tf`` (absent: never written); ``stats``: the serialized
        DiagnosticArray of the steady state without values (its values count last);
        ``markers``: the MarkerArray with the offsets of :data:`MARKER_STAMPS` stamps, then
        of the legs' and the platform's points, instead of one offset.
    :param stats_keys: the stats' keys in order.
    :param marker_period_s: the markers' period, s.
    :param variances_m2: the leg measurements' variances (n,), m^2.
    """

    def __init__(self, templates: Dict[str, tuple], stats_keys: Sequence[str],
                 marker_period_s: float, variances_m2: Sequence[float]) -> None:
        self.slots = np.zeros((len(SLOT_NAMES), 5), dtype=np.int64)
        self.control = np.zeros(CONTROL_SIZE, dtype=np.int64)
        self.control[MARKERS_PERIOD_NS] = int(marker_period_s * 1e9)
        self.marker_offsets = np.zeros(PLATFORM_POINTS + 1, dtype=np.int64)
        parts = []
        size = 0
        for slot, name in enumerate(SLOT_NAMES):
            template, at = templates.get(name, (b'', 0))
            if name == 'stats' and template:
                template = template[:-4] + len(stats_keys).to_bytes(4, 'little')
                at = len(template)
                room = STATS_CAPACITY
            else:
                room = len(template)
            if name == 'markers' and template:
                self.marker_offsets[:] = at
                at = 0
            self.slots[slot, START] = size
            self.slots[slot, SIZE] = room
            self.slots[slot, DATA_AT] = size + at
            parts.append(template + bytes(room - len(template)))
            size += room
        self.buffer = np.frombuffer(b''.join(parts) + bytes(8), dtype=np.uint8).copy()
        self.starts = self.slots[:, START].tolist()  # each slot's first byte in buffer
        encoded = [key.encode() for key in stats_keys]
        self.keys = np.frombuffer(b''.join(encoded), dtype=np.uint8)
        self.key_offsets = np.cumsum([0] + [len(key) for key in encoded]).astype(np.int64)
        n = len(variances_m2)
        self.per_leg = np.zeros((2, n))
        self.per_leg[1] = variances_m2
        self.numbers = np.zeros(max(_NUMBERS, 3 * (n + 1)))

    @classmethod
    def of(cls, frame_id: str, platform_frame_id: str, variances_m2: Sequence[float],
           stats_name: str = '', hardware_id: str = '', markers: Optional[tuple] = None,
           marker_period_s: float = 0.0) -> 'OutputPlan':
        """
        Return the plan of a node's outputs in ``frame_id`` (the writers' own templates).

        :param stats_name: the per-cycle DiagnosticStatus' name; ``hardware_id`` its id.
        :param markers: the markers' (template, offsets), or None for no markers.
        """
        templates = {name: (writer.template, writer.data_offset) for name, writer in (
            ('pose', cdr.PoseStampedWriter(frame_id)),
            ('tf', cdr.TFMessageWriter(frame_id, platform_frame_id)),
            ('cov', cdr.PoseWithCovarianceWriter(frame_id)),
            ('twist', cdr.TwistStampedWriter(frame_id)))}
        templates['stats'] = (cdr.diagnostic_array(0, 0, '', STATS_LEVEL, stats_name,
                                                   STATS_MESSAGE, hardware_id, ()), 0)
        if markers is not None:
            templates['markers'] = markers
        return cls(templates, STATS_KEYS, marker_period_s, variances_m2)

    def want(self, name: str, wanted: bool) -> None:
        """Write ``name`` from now on (if it has a template), or stop writing it."""
        slot = SLOT_NAMES.index(name)
        self.slots[slot, WANT] = int(wanted and self.slots[slot, SIZE] > 0)

    def wanted(self, name: str) -> bool:
        """Whether ``name`` is written."""
        return bool(self.slots[SLOT_NAMES.index(name), WANT])

    def written(self) -> Dict[str, bytes]:
        """Return the messages written by the last cycle, by slot name (cleared by it)."""
        return dict(self.written_to([(slot, name) for slot, name in enumerate(SLOT_NAMES)]))

    def targets(self, by_name: Dict[str, Any]) -> List[Tuple[int, Any]]:
        """Return (slot, target) for each slot name in ``by_name`` (for :meth:`written_to`)."""
        return [(SLOT_NAMES.index(name), target) for name, target in by_name.items()
                if target is not None]

    def written_to(self, targets: List[Tuple[int, Any]]) -> List[Tuple[Any, bytes]]:
        """
        Return (target, bytes) of each of ``targets``' slots the last cycle wrote, in order.

        Once per message on the compiled path (the node's publishers, the replay's
        connections): one pass, no per-slot lookups.
        """
        lengths = self.slots[:, WRITTEN].tolist()
        starts = self.starts
        buffer = self.buffer
        return [(target, buffer[starts[slot]:starts[slot] + lengths[slot]].tobytes())
                for slot, target in targets if lengths[slot]]
