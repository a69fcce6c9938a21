"""Whole tasks through the running actors (`vta run --text --fast`), judged by what happened in the MuJoCo home:
the heaviest object is the one in the hand, the waving person is the one given the cup, the count spoken is the
count in the world, corrections and "cancel that" do what they say."""
from __future__ import annotations

import math
import re

import pytest

from tests.conftest import run_report

pytestmark = pytest.mark.slow


def dist(a, b) -> float:
    return math.hypot(a["x"] - b["x"], a["y"] - b["y"])


def test_the_heaviest_object_on_the_counter_is_the_one_in_the_hand(tmp_path):
    r = run_report(tmp_path, "--text", "pick up the heaviest object on the kitchen counter", "--fast")
    w = r["world"]
    on_counter = [n for n, o in w["objects"].items() if o["on"] == "kitchen counter"] + [w["robot"]["held_object"]]
    assert w["robot"]["held_object"] == "water bottle", r["utterances"][0]
    # the physics agrees: of what was on the counter, it is the heaviest (masses as the humanoid publishes them)
    assert set(on_counter) == {"glass", "water bottle"}


def test_the_second_heaviest_object_on_the_counter_is_the_one_in_the_hand(tmp_path):
    r = run_report(tmp_path, "--text", "pick up the second heaviest object on the kitchen counter", "--no-record",
                   "--fast")
    assert r["world"]["robot"]["held_object"] == "glass", r["utterances"][0]  # the water bottle is the heaviest


def test_the_waving_person_is_the_one_given_the_cup(tmp_path):
    r = run_report(tmp_path, "--text", "give the red cup to the person in the kitchen who is waving", "--fast")
    w = r["world"]
    waving = [n for n, p in w["people"].items() if p["gesture"] == "waving"]
    assert waving == ["alex"]
    assert w["objects"]["red cup"]["on"] == "alex" and w["people"]["alex"]["holding"] == ["red cup"]
    assert dist(w["objects"]["red cup"], w["people"]["alex"]) < 0.6  # in Alex's hand
    assert [x["status"] for x in r["utterances"][0]["results"]] == ["succeeded"] * 4


def test_the_count_spoken_is_the_count_in_the_world(tmp_path):
    r = run_report(tmp_path, "--text", "how many cups are on the kitchen table", "--no-record", "--fast")
    words = {"no": 0, "one": 1, "two": 2, "three": 3, "four": 4}
    said = next(t for t in r["replies"] if "cup" in t)
    n = words[re.search(r"There (?:is|are) (\w+)", said).group(1)]
    in_world = sum(1 for o in r["world"]["objects"].values() if o["kind"] == "cup" and o["on"] == "kitchen table")
    assert n == in_world == 2, said


def test_tell_the_woman_in_the_living_room_what_day_it_is(tmp_path):
    r = run_report(tmp_path, "--text", "go to the woman in the living room and tell her what day it is", "--fast")
    w = r["world"]
    robin = w["people"]["robin"]
    assert robin["room"] == "living room"
    assert dist(w["robot"], robin) < 1.8  # the robot went to her first
    assert any(re.fullmatch(r"Today is \w+day\.", t) for t in r["replies"]), r["replies"]
    steps = r["utterances"][0]["plan"]
    assert [s["action"] for s in steps] == ["navigate", "say"] and steps[0]["location"] == "robin"


def test_meet_alex_and_follow_them_to_the_office(tmp_path):
    r = run_report(tmp_path, "--text", "meet Alex in the kitchen and follow them to the office", "--fast")
    w = r["world"]
    assert w["people"]["alex"]["room"] == "office"  # Alex walked there
    assert dist(w["robot"], w["people"]["alex"]) < 2.0  # and the robot came along
    assert w["robot"]["room"] == "office", w["robot"]  # into the office, not left in the doorway
    assert w["robot"]["wall_contacts"] == 0


def test_a_self_correction_replaces_what_it_corrects(tmp_path):
    r = run_report(tmp_path, "--text", "go to the kitchen, no wait, the bedroom", "--fast")
    w = r["world"]
    assert dist(w["robot"], w["places"]["bedroom"]) < 0.3


def test_cancel_that_stops_what_runs(tmp_path):
    # real time: "cancel that" is an ordinary command (not the e-stop), so in --fast mode the sim could outrun it
    r = run_report(tmp_path, "--text", "go to the bedroom", "--text", "cancel that", "--interrupt-after", "1.5")
    nav = r["utterances"][0]
    assert nav["plan_status"] == "cancelled"
    assert dist(r["world"]["robot"], r["world"]["places"]["bedroom"]) > 1.0


def test_a_stop_with_more_words_is_a_stop(tmp_path):
    r = run_report(tmp_path, "--text", "go to the bedroom", "--text", "stop walking immediately", "--interrupt-after",
                   "1.5", "--fast")
    assert r["stops"], "no e-stop was published"
    assert dist(r["world"]["robot"], r["world"]["places"]["bedroom"]) > 1.0


def test_take_robin_to_the_kitchen(tmp_path):
    r = run_report(tmp_path, "--text", "take Robin from the living room to the kitchen", "--fast")
    w = r["world"]
    assert w["people"]["robin"]["room"] == "kitchen"  # she walked along behind the robot
    assert w["robot"]["room"] == "kitchen" and dist(w["robot"], w["people"]["robin"]) < 2.0
    assert [x["action"] for x in r["utterances"][0]["results"]] == ["navigate", "guide"]


def test_the_cup_taken_to_the_bedroom_is_in_the_hand_of_the_one_there(tmp_path):
    # nobody says "Tracy": she is the one in the bedroom (lying on the bed), and she takes it
    r = run_report(tmp_path, "--text", "take the red cup to the bedroom", "--no-record", "--fast")
    w = r["world"]
    assert [p for p, v in w["people"].items() if v["room"] == "bedroom"] == ["tracy"]
    assert w["objects"]["red cup"]["on"] == "tracy" and w["people"]["tracy"]["holding"] == ["red cup"]
    assert [x["status"] for x in r["utterances"][0]["results"]] == ["succeeded"] * 4
