import msgspec
import pytest
from hypothesis import given, settings, strategies as st

from vta_runtime.messages.core import Furniture, Place, WorldObject, WorldState
from vta_runtime.understanding import DialogContext, Parser


def act(parser, text, **kw):
    r = parser.parse(text, **kw)
    assert r.outcome == "act", (text, r.outcome, r.reply)
    return r


@pytest.mark.parametrize("text,intent,slots", [
    ("go to the kitchen", "navigate", {"location": "kitchen"}),
    ("um, could you head over to the kitchen?", "navigate", {"location": "kitchen"}),
    ("move forward two meters", "move", {"direction": "forward", "distance_m": 2.0}),
    ("move forward to meters", "move", {"direction": "forward", "distance_m": 2.0}),
    ("move back 50 centimeters", "move", {"direction": "backward", "distance_m": 0.5}),
    ("step left half a meter", "move", {"direction": "left", "distance_m": 0.5}),
    ("go forward 1.5 m", "move", {"direction": "forward", "distance_m": 1.5}),
    ("move forward", "move", {"direction": "forward", "distance_m": 1.0}),
    ("turn right ninety degrees", "turn", {"direction": "right", "angle_deg": 90.0}),
    ("turn left", "turn", {"direction": "left", "angle_deg": 90.0}),
    ("turn around", "turn", {"direction": "left", "angle_deg": 180.0}),
    ("pick up the red cup", "pick", {"object": "cup", "color": "red"}),
    ("grab the water bottle", "pick", {"object": "water bottle"}),
    ("find the green ball", "find", {"object": "ball", "color": "green"}),
    ("look at me", "look_at", {"target": "user"}),
    ("follow me", "follow", {"target": "user"}),
    ("wave", "gesture", {"name": "wave"}),
    ("say good morning", "say", {"text": "good morning"}),
    ("stop", "stop", {}), ("pause", "pause", {}), ("resume", "resume", {}),
    ("go home", "return_home", {}), ("status report", "status", {}),
])
def test_canonical_intents_and_slots(parser, text, intent, slots):
    r = act(parser, text)
    assert r.intent == intent
    assert r.slots == slots
    assert r.to_json()["plan"] == r.plan and r.plan


@pytest.mark.parametrize("text,slots", [
    ("go to the kitchin", {"location": "kitchen"}),
    ("go too the kitchen", {"location": "kitchen"}),
    ("go to the living rum", {"location": "living room"}),
    ("kitchen go to", {"location": "kitchen"}),
])
def test_asr_errors_still_understood(parser, text, slots):
    r = parser.parse(text)
    assert r.outcome in ("act", "confirm") and r.intent == "navigate" and r.slots == slots, r


def test_near_miss_object_words(parser):
    r = parser.parse("pick up the red cop")
    assert r.outcome in ("act", "confirm") and r.slots == {"object": "cup", "color": "red"}
    r = parser.parse("brink me the blew book")
    assert r.intent == "bring" and r.slots["object"] == "book" and r.slots["color"] == "blue"


def test_asr_alternatives_are_used(parser):
    r = parser.parse("go to the chicken sink", alternatives=["go to the kitchen sink", "go to the kitchen"])
    assert r.outcome == "act" and r.slots == {"location": "kitchen"}


def test_speech_that_means_nothing_is_never_acted_on_through_another_reading(parser):
    # tiny.en's n-best for a remark at 12 dB (benchmarks/speech_eval.py): the second reading is a command, the heard one
    # is none: the robot asks, it does not pick anything up
    r = parser.parse("It's cold in the hallway.", alternatives=["It's golden in the hallway.", "It is holding the hallway."])
    assert r.outcome == "reject", r.reply  # ("is holding": said of something, no command in any reading)
    r = parser.parse("It's cold in the hallway.", alternatives=["It's golden in the hallway.", "Go to the hallway."])
    assert r.outcome == "confirm" and r.reply.startswith("Did you mean")
    # one word that another reading of the sound hears as no command (a Speech Commands "house"): asked; a stop never
    assert parser.parse("Pause.", alternatives=["House."]).outcome == "confirm"
    assert parser.parse("Pause.", alternatives=["Pause"]).outcome == "act"
    assert parser.parse("Stop.", alternatives=["Top."]).outcome == "act"


