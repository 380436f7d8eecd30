"""The artefact store of DESIGN.md §7: keys, code fingerprints and provenance records.

Every computed artefact of the workflow lives at ``results/store/<rule>/<key>/<file>``, where
``key`` is a SHA-256 over the canonical JSON of

* the rule's name,
* its parameters (everything that determines the result, seeds included),
* the keys of the artefacts it reads (so that the key chains down the DAG, Merkle-style) and
  the content hashes of the source files it reads (e.g. the paper's values), and
* a fingerprint of the code it runs (:class:`CodeFingerprinter`).

Two configs that agree on a stage therefore share its artefacts, a changed parameter changes
the path of what depends on it (and of nothing else), and an edited simulator module changes
the simulations' keys. The keys are computed when Snakemake parses the workflow, from the
config alone: nothing has to run to know where an artefact lives.

Beside every artefact, :func:`write_provenance` writes ``provenance.json``: rule, key,
parameters, seeds, code fingerprints, git commit, package versions, input and output
checksums, wall time and host.
"""

from __future__ import annotations

import ast
import getpass
import hashlib
import importlib.metadata as metadata
import json
import os
import platform
import socket
import subprocess
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cache, cached_property
from pathlib import Path
from typing import Any

from .io import write_json

#: Hex digits of the key used in paths (64 bits); the provenance record keeps all 64.
KEY_LENGTH = 16
#: Bump when the way keys are computed changes, so that old artefacts are never reused.
KEY_SCHEMA = 1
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


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys, no spaces and no NaN: the same value always gives the same text."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def sha256_file(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def artefact_key(rule: str, params: Mapping[str, Any], inputs: Mapping[str, Any], code: str) -> str:
    """The full 64-hex key of an artefact.

    ``inputs`` maps input names to the keys of upstream artefacts or the content hashes of
    source files (a list of them for a list input). File *paths* are deliberately not part of
    the key: the content decides.
    """
    doc = {"schema": KEY_SCHEMA, "rule": rule, "params": params, "inputs": inputs, "code": code}
    return sha256_text(canonical_json(doc))


# --------------------------------------------------------------------------------------------
# Artefacts and the store


@dataclass(frozen=True)
class Source:
    """A source file an artefact reads (not made by the workflow): its path and content hash."""

    path: str
    sha256: str

    @classmethod
    def of(cls, path: str | os.PathLike, base: str | os.PathLike = ".") -> Source:
        """``path`` as Snakemake sees it (relative to the working directory ``base``)."""
        return cls(str(path), sha256_file(Path(base) / path))


@dataclass(frozen=True, eq=False)
class Artefact:
    """One node of the DAG: a rule applied to parameters and inputs, stored under its key.

    ``inputs`` maps names to upstream artefacts, :class:`Source` files or lists of either.
    ``files`` maps output names to the file names the rule writes in its folder (the first
    is the artefact's main file); ``provenance.json`` comes on top.
    """

    rule: str
    params: Mapping[str, Any]
    inputs: Mapping[str, Any]
    code: str
    files: Mapping[str, str]
    seeds: Mapping[str, Any] = field(default_factory=dict)
    root: str = "results/store"

    def __post_init__(self) -> None:
        # normalise to plain JSON values so that params compare equal between runs
        object.__setattr__(self, "params", json.loads(canonical_json(self.params)))
        object.__setattr__(self, "seeds", json.loads(canonical_json(self.seeds)))
        if not self.files or "provenance" in self.files:
            raise ValueError(f"{self.rule}: files must name at least one output, not 'provenance'")

    @cached_property
    def full_key(self) -> str:
        return artefact_key(self.rule, self.params, _input_hashes(self.inputs), self.code)

    @property
    def key(self) -> str:
        return self.full_key[:KEY_LENGTH]

    @property
    def folder(self) -> str:
        return f"{self.root}/{self.rule}/{self.key}"

    def path(self, name: str | None = None) -> str:
        """Path of one of the artefact's outputs, by output name (the first by default)."""
        if name is None:
            name = next(iter(self.files))
        if name == "provenance":
            return self.provenance
        if name not in self.files:
            raise KeyError(f"{self.rule} writes {', '.join(self.files)}, not {name!r}")
        return f"{self.folder}/{self.files[name]}"

    @property
    def provenance(self) -> str:
        return f"{self.folder}/provenance.json"

    def input_paths(self) -> dict[str, str | list[str]]:
        """Named input paths for Snakemake: an upstream artefact stands for its main file,
        an :class:`Output` for the one it names."""

        def one(v: Any) -> str:
            return v.path() if isinstance(v, Artefact | Output) else v.path

        return {
            k: [one(x) for x in v] if isinstance(v, list | tuple) else one(v)
            for k, v in self.inputs.items()
        }

    def output_paths(self) -> dict[str, str]:
        return {**{n: self.path(n) for n in self.files}, "provenance": self.provenance}


