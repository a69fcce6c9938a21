"""The action contract: every step the parser plans is an action of it, its limits are the domain's, the
controller's step checks refuse what is beyond them or malformed (and nothing else), and a step on the wire is
its typed action: a stray key is refused, an older recording's dict-form step keeps its values."""
from __future__ import annotations

import json
from pathlib import Path

import msgspec
import pytest

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actors.controller import check_step
from vta_runtime.bus import decode
from vta_runtime.bus import encode as busmod_encode
from vta_runtime.messages.actions import (ActionError, ActionLimits, DomainStep, Move, Stop, Turn, as_action, plan_step,
                                         step_json)
from vta_runtime.replay import decode_recorded
from vta_runtime.understanding import Parser, load_domain

DATA = Path(__file__).resolve().parent / "data"
#: what the recovery actor sends as a ControlCommand, never as a plan step
CONTROL = {"stop", "pause", "resume", "cancel"}


@pytest.fixture(scope="module")
def domain():
    return load_domain("home_robot")


def step(action: str, **args) -> m.PlanStep:
    """A dict-form step as a sender writes it, read as a plan carries it (a DomainStep where it does not fit)."""
    return plan_step(action, args)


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
            action = as_action(st["action"], st)  # raises ActionError when the contract lacks it
            seen.add(st["action"])
            assert check_step(action, ActionLimits.from_domain(domain)) == "", (text, st)
            assert decode(keys.PLAN, busmod_encode(m.Plan(steps=[action]))).steps == [action]
            # what a report shows of it holds every value the parser planned (and the defaults it acts on)
            assert {k: v for k, v in st.items() if v not in ("", None)}.items() <= step_json(action).items(), st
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
    (step("pick", superlative="heaviest", ordinal=2), ""),  # "the second heaviest"
    (step("pick", superlative="heaviest", ordinal=0), "places go from 1 to 100"),
    (step("find", superlative="biggest", ordinal=10**9), "places go from 1 to 100"),
])
def test_controller_step_checks(s, refused, domain):
    reason = check_step(s, ActionLimits.from_domain(domain))
    assert (reason == "") if not refused else (refused in reason), (s, reason)


def test_a_recorded_plan_in_the_dict_form_decodes_into_typed_actions():
    # what schema-1 recordings hold: a plan whose steps are {action, args}, as every sender wrote them
    old = msgspec.msgpack.encode({"type": "plan", "plan_id": "p1", "schema_version": 1, "steps": [
        {"action": "move", "args": {"direction": "left", "distance": 5.0}},
        {"action": "turn", "args": {"direction": "right"}},
        {"action": "orderBeverage", "args": {"size": "large"}}]})
    with pytest.raises(msgspec.ValidationError):  # the bus takes only today's form
        decode(keys.PLAN, old)
    plan = decode_recorded(keys.PLAN, old)
    assert plan.steps == [Move(direction="left", distance_m=5.0), Turn(direction="right", angle_deg=90.0),
                          DomainStep(name="orderBeverage", args={"size": "large"})]
    goal = decode_recorded(keys.GOAL, msgspec.msgpack.encode({"type": "action_goal", "schema_version": 1,
                                                              "action": "move", "args": {"distance_m": 2.5}}))
    assert goal.step == Move(distance_m=2.5) and goal.action == "move"


def test_a_step_with_a_stray_key_never_decodes():
    """{"distance": 5} beside the typed fields would be dropped by a lenient decoder, and the move read as the
    1 m default: it is refused, on the bus and at the dict door alike."""
    forged = msgspec.msgpack.encode({"type": "plan", "plan_id": "p1", "schema_version": m.SCHEMA_VERSION,
                                     "steps": [{"action": "move", "direction": "forward", "distance": 5.0}]})
    with pytest.raises(msgspec.ValidationError, match="unknown field `distance`"):
        decode(keys.PLAN, forged)
    with pytest.raises(msgspec.ValidationError):
        decode_recorded(keys.PLAN, forged)  # not an older message either
    with pytest.raises(ActionError, match="unknown field `distanc`"):
        as_action("move", {"distanc": 5.0})
    assert as_action("stop") == Stop() and check_step(Stop(), ActionLimits()) != ""