@pytest.mark.parametrize("alternatives,outcome", [
    (["Pause", "pause!", "PAUSE."], "act"),            # every reading hears the same word: done
    (["Pause.", "Pouse", "Pause. Hose."], "confirm"),  # another spelling, or more words, in the n-best: asked
    (["Paws."], "confirm"),
])
def test_one_word_is_acted_on_only_when_every_reading_hears_it(parser, alternatives, outcome):
    assert parser.parse("Pause.", asr_confidence=0.9, alternatives=alternatives).outcome == outcome


@pytest.mark.parametrize("alternatives", [["Top.", "Stomp.", "Stop it now."], ["Duff.", "Up."], []])
def test_a_stop_is_never_questioned_whatever_the_other_readings(parser, alternatives):
    for said in ("Stop.", "Halt!", "Hold."):  # ("hold" is no stop word: it reads as a stop)
        r = parser.parse(said, asr_confidence=0.9, alternatives=alternatives + ["Pause."])
        assert (r.outcome, r.intent) == ("act", "stop")


def test_a_word_in_doubt_is_asked_about_as_heard_not_replaced_by_a_rescored_sentence(parser):
    r = parser.parse("Wave.", asr_confidence=0.8, alternatives=["Wave", "Wait."], rescored=[("Take a bow.", 0.5)])
    assert (r.outcome, r.intent, r.slots) == ("confirm", "gesture", {"name": "wave"})
    # but a stop the sound backs is done at once: a stop is never weakened
    r = parser.parse("Pause.", asr_confidence=0.8, alternatives=["Hold.", "Palt."], rescored=[("Halt.", 0.5)])
    assert (r.outcome, r.intent) == ("act", "stop")


def test_an_unsure_reading_of_another_sound_asks_no_question_of_its_own(parser):
    # seen on the robot's own espeak voice saying "go to the kitchen" (tiny.en, confidence 0.25): refused as unsure, the
    # n-best's "Built on the kitchen." asked "What should I put there?", a question about something nobody said
    heard = dict(asr_confidence=0.246, alternatives=["Built on the kitchen.", "Note on the kitchen."])
    r = parser.parse("Go to the kitchen.", **heard)
    assert r.outcome == "reject" and r.intent == "navigate", (r.outcome, r.intent, r.reply)
    assert parser.parse("Go to the kitchen.", **{**heard, "asr_confidence": 0.5}).outcome == "confirm"
    # the transcript's own open question is still asked
    assert parser.parse("put the cup", asr_confidence=0.9).outcome == "clarify"


def test_low_asr_confidence_asks_or_rejects(parser):
    assert parser.parse("go to the kitchen", asr_confidence=0.4).outcome == "confirm"
    assert parser.parse("go to the kitchen", asr_confidence=0.1).outcome == "reject"
    assert parser.parse("go to the kitchen", asr_confidence=0.95).outcome == "act"


def test_multi_step_utterances_become_an_ordered_plan(parser):
    r = act(parser, "go to the kitchen and then wave")
    assert [s["action"] for s in r.plan] == ["navigate", "gesture"]
    assert r.plan[0]["location"] == "kitchen"
    r = act(parser, "move forward two meters then turn left")
    assert r.plan == [{"action": "move", "direction": "forward", "distance_m": 2.0},
                      {"action": "turn", "direction": "left", "angle_deg": 90.0}]


def test_bring_expands_into_a_fetch_plan(parser):
    r = act(parser, "bring me a glass of water")
    assert r.intent == "bring" and r.slots == {"object": "glass", "recipient": "user"}
    assert r.plan == [{"action": "navigate", "location": "kitchen table"},
                      {"action": "pick", "object": "glass", "color": ""},
                      {"action": "navigate", "location": "user"},
                      {"action": "give", "recipient": "user"}]


def test_two_cups_means_asking_which(parser):
    r = parser.parse("pick up the cup")
    assert r.outcome == "clarify" and r.missing == ["color"]
    assert r.reply == "The red cup or the blue cup?"


def test_missing_slot_asks_only_for_it(parser):
    r = parser.parse("go")
    assert r.outcome == "clarify" and r.missing == ["location"] and r.reply == "Where should I go?"
    r = parser.parse("turn")
    assert r.missing == ["direction"] and "left or right" in r.reply


def test_unknown_value_lists_what_is_known(parser):
    r = parser.parse("go to the garage")
    assert r.outcome == "clarify"
    assert r.reply.startswith("I don't know a place called 'garage'. I know: kitchen, living room")


