"""Dialog paths through the running actors: clarify, confirm, no, stop, timeout, failures, history."""
from __future__ import annotations

import asyncio
import json

from tests.conftest import run_report, run_vta
from vta_runtime.testing import EmbeddedRobot


def test_ambiguous_object_then_the_blue_one(tmp_path):
    """The issue's acceptance command: ends with the blue cup held."""
    r = run_report(tmp_path, "--text", "pick up the cup", "--text", "the blue one", "--fast")
    first, answer = r["utterances"]
    assert first["dialog"] == "ask" and "red cup or the blue cup" in first["reply"].lower()
    assert answer["dialog"] == "execute"
    assert r["world"]["robot"]["held_object"] == "blue cup"
    assert r["world"]["objects"]["blue cup"]["held"] or r["world"]["robot"]["held_object"] == "blue cup"


async def test_missing_slot_answer_then_act(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        ask = await robot.say("go")
        assert ask.dialog == "ask" and "where" in ask.reply.lower()
        act = await robot.say("the kitchen")
        assert act.dialog == "execute" and act.plan_status == "succeeded"
        assert robot.distance_to("kitchen") < 0.3


async def test_risky_command_then_no_never_moves(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        start = robot.state
        ask = await robot.say("move forward 5 meters")
        assert ask.dialog == "ask" and ask.outcome == "confirm"
        no = await robot.say("no")
        assert no.dialog == "cancelled"
        again = await robot.say("yes")  # a late "yes" must not revive it
        assert again.dialog != "execute"
        await asyncio.sleep(0.5)
        assert robot.moved_from(start) < 0.02


async def test_risky_command_then_yes_acts(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        start = robot.state
        await robot.say("move forward 3 meters")
        yes = await robot.say("yes")
        if yes.dialog == "execute":
            assert abs(robot.moved_from(start) - 3.0) < 0.15
        else:  # 3 m is within the act threshold for this domain: it acted at once
            assert robot.moved_from(start) > 2.8


async def test_stop_during_confirmation(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        start = robot.state
        await robot.say("move forward 5 meters")
        stop = await robot.say("stop")
        assert stop.dialog == "stop"
        assert robot.obs.stops, "no e-stop published"
        late = await robot.say("yes")
        assert late.dialog != "execute"
        await asyncio.sleep(0.5)
        assert robot.moved_from(start) < 0.02


async def test_question_times_out(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path, settings={"recovery": {"answer_timeout_s": 0.5}}) as robot:
        start = robot.state
        await robot.say("move forward 5 meters")
        assert await robot.wait_for(lambda: any("answer" in r.lower() for r in robot.obs.replies), timeout=10)
        late = await robot.say("yes")
        assert late.dialog != "execute"
        assert robot.moved_from(start) < 0.02


async def test_failure_is_explained(tmp_path):
    # two people stand where the robot would have to stand to reach the phone on the coffee table
    people = [{"name": "alex", "x": 8.43, "y": 5.6, "yaw": 90.0}, {"name": "robin", "x": 9.3, "y": 5.9, "yaw": 180.0}]
    async with EmbeddedRobot(fast=True, workdir=tmp_path, settings={"humanoid": {"people": people}}) as robot:
        rec = await robot.say("pick up the phone")
        assert rec.results and rec.results[0]["status"] in ("rejected", "failed")
        assert await robot.wait_for(lambda: any("reach" in r.lower() for r in robot.obs.replies), timeout=10), \
            robot.obs.replies


async def test_new_command_replaces_pending_question(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        await robot.say("pick up the cup")
        rec = await robot.say("go to the office")
        assert rec.dialog == "execute" and robot.distance_to("office") < 0.3
        assert robot.state.held_object == ""


def test_history_records_every_utterance(tmp_path):
    run_report(tmp_path, "--text", "go to the kitchen", "--text", "tell me a story", "--fast")
    hist = tmp_path / "out" / "history"
    lines = [json.loads(x) for x in (hist / "history.jsonl").read_text().splitlines()]
    texts = [x.get("text") for x in lines if x["kind"] == "turn"]
    assert texts == ["go to the kitchen", "tell me a story"]
    assert any(x["kind"] == "result" and x["status"] == "succeeded" for x in lines)
    rejected = [json.loads(x) for x in (hist / "rejected.jsonl").read_text().splitlines()]
    assert [x["text"] for x in rejected] == ["tell me a story"]
    out = run_vta("history", "-n", "5", "--dir", str(hist))
    assert out.returncode == 0 and "go to the kitchen" in out.stdout and "story" in out.stdout


def test_history_survives_a_torn_line(tmp_path):
    from vta_runtime.history import read_latest

    p = tmp_path / "history.jsonl"
    p.write_text('{"kind": "turn", "text": "a"}\n{"kind": "turn", "text": "b"}\n{"kind": "tu')
    assert [r["text"] for r in read_latest(p, 10)] == ["a", "b"]


async def test_repeated_failures_offer_examples_then_cool_down(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        replies = []
        for text in ("blorp the zinger", "flibber jabber", "wibble the quux", "zorp zorp"):
            rec = await robot.say(text)
            assert rec.dialog in ("reject", "ask") and not rec.plan
            replies.append(rec.reply)
        assert "trouble" in replies[2].lower() and "'" in replies[2], replies  # examples offered once...
        assert "trouble" not in replies[3].lower(), replies  # ...then no nagging during the cooldown
