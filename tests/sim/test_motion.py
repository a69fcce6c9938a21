"""Base motion: navigation, move, turn, safety stops, refusals, preemption."""
from __future__ import annotations

import math

import numpy as np

from vta_runtime.messages.core import RobotState, WorldState
from vta_runtime.sim import HomeSim, SimEvent
from vta_runtime.sim.scene import build_mjcf, shipped_mjcf_path



def test_shipped_mjcf_matches_the_layout_table():
    assert shipped_mjcf_path().read_text() == build_mjcf()


def test_rates_and_start_at_home(sim: HomeSim, run):
    assert sim.physics_dt <= 0.002 + 1e-12
    assert math.isclose(sim.control_dt, 0.02)
    st = sim.robot_state()
    assert set(st) == {"sim_time", "x", "y", "yaw", "vx", "vy", "wz", "speed", "held_object", "room",
                       "activity", "goal_id", "paused", "stopped"}
    assert set(st) <= set(RobotState.__struct_fields__)
    RobotState(**st)  # the lead's actor publishes it as is
    home = sim.world_state().places["charging station"]
    assert math.hypot(st["x"] - home.x, st["y"] - home.y) < 0.05
    t0 = sim.time
    sim.step_control()
    assert math.isclose(sim.time - t0, sim.control_dt, rel_tol=1e-6)


def test_world_state_names_everything(sim: HomeSim, run):
    ws = sim.world_state()
    assert isinstance(ws, WorldState)
    assert {"kitchen", "living room", "bedroom", "bathroom", "office", "hallway",
            "charging station"} <= set(ws.places)
    assert {"kitchen counter", "kitchen table", "sofa", "coffee table", "shelf", "bed",
            "desk"} <= set(ws.furniture)
    names = {"red cup", "blue cup", "glass", "water bottle", "blue book", "red book", "apple",
             "phone", "keys", "green ball"}
    assert names == set(ws.objects)
    assert ws.objects["red cup"].on in ("kitchen table", "kitchen counter")
    assert ws.objects["blue cup"].on in ("kitchen table", "kitchen counter")
    assert ws.objects["blue book"].room != "kitchen"
    assert ws.objects["red cup"].kind == "cup" and ws.objects["red cup"].color == "red"
    assert ws.user.room == "living room"
    assert ws.places["kitchen"].room == "kitchen"


def test_navigate_kitchen_without_touching_walls(sim: HomeSim, run):
    ok, _, res, events = run(sim, "g1", "navigate", {"location": "kitchen"})
    assert ok and res.status == "succeeded", res.reason
    assert events[0].kind == "accepted"
    assert any(e.kind == "feedback" for e in events)
    k = sim.world_state().places["kitchen"]
    st = sim.robot_state()
    assert math.hypot(st["x"] - k.x, st["y"] - k.y) <= 0.3
    assert abs((st["yaw"] - k.yaw + 180) % 360 - 180) <= 10
    assert st["room"] == "kitchen"
    assert sim.stats["wall_contacts"] == 0
    path = sim.stats["planned_path"]
    assert len(path) >= 2
    # every planned point keeps the robot's footprint off the walls
    assert min(sim.grid.clearance_at(x, y) for x, y in path) >= sim.settings.robot_radius


def test_move_forward_2m_and_turn_left_90(sim: HomeSim, run):
    x0, y0, yaw0 = sim.pose()
    _, _, res, _ = run(sim, "m", "move", {"direction": "forward", "distance_m": 2.0})
    assert res.status == "succeeded", res.reason
    x1, y1, yaw1 = sim.pose()
    assert abs(math.hypot(x1 - x0, y1 - y0) - 2.0) <= 0.1
    # forward means along the heading
    assert (x1 - x0) * math.cos(yaw0) + (y1 - y0) * math.sin(yaw0) > 1.9
    _, _, res, _ = run(sim, "t", "turn", {"direction": "left", "angle_deg": 90})
    assert res.status == "succeeded", res.reason
    _, _, yaw2 = sim.pose()
    assert abs(math.degrees(yaw2 - yaw1) - 90.0) <= 5.0
    _, _, res, _ = run(sim, "t2", "turn", {"direction": "right", "angle_deg": 45})
    assert abs(math.degrees(sim.pose()[2] - yaw2) + 45.0) <= 5.0


def navigate_at_speed(sim: HomeSim) -> None:
    """A goal to the kitchen, stepped until the robot is near its top speed."""
    sim.submit("nav", "navigate", {"location": "kitchen"})
    for _ in range(1000):
        sim.step_control()
        if sim.speed() >= 0.9 * sim.settings.max_speed:
            break
    assert sim.speed() >= 0.5, "the robot never reached speed"


