"""Record a real session, replay it into fresh actors, get the same understanding and the same robot.

Every actor is real (MuJoCo humanoid, parser, dialog, faster-whisper); sessions run on an embedded bus.
"""
from __future__ import annotations

import asyncio
import math
import struct

import msgspec
import pytest

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.cli import DEMO_DIR
from vta_runtime.messages.actions import Move
from vta_runtime.replay import (FORMAT, Capture, RecordingError, RecordWriter, frames_from_stage, parse_summary,
                                read_recording, replay_embedded)
from vta_runtime.operator import DriveOptions, drive
from vta_runtime.runtime import EmbeddedRuntime

from tests.conftest import run_vta

TEXTS = ["go to the kitchen", "pick up the cup", "the red one", "fly to the moon"]


async def record_session(path, names, over, texts=(), audio=None):
    """Run real actors on an embedded bus with a Capture on it; returns the observer's report."""
    rt = EmbeddedRuntime(names, overrides=over)
    cap = Capture(rt.open(), path)  # from the first message on
    async with rt:
        try:
            assert await drive(rt.bus, rt.obs, DriveOptions(texts=list(texts), settle_timeout_s=120))
            if audio:
                mic = rt["mic"]
                await mic.play(str(audio))
                mic.end_of_stream()
                assert await drive(rt.bus, rt.obs, DriveOptions(audio=True, settle_timeout_s=120))
            await asyncio.sleep(0.3)
        finally:
            report = rt.obs.report()
            await rt.stop()
            cap.close()
    return report


def turns(report):
    return [(u["utterance_id"], u["outcome"], u["intent"], u["slots"], u["dialog"]) for u in report["utterances"]]


async def test_record_then_replay_text_session_reproduces_parses_and_outcome(tmp_path):
    path = tmp_path / "session.vtarec"
    over = {"humanoid": {"fast": True}, "recovery": {"speak": False, "history_dir": ""}}
    original = await record_session(path, ["humanoid", "controller", "recovery", "intent"], over, texts=TEXTS)
    assert original["world"]["robot"]["held_object"] == "red cup", original["utterances"]

    rec = read_recording(path)
    assert rec.header["format"] == FORMAT and rec.warning == ""
    recorded = parse_summary(rec.messages(keys.PARSE))
    assert [p["text"] for p in recorded] == TEXTS
    assert [p["outcome"] for p in recorded][:2] == ["act", "clarify"] and recorded[-1]["outcome"] == "reject"
    # the file has everything: typed text, world, robot states, goals, results
    streams = {keys.stream_of_key(f.key) for f in rec.frames}
    assert {keys.TEXT, keys.PARSE, keys.TURN, keys.PLAN, keys.GOAL, keys.ACTION, keys.ROBOT_STATE} <= streams

    out = await replay_embedded(rec, "intent", speed=1.0, overrides=over)
    assert out["actors"] == ["humanoid", "controller", "recovery", "intent"]
    assert out["diffs"] == [], out["diffs"]
    assert out["replayed"] == recorded
    # and the fresh build did the same thing with them: same dialog decisions, cup in hand
    assert turns(out["report"]) == turns(original)
    assert out["report"]["world"]["robot"]["held_object"] == "red cup"


async def test_record_then_replay_spoken_session_from_asr_and_from_vad(tmp_path):
    """A spoken command recorded through mic -> VAD -> faster-whisper, re-heard by fresh actors."""
    path = tmp_path / "spoken.vtarec"
    over = {"humanoid": {"fast": True}, "recovery": {"speak": False, "history_dir": ""},
            "mic": {"source": "none", "realtime": False}}
    names = ["humanoid", "controller", "recovery", "intent", "asr", "vad", "mic"]
    original = await record_session(path, names, over, audio=DEMO_DIR / "go_to_the_kitchen.wav")
    heard = [u for u in original["utterances"] if u["source"] == "audio"]
    assert len(heard) == 1 and heard[0]["intent"] == "navigate", original["utterances"]

    rec = read_recording(path)
    recorded = parse_summary(rec.messages(keys.PARSE))
    assert len(recorded) == 1 and recorded[0]["slots"] == {"location": "kitchen"}
    for stage in ("asr", "vad"):
        out = await replay_embedded(rec, stage, speed=0 if stage == "asr" else 1.0, overrides=over)
        assert out["diffs"] == [], (stage, out["diffs"])
        k = out["report"]["world"]["places"]["kitchen"]
        robot = out["report"]["world"]["robot"]
        assert math.hypot(robot["x"] - k["x"], robot["y"] - k["y"]) < 0.3, (stage, robot)


