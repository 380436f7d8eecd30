"""Where numba keeps swarmcore's compiled kernels: one directory per version of the kernel code.

Two choices on top of numba's on-disk cache (``cache=True``):

* The directory is ``~/.cache/swarmcore/numba/<kernel fingerprint>`` (XDG_CACHE_HOME is
  honoured; NUMBA_CACHE_DIR wins). numba checks the source of the file a cached function
  lives in, not of the kernels it inlines from other modules, so a stale kernel could
  survive an edit; the fingerprint of every kernel module closes that gap.
* Inside it, a kernel's files are placed by the module's path *inside the package*
  (``swarmcore_strategies/...``), not by its absolute path as numba's own locator does. Two
  checkouts with the same kernel code (a copy of the repository, a fresh clone, the tests'
  temporary trees) then share one compilation instead of paying seconds per kernel each.
  This is safe because the directory is already keyed by the content of every kernel module
  and numba still checks the SHA-256 of the function's own file before loading.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numba
from numba.core.caching import UserProvidedCacheLocator

from .codeprint import PACKAGE_DIR, kernel_fingerprint


class PackageCacheLocator(UserProvidedCacheLocator):
    """numba's user-directory locator, keyed by a file's place in swarmcore, not its path."""

    @classmethod
    def from_function(cls, py_func, py_file):  # noqa: ANN001, ANN206 (numba's signature)
        if not Path(py_file).resolve().is_relative_to(PACKAGE_DIR):
            return None
        return super().from_function(py_func, py_file)

    @classmethod
    def get_suitable_cache_subpath(cls, py_file: str) -> str:
        inside = Path(py_file).resolve().parent.relative_to(PACKAGE_DIR)
        return "_".join(("swarmcore", *inside.parts))


#: numba's own locators follow ours, for kernels outside the package (none today).
LOCATORS = (
    f"{__name__}.PackageCacheLocator",
    "UserProvidedCacheLocator",
    "InTreeCacheLocator",
    "UserWideCacheLocator",
    "IPythonCacheLocator",
    "ZipCacheLocator",
)


def cache_dir() -> Path:
    """The directory of this version of the kernels (NUMBA_CACHE_DIR when it is set)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "swarmcore" / "numba" / kernel_fingerprint()[:16]


def configure() -> None:
    """Point numba at :func:`cache_dir` and :class:`PackageCacheLocator` (before any compile)."""
    numba.config.CACHE_DIR = str(cache_dir())
    if not os.environ.get("NUMBA_CACHE_LOCATOR_CLASSES"):
        numba.config.CACHE_LOCATOR_CLASSES = ",".join(LOCATORS)


def compile_lock_path() -> Path:
    base = Path(numba.config.CACHE_DIR or tempfile.gettempdir())
    base.mkdir(parents=True, exist_ok=True)
    return base / ".swarmcore-compile.lock"


@contextlib.contextmanager
def compile_lock() -> Iterator[None]:
    """Exclusive lock around numba compilation, shared by every process on this machine.

    numba's on-disk cache is not safe when several processes compile the same kernel at once
    (numba#4807): the first simulation job compiles and writes the cache under the lock, the
    others wait and then only load it.
    """
    with open(compile_lock_path(), "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)
