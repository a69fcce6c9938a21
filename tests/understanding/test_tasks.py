"""Whole tasks in the shipped home's world (people, described objects, questions, compositions, corrections),
read from the world the body publishes: what the parser decides and the plan it makes."""
from __future__ import annotations

import datetime as dt

import msgspec
import pytest

from vta_runtime.sim import HomeSim
from vta_runtime.understanding import Parser, ParserSettings


@pytest.fixture(scope="module")
def home_state():
    return HomeSim().world_state()


def assert_says(parser, said: dict[str, str]) -> None:
    """Each question is answered with exactly that sentence (a say plan)."""
    for text, answer in said.items():
        r = parser.parse(text)
        assert r.plan == [{"action": "say", "text": answer}], (text, r.outcome, r.reply, r.plan)


@pytest.fixture
def home(domain, home_state):
    clock = lambda: dt.datetime(2026, 3, 4, 15, 7)  # noqa: E731  a Wednesday afternoon
    p = Parser(domain, ParserSettings(clock=clock, debug=True))
    p.update_world(home_state)
    return p


def test_superlatives_resolve_against_the_physics(home):
    r = home.parse("bring me the heaviest object on the kitchen counter")
    assert (r.outcome, r.slots["object"]) == ("act", "water bottle")  # 0.3 kg against the glass's 0.1 kg
    assert r.plan[:2] == [{"action": "navigate", "location": "kitchen counter"},
                          {"action": "pick", "object": "water bottle", "color": ""}]
    r = home.parse("what is the smallest thing on the coffee table")
    assert r.plan == [{"action": "say", "text": "The smallest object on the coffee table is the phone."}]


def test_a_tie_is_asked_about(home):
    r = home.parse("bring me the heaviest object on the kitchen table")  # two cups of 0.12 kg
    assert r.outcome == "clarify" and not r.plan and "red cup" in r.reply and "blue cup" in r.reply
    r = home.parse("what is the heaviest object on the kitchen table")
    assert r.plan[-1]["text"] == "The red cup and the blue cup are equally heavy."


def test_left_and_right_as_the_robot_sees_them(home):
    # from the charging station the robot looks west-north-west at the kitchen table: the blue cup (further east)
    # stands to the right of the red one
    assert home.parse("pick up the object to the left of the blue cup").plan[-1] == \
        {"action": "pick", "object": "cup", "color": "red"}
    assert home.parse("pick up the object to the right of the red cup").plan[-1] == \
        {"action": "pick", "object": "cup", "color": "blue"}
    r = home.parse("pick up the object to the left of the red cup")
    assert r.outcome == "reject" and "left of the red cup" in r.reply


def test_counts_are_the_worlds(home):
    assert home.parse("how many cups are on the kitchen table").plan[-1]["text"] == "There are two cups on the kitchen table."
    assert home.parse("how many people are in the living room").plan[-1]["text"] == "There are two people in the living room."
    assert home.parse("how many women are in the bedroom").plan[-1]["text"] == "There is one woman in the bedroom."


def test_people_by_description(home):
    r = home.parse("give the apple to the person in the kitchen who is waving")
    assert r.outcome == "act" and r.slots["recipient"] == "alex"
    assert r.plan[-2:] == [{"action": "navigate", "location": "alex"}, {"action": "give", "recipient": "alex"}]
    r = home.parse("tell the girl in the bedroom what day it is")
    assert r.plan == [{"action": "navigate", "location": "tracy"}, {"action": "say", "text": "Today is Wednesday."}]
    r = home.parse("find the person in the living room")  # Robin and Jamie
    assert r.outcome == "clarify" and "Robin" in r.reply and "Jamie" in r.reply
    r = home.parse("give the apple to the man in the bedroom")
    assert r.outcome == "reject" and r.reply.startswith("I don't see the man")


