"""
Seeded random JointState contents for fuzzing the node and the pipeline.

Each message is (names, positions): valid motion samples mixed with every kind of bad input
(random, missing, extra or duplicate names, wrong counts, NaN, inf, huge, tiny and negative
values, reachable-looking but inconsistent lengths), reproducible from the seed.
"""

from __future__ import annotations

import math
from typing import Iterator, List, Sequence, Tuple

import numpy as np

from .core import Geometry, inverse_kinematics

Message = Tuple[List[str], List[float]]

KINDS = ('valid', 'shuffled', 'random_names', 'missing', 'extra', 'duplicate', 'count',
         'nan', 'inf', 'huge', 'tiny', 'negative', 'noise', 'empty')


def messages(geometry: Geometry, names: Sequence[str], count: int, seed: int
             ) -> Iterator[Tuple[str, Message]]:
    """Yield ``count`` (kind, message) pairs; about a third are valid poses."""
    rng = np.random.default_rng(seed)
    names = list(names)
    n = len(names)
    poses = geometry.random_poses(count, rng)
    valid = inverse_kinematics(geometry, poses)
    for k in range(count):
        good = valid[k].tolist()
        kind = KINDS[int(rng.integers(len(KINDS)))] if rng.random() > 0.3 else 'valid'
        if kind == 'valid':
            yield kind, (list(names), good)
        elif kind == 'shuffled':
            order = rng.permutation(n)
            yield kind, ([names[i] for i in order], [good[i] for i in order])
        elif kind == 'random_names':
            yield kind, ([f'j{int(v)}' for v in rng.integers(0, 1000, n)], good)
        elif kind == 'missing':
            drop = int(rng.integers(n))
            yield kind, (names[:drop] + names[drop + 1:], good[:drop] + good[drop + 1:])
        elif kind == 'extra':
            yield kind, (names + ['gripper'], good + [0.0])
        elif kind == 'duplicate':
            yield kind, (names[:-1] + [names[0]], good)
        elif kind == 'count':
            m = int(rng.integers(0, 2 * n + 1))
            yield kind, (list(names), rng.uniform(-1, 1, m).tolist())
        elif kind in ('nan', 'inf'):
            bad = list(good)
            bad[int(rng.integers(n))] = math.nan if kind == 'nan' else -math.inf * rng.choice(
                [-1, 1])
            yield kind, (list(names), bad)
        elif kind == 'huge':
            yield kind, (list(names), (rng.choice([-1, 1], n) * 10.0 ** rng.uniform(
                3, 300, n)).tolist())
        elif kind == 'tiny':
            yield kind, (list(names), (rng.choice([-1, 1], n) * 10.0 ** rng.uniform(
                -300, -10, n)).tolist())
        elif kind == 'negative':
            yield kind, (list(names), (-geometry.home_lengths * rng.uniform(
                0.5, 3.0, n)).tolist())
        elif kind == 'noise':
            yield kind, (list(names), (np.asarray(good) + rng.normal(
                0, 10.0 ** rng.uniform(-6, -0.5), n)).tolist())
        else:
            yield kind, ([], [])
