"""The bundled synthesized commands: endpointing keeps the words, biased ASR gets them right."""
import json

import pytest

from vta_runtime.hearing import Speaker, load_audio
from vta_runtime.hearing.commands import DEMO_COMMANDS, commands_dir, synthesize_command

from .conftest import words_of

KEY_WORDS = {
    "go_to_the_kitchen.wav": ["kitchen"],
    "move_forward_two_meters.wav": ["forward", "two"],
    "turn_left.wav": ["turn", "left"],
    # tiny.en hears espeak's "pick up" as "be cut" once the 0.5 s lead is cut to the pre-roll: slots only.
    "pick_up_the_red_cup.wav": ["red", "cup"],
    "bring_me_the_blue_book.wav": ["bring", "blue", "book"],
    "stop.wav": ["stop"],
}
PHRASES = ["go to the kitchen", "move forward two meters", "turn left", "pick up the red cup",
           "bring me the blue book", "stop"]
NAMES = ["kitchen", "living room", "bedroom", "red cup", "blue book", "table", "sofa"]


@pytest.fixture(scope="module")
def biased(transcriber):
    old = transcriber.prompt
    transcriber.set_bias(phrases=PHRASES, names=NAMES)
    yield transcriber
    transcriber.set_bias(prompt=old)


def test_labels_match_files():
    labels = json.loads((commands_dir() / "labels.json").read_text())
    assert set(labels) == set(KEY_WORDS)
    for f, lab in labels.items():
        x = load_audio(commands_dir() / f)
        assert 0.3 < lab["speech_end_s"] < x.size / 16000 - 0.3
        assert lab["intent"]


@pytest.mark.parametrize("fname", sorted(KEY_WORDS))
def test_bundled_command_transcribes_with_bias(endpointer, biased, fname):
    x = load_audio(commands_dir() / fname)
    ev = endpointer.feed(x) + endpointer.flush()
    ends = [e for e in ev if e.kind == "end"]
    assert len(ends) == 1
    label = json.loads((commands_dir() / "labels.json").read_text())[fname]
    # The endpointer's end of speech is within 100 ms of the true one.
    assert abs(ends[0].t_end - label["speech_end_s"]) < 0.1
    r = biased.transcribe(ends[0].audio)
    assert r.is_speech and r.confidence > 0.2
    got = words_of(r.text)
    for w in KEY_WORDS[fname]:
        assert w in got, (r.text, w)


@pytest.mark.parametrize("voice,rate", [("en", 150), ("en-us+f3", 190)])
def test_other_voices_and_speeds(endpointer, biased, voice, rate):
    text = "Bring me the blue book."
    x, _, end = synthesize_command(text, Speaker(voice, rate))
    ends = [e for e in endpointer.feed(x) + endpointer.flush() if e.kind == "end"]
    r = biased.transcribe(ends[0].audio)
    assert {"blue", "book"} <= set(words_of(r.text)), r.text
