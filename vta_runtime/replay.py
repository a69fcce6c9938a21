"""Record and replay: every message of one robot, with timestamps, to a file and back.

`vta record FILE` writes what is on ``vta/<robot>/**``; `vta replay FILE` republishes it at the
original pacing (``--speed X`` faster, 0 = as fast as possible), optionally only what feeds one
stage (``--from-stage asr``: the mic's and the VAD's messages, so a fresh ASR and everything after
it run again on the same utterances). Without ``--connect`` the replay starts fresh actors of this
build in-process, from that stage on, and compares their parse results with the recorded ones.

File format: length-prefixed msgpack frames (4-byte big-endian length, then the frame). The first
frame is a header {"format": "vta-record", "version", "schema_version", "robot", "t_wall"}; every
other frame is [t_rel, key, payload] with t_rel in seconds since the header and payload the
message's wire bytes. Each frame is flushed as it is written, so a recording is readable after a
crash; a torn last frame is reported and everything before it is kept.
"""
from __future__ import annotations

import asyncio
import struct
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig, decode
from vta_runtime.connection import open_bus
from vta_runtime.errors import UserError

FORMAT = "vta-record"
VERSION = 1
_LEN = struct.Struct(">I")
MAX_FRAME = 64 * 1024 * 1024

#: pipeline stages in order, and the actors (key chunks) that publish for each
STAGES = ("mic", "vad", "asr", "intent", "recovery", "controller", "humanoid")
STAGE_ACTORS = {"mic": {"mic", "operator"}, "vad": {"vad"}, "asr": {"asr"}, "intent": {"intent"},
                "recovery": {"recovery"}, "controller": {"controller"}, "humanoid": {"humanoid"}}


class RecordingError(UserError, ValueError):
    """A recording that cannot be read: missing, not one, or written by a newer vta."""


@dataclass
class Frame:
    """One recorded message: seconds since the recording began, its key, its wire bytes."""

    t_rel: float
    key: str
    payload: bytes

    @property
    def actor(self) -> str:
        parts = self.key.split("/")
        return parts[2] if len(parts) == 4 else ""


@dataclass
class Recording:
    """A recording read back: its header, its frames, and a warning if its end was torn."""

    header: dict[str, Any]
    frames: list[Frame] = field(default_factory=list)
    warning: str = ""

    def messages(self, stream: keys.Stream) -> list[Any]:
        """The decodable messages of one stream, in order (undecodable frames are skipped)."""
        out = []
        for f in self.frames:
            if keys.stream_of_key(f.key) is stream:
                try:
                    out.append(decode_recorded(stream, f.payload))
                except (msgspec.DecodeError, msgspec.ValidationError):
                    continue
        return out


def decode_recorded(stream: keys.Stream, payload: bytes) -> Any:
    """A recorded payload as one of the stream's messages: as the bus decodes it, else, for a message of an
    older schema (1: plan steps as {action, args} dicts), in today's form (messages/legacy.py). Raises
    msgspec.DecodeError/ValidationError for what is neither."""
    from vta_runtime.messages.legacy import upgrade

    try:
        return decode(stream, payload)
    except msgspec.ValidationError:
        new = upgrade(msgspec.msgpack.decode(payload))
        if new is None:
            raise
        return decode(stream, msgspec.msgpack.encode(new))


class RecordWriter:
    """Appends frames to a recording file, flushing each one (a crash loses at most the frame being written)."""

    def __init__(self, path: str | Path, robot: str) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        self.path = str(path)
        self.f: BinaryIO = open(path, "wb")
        self.t0 = time.monotonic()
        self.count = 0
        self._write(msgspec.msgpack.encode({"format": FORMAT, "version": VERSION, "schema_version": m.SCHEMA_VERSION,
                                            "robot": robot, "t_wall": time.time()}))

    def _write(self, frame: bytes) -> None:
        self.f.write(_LEN.pack(len(frame)) + frame)
        self.f.flush()

    def add(self, key: str, payload: bytes) -> None:
        """Append one message."""
        if self.f.closed:
            return
        self._write(msgspec.msgpack.encode([time.monotonic() - self.t0, key, payload]))
        self.count += 1

    def close(self) -> None:
        self.f.close()


class Capture:
    """Records every message of the bus's robot to a file while it is open (`vta record`, tests, `vta run`)."""

    def __init__(self, bus: Bus, path: str | Path) -> None:
        self.writer = RecordWriter(path, bus.robot)
        self.path = self.writer.path
        self._sub = bus.subscribe_raw(keys.all_expr(bus.robot), lambda k, p, _t: self.writer.add(k, p))

    @property
    def count(self) -> int:
        return self.writer.count

    def close(self) -> None:
        """Stop recording and close the file."""
        if self._sub is not None:
            self._sub.undeclare()
            self._sub = None
        self.writer.close()


