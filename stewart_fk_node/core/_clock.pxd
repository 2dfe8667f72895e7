# cython: language_level=3
"""Clocks for compiled code: time.monotonic_ns() and time.time_ns(), from libc."""

from libc.stdint cimport int64_t
from posix.time cimport clock_gettime, CLOCK_MONOTONIC, CLOCK_REALTIME, timespec


cdef inline int64_t monotonic_ns() noexcept nogil:
    """CLOCK_MONOTONIC in ns, the clock of ``time.monotonic_ns``."""
    cdef timespec spec
    clock_gettime(CLOCK_MONOTONIC, &spec)
    return <int64_t>spec.tv_sec * 1000000000 + spec.tv_nsec


cdef inline int64_t realtime_ns() noexcept nogil:
    """CLOCK_REALTIME in ns: ``time.time_ns``, and ROS time without /clock."""
    cdef timespec spec
    clock_gettime(CLOCK_REALTIME, &spec)
    return <int64_t>spec.tv_sec * 1000000000 + spec.tv_nsec
