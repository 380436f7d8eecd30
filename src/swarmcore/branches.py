"""The kernel branches torch runs on the CPU, pinned so that the learned numbers are the same
on every x86-64 CPU with AVX2 (docs/reproducibility.md).

torch's float32 kernels come in branches by instruction set: ATen's elementwise and
reduction kernels (DEFAULT, AVX2, AVX-512) and MKL's matrix products (its code paths per
CPU). Their last bits differ, and the simulation turns a last bit into other episodes: RNS
simulated at 169.6 on the Intel Xeon (AVX-512) hosts and 163.8 on an AMD EPYC (AVX2) host,
from the same seeds. :func:`pin` makes every process that imports swarmcore take one branch
of each, whatever the CPU:

* ``ATEN_CPU_CAPABILITY=avx2``: ATen's AVX2 kernels, the same machine code on every CPU that
  has AVX2 (Intel since 2013, AMD since 2015);
* ``MKL_CBWR=AVX2,STRICT``: MKL's conditional numerical reproducibility, AVX2 branch, strict
  mode (results independent of the arrays' alignment). MKL documents this branch as the same
  on every Intel CPU with AVX2; on other CPUs it takes its automatic branch instead, which on
  the AMD EPYC (Zen 5) host we measured gives the AVX2 branch's bits (benchmarks/torch_branches.py).
  ``COMPATIBLE``, the one branch documented as the same on every vendor's CPU, made a
  training step 1.3-2.5x slower (docs/reproducibility.md §2); the cross-CPU test
  (tests/test_cross_cpu.py) is what tells whether AVX2 holds on a new kind of host;
* a fixed thread count per job (``TrainConfig.threads``, the ``mlp`` strategy's ``threads``),
  which MKL's reproducibility also assumes, recorded in each job's provenance.

Both variables are read when torch first runs a kernel, so :func:`pin` runs when swarmcore
is imported (before any of its modules imports torch). ``SWARMCORE_NATIVE_BRANCHES=1`` opts
out (torch's own choice: on an AVX-512 CPU faster, with other bits); :func:`state`, part of
every torch job's provenance, says which branches a job took.
"""

from __future__ import annotations

import ctypes
import logging
import os
import sys
from typing import Any

_log = logging.getLogger(__name__)

#: The pinned branches (environment variables read by torch's ATen and by MKL).
PINNED = {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2,STRICT"}
#: The branch torch reports when the pin holds.
PINNED_CAPABILITY = "AVX2"
#: Set to 1 to leave the branches to torch.
OPT_OUT = "SWARMCORE_NATIVE_BRANCHES"

# MKL's CBWR constants (mkl_cbwr.h): the branch codes that mkl_cbwr_get returns.
_MKL_BRANCHES = {
    1: "OFF", 2: "AUTO", 3: "COMPATIBLE", 4: "SSE2", 6: "SSSE3", 7: "SSE4_1", 8: "SSE4_2",
    9: "AVX", 10: "AVX2", 12: "AVX512", 14: "AVX512_E1",
}  # fmt: skip
_MKL_STRICT = 0x10000


def pinned() -> bool:
    """Whether this process pins the branches (not opted out)."""
    return os.environ.get(OPT_OUT, "") not in ("1", "true", "yes")


def pin() -> None:
    """Set :data:`PINNED` in this process's environment (inherited by its children), unless
    opted out. A value already set otherwise is replaced, and said so once."""
    if not pinned():
        return
    for name, value in PINNED.items():
        old = os.environ.get(name)
        if old is not None and old != value:
            _log.warning(
                "%s=%s replaced by the pinned %s (%s=1 keeps it)", name, old, value, OPT_OUT
            )
        os.environ[name] = value


def _mkl_branch() -> str | None:
    """The branch MKL runs in, as MKL reports it (torch's static MKL exports its service
    functions); None where it cannot be asked."""
    torch = sys.modules.get("torch")
    if torch is None:
        return None
    path = os.path.join(os.path.dirname(torch.__file__), "lib", "libtorch_cpu.so")
    try:
        get = ctypes.CDLL(path).mkl_serv_cbwr_get
    except (OSError, AttributeError):
        return None
    get.restype = ctypes.c_int
    code = int(get(ctypes.c_int(-1)))  # MKL_CBWR_ALL: the branch and the strict flag
    name = _MKL_BRANCHES.get(code & 0xFFFF, str(code & 0xFFFF))
    return name + (",STRICT" if code & _MKL_STRICT else "")


def state() -> dict[str, Any]:
    """What a torch job's provenance records of its branches: torch's ATen branch, MKL's
    branch as MKL reports it, the two variables, the thread count, and whether the pin holds
    (ATen took the pinned branch). Empty for a process that has not imported torch."""
    torch = sys.modules.get("torch")
    if torch is None:
        return {}
    capability = torch.backends.cpu.get_cpu_capability()
    return {
        "torch_cpu_capability": capability,
        "mkl_branch": _mkl_branch(),
        "MKL_CBWR": os.environ.get("MKL_CBWR"),
        "ATEN_CPU_CAPABILITY": os.environ.get("ATEN_CPU_CAPABILITY"),
        "torch_threads": torch.get_num_threads(),
        "branches_pinned": pinned() and capability == PINNED_CAPABILITY,
    }


def host_kind() -> str:
    """This CPU as our notes name it: model, family, widest vector extension
    ("AMD EPYC, family 26, AVX-512")."""
    try:
        info = open("/proc/cpuinfo").read()  # noqa: SIM115
    except OSError:
        return "unknown CPU"
    first = {}
    for line in info.splitlines():
        key, _, value = line.partition(":")
        first.setdefault(key.strip(), value.strip())
    flags = f" {first.get('flags', '')} "
    isa = "AVX-512" if " avx512f " in flags else "AVX2" if " avx2 " in flags else "no AVX2"
    return f"{first.get('model name', '?')}, family {first.get('cpu family', '?')}, {isa}"


def check(where: str) -> None:
    """Log a warning when this process should pin the branches but torch runs another one
    (torch ran a kernel before swarmcore was imported, or the CPU lacks AVX2): its learned
    numbers may then differ from the reference build's in the last bits and beyond."""
    s = state()
    if pinned() and s and not s["branches_pinned"]:
        _log.warning(
            "%s: torch runs its %s kernels, not the pinned %s (torch used before swarmcore was "
            "imported, or a CPU without AVX2): learned numbers may differ from other hosts'",
            where, s["torch_cpu_capability"], PINNED_CAPABILITY,
        )  # fmt: skip
