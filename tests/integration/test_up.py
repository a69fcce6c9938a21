"""`vta up`: the router and one process per actor; a killed actor is restarted and the pipeline works."""
from __future__ import annotations

import asyncio
import json
import math
import os
import signal
import subprocess
import sys

from tests.conftest import ROOT, free_port, vta_argv
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.runtime import DriveOptions, drive
from vta_runtime.session import SessionObserver

ACTORS = ["humanoid", "controller", "recovery", "intent"]


def deployment(tmp_path, port: int) -> str:
    p = tmp_path / "deploy.toml"
    p.write_text(f"""
robot = "robot1"
[router]
endpoint = "tcp/127.0.0.1:{port}"
[up]
actors = {json.dumps(ACTORS)}
restart_backoff_s = [0.2, 0.5]
[actors.recovery]
speak = false
history_dir = "{tmp_path / 'history'}"
""")
    return str(p)


def test_up_runs_a_command_through_separate_processes(tmp_path):
    port = free_port()
    report = tmp_path / "r.json"
    proc = subprocess.run(vta_argv("up", deployment(tmp_path, port), "--fast", "--text", "go to the kitchen",
                                   "--report", str(report)), cwd=ROOT, capture_output=True, text=True, timeout=400)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    r = json.loads(report.read_text())
    robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
    assert math.hypot(robot["x"] - kitchen["x"], robot["y"] - kitchen["y"]) < 0.3
    assert "all actors alive" in proc.stdout


async def _pids(bus: Bus, timeout: float = 30.0) -> dict[str, int]:
    sub = bus.subscribe(keys.HEALTH)
    pids: dict[str, int] = {}

    async def collect():
        async for _k, msg in sub:
            if isinstance(msg, m.Health):
                pids[msg.actor] = msg.pid
                if set(ACTORS) <= set(pids):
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
        obs = SessionObserver(bus)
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
        up.send_signal(signal.SIGINT)
        try:
            out, _ = up.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(up.pid, signal.SIGKILL)
            out, _ = up.communicate()
    assert up.returncode == 0, out
    assert "intent: exited" in out and "restart" in out
