"""
Forward kinematics solvers of the paper's Section III and its comparisons.

NR, GNRMD, simplified Newton, a third-order method, and the deviation-driven solver that
carries its state across cycles.

All of them run one loop (:meth:`_Engine.iterate`) with different step rules and thresholds,
so there is one implementation of each equation. A numerical failure is a :class:`FKResult`
with a :class:`Status`, never an exception; a caller's mistake (bad option) is a ValueError.

Stopping tests, all on F(P) = f(P) - L_M of eq. (4) in metres:

- converged: ``max |F_i| < tolerance`` (eq. 19);
- GNRMD hands over to simplified Newton when ``max |F_i| < threshold`` (eq. 15);
- a GNRMD step is accepted when ``||F||_2`` decreases (eq. 14), with lambda halved from 1 and
  ``no_descent`` below :data:`LAMBDA_MIN`;
- a simplified Newton step is accepted when ``||F||_2`` decreases (the monitor, eq. 18);
  otherwise C is renewed at the current pose and the step taken again (if C was already
  J+ of that pose, a damped GNRMD step is taken instead);
- an accepted simplified step that shrinks ``||F||_2`` by less than :data:`RENEW_RATIO`
  marks C for renewal at the new pose (our addition: the monitor alone lets C go stale);
- at most ``max_iterations`` steps (eq. 20) for the whole cycle; rejected steps count.
"""

from __future__ import annotations

import enum
import math
from typing import Callable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .geometry import Geometry
from .kinematics import Residual

# Smallest lambda tried by the GNRMD line search (eq. 14) before giving up: 2^-30.
LAMBDA_MIN = 2.0 ** -30
# A Jacobian with a larger condition number ||J||_1 ||J+||_1 is singular: at the default
# tolerance (1e-8 m) the pose would be uncertain to O(1).
SINGULAR_CONDITION = 1e8

# Renew the carried C when a simplified step shrinks ||F||_2 by less than this factor: the
# paper's monitor (18) alone (factor 1) lets C go stale until steps barely contract.
RENEW_RATIO = 0.1

_INF = float('inf')

# The pseudoinverse C stored by columns: n tuples of 6 floats (see _Engine.step).
Columns = Tuple[Tuple[float, ...], ...]


class Status(str, enum.Enum):
    """Outcome of one solve."""

    CONVERGED = 'converged'
    MAX_ITERATIONS = 'max_iterations'
    SINGULAR = 'singular'
    NO_DESCENT = 'no_descent'
    INVALID_INPUT = 'invalid_input'
    OUTSIDE_WORKSPACE = 'outside_workspace'


class StepRule(str, enum.Enum):
    """How a full-Jacobian step is taken."""

    NEWTON = 'newton'      # eq. (10): P - J+ F, lambda = 1
    DAMPED = 'damped'      # GNRMD, eq. (13)-(14): P - lambda J+ F, lambda halved from 1
    TWO_STEP = 'two_step'  # third order: Y = P - J+ F(P), P' = Y - J+(P) F(Y)


class FKResult(NamedTuple):
    """
    One forward kinematics solution.

    :ivar pose: (roll, pitch, yaw, x, y, z) in rad and m, platform {U} in base {L}; the last
        iterate when ``status`` is not converged (never publish it then).
    :ivar status: :class:`Status`.
    :ivar iterations: steps taken (full-Jacobian + simplified).
    :ivar gnrmd_iterations: full-Jacobian steps (NR, GNRMD or two-step).
    :ivar simplified_iterations: simplified Newton steps with a fixed C (eq. 16), rejected
        ones included.
    :ivar residual_max_m: max |F_i| at ``pose``, m.
    :ivar factorizations: Jacobian pseudoinverses computed in this solve.
    :ivar cold_start: whether the solve started from a guess rather than the previous pose.
    :ivar guess: where the first iterate came from: 'previous', 'network', 'centre', 'given'.
    :ivar condition: 2-norm condition number of the Jacobian of the C in use (nan if none).
    :ivar message: why it failed ('' on success).
    """

    pose: Tuple[float, ...]
    status: Status
    iterations: int
    gnrmd_iterations: int
    simplified_iterations: int
    residual_max_m: float
    factorizations: int
    cold_start: bool
    guess: str
    condition: float
    message: str

    @property
    def success(self) -> bool:
        """Whether the pose solves the input within the tolerance and the workspace."""
        return self.status is Status.CONVERGED


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f'{name}: must be a finite value > 0, got {value!r}')
    return value


