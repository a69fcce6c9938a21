"""Faults against one real `vta up` deployment (router + one process per actor, real time): kill -9 and
SIGSTOP of single actors. The body comes to rest at once and never resumes by itself, every command
ends with a result, and nothing recorded is lost.

One deployment serves the whole module (starting it costs more than any one fault); every test
leaves it working again, and each waits for the actor it hurt to be back before it ends.
"""
from __future__ import annotations

import asyncio
import math
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.conftest import free_port, stop_up, vta_argv, write_deployment
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.history import read_latest
from vta_runtime.session import SessionObserver
from vta_runtime.testing import until

ACTORS = ["humanoid", "controller", "recovery", "intent"]


class Deployment:
    """A running `vta up` and the ways to hurt it."""

    def __init__(self, tmp: Path, endpoint: str, proc: subprocess.Popen) -> None:
        self.tmp, self.endpoint, self.proc = tmp, endpoint, proc
        self.history = tmp / "history" / "history.jsonl"

    async def connect(self) -> tuple[Bus, SessionObserver, "Heartbeats"]:
        bus = Bus.open(BusConfig(mode="client", connect=[self.endpoint]))
        obs = SessionObserver(bus)
        obs.start()
        beats = Heartbeats(bus)
        ok = await until(lambda: obs.world is not None and obs.robot is not None
                         and set(ACTORS) <= set(beats.latest), 180, poll=0.1)
        assert ok, f"deployment not up: heartbeats from {sorted(beats.latest)}"
        return bus, obs, beats


class Heartbeats:
    """The latest heartbeat of every actor, by the key it came on."""

    def __init__(self, bus: Bus) -> None:
        self.latest: dict[str, m.Health] = {}
        self.sub = bus.subscribe(keys.HEALTH, on_message=self._on)

    def _on(self, key: str, msg: object) -> None:
        if isinstance(msg, m.Health):
            self.latest[key.split("/")[2]] = msg

    def pid(self, actor: str) -> int:
        return self.latest[actor].pid

    async def restarted(self, actor: str, old_pid: int, timeout: float = 120) -> bool:
        return await until(lambda: actor in self.latest and self.latest[actor].pid != old_pid, timeout, poll=0.05)

    def close(self) -> None:
        self.sub.close()


@pytest.fixture(scope="module")
def deployment(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("up-faults")
    port = free_port()
    toml = write_deployment(tmp, f"tcp/127.0.0.1:{port}", ACTORS)
    log = open(tmp / "up.log", "w")
    # real time (no --fast): a navigation lasts long enough to be interrupted; cwd: its own out/ folder
    proc = subprocess.Popen(vta_argv("up", toml), cwd=tmp, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        yield Deployment(tmp, f"tcp/127.0.0.1:{port}", proc)
    finally:
        stop_up(proc)
        log.close()


def send(bus: Bus, obs: SessionObserver, text: str) -> str:
    uid = m.new_id()
    obs.record(uid, "text", time.monotonic())
    bus.publish(keys.TEXT, m.TextCommand(text=text, utterance_id=uid), actor="operator")
    return uid


def moved(a: m.RobotState, b: m.RobotState) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


async def start_navigation(bus: Bus, obs: SessionObserver, place: str) -> str:
    """Send the robot to the farther of `place` and the hallway, and wait until it drives."""
    uid = send(bus, obs, f"go to the {place}")
    assert await until(lambda: obs.robot.speed > 0.3, 60), f"never started moving to the {place}"
    return uid


async def test_killed_controller_stops_the_body_at_once_and_its_plan_ends_aborted(deployment):
    bus, obs, beats = await deployment.connect()
    try:
        here = obs.world.places
        far = max(("bedroom", "kitchen", "hallway"), key=lambda p: math.hypot(obs.robot.x - here[p].x,
                                                                               obs.robot.y - here[p].y))
        uid = await start_navigation(bus, obs, far)
        old = beats.pid("controller")
        at_kill = obs.robot
        os.kill(old, signal.SIGKILL)
        assert await until(lambda: obs.robot.t_mono > at_kill.t_mono and obs.robot.speed < 0.05, 10), \
            "the body drove on without its controller"
        # at once: the body stopped long before the supervisor could even restart the controller
        assert moved(obs.robot, at_kill) < 0.5, f"drove {moved(obs.robot, at_kill):.2f} m after the kill"
        assert await beats.restarted("controller", old), "the controller was not restarted"
        at_rest = obs.robot
        await asyncio.sleep(2.0)
        assert moved(obs.robot, at_rest) < 0.02 and obs.robot.speed < 0.05, "the old goal resumed by itself"
        # the abandoned plan is reported as aborted, with a reason, to the dialog and the history
        assert await obs.wait_settled(uid, 30), "the interrupted command never got a result"
        rec = obs.utterances[uid]
        assert rec.plan_status == "aborted", rec.to_json()
        assert "controller" in rec.results[-1]["reason"], rec.results
        assert await until(lambda: any(r.get("kind") == "result" and r.get("utterance_id") == uid
                                       and r.get("status") == "aborted" for r in read_latest(deployment.history, 0)),
                           10), "the history has no result for the interrupted command"
        # and the next command works
        uid2 = send(bus, obs, "go to the hallway" if far != "hallway" else "go to the kitchen")
        assert await obs.wait_settled(uid2, 120)
        assert obs.utterances[uid2].plan_status == "succeeded", obs.utterances[uid2].to_json()
    finally:
        beats.close()
        obs.close()
        bus.close()
