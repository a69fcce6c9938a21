"""Grammar candidates for misheard transcripts, and how the parser uses the ones the ASR scored against the audio."""
import math

import pytest

from vta_runtime.understanding.candidates import GrammarCandidates


@pytest.fixture(scope="module")
def grammar(domain):
    from vta_runtime.understanding import Parser

    return GrammarCandidates(Parser(domain))


@pytest.mark.parametrize("heard, meant", [
    ("Rotate right high-tided breeze", "Rotate right 90 degrees."),  # the number itself was lost
    ("Ramp the water bottle.", "Grab the water bottle."),  # a misheard verb
    ("Flash the blue book.", "Fetch the blue book."),
    ("Pick up the new cup.", "Pick up the blue cup."),  # a misheard color
    ("Walk to the bat room.", "Walk to the bathroom."),
    ("Take a blow", "Take a bow."),  # said back with its article, as Whisper writes it
    ("Macup", "Back up."),
    ("Put the lights on the desk.", "Put the glass on the desk."),
])
def test_the_meant_sentence_is_among_the_candidates_of_a_misheard_one(grammar, heard, meant):
    assert meant in grammar.candidates([heard])


def test_candidates_are_complete_grammar_sentences(grammar, parser):
    for c in grammar.candidates(["Rotate right high-tided breeze", "Ramp the water bottle."]):
        assert parser.parse(c).understood, c


def test_no_rescoring_for_an_exact_command_or_a_negated_one(grammar):
    assert grammar.for_rescoring(["Go to the kitchen."]) == []
    assert grammar.for_rescoring(["Don't ramp the water bottle."]) == []
    assert grammar.for_rescoring(["Ramp the water bottle."])


@pytest.mark.parametrize("junk", [None, [], [None, 3, ""], ["\u202e\u0000" * 50], ["word " * 500], [b"bytes"]])
def test_junk_hypotheses_give_no_candidates_and_no_crash(grammar, junk):
    assert grammar.candidates(junk) == [] or all(isinstance(c, str) for c in grammar.candidates(junk))
    assert isinstance(grammar.for_rescoring(junk), list)


def test_a_sentence_that_explains_the_sound_as_well_as_the_transcript_is_acted_on(parser):
    p = parser.parse("Ramp the water bottle.", asr_confidence=0.8, rescored=[("Grab the water bottle.", 0.05)])
    assert (p.outcome, p.intent, p.slots) == ("act", "pick", {"object": "water bottle"})


def test_a_weaker_sentence_is_only_asked_about(parser):
    p = parser.parse("Ramp the water bottle.", asr_confidence=0.8, rescored=[("Grab the water bottle.", -0.3)])
    assert p.outcome == "confirm" and p.intent == "pick" and "grab" in p.reply.lower() or "pick" in p.reply.lower()


def test_a_sentence_far_below_the_transcript_is_ignored(parser):
    p = parser.parse("Tell me a story.", asr_confidence=0.9, rescored=[("Take a bow.", -3.5)])
    assert p.outcome == "reject"


def test_rescored_sentences_never_undo_a_negation(parser):
    p = parser.parse("Don't grab the water bottle.", rescored=[("Grab the water bottle.", 0.5)])
    assert p.outcome != "act" and not p.plan


def test_an_exact_transcript_is_not_replaced(parser):
    p = parser.parse("Go to the kitchen.", rescored=[("Go to the bedroom.", 0.5)])
    assert p.slots == {"location": "kitchen"}


@pytest.mark.parametrize("bad", [[("Grab the water bottle.", math.nan)], [("Grab the water bottle.", "x")],
                                 [(None, None)], [("x",)], "not a list", [("Grab the water bottle.", math.inf)] * 500])
def test_malformed_rescored_lists_never_crash_or_act_on_nan(parser, bad):
    p = parser.parse("Ramp the water bottle.", rescored=bad)
    if bad and isinstance(bad, list) and bad[0] and isinstance(bad[0], tuple) and len(bad[0]) == 2 \
            and bad[0][1] is not None and not isinstance(bad[0][1], str) and math.isnan(bad[0][1]):
        assert p.outcome != "act"


def test_stops_are_never_rescored(grammar):
    assert grammar.for_rescoring(["Stop."]) == []
    assert grammar.for_rescoring(["Stop stop."]) == []
