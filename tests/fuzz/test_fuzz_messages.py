"""Message decoding on every key: random bytes, random msgpack, mutated real messages -> a message or a
clear msgspec error, never a crash, a hang or a wrong type."""
from __future__ import annotations

import msgspec
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.fuzz.conftest import fuzz_settings
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import decode, encode

STREAMS = list(keys.STREAMS)
CLEAR_ERRORS = (msgspec.DecodeError, msgspec.ValidationError)
TAGS = sorted({t.__struct_config__.tag for s in STREAMS for t in s.types})


def _check(stream: keys.Stream, payload: bytes) -> None:
    try:
        msg = decode(stream, payload)
    except CLEAR_ERRORS as exc:
        assert str(exc), "an error without a message"
        return
    # whatever decodes is exactly one of the stream's types and encodes back
    assert isinstance(msg, stream.types), (stream.name, type(msg))
    assert decode(stream, encode(msg)) == msg


def _default(t: type) -> msgspec.Struct:
    return t()


msgpack_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**63), 2**64 - 1) | st.floats(allow_nan=True)
    | st.text(max_size=20) | st.binary(max_size=40),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=10), inner, max_size=5),
    max_leaves=20)


streams = st.sampled_from(STREAMS)


@fuzz_settings()
@given(stream=streams, payload=st.binary(max_size=512))
def test_random_bytes_on_every_key(stream, payload):
    _check(stream, payload)


@fuzz_settings()
@given(stream=streams, fields=st.dictionaries(st.text(max_size=16), msgpack_values, max_size=8),
       tag=st.sampled_from(TAGS), data=st.data())
def test_tagged_maps_with_wrong_fields_on_every_key(stream, fields, tag, data):
    # a structurally plausible message: the right or a wrong tag, real field names with random values
    t = data.draw(st.sampled_from(stream.types))
    names = list(t.__struct_fields__)
    for name in data.draw(st.lists(st.sampled_from(names), max_size=len(names), unique=True)):
        fields[name] = data.draw(msgpack_values)
    fields["type"] = tag
    _check(stream, msgspec.msgpack.encode(fields))


@fuzz_settings()
@given(stream=streams, data=st.data())
def test_mutated_real_messages_on_every_key(stream, data):
    raw = bytearray(encode(_default(data.draw(st.sampled_from(stream.types)))))
    for _ in range(data.draw(st.integers(1, 8))):
        op = data.draw(st.sampled_from(["flip", "cut", "insert"]))
        i = data.draw(st.integers(0, max(0, len(raw) - 1)))
        if op == "flip" and raw:
            raw[i] ^= 1 << data.draw(st.integers(0, 7))
        elif op == "cut":
            del raw[i:i + data.draw(st.integers(1, 16))]
        else:
            raw[i:i] = data.draw(st.binary(min_size=1, max_size=8))
    _check(stream, bytes(raw))


@pytest.mark.parametrize("payload", [
    b"\x91" * 200_000,                      # an array nested 200k deep
    b"\x81\xa4type" + b"\x81\xa1a" * 50_000,  # a map nested 50k deep
    b"\xdd\xff\xff\xff\xff",                 # an array that claims 4 G elements
    b"\xc6\xff\xff\xff\xff",                 # a bin that claims 4 GiB
    b"\xdb\x7f\xff\xff\xff",                 # a str that claims 2 GiB
], ids=["deep-array", "deep-map", "huge-array", "huge-bin", "huge-str"])
def test_hostile_payloads_are_refused_without_blowing_up(payload):
    for stream in STREAMS:
        with pytest.raises(CLEAR_ERRORS):
            decode(stream, payload)


@fuzz_settings()
@given(key=st.text(max_size=60) | st.lists(st.sampled_from(["vta", "robot1", "*", "**", "mic", "estop", "", "a/b"]),
                                          max_size=6).map("/".join))
def test_any_key_maps_to_a_stream_or_none(key):
    s = keys.stream_of_key(key)
    assert s is None or s in STREAMS


def test_every_message_type_round_trips():
    for stream in STREAMS:
        for t in stream.types:
            msg = _default(t)
            assert decode(stream, encode(msg)) == msg
    assert {t for s in STREAMS for t in s.types} <= set(m.ALL_MESSAGES)
