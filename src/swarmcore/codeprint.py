"""Fingerprints of swarmcore's own code.

* :class:`CodeFingerprinter`: the AST fingerprint of the code one stage runs (a function, the
  module-level names it uses and what it imports, transitively), part of every artefact key
  (docs/store.md).
* :func:`code_fingerprint`: every ``.py`` file of the package, in provenance records.
* :func:`kernel_fingerprint`: the modules that hold numba kernels; keys numba's on-disk cache
  (:mod:`swarmcore.kernel_cache`), since numba checks only the timestamp of the file a cached
  function lives in, not of the kernels it inlines from other modules.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.metadata as metadata
import os
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from .store import canonical_json, sha256_file, sha256_text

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
    (``"swarmcore.cells:run_cell"``: that function, the module-level names it uses,
    transitively, and the module's statements that bind no name). Every swarmcore module that
    the selected code imports is covered whole, transitively; a package's ``__init__`` only
    when it is itself imported. Docstrings, comments and formatting do not count; the versions
    of the third-party packages imported and the Python minor version do.

    The tree is read from ``src_root`` (not from the imported package), so that a copy of
    the repository is fingerprinted from its own files.

    ``shallow`` names (``"swarmcore.strategies:REGISTRY"``) count as written but are not
    followed: a registry's own statement is hashed, the classes it lists are not. A stage that
    runs one strategy lists that strategy's class as an entry instead (see
    :func:`swarmcore.plan.stages.stage_entries`), so that an edit to one strategy does not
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
