"""Fingerprints of swarmcore's own source code.

:func:`kernel_fingerprint` keys numba's on-disk cache (numba checks only the timestamp of the
file a cached function lives in, not of the kernels it inlines from other modules, so a stale
kernel could survive an edit). :func:`code_fingerprint` covers the whole package and goes into
provenance records; the workflow's rerun keys use the finer AST fingerprint of
:mod:`swarmcore.store`.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def _digest(paths: list[Path], package_dir: Path) -> str:
    h = hashlib.sha256()
    for path in paths:
        h.update(path.relative_to(package_dir).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


@cache
def code_fingerprint(package_dir: Path = PACKAGE_DIR) -> str:
    """SHA-256 over the relative paths and bytes of every ``.py`` file of the package."""
    return _digest(sorted(package_dir.rglob("*.py")), package_dir)


@cache
def kernel_fingerprint(package_dir: Path = PACKAGE_DIR) -> str:
    """SHA-256 over the modules that hold numba kernels (those that import numba).

    Keys numba's on-disk cache: an edit to a plot or to the workflow store does not force
    the kernels to recompile, an edit to any kernel module recompiles them all.
    """
    paths = [p for p in sorted(package_dir.rglob("*.py")) if "import numba" in p.read_text()]
    return _digest(paths, package_dir)
