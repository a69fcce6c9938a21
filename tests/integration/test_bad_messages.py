"""Malformed bytes and wrong message types on every subscribed key crash nothing and are counted."""
from __future__ import annotations

import asyncio
import math

from vta_runtime import bus as busmod
from vta_runtime import messages as m
from vta_runtime.keys import AnyPublisherStream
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