def test_telling_and_questions(home):
    assert home.parse("what time is it").plan == [{"action": "say", "text": "It is 3:07 PM."}]
    assert home.parse("what day is it tomorrow").plan[-1]["text"] == "Tomorrow is Thursday."
    assert home.parse("what are you holding").plan[-1]["text"] == "I'm not holding anything."
    r = home.parse("who invented the C programming language")
    assert (r.intent, r.plan) == ("answer", [{"action": "say", "text": "Ken Thompson and Dennis Ritchie."}])
    r = home.parse("go to the living room, find a sitting person and answer their question")
    assert r.intent == "answer" and r.plan == [{"action": "navigate", "location": "robin"},
                                               {"action": "say", "text": "Hello Robin, what is your question?"}]
    for text in ("what time does the bakery open", "who are you", "tell me about the kitchen"):
        assert home.parse(text).outcome != "act", text


def test_compositions(home):
    r = home.parse("meet Alex in the kitchen and follow them to the office")
    assert (r.intent, r.plan[-1]) == ("follow", {"action": "follow", "target": "alex", "destination": "office"})
    r = home.parse("take Robin from the living room to the kitchen")
    assert (r.intent, r.plan[-1]) == ("guide", {"action": "guide", "target": "robin", "destination": "kitchen"})
    r = home.parse("find the phone and give it to Jamie")
    assert r.intent == "bring" and r.plan[-1] == {"action": "give", "recipient": "jamie"}
    r = home.parse("bring the red cup to the bedroom")  # Tracy is there
    assert (r.intent, r.slots["recipient"]) == ("bring", "tracy")
    r = home.parse("bring the red cup to the office")  # Morgan is there
    assert r.slots["recipient"] == "morgan"
    r = home.parse("pour the water into the glass")
    assert r.intent == "pour" and r.plan[-1] == {"action": "pour", "target": "glass"}


def test_corrections_cancel_and_stop(home):
    assert home.parse("go to the kitchen, no wait, the bedroom").plan == [{"action": "navigate", "location": "bedroom"}]
    assert home.parse("go to the kitchen, I mean the office").slots == {"location": "office"}
    r = home.parse("bring me the red cup, actually the blue one")
    assert (r.slots["object"], r.slots["color"]) == ("cup", "blue")
    assert home.parse("actually, go to the office").slots == {"location": "office"}
    assert home.parse("cancel that").plan == [{"action": "cancel"}]
    for text in ("stop walking immediately", "ok, halt right there", "go to the kitchen and then freeze",
                 "freeze, robot", "stop going to the kitchen"):
        r = home.parse(text)
        assert (r.outcome, r.intent) == ("act", "stop"), text
    assert home.parse("no don't go to the bedroom").outcome == "reject"  # a negation, not a correction


def test_the_world_decides_only_what_it_knows(domain):
    # names only (the domain's defaults): described objects and people are left to be looked for
    p = Parser(domain, ParserSettings(debug=True))
    r = p.parse("bring me the heaviest object on the kitchen counter")
    assert r.outcome == "act" and {"action": "pick", "superlative": "heaviest", "source": "kitchen counter"} in r.plan


def test_which_person_is_asked_and_the_answer_taken(home):
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    t = d.on_utterance("go to the person in the living room", 0.0)  # Robin and Jamie are there
    assert t.action == "ask" and "Robin" in t.reply and "Jamie" in t.reply
    t = d.on_utterance("Robin", 1.0)
    assert t.action == "execute" and t.plan == [{"action": "navigate", "location": "robin"}]
    t = d.on_utterance("give the phone to the person in the living room", 2.0)
    assert t.action == "ask"
    t = d.on_utterance("jamie", 3.0)
    assert t.action == "execute" and t.plan[-1] == {"action": "give", "recipient": "jamie"}


def test_it_is_what_was_said_before(home):
    from vta_runtime.understanding import DialogContext

    ctx = DialogContext()
    home.parse("pick up the red cup", context=ctx)
    r = home.parse("give it to the person in the kitchen who is waving", context=ctx)
    assert r.outcome == "act" and r.slots["object"] == "cup" and r.slots["color"] == "red"
    assert r.plan[-1] == {"action": "give", "recipient": "alex"}

    home.parse("go to Robin", context=ctx)
    r = home.parse("give her the blue cup", context=ctx)
    assert r.plan[-1] == {"action": "give", "recipient": "robin"}


