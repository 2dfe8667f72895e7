# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
# cython: cdivision=True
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
FKSolver.solve's compiled face: one cycle from Python, answered with its FKResult.

A typed-memoryview argument costs a sizeable share of a warm cycle per call, and a result
object built in Python more than the warm cycle itself, so :class:`CompiledSolver` holds the
solver's arrays (checked once, when it is made), reads the inputs through the buffer
protocol and builds the FKResult of a converged cycle, warm or cold, in C. Anything else
goes back to the solver in Python.
"""

from cpython.buffer cimport PyBUF_C_CONTIGUOUS, PyBUF_FORMAT, PyBuffer_Release, PyObject_GetBuffer
from cpython.ref cimport Py_INCREF
from cpython.tuple cimport PyTuple_SET_ITEM
from libc.stdint cimport int64_t
from libc.string cimport memcpy, strcmp

from ._cold_start cimport cold_cycle, cold_tuple, ColdOut, CycleOut, NOT_RUN, solve_cycle
from ._kernel cimport (BRANCH_JUMP, CONDITION, CONVERGED, F, HIGH, in_bounds, INPUT_JUMP,
                       iterate, KernelOut, LOW, MEASURED, out_tuple, POSE, pseudoinverse,
                       residual, SCRATCH, STATE, take_step)
from ._kernel cimport BUDGET, THRESHOLD, TOLERANCE

cdef extern from *:
    """
    static PyObject *stewart_type_alloc(PyObject *type, Py_ssize_t items) {
        return ((PyTypeObject *)type)->tp_alloc((PyTypeObject *)type, items);
    }
    """
    object type_alloc "stewart_type_alloc" (object type, Py_ssize_t items)

from .results import Jump, StartSource

cdef tuple SOURCE_NAMES = (StartSource.NETWORK, StartSource.CENTRE)  # cold_start.SOURCES
cdef object PREVIOUS = StartSource.PREVIOUS
cdef object NO_JUMP = Jump.NONE
cdef object INPUT = Jump.INPUT
cdef object BRANCH = Jump.BRANCH


cdef class CompiledSolver:
    """
    The cycles of one FKSolver on its arrays (a ``kernel.KernelArrays``).

    :param result_type: the class of the results (``FKResult``), built from a tuple in its
        field order; ``converged``: its status of a converged cycle.
    :param finish: (values, answer) -> the result of a cycle not converged here: ``answer``
        is None for values :meth:`solve` does not take as they are, else what
        :meth:`solve_own` answered.
    """

    cdef readonly object arrays
    cdef double[:, ::1] legs
    cdef double[:, ::1] vectors
    cdef double[::1] settings
    cdef double[::1] values
    cdef int64_t[::1] order
    cdef double[:, ::1] cols
    cdef double[:, ::1] jac
    cdef double[:, ::1] work
    cdef const double[::1] net
    cdef const double[::1] start
    cdef bint cold_here
    cdef bint warm_start
    cdef object result_type
    cdef object converged
    cdef public object finish

    def __init__(self, arrays, result_type, converged, finish=None):
        self.arrays = arrays
        self.finish = finish
        (self.legs, self.vectors, self.settings, self.values, self.order, self.cols,
         self.jac, self.work) = arrays
        self.result_type = result_type
        self.converged = converged
        self.cold_here = False

    def set_cold(self, net, start, bint warm_start):
        """
        Set the cold start: ``net`` the packed network (empty: none), or None (a guess called
        from Python: every cold start goes back to the solver); ``start`` the centre.
        """
        self.cold_here = net is not None
        self.start = start
        self.net = net if net is not None else start[:0]
        self.warm_start = warm_start

    cdef bint take(self, object values) except -1:
        """Copy ``values`` (float64, C-contiguous, n of them) into the input buffer."""
        cdef Py_buffer view
        cdef bint ok
        cdef const char* kind
        try:
            PyObject_GetBuffer(values, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)
        except (BufferError, TypeError, ValueError):
            return False
        kind = view.format
        ok = (view.ndim == 1 and view.itemsize == 8 and view.shape[0] == self.values.shape[0]
              and kind != NULL and (strcmp(kind, 'd') == 0 or strcmp(kind, '=d') == 0
                                    or strcmp(kind, '@d') == 0))  # native doubles
        if ok:
            memcpy(&self.values[0], view.buf, 8 * self.values.shape[0])
        PyBuffer_Release(&view)
        return ok

    def solve(self, values):
        """Solve one cycle from ``values``; return its FKResult (``finish`` makes the rest)."""
        if not self.take(values):
            return self.finish(values, None)
        got = self.cycle()
        if type(got) is self.result_type:
            return got
        return self.finish(values, got)

    def solve_own(self):
        """
        Solve one cycle from the input buffer: the warm cycle, then the cold start after it.

        :return: the FKResult of a converged cycle; otherwise (the warm cycle's result
            tuple, the cold start's tuple or None when it did not run here).
        """
        return self.cycle()

    cdef object cycle(self):
        # With the GIL: releasing and taking it back costs more than a short call can gain.
        cdef CycleOut cycle = solve_cycle(
            self.legs, self.vectors, self.settings, self.values, self.order, self.net,
            self.start, self.cols, self.jac, self.work, self.cold_here, self.warm_start)
        cdef KernelOut warm = cycle.warm
        cdef ColdOut cold = cycle.cold
        if warm.code == CONVERGED:
            return self.result(warm.gnrmd_iterations, warm.simplified_iterations,
                               warm.factorizations, warm.worst, warm.condition, False,
                               PREVIOUS, NO_JUMP)
        if cold.code == NOT_RUN:  # bad input, or a guess that runs in Python
            return out_tuple(warm), None
        if cold.code != CONVERGED:
            return out_tuple(warm), cold_tuple(cold)
        return self.result(cold.gnrmd_iterations, cold.simplified_iterations,
                           cold.factorizations, cold.worst, self.vectors[STATE, CONDITION],
                           True, SOURCE_NAMES[cold.source],
                           INPUT if warm.code == INPUT_JUMP else
                           BRANCH if warm.code == BRANCH_JUMP else NO_JUMP)

    def cold_start(self, const double[::1] given, int64_t gnrmd_iterations,
                   int64_t simplified_iterations, int64_t factorizations):
        """
        The cold start from the inputs in place (L_M set), after the work already spent.

        ``given``: the guess a guess called from Python made (6 values), else empty: the
        centre only. Returns the cold start's tuple (ColdOut's fields).
        """
        return cold_tuple(cold_cycle(
            self.legs, self.vectors, self.settings, given[:0], given, self.start, self.cols,
            self.jac, self.work, self.settings[THRESHOLD], self.settings[TOLERANCE],
            <int64_t>self.settings[BUDGET], gnrmd_iterations, simplified_iterations,
            factorizations, self.warm_start))

    # -- the engine's steps from Python, on the held arrays (the Python cold start, tuning) --

    def evaluate(self):
        """F at the pose into its row; return (max |F|, ||F||^2) (eqs. 3-4)."""
        cdef Py_ssize_t w = self.vectors.shape[1]
        cdef double* v = &self.vectors[0, 0]
        cdef double total
        cdef double worst = residual(&self.legs[0, 0], self.legs.shape[0], v + POSE * w,
                                     v + MEASURED * w, v + F * w, &total)
        return worst, total

    def pseudoinverse(self):
        """C = J+(pose) into ``cols`` (eq. 10); return cond(J)."""
        cdef Py_ssize_t w = self.vectors.shape[1]
        return pseudoinverse(&self.legs[0, 0], self.legs.shape[0], &self.vectors[0, 0] + POSE * w,
                             &self.jac[0, 0], &self.cols[0, 0], &self.work[0, 0])

    def trial_step(self):
        """
        One simplified step's work, not taken: P - C F (eq. 16) and F there, in scratch rows.

        What a step costs (tuning.calibrate times it); the pose and F stay as they are.
        """
        cdef Py_ssize_t w = self.vectors.shape[1], n = self.legs.shape[0]
        cdef double* v = &self.vectors[0, 0]
        cdef double* candidate = v + SCRATCH * w
        cdef double total
        take_step(v + POSE * w, &self.cols[0, 0], n, v + F * w, 1.0, candidate)
        residual(&self.legs[0, 0], n, candidate, v + MEASURED * w, v + (SCRATCH + 2) * w,
                 &total)

    def in_workspace(self):
        """Whether the pose lies within the bounds (the LOW and HIGH rows)."""
        cdef Py_ssize_t w = self.vectors.shape[1]
        cdef double* v = &self.vectors[0, 0]
        return in_bounds(v + POSE * w, v + LOW * w, v + HIGH * w)

    def iterate(self, double worst, double total, double threshold, double tolerance,
                int64_t budget, int64_t rule, double renew_ratio, bint c_at_handover):
        """The iteration loop from the pose (F in its row); its result tuple (KernelResult)."""
        cdef Py_ssize_t w = self.vectors.shape[1]
        cdef double* v = &self.vectors[0, 0]
        return out_tuple(iterate(
            &self.legs[0, 0], self.legs.shape[0], v + POSE * w, v + MEASURED * w, v + F * w,
            worst, total, &self.cols[0, 0], v + STATE * w, threshold, tolerance, budget, rule,
            renew_ratio, c_at_handover, &self.jac[0, 0], &self.work[0, 0], v + SCRATCH * w, w))

    cdef object result(self, int64_t gnrmd, int64_t simplified, int64_t factorizations,
                       double worst, double condition, bint cold_start, object guess, object jump):
        """The FKResult of a converged cycle, in its field order."""
        cdef double[:, ::1] v = self.vectors
        pose = (v[POSE, 0], v[POSE, 1], v[POSE, 2], v[POSE, 3], v[POSE, 4], v[POSE, 5])
        # What tuple.__new__(FKResult, fields) does, without the call through Python: the
        # NamedTuple's own tuple, handed its fields in FKResult's order.
        result = type_alloc(self.result_type, 13)
        put(result, 0, pose)
        put(result, 1, self.converged)
        put(result, 2, gnrmd + simplified)
        put(result, 3, gnrmd)
        put(result, 4, simplified)
        put(result, 5, worst)
        put(result, 6, factorizations)
        put(result, 7, cold_start)
        put(result, 8, guess)
        put(result, 9, condition)
        put(result, 10, '')
        put(result, 11, jump)
        put(result, 12, '')
        return result


cdef inline void put(object result, Py_ssize_t k, object item):
    Py_INCREF(item)  # PyTuple_SET_ITEM steals the reference
    PyTuple_SET_ITEM(result, k, item)
