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
``stewart_fk_replay --output-dir DIR IN_BAG ...``: a fleet's bags, in parallel.

Each bag is replayed whole, from its start, by one worker, exactly as the one-bag form does
(:func:`.replay.replay`): results equal the one-process run. Workers are local processes
(``--jobs``) or those of an existing dask.distributed cluster (``--scheduler``), which must
have this package installed and see DIR. A bag that fails is reported by name with its
reason, leaves nothing under DIR, and the others are still written.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import sys
import time
from typing import Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple

from .replay import format_summary, replay, ReplayError

CLUSTER_HINT = ('--scheduler needs dask.distributed: pip install "stewart_fk_node[cluster]" '
                '(or pip install -r requirements/cluster.txt)')


class FleetError(Exception):
    """A problem with the batch as a whole (not with one bag): exit code 2."""


class BagOutcome(NamedTuple):
    """
    What replaying one bag gave.

    :ivar name: the bag's name (its output's name under DIR).
    :ivar summary: the replay's figures, or None when it failed.
    :ivar error: why it failed ('' on success).
    """

    name: str
    in_bag: str
    out_bag: str
    summary: Optional[Dict]
    error: str


def replay_one(in_bag: str, out_bag: str, values: Dict, options: Dict) -> BagOutcome:
    """Replay one bag (in a worker); every failure of the bag is an outcome, not a raise."""
    name = os.path.basename(out_bag)
    try:
        summary = replay(in_bag, out_bag, values, progress=False, **options)
    except (ReplayError, ValueError) as exc:
        return BagOutcome(name, in_bag, out_bag, None, str(exc))
    return BagOutcome(name, in_bag, out_bag, summary, '')


def plan(in_bags: Sequence[str], output_dir: str) -> List[Tuple[str, str]]:
    """
    Return (input, output) pairs: each output is DIR/<the input's name>.

    :raises FleetError: for two inputs of one name.
    """
    pairs, seen = [], {}
    for in_bag in in_bags:
        name = os.path.basename(os.path.normpath(in_bag))
        stem, ext = os.path.splitext(name)
        if ext in ('.mcap', '.db3') and os.path.isfile(in_bag):
            name = stem  # a bare file: its bag is named without the suffix
        if name in seen:
            raise FleetError(f'{seen[name]!r} and {in_bag!r} would both write '
                             f'{os.path.join(output_dir, name)!r}')
        seen[name] = in_bag
        pairs.append((in_bag, os.path.join(output_dir, name)))
    return pairs


def workers(jobs: int) -> int:
    """Return the local worker count: ``jobs``, or one per CPU this process may use for 0."""
    if jobs < 0:
        raise FleetError(f'--jobs must be >= 0, got {jobs}')
    if jobs:
        return jobs
    return len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else os.cpu_count()


def run_local(pairs, values: Dict, options: Dict, jobs: int,
              done: Callable[[BagOutcome], None]) -> None:
    """Replay ``pairs`` in ``jobs`` processes (here, for one), calling ``done`` per bag."""
    if jobs == 1:
        for in_bag, out_bag in pairs:
            done(replay_one(in_bag, out_bag, values, options))
        return
    from ..guess import network
    # The model this process checked against onnxruntime: the workers need not again.
    with concurrent.futures.ProcessPoolExecutor(
            min(jobs, len(pairs)), mp_context=_context(),
            initializer=network.trust_checked,
            initargs=(network.checked_models(),)) as pool:
        futures = [pool.submit(replay_one, i, o, values, options) for i, o in pairs]
        for future in concurrent.futures.as_completed(futures):
            done(future.result())


def _context():
    """
    Return how the workers start: forked from this process, warm, where that is safe.

    This process has loaded the package, its compiled kernels and the model (and checked it
    against onnxruntime) for the configuration check, so workers forked from it start at
    once; a forkserver costs a fresh interpreter loading all that again, longer than a small
    fleet's work. onnxruntime's thread pools do not survive a fork: where it
    runs in this process (a model it serves), the workers fork from a fresh single-threaded
    forkserver that preloads the package instead.
    """
    if 'onnxruntime' not in sys.modules and 'fork' in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context('fork')
    context = multiprocessing.get_context('forkserver')
    context.set_forkserver_preload([__name__])
    return context


