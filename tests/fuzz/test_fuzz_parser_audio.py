"""The text parser and audio decoding on hostile input: a clear answer or a clear error, never a crash."""
from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.fuzz.conftest import fuzz_settings
from vta_runtime.hearing import AudioError, load_audio, pcm_from_bytes
from vta_runtime.understanding import DialogContext, Parser
from vta_runtime.understanding.parser import OUTCOMES

WORDS = ["go", "to", "the", "kitchen", "bring", "me", "red", "cup", "and", "then", "stop", "turn", "left",
         "move", "forward", "two", "meters", "don't", "it", "there", "um", "99999999", "-3", "nan", "°", ","]


@pytest.fixture(scope="module")
def parser() -> Parser:
    return Parser("home_robot")


texts = (st.text(max_size=300)
         | st.lists(st.sampled_from(WORDS), max_size=40).map(" ".join)
         | st.lists(st.sampled_from(WORDS) | st.text(max_size=5), max_size=20).map(" ".join))


@fuzz_settings(examples=300)
@given(text=texts, conf=st.floats(allow_nan=True, allow_infinity=True) | st.integers(-5, 5),
       alts=st.none() | st.lists(texts, max_size=3))
def test_parse_never_raises_and_always_decides(parser, text, conf, alts):
    out = parser.parse(text, asr_confidence=conf, alternatives=alts)
    assert out.outcome in OUTCOMES
    assert math.isfinite(out.confidence) and 0.0 <= out.confidence <= 1.0
    j = out.to_json()
    assert j["outcome"] == out.outcome and isinstance(j["plan"], list)


@fuzz_settings(examples=60)
@given(turns=st.lists(texts, min_size=1, max_size=5))
def test_dialog_context_survives_any_sequence(parser, turns):
    ctx = DialogContext()
    for t in turns:
        assert parser.parse(t, context=ctx).outcome in OUTCOMES


@pytest.mark.parametrize("bad", [None, 42, b"go to the kitchen", ["go"], float("nan")])
def test_parse_of_non_text_is_a_refusal_not_a_crash(parser, bad):
    assert parser.parse(bad).outcome in OUTCOMES


# ---- audio ---------------------------------------------------------------------------------------
def _riff(body: bytes) -> bytes:
    return b"RIFF" + len(body).to_bytes(4, "little") + b"WAVE" + body


headers = st.sampled_from([b"", b"RIFF", b"RIFF\x00\x00\x00\x00WAVEfmt ", b"fLaC", b"OggS", b"ID3\x04\x00",
                           b"\xff\xfb", b"FORM\x00\x00\x00\x00AIFF"])


@fuzz_settings(examples=120, deadline_ms=5000)
@given(head=headers, body=st.binary(max_size=600), suffix=st.sampled_from([".wav", ".flac", ".mp3", ".ogg", ".bin"]),
       riff=st.booleans(), truncated=st.booleans())
def test_load_audio_on_random_files(head, body, suffix, riff, truncated):
    data = _riff(head + body) if riff else head + body
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"fuzz{suffix}"
        p.write_bytes(data)
        try:
            x = load_audio(p, allow_truncated=truncated)
        except AudioError as exc:
            assert str(exc)
            return
    assert x.dtype == np.float32 and x.ndim == 1 and x.size > 0
    assert np.isfinite(x).all()


@fuzz_settings(examples=300)
@given(data=st.binary(max_size=256), dtype=st.sampled_from(["float32", "int16", "int32", "float64", "uint8",
                                                             "f4", "", "float32 ", "bogus"]))
def test_pcm_from_bytes(data, dtype):
    try:
        x = pcm_from_bytes(data, dtype)
    except AudioError as exc:
        assert str(exc)
        return
    assert x.dtype == np.float32 and x.ndim == 1
    assert np.isfinite(x).all(), "NaN/inf from the wire must not reach the VAD"


@pytest.mark.parametrize("bad", [None, "pcm", 3, [1, 2], np.zeros(4)])
def test_pcm_from_non_bytes_is_a_clear_error(bad):
    with pytest.raises(AudioError):
        pcm_from_bytes(bad)