@dataclass(frozen=True)
class Output:
    """One named output of an upstream artefact, as an input (e.g. a training's summary)."""

    artefact: Artefact
    name: str

    def __post_init__(self) -> None:
        self.artefact.path(self.name)  # raises KeyError for an output the rule does not write

    def path(self) -> str:
        return self.artefact.path(self.name)

    @property
    def full_key(self) -> str:
        return f"{self.artefact.full_key}:{self.name}"


def _input_hashes(inputs: Mapping[str, Any]) -> dict[str, Any]:
    def one(v: Any) -> str:
        if isinstance(v, Artefact | Output):
            return v.full_key
        if isinstance(v, Source):
            return "sha256:" + v.sha256
        raise TypeError(f"an input must be an Artefact, Output or Source, not {type(v).__name__}")

    return {
        k: [one(x) for x in v] if isinstance(v, list | tuple) else one(v) for k, v in inputs.items()
    }


class UnknownArtefactError(KeyError):
    pass


class Store:
    """The artefacts a config asks for, by rule and key (what Snakemake's input functions read)."""

    def __init__(self) -> None:
        self._by_rule: dict[str, dict[str, Artefact]] = {}

    def add(self, artefact: Artefact) -> Artefact:
        self._by_rule.setdefault(artefact.rule, {})[artefact.key] = artefact
        return artefact

    def get(self, rule: str, key: str) -> Artefact:
        try:
            return self._by_rule[rule][key]
        except KeyError:
            raise UnknownArtefactError(
                f"no {rule} artefact with key {key} under the current config: artefact paths are "
                "derived from the config; request a target (e.g. table4) instead of a store path"
            ) from None

    def keys(self, rule: str) -> list[str]:
        return sorted(self._by_rule.get(rule, {}))

    def __iter__(self):
        for rule in sorted(self._by_rule):
            yield from (self._by_rule[rule][k] for k in sorted(self._by_rule[rule]))

    def __len__(self) -> int:
        return sum(len(v) for v in self._by_rule.values())


# --------------------------------------------------------------------------------------------
# Code fingerprints


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return tree


def _dump(node: ast.AST) -> str:
    return ast.dump(node, annotate_fields=True, include_attributes=False)


def _bound_names(stmt: ast.stmt) -> list[str]:
    if isinstance(stmt, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
        return [stmt.name]
    if isinstance(stmt, ast.Assign):
        return [n.id for t in stmt.targets for n in ast.walk(t) if isinstance(n, ast.Name)]
    if isinstance(stmt, ast.AnnAssign | ast.AugAssign) and isinstance(stmt.target, ast.Name):
        return [stmt.target.id]
    if isinstance(stmt, ast.Import | ast.ImportFrom):
        return [(a.asname or a.name).split(".")[0] for a in stmt.names]
    return []


def _referenced_names(node: ast.AST) -> set[str]:
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}


@dataclass
class _Module:
    name: str
    path: Path
    is_package: bool
    statements: list[ast.stmt]
    binders: dict[str, list[int]]  # name -> indices of the statements that bind it
    always: list[int]  # statements that bind nothing (if-blocks, calls): always part of it