def _check_header(obj: Any, p: Path) -> dict[str, Any]:
    if not isinstance(obj, dict) or obj.get("format") != FORMAT:
        raise RecordingError(f"{p} is not a vta recording (no vta-record header)")
    try:
        version, schema = int(obj.get("version", 0)), int(obj.get("schema_version", 0))
    except (TypeError, ValueError):
        raise RecordingError(f"{p}: unreadable version in the header: {obj!r}") from None
    if version > VERSION or schema > m.SCHEMA_VERSION:
        raise RecordingError(
            f"{p} was recorded by a newer vta (format {version}, message schema {schema}); this build reads "
            f"format {VERSION}, schema {m.SCHEMA_VERSION}. Replay it with a newer vta_runtime.")
    return obj


def iter_recording(path: str | Path) -> tuple[dict[str, Any], Iterator[Frame], list[str]]:
    """(header, frames, warnings): the frames are read lazily; `warnings` fills in if the end is torn.

    Raises RecordingError at once for a missing file, a file that is not a recording, or a newer one.
    """
    p = Path(path)
    if not p.is_file():
        raise RecordingError(f"no such recording: {p}")
    f = open(p, "rb")
    warnings: list[str] = []

    def read_frame(pos: int) -> tuple[bytes | None, str]:
        head = f.read(4)
        if not head:
            return None, ""
        if len(head) < 4:
            return None, f"a torn frame header at byte {pos}"
        (n,) = _LEN.unpack(head)
        if n > MAX_FRAME:
            return None, f"an impossible frame length ({n} bytes) at byte {pos}"
        raw = f.read(n)
        if len(raw) < n:
            return None, f"the frame at byte {pos} is cut off ({len(raw)} of {n} bytes)"
        return raw, ""

    raw, why = read_frame(0)
    try:
        if raw is None:
            raise RecordingError(f"{p} is empty or not a vta recording" + (f" ({why})" if why else ""))
        try:
            header = _check_header(msgspec.msgpack.decode(raw), p)
        except msgspec.DecodeError:
            raise RecordingError(f"{p} is not a vta recording (undecodable header)") from None
    except RecordingError:
        f.close()
        raise

    def frames() -> Iterator[Frame]:
        pos = 4 + len(raw)
        count = 0
        try:
            while True:
                data, why = read_frame(pos)
                if data is None:
                    if why:
                        warnings.append(f"truncated recording: {why}; kept the {count} messages before it")
                    return
                pos += 4 + len(data)
                try:
                    obj = msgspec.msgpack.decode(data)
                except msgspec.DecodeError:
                    warnings.append(f"corrupt frame at byte {pos - len(data) - 4}; kept the {count} messages before it")
                    return
                if (not isinstance(obj, list) or len(obj) != 3 or not isinstance(obj[0], (int, float))
                        or not isinstance(obj[1], str) or not isinstance(obj[2], bytes)):
                    warnings.append(f"malformed frame at byte {pos - len(data) - 4}; kept the {count} messages "
                                    "before it")
                    return
                count += 1
                yield Frame(float(obj[0]), obj[1], obj[2])
        finally:
            f.close()

    return header, frames(), warnings


def read_recording(path: str | Path) -> Recording:
    """Read a whole recording. Raises RecordingError (see `iter_recording`); a torn end is a warning."""
    header, frames, warnings = iter_recording(path)
    rec = Recording(header, list(frames))
    rec.warning = "; ".join(warnings)
    return rec


def frames_from_stage(frames: list[Frame], from_stage: str) -> Iterator[Frame]:
    """The frames that feed `from_stage`: what the stages before it published ("mic": the mic and typed text).

    Heartbeats are never replayed; a stop is replayed only if its publisher is replayed, so a stop
    that the build under test should itself raise (the intent actor hearing "stop") is not faked.
    """
    if from_stage not in STAGES:
        raise RecordingError(f"unknown stage {from_stage!r}; stages: {', '.join(STAGES)}")
    i = max(1, STAGES.index(from_stage))  # "mic" replays the mic itself: there is nothing before it
    before = set().union(*(STAGE_ACTORS[s] for s in STAGES[:i]))
    for f in frames:
        parts = f.key.split("/")
        if len(parts) == 4 and parts[2] in before and parts[3] != "health":
            yield f


