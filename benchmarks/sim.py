"""Benchmark of vta_runtime.sim: fast stepping speed, real-time control jitter, path planning time.

Run: .venv/bin/python benchmarks/sim.py [--realtime-s 3]
"""
from __future__ import annotations

import argparse
import asyncio
import statistics
import time

from vta_runtime.sim import HomeSim, SimSettings


def fast_tour(sleep: bool) -> tuple[float, float]:
    """Drive a tour across the house as fast as possible; (sim seconds, wall seconds)."""
    sim = HomeSim(SimSettings(sleep=sleep))
    t_wall = time.perf_counter()
    for i, loc in enumerate(["kitchen", "office", "bedroom", "living room", "charging station"]):
        sim.submit(f"g{i}", "navigate", {"location": loc})
        while sim.goal is not None:
            sim.step_control()
    return sim.time, time.perf_counter() - t_wall


def idle_speed(sleep: bool, seconds: float = 10.0) -> float:
    """Real-time factor of plain stepping with nothing moving."""
    sim = HomeSim(SimSettings(sleep=sleep))
    n = int(seconds / sim.control_dt)
    t = time.perf_counter()
    for _ in range(n):
        sim.step_control()
    return seconds / (time.perf_counter() - t)


async def realtime_jitter(seconds: float) -> list[float]:
    """Pace step_control at control_dt with asyncio.sleep to absolute deadlines; tick periods."""
    sim = HomeSim(SimSettings())
    sim.submit("g", "navigate", {"location": "kitchen"})
    dt = sim.control_dt
    loop = asyncio.get_running_loop()
    start = loop.time()
    stamps = []
    k = 0
    while loop.time() - start < seconds:
        stamps.append(time.perf_counter())
        sim.step_control()
        k += 1
        delay = start + k * dt - loop.time()
        await asyncio.sleep(max(0.0, delay))
    return [b - a for a, b in zip(stamps, stamps[1:])]


def plan_times(n: int = 10) -> list[float]:
    sim = HomeSim(SimSettings())
    out = []
    for _ in range(n):
        t = time.perf_counter()
        path = sim.grid.plan((9.3, 3.75), (0.9, 6.0), sim.inflation, sim.comfort)  # home -> counter
        out.append((time.perf_counter() - t) * 1000)
        assert path is not None
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--realtime-s", type=float, default=3.0)
    a = ap.parse_args()
    sim_s, wall_s = fast_tour(sleep=True)
    print(f"fast tour (5 navigations, sleep on):  {sim_s:.1f} s sim in {wall_s:.2f} s wall = {sim_s / wall_s:.1f}x real time")
    sim_s2, wall_s2 = fast_tour(sleep=False)
    print(f"fast tour (sleep off):                 {sim_s2:.1f} s sim in {wall_s2:.2f} s wall = {sim_s2 / wall_s2:.1f}x real time")
    print(f"idle stepping: sleep on {idle_speed(True):.1f}x, sleep off {idle_speed(False):.1f}x real time")
    periods = asyncio.run(realtime_jitter(a.realtime_s))
    ms = sorted(p * 1000 for p in periods)
    p99 = ms[int(0.99 * (len(ms) - 1))]
    jitter = statistics.pstdev(ms)
    print(f"real-time pacing {a.realtime_s:g} s: period mean {statistics.mean(ms):.2f} ms (target 20), "
          f"std {jitter:.2f} ms, p99 {p99:.2f} ms, max {ms[-1]:.2f} ms, n={len(ms)}")
    pt = plan_times()
    print(f"A* across the house (charging station -> kitchen counter): median {statistics.median(pt):.1f} ms, "
          f"max {max(pt):.1f} ms")
    rtf = min(sim_s / wall_s, sim_s2 / wall_s2)
    print(f"SUMMARY sim: fast {sim_s / wall_s:.0f}x real time (>=5x target {'met' if rtf >= 5 else 'MISSED'}, "
          f"{sim_s2 / wall_s2:.0f}x without sleep), control jitter std {jitter:.2f} ms / p99 {p99:.1f} ms, "
          f"path plan {statistics.median(pt):.0f} ms")


if __name__ == "__main__":
    main()
