"""Manipulation and interaction skills: pick, place, give, find, look_at, gesture, follow, status."""
from __future__ import annotations

import math

import numpy as np


def _hand(sim, side="r"):
    return sim.data.site_xpos[sim.grasp_site[side]].copy()


def test_pick_red_cup_lifts_it_and_it_moves_with_the_hand(sim, run):
    ok, _, res, _ = run(sim, "p", "pick", {"object": "cup", "color": "red"})
    assert ok and res.status == "succeeded", res.reason
    ws = sim.world_state()
    cup = ws.objects["red cup"]
    top = ws.furniture["kitchen table"].top_z
    bottom = cup.z - sim.objects["red cup"].half_height
    assert bottom >= top + 0.05
    assert cup.held and ws.held_object == "red cup" and sim.robot_state()["held_object"] == "red cup"
    # held by contact: both fingers touch the cup
    assert all(sim.finger_contacts("red cup", "r"))
    off0 = sim.object_pos("red cup") - _hand(sim)
    c0 = sim.object_pos("red cup")
    # asked again for what it holds: done at once (a plan made from an older world may ask), still held
    _, _, res, _ = run(sim, "p2", "pick", {"object": "cup", "color": "red"})
    assert res.status == "succeeded" and sim.world_state().held_object == "red cup", res.reason
    _, _, res, _ = run(sim, "m", "move", {"direction": "backward", "distance_m": 1.0})
    assert res.status == "succeeded"
    c1 = sim.object_pos("red cup")
    assert np.linalg.norm(c1[:2] - c0[:2]) > 0.9  # the cup travelled with the robot
    assert np.linalg.norm((sim.object_pos("red cup") - _hand(sim)) - off0) < 0.02
    assert c1[2] - sim.objects["red cup"].half_height > top + 0.05
    # the blue cup stayed where it was
    assert sim.world_state().objects["blue cup"].on == "kitchen table"
    # and it can be put down again
    _, _, res, _ = run(sim, "pl", "place", {"target": "kitchen table"})
    assert res.status == "succeeded", res.reason
    ws = sim.world_state()
    assert ws.objects["red cup"].on == "kitchen table" and not ws.objects["red cup"].held
    assert ws.held_object == ""
    assert sim.stats["wall_contacts"] == 0


def test_bring_me_the_blue_book(sim, run):
    steps = [("navigate", {"location": "blue book"}), ("pick", {"object": "book", "color": "blue"}),
             ("navigate", {"location": "user"}), ("give", {"recipient": "user"})]
    for i, (action, args) in enumerate(steps):
        ok, reason, res, _ = run(sim, f"s{i}", action, args)
        assert ok, reason
        assert res.status == "succeeded", (action, res.reason)
    ws = sim.world_state()
    book = ws.objects["blue book"]
    ux, uy = ws.user.x, ws.user.y
    assert math.hypot(book.x - ux, book.y - uy) < 0.6  # within the user's reach
    assert 0.7 < book.z < 1.4
    assert book.on == "user" and not book.held  # handed over: the user holds it
    rs = sim.robot_state()
    assert math.hypot(rs["x"] - ux, rs["y"] - uy) < 1.2
    assert rs["held_object"] == ""
    assert sim.stats["wall_contacts"] == 0
    # the user walks away with it
    sim.set_user_path([(6.0, 5.5)], 0.8)
    for _ in range(150):
        sim.step_control()
    book = sim.world_state().objects["blue book"]
    assert math.hypot(book.x - 6.0, book.y - 5.5) < 0.6


def test_unreachable_object_is_refused_and_nothing_moves(sim):
    # the phone in the middle of the bed: no standing pose can reach it
    bed = sim.furniture["bed"]
    sim.set_object_position("phone", bed.x, bed.y, bed.top + 0.01)
    for _ in range(20):
        sim.step_control()
    before = sim.pose()
    ok, reason = sim.submit("p", "pick", {"object": "phone"})
    assert not ok and "out of reach" in reason and "phone" in reason
    for _ in range(30):
        sim.step_control()
    after = sim.pose()
    assert math.hypot(after[0] - before[0], after[1] - before[1]) < 0.01


def test_find_reports_where_the_object_is(sim, run):
    ok, _, res, _ = run(sim, "f", "find", {"object": "ball", "color": "green"})
    assert res.status == "succeeded", res.reason
    assert "bed" in res.reason
    assert sim.visible("green ball")
    assert sim.world_state().objects["green ball"].visible
    ok, reason = sim.submit("f2", "find", {"object": "cup", "color": "green"})
    assert not ok and "green cup" in reason


