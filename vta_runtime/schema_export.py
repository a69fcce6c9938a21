"""JSON Schema of every message, exported into schemas/ (`vta schemas --write`)."""
from __future__ import annotations

import json
from pathlib import Path

import msgspec

from vta_runtime import messages as m

FILE = "messages.schema.json"


def messages_schema() -> dict:
    """One schema document with a definition per message type."""
    _, components = msgspec.json.schema_components(m.ALL_MESSAGES, ref_template="#/$defs/{name}")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "vta_runtime messages",
            "description": f"schema_version {m.SCHEMA_VERSION}; msgpack on the wire, tagged by 'type'",
            "oneOf": [{"$ref": f"#/$defs/{t.__name__}"} for t in m.ALL_MESSAGES], "$defs": components}


def _render() -> str:
    return json.dumps(messages_schema(), indent=2, sort_keys=True) + "\n"


def write_schemas(directory: Path) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    p = directory / FILE
    p.write_text(_render())
    return [p]


def check_schemas(directory: Path) -> list[str]:
    """Names of schema files that are missing or differ from the code."""
    p = directory / FILE
    if not p.is_file() or p.read_text() != _render():
        return [str(p)]
    return []
