"""A thin async layer over one zenoh session: typed publish, typed subscriptions, QoS per stream.

Zenoh callbacks run on zenoh's own threads; they never block and never call zenoh:
they hand the raw bytes to the asyncio loop with ``call_soon_threadsafe``.
msgpack on the wire, encoders and decoders built once.
"""
from __future__ import annotations

import asyncio
import collections
import json
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import msgspec
import zenoh

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.keys import QoS, Stream

log = logging.getLogger(__name__)


class BurstLog:
    """Logs the first of a burst of like events at once, then at most one line per `every_s` with the
    count of those it held back (a flood of bad messages must not become a flood of log lines)."""

    def __init__(self, logger: logging.Logger, every_s: float = 10.0) -> None:
        self.log = logger
        self.every_s = every_s
        self._last: dict[str, float] = {}
        self._held: collections.Counter[str] = collections.Counter()

    def warning(self, what: str, text: str) -> None:
        now = time.monotonic()
        last = self._last.get(what)
        if last is not None and now - last < self.every_s:
            self._held[what] += 1
            return
        held = self._held.pop(what, 0)
        self._last[what] = now
        self.log.warning("%s%s", text, f" (and {held} more like it in the last {self.every_s:g} s)" if held else "")

def _enc_hook(obj: Any) -> Any:
    # numpy scalars and arrays from the simulation and the audio stack travel as plain numbers/lists
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise NotImplementedError(f"cannot encode {type(obj).__name__}")


_ENCODER = msgspec.msgpack.Encoder(enc_hook=_enc_hook)
_DECODERS: dict[Any, msgspec.msgpack.Decoder] = {}


def encode(msg: msgspec.Struct) -> bytes:
    """Encode one message for the wire."""
    return _ENCODER.encode(msg)


def decoder_for(stream: Stream) -> msgspec.msgpack.Decoder:
    """The (cached) decoder accepting exactly the message types of one stream."""
    dec = _DECODERS.get(stream.types)
    if dec is None:
        dec = _DECODERS[stream.types] = msgspec.msgpack.Decoder(stream.union)
    return dec


def decode(stream: Stream, payload: bytes) -> Any:
    """Decode a payload as one of the stream's types; raises msgspec.DecodeError/ValidationError."""
    return decoder_for(stream).decode(payload)


_QOS = {
    QoS.DROPPABLE: dict(congestion_control=zenoh.CongestionControl.DROP, priority=zenoh.Priority.DATA),
    QoS.RELIABLE: dict(congestion_control=zenoh.CongestionControl.BLOCK, priority=zenoh.Priority.DATA),
    QoS.COMMAND: dict(congestion_control=zenoh.CongestionControl.BLOCK, priority=zenoh.Priority.INTERACTIVE_HIGH,
                      express=True),
    QoS.URGENT: dict(congestion_control=zenoh.CongestionControl.BLOCK, priority=zenoh.Priority.REAL_TIME,
                     express=True),
}


@dataclass
class BusConfig:
    """How to reach the other actors.

    mode: "embedded" (an in-process peer, no scouting, no listening: no network at all),
    "peer" or "client" (connect to the endpoints in ``connect``), or "router".
    """

    robot: str = "robot1"
    mode: str = "embedded"
    connect: list[str] = field(default_factory=list)
    listen: list[str] = field(default_factory=list)
    config_file: str | None = None
    user: str | None = None
    password: str | None = None
    tls_root_ca: str | None = None
    #: how long opening waits for a router in ``connect`` (None: forever, retrying; then opening fails)
    connect_timeout_s: float | None = None

    def zenoh_config(self) -> zenoh.Config:
        """Build the zenoh configuration for this mode."""
        if self.config_file:
            conf = zenoh.Config.from_file(self.config_file)
        else:
            conf = zenoh.Config()
        mode = "peer" if self.mode == "embedded" else self.mode
        conf.insert_json5("mode", json.dumps(mode))
        conf.insert_json5("scouting/multicast/enabled", "false")
        if self.mode == "embedded":
            conf.insert_json5("listen/endpoints", "[]")
            conf.insert_json5("scouting/gossip/enabled", "false")
        if self.connect:
            conf.insert_json5("connect/endpoints", json.dumps(self.connect))
            # keep retrying a router that is down or restarting, instead of failing the actor;
            # with a timeout, opening fails after it (a lost router later is still reconnected)
            if self.connect_timeout_s is None:
                conf.insert_json5("connect/timeout_ms", "-1")
                conf.insert_json5("connect/exit_on_failure", "false")
            else:
                conf.insert_json5("connect/timeout_ms", str(max(1, int(self.connect_timeout_s * 1000))))
                conf.insert_json5("connect/exit_on_failure", "true")
        if self.listen:
            conf.insert_json5("listen/endpoints", json.dumps(self.listen))
        if self.user:
            conf.insert_json5("transport/auth/usrpwd/user", json.dumps(self.user))
            conf.insert_json5("transport/auth/usrpwd/password", json.dumps(self.password or ""))
        if self.tls_root_ca:
            conf.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(self.tls_root_ca))
        return conf


