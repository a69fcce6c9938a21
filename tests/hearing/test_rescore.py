"""Grammar rescoring on real audio: sentences scored against the sound through the Whisper decoder."""
import numpy as np
import pytest

from vta_runtime.evaluation import bias_for, utterance_audio
from vta_runtime.hearing import AsrSettings, Speaker, Transcriber
from vta_runtime.hearing.commands import synthesize_command
from vta_runtime.understanding import Parser
from vta_runtime.understanding.candidates import GrammarCandidates


@pytest.fixture(scope="module")
def robot_ear():
    """The ASR actor's configuration: beam 5, biased to the home_robot domain, with its grammar candidates."""
    parser = Parser("home_robot")
    tr = Transcriber(AsrSettings(beam_size=5)).load()
    tr.set_bias(prompt=bias_for(parser))
    return tr, parser, GrammarCandidates(parser)


def _speech(text, voice="en-us", rate=160):
    x, _, _ = synthesize_command(text, Speaker(voice, rate), lead_s=0.5, tail_s=0.6)
    return utterance_audio(x)


def test_the_sentence_closest_to_what_was_said_scores_highest(robot_ear):
    tr = robot_ear[0]
    said = ["Turn left.", "Pick up the blue cup.", "Pick up the red cup please."]
    r = tr.transcribe(_speech("pick up the red cup"), rescore=lambda hyps: said)
    assert "red cup" in r.text.lower()
    margins = dict(zip(r.rescored, r.rescored_margins))
    assert r.text not in margins  # the transcript is the reference, never its own candidate
    # one word more ranks above one word wrong; "turn left", nothing like it, last or dropped below the floor
    assert margins["Pick up the red cup please."] > margins["Pick up the blue cup."] > margins.get("Turn left.", -99)
    assert all(m >= tr.settings.rescore_floor for m in r.rescored_margins)
    assert r.rescored_margins == sorted(r.rescored_margins, reverse=True)


def test_a_failing_candidate_callback_costs_only_the_rescoring(transcriber):
    pcm = _speech("turn left")

    def broken(hyps):
        raise RuntimeError("grammar gone")

    r = transcriber.transcribe(pcm, rescore=broken)
    assert "left" in r.text.lower() and r.rescored == []


def test_partials_and_non_speech_are_not_rescored(transcriber):
    calls = []
    r = transcriber.transcribe(np.zeros(16000, np.float32), rescore=lambda h: calls.append(h) or ["Stop."])
    assert not r.is_speech and r.rescored == [] and calls == []
    r = transcriber.transcribe(_speech("turn left"), partial=True, rescore=lambda h: calls.append(h) or ["Stop."])
    assert r.rescored == [] and calls == []


def test_a_misheard_command_is_understood_through_rescoring(robot_ear):
    # espeak's British voice at 140 wpm: tiny.en hears "Ramp the water bottle." (measured); the audio still
    # says "grab", and the rescored sentence wins
    tr, parser, grammar = robot_ear
    r = tr.transcribe(_speech("grab the water bottle", "en", 140), rescore=grammar.for_rescoring)
    p = parser.parse(r.text, asr_confidence=r.confidence, alternatives=r.alternatives,
                     rescored=list(zip(r.rescored, r.rescored_margins)))
    assert p.outcome in ("act", "confirm") and p.intent == "pick" and p.slots == {"object": "water bottle"}, \
        (r.text, r.rescored[:3], r.rescored_margins[:3])


def test_rescoring_does_not_turn_chit_chat_into_a_command(robot_ear):
    tr, parser, grammar = robot_ear
    for text in ("tell me a story", "what time does the bakery open", "I like the kitchen"):
        r = tr.transcribe(_speech(text), rescore=grammar.for_rescoring)
        p = parser.parse(r.text, asr_confidence=r.confidence, alternatives=r.alternatives,
                         rescored=list(zip(r.rescored, r.rescored_margins)))
        assert p.outcome != "act", (text, r.text, r.rescored[:3], r.rescored_margins[:3])


def test_a_clear_command_is_kept_greedy_and_anything_else_goes_to_the_beam(robot_ear):
    # keep_greedy: the greedy transcript of "turn left" is kept (no n-best, no rescoring, what on_text saw); told
    # to go on, the same audio gets the beam's n-best and its rescoring, and on_text sees the beam's result
    tr, parser, grammar = robot_ear
    pcm = _speech("turn left")
    seen, rescored = [], []
    r = tr.transcribe(pcm, rescore=lambda h: rescored.append(h) or ["Turn right."], on_text=seen.append,
                      keep_greedy=lambda res: "left" in res.text.lower())
    assert r.greedy and "left" in r.text.lower() and r.alternatives == [] and rescored == [] and seen == [r]
    seen.clear()
    r = tr.transcribe(pcm, rescore=lambda h: rescored.append(h) or ["Turn right."], on_text=seen.append,
                      keep_greedy=lambda res: False)
    assert not r.greedy and "left" in r.text.lower() and r.alternatives and rescored and seen == [r]


def test_a_failing_keep_greedy_callback_leaves_it_to_the_beam(robot_ear):
    tr = robot_ear[0]

    def broken(res):
        raise RuntimeError("grammar gone")

    r = tr.transcribe(_speech("turn left"), keep_greedy=broken)
    assert not r.greedy and "left" in r.text.lower() and r.alternatives