def test_estop_during_navigation_stops_within_300ms(sim: HomeSim, run):
    navigate_at_speed(sim)
    x0, y0, _ = sim.pose()
    sim.estop("test")
    assert sim.data.ctrl[sim.a_base[0]] == 0.0 and sim.data.ctrl[sim.a_base[1]] == 0.0
    t0 = sim.time
    events = []
    while sim.time - t0 < 0.3 - 1e-9:
        events += sim.step_control()
    assert sim.speed() < 0.05
    assert sim.robot_state()["stopped"]
    res = [e for e in events if e.kind == "result" and e.goal_id == "nav"]
    assert res and res[0].status == "cancelled"
    for _ in range(50):  # and it stays stopped
        sim.step_control()
    assert sim.speed() < 0.01


def test_halt_from_another_thread_zeroes_the_base_at_once_and_the_next_tick_cancels_the_goal(sim: HomeSim):
    """HomeSim.halt is the e-stop from zenoh's thread (actors/humanoid.py) while the stepping loop is busy: zero
    velocity reaches the actuators in the call, and no tick after it lets the goal's skill move the base again."""
    import threading

    navigate_at_speed(sim)
    t = threading.Thread(target=sim.halt, args=("test",))
    t.start()
    t.join()
    assert [sim.data.ctrl[a] for a in sim.a_base] == [0.0, 0.0, 0.0]
    events = sim.step_control()
    assert [(e.goal_id, e.status) for e in events if e.kind == "result"] == [("nav", "cancelled")]
    assert sim.goal is None and sim.robot_state()["stopped"]
    assert [sim.data.ctrl[a] for a in sim.a_base] == [0.0, 0.0, 0.0]
    t0 = sim.time
    while sim.time - t0 < 0.3 - 1e-9:
        sim.step_control()
    assert sim.speed() < 0.05


def test_refusals_do_not_move_the_robot(sim: HomeSim, run):
    before = sim.pose()
    cases = [
        ("navigate", {"location": "garage"}, "garage"),
        ("pick", {"object": "cup", "color": "green"}, "green cup"),
        ("pick", {"object": "unicorn"}, "unicorn"),
        ("move", {"direction": "forward", "distance_m": 25}, "20"),
        ("move", {"direction": "forward", "distance_m": float("nan")}, ""),
        ("move", {"direction": "sideways", "distance_m": 1}, "sideways"),
        ("move", {"direction": "forward", "distance_m": "far"}, ""),
        ("turn", {"direction": "left", "angle_deg": -30}, ""),
        ("turn", {"direction": "left", "angle_deg": 1e9}, "720"),
        ("fly", {}, "fly"),
        ("place", {"target": "sofa"}, "not holding"),
        ("navigate", {}, "where"),
    ]
    for action, args, word in cases:
        ok, reason = sim.submit(f"bad-{action}", action, args)
        assert not ok and reason, (action, args)
        assert word.lower() in reason.lower(), (action, args, reason)
    ok, reason = sim.submit("x", "navigate", "kitchen")  # not a mapping
    assert not ok
    events = []
    for _ in range(50):
        events += sim.step_control()
    assert all(e.status == "rejected" for e in events if e.kind == "result")
    assert not any(e.kind == "accepted" for e in events)
    after = sim.pose()
    assert math.hypot(after[0] - before[0], after[1] - before[1]) < 0.01
    assert abs(after[2] - before[2]) < 0.01


def test_ambiguous_pick_names_the_candidates(sim: HomeSim, run):
    ok, reason = sim.submit("p", "pick", {"object": "cup"})
    assert not ok and "red cup" in reason and "blue cup" in reason


def test_new_goal_preempts_and_cancel(sim: HomeSim, run):
    sim.submit("a", "navigate", {"location": "kitchen"})
    for _ in range(50):
        sim.step_control()
    ok, _ = sim.submit("b", "navigate", {"location": "office"})
    assert ok
    ev = sim.step_control()
    res_a = [e for e in ev if e.kind == "result" and e.goal_id == "a"]
    assert res_a and res_a[0].status == "cancelled"
    assert any(e.kind == "accepted" and e.goal_id == "b" for e in ev)
    assert sim.robot_state()["goal_id"] == "b"
    for _ in range(20):
        sim.step_control()
    assert sim.cancel("")
    ev = sim.step_control()
    assert any(e.kind == "result" and e.goal_id == "b" and e.status == "cancelled" for e in ev)
    assert sim.robot_state()["activity"] == "idle"


def test_pause_holds_and_resume_continues(sim: HomeSim, run):
    sim.submit("a", "move", {"direction": "forward", "distance_m": 3.0})
    for _ in range(60):
        sim.step_control()
    sim.pause()
    for _ in range(40):
        sim.step_control()
    x0, y0, _ = sim.pose()
    for _ in range(50):
        sim.step_control()
    assert math.hypot(sim.pose()[0] - x0, sim.pose()[1] - y0) < 0.01
    assert sim.robot_state()["paused"]
    sim.resume()
    t0 = sim.time
    while sim.time - t0 < 30:
        ev = sim.step_control()
        done = [e for e in ev if e.kind == "result" and e.goal_id == "a"]
        if done:
            assert done[0].status == "succeeded"
            break
    else:
        raise AssertionError("move did not finish after resume")
    home = sim.world_state().places["charging station"]
    assert abs(math.hypot(sim.pose()[0] - home.x, sim.pose()[1] - home.y) - 3.0) <= 0.1


