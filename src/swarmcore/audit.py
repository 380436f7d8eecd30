"""Checking a results tree against its provenance records, and tracing a published number
back to what made it.

Every stored artefact has a ``provenance.json`` beside it that lists the SHA-256 of each file
the job read and wrote (:mod:`swarmcore.provenance`), and every published copy under
``results/tables``, ``results/figures`` and ``results/report`` has its artefact's record
beside it. :func:`verify` recomputes those checksums: a stored file changed or truncated
after its job, or a published copy edited by hand, is reported; with ``repair`` it is deleted
together with everything downstream of it, so that the next ``snakemake`` run rebuilds them.
:func:`trace` follows one published file back through the records of every artefact it was
made from, to the config values, seeds, code fingerprints, package versions and source files
at the root, checking each link on the way.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .io import atomic_write, give_plain_mode
from .store import sha256_file

PROVENANCE = "provenance.json"
PUBLISHED = ("tables", "figures", "report")


def record_of_published(path: Path) -> Path:
    """The provenance copy beside a published file (``table4.csv`` ->
    ``table4.provenance.json``, ``table4.md`` -> ``table4.md.provenance.json``)."""
    name = path.name if path.suffix == ".md" else path.stem
    return path.with_name(f"{name}.provenance.json")


def _load(path: Path) -> dict[str, Any] | None:
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) and isinstance(doc.get("outputs"), dict) else None


@dataclass
class Finding:
    """One file that is not what its record says."""

    path: str
    problem: str
    record: str

    def __str__(self) -> str:
        return f"{self.path}: {self.problem} (record: {self.record})"


@dataclass
class Report:
    """What :func:`verify` checked and found."""

    artefacts: int = 0
    published: int = 0
    findings: list[Finding] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.findings


def _check_file(path: str, want: str, record: str, base: Path) -> Finding | None:
    f = base / path
    if not f.is_file():
        return Finding(path, "missing", record)
    got = sha256_file(f)
    if got != want:
        return Finding(path, f"sha256 {got[:12]}, recorded {want[:12]}", record)
    return None


def verify(results: str | os.PathLike = "results", *, repair: bool = False) -> Report:
    """Check every stored artefact's outputs and every published copy against the records.

    Paths in the records are relative to the workflow's directory, the parent of
    ``results``. With ``repair``, a bad stored artefact's folder, every artefact whose record
    lists one of its files as an input (transitively), and every published copy of them are
    removed; a published copy that differs from its stored file is removed with its record.
    """
    results = Path(results)
    base = results.parent
    rep = Report()
    records: dict[Path, dict[str, Any]] = {}
    for prov in sorted((results / "store").glob(f"*/*/{PROVENANCE}")):
        doc = _load(prov)
        rec = os.path.relpath(prov, base)
        rep.artefacts += 1
        if doc is None:
            rep.findings.append(Finding(rec, "not a readable provenance record", rec))
            continue
        records[prov.parent] = doc
        for path, want in sorted(doc["outputs"].items()):
            bad = _check_file(path, want, rec, base)
            if bad is not None:
                rep.findings.append(bad)
    bad_folders = {(base / f.path).parent for f in rep.findings}
    for sub in PUBLISHED:
        for prov in sorted((results / sub).glob("*.provenance.json")):
            doc = _load(prov)
            rec = os.path.relpath(prov, base)
            copies = [
                p for p in prov.parent.iterdir()
                if not p.name.endswith(".provenance.json") and record_of_published(p) == prov
            ]  # fmt: skip
            if doc is None:
                rep.findings.append(Finding(rec, "not a readable provenance record", rec))
                continue
            stored = set(doc["outputs"].values())
            for copy in sorted(copies):
                rep.published += 1
                got = sha256_file(copy)
                if got not in stored:
                    rep.findings.append(
                        Finding(
                            os.path.relpath(copy, base),
                            "differs from the stored file it is a copy of "
                            f"({', '.join(sorted(doc['outputs']))})",
                            rec,
                        )
                    )
    if repair and rep.findings:
        rep.removed = _repair(rep, base, records, bad_folders)
    return rep


def _repair(
    rep: Report, base: Path, records: dict[Path, dict[str, Any]], bad: set[Path]
) -> list[str]:
    """Remove what the findings name and everything made from it, so that it is rebuilt."""
    bad = {f for f in bad if f.parent.parent.name == "store"}
    grew = True
    while grew:  # every artefact that read a file of a bad one is bad too
        grew = False
        for folder, doc in records.items():
            if folder in bad:
                continue
            if any((base / p).parent in bad for p in doc.get("inputs", {})):
                bad.add(folder)
                grew = True
    removed = []
    bad_files = {os.path.relpath(f, base) for f in bad}
    for sub in PUBLISHED:
        for prov in sorted((base / "results" / sub).glob("*.provenance.json")):
            doc = _load(prov) or {"outputs": {}}
            from_bad = any(os.path.dirname(p) in bad_files for p in doc["outputs"])
            edited = any(
                os.path.relpath(record_of_published(base / f.path), base)
                == os.path.relpath(prov, base)
                for f in rep.findings
                if f.path.startswith(f"results/{sub}/")
            )
            if from_bad or edited:
                for p in sorted(prov.parent.iterdir()):
                    if record_of_published(p) == prov or p == prov:
                        p.unlink()
                        removed.append(os.path.relpath(p, base))
    for folder in sorted(bad):
        shutil.rmtree(folder, ignore_errors=True)
        removed.append(os.path.relpath(folder, base) + "/")
    return removed


# -- tracing ----------------------------------------------------------------------------------


def _folder_of(path: str, base: Path) -> Path | None:
    p = (base / path).parent
    return p if (p / PROVENANCE).is_file() and p.parent.parent.name == "store" else None


def trace(path: str | os.PathLike, results: str | os.PathLike = "results") -> dict[str, Any]:
    """The chain behind a published (or stored) file, as nested dicts: per artefact its rule,
    key, parameters, seeds, code fingerprints, packages, git commit and host, and per input
    the file, its checksum as read, whether the file still has it (``ok``) and the artefact
    that made it (recursively) or ``source`` for a file the workflow does not make."""
    results = Path(results)
    base = results.parent
    path = Path(path)
    rec = record_of_published(path) if path.parent.parent.resolve() == results.resolve() else None
    if rec is None or not rec.is_file():
        rec = path.parent / PROVENANCE
    doc = _load(rec)
    if doc is None:
        raise FileNotFoundError(f"{path}: no provenance record beside it ({rec})")
    rel = os.path.relpath(path, base)
    matches = path.is_file() and sha256_file(path) in set(doc["outputs"].values())
    seen: dict[str, dict[str, Any]] = {}
    return {"file": rel, "ok": bool(matches), "made_by": _node(rec, doc, base, seen)}


def _node(rec: Path, doc: dict[str, Any], base: Path, seen: dict) -> dict[str, Any]:
    key = os.path.relpath(rec, base)
    if key in seen:
        return {"rule": doc.get("rule"), "key": doc.get("key"), "see_above": True}
    node: dict[str, Any] = {
        "rule": doc.get("rule"),
        "key": doc.get("key"),
        "record": key,
        "params": doc.get("params"),
        "seeds": doc.get("seeds"),
        "code": doc.get("code"),
        "packages": doc.get("packages"),
        "git": doc.get("git"),
        "host": {k: (doc.get("host") or {}).get(k) for k in ("cpu", "torch_cpu_capability")},
        "inputs": [],
    }
    seen[key] = node
    for path, want in sorted((doc.get("inputs") or {}).items()):
        f = base / path
        entry: dict[str, Any] = {"file": path, "sha256": want, "ok": f.is_file()}
        if entry["ok"]:
            entry["ok"] = sha256_file(f) == want
        folder = _folder_of(path, base)
        if folder is not None:
            up = _load(folder / PROVENANCE)
            if up is not None:
                entry["ok"] = entry["ok"] and up["outputs"].get(path) == want
                entry["made_by"] = _node(folder / PROVENANCE, up, base, seen)
        else:
            entry["source"] = True
        node["inputs"].append(entry)
    return node


def trace_broken(tree: dict[str, Any]) -> list[str]:
    """The files of a :func:`trace` whose link does not hold."""
    out = [] if tree.get("ok", True) else [tree["file"]]

    def walk(node: dict[str, Any]) -> None:
        for entry in node.get("inputs", []):
            if not entry["ok"]:
                out.append(entry["file"])
            if "made_by" in entry and not entry["made_by"].get("see_above"):
                walk(entry["made_by"])

    walk(tree["made_by"])
    return out


def format_trace(tree: dict[str, Any]) -> str:
    """A :func:`trace` as a readable tree, one artefact per level."""
    lines = [f"{tree['file']}  [{'ok' if tree['ok'] else 'DIFFERS from its record'}]"]

    def short(v: Any, n: int = 96) -> str:
        text = json.dumps(v, sort_keys=True, separators=(",", ":"))
        return text if len(text) <= n else text[: n - 3] + "..."

    def node(n: dict[str, Any], indent: str) -> None:
        if n.get("see_above"):
            lines.append(f"{indent}{n['rule']} {str(n['key'])[:16]} (see above)")
            return
        lines.append(f"{indent}{n['rule']} {str(n['key'])[:16]}  ({n['record']})")
        sub = indent + "    "
        lines.append(f"{sub}params: {short(n['params'])}")
        if n.get("seeds"):
            lines.append(f"{sub}seeds: {short(n['seeds'])}")
        code = n.get("code") or {}
        lines.append(
            f"{sub}code: stage {str(code.get('stage_fingerprint'))[:16]}, "
            f"swarmcore {str(code.get('swarmcore_fingerprint'))[:16]}"
        )
        git = n.get("git") or {}
        lines.append(f"{sub}git: {git.get('commit')} (dirty: {git.get('dirty')})")
        pk = n.get("packages") or {}
        lines.append(f"{sub}packages: " + ", ".join(f"{k} {v}" for k, v in sorted(pk.items()) if v))
        host = n.get("host") or {}
        lines.append(f"{sub}host: {host.get('cpu')}" + (
            f", torch {host['torch_cpu_capability']}" if host.get("torch_cpu_capability") else ""
        ))  # fmt: skip
        for entry in n["inputs"]:
            mark = "ok" if entry["ok"] else "DIFFERS"
            kind = "source" if entry.get("source") else "input"
            lines.append(f"{sub}{kind} {entry['file']} sha256 {entry['sha256'][:12]} [{mark}]")
            if "made_by" in entry:
                node(entry["made_by"], sub + "    ")

    node(tree["made_by"], "  ")
    return "\n".join(lines)


class InputChangedError(RuntimeError):
    """A stored file a job is about to read is not the one its record lists."""


def check_inputs(paths: list[str], base: str | os.PathLike = ".") -> None:
    """Before a job reads them: every input that is a stored artefact's file must have the
    checksum its artefact's record lists, so that a corrupted artefact never reaches a table.
    Raises :class:`InputChangedError`, one line naming the file and the command to run."""
    base = Path(base)
    records: dict[Path, dict[str, Any] | None] = {}
    for path in paths:
        p = Path(path)
        folder = (base / p).parent
        if folder.parent.parent.name != "store" or p.name == PROVENANCE:
            continue
        if folder not in records:
            records[folder] = _load(folder / PROVENANCE)
        doc = records[folder]
        want = None if doc is None else doc["outputs"].get(p.as_posix())
        if want is None or _check_file(p.as_posix(), want, "", base) is not None:
            raise InputChangedError(
                f"{p.as_posix()} is not the file its record lists ({folder / PROVENANCE}): "
                "run `swarmcore store verify --repair`, then snakemake again"
            )


def publish(
    stored: Mapping[str, str], published: Mapping[str, str], log: str | os.PathLike | None = None
) -> None:
    """Copy each stored file to its published name (matched by output name), after checking
    every one against its artefact's record, so that a corrupted artefact is never
    published (:class:`InputChangedError`, nothing copied). Each copy is written atomically,
    in the mode a plain ``open`` gives; ``log`` gets one line per copy."""
    names = list(published.keys())
    check_inputs([stored[n] for n in names])
    lines = []
    for n in names:
        src, dst = stored[n], published[n]
        atomic_write(dst, lambda tmp, src=src: shutil.copyfile(src, tmp))
        give_plain_mode(dst)
        lines.append(f"{dst} <- {src}")
    if log is not None:
        atomic_write(log, lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n"))
