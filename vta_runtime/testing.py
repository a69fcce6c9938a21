"""A harness that runs the real actors in-process on an embedded bus, for tests and benchmarks.

    async with EmbeddedRobot(["humanoid", "controller", "recovery", "intent"], fast=True) as robot:
        rec = await robot.say("go to the kitchen")
        assert robot.distance_to("kitchen") < 0.3

Nothing here is a stand-in: the actors, the zenoh session and the simulation are the real ones.
"""
from __future__ import annotations

import asyncio
import math
import time
from pathlib import Path
from typing import Any

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.runtime import DriveOptions, build_actor, drive, start_all, stop_all
from vta_runtime.session import SessionObserver, UtteranceRecord

TEXT_ACTORS = ["humanoid", "controller", "recovery", "intent"]
AUDIO_ACTORS = ["humanoid", "controller", "recovery", "intent", "asr", "vad", "mic"]


async def until(predicate: Any, timeout: float = 60.0, poll: float = 0.02) -> bool:
    """Wait until predicate() is true, polling observed state; its last value at the deadline."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        await asyncio.sleep(poll)
    return bool(predicate())


class EmbeddedRobot:
    """The real actors on one in-process zenoh session, with an observer."""

    def __init__(self, names: list[str] | None = None, *, fast: bool = True, workdir: str | Path | None = None,
                 settings: dict[str, dict[str, Any]] | None = None, robot: str = "robot1") -> None:
        self.names = list(names or TEXT_ACTORS)
        self.fast = fast
        self.workdir = Path(workdir) if workdir else None
        self.settings = settings or {}
        self.robot_id = robot
        self.actors: dict[str, Actor] = {}
        self._mains: list[asyncio.Task[Any]] = []

    async def __aenter__(self) -> "EmbeddedRobot":
        self.bus = Bus.open(BusConfig(robot=self.robot_id, mode="embedded"))
        self.obs = SessionObserver(self.bus)
        self.obs.start()
        over: dict[str, dict[str, Any]] = {"humanoid": {"fast": self.fast}, "mic": {"realtime": not self.fast},
                                           "recovery": {"speak": False}}
        if self.workdir is not None:
            over["recovery"]["history_dir"] = str(self.workdir / "history")
            over["recorder"] = {"path": str(self.workdir / "run.rrd")}
        else:
            over["recovery"]["history_dir"] = ""
        for name, table in self.settings.items():
            over.setdefault(name, {}).update(table)
        built = [build_actor(n, self.bus, {}, over.get(n)) for n in self.names]
        await start_all(built)
        self.actors = {a.name: a for a in built}
        self._mains = [asyncio.get_running_loop().create_task(a.main(), name=f"main:{a.name}") for a in built]
        await asyncio.wait_for(self.obs.world_ready.wait(), 60)
        return self

    async def __aexit__(self, *exc: Any) -> None:
        self.obs.close()
        await stop_all(list(self.actors.values()))
        for t in self._mains:
            t.cancel()
        self.bus.close()

    # ---- talking to it ---------------------------------------------------------
    async def say(self, *texts: str, timeout: float = 180.0) -> UtteranceRecord:
        """Send typed commands in order, each after the previous settled; the last one's record."""
        ok = await drive(self.bus, self.obs, DriveOptions(texts=list(texts), settle_timeout_s=timeout),
                         asyncio.Event())
        if not ok:
            raise TimeoutError(f"{texts!r} did not settle")
        return self.obs.utterances[self.obs.order[-1]]

    def send(self, text: str) -> str:
        """Send one typed command without waiting; its utterance id."""
        uid = m.new_id()
        self.obs.record(uid, "text", time.monotonic())
        self.bus.publish(keys.TEXT, m.TextCommand(text=text, utterance_id=uid, robot=self.bus.robot),
                         actor="operator")
        return uid

    async def wait_for(self, predicate: Any, timeout: float = 60.0, poll: float = 0.01) -> bool:
        """Wait until predicate() is true (an event-driven poll of observed state)."""
        return await until(predicate, timeout, poll)

    # ---- what a user checks ------------------------------------------------------
    @property
    def state(self) -> m.RobotState:
        assert self.obs.robot is not None, "no robot state yet"
        return self.obs.robot

    @property
    def world(self) -> m.WorldState:
        assert self.obs.world is not None, "no world state yet"
        return self.obs.world

    def distance_to(self, place: str) -> float:
        p = self.world.places[place]
        return math.hypot(self.state.x - p.x, self.state.y - p.y)

    def moved_from(self, start: m.RobotState) -> float:
        st = self.state
        return math.hypot(st.x - start.x, st.y - start.y)
