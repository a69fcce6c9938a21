"""Repairs of what Whisper tiny.en really heard from espeak in benchmarks/speech_eval.py, and the guards that keep
those repairs from acting on something nobody said."""
import hypothesis
import pytest
from hypothesis import strategies as st

from vta_runtime.understanding import Parser, ParserSettings


@pytest.mark.parametrize("heard,intent,slots", [
    ("Walk to the madroom", "navigate", {"location": "bedroom"}),  # closed set of places, by sound
    ("go turn the kitchen", "navigate", {"location": "kitchen"}),  # "to" misheard as a stray word
    ("Put the glass on the disk", "place", {"object": "glass", "target": "desk"}),
    ("Ramp the water bottle.", "pick", {"object": "water bottle"}),  # misheard verb, loosely
    ("Ramp the Walker model.", "pick", {"object": "water bottle"}),
    ("Macup", "move", {"direction": "backward", "distance_m": 1.0}),  # a lone word with the same sound
    ("Take a move", "gesture", {"name": "bow"}),  # a bare value expression, by the sound of the whole
    ("Add your head.", "gesture", {"name": "nod"}),
    ("Where is the blue board", "find", {"object": "book", "color": "blue"}),  # among the blue things
])
def test_loose_repairs_are_confirmed_never_acted_on(parser, heard, intent, slots):
    # even at full ASR confidence: the robot asks "Did you mean ...?" before it moves
    r = parser.parse(heard, asr_confidence=1.0)
    assert (r.outcome, r.intent, r.slots) == ("confirm", intent, slots), r.reply
    assert r.reply.startswith("Did you mean")


@pytest.mark.parametrize("heard,distance", [
    ("Step left half a meager.", 0.5), ("Step left. Have a meter.", 0.5), ("move left 50 centenigers", 0.5),
    ("move left one meeter", 1.0), ("Step left, have a meager.", 0.5),
])
def test_misheard_units_after_a_number(parser, heard, distance):
    r = parser.parse(heard)
    assert (r.outcome, r.intent, r.slots) == ("act", "move", {"direction": "left", "distance_m": distance})


def test_a_real_word_after_a_number_is_no_unit(parser):
    assert parser.normalize("wait five minutes") == ["wait", "5", "minutes"]
    assert parser.parse("move for five minutes").outcome != "act"


@pytest.mark.parametrize("heard,actions", [
    ("Go to the kitchen and men wave.", ["navigate", "gesture"]),  # "then" misheard
    ("Move forward two meters. Nem turn left.", ["move", "turn"]),
    ("Turn right. Don ride", ["turn"]),  # the recognizer ran on, repeating the start garbled
])
def test_misheard_step_words_and_echoes(parser, heard, actions):
    r = parser.parse(heard)
    assert r.outcome == "act" and [s["action"] for s in r.plan] == actions


@pytest.mark.parametrize("text", [
    "go to the car", "go to the garage", "take a break", "take a look", "nobody", "who are you",
    "make up your mind", "clean the kitchen", "go to the kitchen and then who are you", "move for five minutes",
])
def test_loose_matching_does_not_act_on_what_was_not_said(parser, text):
    assert parser.parse(text, asr_confidence=1.0).outcome != "act"


def test_a_clipped_dont_is_a_negation(parser):
    assert parser.parse("Don go to the kitchen").outcome == "reject"  # tiny.en drops the "'t"


def test_hold_alone_stops_hold_with_an_object_picks(parser):
    assert parser.parse("Hold.").intent == "stop"
    assert parser.parse("hold the red cup").intent == "pick"


def test_an_alternative_wins_when_the_best_transcript_means_nothing(parser):
    r = parser.parse("Pick up the men's cup", asr_confidence=0.8, alternatives=["Pick up the red cup"])
    assert r.outcome == "act" and r.intent == "pick" and r.slots == {"object": "cup", "color": "red"}


def test_alternatives_never_drop_a_negation(parser):
    r = parser.parse("Don't go to the kitchen.", alternatives=["Dont go to location.", "Go to the kitchen."])
    assert r.outcome == "reject"
    # the best reading lacks the negation, another has it: the robot asks instead of going
    r = parser.parse("Go to the kitchen", alternatives=["Don't go to the kitchen"])
    assert r.outcome == "confirm" and r.intent == "navigate"


def test_an_alternative_far_from_the_best_transcript_is_not_tried(parser):
    assert parser.parse("Call my mom", alternatives=["Call my mum", "Go home."]).outcome == "reject"


def test_the_blue_one_stays_an_answer(parser):
    assert parser.parse("the blue one").outcome != "act"


def test_loose_matching_follows_the_world(parser):
    from vta_runtime.messages.core import Place, WorldState

    parser.update_world(WorldState(places={"pantry": Place(room="pantry")}))
    try:
        r = parser.parse("go to the pan tree", asr_confidence=1.0)
        assert (r.outcome, r.slots) == ("confirm", {"location": "pantry"})
        assert parser.parse("go to the country").outcome == "clarify"
    finally:
        parser.update_world(None)


def test_loose_settings_are_honoured():
    strict = Parser(settings=ParserSettings(loose_cutoff=101.0, head_loose_cutoff=101.0))
    assert strict.parse("Walk to the madroom").outcome == "clarify"


_VOCAB = ["go", "to", "the", "kitchen", "madroom", "ramp", "meager", "half", "a", "have", "and", "men", "don",
          "don't", "blue", "board", "take", "move", "2", "fifty", "centenigers", ",", ".", "turn", "right", "ride",
          "nod", "your", "head", "'", "-", "%", "é", "", "one", "of", "up", "macup"]


@hypothesis.settings(max_examples=150, deadline=None, suppress_health_check=[hypothesis.HealthCheck.function_scoped_fixture])
@hypothesis.given(words=st.lists(st.sampled_from(_VOCAB), max_size=14),
                  alts=st.lists(st.one_of(st.text(max_size=40), st.none(), st.integers()), max_size=6),
                  conf=st.floats(allow_nan=True, allow_infinity=True))
def test_repairs_never_raise_on_garbled_transcripts(parser, words, alts, conf):
    r = parser.parse(" ".join(words), asr_confidence=conf, alternatives=alts)
    assert r.outcome in ("act", "confirm", "clarify", "reject") and 0.0 <= r.confidence <= 1.0
