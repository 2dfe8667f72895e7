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
One table of bad configurations, held against every door a params file comes in by.

The node at its start (``--params-file``), ``stewart_fk_node --check-params`` and
``stewart_fk_replay --params-file`` each refuse every row meant for them with an error that
names the parameter (``says``); a door's own wording is in ``detail``.
"""

import re
from typing import Dict, NamedTuple, Optional, Tuple

NODE = 'node'
CHECK = 'check-params'
REPLAY = 'replay'
ALL = (NODE, CHECK, REPLAY)


class BadConfig(NamedTuple):
    """A params file's lines under ``ros__parameters`` that no door takes."""

    body: str
    says: str
    doors: Tuple[str, ...] = ALL
    detail: Dict[str, str] = {}


BAD_CONFIGS = (
    BadConfig('    geometry.home_length: 0.1\n', 'geometry.home_length',
              detail={CHECK: 'geometry.home_length: 0.1 m cannot span the'}),
    BadConfig('    joint_names: [a, b]\n', 'joint_names',
              detail={CHECK: 'joint_names: 2 names for 6 legs'}),
    BadConfig('    input.length_mode: inches\n', 'input.length_mode'),
    BadConfig('    input.length_stddev: [1.0e-5, 2.0e-5]\n', 'input.length_stddev'),
    # Takes the home pose out of the workspace: only --check-params solves it to tell.
    BadConfig('    workspace.min: [0.0, 0.0, 0.0, 0.1, 0.0, 0.0]\n',
              'geometry: the home pose (all displacements 0) does not solve', (CHECK,)),
    BadConfig('    initial_guess.model_path: /nonexistent/model.onnx\n',
              'initial_guess.model_path', detail={CHECK: 'initial_guess.model_path: no such'}),
    BadConfig('    solver.max_iterations: 0\n', 'solver.max_iterations',
              detail={NODE: 'solver.max_iterations: Invalid parameter value (0)',
                      CHECK: 'solver.max_iterations: must be in [1, 1000]'}),
    BadConfig("    solver.tolerance: 'tight'\n", 'solver.tolerance',
              detail={NODE: 'solver.tolerance: Trying to set parameter'}),
    BadConfig('    solver.threshold: 1\n', 'solver.threshold',
              detail={REPLAY: 'solver.threshold: must be double, got 1'}),
    BadConfig('    cpu_affinity: [-1]\n', 'cpu_affinity: CPUs must be distinct numbers >= 0'),
    BadConfig('    realtime_priority: 100\n', 'realtime_priority',
              detail={NODE: 'realtime_priority: Invalid parameter value (100)'}),
    # This machine's CPUs: the replay binds no thread, so it takes what would not serve here.
    BadConfig('    cpu_affinity: [4096]\n', 'cpu_affinity', (NODE, CHECK),
              {CHECK: 'cpu_affinity: CPU [4096] not available'}),
    # The OS refuses it to an account without the right (the node's test runs as one).
    BadConfig('    realtime_priority: 10\n', 'realtime_priority', (NODE,),
              {NODE: 'realtime_priority: the OS refused SCHED_FIFO priority 10'}),
)

HEADER = '/**:\n  ros__parameters:\n'


def for_door(door: str) -> list:
    """Return (body, what the refusal must contain) of every row meant for ``door``."""
    return [(row.body, row.detail.get(door, row.says)) for row in BAD_CONFIGS
            if door in row.doors]


# The README's promise for every refusal: ``configuration error: <parameter>: <why>`` (a
# file's own problem after its name).
REFUSAL = re.compile(r"configuration error: (params file '[^']*': )?(?P<parameter>[\w.]+): \S")


def parameter_of(body: str) -> str:
    """Return the parameter the row of ``body`` is about (what its refusal must name first)."""
    return next(row.says for row in BAD_CONFIGS if row.body == body).split(':')[0]


def refused_parameter(err: str) -> Optional[str]:
    """Return the parameter a ``configuration error: <parameter>: <why>`` line names, or None."""
    match = REFUSAL.search(err)
    return match.group('parameter') if match else None


def write(tmp_path, body: str) -> str:
    """Write a params file with ``body`` for every node; return its path."""
    path = tmp_path / 'params.yaml'
    path.write_text(HEADER + body)
    return str(path)
