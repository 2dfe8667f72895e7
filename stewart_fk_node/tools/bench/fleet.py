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

"""Fleet replay throughput: one local worker against two, in the same rounds."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from typing import List, Tuple

from .report import table
from ..bag_io import write_joint_state_bag
from ..replay_fleet import run_local
from ...params.table import defaults

TRAJECTORIES = ('eq23', 'all_axes', 'actuators_1_3', 'steps')


def _batch(bags: List[str], out_dir: str, runner) -> Tuple[float, float]:
    """
    Replay ``bags`` into a fresh ``out_dir`` with ``runner``.

    :return: the wall seconds, and the seconds the workers spent replaying (summed).
    """
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    pairs = [(bag, os.path.join(out_dir, os.path.basename(bag))) for bag in bags]
    outcomes: List = []
    start = time.perf_counter()
    runner(pairs, defaults(), {}, outcomes.append)
    seconds = time.perf_counter() - start
    failed = [o.error for o in outcomes if o.summary is None]
    if failed:
        raise RuntimeError(f'fleet benchmark: a bag failed: {failed[0]}')
    return seconds, sum(o.summary['seconds'] for o in outcomes)


def fleet_section(count: int, seconds: float, rounds: int) -> str:
    """Messages/s of ``count`` bags of ``seconds`` at 500 Hz with 1 and 2 local workers."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        bags = []
        for k in range(count):
            bags.append(f'{tmp}/run{k}')
            write_joint_state_bag(bags[-1], TRAJECTORIES[k % len(TRAJECTORIES)], seconds)
        messages = count * round(seconds * 500)
        times = {1: [], 2: []}
        for _ in range(rounds):  # interleaved: the machine's noise hits both alike
            for jobs in (1, 2):
                times[jobs].append(_batch(bags, f'{tmp}/out', lambda p, v, o, d, j=jobs:
                                          run_local(p, v, o, j, d)))
    for jobs in (1, 2):
        # The best round: the first also starts the worker server (once per process).
        wall, busy = min(times[jobs])
        rows.append([f'{jobs} local worker{"s" if jobs > 1 else ""}', f'{wall:.2f}',
                     f'{messages / wall:.0f}', f'{min(times[1])[0] / wall:.2f}x',
                     f'{max(wall - busy / jobs, 0.0):.2f}'])
    return table(f'Fleet replay (stewart_fk_replay --output-dir): {count} bags of {seconds:g} s '
                 f'at 500 Hz ({messages} messages), best of {rounds} interleaved rounds; '
                 'local workers are spawned processes',
                 ['route', 'seconds', 'messages/s', 'vs 1 worker',
                  'start-up and hand-over s'], rows)
