"""swarmcore: a numba-compiled simulator of the multi-target search problem in swarm robotics.

The world and metric of Li & Tan's "A Two-Stage Imitation Learning Framework for the
Multi-Target Search Problem in Swarm Robotics" (§3.2), its target strategy PFSMS, the
comparison strategies, and the learned networks. Start with :func:`simulate`.
"""

from __future__ import annotations

import os
from pathlib import Path

from .fingerprint import code_fingerprint, kernel_fingerprint


def _use_fingerprinted_numba_cache() -> None:
    # Numba's cache would not notice an edit to a kernel inlined from another module, so
    # compiled kernels are kept per version of the kernel modules. NUMBA_CACHE_DIR wins.
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    numba.config.CACHE_DIR = str(base / "swarmcore" / "numba" / kernel_fingerprint()[:16])


_use_fingerprinted_numba_cache()

from .engine import Result, simulate  # noqa: E402
from .world import ParameterError, World  # noqa: E402

__version__ = "0.1.0"
__all__ = ["simulate", "Result", "World", "ParameterError", "code_fingerprint", "__version__"]