def test_deeds_in_the_order_they_happen(home):
    # "A after you B": B first; its "it" is the object the main clause names
    r = home.parse("put the apple on the shelf after you get it from the coffee table")
    assert (r.outcome, r.intent) == ("act", "place")
    assert r.plan == [{"action": "navigate", "location": "coffee table"},
                      {"action": "pick", "object": "apple", "color": "red"}, {"action": "place", "target": "shelf"}]
    r = home.parse("before you go to the kitchen bring me the apple")
    assert [s["action"] for s in r.plan] == ["navigate", "pick", "navigate", "give", "navigate"]
    assert r.plan[-1] == {"action": "navigate", "location": "kitchen"}
    r = home.parse("answer Tracy's question after you have found her in the bedroom")
    assert r.plan[0] == {"action": "navigate", "location": "tracy"} and r.plan[-1]["action"] == "say"
    # "I want X, can you get it": one delivery, not a delivery and then a second pick
    r = home.parse("I want the apple from the coffee table, can you get it?")
    assert (r.intent, [s["action"] for s in r.plan]) == ("bring", ["navigate", "pick", "navigate", "give"])


def test_where_things_and_people_are(home):
    assert home.parse("where is Alex").plan == [{"action": "say", "text": "Alex is in the kitchen, by the kitchen table."}]
    assert home.parse("where is the girl in the bedroom").plan[-1]["text"] == "Tracy is in the bedroom, by the bed."
    r = home.parse("tell Robin where the phone is")  # to her, after going to her
    assert r.plan == [{"action": "navigate", "location": "robin"},
                      {"action": "say", "text": "The phone is on the coffee table in the living room."}]
    assert home.parse("where is the phone").plan == [{"action": "find", "object": "phone", "color": ""}]  # looks
    assert home.parse("find two objects in the office").reply == "Looking for two objects in the office."


def test_told_where_the_user_sent_the_robot(home):
    r = home.parse("go to the living room and tell me what objects are there")
    assert r.plan == [{"action": "navigate", "location": "living room"},
                      {"action": "say", "text": "I see the blue book, the apple and the phone."}]
    r = home.parse("go to the office and tell me who is there")
    assert r.plan == [{"action": "navigate", "location": "office"}, {"action": "say", "text": "Morgan is in the office."}]
    r = home.parse("ask the person in the bedroom there name then tell me what it is")  # "there": their
    assert (r.intent, r.slots["about"], r.plan[-1]) == ("tell", "name", {"action": "say", "text": "Tracy is in the bedroom."})
    for text in ("what is it", "tell me what it is", "who is there"):  # nothing said before: not every object
        assert home.parse(text).outcome == "reject", text


def test_whose_question(home):
    prompt = [{"action": "say", "text": "Hello, what is your question?"}]
    assert home.parse("answer a question").plan == prompt  # said alone: the user's
    assert home.parse("answer my question").plan == prompt
    r = home.parse("go to the kitchen and answer a question")  # someone's there: Alex
    assert r.plan == [{"action": "navigate", "location": "alex"},
                      {"action": "say", "text": "Hello Alex, what is your question?"}]


def test_the_table_is_the_one_the_command_places(home):
    # two tables (kitchen, coffee): the room said, or where the named things are, picks one; where things go, ask
    assert home.parse("how many cups are on the table").plan[-1]["text"] == "There are two cups on the kitchen table."
    assert home.parse("bring me the apple from the table").plan[0] == {"action": "navigate", "location": "coffee table"}
    assert home.parse("put the red cup on the table in the living room").plan[-1] == \
        {"action": "place", "target": "coffee table"}
    assert home.parse("put the red cup on the table").outcome == "clarify"
    assert home.parse("put the apple on the counter").plan[-1] == {"action": "place", "target": "kitchen counter"}
    # "on the desk in the office": the room says where the desk is, it is not where the cup goes
    assert home.parse("put the red cup on the desk in the office").plan[-1] == {"action": "place", "target": "desk"}


