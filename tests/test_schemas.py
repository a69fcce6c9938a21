"""The committed JSON Schemas match the code, and every message stays decodable as schemas evolve."""
from __future__ import annotations

from pathlib import Path

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import decode, encode
from vta_runtime.schema_export import check_schemas

ROOT = Path(__file__).resolve().parents[1]


def test_committed_schemas_are_up_to_date():
    stale = check_schemas(ROOT / "schemas")
    assert not stale, f"run `vta schemas --write` and commit: {stale}"


def test_every_message_field_has_a_default():
    # schema changes only append fields with defaults: a message from an older sender still decodes
    for typ in m.ALL_MESSAGES:
        for f in msgspec.structs.fields(typ):
            assert f.default is not msgspec.NODEFAULT or f.default_factory is not msgspec.NODEFAULT, \
                f"{typ.__name__}.{f.name} has no default"


def test_an_older_senders_message_decodes_and_a_newer_ones_extra_fields_are_ignored():
    old = msgspec.msgpack.encode({"type": "transcript", "text": "go to the kitchen"})
    msg = decode(keys.TRANSCRIPT, old)
    assert isinstance(msg, m.Transcript) and msg.text == "go to the kitchen" and msg.confidence == 0.0
    newer = msgspec.msgpack.encode({"type": "transcript", "text": "stop", "field_from_the_future": [1, 2]})
    assert decode(keys.TRANSCRIPT, newer).text == "stop"


def test_every_stream_round_trips_its_types():
    for stream in keys.STREAMS:
        for typ in stream.types:
            assert isinstance(decode(stream, encode(typ())), typ)