class CodeFingerprinter:
    """AST fingerprints of the swarmcore code a stage runs, read from a source tree.

    An entry is a module (``"swarmcore.render"``: the whole module) or one function of a module
    (``"swarmcore.experiments:run_cell"``: that function, the module-level names it uses,
    transitively, and the module's statements that bind no name). Every swarmcore module that
    the selected code imports is covered whole, transitively; a package's ``__init__`` only
    when it is itself imported. Docstrings, comments and formatting do not count; the versions
    of the third-party packages imported and the Python minor version do.

    The tree is read from ``src_root`` (not from the imported package), so that a copy of
    the repository is fingerprinted from its own files.

    ``shallow`` names (``"swarmcore.strategies:REGISTRY"``) count as written but are not
    followed: a registry's own statement is hashed, the classes it lists are not. A stage that
    runs one strategy lists that strategy's class as an entry instead (see
    :func:`swarmcore.experiments.stage_entries`), so that an edit to one strategy does not
    rekey the stages that run another.
    """

    def __init__(self, src_root: str | os.PathLike, package: str = "swarmcore") -> None:
        self.src_root = Path(src_root)
        self.package = package
        self._modules: dict[str, _Module] = {}
        self._items: dict[tuple[str, str | None, frozenset[str]], tuple[str, list, set[str]]] = {}
        self._statements: dict[tuple[str, int], tuple[str, list, list[str]]] = {}

    # -- module loading -----------------------------------------------------------------

    def _find(self, name: str) -> Path | None:
        base = self.src_root.joinpath(*name.split("."))
        if (base / "__init__.py").is_file():
            return base / "__init__.py"
        if base.with_suffix(".py").is_file():
            return base.with_suffix(".py")
        return None

    def _load(self, name: str) -> _Module:
        if name not in self._modules:
            path = self._find(name)
            if path is None:
                raise ModuleNotFoundError(f"{name} is not in {self.src_root}")
            tree = _strip_docstrings(ast.parse(path.read_text(), filename=str(path)))
            stmts = list(tree.body)
            binders: dict[str, list[int]] = {}
            always = []
            for i, s in enumerate(stmts):
                names = _bound_names(s)
                if not names:
                    always.append(i)
                for n in names:
                    binders.setdefault(n, []).append(i)
            self._modules[name] = _Module(
                name, path, path.name == "__init__.py", stmts, binders, always
            )
        return self._modules[name]

    def _resolve(
        self, mod: _Module, node: ast.Import | ast.ImportFrom
    ) -> tuple[list[tuple[str, str | None]], list[str]]:
        """What an import statement loads: swarmcore (module, name or None for all of it)
        entries, and third-party top-level package names.

        ``from .m import f`` covers only what ``f`` needs in ``m``; ``import swarmcore.m`` and
        ``from . import m`` cover the module ``m`` whole.
        """
        if isinstance(node, ast.Import):
            ours = [(a.name, None) for a in node.names if a.name.split(".")[0] == self.package]
            theirs = [
                a.name.split(".")[0] for a in node.names if a.name.split(".")[0] != self.package
            ]
            return [(m, f) for m, f in ours if self._find(m)], theirs
        if node.level:
            parts = mod.name.split(".")
            base_parts = parts if mod.is_package else parts[:-1]
            base_parts = base_parts[: len(base_parts) - (node.level - 1)]
            base = ".".join(base_parts + ([node.module] if node.module else []))
        else:
            base = node.module or ""
        if base.split(".")[0] != self.package:
            return [], [base.split(".")[0]] if base else []
        if not self._find(base):
            return [], []
        out: list[tuple[str, str | None]] = []
        for a in node.names:
            sub = f"{base}.{a.name}"
            if self._find(sub):
                out.append((sub, None))
            elif a.name != "*" and a.name in self._load(base).binders:
                out.append((base, a.name))
            else:
                out.append((base, None))
        return out, []

    # -- selection ------------------------------------------------------------------------

    def _select(self, mod: _Module, function: str | None, shallow: frozenset[str]) -> list[int]:
        if function is None:
            return list(range(len(mod.statements)))
        if function not in mod.binders:
            raise NameError(f"{mod.name} defines no {function!r}")
        chosen: set[int] = set(mod.always)
        todo = [function] + [n for i in mod.always for n in _referenced_names(mod.statements[i])]
        seen: set[str] = set()
        while todo:
            n = todo.pop()
            if n in seen or n not in mod.binders:
                continue
            seen.add(n)
            for i in mod.binders[n]:
                chosen.add(i)
                if n not in shallow:
                    todo.extend(_referenced_names(mod.statements[i]))
        return sorted(chosen)

    def _item(
        self, name: str, fn: str | None, shallow: frozenset[str] = frozenset()
    ) -> tuple[str, list[tuple[str, str | None]], set[str]]:
        """One entry's code hash, the swarmcore entries it imports, its third-party packages.

        ``shallow``: this module's names that are hashed but not followed. Memoised: the
        stages of a plan share most of their code, so each entry is walked once.
        """
        memo = (name, fn, shallow)
        if memo not in self._items:
            mod = self._load(name)
            idx = self._select(mod, fn, shallow)
            digest = sha256_text("\n".join(self._statement(mod, i)[0] for i in idx))
            ours: list[tuple[str, str | None]] = []
            theirs: set[str] = set()
            for i in idx:
                o, t = self._statement(mod, i)[1:]
                ours.extend(o)
                theirs.update(t)
            self._items[memo] = (digest, ours, theirs)
        return self._items[memo]

    def _statement(
        self, mod: _Module, i: int
    ) -> tuple[str, list[tuple[str, str | None]], list[str]]:
        """A module statement's normalised dump and what its imports load (memoised)."""
        if (mod.name, i) not in self._statements:
            ours: list[tuple[str, str | None]] = []
            theirs: list[str] = []
            for node in ast.walk(mod.statements[i]):
                if isinstance(node, ast.Import | ast.ImportFrom):
                    o, t = self._resolve(mod, node)
                    ours.extend(o)
                    theirs.extend(t)
            self._statements[(mod.name, i)] = (_dump(mod.statements[i]), ours, theirs)
        return self._statements[(mod.name, i)]

    def describe(self, entries: Sequence[str], shallow: Sequence[str] = ()) -> dict[str, Any]:
        """What a fingerprint covers: per module the hash of the covered code, and packages.

        ``shallow``: ``"module:name"`` entries hashed as written but not followed (a module
        covered whole is covered whole, so a shallow name can only add coverage, never hide
        it).
        """
        per_module: dict[str, set[str]] = {}
        for e in shallow:
            mod_name, _, name = e.partition(":")
            if not name:
                raise ValueError(f"shallow entry {e!r} is not 'module:name'")
            per_module.setdefault(mod_name, set()).add(name)
        frozen = {m: frozenset(n) for m, n in per_module.items()}
        covered: dict[str, str] = {}
        third: set[str] = set()
        todo: list[tuple[str, str | None]] = []
        for e in entries:
            name, _, fn = e.partition(":")
            todo.append((name, fn or None))
        done: set[tuple[str, str | None]] = set()
        while todo:
            item = todo.pop()
            if item in done:
                continue
            done.add(item)
            name, fn = item
            digest, ours, theirs = self._item(name, fn, frozen.get(name, frozenset()))
            covered[name if fn is None else f"{name}:{fn}"] = digest
            todo.extend(ours)
            third.update(theirs)
        # a module covered whole makes its partial entries redundant, but harmless
        doc: dict[str, Any] = {
            "modules": dict(sorted(covered.items())),
            "packages": _versions(sorted(third)),
            "python": f"{sys.version_info.major}.{sys.version_info.minor}",
        }
        if shallow:
            doc["shallow"] = sorted(shallow)
        return doc

    def files_read(self) -> list[Path]:
        """The source files this fingerprinter has parsed so far."""
        return sorted(m.path for m in self._modules.values())

    def fingerprint(
        self,
        entries: Sequence[str],
        files: Iterable[str | os.PathLike] = (),
        shallow: Sequence[str] = (),
    ) -> str:
        """SHA-256 of :meth:`describe` plus the normalised AST of extra ``files`` (adapters)."""
        doc = self.describe(entries, shallow)
        doc["files"] = {Path(f).name: file_fingerprint(f) for f in sorted(map(str, files))}
        return sha256_text(canonical_json(doc))


