"""`vta up` on the secure profile: real router, real actor processes, each with its own credentials."""
from __future__ import annotations

import asyncio
import json
import math
import os
import signal
import subprocess
import time

from tests.conftest import ROOT, free_port, vta_argv, write_deployment
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.messages.actions import Navigate
from vta_runtime.testing import until
from vta_runtime.security import init_deployment
from vta_runtime.observer import RunObserver

ACTORS = ["humanoid", "controller", "recovery", "intent"]


def secure_deployment(tmp_path) -> tuple[str, str, object]:
    """A deployment TOML like deploy/secure.toml, on a fresh directory of credentials and a free port."""
    port = free_port()
    sec = tmp_path / "secure"
    init_deployment(sec, actors=[*ACTORS, "mic"], port=port)
    endpoint = f"tls/127.0.0.1:{port}"
    return write_deployment(tmp_path, endpoint, ACTORS, security_dir=sec), endpoint, sec


def test_secure_up_runs_a_command_end_to_end(tmp_path):
    toml, _ep, _sec = secure_deployment(tmp_path)
    report = tmp_path / "r.json"
    proc = subprocess.run(vta_argv("up", toml, "--fast", "--text", "go to the kitchen", "--report", str(report)),
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "all actors alive" in proc.stdout
    r = json.loads(report.read_text())
    robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
    assert math.hypot(robot["x"] - kitchen["x"], robot["y"] - kitchen["y"]) < 0.3




async def test_unpermitted_goal_does_not_move_the_robot_and_anyones_stop_works(tmp_path):
    toml, ep, sec = secure_deployment(tmp_path)
    # real time (no --fast): a navigation lasts long enough to be stopped halfway
    # the output goes to a file: an undrained pipe would fill with the router's log and stall it
    log = open(tmp_path / "up.log", "w")
    up = subprocess.Popen(vta_argv("up", toml), cwd=ROOT, stdout=log, stderr=subprocess.STDOUT,
                          start_new_session=True)
    op = mic = None
    try:
        op = Bus.open(BusConfig(mode="client", connect=[ep], config_file=str(sec / "clients/operator.json5")))
        mic = Bus.open(BusConfig(mode="client", connect=[ep], config_file=str(sec / "clients/mic.json5")))
        obs = RunObserver(op)
        obs.start()
        assert await until(lambda: obs.robot is not None and obs.world is not None
                            and set(ACTORS) <= op.alive_actors(0.3), 120), "deployment did not come up"
        x0, y0 = obs.robot.x, obs.robot.y

        # an authenticated actor without the permission sends the body a goal and the controller a plan
        mic.publish(keys.GOAL, m.ActionGoal(goal_id="evil", step=Navigate(location="kitchen")))
        mic.publish(keys.PLAN, m.Plan(plan_id="evil", steps=[Navigate(location="kitchen")]))
        await asyncio.sleep(3.0)
        assert math.hypot(obs.robot.x - x0, obs.robot.y - y0) < 0.05, "the robot moved on an unpermitted goal"
        assert obs.robot.speed < 0.05

        # the operator's command is obeyed ...
        uid = m.new_id()
        obs.record(uid, "text", time.monotonic())
        op.publish(keys.TEXT, m.TextCommand(text="go to the kitchen", utterance_id=uid), actor="operator")
        assert await until(lambda: math.hypot(obs.robot.x - x0, obs.robot.y - y0) > 0.4, 60), "never moved"
        # ... and a stop from an actor that moves nothing (the mic) stops it
        mic.publish(keys.ESTOP, m.EStop(reason="test stop", source="mic"), actor="mic")
        assert await until(lambda: obs.robot.speed < 0.05, 10), "did not stop"
        await asyncio.sleep(1.5)
        k = obs.world.places["kitchen"]
        assert obs.robot.speed < 0.05
        assert math.hypot(obs.robot.x - k.x, obs.robot.y - k.y) > 0.5, "kept going to the kitchen"
        assert obs.utterances[uid].plan_status != "succeeded"
        obs.close()
    finally:
        for b in (op, mic):
            if b is not None:
                b.close()
        up.send_signal(signal.SIGINT)
        try:
            up.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(up.pid, signal.SIGKILL)
            up.wait()
        log.close()
    out = (tmp_path / "up.log").read_text(errors="replace")
    # the router's log shows who tried
    assert "Username(mic)" in out and "unauthorized to Put (ingress) on vta/robot1/controller/goal" in out