async def test_a_schema_1_recording_replays_with_its_values(tmp_path):
    """A recording of schema 1 (plan steps as {action, args} dicts, a `distance` alias among them) replays into
    fresh actors of this build: the recorded 2.5 m move is a 2.5 m move, never the 1 m default."""
    path = tmp_path / "v1.vtarec"
    w = RecordWriter(path, "robot1")
    w.f.seek(0)
    w.f.truncate()
    w._write(msgspec.msgpack.encode({"format": FORMAT, "version": 1, "schema_version": 1, "robot": "robot1",
                                     "t_wall": 0.0}))
    v1 = [{"action": "move", "args": {"direction": "forward", "distance": 2.5}}]
    base = {"robot": "robot1", "t_mono": 0.0, "t_wall": 0.0, "utterance_id": "u1", "schema_version": 1}
    for stream, msg in [
            (keys.PARSE, {"type": "parse_result", "text": "move forward 2.5 metres", "outcome": "act", "intent": "move",
                          "slots": {"direction": "forward", "distance_m": 2.5}, "plan": v1, "action": "execute"}),
            (keys.TURN, {"type": "dialog_turn", "action": "execute", "outcome": "act", "intent": "move",
                         "plan_id": "p1", "plan": v1, "text": "move forward 2.5 metres"}),
            (keys.PLAN, {"type": "plan", "plan_id": "p1", "steps": v1, "text": "move forward 2.5 metres"})]:
        w.add(stream.key("robot1"), msgspec.msgpack.encode({**base, **msg}))
    w.close()
    rec = read_recording(path)
    assert [p.steps for p in rec.messages(keys.PLAN)] == [[Move(direction="forward", distance_m=2.5)]]
    out = await replay_embedded(rec, "controller", speed=0, overrides={"humanoid": {"fast": True}})
    assert out["skipped"] == 0 and out["diffs"] == [], out
    (u,) = out["report"]["utterances"]
    assert u["plan"] == [{"action": "move", "direction": "forward", "distance_m": 2.5}], u
    assert u["results"] and u["results"][0]["status"] == "succeeded", u
    assert 2.2 < out["report"]["world"]["robot"]["distance_travelled"] < 2.8, out["report"]["world"]["robot"]


def test_stage_filter_keeps_only_what_feeds_the_stage(tmp_path):
    path = tmp_path / "r.vtarec"
    w = RecordWriter(path, "robot1")
    for actor, stream in [("mic", "audio"), ("operator", "text"), ("vad", "utterance"), ("asr", "transcript"),
                          ("intent", "parse"), ("intent", "estop"), ("operator", "estop"), ("asr", "health"),
                          ("humanoid", "state")]:
        w.add(f"vta/robot1/{actor}/{stream}", b"\x80")
    w.close()
    frames = read_recording(path).frames
    keys_of = lambda stage: [f.key.split("/", 2)[2] for f in frames_from_stage(frames, stage)]  # noqa: E731
    assert keys_of("asr") == ["mic/audio", "operator/text", "vad/utterance", "operator/estop"]
    # the intent actor's own stop is not replayed into an intent actor under test: it must raise it itself
    assert keys_of("intent") == ["mic/audio", "operator/text", "vad/utterance", "asr/transcript", "operator/estop"]
    assert keys_of("mic") == keys_of("vad") == ["mic/audio", "operator/text", "operator/estop"]
    with pytest.raises(RecordingError, match="unknown stage 'ears'"):
        list(frames_from_stage(frames, "ears"))


