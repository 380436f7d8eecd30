"""The strategies, by name: :data:`REGISTRY` and :func:`make`, the only place that turns a
name into an instance. Each strategy lives in a module of its own, beside its kernels, and
implements :class:`~swarmcore.strategies.base.Strategy`.

Add one by writing its module and listing its class here.
"""

from __future__ import annotations

from typing import Any

from ..errors import UnknownStrategyError
from .arpso import ARPSO
from .base import Strategy
from .iges import IGES
from .mlp import MLP
from .pfsms import PFSMS
from .rpso import RPSO
from .tfs import TFS

REGISTRY: dict[str, type[Strategy]] = {
    "pfsms": PFSMS,
    "rpso": RPSO,
    "arpso": ARPSO,
    "iges": IGES,
    "tfs": TFS,
    "mlp": MLP,
}


def names() -> list[str]:
    return sorted(REGISTRY)


def make(name: str, **params: Any) -> Strategy:
    try:
        cls = REGISTRY[name]
    except KeyError:
        raise UnknownStrategyError(
            f"strategy={name!r} is not known (allowed: {', '.join(names())})"
        ) from None
    return cls(params=params)


__all__ = ["REGISTRY", "make", "names"]
