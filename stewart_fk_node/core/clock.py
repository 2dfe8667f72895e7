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

:func:`realtime_ns` is also the ROS clock without /clock. The compiled callers read libc's
``clock_gettime`` (``_clock.pxd``); these are the same calls from Python. POSIX only
(Linux, macOS), as is the node.
"""

from ._clock import py_monotonic_ns as monotonic_ns, py_realtime_ns as realtime_ns

__all__ = ['monotonic_ns', 'realtime_ns']
