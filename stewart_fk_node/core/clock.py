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
Clocks inside compiled code: ``time.monotonic_ns()`` and ``time.time_ns()``.

:func:`realtime_ns` is also the ROS clock without /clock.

A call to libc's ``clock_gettime`` by its symbol name (not a ctypes pointer), so that numba
still caches the machine code of its callers. POSIX only (Linux, macOS), as is the node.
"""

import time

from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic


def _clock_gettime(clock_id: int):
    """Return an intrinsic reading ``clock_gettime(clock_id)`` in ns."""
    @intrinsic
    def gettime_ns(typingctx):
        def codegen(context, builder, signature, args):
            i32 = ir.IntType(32)
            i64 = ir.IntType(64)
            timespec = ir.LiteralStructType([i64, i64])  # time_t tv_sec, long tv_nsec (LP64)
            function = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(i32, [i32, timespec.as_pointer()]),
                'clock_gettime')
            spec = cgutils.alloca_once(builder, timespec)
            builder.call(function, [ir.Constant(i32, clock_id), spec])
            zero = ir.Constant(i32, 0)
            sec = builder.load(builder.gep(spec, [zero, zero]))
            nsec = builder.load(builder.gep(spec, [zero, ir.Constant(i32, 1)]))
            return builder.add(builder.mul(sec, ir.Constant(i64, 1_000_000_000)), nsec)

        return types.int64(), codegen
    return gettime_ns


_monotonic = _clock_gettime(time.CLOCK_MONOTONIC)  # the clock of time.monotonic_ns()
_realtime = _clock_gettime(time.CLOCK_REALTIME)  # the clock of time.time_ns()


@njit(types.int64(), cache=True, nogil=True)
def monotonic_ns():
    """Return CLOCK_MONOTONIC in ns, the clock of ``time.monotonic_ns``."""
    return _monotonic()


@njit(types.int64(), cache=True, nogil=True)
def realtime_ns():
    """Return CLOCK_REALTIME in ns: ``time.time_ns``, and ROS time without /clock."""
    return _realtime()
