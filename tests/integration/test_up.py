"""`vta up`: the router and one process per actor; a killed actor is restarted and the pipeline works."""
from __future__ import annotations

import asyncio
import json
import math
import os
import signal
import subprocess

from tests.conftest import ROOT, free_port, stop_up, vta_argv, write_deployment
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.testing import until
from vta_runtime.operator import DriveOptions, drive, send_text
from vta_runtime.observer import RunObserver

ACTORS = ["humanoid", "controller", "recovery", "intent"]


def deployment(tmp_path, port: int, actors: list[str] = ACTORS) -> str:
    return write_deployment(tmp_path, f"tcp/127.0.0.1:{port}", actors)


def test_up_runs_a_command_through_separate_processes(tmp_path):
    port = free_port()
    proc = subprocess.run(vta_argv("up", deployment(tmp_path, port), "--fast", "--text", "go to the kitchen",
                                   "--report", "-"), cwd=ROOT, capture_output=True, text=True, timeout=400)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    r = json.loads(proc.stdout)  # --report -: stdout is the report alone, the actors' lines go to stderr
    robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
    assert math.hypot(robot["x"] - kitchen["x"], robot["y"] - kitchen["y"]) < 0.3
    assert "all actors alive" in proc.stderr


async def _pids(bus: Bus, timeout: float = 30.0, names: list[str] = ACTORS) -> dict[str, int]:
    sub = bus.subscribe(keys.HEALTH)
    pids: dict[str, int] = {}

    async def collect():
        async for _k, msg in sub:
            if isinstance(msg, m.Health):
                pids[msg.actor] = msg.pid
                if set(names) <= set(pids):
                    return
    try:
        await asyncio.wait_for(collect(), timeout)
    finally:
        sub.close()
    return pids


async def test_killed_actor_is_restarted_and_pipeline_works(tmp_path):
    port = free_port()
    up = subprocess.Popen(vta_argv("up", deployment(tmp_path, port), "--fast"), cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, start_new_session=True)
    bus = None
    try:
        await asyncio.sleep(1.0)
        bus = Bus.open(BusConfig(mode="client", connect=[f"tcp/127.0.0.1:{port}"]))
        pids = await _pids(bus, 120)
        os.kill(pids["intent"], signal.SIGKILL)
        # wait for a heartbeat from a new intent process
        for _ in range(120):
            new = await _pids(bus, 30)
            if new["intent"] != pids["intent"]:
                break
            await asyncio.sleep(0.5)
        assert new["intent"] != pids["intent"], "intent was not restarted"
        assert all(new[a] == pids[a] for a in ACTORS if a != "intent"), "another actor died too"
        obs = RunObserver(bus)
        obs.start()
        ok = await drive(bus, obs, DriveOptions(texts=["go to the kitchen"], settle_timeout_s=180), asyncio.Event())
        assert ok
        rec = obs.utterances[obs.order[-1]]
        assert rec.plan_status == "succeeded", rec.to_json()
        k = obs.world.places["kitchen"]
        assert math.hypot(obs.robot.x - k.x, obs.robot.y - k.y) < 0.3
        obs.close()
    finally:
        if bus is not None:
            bus.close()
        out = stop_up(up)
    assert up.returncode == 0, out
    assert "intent: exited" in out and "restart" in out


async def _stream(bus: Bus, pcm, seq0: int = 0) -> None:
    """A remote microphone: 32 ms chunks in real time on the audio key."""
    import numpy as np

    audio = np.concatenate([np.zeros(4800, np.float32), pcm.astype(np.float32), np.zeros(19200, np.float32)])
    for i, s in enumerate(range(0, len(audio), 512)):
        bus.publish(keys.AUDIO, m.AudioChunk(seq=seq0 + i, pcm=audio[s:s + 512].tobytes(), t_audio=s / 16000),
                    actor="mic")
        await asyncio.sleep(0.032)


async def test_asr_killed_mid_utterance_is_restarted_and_nothing_else_crashes(tmp_path):
    from vta_runtime.hearing import Speaker, load_audio, to_mono_16k

    names = ACTORS + ["asr", "vad"]
    port = free_port()
    up = subprocess.Popen(vta_argv("up", deployment(tmp_path, port, names), "--fast"), cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, start_new_session=True)
    bus = None
    try:
        await asyncio.sleep(1.0)
        bus = Bus.open(BusConfig(mode="client", connect=[f"tcp/127.0.0.1:{port}"]))
        pids = await _pids(bus, 120, names)
        long_pcm, sr = Speaker().synthesize("go to the kitchen and then go to the bedroom and then wave to me "
                                            "and then turn around and come back to the hallway")
        long_pcm = to_mono_16k(long_pcm[:, None], sr)
        speech = asyncio.ensure_future(_stream(bus, long_pcm))
        await asyncio.sleep(1.5)  # mid-utterance
        os.kill(pids["asr"], signal.SIGKILL)
        await speech
        obs = RunObserver(bus)
        obs.start()
        for _ in range(120):
            hs = await _health_once(bus)
            if hs.get("asr", pids["asr"]) != pids["asr"]:
                break
            await asyncio.sleep(0.5)
        assert hs.get("asr") not in (None, pids["asr"]), "asr was not restarted"
        for a in names:
            if a != "asr":
                assert hs.get(a) == pids[a], f"{a} crashed too"
        # the pipeline works again: a spoken command moves the robot
        await asyncio.sleep(2.0)  # the new asr loads its model before it listens
        kitchen_wav = ROOT / "vta_runtime" / "assets" / "commands" / "go_to_the_kitchen.wav"
        in_kitchen = lambda: obs.world and obs.robot and math.hypot(  # noqa: E731
            obs.robot.x - obs.world.places["kitchen"].x, obs.robot.y - obs.world.places["kitchen"].y) < 0.3
        for attempt in range(3):
            # each try is new audio (its own sequence numbers: a repeat of the same ones is not new sound)
            await _stream(bus, load_audio(kitchen_wav), seq0=100_000 * (attempt + 1))
            ok = await until(lambda: in_kitchen() or any(u.dialog == "ask" for u in obs.utterances.values()
                                                         if u.source == "audio" and u.transcript), 30)
            if not in_kitchen() and any(u.dialog == "ask" and u.outcome == "confirm" for u in obs.utterances.values()):
                send_text(bus, "yes", observer=obs)  # unsure of what it heard, it asked: a person says yes
            ok = await until(in_kitchen, 60)
            if ok:
                break
        assert ok, ([{k: v for k, v in u.to_json().items() if k in ("transcript", "confidence", "dialog", "outcome", "plan_status", "reply")} for u in obs.utterances.values()], obs.replies)
        obs.close()
    finally:
        if bus is not None:
            bus.close()
        out = stop_up(up)
    assert "asr: exited" in out


async def _health_once(bus: Bus, seconds: float = 1.5) -> dict[str, int]:
    seen: dict[str, int] = {}
    sub = bus.subscribe(keys.HEALTH, on_message=lambda k, h: seen.__setitem__(h.actor, h.pid))
    await asyncio.sleep(seconds)
    sub.close()
    return seen


