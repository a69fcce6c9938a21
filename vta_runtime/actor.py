"""The one shape of every actor: declared name, settings, inputs and outputs; setup -> run -> cleanup.

Isolation: a payload that fails to decode, or a handler that raises, is logged with its key and
counted, and the actor keeps running. Urgent messages (the e-stop) are handled on their own task,
so they never wait behind a data handler, and `drop_queued()` lets an actor discard data that was
queued before a stop.
"""
from __future__ import annotations

import asyncio
import collections
import importlib
import logging
import os
import time
import tomllib
from pathlib import Path
from typing import Any, ClassVar

import msgspec

from vta_runtime import keys
from vta_runtime.bus import Bus, DecodeFailure, PayloadTooLarge
from vta_runtime.errors import SettingsError, did_you_mean
from vta_runtime.keys import QoS, Stream
from vta_runtime import messages as m


#: every actor by name: its module and class, imported only when it is built (so `vta actor asr` never loads
#: MuJoCo and `vta actor humanoid` never loads Whisper); the actors themselves live in `vta_runtime/actors/`
ACTORS: dict[str, str] = {
    "mic": "vta_runtime.actors.mic:MicActor",
    "vad": "vta_runtime.actors.vad:VadActor",
    "asr": "vta_runtime.actors.asr:AsrActor",
    "intent": "vta_runtime.actors.intent:IntentActor",
    "recovery": "vta_runtime.actors.recovery:RecoveryActor",
    "controller": "vta_runtime.actors.controller:ControllerActor",
    "humanoid": "vta_runtime.actors.humanoid:HumanoidActor",
    "recorder": "vta_runtime.actors.recorder:RecorderActor",
    "gateway": "vta_runtime.actors.gateway:GatewayActor",
    "ros2": "vta_runtime.actors.ros2:Ros2Actor",
}


def actor_class(name: str) -> type:
    """The class of the actor called `name` (KeyError with the known names otherwise)."""
    try:
        target = ACTORS[name]
    except KeyError:
        raise KeyError(f"unknown actor {name!r}; known: {', '.join(ACTORS)}") from None
    module, cls = target.split(":")
    return getattr(importlib.import_module(module), cls)


class NoSettings(msgspec.Struct, kw_only=True):
    """An actor without settings."""


def check_fields(settings_type: type, table: dict[str, Any], origin: str) -> None:
    """A key the settings record does not have is an error naming it and the nearest valid key."""
    known = [f.name for f in msgspec.structs.fields(settings_type)]
    for key in table:
        if key not in known:
            raise SettingsError(f"{origin}: unknown setting {key!r}{did_you_mean(key, known)}; "
                                f"valid: {', '.join(known) or '(none)'}")


def settings_message(exc: msgspec.ValidationError, origin: str) -> str:
    """msgspec's "Expected `int`, got `str` - at `$.beam_size`" as "ORIGIN beam_size: Expected `int`, got `str`"."""
    text, sep, at = str(exc).rpartition(" - at `$")
    if not sep:
        return f"{origin}: {exc}"
    return f"{origin} {at.rstrip('`').lstrip('.')}: {text}"


def load_settings(settings_type: type, table: dict[str, Any] | None, *, origin: str = "settings") -> Any:
    """Build a settings record from a TOML table, with a clear error naming the bad field."""
    check_fields(settings_type, table or {}, origin)
    try:
        return msgspec.convert(table or {}, type=settings_type, strict=False)
    except msgspec.ValidationError as exc:
        raise SettingsError(settings_message(exc, origin)) from None


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file with an error that names the file."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise SettingsError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise SettingsError(f"{path}: {exc}") from None