@pytest.mark.parametrize("text", ["do a backflip", "how are you", "I'd like a large latte with oat milk",
                                  "the kitchen is nice", "don't go to the kitchen", "tell me a story",
                                  "what time does the bakery open", "kitchen"])
def test_out_of_scope_is_rejected_with_examples(parser, text):
    r = parser.parse(text)
    assert r.outcome != "act" and not r.plan
    if text not in ("do a backflip",):
        assert r.outcome == "reject" and "for example" in r.reply


def test_limits_follow_the_risk_class(parser):
    r = parser.parse("move forward 500 meters")
    assert r.outcome == "reject" and "20" in r.reply and not r.plan
    r = parser.parse("move forward 5 meters")
    assert r.outcome == "confirm" and r.plan[0]["distance_m"] == 5.0


def test_references_resolve_from_history(parser):
    ctx = DialogContext()
    act(parser, "pick up the red cup", context=ctx)
    r = act(parser, "pick up the other one", context=ctx)
    assert r.plan == [{"action": "pick", "object": "cup", "color": "blue"}]
    r = act(parser, "bring it to me", context=ctx)
    assert r.plan[1] == {"action": "pick", "object": "cup", "color": "blue"}
    act(parser, "go to the bedroom", context=ctx)
    assert act(parser, "go there", context=ctx).slots == {"location": "bedroom"}


def test_it_resolves_to_the_held_object(parser):
    ws = _world(held="blue book")
    parser.update_world(ws)
    r = act(parser, "put it on the sofa", context=DialogContext())
    assert r.plan == [{"action": "place", "target": "sofa"}] and r.slots["object"] == "book"


def _world(held="", extra_room=None):
    places = {n: Place(room=n) for n in ["kitchen", "living room", "bedroom"]}
    if extra_room:
        places[extra_room] = Place(room=extra_room)
    return WorldState(
        places=places,
        furniture={"sofa": Furniture(room="living room"), "kitchen counter": Furniture(room="kitchen")},
        objects={"red cup": WorldObject(kind="cup", color="red", room="kitchen", on="kitchen counter"),
                 "blue book": WorldObject(kind="book", color="blue", room="living room", held=held == "blue book")},
        held_object=held)


def test_a_room_added_to_the_scene_is_speakable(parser):
    assert parser.parse("go to the garage").outcome == "clarify"
    parser.update_world(msgspec.msgpack.decode(msgspec.msgpack.encode(_world(extra_room="garage")), type=WorldState))
    r = act(parser, "go to the garage")
    assert r.slots == {"location": "garage"}
    # with only one cup in this world there is nothing to ask
    assert act(parser, "pick up the cup").plan == [{"action": "pick", "object": "cup", "color": "red"}]


@pytest.mark.parametrize("text", ["", "   ", "x" * 10_000, "🤖🤖 ñ ü \u202e\u0000", "[go, $location:location] (to)",
                                  "$object:object", "go to the " * 300, "1e308 meters forward", "move forward -5 meters",
                                  "turn 99999999999999999999 degrees", None, 42])
def test_bad_input_gives_a_clear_outcome(parser, text):
    r = parser.parse(text)
    assert r.outcome in ("act", "confirm", "clarify", "reject")
    assert r.outcome != "act" or text is not None
    assert isinstance(r.reply, str) and r.reply


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=120))
def test_parser_never_raises(text):
    p = _shared()
    r = p.parse(text, context=DialogContext(), asr_confidence=0.9, alternatives=[text[::-1]])
    j = r.to_json()
    assert j["outcome"] in ("act", "confirm", "clarify", "reject")
    assert 0.0 <= j["confidence"] <= 1.0
    assert set(j) == {"outcome", "intent", "slots", "plan", "confidence", "reply"}


_P = []


def _shared():
    if not _P:
        _P.append(Parser("home_robot"))
    return _P[0]


# ---- ASR-error gaps closed for `vta eval` (issue 4 remainder) -------------------------------------------
def test_bick_up_the_red_cop_is_picking_the_red_cup(parser):
    r = parser.parse("bick up the red cop")
    assert r.outcome in ("act", "confirm") and r.intent == "pick"
    assert r.slots == {"object": "cup", "color": "red"}


