"""Physical outcomes of spoken/typed commands, through the running actors (`vta run --text --fast`)."""
from __future__ import annotations

import math

import pytest

from tests.conftest import run_report


def dist(a, b) -> float:
    return math.hypot(a["x"] - b["x"], a["y"] - b["y"])


def angdiff(a: float, b: float) -> float:
    return (a - b + 180.0) % 360.0 - 180.0


def test_go_to_the_kitchen(tmp_path):
    r = run_report(tmp_path, "--text", "go to the kitchen", "--fast")
    robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
    assert dist(robot, kitchen) < 0.3
    assert robot["wall_contacts"] == 0, "the robot touched a wall on the way"
    assert r["utterances"][0]["results"] == [{"action": "navigate", "status": "succeeded", "reason": ""}]


def test_move_forward_two_meters(tmp_path):
    r = run_report(tmp_path, "--text", "move forward two meters", "--fast")
    start, end = r["robot_start"], r["world"]["robot"]
    d = dist(start, end)
    assert abs(d - 2.0) <= 0.1, d
    # forward = along the heading it had at the start
    heading = math.degrees(math.atan2(end["y"] - start["y"], end["x"] - start["x"]))
    assert abs(angdiff(heading, start["yaw"])) < 5


def test_turn_left_90_degrees(tmp_path):
    r = run_report(tmp_path, "--text", "turn left 90 degrees", "--fast")
    turned = angdiff(r["world"]["robot"]["yaw"], r["robot_start"]["yaw"])
    assert abs(turned - 90.0) <= 5.0, turned


def test_pick_up_the_red_cup(tmp_path):
    r = run_report(tmp_path, "--text", "pick up the red cup", "--text", "move backward half a meter", "--fast")
    w = r["world"]
    assert w["robot"]["held_object"] == "red cup"
    cup = w["objects"]["red cup"]
    support = w["furniture"]["kitchen table"]
    assert cup["z"] >= support["top_z"] + 0.05
    # it moved with the hand: the robot backed off half a metre and the cup is still with it
    assert r["utterances"][1]["results"][0]["status"] == "succeeded"
    assert math.hypot(cup["x"] - w["robot"]["x"], cup["y"] - w["robot"]["y"]) < 0.8
    assert math.hypot(cup["x"] - support["x"], cup["y"] - support["y"]) > 0.3


def test_bring_me_the_blue_book(tmp_path):
    r = run_report(tmp_path, "--text", "bring me the blue book", "--fast")
    w = r["world"]
    book, user = w["objects"]["blue book"], w["user"]
    assert [x["status"] for x in r["utterances"][0]["results"]] == ["succeeded"] * 4
    held_by_user = book["on"] == "user"
    held_by_robot_near_user = w["robot"]["held_object"] == "blue book" and dist(w["robot"], user) < 1.2
    assert held_by_user or held_by_robot_near_user
    assert dist(book, user) < 0.8


def test_stop_during_navigation(tmp_path):
    r = run_report(tmp_path, "--text", "go to the bedroom", "--text", "stop", "--interrupt-after", "1.5", "--fast")
    nav, stop = r["utterances"]
    assert nav["plan_status"] == "cancelled"
    assert r["stops"], "no e-stop was published"
    s = r["stops"][0]
    assert s["speed_at_stop"] > 0.2, "the robot was not moving when the stop came"
    assert s["time_to_still_s"] is not None and s["time_to_still_s"] <= 0.3
    assert s["max_speed_after_0_3s"] < 0.05
    bedroom = r["world"]["places"]["bedroom"]
    assert dist(r["world"]["robot"], bedroom) > 1.0, "the robot went on after the stop"


@pytest.mark.parametrize("text,why", [("go to the garage", "garage"), ("pick up the green cup", "green cup")])
def test_unknown_goal_refused_and_nothing_moves(tmp_path, text, why):
    r = run_report(tmp_path, "--text", text, "--fast")
    u = r["utterances"][0]
    assert u["outcome"] in ("reject", "clarify") or any(x["status"] == "rejected" for x in u["results"])
    assert why in (u["reply"] + " ".join(x["reason"] for x in u["results"])).lower()
    assert dist(r["robot_start"], r["world"]["robot"]) < 0.02
