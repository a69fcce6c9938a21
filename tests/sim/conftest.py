"""Shared helpers for the simulation tests: real MuJoCo, stepped as fast as possible."""
from __future__ import annotations

import pytest

from vta_runtime.sim import HomeSim, SimSettings


def run_goal(sim: HomeSim, goal_id: str, action: str, args: dict, limit_s: float = 120.0):
    """Submit a goal and step until its result; returns (ok, reason, result event, all events)."""
    ok, reason = sim.submit(goal_id, action, args)
    events = []
    t0 = sim.time
    while sim.time - t0 < limit_s:
        for e in sim.step_control():
            events.append(e)
            if e.kind == "result" and e.goal_id == goal_id:
                return ok, reason, e, events
    raise AssertionError(f"{action} {args} did not finish within {limit_s} s of sim time")


@pytest.fixture
def sim() -> HomeSim:
    return HomeSim(SimSettings())


@pytest.fixture(scope="module")
def shared_sim() -> HomeSim:
    """One sim for a sequence of dependent steps (saves start-up and travel time)."""
    return HomeSim(SimSettings())


@pytest.fixture
def run():
    """The `run_goal` helper as a fixture (test modules here are not a package)."""
    return run_goal