@pytest.mark.parametrize("heard,slots", [
    ("Be cup, the red cup.", {"object": "cup", "color": "red"}),  # tiny.en on espeak's "pick up the red cup"
    ("Beacop, the red cup.", {"object": "cup", "color": "red"}),
    ("Be cut the glass", {"object": "glass"}),
])
def test_a_misheard_opening_phrase_is_recovered_but_only_confirmed_at_low_asr_confidence(parser, heard, slots):
    r = parser.parse(heard, asr_confidence=0.6)
    assert r.intent == "pick" and r.slots == slots
    assert r.outcome == "confirm"  # a repaired sentence at poor ASR confidence is asked about, not acted on


@pytest.mark.parametrize("text", ["bedroom", "who are you", "be happy", "I saw a cop", "beacon the red cup"])
def test_sound_alike_repair_does_not_invent_commands(parser, text):
    assert parser.parse(text).outcome != "act"


def test_asr_commas_do_not_split_one_command(parser):
    r = parser.parse("Pick up, the red cup.")
    assert (r.outcome, r.intent, r.slots) == ("act", "pick", {"object": "cup", "color": "red"})
    r = parser.parse("Move forward, two meters.")
    assert r.slots == {"direction": "forward", "distance_m": 2.0}
    two = parser.parse("go to the kitchen, and wave")  # a real second step still is one
    assert [s["action"] for s in two.plan] == ["navigate", "gesture"]


def test_a_described_object_is_looked_for_when_the_world_cannot_tell(parser):
    # the domain's default world lists names, not masses: the robot picks the heaviest when it sees them
    r = parser.parse("bring me the heaviest object")
    assert r.outcome == "act" and r.slots["superlative"] == "heaviest"
    assert {"action": "pick", "superlative": "heaviest"} in r.plan and r.plan[-1]["action"] == "give"


def test_a_question_about_what_the_robot_did_is_no_command_to_do_it(parser):
    # seen through `vta parse`: "where did you put the red cup" asked "Where should I put it?"; "did you bring the
    # cup" asked which cup to bring
    r = parser.parse("where did you put the red cup")
    assert (r.outcome, r.intent, r.slots) == ("act", "find", {"object": "cup", "color": "red"})  # as "where is"
    assert parser.parse("where have you left my keys").slots == {"object": "keys"}
    for text in ("did you bring the cup", "what did you take", "why did you stop"):
        r = parser.parse(text)
        assert r.outcome == "reject" and not r.plan and "what I did" in r.reply, (text, r.outcome, r.reply)
    assert parser.parse("could you bring me the red cup").outcome == "act"  # a polite command is still one


def test_one_unit_is_said_in_the_singular(parser):
    assert parser.parse("go forward 1 meter").reply == "Moving forward 1 meter."
    assert parser.parse("turn left one degree").reply == "Turning left 1 degree."
    assert parser.parse("go forward 2 meters").reply == "Moving forward 2 meters."


def test_a_count_is_heard_one_hand_carries_one_thing(parser):
    # seen through `vta parse`: "bring me 3 apples" with one apple in the home fetched it without a word
    r = parser.parse("give me 2 books")  # one book in this world
    assert r.outcome == "confirm" and "I see only one book" in r.reply, r.reply
    assert r.plan and r.act_reply == "Bringing the blue book to you."  # what "yes" says and does
    r = parser.parse("pick up two cups")
    assert r.outcome == "clarify" and r.reply.startswith("I can carry one thing at a time"), r.reply
    assert set(r.choices) == {"red", "blue"} and not r.plan
    assert parser.parse("bring me both cups").reply.startswith("I can carry one thing at a time")
    assert parser.parse("bring me the blue book").outcome == "act"  # no count: as before
    # seen through `vta parse`: "two of the cups" was "an object called '2 of cups'"; "two red cups" fetched one
    assert parser.parse("bring me two of the cups").reply.startswith("I can carry one thing at a time")
    for said in ("bring me two red cups", "bring me two of the red cups"):
        r = parser.parse(said)
        assert r.outcome == "confirm" and "I see only one red cup" in r.reply, (said, r.reply)
    r = parser.parse("bring me one of the red cups")
    assert r.outcome == "act" and r.plan[1] == {"action": "pick", "object": "cup", "color": "red"}, r.reply
    assert parser.parse("bring me one of the cups").outcome == "clarify"  # which one


def test_a_verb_said_of_something_is_no_command(parser):
    # espeak OOD at 12 dB (benchmarks/speech_eval.py): "My keys are served with it" was acted on as "bring the keys"
    assert parser.parse("My keys are served with it.").outcome == "reject"
    assert parser.parse("serve me the keys").outcome in ("act", "confirm", "clarify")
    assert parser.parse("bring me the keys").outcome == "act"
