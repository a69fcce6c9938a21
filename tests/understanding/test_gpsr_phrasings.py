"""GPSR-style commands (RoboCup@Home): named people, described objects, more ways to say bring/find/follow."""
from importlib import resources

import pytest
import yaml

from vta_runtime.messages.core import Furniture, Place, WorldObject, WorldState
from vta_runtime.understanding import Parser
from vta_runtime.understanding.vocabulary import WorldObjectView, WorldView


@pytest.fixture
def arena(domain):
    """A small GPSR-like arena with two known people."""
    w = WorldView(places={"kitchen": "kitchen", "living room": "living room"},
                  furniture={"fridge": "kitchen", "sofa": "living room", "counter": "kitchen"},
                  people={"jamie": "", "alex": "living room"})
    for name, room, on in [("coke", "kitchen", "fridge"), ("apple", "kitchen", "counter"),
                           ("chips", "living room", "sofa"), ("tray", "kitchen", "counter")]:
        w.objects[name] = WorldObjectView(name, name, "", room, on)
    p = Parser(domain)
    p.update_world(w)
    return p


def test_bring_to_a_known_person(arena):
    r = arena.parse("bring the coke to Jamie")
    assert (r.outcome, r.intent, r.slots["recipient"], r.slots["object"]) == ("act", "bring", "jamie", "coke")
    assert r.plan[-2:] == [{"action": "navigate", "location": "jamie"}, {"action": "give", "recipient": "jamie"}]
    assert "Jamie" in r.reply and "the jamie" not in r.reply


@pytest.mark.parametrize("text", ["give the apple to Alex", "hand Jamie the chips from the sofa",
                                  "could you retrieve the coke for me", "serve Jamie the apple"])
def test_more_ways_to_say_bring(arena, text):
    r = arena.parse(text)
    assert (r.outcome, r.intent) == ("act", "bring"), (text, r.outcome, r.reply)


def test_where_the_recipient_is_is_kept(arena):
    r = arena.parse("take the apple to Jamie who is at the sofa")
    assert (r.outcome, r.intent) == ("act", "bring")
    assert r.slots["recipient"] == "jamie" and r.slots["recipient_location"] == "sofa"


def test_an_unknown_name_is_not_acted_on(arena):
    assert arena.parse("bring the coke to Jordan").outcome != "act"
    assert arena.parse("follow Jordan").outcome != "act"


@pytest.mark.parametrize("text,source,destination", [("follow Alex", None, None), ("Trail behind Jamie.", None, None),
                                                      ("follow Jamie from the sofa to the kitchen", "sofa", "kitchen")])
def test_follow_a_named_person(arena, text, source, destination):
    r = arena.parse(text)
    assert (r.outcome, r.intent, r.slots["target"]) == ("act", "follow", text.split()[-1 if not source else 1].strip(".").lower())
    assert r.slots.get("source") == source and r.slots.get("destination") == destination
    assert r.reply.startswith("Following ") and "the alex" not in r.reply


@pytest.mark.parametrize("text,who,source,destination", [
    ("Help Jamie navigate from the fridge to the sofa", "jamie", "fridge", "sofa"),  # was: go to the fridge
    ("Help Alex get from the counter to the sofa, please.", "alex", "counter", "sofa"),
    ("Help Jamie find his way from the counter to the sofa.", "jamie", "counter", "sofa"),
    ("guide Jamie from the fridge back to here", "jamie", "fridge", "user"),
    ("escort Jamie from the fridge to me", "jamie", "fridge", "user"),
    ("Jamie is at the fridge. Please show her where the sofa is.", "jamie", "fridge", "sofa"),
])
def test_guiding_a_person_from_one_place_to_another(arena, text, who, source, destination):
    """GPSR paraphrases people wrote: 'help P navigate/get/find his way', 'back to here', 'to me', 'show her where
    X is' take the person from the first place to the second (they asked where, or went to the first)."""
    r = arena.parse(text)
    assert (r.outcome, r.intent, r.slots["target"]) == ("act", "guide", who), (text, r.reply)
    assert (r.slots.get("source"), r.slots.get("destination")) == (source, destination), (text, r.slots)
    assert r.plan[-1] == {"action": "guide", "target": who, "destination": destination}
    assert r.reply.endswith(" to you." if destination == "user" else f" to the {destination}.")