def _check_iterations(value: int) -> int:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f'max_iterations: must be an integer >= 1, got {value!r}')
    return int(value)


class _Outcome(NamedTuple):
    status: Status
    pose: List[float]
    f: List[float]
    worst: float
    columns: Optional[Columns]
    condition: float
    n_global: int
    n_simplified: int
    n_factorizations: int
    message: str
    linear: Optional[List[float]]  # the first simplified step before the offset was added


class _Engine:
    """The shared iteration loop over one geometry (scratch buffers preallocated)."""

    def __init__(self, geometry: Geometry) -> None:
        self.geometry = geometry
        self.residual = Residual(geometry)
        self.n_legs = geometry.n_legs
        self._buffers = ([0.0] * self.n_legs, [0.0] * self.n_legs)

    def pseudoinverse(self, pose: Sequence[float]) -> Tuple[Optional[Columns], float]:
        """
        C = J+(P) as n column tuples, and cond(J) = ||J||_1 ||J+||_1; (None, cond) if singular.

        For n = 6 J+ = J^-1; for n > 6 J+ = (J^T J)^-1 J^T (full column rank), eq. (10).
        """
        rows = self.residual.jacobian_rows(pose)
        jac = np.array(rows)
        try:
            if self.n_legs == 6:
                pinv = np.linalg.inv(jac)
            else:
                pinv = np.linalg.solve(jac.T @ jac, jac.T)
        except np.linalg.LinAlgError:
            return None, _INF
        condition = float(np.abs(jac).sum(axis=0).max() * np.abs(pinv).sum(axis=0).max())
        if not condition <= SINGULAR_CONDITION:  # also catches NaN
            return None, condition
        return tuple(map(tuple, pinv.T.tolist())), condition

    @staticmethod
    def step(pose: Sequence[float], columns: Columns, f: Sequence[float],
             scale: float = 1.0) -> List[float]:
        """P - scale * C F, eq. (13)/(16), accumulated leg by leg (n columns of C)."""
        s0, s1, s2, s3, s4, s5 = pose
        for fj, (c0, c1, c2, c3, c4, c5) in zip(f, columns):
            fj *= scale
            s0 -= c0 * fj
            s1 -= c1 * fj
            s2 -= c2 * fj
            s3 -= c3 * fj
            s4 -= c4 * fj
            s5 -= c5 * fj
        return [s0, s1, s2, s3, s4, s5]

    def evaluate(self, pose: Sequence[float], measured: Sequence[float]
                 ) -> Tuple[List[float], float, float]:
        """F(P) in a new list, with max |F_i| and ||F||^2."""
        f = [0.0] * self.n_legs
        worst, total = self.residual(pose, measured, f)
        return f, worst, total

    def iterate(self, pose: List[float], measured: Sequence[float], f: List[float],
                worst: float, total: float, columns: Optional[Columns], condition: float,
                threshold: float, tolerance: float, budget: int, rule: StepRule,
                offset: Optional[Sequence[float]] = None, renew_ratio: float = 1.0,
                c_at_handover: bool = True) -> _Outcome:
        """
        Iterate from ``pose`` (where F = ``f``) until converged or a failure.

        Full-Jacobian steps by ``rule`` while max |F| >= ``threshold``, simplified Newton with
        the fixed ``columns`` below it. ``offset`` is added to the first simplified step only
        (the warm-start predictor). A simplified step that shrinks ||F|| by less than the factor
        ``renew_ratio`` (1 = only the paper's monitor) marks C for renewal. ``c_at_handover``
        computes C = J+(P_eps) when GNRMD hands over (eq. 17); otherwise simplified Newton
        keeps the J+ of the last GNRMD step. The returned ``f`` is a scratch buffer: copy it
        before the next call.
        """
        residual = self.residual
        step = self.step
        spare = self._buffers[0] if f is not self._buffers[0] else self._buffers[1]
        n_global = n_simplified = n_factorizations = 0
        c_at_pose = False     # columns == J+(pose)
        after_global = False  # the last step was a full-Jacobian one: C = J+(P_eps) if asked
        force_damped = False  # a full simplified step failed the monitor: take a damped one
        linear = None
        first_simplified = True
        renew_total = renew_ratio * renew_ratio

        def outcome(status: Status, message: str = '') -> _Outcome:
            return _Outcome(status, pose, f, worst, columns, condition, n_global,
                            n_simplified, n_factorizations, message, linear)

        while True:
            if worst < tolerance:  # eq. (19)
                return outcome(Status.CONVERGED)
            if n_global + n_simplified >= budget:  # eq. (20)
                return outcome(Status.MAX_ITERATIONS,
                               f'no convergence in {budget} iterations '
                               f'(max residual {worst:.3g} m)')
            if not c_at_pose and (worst >= threshold or force_damped or columns is None
                                  or (after_global and c_at_handover)):
                columns, condition = self.pseudoinverse(pose)  # eq. (10), (17)
                n_factorizations += 1
                if columns is None:
                    return outcome(Status.SINGULAR,
                                   f'singular Jacobian (condition {condition:.3g})')
                c_at_pose = True
            if worst >= threshold or force_damped:
                this_rule = StepRule.DAMPED if force_damped else rule
                force_damped = False
                if this_rule is StepRule.TWO_STEP:
                    middle = step(pose, columns, f)
                    residual(middle, measured, spare)
                    candidate = step(middle, columns, spare)
                else:
                    candidate = step(pose, columns, f)
                new_worst, new_total = residual(candidate, measured, spare)
                if this_rule is StepRule.DAMPED:
                    scale = 1.0
                    while not new_total < total:  # eq. (14), lambda halved from 1
                        scale *= 0.5
                        if scale < LAMBDA_MIN:
                            return outcome(Status.NO_DESCENT,
                                           f'no descent (lambda below {LAMBDA_MIN:.3g}, '
                                           f'max residual {worst:.3g} m)')
                        candidate = step(pose, columns, f, scale)
                        new_worst, new_total = residual(candidate, measured, spare)
                elif not new_total < _INF:
                    return outcome(Status.NO_DESCENT,
                                   'the iteration diverged (non-finite residual)')
                n_global += 1
                after_global = True
            else:
                candidate = step(pose, columns, f)  # eq. (16)
                if first_simplified:
                    first_simplified = False
                    linear = candidate
                    if offset is not None:
                        candidate = [c + o for c, o in zip(candidate, offset)]
                new_worst, new_total = residual(candidate, measured, spare)
                n_simplified += 1
                after_global = False
                if not new_total < total:  # the monitor, eq. (18)
                    # Renew C at P_k and step again; if C was J+(P_k) already, damp instead.
                    if c_at_pose:
                        force_damped = True
                    else:
                        columns = None
                    continue
                if new_total > renew_total * total and not c_at_pose:
                    columns = None  # C has gone stale: renew it at the new pose if needed
            pose = candidate
            f, spare = spare, f
            worst, total = new_worst, new_total
            c_at_pose = False


