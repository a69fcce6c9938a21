"""Running actors: the embedded single-process default and the pieces `vta actor` and `vta up` share."""
from __future__ import annotations

import asyncio
import logging
import signal
import sys
import time
from dataclasses import dataclass, field
from typing import Any

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor, load_settings
from vta_runtime.actors import actor_class
from vta_runtime.bus import Bus
from vta_runtime.session import SessionObserver

log = logging.getLogger("vta.runtime")

#: start order: the body and the controller first, sources last, so nothing is said before it can act
EMBEDDED_ORDER = ("recorder", "humanoid", "controller", "recovery", "intent", "asr", "vad", "mic")


def build_actor(name: str, bus: Bus, config: dict[str, Any], overrides: dict[str, Any] | None = None) -> Actor:
    """An actor with its settings from the config's [actors.NAME] table, then overrides."""
    cls = actor_class(name)
    table = dict(config.get("actors", {}).get(name, {}))
    table.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return cls(bus, load_settings(cls.settings_type, table, origin=f"[actors.{name}]"))


async def start_all(actors: list[Actor]) -> None:
    for a in actors:
        await a.start()


async def stop_all(actors: list[Actor], drain_timeout: float = 2.0) -> None:
    for a in reversed(actors):
        await a.shutdown(drain_timeout)


def install_signal_handlers(stop: asyncio.Event) -> None:
    """SIGINT/SIGTERM set the stop event: drain, flush, close."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError):
            pass


async def wait_alive(bus: Bus, names: set[str] | list[str], timeout: float) -> set[str]:
    """Wait until each named actor has sent a heartbeat while running (its models are loaded); the ones
    still missing at the deadline (empty: all there)."""
    need, alive = set(names), set()
    ready = asyncio.Event()

    def on_health(key: str, msg: Any) -> None:
        if getattr(msg, "state", "") == "running" and getattr(msg, "actor", "") in need:
            alive.add(msg.actor)
            if alive >= need:
                ready.set()

    sub = bus.subscribe(keys.HEALTH, loop=asyncio.get_running_loop(), on_message=on_health)
    try:
        await asyncio.wait_for(ready.wait(), timeout)
    except asyncio.TimeoutError:
        pass
    finally:
        sub.close()
    return need - alive


@dataclass
class DriveOptions:
    """What to say to the robot and how to wait for it."""

    texts: list[str] = field(default_factory=list)
    audio: bool = False
    settle_timeout_s: float = 240.0
    interrupt_after_s: float | None = None  # send the next text this long (sim s) after the previous one's first command


async def wait_sim_time(obs: SessionObserver, seconds: float, timeout: float = 60.0) -> None:
    """Wait until the robot's sim clock advanced by `seconds`."""
    t0 = obs.robot.sim_time if obs.robot else 0.0
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if obs.robot and obs.robot.sim_time - t0 >= seconds:
            return
        await asyncio.sleep(0.005)


async def drive(bus: Bus, obs: SessionObserver, opts: DriveOptions, stop: asyncio.Event) -> bool:
    """Say each text in order (or let the audio play) and wait for every utterance to settle."""
    try:
        await asyncio.wait_for(obs.world_ready.wait(), 60)
    except asyncio.TimeoutError:
        print("warning: no world state from the humanoid after 60 s", file=sys.stderr)
    ok = True
    for i, text in enumerate(opts.texts):
        if stop.is_set():
            return False
        uid = m.new_id()
        obs.record(uid, "text", time.monotonic())
        obs.first_command_seen.clear()
        bus.publish(keys.TEXT, m.TextCommand(text=text, utterance_id=uid, robot=bus.robot), actor="operator")
        last = i == len(opts.texts) - 1
        if opts.interrupt_after_s is not None and not last:
            try:
                await asyncio.wait_for(obs.first_command_seen.wait(), opts.settle_timeout_s)
            except asyncio.TimeoutError:
                pass
            await wait_sim_time(obs, opts.interrupt_after_s)
            continue
        if not await obs.wait_settled(uid, opts.settle_timeout_s):
            print(f"warning: utterance {text!r} did not settle in {opts.settle_timeout_s:g} s", file=sys.stderr)
            ok = False
    if opts.audio:
        waiter = asyncio.ensure_future(obs.audio_done.wait())
        stopper = asyncio.ensure_future(stop.wait())
        await asyncio.wait({waiter, stopper}, timeout=opts.settle_timeout_s * 4,
                           return_when=asyncio.FIRST_COMPLETED)
        waiter.cancel()
        stopper.cancel()
    ok = await obs.wait_all_settled(opts.settle_timeout_s) and ok
    return ok
