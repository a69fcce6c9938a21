"""Malformed bytes and wrong message types on every subscribed key crash nothing and are counted."""
from __future__ import annotations

import asyncio
import math

import msgspec

from vta_runtime import bus as busmod
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.keys import AnyPublisherStream
from vta_runtime.messages.actions import Move, plan_step
from vta_runtime.operator import DriveOptions, drive
from vta_runtime.runtime import EmbeddedRuntime

GARBAGE = [b"", b"\x00", b"\xff" * 64, b"\x81\xa4type\xa9not_a_msg", b"not msgpack at all \x00\x01",
           busmod.encode(m.Health(actor="intruder"))]


def bad_payloads_for(stream) -> list[bytes]:
    wrong = [busmod.encode(t()) for t in (m.Health, m.AudioChunk, m.EStop) if t not in stream.types]
    return GARBAGE[:-1] + wrong


async def test_garbage_on_every_key_crashes_nothing(tmp_path):
    names = ["humanoid", "controller", "recovery", "intent", "asr", "vad", "recorder"]
    over = {"humanoid": {"fast": True}, "recovery": {"speak": False, "history_dir": str(tmp_path / "h")},
            "recorder": {"path": str(tmp_path / "r.rrd")}}
    async with EmbeddedRuntime(names, overrides=over) as rt:
        bus, obs, actors = rt.bus, rt.obs, list(rt.actors.values())
        assert await rt.wait_world(60)
        home = (obs.robot.x, obs.robot.y) if obs.robot else None
        sent: dict[str, int] = {a.name: 0 for a in actors}
        streams = {s for a in actors for s in a.subscribes}
        for stream in streams:
            key = (stream.key_for(bus.robot, "fuzzer") if isinstance(stream, AnyPublisherStream)
                   else stream.key(bus.robot))
            for payload in bad_payloads_for(stream):
                bus.put_raw(key, payload)
                for a in actors:
                    if stream in a.subscribes:
                        sent[a.name] += 1
        await asyncio.sleep(1.0)
        for a in actors:
            assert a.state == "running", a.name
            assert a.counters["decode_errors"] >= sent[a.name], (a.name, a.counters, sent[a.name])
            assert a.counters["handler_errors"] == 0, (a.name, a.counters)
        assert obs.robot is not None and home is not None
        assert math.hypot(obs.robot.x - home[0], obs.robot.y - home[1]) < 0.02, "garbage moved the robot"
        # and the pipeline still works
        ok = await drive(bus, obs, DriveOptions(texts=["go to the kitchen"], settle_timeout_s=180))
        assert ok
        k = obs.world.places["kitchen"]
        assert math.hypot(obs.robot.x - k.x, obs.robot.y - k.y) < 0.3


async def test_a_plan_step_under_another_name_is_held_to_the_same_limits():
    """{"distance": 5} is a 5 m move wherever a step is read: on the bus a stray key is refused at decoding (never
    read as the 1 m default), a 5 m move beyond a 2 m cap is refused by the controller, and nothing moves; the
    dict form that senders write reads it under its checked name, and within the cap the body moves what was
    checked."""
    over = {"humanoid": {"fast": True}, "controller": {"max_move_m": 2.0}}
    async with EmbeddedRuntime(["humanoid", "controller"], overrides=over) as rt:
        bus, obs, controller = rt.bus, rt.obs, rt["controller"]
        assert await rt.wait_world(60)
        results: dict[str, m.PlanResult] = {}
        bus.subscribe(keys.PLAN_RESULT, on_message=lambda _k, msg: results.__setitem__(msg.plan_id, msg)
                      if isinstance(msg, m.PlanResult) else None)

        async def run(plan_id: str, step) -> m.PlanResult:
            bus.publish(keys.PLAN, m.Plan(plan_id=plan_id, steps=[step]))
            for _ in range(600):
                if plan_id in results:
                    return results[plan_id]
                await asyncio.sleep(0.05)
            raise AssertionError(f"plan {plan_id} never ended")

        for _ in range(200):
            if obs.robot is not None:
                break
            await asyncio.sleep(0.05)
        home = (obs.robot.x, obs.robot.y)
        # a forged plan whose step has a key its action lacks: refused, counted, nothing runs
        errors = controller.counters["decode_errors"]
        forged = {"type": "plan", "plan_id": "stray", "schema_version": m.SCHEMA_VERSION,
                  "steps": [{"action": "move", "direction": "forward", "distance": 5.0}]}
        bus.put_raw(keys.PLAN.key(bus.robot), msgspec.msgpack.encode(forged))
        for _ in range(200):
            if controller.counters["decode_errors"] > errors:
                break
            await asyncio.sleep(0.05)
        assert controller.counters["decode_errors"] == errors + 1 and controller.counters["handler_errors"] == 0
        far = await run("far", Move(direction="forward", distance_m=5.0))
        assert far.status == "rejected" and "limit of 2 m" in far.results[0]["reason"], far
        await asyncio.sleep(0.3)
        assert "stray" not in results and controller.state == "running"
        assert math.hypot(obs.robot.x - home[0], obs.robot.y - home[1]) < 0.02, "a refused move moved the robot"
        near = await run("near", plan_step("move", {"direction": "forward", "distance": 1.5}))
        assert near.status == "succeeded", near
        await asyncio.sleep(0.3)
        assert 1.2 < math.hypot(obs.robot.x - home[0], obs.robot.y - home[1]) < 1.8, (obs.robot, home)