def test_taken_to_a_room(home):
    r = home.parse("take the red cup to the bedroom")  # Tracy is there: to her, not "on the bedroom"
    assert (r.intent, r.plan[-1]) == ("bring", {"action": "give", "recipient": "tracy"})
    r = home.parse("move the red cup to the bathroom")  # nobody there, nothing to put it on: ask first
    assert r.outcome == "clarify" and not r.plan and "nothing to put it on in the bathroom" in r.reply
    r = home.parse("put the keys in the bedroom")  # put: there, not into Tracy's hands (it gave them to her)
    assert (r.intent, r.plan[-1]) == ("place", {"action": "place", "target": "bedroom"}), r.plan


def test_what_people_are_doing_and_who_is_where(home):
    assert home.parse("what is Alex doing").plan == [{"action": "say", "text": "Alex is standing and waving."}]
    assert home.parse("what is the person in the living room doing").plan[-1]["text"] == \
        "Robin is sitting. Jamie is standing and raising his left arm."  # both of them
    assert home.parse("is anyone in the kitchen").plan[-1]["text"] == "Alex is in the kitchen."
    assert home.parse("what are you doing").intent == "status"  # the robot's own, not the people's
    # found first, then told: go to them, come back to the user, say it
    r = home.parse("find the person in the office and tell me their name")
    assert r.plan == [{"action": "navigate", "location": "morgan"}, {"action": "navigate", "location": "user"},
                      {"action": "say", "text": "Morgan is in the office."}]
    r = home.parse("find the person at the sofa and tell me what they are doing")
    assert r.plan[-1] == {"action": "say", "text": "Robin is sitting."}


def test_greetings_and_the_whole_house(home):
    assert home.parse("say hello to Alex").plan == [{"action": "navigate", "location": "alex"},
                                                    {"action": "say", "text": "Hello, Alex!"}]
    assert home.parse("greet the person in the office").plan[-1] == {"action": "say", "text": "Hello, Morgan!"}
    assert home.parse("how many people are in the house").plan[-1]["text"] == "There are five people."


def test_put_next_to_something_goes_onto_what_it_stands_on(home):
    r = home.parse("put the red cup next to the keys on the desk")
    assert (r.intent, r.plan[-1]) == ("place", {"action": "place", "target": "desk"})
    assert home.parse("put the glass next to the red cup").plan[-1] == {"action": "place", "target": "kitchen table"}
    # a relation that picks the object is still one
    assert home.parse("pick up the cup next to the blue cup").plan[-1] == {"action": "pick", "object": "cup", "color": "red"}


def test_an_object_said_alone_is_asked_about_and_the_answer_acts_on_it(home):
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    t = d.on_utterance("the smallest thing on the shelf", 0.0)
    assert (t.action, t.reply, t.plan) == ("ask", "What should I do with the blue book?", [])
    t = d.on_utterance("bring it to me", 1.0)
    assert t.action == "execute" and t.plan[1] == {"action": "pick", "object": "book", "color": "blue"}
    assert t.plan[-1] == {"action": "give", "recipient": "user"}
    # a tie is asked about first; "the red one" settles it, then what to do
    t = d.on_utterance("the heaviest object on the kitchen table", 2.0)
    assert t.action == "ask" and "red cup" in t.reply and "blue cup" in t.reply and not t.plan
    t = d.on_utterance("the red one", 3.0)
    assert (t.action, t.reply) == ("ask", "What should I do with the red cup?")
    t = d.on_utterance("put it on the sofa", 4.0)
    assert t.action == "execute" and t.plan[1] == {"action": "pick", "object": "cup", "color": "red"}
    assert t.plan[-1] == {"action": "place", "target": "sofa"}
    # "give it to me" with nothing in the hand: the apple asked about is fetched first, not an empty hand held out
    assert d.on_utterance("the apple", 5.0).reply == "What should I do with the apple?"
    t = d.on_utterance("give it to me", 6.0)
    assert t.action == "execute" and {"action": "pick", "object": "apple", "color": "red"} in t.plan
    assert t.plan[-1] == {"action": "give", "recipient": "user"}
    # asked for an object, an object said alone answers: the pending deed is done with it
    assert d.on_utterance("bring me", 7.0).reply == "What should I bring?"
    t = d.on_utterance("the smallest thing on the shelf", 8.0)
    assert t.action == "execute" and t.plan[1] == {"action": "pick", "object": "book", "color": "blue"}
    assert t.plan[-1] == {"action": "give", "recipient": "user"}
    # ... and when that object is a tie, "which one?" is asked and its answer still does the pending deed
    assert d.on_utterance("bring me", 9.0).reply == "What should I bring?"
    t = d.on_utterance("the heaviest object on the kitchen table", 10.0)
    assert t.action == "ask" and "red cup" in t.reply and "blue cup" in t.reply, t.reply
    t = d.on_utterance("the red one", 11.0)
    assert t.action == "execute" and {"action": "pick", "object": "cup", "color": "red"} in t.plan, (t.reply, t.plan)
    assert t.plan[-1] == {"action": "give", "recipient": "user"}


