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

The compiled writers are ``_outputs.pyx``; this module is their Python face and the plan.

The node's outputs have fixed layouts once the frames and the node's name are known: a
template per message in one buffer (a *slot*), into which the compiled cycle
(:class:`stewart_fk_node.cycle.fast_path.CompiledCycle`) writes the stamp and the numbers of
the wanted ones: the pose, /tf, the pose with covariance, the twist, the per-cycle stats
(their text values appended) and, when due, the markers. The estimates come from
:mod:`stewart_fk_node.core.estimates` (the J+ that serves, see there).

``slots`` (int64, one row per slot, :data:`SLOT_NAMES` order): :data:`START` and
:data:`SIZE` (template bytes, or the capacity of the stats), :data:`DATA_AT` (absolute offset
of the numbers), :data:`WANT` (set by the caller) and :data:`WRITTEN` (bytes written this
cycle, 0 for none). ``control`` (int64): the entries named below.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _outputs
from ..pipeline.diagnostics import LEVEL_OK, STATS_KEYS
from ..wire import cdr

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

# How a converged cycle started, as the stats say it (cold_start, guess, jump): WARM, or a
# cold start from cold_start.SOURCE_* s after a jump j (0 none, 1 input, 2 branch), 1 + s + 2 j.
WARM = 0
STATS_MESSAGE = 'converged'  # Status.CONVERGED's value
STATS_LEVEL = LEVEL_OK[0]
STATS_CAPACITY = 1024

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

# The compiled writers (see _outputs.pyx) on arrays, for Python callers.
put_markers = _outputs.py_put_markers
write_estimates = _outputs.py_write_estimates
markers_due = _outputs.py_markers_due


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
