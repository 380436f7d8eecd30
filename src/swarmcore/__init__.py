"""swarmcore: a numba-compiled simulator of the multi-target search problem in swarm robotics.

The world and metric of Li & Tan's "A Two-Stage Imitation Learning Framework for the
Multi-Target Search Problem in Swarm Robotics" (§3.2), its target strategy PFSMS, the
comparison strategies, and the learned networks. Start with :func:`simulate`.
"""

from __future__ import annotations

from . import branches, kernel_cache

branches.pin()  # before any module imports torch: its kernel branches are read then
kernel_cache.configure()

from .codeprint import code_fingerprint  # noqa: E402
from .engine import Result, simulate  # noqa: E402
from .errors import ParameterError  # noqa: E402
from .world import World  # noqa: E402

__version__ = "0.1.0"
__all__ = ["simulate", "Result", "World", "ParameterError", "code_fingerprint", "__version__"]
