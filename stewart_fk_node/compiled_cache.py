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
Compiled code that stays in step with the sources it came from.

numba caches each compiled function beside its module (``__pycache__``) and keys the cache
on that module's file alone. A function that calls compiled code of another module (the
node's cycle calls the kernel, the writers, the text) keeps the callee's old machine code
when only the callee's file changed: after a ``git pull`` into an editable install, the
node would run yesterday's writers with no sign of it. So the package keeps a digest of
every module with compiled code; when it no longer matches, every cached kernel of the
package is dropped before anything compiles, and the next start compiles afresh (as after
an install). Standard library only: it runs when the package is first imported.
"""

from __future__ import annotations

import hashlib
import os
from typing import List

# The folders whose modules hold compiled (numba) functions.
COMPILED_ROOMS = ('core', 'cycle', 'wire')
STAMP = 'compiled-sources.sha256'


def sources_digest(package_dir: str) -> str:
    """Return the digest of the modules in :data:`COMPILED_ROOMS` (names and contents)."""
    digest = hashlib.sha256()
    for room in COMPILED_ROOMS:
        folder = os.path.join(package_dir, room)
        for name in sorted(os.listdir(folder)):
            if name.endswith('.py'):
                digest.update(f'{room}/{name}\0'.encode())
                with open(os.path.join(folder, name), 'rb') as handle:
                    digest.update(handle.read())
    return digest.hexdigest()


def cached_kernels(package_dir: str) -> List[str]:
    """Return the paths of numba's cache files of the package (index and data)."""
    found = []
    for room in COMPILED_ROOMS:
        cache = os.path.join(package_dir, room, '__pycache__')
        if os.path.isdir(cache):
            found += [os.path.join(cache, name) for name in sorted(os.listdir(cache))
                      if name.endswith(('.nbi', '.nbc'))]
    return found


def drop_stale_kernels(package_dir: str) -> bool:
    """
    Drop the package's cached kernels unless they were compiled from these very sources.

    :return: whether they were dropped. A read-only install changes nothing (numba then
        caches elsewhere, or not at all).
    """
    try:
        digest = sources_digest(package_dir)
    except OSError:
        return False
    stamp = os.path.join(package_dir, '__pycache__', STAMP)
    try:
        with open(stamp, encoding='ascii') as handle:
            if handle.read().strip() == digest:
                return False
    except OSError:
        pass
    try:
        for path in cached_kernels(package_dir):
            os.remove(path)
        os.makedirs(os.path.dirname(stamp), exist_ok=True)
        with open(stamp + f'.{os.getpid()}', 'w', encoding='ascii') as handle:
            handle.write(digest + '\n')
        os.replace(stamp + f'.{os.getpid()}', stamp)  # whole, for a process starting beside
    except OSError:
        return False
    return True
