"""Faults through real processes: the router dies mid-navigation, the audio key is flooded, a subscriber
is slow. The robot stops when it must, nothing that commands it is lost, and it works again after."""
from __future__ import annotations

import asyncio
import math
import subprocess
import sys
import time

import numpy as np

from tests.conftest import ROOT, free_port, vta_argv, wait_port
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.testing import until
from vta_runtime.observer import RunObserver

BODY = ["humanoid", "controller", "recovery", "intent"]


def start_router(port: int) -> subprocess.Popen:
    p = subprocess.Popen(vta_argv("router", "--listen", f"tcp/127.0.0.1:{port}"), cwd=ROOT,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_port(port)
    return p


def start_actors(spawn, endpoint: str, names: list[str], fast: bool) -> None:
    for n in names:
        extra = ["--set", '{"fast": true}'] if (n == "humanoid" and fast) else []
        if n == "recovery":
            extra = ["--set", '{"speak": false, "history_dir": ""}']
        spawn("actor", n, "--connect", endpoint, *extra)


async def connect(endpoint: str, names: list[str]) -> tuple[Bus, RunObserver]:
    bus = Bus.open(BusConfig(mode="client", connect=[endpoint]))
    obs = RunObserver(bus)
    obs.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if set(names) <= await asyncio.to_thread(bus.alive_actors, 0.5) and obs.world is not None:
            return bus, obs
        await asyncio.sleep(0.2)
    raise TimeoutError("actors did not come up")


async def test_router_killed_mid_navigation_robot_stops_and_recovers(spawn):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    router = start_router(port)
    start_actors(spawn, endpoint, BODY, fast=False)  # real time: a navigation long enough to interrupt
    bus, obs = await connect(endpoint, BODY)
    try:
        uid = m.new_id()
        obs.record(uid, "text", time.monotonic())
        bus.publish(keys.TEXT, m.TextCommand(text="go to the bedroom", utterance_id=uid), actor="operator")
        assert await until(lambda: obs.robot is not None and obs.robot.speed > 0.3, 60), "never started moving"
        router.kill()
        router.wait()
        await asyncio.sleep(5.0)  # longer than the 3 s dead-man: the body must stop on its own
        router = start_router(port)
        # actors reconnect by themselves; the first fresh state shows the robot at rest, not at the bedroom
        t_back = time.monotonic()
        assert await until(lambda: obs.robot is not None and obs.robot.t_mono > t_back, 60), "no state after restart"
        await asyncio.sleep(1.0)
        st = obs.robot
        bedroom = obs.world.places["bedroom"]
        assert st.speed < 0.05, f"still moving after the router died ({st.speed:.2f} m/s)"
        assert math.hypot(st.x - bedroom.x, st.y - bedroom.y) > 1.0, "the old motion went on"
        x0, y0 = st.x, st.y
        await asyncio.sleep(2.0)
        assert math.hypot(obs.robot.x - x0, obs.robot.y - y0) < 0.02, "an old motion resumed on its own"
        # and the next command works (the interrupted one's result died with the router: wait for the new one)
        uid2 = m.new_id()
        obs.record(uid2, "text", time.monotonic())
        bus.publish(keys.TEXT, m.TextCommand(text="go to the hallway", utterance_id=uid2), actor="operator")
        assert await obs.wait_settled(uid2, 120)
        assert obs.utterances[uid2].plan_status == "succeeded", obs.utterances[uid2].to_json()
        hall = obs.world.places["hallway"]
        assert math.hypot(obs.robot.x - hall.x, obs.robot.y - hall.y) < 0.3
    finally:
        obs.close()
        bus.close()
        router.kill()




async def test_audio_flood_loses_no_command_and_no_stop(router, spawn):
    names = BODY + ["vad"]
    start_actors(spawn, router, names, fast=True)
    bus, obs = await connect(router, names)
    health: dict[str, m.Health] = {}
    hsub = bus.subscribe(keys.HEALTH, on_message=lambda k, h: health.__setitem__(h.actor, h))
    try:
        noise = (np.random.default_rng(0).standard_normal(512) * 0.05).astype(np.float32).tobytes()
        n_cmd, n_stop, n_audio = 20, 5, 20000
        uids = []
        stops_before = 0
        await until(lambda: "humanoid" in health, 10)
        stops_before = health["humanoid"].urgent_received
        for i in range(n_audio):
            bus.publish(keys.AUDIO, m.AudioChunk(seq=i, pcm=noise), actor="mic")
            if i % (n_audio // n_cmd) == 0 and len(uids) < n_cmd:
                uid = m.new_id()
                uids.append(uid)
                obs.record(uid, "text", time.monotonic())
                bus.publish(keys.TEXT, m.TextCommand(text="what are you doing", utterance_id=uid), actor="operator")
            if i % (n_audio // n_stop) == 1:
                bus.publish(keys.ESTOP, m.EStop(reason="flood test"), actor="operator")
            if i % 200 == 0:
                await asyncio.sleep(0)
        assert await until(lambda: all(obs.utterances[u].settled.is_set() for u in uids), 120), \
            ("a command was lost under the audio flood", len(uids),
             [str(obs.utterances[u].to_json()) for u in uids if not obs.utterances[u].settled.is_set()])
        assert all(obs.utterances[u].dialog == "execute" for u in uids)
        await asyncio.sleep(1.5)
        assert await until(lambda: "vad" in health, 10), "the VAD's heartbeat stopped under the flood"
        # >=: under this load a dead-man stop may come on top (a heartbeat late by > 3 s), never fewer
        assert health["humanoid"].urgent_received - stops_before >= n_stop, "a stop was lost"
        vad = health["vad"]
        assert vad.decode_errors == 0 and vad.handler_errors == 0
        # every audio chunk is accounted for: received by the VAD, dropped in its inbox, or dropped by zenoh
        assert vad.received <= n_audio + 1
        print(f"audio flood: sent {n_audio}, VAD received {vad.received}, inbox drops {vad.dropped}")
    finally:
        hsub.close()
        obs.close()
        bus.close()


SLOW_SUBSCRIBER = r"""
import sys, time, zenoh, json
conf = zenoh.Config()
conf.insert_json5("mode", '"client"')
conf.insert_json5("connect/endpoints", json.dumps([sys.argv[1]]))
s = zenoh.open(conf)
sub = s.declare_subscriber("vta/**", lambda sample: time.sleep(0.05))  # a badly written, slow subscriber
print("ready", flush=True)
time.sleep(600)
"""


async def test_slow_subscriber_never_blocks_the_stop(router, spawn):
    start_actors(spawn, router, BODY, fast=False)
    slow = subprocess.Popen([sys.executable, "-c", SLOW_SUBSCRIBER, router],
                            stdout=subprocess.PIPE, text=True)
    bus, obs = await connect(router, BODY)
    try:
        assert slow.stdout.readline().strip() == "ready"
        uid = m.new_id()
        obs.record(uid, "text", time.monotonic())
        bus.publish(keys.TEXT, m.TextCommand(text="go to the bedroom", utterance_id=uid), actor="operator")
        assert await until(lambda: obs.robot is not None and obs.robot.speed > 0.3, 60)
        await asyncio.sleep(1.0)
        t0 = time.monotonic()
        bus.publish(keys.ESTOP, m.EStop(reason="slow subscriber test"), actor="operator")
        assert await until(lambda: obs.stops and obs.stops[0].time_to_still_s is not None, 10), \
            "the stop did not get through"
        s = obs.stops[0]
        assert s.time_to_still_s <= 0.3
        assert time.monotonic() - t0 < 5.0
        await asyncio.sleep(0.5)
        assert obs.robot.speed < 0.05
    finally:
        slow.kill()
        obs.close()
        bus.close()
