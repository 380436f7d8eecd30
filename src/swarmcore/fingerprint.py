"""A fingerprint of swarmcore's own source code.

It keys numba's on-disk cache (numba checks only the timestamp of the file a cached function
lives in, not of the kernels it inlines from other modules, so a stale kernel could survive an
edit) and it enters the hash of every workflow artefact (DESIGN.md §7), so that editing the
simulator reruns the simulations.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


@cache
def code_fingerprint(package_dir: Path = PACKAGE_DIR) -> str:
    """SHA-256 over the relative paths and bytes of every ``.py`` file of the package."""
    h = hashlib.sha256()
    for path in sorted(package_dir.rglob("*.py")):
        h.update(path.relative_to(package_dir).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()