def test_no_clause_is_dropped_or_read_as_another_deed(home):
    # a last clause with a verb of its own is a step not understood, never a garbled repeat to drop
    r = home.parse("go to the kitchen and provide self fact")
    assert r.outcome != "act"
    # "let me have it": the object is wanted, not only looked at
    r = home.parse("find the smallest thing on the coffee table and let me have it")
    assert (r.outcome, r.intent, r.slots["object"]) == ("act", "bring", "phone")
    assert r.plan[-1] == {"action": "give", "recipient": "user"}
    # "get escort Robin": the second verb says the deed (lead Robin), not "meet and follow"
    r = home.parse("get escort robin from the sofa and move to the kitchen")
    assert (r.outcome, r.intent, r.slots.get("destination")) == ("act", "guide", "kitchen")


def test_an_unknown_name_is_asked_about_as_a_person(home):
    r = home.parse("escort michael from the baby chair to the kitchen")  # neither is in this home
    assert r.outcome == "clarify" and not r.plan
    assert r.reply.startswith("I don't know a person called 'michael'.")


def test_what_a_person_is_holding(domain, home_state):
    # seen through `vta parse`: "what is alex holding" was refused ("Sorry, I can't do that")
    p = Parser(domain)
    p.update_world(home_state)
    assert p.parse("what is Alex holding").plan == [{"action": "say", "text": "Alex isn't holding anything."}]
    people = dict(home_state.people)
    people["alex"] = msgspec.structs.replace(people["alex"], holding=["blue book"])  # as after "give Alex the book"
    p.update_world(msgspec.structs.replace(home_state, people=people))
    for said in ("what is Alex holding", "tell me what the person in the kitchen is holding"):
        assert p.parse(said).plan == [{"action": "say", "text": "Alex is holding the blue book."}], said
    assert p.parse("what are you holding").plan == [{"action": "say", "text": "I'm not holding anything."}]


def test_a_message_is_taken_to_the_person(home):
    # seen through `vta parse`: "tell alex that dinner is ready" was refused
    r = home.parse("tell Alex that dinner is ready")
    assert r.outcome == "act" and r.plan == [{"action": "navigate", "location": "alex"},
                                             {"action": "say", "text": "Alex, a message for you: Dinner is ready."}]
    r = home.parse("ask Robin to follow you")
    assert r.plan[-1] == {"action": "say", "text": "Robin, please follow me."}  # the robot speaking
    r = home.parse("Tell Bob that hi")  # nobody called Bob
    assert r.outcome == "reject" and not r.plan and r.reply.startswith("I don't know anyone called Bob")
    assert home.parse("tell Alex to stop").outcome == "confirm"  # a stop word: it asks before moving again
    assert home.parse("tell Alex the emergency stop is broken").outcome == "confirm"  # the domain's stop words
    assert home.parse("tell Alex to wait for me").outcome == "act"  # "wait" stops nothing: nothing to ask
    assert home.parse("tell me that you love me").outcome == "reject"  # nobody to take it to
    r = home.parse("find Alex and tell him dinner is ready")  # no "that": what nothing else understood
    assert r.plan == [{"action": "navigate", "location": "alex"},
                      {"action": "say", "text": "Alex, a message for you: Dinner is ready."}]
    assert home.parse("find Alex and tell him the time").slots["about"] == "time"  # a question, no message