class Inbox:
    """Queued data messages: reliable ones unbounded, droppable ones bounded (oldest dropped, counted)."""

    def __init__(self, lossy_limit: int = 256) -> None:
        self.reliable: collections.deque[tuple[str, Any]] = collections.deque()
        self.lossy: collections.deque[tuple[str, Any]] = collections.deque()
        self.lossy_limit = lossy_limit
        self.dropped = 0
        self._ready = asyncio.Event()

    def put(self, key: str, msg: Any, droppable: bool) -> None:
        if droppable:
            if len(self.lossy) >= self.lossy_limit:
                self.lossy.popleft()
                self.dropped += 1
            self.lossy.append((key, msg))
        else:
            self.reliable.append((key, msg))
        self._ready.set()

    async def get(self) -> tuple[str, Any]:
        while True:
            if self.reliable:
                return self.reliable.popleft()
            if self.lossy:
                return self.lossy.popleft()
            self._ready.clear()
            await self._ready.wait()

    def clear(self) -> int:
        n = len(self.reliable) + len(self.lossy)
        self.reliable.clear()
        self.lossy.clear()
        return n

    def __len__(self) -> int:
        return len(self.reliable) + len(self.lossy)


class SeenIds:
    """The ids seen so far, the newest `limit` of them: for a message that may come twice (a re-send after a
    fault) and must be acted on once."""

    def __init__(self, limit: int = 1024) -> None:
        self.limit = limit
        self._ids: dict[str, None] = {}  # insertion-ordered: the oldest goes first

    def seen_before(self, key: str) -> bool:
        """True when `key` came before; else remember it and say False."""
        if key in self._ids:
            return True
        self._ids[key] = None
        while len(self._ids) > self.limit:
            self._ids.pop(next(iter(self._ids)))
        return False


class PeerWatch:
    """Dead-man bookkeeping for the actors one actor depends on.

    A watched actor is lost when its heartbeat is silent for `timeout_s`, and at once when its liveliness
    token vanishes (a crashed process, a lost router). A heartbeat with a new incarnation means it
    restarted: whatever it was doing is gone. It is back with its first heartbeat after a loss. An actor
    that said goodbye (a clean shutdown) is forgotten, not lost; an actor never seen has not started.
    """

    def __init__(self, names: tuple[str, ...] | list[str], timeout_s: float) -> None:
        self.names = set(names)
        self.timeout_s = timeout_s
        self.last_seen: dict[str, float] = {}
        self.incarnation: dict[str, str] = {}
        self.lost: set[str] = set()

    def seen(self, actor: str, now: float, incarnation: str = "") -> bool:
        """One heartbeat; True when it shows that the actor restarted since its last one."""
        if actor not in self.names:
            return False
        old = self.incarnation.get(actor, "")
        self.incarnation[actor] = incarnation
        self.last_seen[actor] = now
        return bool(old and incarnation and old != incarnation and actor not in self.lost)

    def left(self, actor: str) -> bool:
        """The actor said goodbye; True when it was watched and known."""
        if actor not in self.names or actor not in self.last_seen:
            return False
        self.last_seen.pop(actor, None)
        self.incarnation.pop(actor, None)
        self.lost.discard(actor)
        return True

    def vanished(self, actor: str) -> bool:
        """Its liveliness token went: lost now. True when that is news."""
        if actor not in self.names or actor in self.lost or actor not in self.last_seen:
            return False
        del self.last_seen[actor]  # back only with a fresh heartbeat
        self.lost.add(actor)
        return True

    def credit(self, blind_s: float) -> None:
        """The watcher was blind for `blind_s` (its own loop stalled): that long does not count as silence."""
        if blind_s > 0:
            now = time.monotonic()
            for a in self.last_seen:
                self.last_seen[a] = min(self.last_seen[a] + blind_s, now)

    def check(self, now: float) -> tuple[list[str], list[str]]:
        """(newly lost, newly back)."""
        gone = sorted(a for a, t in self.last_seen.items() if now - t > self.timeout_s and a not in self.lost)
        back = sorted(a for a in self.lost if now - self.last_seen.get(a, -1e9) <= self.timeout_s)
        self.lost.update(gone)
        self.lost.difference_update(back)
        return gone, back


