"""Fuzzed bodies never give a 500: junk JSON, mutated valid bodies and raw bytes on every POST endpoint.

Every answer is a 2xx or a 4xx in the one error shape. Bodies never ask to wait (a valid fuzzed command
would then block its request for its whole timeout); whatever they make the robot do, the controller checks.
"""
from __future__ import annotations

import base64

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

POSTS = ["/api/v1/asr/transcribe", "/api/v1/nlp/extract-intent", "/api/v1/vla/process-voice-command",
         "/api/v1/robot/execute", "/api/v1/robot/stop"]
FIELDS = ["audio_data", "text", "format", "language", "model", "timeout", "context", "robot_capabilities",
          "command", "plan", "reason", "word_timestamps", "action", "parameters", "x"]

scalars = st.none() | st.booleans() | st.integers(-2**63, 2**63) | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=40)
json_values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4) |
                           st.dictionaries(st.sampled_from(FIELDS) | st.text(max_size=8), inner, max_size=4),
                           max_leaves=12)
audio = st.sampled_from(["", "AAAA", base64.b64encode(b"RIFF\x00\x00\x00\x00WAVEfmt ").decode(), "@@@",
                         base64.b64encode(bytes(range(256))).decode()])
plan_step = st.fixed_dictionaries({"action": st.sampled_from(["move", "turn", "fly", "", "navigate"]) | st.text(max_size=40)},
                                  optional={"parameters": st.dictionaries(st.text(max_size=12), scalars, max_size=3)})
bodies = st.one_of(
    json_values,
    st.fixed_dictionaries({"audio_data": audio}, optional={"format": st.text(max_size=6), "language": st.text(max_size=4),
                                                          "timeout": st.floats(allow_nan=False, allow_infinity=False) | st.integers(),
                                                          "model": st.text(max_size=10)}),
    st.fixed_dictionaries({"text": st.text(max_size=700)}, optional={"robot_capabilities": json_values,
                                                                    "context": json_values}),
    st.fixed_dictionaries({}, optional={"command": st.text(max_size=600) | scalars,
                                        "plan": st.lists(plan_step, max_size=25) | json_values}),
)


def _check(r) -> None:
    assert r.status_code < 500, (r.status_code, r.text)
    if r.status_code >= 400:
        body = r.json()
        assert set(body) == {"error", "message", "code"}, body


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                     HealthCheck.too_slow])
@given(path=st.sampled_from(POSTS), body=bodies)
def test_fuzzed_json_bodies_never_500(client, path, body):
    if isinstance(body, dict):
        body.pop("wait", None)
    _check(client.post(path, json=body, timeout=60))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(path=st.sampled_from(POSTS), raw=st.binary(max_size=300))
def test_raw_bytes_never_500(client, path, raw):
    _check(client.post(path, content=raw, headers={"content-type": "application/json"}, timeout=60))
