"""``config/README.md``, the config keys described, written from the schema that checks them.

``python -m swarmcore.plan.configdoc`` from the repository's root rewrites the file; a test
fails when the committed file is not what the schema, ``config/config.yaml`` and its overlays
give, so the description cannot drift from the checks. One row per key: the allowed values
(the schema's type, range or choices), its value at the default, smoke and paper scales (a
blank where an overlay keeps the default), and the schema's description.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import yaml

from ..recipe import TrainConfig
from .reference import merge_overlay
from .scale import _at

SCHEMA = Path("workflow/schemas/config.schema.yaml")
SCALES = {
    "default": "config/config.yaml",
    "smoke": "config/smoke.yaml",
    "paper": "config/paper.yaml",
}
OUT = Path("config/README.md")
#: TrainConfig's fields that the workflow sets from other keys (type, seed, threads, device).
NOT_IN_CONFIG = ("net_type", "seed", "threads", "device")


def _train_fields() -> dict[str, dict[str, Any]]:
    """train.config's keys: TrainConfig's fields, with their defaults (the paper's recipe)."""
    return {
        f.name: {
            "type": str(f.type).replace(" | None", " or null"),
            "description": f"TrainConfig's {f.name} (swarmcore.recipe); "
            f"where no config sets it: {f.default!r}",
        }
        for f in dataclasses.fields(TrainConfig)
        if f.name not in NOT_IN_CONFIG
    }


_HEAD = """# The config keys

Generated from `workflow/schemas/config.schema.yaml` by `python -m swarmcore.plan.configdoc`
(a test checks that this file is current): edit the schema's descriptions, not this file.

`config/config.yaml` is the default scale and sets every key; `config/smoke.yaml` and
`config/paper.yaml` set only what differs and are merged over it (`--configfile`, nested keys
key by key). A blank in the smoke or paper column means the default's value. The schema is
checked before any job runs: a misspelled key, a value out of range, NaN or infinity stops the
workflow with one line naming the key.

| key | allowed | default | smoke | paper | what it is |
| --- | --- | --- | --- | --- | --- |
"""


def _allowed(node: Mapping[str, Any]) -> str:
    if "enum" in node:
        return " \\| ".join(f"`{v}`" for v in node["enum"])
    kind = node.get("type", "array" if "items" in node else "")
    if kind == "array":
        kind = f"list of {_allowed(node.get('items', {})) or 'values'}"
    lo = node.get("minimum", node.get("exclusiveMinimum"))
    hi = node.get("maximum", node.get("exclusiveMaximum"))
    if lo is None and hi is None:
        return str(kind)
    left = "(" if "exclusiveMinimum" in node else "["
    right = ")" if "exclusiveMaximum" in node else "]"
    return f"{kind} {left}{'' if lo is None else lo}, {'' if hi is None else hi}{right}"


def _keys(node: Mapping[str, Any], path: str = "") -> Iterator[tuple[str, Mapping[str, Any]]]:
    """Every key of the schema, and under train.config (an open mapping there) TrainConfig's
    fields."""
    props = dict(node.get("properties", {}))
    if path == "train.config":
        props = _train_fields()
    for name, sub in props.items():
        key = f"{path}.{name}" if path else name
        yield key, sub
        yield from _keys(sub, key)


def _value(config: Mapping[str, Any], key: str) -> Any:
    """The value at a dotted key, None where the config does not set it (no config key is
    null)."""
    return _at(config, key.split("."))


def _cell(value: Any) -> str:
    if value is None or isinstance(value, Mapping):
        return ""
    return "`" + json.dumps(value, separators=(", ", ": ")) + "`"


def render(root: Path = Path(".")) -> str:
    """The Markdown of ``config/README.md`` for the checkout at ``root``."""
    schema = yaml.safe_load((root / SCHEMA).read_text())
    default = yaml.safe_load((root / SCALES["default"]).read_text())
    overlays = {
        s: yaml.safe_load((root / f).read_text()) or {} for s, f in SCALES.items() if s != "default"
    }
    merged = {}
    for scale, over in overlays.items():
        merged[scale] = json.loads(json.dumps(default))
        merge_overlay(merged[scale], over)
    rows = []
    for key, node in _keys(schema):
        if isinstance(_value(default, key), Mapping):
            cells = ["", "", ""]  # a section: its keys follow
        else:
            cells = [_cell(_value(default, key))]
            for scale in ("smoke", "paper"):
                here, there = _value(merged[scale], key), _value(default, key)
                cells.append(_cell(here) if here != there else "")
        text = " ".join(str(node.get("description", "")).split()).replace("|", "\\|")
        rows.append(f"| `{key}` | {_allowed(node)} | " + " | ".join(cells) + f" | {text} |")
    return _HEAD + "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Write config/README.md from the config schema.")
    ap.add_argument("--check", action="store_true", help="exit 1 if the file is not current")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        raise SystemExit(0 if OUT.read_text() == text else 1)
    OUT.write_text(text)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
