"""Several robots in one process on one zenoh session (benchmarks/load.py --actors runs them at scale):
each robot's actors on its own Bus (Bus.for_robot), real actors and physics, text path."""
from __future__ import annotations

import math
from pathlib import Path

from vta_runtime.bus import Bus, BusConfig
from vta_runtime.operator import DriveOptions, drive
from vta_runtime.runtime import EmbeddedRuntime
from vta_runtime.testing import TEXT_ACTORS


async def _robot(bus: Bus, tmp: Path) -> EmbeddedRuntime:
    over = {"humanoid": {"fast": True}, "recovery": {"speak": False, "history_dir": str(tmp / f"h-{bus.robot}")}}
    rt = await EmbeddedRuntime(TEXT_ACTORS, overrides=over, bus=bus).start()
    assert await rt.wait_world(60)
    return rt


async def _close(rt: EmbeddedRuntime) -> None:
    await rt.close()
    rt.bus.close()


def _pose(rt: EmbeddedRuntime) -> tuple[float, float]:
    r = rt.obs.robot
    return (r.x, r.y)


async def test_robots_sharing_a_process_obey_only_their_own_commands(tmp_path):
    first = Bus.open(BusConfig(robot="robot1", mode="embedded"))
    one = await _robot(first, tmp_path)
    two = await _robot(first.for_robot("robot2"), tmp_path)
    try:
        start1, start2 = _pose(one), _pose(two)
        ok = await drive(two.bus, two.obs, DriveOptions(texts=["move forward one meter"], settle_timeout_s=60))
        assert ok
        assert math.dist(start2, _pose(two)) > 0.5, "robot2 did not move on its own command"
        assert math.dist(start1, _pose(one)) < 0.05, "robot1 moved on robot2's command"
        assert not any(r.source == "text" for r in one.obs.utterances.values()), "robot1 saw robot2's command"
        # robot2 leaves the process: its Bus closes, the shared session (robot1's) stays and robot1 still obeys
        await _close(two)
        ok = await drive(first, one.obs, DriveOptions(texts=["move forward one meter"], settle_timeout_s=60))
        assert ok
        assert math.dist(start1, _pose(one)) > 0.5, "robot1 no longer obeys after robot2 left"
    finally:
        if not two.bus._closed:
            await _close(two)
        await _close(one)