def test_collision_lookahead_stops_before_a_wall(sim: HomeSim, run):
    # Facing west in the hallway; turn to face the hallway's south wall, then drive at it.
    run(sim, "t", "turn", {"direction": "left", "angle_deg": 90})  # now facing south
    x, y, yaw = sim.pose()
    # a move that ends beyond the wall is refused up front ...
    ok, reason = sim.submit("m", "move", {"direction": "forward", "distance_m": 2.0})
    assert not ok and "way" in reason
    # ... and raw velocity commands into the wall are stopped by the look-ahead
    sim.submit("f", "follow", {"duration_s": 0.1})
    for _ in range(10):
        sim.step_control()
    for _ in range(200):
        sim.cmd[:] = (0.6, 0.0, 0.0)
        sim._apply_base()
        sim._apply_body()
        sim._physics()
    assert sim.stats["wall_contacts"] == 0
    assert sim.grid.clearance_at(*sim.pose()[:2]) >= sim.settings.robot_radius - 0.02


def test_scene_geoms_and_poses_for_logging(sim: HomeSim, run):
    geoms = sim.scene_geoms()
    names, pos, rot = sim.geom_poses()
    assert len(geoms) == len(names) == pos.shape[0] == rot.shape[0]
    assert pos.shape[1] == 3 and rot.shape[1:] == (3, 3)
    types = {g["type"] for g in geoms}
    assert {"box", "sphere", "capsule", "cylinder", "plane"} <= types
    assert all(len(g["rgba"]) == 4 and len(g["size"]) == 3 for g in geoms)
    assert np.allclose(np.einsum("nij,nkj->nik", rot, rot)[0], np.eye(3), atol=1e-6)


def test_add_place_is_published_and_reachable(sim: HomeSim, run):
    sim.add_place("front door", 8.0, 3.75, 180)
    assert "front door" in sim.world_state().places
    _, _, res, _ = run(sim, "n", "navigate", {"location": "front door"})
    assert res.status == "succeeded"
    import pytest
    with pytest.raises(ValueError):
        sim.add_place("in the wall", 4.0, 1.0, 0)
    with pytest.raises(ValueError):
        sim.add_place("outside", 50.0, 1.0, 0)


def test_sim_event_is_a_msgspec_struct():
    import msgspec
    e = SimEvent(kind="result", goal_id="g", action="navigate", status="failed", reason="x")
    assert msgspec.json.decode(msgspec.json.encode(e), type=SimEvent) == e


def test_the_body_and_the_controller_hold_a_step_to_the_same_limits(sim: HomeSim):
    from vta_runtime.actors.controller import check_step
    from vta_runtime.messages.actions import as_action

    lim = sim.settings.limits
    cases = [("move", {"direction": "forward", "distance_m": lim.max_move_m + 0.5}, False),
             ("turn", {"direction": "left", "angle_deg": lim.max_turn_deg + 1}, False),
             ("follow", {"duration_s": lim.max_follow_s + 1}, False),
             ("turn", {"direction": "left", "angle_deg": lim.max_turn_deg}, True),
             ("move", {"direction": "forward", "distance_m": 0.5}, True)]
    for i, (action, args, within) in enumerate(cases):
        ok, reason = sim.submit(f"g{i}", action, args)
        sim.cancel(f"g{i}")
        assert ok == within, (action, args, reason)
        assert (check_step(as_action(action, args), lim) == "") == within, (action, args)


def test_the_body_knows_the_world_by_the_domains_synonyms(run):
    from vta_runtime.sim import SimSettings
    from vta_runtime.sim.names import aliases_from_synonyms
    from vta_runtime.understanding import load_domain

    plain = HomeSim(SimSettings())
    ok, reason = plain.submit("c", "navigate", {"location": "the couch"})
    assert not ok and "couch" in reason  # "couch" is the domain's word, not the body's own
    sim = HomeSim(SimSettings(aliases=aliases_from_synonyms(load_domain("home_robot").get("synonyms"))))
    ok, reason = sim.submit("m", "pick", {"object": "mug"})
    assert not ok and "which cup" in reason, reason  # a mug is a cup: the home has two
    _, _, res, _ = run(sim, "c", "navigate", {"location": "the couch"})
    assert res.status == "succeeded", res.reason
    x, y, _ = sim.pose()
    sofa = sim.furniture["sofa"]
    assert math.hypot(max(abs(x - sofa.x) - sofa.hx, 0.0), max(abs(y - sofa.y) - sofa.hy, 0.0)) < 0.8  # at the sofa