class Actor:
    """Base class. Subclasses set `name`, `settings_type`, `subscribes`, `publishes`, and override
    `setup`, `handle`, `run`, `cleanup` as needed."""

    name: ClassVar[str] = "actor"
    settings_type: ClassVar[type] = NoSettings
    subscribes: ClassVar[tuple[Stream, ...]] = ()
    publishes: ClassVar[tuple[Stream, ...]] = ()
    heartbeat_s: ClassVar[float] = 0.25

    def __init__(self, bus: Bus, settings: Any = None) -> None:
        self.bus = bus
        self.robot = bus.robot
        self.settings = settings if settings is not None else self.settings_type()
        self.log = logging.getLogger(f"vta.{self.name}")
        self.counters = collections.Counter()
        self.inbox = Inbox()
        self._urgent: asyncio.Queue[tuple[str, Any]] = asyncio.Queue()
        self._tasks: list[asyncio.Task[Any]] = []
        self._subs: list[Any] = []
        self._token: Any = None
        self.stopping = asyncio.Event()
        self.state = "created"
        self.incarnation = m.new_id()  # this start of the actor; a restart gets a new one
        self.watch: PeerWatch | None = None
        self._watch_token: Any = None

    # ---- to override ----------------------------------------------------
    async def setup(self) -> None:
        """Load models, open devices. May fail loudly."""

    async def handle(self, key: str, msg: Any) -> None:
        """Handle one decoded message (a `match` over the stream's union)."""

    async def handle_urgent(self, key: str, msg: Any) -> None:
        """Handle an urgent message (e-stop). Defaults to `handle`."""
        await self.handle(key, msg)

    async def run(self) -> None:
        """The actor's own loop, if it has one (a source, a simulation). Returns when done."""
        await self.stopping.wait()

    async def cleanup(self) -> None:
        """Flush and close."""

    async def peers_lost(self, names: list[str], reason: str) -> None:
        """Watched actors were lost (silent, vanished, restarted): `reason` says how. Make the robot safe."""

    async def peers_back(self, names: list[str]) -> None:
        """Watched actors are back after a loss."""

    async def peer_left(self, name: str) -> None:
        """A watched actor shut down cleanly."""

    # ---- helpers ----------------------------------------------------------
    def publish(self, stream: Stream, msg: m.Message) -> bool:
        """Publish one message, stamped with this robot's id. One larger than its stream carries is not
        sent (counted, logged once per burst): False."""
        msg.robot = self.robot
        try:
            self.bus.publish(stream, msg, actor=self.name)
        except PayloadTooLarge as exc:
            self.counters["oversized"] += 1
            self.bus.burst.warning(f"publish:{stream.name}", f"{self.name}: not published: {exc}")
            return False
        self.counters["published"] += 1
        return True

    def estop(self, reason: str, utterance_id: str = "", t_speech_end_mono: float = 0.0,
              lost: list[str] | None = None) -> None:
        """Publish a stop on this actor's own e-stop key (`lost`: the actors a watchdog lost)."""
        self.publish(keys.ESTOP, m.EStop(reason=reason, source=self.name, utterance_id=utterance_id,
                                         t_speech_end_mono=t_speech_end_mono, lost=list(lost or [])))

    def watch_peers(self, names: list[str] | tuple[str, ...], timeout_s: float) -> PeerWatch:
        """The dead-man watch on `names`: heartbeats on their own keys, their liveliness tokens and their
        incarnations, checked every 50 ms; calls peers_lost / peers_back / peer_left. Call in setup()."""
        self.watch = PeerWatch(names, timeout_s)
        self._watch_token = self.bus.watch_liveliness(self._on_liveliness)
        self.spawn(self._watchdog_loop(), "watchdog")
        return self.watch

    def drop_queued(self) -> list[tuple[str, Any]]:
        """Discard queued data messages (after a stop, nothing queued before it may act); returns them."""
        dropped = list(self.inbox.reliable) + list(self.inbox.lossy)
        self.inbox.clear()
        self.counters["dropped_after_stop"] += len(dropped)
        return dropped

    def spawn(self, coro: Any, name: str) -> asyncio.Task[Any]:
        """Start a named task that is kept and cancelled at shutdown."""
        task = asyncio.get_running_loop().create_task(coro, name=f"{self.name}:{name}")
        self._tasks.append(task)
        task.add_done_callback(self._task_done)
        return task

    def _task_done(self, task: asyncio.Task[Any]) -> None:
        if task.cancelled():
            return
        exc = task.exception()
        if exc is not None:
            self.counters["task_errors"] += 1
            self.log.error("task %s failed: %r", task.get_name(), exc, exc_info=exc)

    def health(self) -> m.Health:
        c = self.counters
        return m.Health(actor=self.name, state=self.state, received=c["received"], published=c["published"],
                        decode_errors=c["decode_errors"], handler_errors=c["handler_errors"],
                        dropped=self.inbox.dropped, pid=os.getpid(), urgent_received=c["urgent_received"],
                        incarnation=self.incarnation, oversized=c["oversized"])

    # ---- the peer watch ---------------------------------------------------------
    def _on_heartbeat(self, key: str, msg: m.Health) -> None:
        # straight from the subscription callback, never queued behind data: a busy handler must not make
        # a live peer look dead. The publisher is the key's actor chunk, never the message's own claim.
        assert self.watch is not None
        actor = key.split("/")[2]
        if msg.state in ("stopping", "stopped"):
            if self.watch.left(actor):
                self.spawn(self.peer_left(actor), f"left:{actor}")
        elif self.watch.seen(actor, time.monotonic(), msg.incarnation):
            self.log.warning("watchdog: %s restarted (a new incarnation)", actor)
            self.spawn(self.peers_lost([actor], f"the {actor} restarted"), f"lost:{actor}")

    def _on_liveliness(self, actor: str, alive: bool) -> None:
        if self.watch is not None and not alive and self.watch.vanished(actor):
            self.log.warning("watchdog: %s vanished (its liveliness token is gone)", actor)
            self.spawn(self.peers_lost([actor], f"lost contact with the {actor}"), f"lost:{actor}")

    async def _watchdog_loop(self) -> None:
        assert self.watch is not None
        last = time.monotonic()
        while True:
            await asyncio.sleep(0.05)
            now = time.monotonic()
            # this loop itself stalled (a blocking call, an overloaded machine): heartbeats that arrived
            # meanwhile are still queued behind it, so that time is no evidence of a silent peer
            self.watch.credit(now - last - 0.05 if now - last > 0.3 else 0.0)
            last = now
            gone, back = self.watch.check(now)
            if gone:
                self.log.warning("watchdog: %s silent for %g s", ", ".join(gone), self.watch.timeout_s)
                await self.peers_lost(gone, "lost contact with the " + ", ".join(gone))
            if back:
                self.log.warning("watchdog: %s back", ", ".join(back))
                await self.peers_back(back)

    # ---- lifecycle ----------------------------------------------------------
    def _on_message(self, stream: Stream, key: str, msg: Any) -> None:
        self.counters["received"] += 1
        if stream.urgent:
            self.counters["urgent_received"] += 1
        if isinstance(msg, DecodeFailure):
            if msg.oversized:  # the bus logged it (once per burst)
                self.counters["oversized"] += 1
                return
            self.counters["decode_errors"] += 1
            self.bus.burst.warning(f"decode:{key}", f"{self.name}: undecodable payload on {key} "
                                   f"({msg.size} bytes): {msg.error[:200]}")
            return
        if isinstance(msg, m.Health) and self.watch is not None:
            self._on_heartbeat(key, msg)
        if stream.urgent:
            self._urgent.put_nowait((key, msg))
        else:
            self.inbox.put(key, msg, droppable=stream.qos is QoS.DROPPABLE)

    async def _dispatch(self, handler: Any, key: str, msg: Any) -> None:
        try:
            await handler(key, msg)
        except asyncio.CancelledError:
            raise
        except Exception as exc:  # isolation: one bad message never kills the actor
            self.counters["handler_errors"] += 1
            self.log.error("handler failed on %s (%s): %r", key, type(msg).__name__, exc, exc_info=True)

    async def _inbox_loop(self) -> None:
        while True:
            key, msg = await self.inbox.get()
            await self._dispatch(self.handle, key, msg)
            # yield after every message: a flood of data must never starve the urgent loop or the heartbeat
            await asyncio.sleep(0)

    async def _urgent_loop(self) -> None:
        while True:
            key, msg = await self._urgent.get()
            await self._dispatch(self.handle_urgent, key, msg)

    async def _heartbeat_loop(self) -> None:
        while True:
            self.bus.publish(keys.HEALTH, self.health(), actor=self.name)
            await asyncio.sleep(self.heartbeat_s)

    async def start(self) -> None:
        """setup, then subscribe, declare liveliness and start the loops."""
        self.state = "setup"
        try:
            await self.setup()
        except BaseException:
            self.state = "stopped"  # nothing was started: shutdown() must not clean up a half-built actor
            raise
        loop = asyncio.get_running_loop()
        for stream in self.subscribes:
            self._subs.append(self.bus.subscribe(
                stream, loop=loop, on_message=lambda k, msg, s=stream: self._on_message(s, k, msg)))
        self._token = self.bus.liveliness_token(self.name)
        self.spawn(self._urgent_loop(), "urgent")
        self.spawn(self._inbox_loop(), "inbox")
        self.spawn(self._heartbeat_loop(), "heartbeat")
        self.state = "running"
        self.log.debug("started")

    async def main(self) -> bool:
        """The actor's run(); returns when the actor is done or asked to stop. False if run() failed."""
        failed = False
        run = asyncio.get_running_loop().create_task(self.run(), name=f"{self.name}:run")
        stop = asyncio.get_running_loop().create_task(self.stopping.wait(), name=f"{self.name}:stopwait")
        try:
            await asyncio.wait({run, stop}, return_when=asyncio.FIRST_COMPLETED)
        finally:
            for t in (run, stop):
                if not t.done():
                    t.cancel()
            for t in (run, stop):
                try:
                    await t
                except asyncio.CancelledError:
                    pass
                except Exception as exc:
                    failed = True
                    self.counters["task_errors"] += 1
                    self.log.error("run failed: %r", exc, exc_info=exc)
        return not failed

    async def drain(self, timeout: float = 2.0) -> None:
        """Wait until the inbox is empty (bounded)."""
        deadline = time.monotonic() + timeout
        while len(self.inbox) and time.monotonic() < deadline:
            await asyncio.sleep(0.01)

    async def shutdown(self, drain_timeout: float = 2.0) -> None:
        """drain -> cancel loops -> cleanup -> undeclare."""
        if self.state in ("stopped", "created"):
            self.state = "stopped"
            return
        self.state = "stopping"
        self.stopping.set()
        for sub in self._subs:
            sub.close()
        if self._watch_token is not None:
            self._watch_token.undeclare()
            self._watch_token = None
        await self.drain(drain_timeout)
        for t in self._tasks:
            t.cancel()
        for t in self._tasks:
            try:
                await t
            except (asyncio.CancelledError, Exception):
                pass
        try:
            await self.cleanup()
        except Exception as exc:
            self.log.error("cleanup failed: %r", exc, exc_info=True)
        # goodbye: whoever watches this actor sees a clean exit, not a crash (the short pause lets the
        # heartbeat reach them before the liveliness token's end does)
        try:
            self.bus.publish(keys.HEALTH, self.health(), actor=self.name)
            await asyncio.sleep(0.05)
        except Exception:  # zenoh may already be closed
            pass
        if self._token is not None:
            try:
                self._token.undeclare()
            except Exception:  # zenoh may already be closed
                pass
        self.state = "stopped"