def test_look_at_points_the_head_at_the_target(sim, run):
    _, _, res, _ = run(sim, "l", "look_at", {"target": "user"})
    assert res.status == "succeeded"
    eye = sim.data.site_xpos[sim.eye_site]
    fwd = sim.data.site_xmat[sim.eye_site].reshape(3, 3)[:, 0]
    ux, uy, _ = sim.user_pose()
    to = np.array([ux, uy, 1.55]) - eye
    angle = math.degrees(math.acos(float(fwd @ to / np.linalg.norm(to))))
    assert angle < 10


def test_gestures_move_the_joints(sim, run):
    m = sim.model
    q = sim.data.qpos
    tilt = m.jnt_qposadr[m.joint("head_tilt").id]
    pitch = m.jnt_qposadr[m.joint("r_shoulder_pitch").id]
    seen = {"tilt": 0.0, "pitch": 0.0}
    for name in ("nod", "wave", "bow", "point"):
        ok, reason = sim.submit(name, "gesture", {"name": name})
        assert ok, reason
        for _ in range(400):
            ev = sim.step_control()
            seen["tilt"] = max(seen["tilt"], q[tilt])
            seen["pitch"] = min(seen["pitch"], q[pitch])
            if any(e.kind == "result" and e.goal_id == name for e in ev):
                break
        else:
            raise AssertionError(name)
    assert seen["tilt"] > 0.3  # nodded
    assert seen["pitch"] < -2.0  # raised the arm to wave
    ok, reason = sim.submit("x", "gesture", {"name": "moonwalk"})
    assert not ok


def test_follow_keeps_about_a_metre(sim, run):
    sim.set_user_pose(8.2, 3.75, 180)  # in the hallway, in front of the robot
    sim.set_user_path([(5.0, 3.75)], 0.5)
    _, _, res, _ = run(sim, "f", "follow", {"target": "user", "duration_s": 10})
    assert res.status == "succeeded"
    x, y, _ = sim.pose()
    ux, uy, _ = sim.user_pose()
    assert 0.7 < math.hypot(ux - x, uy - y) < 1.6
    assert x < 7.0  # it actually came along
    assert sim.stats["wall_contacts"] == 0


def test_status_answers_without_preempting(sim):
    sim.submit("n", "navigate", {"location": "office"})
    for _ in range(10):
        sim.step_control()
    ok, _ = sim.submit("s", "status", {})
    ev = sim.step_control()
    res = [e for e in ev if e.kind == "result" and e.goal_id == "s"]
    assert ok and res and res[0].status == "succeeded"
    assert "hallway" in res[0].text and "nothing" in res[0].text
    assert sim.robot_state()["goal_id"] == "n"


def test_round_and_flat_things_go_where_they_are_put(sim, run):
    # the apple set down on the high shelf stays there (it used to be knocked off by the arm or bumped into the
    # shelf's edge and rolled onto the floor)
    for goal, action, args in (("a", "pick", {"object": "apple"}), ("b", "place", {"target": "shelf"})):
        ok, reason, res, _ = run(sim, goal, action, args)
        assert ok and res.status == "succeeded", (action, reason, res.reason)
    assert sim.world_state().objects["apple"].on == "shelf"
    # "grab my phone": flat and low on the coffee table, still in reach; and it goes down onto the low sofa
    for goal, action, args in (("c", "pick", {"object": "phone"}), ("d", "place", {"target": "sofa"})):
        ok, reason, res, _ = run(sim, goal, action, args)
        assert ok and res.status == "succeeded", (action, reason, res.reason)
    ws = sim.world_state()
    assert ws.objects["phone"].on == "sofa" and ws.held_object == ""
    assert sim.stats["wall_contacts"] == 0


def test_the_second_heaviest_on_the_counter_is_the_one_picked(sim, run):
    """A described pick the body resolves as it sees the counter ('the second heaviest object on the kitchen
    counter', as the parser plans it where the world was not observed): the lighter of the two, in the hand."""
    ok, reason, res, _ = run(sim, "n", "navigate", {"location": "kitchen counter"})
    assert ok and res.status == "succeeded", (reason, res.reason)
    ok, reason = sim.submit("p3", "pick", {"source": "kitchen counter", "superlative": "heaviest", "ordinal": 3})
    assert not ok and "only 2 objects on the kitchen counter" in reason
    ok, reason, res, _ = run(sim, "p", "pick", {"source": "kitchen counter", "superlative": "heaviest", "ordinal": 2})
    assert ok and res.status == "succeeded", (reason, res.reason)
    masses = {n: sim.object_mass(n) for n in ("glass", "water bottle")}
    assert masses["glass"] < masses["water bottle"]
    assert sim.robot_state()["held_object"] == "glass"
