"""Several robots in one process on one zenoh session (benchmarks/load.py --actors runs them at scale):
each robot's actors on its own Bus (Bus.for_robot), real actors and physics, text path."""
from __future__ import annotations

import asyncio
import math
from pathlib import Path

from vta_runtime.bus import Bus, BusConfig
from vta_runtime.runtime import DriveOptions, build_actor, drive, start_all, stop_all
from vta_runtime.session import SessionObserver
from vta_runtime.testing import TEXT_ACTORS


async def _robot(bus: Bus, tmp: Path) -> dict:
    obs = SessionObserver(bus)
    obs.start()
    over = {"humanoid": {"fast": True}, "recovery": {"speak": False, "history_dir": str(tmp / f"h-{bus.robot}")}}
    actors = [build_actor(n, bus, {}, over.get(n)) for n in TEXT_ACTORS]
    await start_all(actors)
    mains = [asyncio.ensure_future(a.main()) for a in actors]
    await asyncio.wait_for(obs.world_ready.wait(), 60)
    return {"bus": bus, "obs": obs, "actors": actors, "mains": mains}


async def _close(rb: dict) -> None:
    rb["obs"].close()
    await stop_all(rb["actors"])
    for t in rb["mains"]:
        t.cancel()
    rb["bus"].close()


def _pose(rb: dict) -> tuple[float, float]:
    r = rb["obs"].robot
    return (r.x, r.y)


async def test_robots_sharing_a_process_obey_only_their_own_commands(tmp_path):
    first = Bus.open(BusConfig(robot="robot1", mode="embedded"))
    one = await _robot(first, tmp_path)
    two = await _robot(first.for_robot("robot2"), tmp_path)
    try:
        start1, start2 = _pose(one), _pose(two)
        ok = await drive(two["bus"], two["obs"], DriveOptions(texts=["move forward one meter"], settle_timeout_s=60),
                         asyncio.Event())
        assert ok
        assert math.dist(start2, _pose(two)) > 0.5, "robot2 did not move on its own command"
        assert math.dist(start1, _pose(one)) < 0.05, "robot1 moved on robot2's command"
        assert not any(r.source == "text" for r in one["obs"].utterances.values()), "robot1 saw robot2's command"
        # robot2 leaves the process: its Bus closes, the shared session (robot1's) stays and robot1 still obeys
        await _close(two)
        ok = await drive(first, one["obs"], DriveOptions(texts=["move forward one meter"], settle_timeout_s=60),
                         asyncio.Event())
        assert ok
        assert math.dist(start1, _pose(one)) > 0.5, "robot1 no longer obeys after robot2 left"
    finally:
        if not two["bus"]._closed:
            await _close(two)
        await _close(one)
