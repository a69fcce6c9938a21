"""OpenAI's own Python client against the robot's /v1/audio/transcriptions, with real human speech."""
from __future__ import annotations

import pytest

from tests.web.conftest import ROOT

openai = pytest.importorskip("openai", reason="the test extra installs `openai`: pip install -e '.[test]'")

REAL = sorted((ROOT / "tests" / "data" / "speech_commands" / "left").glob("*.wav"))[:2]  # Speech Commands, CC BY 4.0


@pytest.fixture(scope="module")
def oa(server):
    return openai.OpenAI(base_url=server + "/v1", api_key="unused-without-a-token", max_retries=0)


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_json(oa, path):
    with open(path, "rb") as f:
        out = oa.audio.transcriptions.create(model="whisper-1", file=f, language="en")
    assert out.text.strip(" .").lower() == "left"


def test_text_and_verbose_json(oa):
    with open(REAL[0], "rb") as f:
        text = oa.audio.transcriptions.create(model="tiny.en", file=f, response_format="text")
    assert text.strip(" .\n").lower() == "left"
    with open(REAL[0], "rb") as f:
        v = oa.audio.transcriptions.create(model="whisper-1", file=f, response_format="verbose_json",
                                           timestamp_granularities=["word"])
    assert v.text.strip(" .").lower() == "left" and v.language == "english" and 0.5 < v.duration <= 1.1
    assert [w.word.lower() for w in v.words] == ["left"] and v.words[0].end <= v.duration + 0.05


def test_errors_come_back_as_openai_errors(oa):
    with pytest.raises(openai.BadRequestError) as e:
        oa.audio.transcriptions.create(model="gpt-4o-transcribe", file=open(REAL[0], "rb"))
    assert "ASR_006" in str(e.value)
    with pytest.raises(openai.UnprocessableEntityError):
        oa.audio.transcriptions.create(model="whisper-1", file=("x.wav", b"RIFF" + b"\0" * 100))