@pytest.mark.parametrize("text", ["help Alex get the coke", "help Alex find the coke"])
def test_helping_someone_to_a_thing_is_no_guiding_them(arena, text):
    r = arena.parse(text)
    assert r.plan[-1:] != [{"action": "guide", "target": "alex", "destination": "coke"}] and \
        not any(st.get("action") == "navigate" and st.get("location") == "coke" for st in r.plan), (text, r.plan)


@pytest.mark.parametrize("text,pick", [
    ("bring me the heaviest object", {"superlative": "heaviest"}),
    ("Bring me the smallest object on the sofa", {"superlative": "smallest", "source": "sofa"}),
    ("bring me the object on top of the chips in the living room", {"relation": "on_top_of", "reference": "chips"}),
    ("Bring me the item to the left of the fridge", {"superlative": "leftmost", "source": "fridge"})])
def test_described_objects_are_looked_for_where_the_world_cannot_tell(arena, text, pick):
    # the arena world lists names, not what is where or how heavy: the robot picks the one described when it sees them
    r = arena.parse(text)
    assert (r.outcome, r.intent) == ("act", "bring"), (text, r.outcome, r.reply)
    step = next(s for s in r.plan if s["action"] == "pick")
    assert {k: step.get(k) for k in pick} == pick and not step.get("object")
    assert r.plan[-1] == {"action": "give", "recipient": "user"}


def test_a_person_is_not_mistaken_for_a_similar_object(domain):
    w = WorldView(places={"kitchen": "kitchen"}, people={"tracy": ""})
    w.objects["tray"] = WorldObjectView("tray", "tray", "", "kitchen", "")
    p = Parser(domain)
    p.update_world(w)
    r = p.parse("find Tracy")
    assert r.intent == "find_person" and r.slots.get("target") == "tracy" and r.slots.get("object") != "tray"
    assert p.parse("find the tray").slots["object"] == "tray"


@pytest.mark.parametrize("text", ["Is there a coke in the kitchen", "tell me where the apple is in the kitchen",
                                  "locate the chips that is in the living room"])
def test_more_ways_to_say_find(arena, text):
    r = arena.parse(text)
    assert (r.outcome, r.intent) == ("act", "find"), (text, r.outcome, r.reply)


def test_people_from_the_domain_survive_a_world_state(tmp_path):
    """Names listed in the domain's world_defaults stay speakable when the scene's WorldState (no people) arrives."""
    raw = yaml.safe_load((resources.files("vta_runtime.understanding") / "domains" / "home_robot.yaml").read_text())
    raw["world_defaults"]["people"] = {"Jamie": {"room": "kitchen"}}
    f = tmp_path / "household.yaml"
    f.write_text(yaml.safe_dump(raw))
    p = Parser(str(f))
    assert p.parse("follow Jamie").slots == {"target": "jamie"}
    p.update_world(WorldState(places={"kitchen": Place(room="kitchen")}, furniture={"table": Furniture(room="kitchen")},
                              objects={"red cup": WorldObject(kind="cup", color="red", room="kitchen", on="table")}))
    r = p.parse("bring the red cup to Jamie")
    assert (r.outcome, r.slots["recipient"]) == ("act", "jamie")


def test_no_people_in_the_default_home(parser):
    # the shipped domain knows nobody by name: "follow Alex" is not acted on
    assert parser.parse("follow Alex").outcome != "act"
    assert parser.parse("follow me").slots == {"target": "user"}