class Subscription:
    """An async iterator of (key, message) on one stream; bad payloads come out as DecodeFailure."""

    def __init__(self, maxsize: int = 0) -> None:
        self.queue: asyncio.Queue[tuple[str, Any]] = asyncio.Queue(maxsize)
        self.dropped = 0
        self.handle: Any = None

    def __aiter__(self) -> "Subscription":
        return self

    async def __anext__(self) -> tuple[str, Any]:
        return await self.queue.get()

    def close(self) -> None:
        if self.handle is not None:
            try:
                self.handle.undeclare()
            except zenoh.ZError:
                pass
            self.handle = None


@dataclass
class DecodeFailure:
    """A payload on a key that did not decode as that stream's types, or was too large to try."""

    key: str
    error: str
    size: int
    oversized: bool = False


class PayloadTooLarge(ValueError):
    """A message whose encoding exceeds its stream's max_bytes (keys.py): not published."""


class Bus:
    """One zenoh session for one robot, shared by every actor of a process."""

    def __init__(self, session: zenoh.Session, config: BusConfig) -> None:
        self.session = session
        self.config = config
        self.robot = config.robot
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._closed = False
        #: False for a sibling (`for_robot`): closing it leaves the shared session open
        self.owns_session = True
        #: what this session refused or corrected: forged publisher claims, oversized payloads
        self.counters: collections.Counter[str] = collections.Counter()
        self.burst = BurstLog(log)

    @classmethod
    def open(cls, config: BusConfig | None = None) -> "Bus":
        """Open the zenoh session described by ``config``."""
        config = config or BusConfig()
        return cls(zenoh.open(config.zenoh_config()), config)

    def for_robot(self, robot: str) -> "Bus":
        """A Bus for another robot on this same zenoh session (several robots in one process, sharing
        its models: benchmarks/load.py --actors). Closing it leaves the session open; closing this one
        closes it."""
        sib = Bus(self.session, replace(self.config, robot=robot))
        sib.owns_session = False
        return sib

    # ---- publishing ---------------------------------------------------
    def publish(self, stream: Stream, msg: msgspec.Struct, *, actor: str | None = None) -> None:
        """Publish a message on a stream with that stream's QoS (never blocks the loop for droppable data)."""
        if self._closed:
            return
        if isinstance(stream, keys.AnyPublisherStream):
            key = stream.key_for(self.robot, actor or "operator")
        else:
            key = stream.key(self.robot)
        data = encode(msg)
        if len(data) > stream.max_bytes:
            self.counters["oversized_out"] += 1
            raise PayloadTooLarge(f"{type(msg).__name__} of {len(data)} bytes on {key}: "
                                  f"the stream carries at most {stream.max_bytes}")
        pub = self._publishers.get(key)
        if pub is None:
            pub = self._publishers[key] = self.session.declare_publisher(key, **_QOS[stream.qos])
        pub.put(data)

    def put_raw(self, key: str, payload: bytes) -> None:
        """Publish raw bytes on a key (replay, tests of bad input)."""
        self.session.put(key, payload)

    # ---- subscribing --------------------------------------------------
    def subscribe(self, stream: Stream, *, maxsize: int = 0, loop: asyncio.AbstractEventLoop | None = None,
                  on_message: Callable[[str, Any], None] | None = None) -> Subscription:
        """Subscribe to a stream; decoding happens on the event loop, never in zenoh's thread.

        With ``on_message`` the callback is called on the loop for each (key, message | DecodeFailure);
        otherwise iterate the returned Subscription. A full queue drops the oldest item (counted).
        """
        loop = loop or asyncio.get_running_loop()
        sub = Subscription(maxsize)

        claims = getattr(stream, "claims", "")
        limit = stream.max_bytes

        def deliver(key: str, payload: bytes | int) -> None:
            if isinstance(payload, int):  # too large: never copied, never decoded
                msg: Any = self._oversized(stream, key, payload)
            else:
                try:
                    msg = decode(stream, payload)
                except (msgspec.DecodeError, msgspec.ValidationError) as exc:
                    msg = DecodeFailure(key, str(exc), len(payload))
                else:
                    if claims:
                        self._check_claim(key, msg, claims)
            if on_message is not None:
                on_message(key, msg)
                return
            if sub.queue.full():
                try:
                    sub.queue.get_nowait()
                except asyncio.QueueEmpty:
                    pass
                sub.dropped += 1
            sub.queue.put_nowait((key, msg))

        def on_sample(sample: zenoh.Sample) -> None:
            # zenoh thread: copy the bytes and hand over, nothing else
            n = len(sample.payload)
            try:
                loop.call_soon_threadsafe(deliver, str(sample.key_expr), sample.payload.to_bytes() if n <= limit else n)
            except RuntimeError:
                pass  # loop closed during shutdown

        sub.handle = self.session.declare_subscriber(stream.key_expr(self.robot), on_sample)
        return sub

    def subscribe_in_thread(self, stream: Stream, on_message: Callable[[str, Any], None]) -> Subscription:
        """Subscribe with `on_message(key, message)` called in zenoh's own thread, decoded there, never queued on
        the event loop: for the stop path only (the spotter's audio), whose callback must be quick and never
        block. A payload that is too large or does not decode is dropped (counted, logged once per burst)."""
        sub = Subscription()
        limit = stream.max_bytes

        def on_sample(sample: zenoh.Sample) -> None:
            key = str(sample.key_expr)
            if len(sample.payload) > limit:
                self.counters["oversized_in"] += 1
                return
            try:
                msg = decode(stream, sample.payload.to_bytes())
            except (msgspec.DecodeError, msgspec.ValidationError):
                self.counters["decode_errors_in_thread"] += 1
                return
            try:
                on_message(key, msg)
            except Exception as exc:  # the subscriber's fault: never zenoh's thread's
                self.burst.warning(f"in-thread:{key}", f"a handler of {key} failed: {exc!r}")

        sub.handle = self.session.declare_subscriber(stream.key_expr(self.robot), on_sample)
        return sub

    def _oversized(self, stream: Stream, key: str, size: int) -> Any:
        """What an oversized payload becomes: a DecodeFailure, except on an urgent stream, where any payload
        on a stop key is still a stop (a stop is always safe; its content is not needed to obey it)."""
        self.counters["oversized_in"] += 1
        self.burst.warning(f"oversized:{key}", f"dropped a payload of {size} bytes on {key}: "
                           f"the stream carries at most {stream.max_bytes}")
        if stream.urgent and stream.types == (m.EStop,):
            return m.EStop(reason="an oversized stop message", source=keys.publisher_of_key(key), robot=self.robot)
        return DecodeFailure(key, f"{size} bytes, more than the stream's {stream.max_bytes}", size, oversized=True)

    def _oversized_raw(self, key: str, size: int) -> None:
        self.counters["oversized_in"] += 1
        self.burst.warning(f"oversized:{key}", f"dropped a payload of {size} bytes on {key}: "
                           f"more than the stream carries ({keys.max_bytes_of_key(key)})")

    def _check_claim(self, key: str, msg: Any, field_name: str) -> None:
        """The publisher is the key's actor chunk (reserved to it by access control), not what the message says."""
        publisher = keys.publisher_of_key(key)
        claimed = getattr(msg, field_name, "")
        if claimed != publisher:
            if claimed:
                self.counters["forged_claims"] += 1
                self.burst.warning(f"claim:{key}", f"{type(msg).__name__} on {key} claims {field_name}={claimed!r}: "
                                   f"taken as {publisher!r}, the key's publisher")
            setattr(msg, field_name, publisher)

    def subscribe_raw(self, key_expr: str, on_sample: Callable[[str, bytes, float], None],
                      loop: asyncio.AbstractEventLoop | None = None) -> Any:
        """Every sample on a key expression as raw bytes, on the loop (recorder); payloads larger than
        their stream carries are dropped (counted, logged once per burst)."""
        loop = loop or asyncio.get_running_loop()

        def cb(sample: zenoh.Sample) -> None:
            key = str(sample.key_expr)
            if len(sample.payload) > keys.max_bytes_of_key(key):
                try:
                    loop.call_soon_threadsafe(self._oversized_raw, key, len(sample.payload))
                except RuntimeError:
                    pass
                return
            try:
                loop.call_soon_threadsafe(on_sample, key, sample.payload.to_bytes(), time.time())
            except RuntimeError:
                pass

        return self.session.declare_subscriber(key_expr, cb)

    # ---- liveliness ---------------------------------------------------
    def liveliness_token(self, actor: str) -> zenoh.LivelinessToken:
        """Declare that an actor is alive (its token vanishes when the process dies)."""
        return self.session.liveliness().declare_token(keys.liveliness_key(self.robot, actor))

    def watch_liveliness(self, on_change: Callable[[str, bool], None],
                         loop: asyncio.AbstractEventLoop | None = None) -> Any:
        """Call on_change(actor, alive) on the loop when an actor's token appears or goes."""
        loop = loop or asyncio.get_running_loop()

        def cb(sample: zenoh.Sample) -> None:
            actor = str(sample.key_expr).rsplit("/", 1)[-1]
            alive = sample.kind == zenoh.SampleKind.PUT
            try:
                loop.call_soon_threadsafe(on_change, actor, alive)
            except RuntimeError:
                pass

        return self.session.liveliness().declare_subscriber(keys.liveliness_expr(self.robot), cb, history=True)

    def alive_actors(self, timeout: float = 1.0) -> set[str]:
        """The actors whose liveliness token is present now (blocking query; use in a thread)."""
        out: set[str] = set()
        for reply in self.session.liveliness().get(keys.liveliness_expr(self.robot), timeout=timeout):
            if reply.ok is not None:
                out.add(str(reply.ok.key_expr).rsplit("/", 1)[-1])
        return out

    def close(self) -> None:
        """Undeclare everything and close the session."""
        if self._closed:
            return
        self._closed = True
        for pub in self._publishers.values():
            try:
                pub.undeclare()
            except zenoh.ZError:
                pass
        self._publishers.clear()
        if self.owns_session:
            self.session.close()
