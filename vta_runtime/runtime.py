"""Running actors: `EmbeddedRuntime`, the one owner of an embedded run (its bus, its actors, their start
and teardown), and the pieces `vta actor` and `vta up` share."""
from __future__ import annotations

import asyncio
import logging
import signal
import sys
from collections.abc import Callable
from typing import Any

from vta_runtime import keys
from vta_runtime.actor import Actor, actor_class, load_settings
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.observer import RunObserver

log = logging.getLogger("vta.runtime")

#: start order: the body and the controller first, sources last, so nothing is said before it can act
EMBEDDED_ORDER = ("recorder", "humanoid", "controller", "recovery", "intent", "asr", "vad", "mic")


def actor_settings(name: str, config: dict[str, Any], overrides: dict[str, Any] | None = None) -> Any:
    """The settings the actor called `name` runs with: the config's [actors.NAME] table, then the overrides
    (None: not given), checked as the actor checks them."""
    table = dict(config.get("actors", {}).get(name, {}))
    table.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return load_settings(actor_class(name).settings_type, table, origin=f"[actors.{name}]")


def build_actor(name: str, bus: Bus, config: dict[str, Any], overrides: dict[str, Any] | None = None) -> Actor:
    """An actor with its settings from the config's [actors.NAME] table, then overrides."""
    return actor_class(name)(bus, actor_settings(name, config, overrides))


class EmbeddedRuntime:
    """One robot's actors in this process, on one in-process bus, and an observer of the run.

        async with EmbeddedRuntime(["humanoid", "controller", "recovery", "intent"],
                                   overrides={"humanoid": {"fast": True}}) as rt:
            await drive(rt.bus, rt.obs, DriveOptions(texts=["go to the kitchen"]))

    `start()` opens the bus and starts the observer first (it sees the first state; `open()` alone does
    that much, for what must subscribe before the actors start), builds every actor
    (a bad setting is an error before anything starts), checks the ASR model, then starts the actors in
    order and runs each one's main loop; if one fails to start, what was started is stopped again and the
    bus closed (`failed` names the actor). `close()` stops the actors in reverse order, the body last.
    Given a `bus` (another robot's on a shared session: `Bus.for_robot`), it runs on that one and leaves it
    open at close: its owner closes it.
    """

    def __init__(self, names: list[str] | tuple[str, ...], *, config: dict[str, Any] | None = None,
                 overrides: dict[str, dict[str, Any]] | None = None, robot: str = "robot1",
                 zenoh_config: str | None = None, trace_limit: int | None = None, bus: Bus | None = None) -> None:
        self.names = list(names)
        self.config = config or {}
        self.overrides = overrides or {}
        self.robot = bus.robot if bus is not None else robot
        self.zenoh_config = zenoh_config
        self.trace_limit = trace_limit
        self.bus: Bus | None = bus
        self._own_bus = bus is None
        self.obs: RunObserver | None = None
        #: the actors by name, in start order
        self.actors: dict[str, Actor] = {}
        #: the actor whose start failed ("" when none did)
        self.failed = ""
        self._mains: list[asyncio.Task[Any]] = []

    def __getitem__(self, name: str) -> Actor:
        return self.actors[name]

    def get(self, name: str) -> Actor | None:
        return self.actors.get(name)

    def open(self) -> Bus:
        """Open the bus and start the observer (start() does it when it was not done): what must see the run
        from its first message (a capture) subscribes between the two."""
        if self.bus is None:
            self.bus = Bus.open(BusConfig(robot=self.robot, mode="embedded", config_file=self.zenoh_config))
        if self.obs is None:
            self.obs = RunObserver(self.bus, trace_limit=self.trace_limit)
            self.obs.start()
        return self.bus

    async def start(self, on_started: Callable[[Actor], None] | None = None) -> "EmbeddedRuntime":
        """Open the bus, start the observer and every actor (on_started(actor) after each)."""
        self.open()
        assert self.bus is not None
        try:
            self.actors = {n: build_actor(n, self.bus, self.config, self.overrides.get(n)) for n in self.names}
            await check_models(list(self.actors.values()))
            for a in self.actors.values():
                self.failed = a.name
                await a.start()
                if on_started is not None:
                    on_started(a)
            self.failed = ""
            if self.obs is not None and "humanoid" in self.actors:
                # the body's first world can go out before the actors started after it subscribed: the intent
                # would parse the first command against its defaults ("What should I do with ...?" once in a few
                # runs). Ready means a world published once every actor listens (the body sends one twice a second).
                self.obs.world_ready.clear()
        except BaseException:
            await self.close()
            raise
        loop = asyncio.get_running_loop()
        self._mains = [loop.create_task(a.main(), name=f"main:{a.name}") for a in self.actors.values()]
        return self

    async def wait_world(self, timeout: float = 60.0) -> bool:
        """Wait for the body's first world state; False after the timeout."""
        assert self.obs is not None, "start() the runtime first"
        try:
            await asyncio.wait_for(self.obs.world_ready.wait(), timeout)
            return True
        except asyncio.TimeoutError:
            return False

    async def drain(self, timeout: float = 2.0) -> None:
        """Wait (bounded, per actor) until every actor has handled what is queued for it."""
        for a in self.actors.values():
            await a.drain(timeout)

    async def stop(self, keep: list[Actor] | tuple[Actor, ...] = (), drain_timeout: float = 2.0) -> None:
        """Stop the actors in reverse start order, all but `keep`; the bus stays open."""
        for a in reversed(list(self.actors.values())):
            if a not in keep:
                await a.shutdown(drain_timeout)

    async def close(self) -> None:
        """Close the observer, stop every actor, end their main loops and close the bus."""
        if self.obs is not None:
            self.obs.close()
        await self.stop()
        for t in self._mains:
            t.cancel()
        self._mains = []
        if self.bus is not None and self._own_bus:
            self.bus.close()

    async def __aenter__(self) -> "EmbeddedRuntime":
        return await self.start()

    async def __aexit__(self, *exc: Any) -> None:
        await self.close()


