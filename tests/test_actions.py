"""The action contract: every step the parser plans is an action of it, its limits are the domain's, and
the controller's step checks refuse what is beyond them or malformed (and nothing else)."""
from __future__ import annotations

import json
from pathlib import Path

import msgspec
import pytest

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actors.controller import check_step
from vta_runtime.bus import decode
from vta_runtime.messages.actions import ActionLimits, Move, Turn, action_step, as_action
from vta_runtime.understanding import Parser, load_domain

DATA = Path(__file__).resolve().parent / "data"
#: what the recovery actor sends as a ControlCommand, never as a plan step
CONTROL = {"stop", "pause", "resume", "cancel"}


@pytest.fixture(scope="module")
def domain():
    return load_domain("home_robot")


def step(action: str, **args) -> m.PlanStep:
    return m.PlanStep(action=action, args=args)


def test_every_step_the_parser_plans_is_an_action_of_the_contract(domain):
    from vta_runtime.sim import HomeSim

    parser = Parser(domain)
    parser.update_world(HomeSim().world_state())
    gpsr = [json.loads(line)["utterance"] for line in (DATA / "gpsr" / "para_val.jsonl").open()][:300]
    seen = set()
    for text in [*domain.examples, *gpsr]:
        for st in parser.parse(text, remember=False).plan:
            if st["action"] in CONTROL:
                continue
            s = step(st["action"], **{k: v for k, v in st.items() if k != "action"})
            action = as_action(s)  # raises ActionError when the contract lacks it
            seen.add(st["action"])
            assert check_step(s, ActionLimits.from_domain(domain)) == "", (text, st)
            assert as_action(action_step(action)) == action
    # the examples and commands cover the common actions (a test that parses nothing proves nothing)
    assert {"navigate", "pick", "give", "move", "turn", "find", "say", "follow"} <= seen, seen


def test_the_limits_are_the_domains_hard_limits(domain, tmp_path):
    assert ActionLimits.from_domain(domain) == ActionLimits(
        max_move_m=domain.slot_types["distance"].hard_max, max_turn_deg=domain.slot_types["angle"].hard_max)
    text = Path(domain.path).read_text()
    mine = tmp_path / "short_moves.yaml"
    mine.write_text(text.replace("max: 3.0, hard_max: 20.0", "max: 1.0, hard_max: 2.0"))
    limits = ActionLimits.from_domain(load_domain(str(mine)))
    assert limits.max_move_m == 2.0 and limits.max_turn_deg == 720.0
    # a robot's own cap only ever tightens them
    assert limits.tightened(max_move_m=5.0, max_turn_deg=90.0) == ActionLimits(max_move_m=2.0, max_turn_deg=90.0)


@pytest.mark.parametrize("s, refused", [
    (step("move", direction="forward", distance_m=20.0), ""),
    (step("move", direction="backward", distance_m=2), ""),  # an int is a number of metres too
    (step("move"), ""),  # the defaults: one metre forward
    (step("move", direction="forward", distance_m=20.5), "beyond my limit of 20 m"),
    (step("move", direction="forward", distance_m=0.0), "beyond my limit"),
    (step("move", direction="forward", distance_m=float("nan")), "beyond my limit"),
    (step("move", direction="forward", distance_m=True), "bad arguments"),
    (step("move", direction="forward", distance_m="far"), "bad arguments"),
    (step("move", direction="sideways", distance_m=1.0), "sideways"),
    (step("turn", direction="right", angle_deg=720), ""),
    (step("turn", direction="right", angle_deg=721), "beyond my limit of 720"),
    (step("turn", direction="left", angle_deg=-30), "beyond my limit"),
    (step("turn", direction="up", angle_deg=30), "'up'"),
    (step("follow", target="user", duration_s=0.0), "follow for up to"),
    (step("navigate", location=5), "bad arguments"),
    (step("navigate", location="kitchen", destination=None), ""),  # None: not given
    (step("fly", to="the moon"), "can't do 'fly'"),
    # the names the body also reads are held to the same limits (the body would move 15 m for 'distance')
    (step("move", direction="forward", distance=15.0), ""),
    (step("move", direction="forward", distance=25.0), "beyond my limit of 20 m"),
    (step("turn", direction="left", angle=800), "beyond my limit of 720"),
    (step("follow", target="user", duration=-1.0), "follow for up to"),
    (step("move", direction="forward", distance_m=1.0, distance=15.0), "distance_m twice"),
])
def test_controller_step_checks(s, refused, domain):
    reason = check_step(s, ActionLimits.from_domain(domain))
    assert (reason == "") if not refused else (refused in reason), (s, reason)


def test_a_recorded_plan_in_the_dict_form_decodes_into_typed_actions():
    # what recordings hold: a plan whose steps are {action, args}, as every sender wrote them
    old = msgspec.msgpack.encode({"type": "plan", "plan_id": "p1", "steps": [
        {"action": "move", "args": {"direction": "left", "distance_m": 1.5}},
        {"action": "turn", "args": {"direction": "right"}}]})
    plan = decode(keys.PLAN, old)
    assert [as_action(s) for s in plan.steps] == [Move(direction="left", distance_m=1.5),
                                                   Turn(direction="right", angle_deg=90.0)]