def test_fetching_said_as_people_say_it(home):
    # seen through `vta parse`: the first listed every object in the home; the second was refused
    r = home.parse("can you bring me something to drink")
    assert r.outcome == "act" and r.slots["category"] == "drink" and r.plan[1]["object"] == "water bottle"
    r = home.parse("bring the apple to whoever is in the bedroom")
    assert r.outcome == "act" and r.plan[-1] == {"action": "give", "recipient": "tracy"}
    r = home.parse("go to the kitchen and tell me what is on the table")  # the kitchen's table
    assert r.plan == [{"action": "navigate", "location": "kitchen"},
                      {"action": "say", "text": "I see the red cup and the blue cup."}]


def test_questions_people_ask_about_things(home):
    # seen through `vta parse`: each was refused, or (the last) answered with "What should I do with the apple?"
    said = {"what is on the kitchen table": "I see the red cup and the blue cup.",
            "tell me what's on the coffee table": "I see the apple and the phone.",
            "which cup is heavier": "The red cup and the blue cup are equally heavy.",
            "are there any apples": "Yes: the apple."}
    assert_says(home, said)


def test_is_there_is_answered_yes_or_no_from_what_the_robot_has_seen(home):
    """'is there anything on the bed' answered 'What should I do with the green ball?', and 'are there any books
    on the shelf' sent the robot to look where its own model of the home already knows: yes or no, and which ones,
    moving nothing. In a world of names only (a competition arena) it still goes and looks
    (test_gpsr_phrasings.py: 'Is there a coke in the kitchen')."""
    said = {"is there anything on the bed": "Yes: the green ball.",
            "are there any books on the shelf": "Yes: the blue book.",
            "is there a cup in the kitchen": "Yes: the red cup and the blue cup.",
            "is there something on the kitchen counter": "Yes: the glass and the water bottle.",
            "are there any cups in the bedroom": "No, I don't see any cups in the bedroom.",
            "is there anything in the bathroom": "No, I don't see any objects in the bathroom."}
    assert_says(home, said)


def test_a_word_two_pieces_of_furniture_share_is_asked_about(home):
    """'the table' in a home with a kitchen table and a coffee table: which one, not "I don't know a place called
    'table'"; the answer names one ("the kitchen one") and that one is meant, not the kitchen."""
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    t = d.on_utterance("go to the table", 0.0)
    assert t.action == "ask" and t.reply == "Which table: the coffee table or the kitchen table?"
    t = d.on_utterance("the kitchen one", 1.0)
    assert t.action == "execute" and t.plan == [{"action": "navigate", "location": "kitchen table"}]
    t = d.on_utterance("put the apple on the table", 2.0)
    assert t.action == "ask" and t.reply.startswith("Which table")
    t = d.on_utterance("the coffee table", 3.0)
    assert t.action == "execute" and t.plan[-1] == {"action": "place", "target": "coffee table"}
    t = d.on_utterance("what is on the table", 4.0)  # was "Sorry, I can't do that"
    assert t.action == "ask" and t.reply == "Which table: the coffee table or the kitchen table?"
    t = d.on_utterance("the kitchen one", 5.0)
    assert t.action == "execute" and t.plan == [{"action": "say", "text": "I see the red cup and the blue cup."}]


def test_which_one_is_asked_where_a_named_source_narrows_nothing(home):
    """'pick up the cup from the table': both cups stand on the kitchen table; the question is which cup (was
    "I don't know an object called 'cup from table'")."""
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    t = d.on_utterance("pick up the cup from the table", 0.0)
    assert t.action == "ask" and t.reply == "The red cup or the blue cup?"
    t = d.on_utterance("the blue one", 1.0)
    assert t.action == "execute" and t.plan[-1] == {"action": "pick", "object": "cup", "color": "blue"}