def _write_recording(path, n=5, header=None):
    w = RecordWriter(path, "robot1")
    if header is not None:  # rewrite the header frame
        w.f.seek(0)
        w.f.truncate()
        w._write(msgspec.msgpack.encode(header))
    from vta_runtime.bus import encode

    for i in range(n):
        w.add("vta/robot1/operator/text", encode(m.TextCommand(text=f"go to the kitchen {i}")))
    w.close()


def test_truncated_recording_keeps_what_came_before(tmp_path):
    path = tmp_path / "cut.vtarec"
    _write_recording(path, 5)
    data = path.read_bytes()
    path.write_bytes(data[:-7])  # the process died mid-frame
    rec = read_recording(path)
    assert len(rec.frames) == 4 and "truncated recording" in rec.warning and "kept the 4" in rec.warning
    path.write_bytes(data + struct.pack(">I", 10**9))  # an absurd length
    rec = read_recording(path)
    assert len(rec.frames) == 5 and "impossible frame length" in rec.warning
    path.write_bytes(data + struct.pack(">I", 4) + b"\xc1" * 4)  # a frame that is not msgpack
    rec = read_recording(path)
    assert len(rec.frames) == 5 and "corrupt frame" in rec.warning
    bad_shape = msgspec.msgpack.encode({"not": "a frame"})
    path.write_bytes(data + struct.pack(">I", len(bad_shape)) + bad_shape)
    rec = read_recording(path)
    assert len(rec.frames) == 5 and "malformed frame" in rec.warning
    path.write_bytes(data[:-30] + b"\xc1" * 30)  # the last message's own bytes are garbage: skipped on replay
    rec = read_recording(path)
    assert len(rec.frames) == 5 and len(rec.messages(keys.TEXT)) == 4


@pytest.mark.parametrize("header, message", [
    ({"format": FORMAT, "version": 1, "schema_version": m.SCHEMA_VERSION + 1}, "newer vta"),
    ({"format": FORMAT, "version": 99, "schema_version": 1}, "newer vta"),
    ({"format": FORMAT, "version": "one"}, "unreadable version"),
    ({"format": "something else"}, "not a vta recording"),
])
def test_bad_headers_are_clear_errors(tmp_path, header, message):
    path = tmp_path / "bad.vtarec"
    _write_recording(path, 2, header=header)
    with pytest.raises(RecordingError, match=message):
        read_recording(path)


def test_not_a_recording(tmp_path):
    for name, data in [("empty", b""), ("wav", (DEMO_DIR / "go_to_the_kitchen.wav").read_bytes()[:4000]),
                       ("text", b"hello\n")]:
        p = tmp_path / name
        p.write_bytes(data)
        with pytest.raises(RecordingError, match="not a vta recording"):
            read_recording(p)
    with pytest.raises(RecordingError, match="no such recording"):
        read_recording(tmp_path / "missing")


def test_vta_replay_cli_on_bad_files_says_why_and_never_crashes(tmp_path):
    newer = tmp_path / "newer.vtarec"
    _write_recording(newer, 2, header={"format": FORMAT, "version": 1, "schema_version": 999})
    proc = run_vta("replay", str(newer), timeout=120, cwd=tmp_path)
    assert proc.returncode == 2 and "newer vta" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    proc = run_vta("replay", str(tmp_path / "nope.vtarec"), timeout=120, cwd=tmp_path)
    assert proc.returncode == 2 and "no such recording" in proc.stderr and "Traceback" not in proc.stderr
    # a torn recording is replayed up to the tear, into fresh actors, with a warning
    torn = tmp_path / "torn.vtarec"
    _write_recording(torn, 3)
    torn.write_bytes(torn.read_bytes()[:-5])
    proc = run_vta("replay", str(torn), "--from-stage", "intent", "--speed", "0", timeout=300, cwd=tmp_path)
    assert "truncated recording" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "replayed 2 of 2 messages" in proc.stdout and "no parse results to compare with (2 new" in proc.stdout, proc.stdout
