"""Shared fixtures for hearing tests: one loaded tiny.en Transcriber and StopSpotter per session."""
from pathlib import Path
import re

import numpy as np
import pytest

from vta_runtime.hearing import AsrSettings, Endpointer, StopSpotter, Transcriber, load_audio

DATA = Path(__file__).resolve().parents[1] / "data" / "speech_commands"
ROBOT_WORDS = ["stop", "go", "left", "right", "yes", "no"]
# The bias prompt a robot with these words in its grammar would use.
COMMAND_PROMPT = "Stop. Go. Turn left. Turn right. Yes. No."


def words_of(text: str) -> list[str]:
    return re.sub(r"[^a-z' ]+", " ", text.lower()).split()


def clips(word: str) -> list[tuple[str, np.ndarray]]:
    return [(p.name.split("_")[0], load_audio(p)) for p in sorted((DATA / word).glob("*.wav"))]


def utterances(ep: Endpointer, x: np.ndarray, chunk: int = 1000) -> list:
    """Stream x (with 0.5 s of silence each side) through a fresh endpointer; return the 'end' events."""
    ep.reset()
    pad = np.zeros(8000, np.float32)
    y = np.concatenate([pad, x, pad])
    ev = []
    for i in range(0, y.size, chunk):
        ev += ep.feed(y[i:i + chunk])
    ev += ep.flush()
    return [e for e in ev if e.kind == "end"]


@pytest.fixture(scope="session")
def transcriber():
    tr = Transcriber(AsrSettings()).load()
    tr.set_bias(prompt=COMMAND_PROMPT)
    return tr


@pytest.fixture(scope="session")
def spotter():
    return StopSpotter().load()


@pytest.fixture()
def endpointer():
    return Endpointer()