def file_fingerprint(path: str | os.PathLike) -> str:
    """A Python file by its AST without docstrings; any other file by its bytes."""
    p = Path(path)
    if p.suffix == ".py":
        return sha256_text(_dump(_strip_docstrings(ast.parse(p.read_text(), filename=str(p)))))
    return sha256_file(p)


@cache
def _distributions() -> Mapping[str, list[str]]:
    return metadata.packages_distributions()


def _versions(top_level: Iterable[str]) -> dict[str, str]:
    """The installed distributions (name -> version) that provide these top-level packages.

    A package whose distribution has its name (numpy, torch, ...) is looked up directly; only
    the others (yaml: PyYAML) need the scan of every installed distribution, which costs about
    a second, in every job. The standard library has no distribution.
    """
    out = {}
    for name in top_level:
        if name in sys.stdlib_module_names:
            continue
        version = _version(name)
        dists = [name] if version is not None else _distributions().get(name, [])
        for dist in dists:
            version = _version(dist)
            if version is not None:
                out[dist] = version
    return dict(sorted(out.items()))


@cache
def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:  # pragma: no cover
        return None


# --------------------------------------------------------------------------------------------
# Provenance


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
    """Everything a reviewer needs to see where an artefact comes from (DESIGN.md §7)."""
    from .fingerprint import code_fingerprint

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
    """Which instruction-set branch torch's CPU kernels took, where the job used torch.

    torch's float32 results differ in their last bits between branches (ATen's AVX2 and
    AVX-512 kernels, MKL's code paths), and the simulation amplifies them: a network trained,
    or a learned cell run, on another branch gives other episodes. Read only if the job has
    imported torch, so that the other jobs do not pay its import.
    """
    torch = sys.modules.get("torch")
    if torch is None:
        return {}
    return {
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "MKL_CBWR": os.environ.get("MKL_CBWR"),
        "ATEN_CPU_CAPABILITY": os.environ.get("ATEN_CPU_CAPABILITY"),
    }


def write_provenance(path: str | os.PathLike, **record: Any) -> Path:
    """Write :func:`provenance_record` (same keywords) to ``path`` atomically."""
    return write_json(path, provenance_record(**record))


def now() -> datetime:
    return datetime.now(UTC)