def test_the_second_heaviest_is_the_one_after_the_heaviest(home):
    """An ordinal before a superlative ('the second biggest object') picks that place in the order; it was an
    unexplained word, and the robot offered the biggest one."""
    r = home.parse("bring me the second biggest object")  # the water bottle first, then the green ball
    assert r.outcome == "act" and {"action": "pick", "object": "ball", "color": "green"} in r.plan, (r.reply, r.plan)
    r = home.parse("bring me the 2nd lightest object from the kitchen counter")  # the glass, then the water bottle
    assert r.outcome == "act" and {"action": "pick", "object": "water bottle", "color": ""} in r.plan, r.plan
    said = {"what is the second heaviest object": "The blue book and the red book are equally heavy.",
            "what is the third heaviest thing on the kitchen counter": "I see only two objects on the kitchen counter."}
    assert_says(home, said)


def test_any_ordinal_up_to_twentieth_counts_and_too_few_things_is_said(home):
    """Ordinals past 'fifth' were unexplained words: 'the sixth biggest' offered the biggest one. And 'bring me the
    third heaviest object from the kitchen counter' (two objects there) asked which object was meant, where the
    question about it says there are only two: both doors now say the same, and nothing moves."""
    r = home.parse("bring me the sixth biggest object")
    assert r.slots.get("ordinal") == 6 and "sixth" not in str(r.unknown) and r.outcome in ("act", "clarify"), r
    assert r.plan == [] or {"action": "pick", "object": "water bottle", "color": ""} not in r.plan, r.plan
    r = home.parse("bring me the third heaviest object from the kitchen counter")
    assert r.outcome == "reject" and r.plan == [] and r.reply == "I see only two objects on the kitchen counter.", r
    r = home.parse("what is the third heaviest thing on the kitchen counter")
    assert r.plan == [{"action": "say", "text": "I see only two objects on the kitchen counter."}], r.plan
    for text in ("pick up the twelfth lightest object", "bring me the twentieth heaviest object"):
        r = home.parse(text)
        assert r.outcome == "reject" and r.plan == [] and r.reply.startswith("I see only"), (text, r.reply)


def test_an_object_asked_for_from_where_it_is_not_is_said_so(home):
    """'bring me the apple from the kitchen': the apple is on the coffee table. The robot went to the kitchen to
    pick an apple that is not there; it now says so and asks before it takes the one there is ('no' moves
    nothing); where several fit, which one, from where they are."""
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    t = d.on_utterance("bring me the apple from the kitchen", 0.0)
    assert t.action == "ask" and t.plan == [] and t.reply == (
        "I don't see an apple in the kitchen. I see the apple on the coffee table. Shall I take that one? Say yes or no.")
    t = d.on_utterance("no", 1.0)
    assert t.action == "cancelled" and t.plan == []
    d.on_utterance("bring me the apple from the kitchen", 2.0)
    t = d.on_utterance("yes", 3.0)
    assert t.action == "execute" and t.plan[:2] == [{"action": "navigate", "location": "coffee table"},
                                                    {"action": "pick", "object": "apple", "color": "red"}]
    t = d.on_utterance("bring me a book from the kitchen", 4.0)
    assert t.action == "ask" and t.reply == "I don't see a book in the kitchen. The blue book or the red book?"
    t = d.on_utterance("the blue one", 5.0)
    assert t.action == "execute" and t.plan[0] == {"action": "navigate", "location": "shelf"}
    r = home.parse("bring me a book from the desk")  # where it is: the one there
    assert r.outcome == "act" and r.plan[:2] == [{"action": "navigate", "location": "desk"},
                                                 {"action": "pick", "object": "book", "color": "red"}]
    t = d.on_utterance("bring me the blue book from the kitchen table and then go to the living room", 6.0)
    assert t.action == "ask" and t.plan == [] and t.reply == (  # was: acted, to the kitchen table for it
        "I don't see a blue book on the kitchen table. I see the blue book on the shelf. Should I go ahead with "
        "bringing the blue book to you, then going to the living room? Say yes or no.")
    t = d.on_utterance("yes", 7.0)
    assert t.action == "execute" and t.plan[0] == {"action": "navigate", "location": "shelf"}
    assert t.plan[-1] == {"action": "navigate", "location": "living room"}


