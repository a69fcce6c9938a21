"""A harness that runs the real actors in-process on an embedded bus, for tests and benchmarks.

    async with EmbeddedRobot(["humanoid", "controller", "recovery", "intent"], fast=True) as robot:
        rec = await robot.say("go to the kitchen")
        assert robot.distance_to("kitchen") < 0.3

Nothing here is a stand-in: the actors, the zenoh session and the simulation are the real ones. It is a
`vta_runtime.Robot` with test defaults (fast, text-only actors, files under `workdir`).
"""
from __future__ import annotations

import asyncio
import math
import time
from pathlib import Path
from typing import Any

from vta_runtime import messages as m
from vta_runtime.robot import Robot, RobotOptions
from vta_runtime.operator import DriveOptions, drive
from vta_runtime.observer import UtteranceRecord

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


class EmbeddedRobot(Robot):
    """The real actors on one in-process zenoh session, with an observer."""

    def __init__(self, names: list[str] | None = None, *, fast: bool = True, workdir: str | Path | None = None,
                 settings: dict[str, dict[str, Any]] | None = None, robot: str = "robot1") -> None:
        self.names = list(names or TEXT_ACTORS)
        self.workdir = Path(workdir) if workdir else None
        super().__init__(RobotOptions(
            fast=fast, actors=self.names, robot=robot, settings=settings or {}, trace_limit=None,
            history_dir=str(self.workdir / "history") if self.workdir else "",
            record=str(self.workdir / "run.rrd") if self.workdir else ""))
        self.fast = fast

    async def __aenter__(self) -> "EmbeddedRobot":
        await self.start()
        return self

    # ---- talking to it ---------------------------------------------------------
    async def say(self, *texts: str, timeout: float = 180.0) -> UtteranceRecord:  # type: ignore[override]
        """Send typed commands in order, each after the previous settled; the last one's record."""
        assert self.bus is not None and self.obs is not None
        if not await drive(self.bus, self.obs, DriveOptions(texts=list(texts), settle_timeout_s=timeout)):
            raise TimeoutError(f"{texts!r} did not settle")
        return self.obs.utterances[self.obs.order[-1]]

    async def wait_for(self, predicate: Any, timeout: float = 60.0, poll: float = 0.01) -> bool:
        """Wait until predicate() is true (an event-driven poll of observed state)."""
        return await until(predicate, timeout, poll)

    # ---- what a user checks ------------------------------------------------------
    @property
    def state(self) -> m.RobotState:
        assert self.obs is not None and self.obs.robot is not None, "no robot state yet"
        return self.obs.robot

    @property
    def world(self) -> m.WorldState:
        assert self.obs is not None and self.obs.world is not None, "no world state yet"
        return self.obs.world

    def moved_from(self, start: m.RobotState) -> float:
        st = self.state
        return math.hypot(st.x - start.x, st.y - start.y)
