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
What the compiled solver and replay cost, beyond the paper's tables.

A Python caller's cost over the solve (``FKSolver.solve`` per call against the same solves
timed inside ``solve_batch``), the floor of the cold start's ratio, and replay (one bag, and
a fleet of them with ``stewart_fk_replay``'s local workers) beside the bag library's copy
floor.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from typing import Dict, List, Tuple

import numpy as np

from .paper import bundled_network, motion, spread_us
from .report import table
from ...core import cold_start, FKSolver, inverse_kinematics, kernel
from ...core._batch import three_starts
from ...core.geometry import Geometry

STARTS = ("the network's guess (compiled)",
          'the same guesses computed beforehand (a network that costs nothing)',
          'the workspace centre')
FLEET_MOTIONS = ('eq23', 'all_axes', 'actuators_1_3', 'steps')
# out[start, pose]'s columns in three_starts: time (ns), kernel code, steps, factorizations.
_TIME, _CODE, _STEPS, _FACTORIZATIONS = range(4)


def _random_rows(geometry: Geometry, count: int, seed: int) -> np.ndarray:
    poses = geometry.random_poses(count, np.random.default_rng(seed))
    return np.ascontiguousarray(inverse_kinematics(geometry, poses))


def _per_call(solver: FKSolver, rows: np.ndarray) -> List[float]:
    clock = time.perf_counter_ns
    solve = solver.solve
    times = []
    for row in rows:
        began = clock()
        solve(row)
        times.append(clock() - began)
    return times


def face_section(geometry: Geometry, seconds: float, count: int, rounds: int,
                 seed: int) -> str:
    """
    Tabulate what a Python caller pays over the solve: solve() per call against solve_batch.

    The same rows solved both ways, alternating round by round: one ``solve`` call per row,
    timed around the call (the timer's own cost included), and inside one ``solve_batch``
    call (each row's time read inside the compiled loop: the solve's own cost). Warm: a
    smooth motion, each cycle from the previous pose; cold: random poses from the network.
    """
    guess = bundled_network(geometry)
    warm_rows = np.ascontiguousarray(motion(geometry, 'eq23', seconds))
    cases = {'warm (eq. 23 at 500 Hz)': (warm_rows, True),
             'cold (random poses, the network guess)': (_random_rows(geometry, count, seed),
                                                        False)}
    times: Dict[str, Dict[str, list]] = {name: {'call': [], 'batch': []} for name in cases}
    for _ in range(rounds):
        for name, (rows, warm) in cases.items():
            solver = FKSolver(geometry, warm_start=warm, initial_guess=guess)
            _per_call(solver, rows[:10])  # warm-up: caches, the first cold start
            times[name]['call'] += _per_call(solver, rows)
            solver = FKSolver(geometry, warm_start=warm, initial_guess=guess)
            solver.solve_batch(rows[:10])
            times[name]['batch'] += (solver.solve_batch(rows).solve_time_s * 1e9).tolist()
    out = [[name, len(got['call']), *spread_us(got['call']), *spread_us(got['batch']),
            f"{np.median(got['call']) / np.median(got['batch']):.2f}x"]
           for name, got in times.items()]
    return table(f'FKSolver.solve per call against the same solves inside solve_batch, '
                 f'{rounds} alternating rounds',
                 ['cycles', 'solves', 'solve() median us', 'solve() p99 us',
                  'batch median us', 'batch p99 us', 'solve() / batch'], out)


def cold_floor_section(geometry: Geometry, count: int, seed: int, rounds: int,
                       tolerance_m: float) -> str:
    """
    Tabulate how much a network's guess can save a cold start: the floor of Table 3's ratio.

    The network's cold start costs its guess plus the iterations after it. Begun from the
    same guesses computed beforehand, the same cold start shows what a network that cost
    nothing would leave. Each pose's three cold starts (:data:`STARTS`) run in turn in one
    compiled loop (``_batch.three_starts``: the cold start the node and
    ``FKSolver.solve_batch`` run), so that they share the caches and the compiled code.
    """
    solver = FKSolver(geometry, warm_start=False, tolerance_m=tolerance_m, max_iterations=50,
                      initial_guess=bundled_network(geometry))
    arrays = solver.cold_arrays
    rows = _random_rows(geometry, count, seed)
    guesses = np.zeros((count, 6))
    scratch = np.zeros(geometry.n_legs)
    for values, out in zip(rows, guesses):  # displacements: the network's own input
        cold_start.network_guess(arrays.net, values, out, scratch)
    k = solver.kernel_arrays
    out = np.zeros((rounds + 1, 3, count, 4), dtype=np.int64)
    for r in range(rounds + 1):  # round 0: the warm-up (compiled code, caches)
        three_starts(k.legs, k.vectors, k.settings, rows, k.order, k.cols, k.jac, k.work,
                     arrays.net, arrays.start, guesses, out[r])
    runs = np.concatenate(list(out[1:]), axis=1)  # (3, rounds * count, 4)
    centre = np.median(runs[2, :, _TIME])
    table_rows = [[name, *spread_us(runs[i, :, _TIME]),
                   f'{np.median(runs[i, :, _TIME]) / centre:.2f}x',
                   f'{runs[i, :, _STEPS].mean():.3f}', f'{runs[i, :, _FACTORIZATIONS].mean():.3f}',
                   int(np.count_nonzero(runs[i, :, _CODE] != kernel.CONVERGED))]
                  for i, name in enumerate(STARTS)]
    return table(f'The floor of the cold-start ratio: {count} random poses x {rounds} rounds, '
                 f"tolerance {tolerance_m:g} m, each pose's three cold starts in turn in one "
                 'compiled loop', ['start', 'median us', 'p99 us', 'x centre', 'iterations',
                                   'factorizations', 'failures'], table_rows)