def run_cluster(pairs, values: Dict, options: Dict, address: str,
                done: Callable[[BagOutcome], None]) -> None:
    """Replay ``pairs`` on the dask.distributed cluster at ``address``."""
    try:
        from distributed import as_completed, Client
    except ImportError:
        raise FleetError(CLUSTER_HINT) from None
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise FleetError(f'cannot reach the scheduler at {address!r}: {exc}') from None
    with client:
        futures = client.map(replay_one, [i for i, _ in pairs], [o for _, o in pairs],
                             values=values, options=options, pure=False)
        for future in as_completed(futures):
            done(future.result())


class BatchProgress:
    """One line on stderr, when it is a terminal: bags done, messages/s, ETA."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled and sys.stderr.isatty()
        self.start = time.monotonic()
        self.bags = self.failed = self.messages = 0

    def add(self, outcome: BagOutcome) -> None:
        """Count one finished bag and redraw the line."""
        self.bags += 1
        self.failed += outcome.summary is None
        self.messages += outcome.summary['messages'] if outcome.summary else 0
        if self.enabled:
            elapsed = max(time.monotonic() - self.start, 1e-9)
            eta = elapsed / self.bags * (self.total - self.bags)
            sys.stderr.write(f'\rbags {self.bags}/{self.total} ({self.failed} failed), '
                             f'{self.messages} messages, {self.messages / elapsed:.0f} '
                             f'messages/s, ETA {eta:.0f} s ')
            sys.stderr.flush()

    def clear(self) -> None:
        """Take the line off the terminal before other output."""
        if self.enabled:
            sys.stderr.write('\r\x1b[K')
            sys.stderr.flush()


def run_batch(in_bags: Sequence[str], output_dir: str, values: Dict, options: Dict,
              jobs: int = 1, scheduler: str = '', progress: bool = True) -> int:
    """
    Replay every bag into ``output_dir``; print a line per bag and a total.

    :return: 0 when every bag was written, 1 when some failed.
    :raises FleetError: for a batch that cannot start (names, the cluster).
    """
    pairs = plan(in_bags, output_dir)
    os.makedirs(output_dir, exist_ok=True)
    bar = BatchProgress(len(pairs), progress)
    outcomes: List[BagOutcome] = []

    def done(outcome: BagOutcome) -> None:
        outcomes.append(outcome)
        bar.clear()
        if outcome.summary is None:
            print(f'stewart_fk_replay: {outcome.name}: failed: {outcome.error}', flush=True)
        else:
            print(f'stewart_fk_replay: {outcome.name}: {format_summary(outcome.summary)} -> '
                  f'{outcome.out_bag}', flush=True)
        bar.add(outcome)

    if scheduler:
        run_cluster(pairs, values, options, scheduler, done)
    else:
        run_local(pairs, values, options, workers(jobs), done)
    bar.clear()
    print(total_line(outcomes, time.monotonic() - bar.start))
    return 1 if any(o.summary is None for o in outcomes) else 0


def total_line(outcomes: Sequence[BagOutcome], seconds: float) -> str:
    """Return the batch's last line: bags written, messages, rate, and what failed."""
    written = [o for o in outcomes if o.summary is not None]
    messages = sum(o.summary['messages'] for o in written)
    poses = sum(o.summary['poses'] for o in written)
    line = (f'stewart_fk_replay: {len(written)} of {len(outcomes)} bags written, {messages} '
            f'messages, {poses} poses in {seconds:.1f} s ({messages / max(seconds, 1e-9):.0f} '
            'messages/s)')
    failed = [o for o in outcomes if o.summary is None]
    if failed:
        line += '; failed: ' + ', '.join(o.name for o in failed)
    return line
