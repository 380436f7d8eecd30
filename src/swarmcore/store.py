"""The artefact store of docs/design.md §7: keys, code fingerprints and provenance records.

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

Beside every artefact, :func:`swarmcore.provenance.write_provenance` writes
``provenance.json``; the code fingerprints are :mod:`swarmcore.codeprint`'s.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

#: Hex digits of the key used in paths (64 bits); the provenance record keeps all 64.
KEY_LENGTH = 16
#: Bump when the way keys are computed changes, so that old artefacts are never reused.
KEY_SCHEMA = 1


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