class Method(str, enum.Enum):
    """Solver methods; all share :meth:`_Engine.iterate`."""

    DEVIATION_DRIVEN = 'deviation_driven'  # Section III: GNRMD, then simplified Newton
    NEWTON = 'newton'                      # eq. (10) from the start pose
    GNRMD = 'gnrmd'                        # eq. (11)-(15) to the tolerance
    THIRD_ORDER = 'third_order'            # two-step Newton, one Jacobian per iteration


_RULES = {
    Method.DEVIATION_DRIVEN: StepRule.DAMPED,
    Method.NEWTON: StepRule.NEWTON,
    Method.GNRMD: StepRule.DAMPED,
    Method.THIRD_ORDER: StepRule.TWO_STEP,
}

InitialGuess = Callable[[Tuple[float, ...]], Optional[Sequence[float]]]


class FKSolver:
    """
    Forward kinematics for a stream of measurements, one :meth:`solve` per cycle.

    The deviation-driven method carries P_pre and C from cycle to cycle (eqs. 21-22): when
    max |f(P_pre) - L_M| < threshold it goes straight to simplified Newton with the carried C,
    else GNRMD from P_pre. With ``predictor`` (our addition) the first simplified step also
    adds the correction the previous cycle needed beyond its first step; every result is still
    checked against the tolerance, so the predictor changes the iteration count, never the
    answer's accuracy.

    A cold start (first cycle, after :meth:`reset` or any failure) starts from
    ``initial_guess(L_M)`` when one is set and returns a pose, else from the workspace centre;
    a failed warm attempt falls back to a cold start in the same cycle, and a failed network
    guess to the centre, within the same ``max_iterations`` budget. A converged pose outside
    the workspace bounds is another assembly mode: status ``outside_workspace``.

    :param geometry: the platform.
    :param method: :class:`Method`.
    :param threshold_m: epsilon_max of eq. (15), m; only the deviation-driven method uses it.
    :param tolerance_m: epsilon_min of eq. (19), m.
    :param max_iterations: N of eq. (20), steps per cycle.
    :param warm_start: start each cycle from the previous solution (False: every cycle is a
        cold start, as the paper's GNRMD comparisons from a fixed pose).
    :param predictor: see above (deviation-driven only).
    :param start_pose: the cold-start pose instead of the workspace centre.
    :param initial_guess: callable L_M -> pose or None (the network, Section III.A).
    :param renew_ratio: renew C when a simplified step shrinks ||F|| by less than this factor
        (1: the paper's monitor alone).
    :param c_at_handover: in warm cycles, compute C = J+(P_eps) when GNRMD hands over (eq. 17,
        the paper); by default a warm cycle keeps the J+ of its GNRMD step from P_pre, one
        factorization less (P_eps is one small step away; the monitor still guards). Cold
        starts always follow eq. (17): their last GNRMD step can be long.
    :raises ValueError: naming the argument.
    """

    def __init__(self, geometry: Geometry, method: Method = Method.DEVIATION_DRIVEN,
                 threshold_m: float = 1e-4, tolerance_m: float = 1e-8,
                 max_iterations: int = 10, warm_start: bool = True, predictor: bool = True,
                 start_pose: Optional[Sequence[float]] = None,
                 initial_guess: Optional[InitialGuess] = None,
                 renew_ratio: float = RENEW_RATIO, c_at_handover: bool = False) -> None:
        try:
            self.method = Method(method)
        except ValueError as exc:
            raise ValueError(f'method: one of {[m.value for m in Method]}, '
                             f'got {method!r}') from exc
        self.geometry = geometry
        self._engine = _Engine(geometry)
        self._rule = _RULES[self.method]
        self._home = tuple(float(v) for v in geometry.home_lengths)
        self.threshold_m = threshold_m
        self.tolerance_m = tolerance_m
        self.max_iterations = max_iterations
        self.warm_start = bool(warm_start)
        self.predictor = bool(predictor) and self.method is Method.DEVIATION_DRIVEN
        if start_pose is None:
            start_pose = geometry.workspace_centre
        start = np.asarray(start_pose, dtype=float)
        if start.shape != (6,) or not np.all(np.isfinite(start)):
            raise ValueError(f'start_pose: expected 6 finite values, got {start_pose!r}')
        self._start = tuple(start.tolist())
        self.initial_guess = initial_guess
        self.renew_ratio = _check_positive('renew_ratio', renew_ratio)
        self.c_at_handover = bool(c_at_handover)
        self.reset()

    # Settable at run time (the node's parameters); validated here so every caller is.
    @property
    def threshold_m(self) -> float:
        """epsilon_max, m: GNRMD until max |F| < this, eq. (15)."""
        return self._threshold

    @threshold_m.setter
    def threshold_m(self, value: float) -> None:
        self._threshold = _check_positive('threshold_m', value)

    @property
    def tolerance_m(self) -> float:
        """epsilon_min, m: converged when max |F| < this, eq. (19)."""
        return self._tolerance

    @tolerance_m.setter
    def tolerance_m(self, value: float) -> None:
        self._tolerance = _check_positive('tolerance_m', value)

    @property
    def max_iterations(self) -> int:
        """N, steps per cycle, eq. (20)."""
        return self._max_iterations

    @max_iterations.setter
    def max_iterations(self, value: int) -> None:
        self._max_iterations = _check_iterations(value)

    @property
    def previous_pose(self) -> Optional[Tuple[float, ...]]:
        """P_pre, or None before the first success / after a failure."""
        return self._pose

    @property
    def columns(self) -> Optional[Columns]:
        """Return the carried C (n columns of 6), or None."""
        return self._columns

    def reset(self) -> None:
        """Forget P_pre and C: the next solve is a cold start."""
        self._pose: Optional[Tuple[float, ...]] = None
        self._model: Optional[List[float]] = None  # f(P_pre): the displacements at P_pre
        self._columns: Optional[Columns] = None
        self._condition = math.nan
        self._offset: Optional[List[float]] = None

    def _threshold_for_rule(self) -> float:
        # Only the deviation-driven method hands over to simplified Newton.
        return self._threshold if self.method is Method.DEVIATION_DRIVEN else 0.0

    def _invalid(self, message: str) -> FKResult:
        self.reset()
        return FKResult(self._start, Status.INVALID_INPUT, 0, 0, 0, _INF, 0, True, '',
                        math.nan, message)

    def solve(self, displacements: Sequence[float]) -> FKResult:
        """
        Solve one cycle from the measured displacements L_iM (m, leg order of geometry).

        :param displacements: n actuator displacements, m (eq. 3's L_i).
        :return: the result; on any failure P_pre and C are dropped (next cycle is cold).
        """
        n = self._engine.n_legs
        try:
            measured = tuple(map(float, displacements))
        except (TypeError, ValueError):
            return self._invalid('displacements: expected numbers')
        if len(measured) != n:
            return self._invalid(f'displacements: expected {n} values, got {len(measured)}')
        model = self._model
        if model is None:
            problem = self._check(measured)
            if problem:
                return self._invalid(problem)
        else:
            # eq. (21): the deviation of the carried model f(P_pre) from the measurement, and
            # the input checks, in one pass (this is the per-cycle path).
            f = []
            worst = 0.0
            total = 0.0
            for m, l, h in zip(model, measured, self._home):
                if not l + h > 0.0:  # NaN, or a leg length L0 + L <= 0
                    return self._invalid(self._check(measured))
                v = m - l
                f.append(v)
                total += v * v
                if v < 0.0:
                    v = -v
                if v > worst:
                    worst = v
            if not total < _INF:  # an infinite value, or squares that overflow
                return self._invalid(self._check(measured)
                                     or 'displacements: a value too large to solve')
        budget = self._max_iterations
        tolerance = self._tolerance
        threshold = self._threshold_for_rule()
        engine = self._engine
        used_global = used_simplified = used_factorizations = 0
        failure = None
        if model is not None:
            offset = self._offset if self.predictor and worst < threshold else None  # (22)
            out = engine.iterate(list(self._pose), measured, f, worst, total, self._columns,
                                 self._condition, threshold, tolerance, budget, self._rule,
                                 offset, self.renew_ratio, self.c_at_handover)
            if out.status is Status.CONVERGED and self.geometry.in_workspace(out.pose):
                pose = self._keep(out, measured)
                if self.predictor and out.linear is not None and not out.n_factorizations:
                    # What this cycle needed beyond its first step, for the next first step.
                    self._offset = [p - q for p, q in zip(pose, out.linear)]
                return FKResult(pose, Status.CONVERGED, out.n_global + out.n_simplified,
                                out.n_global, out.n_simplified, out.worst, out.n_factorizations,
                                False, 'previous', out.condition, '')
            failure = out
            used_global = out.n_global
            used_simplified = out.n_simplified
            used_factorizations = out.n_factorizations
        return self._cold(measured, failure, used_global, used_simplified,
                          used_factorizations)

    def _check(self, measured: Tuple[float, ...]) -> str:
        """Return what is wrong with displacements of the right count, '' if nothing."""
        if not math.isfinite(sum(measured)):
            return 'displacements: NaN or infinite value'
        if min(map(float.__add__, measured, self._home)) <= 0.0:
            return 'displacements: a leg length L0 + L <= 0 m'
        return ''

    def _keep(self, out: _Outcome, measured: Tuple[float, ...]) -> Tuple[float, ...]:
        """Carry the solution into the next cycle (warm start); return the pose as a tuple."""
        pose = tuple(out.pose)
        if not self.warm_start:
            return pose
        self._pose = pose
        self._model = [m + v for m, v in zip(measured, out.f)]
        self._columns = out.columns
        self._condition = out.condition
        if out.n_factorizations or out.n_global:
            self._offset = None
        return pose

    def _cold(self, measured: Tuple[float, ...], failure: Optional[_Outcome],
              used_global: int, used_simplified: int, used_factorizations: int) -> FKResult:
        self.reset()
        guesses = []
        if self.initial_guess is not None:
            guess = self.initial_guess(measured)
            if guess is not None:
                guesses.append(('network', guess))
        guesses.append(('centre', self._start))
        engine = self._engine
        last = failure
        source = 'previous'
        for source, guess in guesses:
            budget = self._max_iterations - used_global - used_simplified
            if budget <= 0:
                break
            pose = [float(v) for v in guess]
            f, worst, total = engine.evaluate(pose, measured)
            out = engine.iterate(pose, measured, f, worst, total, None, math.nan,
                                 self._threshold_for_rule(), self._tolerance, budget,
                                 self._rule, None, self.renew_ratio, True)
            used_global += out.n_global
            used_simplified += out.n_simplified
            used_factorizations += out.n_factorizations
            last = out
            if out.status is Status.CONVERGED:
                if self.geometry.in_workspace(out.pose):
                    self._keep(out, measured)
                    return FKResult(tuple(out.pose), Status.CONVERGED,
                                    used_global + used_simplified, used_global,
                                    used_simplified, out.worst, used_factorizations, True,
                                    source, out.condition, '')
                last = out._replace(status=Status.OUTSIDE_WORKSPACE,
                                    message='converged outside the workspace bounds '
                                    '(another assembly mode)')
        return FKResult(tuple(last.pose), last.status, used_global + used_simplified,
                        used_global, used_simplified, last.worst, used_factorizations, True,
                        source, last.condition, last.message)


def solve_once(geometry: Geometry, displacements: Sequence[float],
               start_pose: Optional[Sequence[float]] = None,
               method: Method = Method.DEVIATION_DRIVEN, **options) -> FKResult:
    """
    One cold solve from ``start_pose`` (default: the workspace centre).

    :param options: as :class:`FKSolver` (threshold_m, tolerance_m, max_iterations).
    """
    solver = FKSolver(geometry, method=method, warm_start=False, start_pose=start_pose,
                      **options)
    return solver.solve(displacements)
