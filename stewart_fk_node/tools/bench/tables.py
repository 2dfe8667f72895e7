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
The paper's tables (Section IV) and the solver comparisons, each as one markdown section.

Every timing is per solve cycle (``time.perf_counter_ns`` around one ``solve`` call), from runs
made here and now; methods are interleaved cycle by cycle so that machine noise hits them alike,
and reported as medians and p99 with ratios to our solver.
"""

from __future__ import annotations

import math
import random
import time
from typing import Callable, Dict, NamedTuple, Sequence, Tuple

import numpy as np

from .report import table
from ...core import FKSolver, inverse_kinematics, jacobian, Method, solve_once
from ...core.geometry import Geometry, POSE_NAMES
from ...core.trajectories import sample, START_HEAVE_M
from ...guess.network import load_initial_guess

RATE_HZ = 500.0
THRESHOLDS_M = (1e-5, 5e-5, 1e-4, 5e-4, 1e-3)
TOLERANCE_M = 1e-8
# The paper's method exactly: no predictor, C renewed by the monitor (18) only, C = J+(P_eps).
PAPER_OPTIONS = {'predictor': False, 'renew_ratio': 1.0, 'c_at_handover': True}


def _us(values_ns: Sequence[float]) -> np.ndarray:
    return np.asarray(values_ns, dtype=float) / 1e3


class _Scipy:
    """scipy.optimize.root (hybr, analytic Jacobian), warm-started from the previous pose."""

    def __init__(self, geometry: Geometry, tolerance_m: float) -> None:
        from scipy.optimize import root
        self._root = root
        self._geometry = geometry
        self._tolerance = tolerance_m
        self._pose = np.array(geometry.workspace_centre)

    def solve(self, displacements: Sequence[float]):
        target = np.asarray(displacements, dtype=float)
        geometry = self._geometry
        sol = self._root(lambda p: inverse_kinematics(geometry, p) - target, self._pose,
                         jac=lambda p: jacobian(geometry, p), method='hybr',
                         options={'xtol': 1e-13})
        residual = float(np.max(np.abs(inverse_kinematics(geometry, sol.x) - target)))
        ok = bool(sol.success) and residual < self._tolerance
        if ok:
            self._pose = sol.x
        return _ScipyResult(ok, int(sol.nfev))


class _ScipyResult(NamedTuple):
    success: bool
    iterations: int  # function evaluations
    simplified_iterations: int = 0


def compare_stream(geometry: Geometry, inputs: np.ndarray,
                   makers: Dict[str, Callable[[], object]], rounds: int,
                   warmup: int = 5) -> Dict[str, Dict[str, float]]:
    """
    Run each solver over the whole stream, ``rounds`` times, interleaved cycle by cycle.

    Every method solves cycle k before any solves cycle k + 1, in a new random order each
    cycle, so a change in the machine's speed, and the cold caches after a heavier method, hit
    all methods alike: run one method's whole stream after another's and the medians differ
    between rounds by more than the methods do; a fixed rotation would make one method always
    follow scipy and pay for its cold caches. The first ``warmup`` cycles (the cold start) are
    not timed.
    """
    # Rows of a float64 array, as the node's reader hands the solver its input.
    stream = list(np.array(inputs, dtype=float))
    names = list(makers)
    stats: Dict[str, Dict[str, list]] = {
        name: {'t': [], 'it': [], 'simp': [], 'fail': []} for name in names}
    clock = time.perf_counter_ns
    shuffle = random.Random(0).shuffle
    for _ in range(rounds):
        solvers = {name: makers[name]() for name in names}
        for solver in solvers.values():
            for displacements in stream[:warmup]:
                solver.solve(displacements)
        order = list(names)
        for displacements in stream[warmup:]:
            shuffle(order)
            for name in order:
                start = clock()
                result = solvers[name].solve(displacements)
                elapsed = clock() - start
                s = stats[name]
                s['t'].append(elapsed)
                s['it'].append(result.iterations)
                s['simp'].append(result.simplified_iterations)
                s['fail'].append(0 if result.success else 1)
    out = {}
    for name, s in stats.items():
        t = _us(s['t'])
        out[name] = {'median_us': float(np.median(t)), 'p99_us': float(np.percentile(t, 99)),
                     'mean_us': float(np.mean(t)), 'iterations': float(np.mean(s['it'])),
                     'simplified': float(np.mean(s['simp'])), 'failures': int(np.sum(s['fail'])),
                     'cycles': len(t)}
    return out


def accuracy_section(geometry: Geometry, count: int, seed: int) -> str:
    """Section IV.A: random workspace poses, cold solves, max error per axis."""
    rng = np.random.default_rng(seed)
    poses = geometry.random_poses(count, rng)
    inputs = inverse_kinematics(geometry, poses)
    errors = np.zeros((count, 6))
    failures = 0
    for k, (pose, disp) in enumerate(zip(poses, inputs)):
        # The paper sets the threshold equal to the permissible error for this test.
        result = solve_once(geometry, disp, threshold_m=TOLERANCE_M, tolerance_m=TOLERANCE_M)
        failures += not result.success
        errors[k] = np.abs(np.asarray(result.pose) - pose)
    worst = errors.max(axis=0)
    rows = []
    for i, name in enumerate(POSE_NAMES):
        if i < 3:
            rows.append([name, f'{math.degrees(worst[i]):.3g} deg',
                         '1.58e-6 deg' if name == 'roll' else ''])
        else:
            rows.append([name, f'{worst[i] * 100:.3g} cm',
                         '7.86e-7 cm' if name == 'heave' else ''])
    return table(f'Section IV.A: {count} random workspace poses, cold start, tolerance '
                 f'{TOLERANCE_M:g} m (failures: {failures})',
                 ['axis', 'max error (ours)', 'paper'], rows)


def table3_section(geometry: Geometry, count: int, seed: int, rounds: int) -> str:
    """
    Table 3 analog: GNRMD from the home pose vs the deviation-driven cold starts.

    One FKSolver.solve call per pose, the starts interleaved pose by pose (the compiled cold
    start's own cost, without the call from Python, is :mod:`.cold_floor`'s table).
    """
    rng = np.random.default_rng(seed)
    inputs = inverse_kinematics(geometry, geometry.random_poses(count, rng))
    guess, note = load_initial_guess('', geometry)

    def cold(method, start=None, network=None):
        return lambda: FKSolver(geometry, method=method, warm_start=False, start_pose=start,
                                tolerance_m=TOLERANCE_M, max_iterations=50,
                                initial_guess=network)

    home = 'GNRMD from home P = 0'
    centre = 'deviation-driven from the workspace centre'
    network = 'deviation-driven from the network guess'
    makers = {home: cold(Method.GNRMD, np.zeros(6)), centre: cold(Method.DEVIATION_DRIVEN)}
    if guess is not None:
        makers[network] = cold(Method.DEVIATION_DRIVEN, network=guess)
    paper = {home: '3.652 / 3.387 ms (1.00x)', network: '2.028 / 2.715 ms (0.80x)'}
    stats = compare_stream(geometry, inputs, makers, rounds)
    rows = [[name, f"{s['iterations']:.3f}", f"{s['median_us']:.1f}", f"{s['p99_us']:.1f}",
             f"{s['median_us'] / stats[centre]['median_us']:.2f}x", s['failures'],
             paper.get(name, '')] for name, s in stats.items()]
    return table(f'Table 3 analog: {count} random poses x {rounds} rounds, cold starts, '
                 f'tolerance {TOLERANCE_M:g} m, one FKSolver.solve call per pose'
                 + (f' ({note})' if note else ''),
                 ['method', 'mean iterations', 'median us', 'p99 us', 'x centre', 'failures',
                  'paper (iterations / time)'], rows)


def node_steps_section(geometry: Geometry, seconds: float, rounds: int) -> str:
    """
    Cold starts in the node's own cycle: step commands (a jump every 0.5 s) at 500 Hz.

    The node's per-message path without DDS (serialized JointState in, outputs written): the
    compiled cycle, and the general way when it does not apply. Each cycle's time is
    counted as warm or cold by the pipeline's cold-start counts; the first message, which
    goes the general way to arm the compiled cycle, is left out (a start-up cost, not a
    jump's).
    """
    from ...params.table import defaults
    from ...pipeline import FKPipeline
    from ...wire import cdr
    from ...cycle.fast_path import CycleKind, SerializedCycle
    from ...cycle.outputs import OutputPlan
    disp = _motion(geometry, 'steps', seconds)
    writer = cdr.JointStateWriter([f'leg_{i + 1}' for i in range(geometry.n_legs)])
    messages = [writer.write(*divmod(10**9 + k * 2_000_000, 10**9), row)
                for k, row in enumerate(disp.tolist())]
    guesses = {'workspace centre': None, 'network': load_initial_guess('', geometry)[0]}
    times = {(name, kind): [] for name in guesses for kind in ('warm', 'cold')}
    clock = time.perf_counter_ns
    for _ in range(rounds):
        for name, guess in guesses.items():
            pipeline = FKPipeline(defaults(), initial_guess=guess)
            reader = cdr.JointStateReader()
            plan = OutputPlan.of('base', 'platform', pipeline.estimates.variances_m2)
            serialized = SerializedCycle(pipeline, reader, plan)
            stats = pipeline.stats
            for k, raw in enumerate(messages):
                before = sum(stats.cold_starts.values())
                start = clock()
                if serialized.run(raw).kind is CycleKind.MISS:
                    sec, nanosec, names, positions, _ = reader.read(raw)
                    pipeline.process(names, positions, sec * 1_000_000_000 + nanosec)
                    serialized.arm()
                elapsed = clock() - start
                if k:
                    kind = 'cold' if sum(stats.cold_starts.values()) > before else 'warm'
                    times[(name, kind)].append(elapsed)
    rows = []
    for (name, kind), values in times.items():
        if values:
            t = _us(values)
            rows.append([name, kind, len(values), f'{np.median(t):.1f}',
                         f'{np.percentile(t, 99):.1f}'])
    return table(f"The node's cycle under step commands: {seconds:g} s of 'steps' at "
                 f'{RATE_HZ:g} Hz x {rounds} rounds (serialized input, outputs written; the '
                 'first message, which arms the compiled cycle, left out)',
                 ['initial guess', 'cycle', 'cycles', 'median us', 'p99 us'], rows)


def network_section(geometry: Geometry, count: int, seed: int) -> str:
    """Measure the network on its own: time per guess, its error, solves converged from it."""
    guess, note = load_initial_guess('', geometry)
    if guess is None:
        return f'Network: {note}\n'
    poses = geometry.random_poses(count, np.random.default_rng(seed + 1))
    inputs = inverse_kinematics(geometry, poses)
    clock = time.perf_counter_ns
    per_call, guesses = [], np.zeros_like(poses)
    for k, row in enumerate(inputs.tolist()):
        start = clock()
        got = guess(row)
        per_call.append(clock() - start)
        guesses[k] = got
    err = np.abs(guesses - poses)
    solver = FKSolver(geometry, warm_start=False, initial_guess=guess)
    results = [solver.solve(row) for row in inputs.tolist()]
    ok = sum(r.success and r.guess == 'network' for r in results)
    rows = [['one guess per call from Python', f'{np.median(_us(per_call)):.2f} us (p99 '
             f'{np.percentile(_us(per_call), 99):.2f} us)'],
            ['guess error, RMS angle / position',
             f'{np.degrees(np.sqrt(np.mean(err[:, :3] ** 2))):.3f} deg / '
             f'{1e3 * np.sqrt(np.mean(err[:, 3:] ** 2)):.2f} mm'],
            ['solves converged from the guess (no fallback)', f'{ok} / {count} '
             f'({100.0 * ok / count:.2f} %)'],
            ['mean iterations from the guess', f'{np.mean([r.iterations for r in results]):.3f}']]
    return table(f'Initial-guess network (bundled model, compiled, {count} random poses)',
                 ['measure', 'value'], rows)


def _motion(geometry: Geometry, name: str, seconds: float) -> np.ndarray:
    times = np.arange(0.0, seconds, 1.0 / RATE_HZ)
    return sample(name, geometry, times)[0]


def table4_section(geometry: Geometry, seconds: float, rounds: int) -> str:
    """Table 4 analog: thresholds on the Section IV.B motion (actuators 1 and 3)."""
    inputs = _motion(geometry, 'actuators_1_3', seconds)
    makers = {f'{th:g}': (lambda th=th: FKSolver(geometry, threshold_m=th)) for th in THRESHOLDS_M}
    makers.update({f'{th:g} (paper)':
                   (lambda th=th: FKSolver(geometry, threshold_m=th, **PAPER_OPTIONS))
                   for th in THRESHOLDS_M})
    stats = compare_stream(geometry, inputs, makers, rounds)
    # The paper's thresholds 0.001 ... 0.1 are in cm.
    paper = {'1e-05': '1.830/0.845, 1.352 ms', '5e-05': '1.895/0.979, 1.297 ms',
             '0.0001': '1.997/1.169, 1.273 ms', '0.0005': '3.643/3.642, 1.557 ms',
             '0.001': '3.643/3.642, 1.557 ms'}
    rows = [[name, f"{s['iterations']:.3f} / {s['simplified']:.3f}", f"{s['median_us']:.1f}",
             f"{s['p99_us']:.1f}", s['failures'], paper.get(name, '')]
            for name, s in stats.items()]
    return table(f'Table 4 analog: Section IV.B motion, {len(inputs)} cycles at '
                 f'{RATE_HZ:g} Hz x {rounds} rounds, tolerance {TOLERANCE_M:g} m '
                 '(the "paper" rows: the method of the paper exactly)',
                 ['threshold m', 'iterations total / simplified', 'median us', 'p99 us',
                  'failures', 'paper'], rows)


def table5_section(geometry: Geometry, trajectory: str, seconds: float, rounds: int,
                   with_scipy: bool) -> str:
    """Table 5 analog: peer methods on the same stream, same run, ratios to ours."""
    inputs = _motion(geometry, trajectory, seconds)
    start = np.array([0.0, 0.0, 0.0, 0.0, 0.0, START_HEAVE_M])
    makers: Dict[str, Callable[[], object]] = {
        'ours (threshold 1e-3 m)': lambda: FKSolver(geometry, threshold_m=1e-3),
        'ours (default threshold 1e-4 m)': lambda: FKSolver(geometry),
        "the paper's deviation-driven method (1e-3 m)":
            lambda: FKSolver(geometry, threshold_m=1e-3, **PAPER_OPTIONS),
        'NR from previous pose': lambda: FKSolver(geometry, method=Method.NEWTON),
        'GNRMD from [0 0 0 0 0 0.2304]': lambda: FKSolver(
            geometry, method=Method.GNRMD, warm_start=False, start_pose=start),
        'third order (two-step Newton)': lambda: FKSolver(geometry, method=Method.THIRD_ORDER),
    }
    stats = compare_stream(geometry, inputs, makers, rounds)
    if with_scipy:
        # On its own: interleaved, its long cycles leave the next method's caches cold (the
        # others' p99 grows); at its gap to them the machine's drift does not matter.
        stats.update(compare_stream(geometry, inputs, {
            'scipy.optimize.root hybr': lambda: _Scipy(geometry, TOLERANCE_M)}, rounds))
    ours = stats['ours (threshold 1e-3 m)']['median_us']
    paper = {'NR from previous pose': '1.930, 1.847 ms',
             'GNRMD from [0 0 0 0 0 0.2304]': '2.565, 2.503 ms',
             'third order (two-step Newton)': '1.452, 2.197 ms'}
    rows = [[name, f"{s['iterations']:.3f}", f"{s['median_us']:.1f}", f"{s['p99_us']:.1f}",
             f"{s['median_us'] / ours:.2f}x", s['failures'], paper.get(name, '')]
            for name, s in stats.items()]
    return table(f'Table 5 analog on {trajectory}: {len(inputs)} cycles at {RATE_HZ:g} Hz x '
                 f'{rounds} rounds, tolerance {TOLERANCE_M:g} m (scipy: function '
                 'evaluations)',
                 ['method', 'mean iterations', 'median us', 'p99 us', 'median vs ours',
                  'failures', 'paper (iterations, time)'], rows)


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
    with Reader(in_bag) as reader:
        writer = Writer(out_bag, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        try:
            outs = [writer.add_connection(f'/copy_{k}', JOINT_STATE, typestore=store)
                    for k in range(3)]
            for _, timestamp, raw in reader.messages():
                for out in outs:
                    writer.write(out, timestamp, raw)
                count += 1
        finally:
            writer.close()
    return count, time.perf_counter() - start


def replay_section(seconds: float, rounds: int = 3) -> str:
    """Offline replay cost per message beside the copy floor, one mcap bag, interleaved."""
    import tempfile

    from ..bag_io import write_joint_state_bag
    from ...params.table import defaults
    from ..replay import replay

    floors, replays = [], []
    with tempfile.TemporaryDirectory() as tmp:
        in_bag = f'{tmp}/in_mcap'
        write_joint_state_bag(in_bag, 'eq23', seconds, storage='mcap')
        for k in range(rounds):  # interleaved: the machine's drift hits both alike
            count, spent = copy_floor(in_bag, f'{tmp}/copy_{k}')
            floors.append(spent / count * 1e6)
            summary = replay(in_bag, f'{tmp}/out_{k}', defaults(), storage='mcap',
                             progress=False)
            replays.append(summary['seconds'] / summary['messages'] * 1e6)
    rows = []
    for label, values in (('copy floor (read + 3 raw writes)', floors), ('replay', replays)):
        median = float(np.median(values))
        # Each round's run against that round's floor: the machine's drift cancels.
        ratio = float(np.median(np.array(values) / np.array(floors)))
        rows.append([label, f'{median:.1f}', f'{1e6 / median:.0f}', f'{ratio:.2f}x'])
    return table(f'Offline replay of eq. (23) at 500 Hz, {seconds:g} s ({rounds} rounds, '
                 "medians; start-up excluded; x copy floor: the median of each round's "
                 'ratio to its floor)',
                 ['run', 'us per message', 'messages/s', 'x copy floor'], rows)
