"""Typed messages cross real processes through a real zenoh router."""
from __future__ import annotations

import asyncio
import math

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.messages.actions import Navigate


async def _next(sub, typ, timeout=60.0, pred=lambda msg: True):
    async def loop():
        async for _key, msg in sub:
            if isinstance(msg, typ) and pred(msg):
                return msg
    return await asyncio.wait_for(loop(), timeout)


async def test_world_state_and_goal_cross_processes(router, spawn):
    """A humanoid actor process publishes its world; a goal from this process moves it."""
    spawn("actor", "humanoid", "--connect", router, "--set", '{"fast": true}')
    bus = Bus.open(BusConfig(mode="client", connect=[router]))
    try:
        world_sub = bus.subscribe(keys.WORLD)
        action_sub = bus.subscribe(keys.ACTION)
        world = await _next(world_sub, m.WorldState, timeout=90)
        assert "kitchen" in world.places and "red cup" in world.objects
        goal = m.ActionGoal(goal_id=m.new_id(), step=Navigate(location="kitchen"))
        bus.publish(keys.GOAL, goal, actor="controller")
        res = await _next(action_sub, m.ActionResult, timeout=120, pred=lambda r: r.goal_id == goal.goal_id)
        assert res.status == "succeeded", res.reason
        state_sub = bus.subscribe(keys.ROBOT_STATE)
        st = await _next(state_sub, m.RobotState)
        k = world.places["kitchen"]
        assert math.hypot(st.x - k.x, st.y - k.y) < 0.3
    finally:
        bus.close()


async def test_liveliness_token_per_actor(router, spawn):
    spawn("actor", "controller", "--connect", router)
    bus = Bus.open(BusConfig(mode="client", connect=[router]))
    try:
        for _ in range(100):
            if "controller" in await asyncio.to_thread(bus.alive_actors, 0.5):
                break
            await asyncio.sleep(0.2)
        assert "controller" in await asyncio.to_thread(bus.alive_actors, 0.5)
    finally:
        bus.close()
