"""The body's e-stop does not wait for its event loop: a stop that arrives while the loop is blocked (a long physics
tick, a path plan, other robots' actors in one process, a loaded machine) commands zero velocity at once."""
from __future__ import annotations

import asyncio
import threading
import time

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.messages.actions import Navigate
from vta_runtime.runtime import EmbeddedRuntime
from vta_runtime.testing import until


async def test_a_stop_commands_zero_velocity_while_the_bodys_event_loop_is_blocked():
    rt = await EmbeddedRuntime(["humanoid"], overrides={"humanoid": {"watch": []}}).start()
    try:
        hum = rt.actors["humanoid"]
        sim = hum.sim
        rt.bus.publish(keys.GOAL, m.ActionGoal(goal_id="g1", step=Navigate(location="kitchen")), actor="controller")
        assert await until(lambda: sim.speed() > 0.3, 20), sim.speed()
        halted: list[float] = []
        real_halt = sim.halt
        sim.halt = lambda reason="": (real_halt(reason), halted.append(time.monotonic()))  # type: ignore[method-assign]
        t_sent = [0.0]

        def stop_from_elsewhere() -> None:  # e.g. the spotter's reader thread
            time.sleep(0.05)
            t_sent[0] = time.monotonic()
            rt.bus.publish(keys.ESTOP, m.EStop(reason="test", source="operator"), actor="operator")

        threading.Thread(target=stop_from_elsewhere).start()
        time.sleep(0.6)  # the loop is blocked: no tick, no urgent task runs meanwhile
        t_unblocked = time.monotonic()
        assert halted and halted[0] < t_unblocked, "zero velocity waited for the event loop"
        assert halted[0] - t_sent[0] < 0.3, halted[0] - t_sent[0]
        assert [sim.data.ctrl[a] for a in sim.a_base] == [0.0, 0.0, 0.0]
        assert await until(lambda: sim.goal is None and sim.speed() < 0.05, 5), sim.speed()
        assert hum.estops >= 1  # and the loop's own stop followed (the goal's result, the queue dropped)
    finally:
        await rt.close()
