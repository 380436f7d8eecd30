"""The provenance record written beside every artefact: what made it and where.

Rule, key, parameters, seeds, code fingerprints, git commit, package versions, input and
output checksums, wall time, and the host with its CPU (and, for jobs that used torch, the
kernel branch torch took); docs/store.md lists the fields.
"""

from __future__ import annotations

import getpass
import importlib.metadata as metadata
import json
import os
import platform
import socket
import subprocess
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from .codeprint import code_fingerprint
from .io import write_json
from .store import canonical_json, sha256_file

#: Packages whose versions every provenance record lists.
PROVENANCE_PACKAGES = (
    "swarmcore",
    "numpy",
    "numba",
    "pandas",
    "scipy",
    "torch",
    "matplotlib",
    "seaborn",
    "snakemake",
    "jsonschema",
    "PyYAML",
    "papermill",
)


def package_versions(names: Iterable[str] = PROVENANCE_PACKAGES) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for n in names:
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            out[n] = None
    return out


def git_state(cwd: str | os.PathLike = ".") -> dict[str, Any]:
    """``{"commit": sha or None, "dirty": bool or None}``; no git or no repository is fine."""

    def git(*args: str) -> str | None:
        try:
            r = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=20)
        except (OSError, subprocess.SubprocessError):
            return None
        return r.stdout.strip() if r.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {"commit": commit, "dirty": None if status is None else bool(status)}


def _checksums(paths: Iterable[str | os.PathLike]) -> dict[str, str]:
    return {str(p): sha256_file(p) for p in sorted(map(str, paths)) if Path(p).is_file()}


def provenance_record(
    *,
    rule: str,
    key: str,
    params: Mapping[str, Any],
    seeds: Mapping[str, Any],
    code: str,
    inputs: Iterable[str | os.PathLike],
    outputs: Iterable[str | os.PathLike],
    started: datetime,
    wall_seconds: float,
    threads: int | None = None,
    cwd: str | os.PathLike = ".",
) -> dict[str, Any]:
    """Everything a reviewer needs to see where an artefact comes from (docs/design.md §7)."""
    try:
        user = getpass.getuser()
    except (KeyError, OSError):  # pragma: no cover - no passwd entry in some containers
        user = None
    return {
        "rule": rule,
        "key": key,
        "params": json.loads(canonical_json(params)),
        "seeds": json.loads(canonical_json(seeds)),
        "code": {"stage_fingerprint": code, "swarmcore_fingerprint": code_fingerprint()},
        "git": git_state(cwd),
        "packages": package_versions(),
        "python": platform.python_version(),
        "inputs": _checksums(inputs),
        "outputs": _checksums(outputs),
        "started_utc": started.astimezone(UTC).isoformat(timespec="seconds"),
        "wall_seconds": round(wall_seconds, 3),
        "threads": threads,
        "host": {
            "name": socket.gethostname(),
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "cpu": cpu_model(),
            "user": user,
            **_torch_cpu(),
        },
    }


def cpu_model(cpuinfo: str | os.PathLike = "/proc/cpuinfo") -> str | None:
    """The processor's model name (Linux's /proc/cpuinfo; else ``platform.processor()``)."""
    try:
        with open(cpuinfo) as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def _torch_cpu() -> dict[str, Any]:
    """Which kernel branches torch took (:func:`swarmcore.branches.state`), where the job used
    torch: a network trained, or a learned cell run, on another branch gives other episodes.
    Read only if the job has imported torch, so that the other jobs do not pay its import."""
    from .branches import state

    return state()


def write_provenance(path: str | os.PathLike, **record: Any) -> Path:
    """Write :func:`provenance_record` (same keywords) to ``path`` atomically."""
    return write_json(path, provenance_record(**record))


def now() -> datetime:
    return datetime.now(UTC)


def resume_note(outputs: Iterable[str | os.PathLike]) -> str | None:
    """A line for the job's log when its folder holds a checkpoint of an earlier, interrupted
    run of the same artefact: which file, how large, when it was written, and for an
    evolution or a DAgger run how far it had got. None when the job starts afresh.

    A killed job leaves ``checkpoint.*`` files: a training ``checkpoint.pt``, an evolution
    ``checkpoint.json``, a DAgger run its state ``checkpoint.json`` (named first, in sorted
    order) and its rounds' ``checkpoint.<part>`` files; atomic writes' temporary files start
    with a dot and are not among them."""
    folders = sorted({Path(o).parent for o in outputs})
    for folder in folders:
        for ck in sorted(folder.glob("checkpoint.*")):
            if not ck.is_file():
                continue
            st = ck.stat()
            when = datetime.fromtimestamp(st.st_mtime, UTC).isoformat(timespec="seconds")
            extra = ""
            if ck.suffix == ".json":  # an evolution's state: say how far it had got
                try:
                    doc = json.loads(ck.read_text())
                except (OSError, ValueError):
                    doc = None
                if isinstance(doc, dict) and "generation" in doc:
                    extra = f", at generation {doc['generation']}"
                elif isinstance(doc, dict) and isinstance(doc.get("history"), list):
                    extra = f", {len(doc['history'])} generations recorded"
                elif isinstance(doc, dict) and "rounds_done" in doc:  # a DAgger run's
                    extra = f", {doc['rounds_done']} DAgger rounds done"
            return f"resuming from {ck} ({st.st_size} bytes, written {when}{extra})"
    return None