def test_which_of_two_named_things_is_heavier(home):
    """Comparisons people ask: the named things are the only candidates ('which is heavier, the glass or the
    water bottle' was 'Sorry, I can't do that'), asked yes or no too, and ties said as ties."""
    said = {"which is heavier, the glass or the water bottle": "The water bottle is heavier than the glass.",
            "is the glass heavier than the water bottle": "No, the water bottle is heavier.",
            "is the water bottle heavier than the glass": "Yes, the water bottle is heavier than the glass.",
            "which one is bigger, the red cup or the green ball": "The green ball is bigger than the red cup.",
            "which of the apple, the phone and the keys is the lightest": "The keys are the lightest of them.",
            "what is heavier, the apple or the phone": "The apple and the phone are equally heavy.",
            "is the red cup heavier than the blue cup": "No, they are equally heavy."}
    assert_says(home, said)


def test_a_comparison_of_unseen_things_is_no_search_for_the_heaviest(parser):
    """Where the world has not been seen, 'which is heavier, the red cup or the blue cup' cannot be answered by a
    search for the heaviest (without the comma it offered to find 'the heaviest red cup'); the robot says it has not
    seen them."""
    for text in ("which is heavier, the red cup or the blue cup", "which is heavier the red cup or the blue cup"):
        r = parser.parse(text)
        assert r.plan == [] and r.reply == "I can't tell yet: I haven't seen the red cup and the blue cup.", r.reply


def test_he_and_she_are_the_person_asked_about_before(home):
    """'what is Alex doing' then 'what is he holding': Alex ('he' was nobody: only a person given to, guided or
    found was remembered). With nobody said before, the robot asks who ('Sorry, I can't do that' before)."""
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    assert d.on_utterance("what is he holding", 0.0).reply == "Sorry, who do you mean?"
    d.on_utterance("what is Alex doing", 1.0)
    t = d.on_utterance("what is he holding", 2.0)
    assert t.plan == [{"action": "say", "text": "Alex isn't holding anything."}], (t.reply, t.plan)
    d.on_utterance("where is Robin", 3.0)
    t = d.on_utterance("bring her the apple", 4.0)
    assert t.action == "execute" and t.plan[-1] == {"action": "give", "recipient": "robin"}


def test_something_to_eat_is_any_food_and_fruit_is_food(home):
    """'bring me something to eat' listed every object in the home (fruit was not a kind of food): the domain's
    category_includes says food holds fruit, so the apple (a fruit) is brought; 'bring me a fruit' still means
    fruit, and a drink is no food."""
    for text in ("bring me something to eat", "bring me some food"):
        r = home.parse(text)
        assert r.outcome == "act" and {"action": "pick", "object": "apple", "color": "red"} in r.plan, (text, r.reply)
    r = home.parse("bring me something to drink")
    assert r.outcome == "act" and {"action": "pick", "object": "water bottle", "color": ""} in r.plan, r.reply
    assert_says(home, {"how many snacks are on the coffee table": "There is one food on the coffee table."})


def test_what_color_a_thing_is_is_said_from_the_home(home):
    """'what color is the book' was refused ('Sorry, I can't do that'); the robot's model of the home knows each
    object's color: it says it for each one that fits, moving nothing, and says when it does not know."""
    said = {"what color is the book": "The blue book is blue and the red book is red.",
            "what's the color of the cup on the kitchen table": "The red cup is red and the blue cup is blue.",
            "what color is the apple": "The apple is red.",
            "tell me the color of the ball": "The green ball is green.",
            "what color is the phone": "I don't know the color of the phone."}
    assert_says(home, said)


def test_the_one_thing_an_answer_named_is_it_next(home):
    """'what is on the shelf' ('the blue book') then 'what color is it', 'bring it to me': "it" is the book the
    answer named (it was refused, then the last thing acted on)."""
    from vta_runtime.understanding import DialogManager

    d = DialogManager(home)
    t = d.on_utterance("what is on the shelf", 0.0)
    assert t.plan == [{"action": "say", "text": "The object on the shelf is the blue book."}]
    t = d.on_utterance("what color is it", 1.0)
    assert t.plan == [{"action": "say", "text": "The blue book is blue."}], (t.reply, t.plan)
    t = d.on_utterance("bring it to me", 2.0)
    assert t.action == "execute" and {"action": "pick", "object": "book", "color": "blue"} in t.plan, t.plan