def _republish(bus: Bus, f: Frame) -> bool:
    """Publish one frame on this bus's robot with its stream's QoS; False if it does not decode."""
    stream = keys.stream_of_key(f.key)
    if stream is None:
        return False
    try:
        msg = decode_recorded(stream, f.payload)
    except (msgspec.DecodeError, msgspec.ValidationError):
        return False
    msg.robot = bus.robot  # replay into whichever robot this bus serves
    bus.publish(stream, msg, actor=f.actor)
    return True


async def replay_frames(bus: Bus, frames: list[Frame], speed: float = 1.0,
                        stop: asyncio.Event | None = None) -> tuple[int, int]:
    """Republish frames at their original pacing divided by `speed` (<= 0: as fast as possible).

    Returns (published, skipped): frames that do not decode as their stream's messages are skipped.
    """
    t0 = time.monotonic()
    first = frames[0].t_rel if frames else 0.0
    sent = skipped = 0
    for f in frames:
        if stop is not None and stop.is_set():
            break
        if speed > 0:
            due = t0 + (f.t_rel - first) / speed
            await asyncio.sleep(max(0.0, due - time.monotonic()))
        elif sent % 64 == 0:
            await asyncio.sleep(0)  # as fast as possible, but let the loop deliver
        if _republish(bus, f):
            sent += 1
        else:
            skipped += 1
    return sent, skipped


def parse_summary(parses: list[m.ParseResult]) -> list[dict[str, Any]]:
    """What a replay must reproduce: per parse, its utterance, text, outcome, intent and slots."""
    return [{"utterance_id": p.utterance_id, "text": p.text, "outcome": p.outcome, "intent": p.intent,
             "slots": dict(p.slots)} for p in parses]


def _words(text: str) -> list[str]:
    return "".join(c.lower() if c.isalnum() or c == "'" else " " for c in text).split()


def compare_parses(recorded: list[dict[str, Any]], replayed: list[dict[str, Any]]) -> list[str]:
    """Human-readable differences between two parse summaries (empty: the same).

    Parses are paired by utterance id; utterances the replay gave new ids (a fresh VAD cuts its own)
    are paired in order.
    """
    diffs = []
    by_id = {p["utterance_id"]: p for p in replayed}
    rec_ids = {r["utterance_id"] for r in recorded}
    spare = [p for p in replayed if p["utterance_id"] not in rec_ids]
    for r in recorded:
        new = by_id.get(r["utterance_id"]) or (spare.pop(0) if spare else None)
        if new is None:
            diffs.append(f"{r['text']!r}: no parse in the replay (was {r['outcome']} {r['intent']})")
            continue
        if _words(r["text"]) != _words(new["text"]):  # the words, not their case or punctuation
            diffs.append(f"{r['text']!r}: text was {r['text']!r}, now {new['text']!r}")
        for k in ("outcome", "intent", "slots"):
            if r[k] != new[k]:
                diffs.append(f"{r['text']!r}: {k} was {r[k]!r}, now {new[k]!r}")
    diffs += [f"{p['text']!r}: new parse in the replay ({p['outcome']} {p['intent']})" for p in spare]
    return diffs


# ---- the CLI's entry points -------------------------------------------------------------------
async def record(config: BusConfig, path: str, duration: float | None = None) -> int:
    """`vta record`: every message of the robot until Ctrl-C (or `duration` seconds)."""
    from vta_runtime.runtime import install_signal_handlers

    bus = await open_bus(config, config.connect_timeout_s)  # says that it waits for the router; rc 1 after a timeout
    try:
        cap = Capture(bus, path)
    except OSError as exc:
        print(f"error: cannot write {path}: {exc}", file=sys.stderr)
        bus.close()
        return 2
    stop = asyncio.Event()
    install_signal_handlers(stop)
    print(f"recording vta/{bus.robot}/** to {path}; Ctrl-C to stop", flush=True)
    try:
        await asyncio.wait_for(stop.wait(), duration)
    except asyncio.TimeoutError:
        pass
    cap.close()
    bus.close()
    print(f"recorded {cap.count} messages to {path}")
    return 0


def actors_from_stage(from_stage: str) -> list[str]:
    """The actors a replay from `from_stage` runs fresh, in start order (the body first, as `vta run`)."""
    from vta_runtime.runtime import EMBEDDED_ORDER

    if from_stage not in STAGES:
        raise RecordingError(f"unknown stage {from_stage!r}; stages: {', '.join(STAGES)}")
    fresh = set(STAGES[max(1, STAGES.index(from_stage)):])  # "mic": the recorded audio is the mic
    return [n for n in EMBEDDED_ORDER if n in fresh | {"humanoid"}]