def copy_floor(in_bag: str, out_bag: str) -> Tuple[int, float]:
    """
    Read every raw message of ``in_bag`` with rosbags and write it three times (mcap).

    What a replay must do at the least per input (it writes pose, /tf and stats): the floor
    its cost per message is held to. :return: (messages, seconds).
    """
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    from ..bag_io import JOINT_STATE, typestore
    store = typestore()
    start = time.perf_counter()
    count = 0
    with Reader(in_bag) as reader, \
            Writer(out_bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        outs = [writer.add_connection(f'/copy_{k}', JOINT_STATE, typestore=store)
                for k in range(3)]
        for _, timestamp, raw in reader.messages():
            for out in outs:
                writer.write(out, timestamp, raw)
            count += 1
    return count, time.perf_counter() - start


def _fleet_s(bags: List[str], out_dir: str, jobs: int) -> float:
    """Replay ``bags`` into a fresh ``out_dir`` with ``jobs`` local workers; return the wall s."""
    from ..replay_fleet import run_local
    from ...params.table import defaults
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    outcomes: List = []
    start = time.perf_counter()
    run_local([(bag, os.path.join(out_dir, os.path.basename(bag))) for bag in bags],
              defaults(), {}, jobs, outcomes.append)
    spent = time.perf_counter() - start
    failed = [outcome.error for outcome in outcomes if outcome.summary is None]
    if failed:
        raise RuntimeError(f'the fleet replay failed a bag: {failed[0]}')
    return spent


def replay_section(seconds: float, rounds: int = 3) -> str:
    """
    Tabulate replay's cost per message beside the copy floor, then a fleet of four bags.

    One mcap bag of eq. (23): the copy floor and ``replay``; then four bags (eq. 23 and three
    other motions) through ``stewart_fk_replay --output-dir``'s local workers, one and two
    (each batch spawns its workers: their start is counted). All interleaved round by round.
    """
    from ..bag_io import write_joint_state_bag
    from ..replay import replay
    from ...params.table import defaults
    runs: Dict[str, list] = {'copy floor (read + 3 raw writes)': [], 'replay': [],
                             'fleet of 4 bags, 1 local worker': [],
                             'fleet of 4 bags, 2 local workers': []}
    with tempfile.TemporaryDirectory() as tmp:
        bags = [f'{tmp}/in_{motion_name}' for motion_name in FLEET_MOTIONS]
        for bag, motion_name in zip(bags, FLEET_MOTIONS):
            write_joint_state_bag(bag, motion_name, seconds, storage='mcap')
        for k in range(rounds):  # interleaved: the machine's drift hits all alike
            count, spent = copy_floor(bags[0], f'{tmp}/copy_{k}')
            summary = replay(bags[0], f'{tmp}/out_{k}', defaults(), storage='mcap',
                             progress=False)
            per_message = [spent / count, summary['seconds'] / summary['messages']]
            per_message += [_fleet_s(bags, f'{tmp}/fleet', jobs) / (count * len(bags))
                            for jobs in (1, 2)]
            for values, value in zip(runs.values(), per_message):
                values.append(value * 1e6)
    floors = np.array(runs['copy floor (read + 3 raw writes)'])
    rows = []
    for label, values in runs.items():
        median = float(np.median(values))
        # Each round's run against that round's floor: the machine's drift cancels.
        ratio = float(np.median(np.array(values) / floors))
        rows.append([label, f'{median:.1f}', f'{1e6 / median:.0f}', f'{ratio:.2f}x'])
    return table(f'Offline replay at 500 Hz, bags of {seconds:g} s ({rounds} rounds, medians; '
                 "x copy floor: the median of each round's ratio to its floor; replay's "
                 "start-up excluded, the start of the fleet's workers included)",
                 ['run', 'us per message', 'messages/s', 'x copy floor'], rows)
