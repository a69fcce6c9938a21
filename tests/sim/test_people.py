"""People in the home: published in the world state, handed things, followed, guided, found by description,
and never run into."""
from __future__ import annotations

import math

import msgspec
import pytest

from vta_runtime.messages.core import WorldState
from vta_runtime.sim import HomeSim, SimSettings
from vta_runtime.sim.layout import PersonSpec


def _d(a, b) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def test_the_household_is_in_the_world_state(sim: HomeSim):
    ws = sim.world_state()
    assert {"alex", "robin", "jamie", "tracy", "morgan"} == set(ws.people)
    robin, alex, tracy = ws.people["robin"], ws.people["alex"], ws.people["tracy"]
    assert (robin.room, robin.posture, robin.near, robin.gender) == ("living room", "sitting", "sofa", "female")
    assert (alex.room, alex.gesture) == ("kitchen", "waving")
    assert (tracy.room, tracy.posture) == ("bedroom", "lying")
    # they are bodies of the model: the MuJoCo geoms stand where the world state says
    head = sim.data.geom_xpos[sim.model.geom(f"person{sim.people.people['robin'].slot}_head").id]
    assert _d(head, (robin.x, robin.y)) < 0.2 and 0.9 < head[2] < 1.5  # a seated head
    lying = sim.data.geom_xpos[sim.model.geom(f"person{sim.people.people['tracy'].slot}_head").id]
    assert lying[2] < 0.8  # lying on the bed, not standing on it
    # an older WorldState without people (or object properties) still decodes
    old = msgspec.msgpack.encode({"type": "world_state", "objects": {"cup": {"kind": "cup"}}})
    back = msgspec.msgpack.decode(old, type=WorldState)
    assert back.people == {} and back.objects["cup"].mass == 0.0 and back.objects["cup"].size == []


def test_a_scenario_places_people_and_bad_values_are_refused():
    sim = HomeSim(SimSettings(people=(PersonSpec("sam", 2.0, 6.0, 0.0, "sitting", "pointing left", "male"),)))
    ws = sim.world_state()
    assert set(ws.people) == {"sam"} and ws.people["sam"].gesture == "pointing left"
    sim.place_person("sam", x=7.5, y=1.5, posture="standing", gesture="raising right arm")
    sim.step_control()
    assert sim.world_state().people["sam"].room == "office"
    with pytest.raises(ValueError):
        sim.place_person("sam", posture="flying")
    with pytest.raises(ValueError):
        sim.place_person("sam", x=50.0)
    with pytest.raises(ValueError):
        sim.place_person("nobody", x=1.0)
    with pytest.raises(ValueError):
        HomeSim(SimSettings(people=tuple(PersonSpec(f"p{i}", 1.0 + i, 6.0) for i in range(7))))


def test_the_cup_is_handed_to_the_waving_person(sim: HomeSim, run):
    for action, args in [("pick", {"object": "cup", "color": "red"}), ("give", {"recipient": "alex"})]:
        ok, reason, res, _ = run(sim, action, action, args)
        assert ok and res.status == "succeeded", (action, reason, res.reason)
    ws = sim.world_state()
    assert ws.objects["red cup"].on == "alex" and ws.people["alex"].holding == ["red cup"]
    cup = sim.object_pos("red cup")
    assert _d(cup, sim.people.hand("alex")) < 0.15 and 0.8 < cup[2] < 1.3  # in Alex's hand
    assert ws.held_object == "" and sim.stats["wall_contacts"] == 0
    # nobody else gets things the robot does not know
    ok, reason = sim.submit("x", "give", {"recipient": "nobody"})
    assert not ok and "nobody" in reason


def test_follow_a_person_to_a_room(sim: HomeSim, run):
    ok, _, res, _ = run(sim, "n", "navigate", {"location": "jamie"})
    assert ok and res.status == "succeeded", res.reason
    start = sim.people.pose("jamie")
    ok, reason, res, _ = run(sim, "f", "follow", {"target": "jamie", "destination": "kitchen"}, 240)
    assert ok and res.status == "succeeded", (reason, res.reason)
    ws = sim.world_state()
    assert ws.people["jamie"].room == "kitchen" and _d(start, sim.people.pose("jamie")) > 2.0  # they walked there
    assert _d(sim.pose(), sim.people.pose("jamie")) < 2.0  # and the robot came along behind them
    assert sim.stats["wall_contacts"] == 0


def test_guide_a_person_to_a_room(sim: HomeSim, run):
    ok, reason, res, events = run(sim, "g", "guide", {"target": "robin", "destination": "kitchen"}, 300)
    assert ok and res.status == "succeeded", (reason, res.reason)
    ws = sim.world_state()
    assert ws.people["robin"].room == "kitchen" and ws.people["robin"].posture == "standing"
    assert sim.robot_state()["room"] == "kitchen"
    assert _d(sim.pose(), sim.people.pose("robin")) < 2.0
    assert sim.stats["wall_contacts"] == 0


def test_find_a_person_by_description(sim: HomeSim, run):
    ok, reason, res, _ = run(sim, "f", "find_person", {"room": "living room", "posture": "sitting"})
    assert ok and res.status == "succeeded", (reason, res.reason)
    assert res.reason.startswith("Robin is sitting")
    assert _d(sim.pose(), sim.people.pose("robin")) < 1.6
    ok, reason = sim.submit("f2", "find_person", {"gesture": "waving", "room": "office"})
    assert not ok and "waving" in reason


def test_the_robot_keeps_clear_of_people_on_the_way(sim: HomeSim):
    # someone stands in the middle of the hallway, on the way from home to the bedroom
    sim.place_person("morgan", x=4.0, y=3.75)
    ok, reason = sim.submit("n", "navigate", {"location": "bedroom"})
    assert ok, reason
    closest, t0 = 9.0, sim.time
    while sim.time - t0 < 120:
        done = [e for e in sim.step_control() if e.kind == "result"]
        closest = min(closest, _d(sim.pose(), sim.people.pose("morgan")))
        if done:
            break
    assert done and done[0].status == "succeeded", done
    assert closest >= sim.settings.robot_radius + sim.settings.person_radius


def test_pour_tips_the_held_object_over_the_container(sim: HomeSim, run):
    for action, args in [("pick", {"object": "water bottle"})]:
        ok, reason, res, _ = run(sim, action, action, args)
        assert ok and res.status == "succeeded", (reason, res.reason)
    ok, reason = sim.submit("p", "pour", {"target": "glass"})
    assert ok, reason
    tipped_over = False
    t0 = sim.time
    while sim.time - t0 < 120:
        done = [e for e in sim.step_control() if e.kind == "result"]
        b, g = sim.object_pos("water bottle"), sim.object_pos("glass")
        up = sim.data.xmat[sim.obj_body["water bottle"]].reshape(3, 3)[2, 2]  # the bottle's axis, vertical part
        if up < math.cos(math.radians(60)) and _d(b, g) < 0.2 and b[2] > g[2] + 0.1:
            tipped_over = True
        if done:
            break
    assert done and done[0].status == "succeeded", done
    assert tipped_over, "the bottle was never tipped over the glass"
    assert sim.held == "water bottle" and sim.world_state().objects["glass"].on == "kitchen counter"
    ok, reason = HomeSim().submit("q", "pour", {"target": "glass"})
    assert not ok and "holding" in reason  # nothing to pour
