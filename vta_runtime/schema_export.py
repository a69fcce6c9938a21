"""JSON Schemas exported into schemas/ (`vta schemas --write`): every message, the action contract (what a
plan step may be: one typed action, tagged by its name), and the domain file format.

The messages' schema is generated from the msgspec Structs; the domain schema is the one the package
ships and validates with (vta_runtime/understanding/domain.schema.json), copied out for readers.
"""
from __future__ import annotations

import json
from pathlib import Path

import msgspec

from vta_runtime import messages as m
from vta_runtime.messages import actions

FILE = "messages.schema.json"
ACTIONS_FILE = "actions.schema.json"
DOMAIN_FILE = "domain.schema.json"


def messages_schema() -> dict:
    """One schema document with a definition per message type."""
    _, components = msgspec.json.schema_components(m.ALL_MESSAGES, ref_template="#/$defs/{name}")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "vta_runtime messages",
            "description": f"schema_version {m.SCHEMA_VERSION}; msgpack on the wire, tagged by 'type'",
            "oneOf": [{"$ref": f"#/$defs/{t.__name__}"} for t in m.ALL_MESSAGES], "$defs": components}


def actions_schema() -> dict:
    """One schema document with a definition per action: a plan step is {"action": name, **its fields}."""
    types = list(actions.Action.__args__)
    _, components = msgspec.json.schema_components(types, ref_template="#/$defs/{name}")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "vta_runtime actions",
            "description": f"schema_version {m.SCHEMA_VERSION}; a plan step: one action, tagged by 'action', no other "
                           "field than its own (messages/actions.py)",
            "oneOf": [{"$ref": f"#/$defs/{t.__name__}"} for t in types], "$defs": components}


def _rendered() -> dict[str, str]:
    """File name -> the text it must have."""
    from importlib import resources

    domain = (resources.files("vta_runtime.understanding") / DOMAIN_FILE).read_text(encoding="utf-8")
    return {FILE: json.dumps(messages_schema(), indent=2, sort_keys=True) + "\n",
            ACTIONS_FILE: json.dumps(actions_schema(), indent=2, sort_keys=True) + "\n", DOMAIN_FILE: domain}


def write_schemas(directory: Path) -> list[Path]:
    """Write every schema file into `directory`; returns their paths."""
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in _rendered().items():
        p = directory / name
        p.write_text(text)
        written.append(p)
    return written


def check_schemas(directory: Path) -> list[str]:
    """Paths of schema files that are missing or differ from the code (the domain schema's source is the
    package copy: edit vta_runtime/understanding/domain.schema.json, then `vta schemas --write`)."""
    return [str(directory / name) for name, text in _rendered().items()
            if not (directory / name).is_file() or (directory / name).read_text() != text]
