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


def _compiled(dispatcher) -> bool:  # noqa: ANN001 - a numba dispatcher
    """Whether numba would load one of ``dispatcher``'s compilations from disk on this machine.

    numba keys an entry of a kernel's index by its signature, the machine's code generator and
    the function's bytecode; an entry whose key numba would compute again is one it loads.
    """
    cache = dispatcher._cache
    codegen = dispatcher.targetctx.codegen()
    return any(cache._index_key(k[0], codegen) == k for k in cache._cache_file._load_index())


def kernels_compiled(strategy: object) -> bool:
    """Whether numba's on-disk cache holds the kernels an episode of ``strategy`` runs: the
    engine's (sensing and action) and those of the strategy's module, named in it or in a
    strategy module it imports whole (RPSO runs ``pso``'s).

    Decides the command line's notice before a first compilation. Where numba's cache cannot
    be read this way (another numba), the answer is True: a missing notice, not a false one.
    """
    import sys
    from types import ModuleType

    from numba.core.registry import CPUDispatcher

    from . import action, sensing

    module = sys.modules[type(strategy).__module__]
    spaces = [vars(module)] + [
        vars(v) for v in vars(module).values()
        if isinstance(v, ModuleType) and v.__name__.startswith(f"{__package__}.strategies.")
    ]  # fmt: skip
    kernels = [sensing.sense, action.act] + [
        v for space in spaces for v in space.values()
        # inlined kernels are compiled into their callers and have no cache entry of their own
        if isinstance(v, CPUDispatcher) and v.targetoptions.get("inline") != "always"
    ]  # fmt: skip
    try:
        return all(_compiled(k) for k in kernels)
    except (AttributeError, TypeError, IndexError):
        return True