async def check_models(actors: list[Actor]) -> None:
    """A missing ASR model is one clear error before any actor starts (not a failure midway)."""
    for a in actors:
        if a.name == "asr":
            from vta_runtime.hearing import resolve_model

            await asyncio.to_thread(resolve_model, a.settings.model)


async def run_actor(name: str, bus_config: BusConfig, config: dict[str, Any], overrides: dict[str, Any]) -> int:
    """`vta actor NAME`: one actor on a bus to a router until SIGINT/SIGTERM; the exit code: 2 for what only the
    user can fix (a supervisor does not restart it), 1 when it failed (a supervisor restarts it)."""
    from vta_runtime.connection import open_bus
    from vta_runtime.errors import is_user_error

    bus = await open_bus(bus_config, bus_config.connect_timeout_s)
    stop = asyncio.Event()
    install_signal_handlers(stop)
    try:
        actor = build_actor(name, bus, config, overrides)
    except BaseException:
        bus.close()
        raise
    try:
        await actor.start()
    except Exception as exc:
        bus.close()
        if is_user_error(exc):
            print(f"error: actor {name} could not start: {exc}", file=sys.stderr)
            return 2
        log.error("actor %s failed to start", name, exc_info=exc)
        print(f"error: actor {name} failed to start: {exc!r}; exiting so that a supervisor restarts it",
              file=sys.stderr)
        return 1
    print(f"actor {name} running on robot {bus.robot}", flush=True)
    loop = asyncio.get_running_loop()
    main = loop.create_task(actor.main(), name=f"main:{name}")
    stopper = loop.create_task(stop.wait(), name="actor:stop")
    await asyncio.wait({main, stopper}, return_when=asyncio.FIRST_COMPLETED)
    failed = main.done() and not main.cancelled() and main.result() is False
    if failed:
        print(f"error: actor {name} failed; exiting so that a supervisor restarts it", file=sys.stderr)
    elif not stop.is_set():
        await stop.wait()
    await actor.shutdown()
    main.cancel()
    stopper.cancel()
    bus.close()
    return 1 if failed else 0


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
