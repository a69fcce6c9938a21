"""`vta record` / `vta replay`: every message of one robot, with timestamps, to a file and back.

File format: length-prefixed msgpack frames (4-byte big-endian length, then the frame). The first
frame is a header {"format": "vta-record", "version", "schema_version", "robot", "t_wall"}; every
other frame is [t_rel, key, payload]. Frames are flushed as they are written, so a recording is
readable after a crash; a torn last frame is reported and everything before it is kept.
"""
from __future__ import annotations

import asyncio
import struct
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig

FORMAT = "vta-record"
VERSION = 1
_LEN = struct.Struct(">I")
MAX_FRAME = 64 * 1024 * 1024

#: pipeline stages in order, and the actors (key chunks) that belong to each
STAGES = ("mic", "vad", "asr", "intent", "recovery", "controller")
STAGE_ACTORS = {"mic": {"mic", "operator"}, "vad": {"vad"}, "asr": {"asr"}, "intent": {"intent"},
                "recovery": {"recovery"}, "controller": {"controller"}}


class RecordingError(ValueError):
    """A recording that cannot be read (not one, or from a newer format)."""


@dataclass
class Frame:
    t_rel: float
    key: str
    payload: bytes


class RecordWriter:
    """Appends frames to a recording file, flushing each one."""

    def __init__(self, path: str | Path, robot: str) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        self.f: BinaryIO = open(path, "wb")
        self.t0 = time.monotonic()
        self.count = 0
        self._write(msgspec.msgpack.encode({"format": FORMAT, "version": VERSION, "schema_version": m.SCHEMA_VERSION,
                                            "robot": robot, "t_wall": time.time()}))

    def _write(self, frame: bytes) -> None:
        self.f.write(_LEN.pack(len(frame)) + frame)
        self.f.flush()

    def add(self, key: str, payload: bytes) -> None:
        self._write(msgspec.msgpack.encode([time.monotonic() - self.t0, key, payload]))
        self.count += 1

    def close(self) -> None:
        self.f.close()


def read_recording(path: str | Path) -> tuple[dict[str, Any], list[Frame], str]:
    """(header, frames, warning). Raises RecordingError for a file that is not a recording or is newer."""
    p = Path(path)
    if not p.is_file():
        raise RecordingError(f"no such recording: {p}")
    data = p.read_bytes()
    frames: list[Frame] = []
    warning = ""
    pos = 0
    header: dict[str, Any] | None = None
    while pos < len(data):
        if pos + 4 > len(data):
            warning = f"truncated recording: a torn frame header at byte {pos}; kept {len(frames)} messages"
            break
        (n,) = _LEN.unpack_from(data, pos)
        if n > MAX_FRAME or pos + 4 + n > len(data):
            warning = f"truncated recording: the frame at byte {pos} is cut off; kept {len(frames)} messages"
            break
        raw = data[pos + 4:pos + 4 + n]
        pos += 4 + n
        try:
            obj = msgspec.msgpack.decode(raw)
        except msgspec.DecodeError:
            warning = f"corrupt frame at byte {pos - n - 4}; kept {len(frames)} messages"
            break
        if header is None:
            if not isinstance(obj, dict) or obj.get("format") != FORMAT:
                raise RecordingError(f"{p} is not a vta recording")
            if int(obj.get("version", 0)) > VERSION or int(obj.get("schema_version", 0)) > m.SCHEMA_VERSION:
                raise RecordingError(
                    f"{p} was recorded by a newer vta (format {obj.get('version')}, schema "
                    f"{obj.get('schema_version')}; this build reads format {VERSION}, schema {m.SCHEMA_VERSION}). "
                    "Replay it with a newer vta_runtime.")
            header = obj
            continue
        if (not isinstance(obj, list) or len(obj) != 3 or not isinstance(obj[1], str)
                or not isinstance(obj[2], bytes)):
            warning = f"malformed frame after {len(frames)} messages; stopped there"
            break
        frames.append(Frame(float(obj[0]), obj[1], obj[2]))
    if header is None:
        raise RecordingError(f"{p} is empty or not a vta recording")
    return header, frames, warning


def frames_from_stage(frames: list[Frame], from_stage: str) -> Iterator[Frame]:
    """The frames that feed `from_stage`: everything published by the stages before it."""
    if from_stage not in STAGES:
        raise RecordingError(f"unknown stage {from_stage!r}; stages: {', '.join(STAGES)}")
    before = set().union(*(STAGE_ACTORS[s] for s in STAGES[:STAGES.index(from_stage)]))
    if from_stage == "mic":
        before = {"mic", "operator"}
    for f in frames:
        parts = f.key.split("/")
        if len(parts) == 4 and parts[2] in before and parts[3] not in ("health", "estop"):
            yield f
        elif len(parts) == 4 and parts[3] == "estop":
            yield f  # a stop is always replayed: it is part of what the user said


async def record(config: BusConfig, path: str, duration: float | None = None) -> int:
    """Record every message of the robot until Ctrl-C (or `duration` seconds)."""
    from vta_runtime.runtime import install_signal_handlers

    bus = Bus.open(config)
    writer = RecordWriter(path, bus.robot)
    stop = asyncio.Event()
    install_signal_handlers(stop)
    sub = bus.subscribe_raw(keys.all_expr(bus.robot), lambda k, p, _t: writer.add(k, p))
    print(f"recording vta/{bus.robot}/** to {path}; Ctrl-C to stop", flush=True)
    try:
        await asyncio.wait_for(stop.wait(), duration)
    except asyncio.TimeoutError:
        pass
    sub.undeclare()
    writer.close()
    bus.close()
    print(f"recorded {writer.count} messages to {path}")
    return 0


async def replay_frames(bus: Bus, frames: list[Frame], speed: float = 1.0) -> int:
    """Republish frames at their original pacing divided by `speed` (speed <= 0: as fast as possible)."""
    t0 = time.monotonic()
    first = frames[0].t_rel if frames else 0.0
    for f in frames:
        if speed > 0:
            due = t0 + (f.t_rel - first) / speed
            await asyncio.sleep(max(0.0, due - time.monotonic()))
        parts = f.key.split("/")
        if len(parts) >= 2:
            parts[1] = bus.robot  # replay into whichever robot this bus serves
        bus.put_raw("/".join(parts), f.payload)
    return len(frames)


async def replay(config: BusConfig, path: str, speed: float = 1.0, from_stage: str = "mic") -> int:
    try:
        header, frames, warning = read_recording(path)
        selected = list(frames_from_stage(frames, from_stage))
    except RecordingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if warning:
        print(f"warning: {warning}", file=sys.stderr)
    bus = Bus.open(config)
    await asyncio.sleep(0.5)  # let subscribers discover this session
    n = await replay_frames(bus, selected, speed)
    bus.close()
    print(f"replayed {n} of {len(frames)} messages from {path} (from stage {from_stage})")
    return 0