async def replay_embedded(rec: Recording, from_stage: str = "intent", speed: float = 1.0, *,
                          config: dict[str, Any] | None = None, robot: str = "robot1", fast: bool = True,
                          settle_timeout_s: float = 120.0, overrides: dict[str, dict[str, Any]] | None = None,
                          stop: asyncio.Event | None = None) -> dict[str, Any]:
    """Replay a recording into fresh actors of this build, in-process, from `from_stage` on.

    Returns {"report": the session report, "recorded": ..., "replayed": parse summaries, "diffs": [...],
    "published": n, "skipped": n}.
    """
    from vta_runtime.runtime import EmbeddedRuntime

    selected = list(frames_from_stage(rec.frames, from_stage))
    names = actors_from_stage(from_stage)
    over = {"humanoid": {"fast": fast}, "recovery": {"speak": False}}
    for k, v in (overrides or {}).items():
        over.setdefault(k, {}).update(v)
    parses: list[m.ParseResult] = []
    recorded = parse_summary(rec.messages(keys.PARSE))
    async with EmbeddedRuntime(names, config=config, overrides=over, robot=robot) as rt:
        assert rt.bus is not None and rt.obs is not None
        sub = rt.bus.subscribe(keys.PARSE, on_message=lambda _k, msg: parses.append(msg)
                               if isinstance(msg, m.ParseResult) else None)
        try:
            if "humanoid" in names:
                await rt.wait_world(60)
            sent, skipped = await replay_frames(rt.bus, selected, speed, stop)
            # Under load the replayed VAD can end the turn seconds after the last frame (it holds an open
            # command up to 1.5 s): wait for as many utterances as were recorded (bounded, in case this
            # build hears fewer: that then shows in the diffs).
            recorded_n = len({r["utterance_id"] for r in recorded})
            if not await rt.obs.wait_all_settled(min(settle_timeout_s, 30.0), quiet_s=1.0, at_least=recorded_n):
                await rt.obs.wait_all_settled(settle_timeout_s, quiet_s=1.0)
            await asyncio.sleep(0.2)
            await rt.drain(2.0)
        finally:
            sub.close()
            report = rt.obs.report()
    replayed = parse_summary(parses)
    return {"report": report, "recorded": recorded, "replayed": replayed,
            "diffs": compare_parses(recorded, replayed), "published": sent, "skipped": skipped,
            "actors": names}


async def replay(config: BusConfig, path: str, speed: float = 1.0, from_stage: str = "mic",
                 settings: dict[str, Any] | None = None, fast: bool = True) -> int:
    """`vta replay`: with --connect, republish into that deployment; without, into fresh in-process actors."""
    from vta_runtime.runtime import install_signal_handlers

    try:
        rec = read_recording(path)
        selected = list(frames_from_stage(rec.frames, from_stage))
    except RecordingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: cannot read {path}: {exc}", file=sys.stderr)
        return 2
    if rec.warning:
        print(f"warning: {rec.warning}", file=sys.stderr)
    if not (speed >= 0 and speed < float("inf")):
        print(f"error: --speed must be a number >= 0 (0: as fast as possible), not {speed}", file=sys.stderr)
        return 2
    stop = asyncio.Event()
    install_signal_handlers(stop)
    if config.mode != "embedded" or config.connect:
        bus = await open_bus(config, config.connect_timeout_s)
        await asyncio.sleep(0.5)  # let subscribers discover this session
        sent, skipped = await replay_frames(bus, selected, speed, stop)
        bus.close()
        print(f"replayed {sent} of {len(rec.frames)} messages from {path} (from stage {from_stage})"
              + (f"; skipped {skipped} undecodable" if skipped else ""))
        return 0
    out = await replay_embedded(rec, from_stage, speed, config=settings, robot=config.robot, fast=fast, stop=stop)
    print(f"replayed {out['published']} of {len(rec.frames)} messages from {path} into fresh "
          f"{', '.join(out['actors'])} (from stage {from_stage})")
    for p in out["replayed"]:
        print(f"  {p['text']!r}: {p['outcome']} {p['intent'] or '-'} {p['slots']}")
    if not out["recorded"]:
        print(f"the recording has no parse results to compare with ({len(out['replayed'])} new parses)")
        return 0
    if out["diffs"]:
        print("parse results differ from the recording:")
        for d in out["diffs"]:
            print(f"  {d}")
        return 1
    print(f"same parse results as the recording ({len(out['recorded'])} parses)")
    return 0
