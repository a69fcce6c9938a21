"""Recorder actor: one Rerun recording of the session, on two timelines (wall time, sim time).

Entity paths (documented in one place, here):
    audio/level                     scalar, peak level of each 32 ms chunk
    audio/utterances/<id>           the utterance's audio (Rerun AudioAsset, WAV), plus its waveform
    audio/utterances/<id>/waveform  scalar series of the utterance samples (decimated)
    vad/speech                      scalar 1 while speech, 0 after its end
    asr/transcript                  text log, final transcripts with confidence
    asr/partial                     text log, partial transcripts
    asr/confidence                  scalar per final transcript
    intent/parse                    text log: outcome, intent, slots
    dialog/turn, dialog/prompt, dialog/reply   text logs
    actions/events                  text log: goals, acceptance, feedback, results
    safety/estop                    text log, every stop
    latency/<stage>_ms              scalars: asr, parse, decision, first_command (ms from end of speech)
    world/robot                     box at the robot's base pose; world/robot/path its trail
    world/robot/plan                the plan's waypoints (when the humanoid publishes one)
    world/places                    labelled points; world/furniture boxes; world/objects coloured points
    world/user                      the person
"""
from __future__ import annotations

import io
import math
import time
import wave
from pathlib import Path
from typing import Any

import msgspec
import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor

COLORS = {"red": (220, 40, 40), "blue": (40, 80, 220), "green": (40, 180, 60), "yellow": (230, 200, 40),
          "": (200, 200, 200), "white": (240, 240, 240), "black": (30, 30, 30)}


class RecorderSettings(msgspec.Struct, kw_only=True):
    """Recording settings.

    path: the .rrd file to write (default "out/recordings/vta-<time>.rrd"; "" to disable).
    viewer: also spawn the Rerun viewer (default False).
    serve_web: also serve the web viewer (default False).
    state_hz: robot states logged per sim second (default 10).
    """

    path: str = ""
    viewer: bool = False
    serve_web: bool = False
    state_hz: float = 10.0


def default_recording_path() -> str:
    return f"out/recordings/vta-{time.strftime('%Y%m%d-%H%M%S')}.rrd"


def wav_bytes(pcm: np.ndarray, rate: int) -> bytes:
    """16-bit WAV of float samples (what Rerun's audio asset plays)."""
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes((np.clip(pcm, -1, 1) * 32767).astype("<i2").tobytes())
    return buf.getvalue()


class RecorderActor(Actor):
    """Logs everything a user needs to see and hear the session."""

    name = "recorder"
    settings_type = RecorderSettings
    subscribes = (keys.AUDIO, keys.SPEECH, keys.UTTERANCE, keys.TRANSCRIPT, keys.DROPPED, keys.PARSE, keys.TURN,
                  keys.PROMPT, keys.REPLY, keys.REPLY_AUDIO, keys.GOAL, keys.ACTION, keys.PLAN_RESULT,
                  keys.ROBOT_STATE, keys.WORLD, keys.ESTOP)

    async def setup(self) -> None:
        import rerun as rr

        self.rr = rr
        s = self.settings
        self.path = s.path or default_recording_path()
        Path(self.path).parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream("vta_runtime", recording_id=m.new_id())
        sinks: list[Any] = [rr.FileSink(self.path)]
        if s.viewer:
            try:
                rr.spawn(connect=False)
                sinks.append(rr.GrpcSink())
            except Exception as exc:  # a missing viewer binary must not stop the robot
                self.log.error("could not spawn the Rerun viewer (%s); the recording is still written to %s",
                               exc, self.path)
        self.rec.set_sinks(*sinks)
        if s.serve_web:
            try:
                uri = self.rec.serve_grpc()
                rr.serve_web_viewer(connect_to=uri)
            except Exception as exc:
                self.log.error("could not serve the web viewer (%s); recording to %s", exc, self.path)
        self.sim_time = 0.0
        self._last_state = -1e9
        self._world_logged = False
        self._trail: list[tuple[float, float, float]] = []
        self.logged = 0

    def _t(self) -> None:
        self.rr.set_time("wall", timestamp=time.time(), recording=self.rec)
        self.rr.set_time("sim", duration=self.sim_time, recording=self.rec)

    def _log(self, path: str, item: Any, static: bool = False) -> None:
        self.rec.log(path, item, static=static)
        self.logged += 1

    async def handle(self, key: str, msg: Any) -> None:
        rr = self.rr
        self._t()
        match msg:
            case m.AudioChunk() if msg.pcm:
                try:
                    pcm = np.frombuffer(msg.pcm, np.float32)
                    self._log("audio/level", rr.Scalars(float(np.nanmax(np.abs(pcm))) if pcm.size else 0.0))
                except ValueError:
                    pass
            case m.SpeechStarted():
                self._log("vad/speech", rr.Scalars(1.0))
            case m.SpeechEnded():
                self._log("vad/speech", rr.Scalars(0.0))
            case m.UtteranceAudio(partial=False):
                pcm = np.frombuffer(msg.pcm, np.float32)
                base = f"audio/utterances/{msg.utterance_id}"
                self._log(base, rr.AssetAudio(contents=wav_bytes(pcm, msg.sample_rate), media_type="audio/wav"))
                self._log(f"{base}/waveform", rr.TextLog(
                    f"{len(pcm) / msg.sample_rate:.2f} s, peak {msg.peak:.2f}" + (" CLIPPED" if msg.clipped else "")))
            case m.Transcript(partial=True):
                self._log("asr/partial", rr.TextLog(msg.text))
            case m.Transcript():
                self._log("asr/transcript", rr.TextLog(f"{msg.text}  (conf {msg.confidence:.2f})"))
                self._log("asr/confidence", rr.Scalars(msg.confidence))
                self._latency("asr", msg.t_mono, msg.t_speech_end_mono)
            case m.UtteranceDropped():
                self._log("asr/transcript", rr.TextLog(f"(no speech: {msg.reason})", level="DEBUG"))
            case m.ParseResult():
                self._log("intent/parse", rr.TextLog(
                    f"{msg.outcome} {msg.intent} {dict(msg.slots)} conf {msg.confidence:.2f} :: {msg.text}"))
                self._latency("parse", msg.t_mono, msg.t_speech_end_mono)
            case m.DialogTurn():
                self._log("dialog/turn", rr.TextLog(f"{msg.action}: {msg.reply}"))
            case m.DialogPrompt():
                self._log("dialog/prompt", rr.TextLog(msg.text))
            case m.SpokenReply():
                self._log("dialog/reply", rr.TextLog(msg.text))
            case m.ReplyAudio():
                self._log("dialog/reply/audio", rr.AssetAudio(
                    contents=wav_bytes(np.frombuffer(msg.pcm, np.float32), msg.sample_rate), media_type="audio/wav"))
            case m.ActionGoal():
                self._log("actions/events", rr.TextLog(f"goal {msg.action} {dict(msg.args)}"))
            case m.ActionAccepted():
                self._log("actions/events", rr.TextLog(
                    f"{msg.action} {'accepted' if msg.accepted else 'refused: ' + msg.reason}",
                    level="INFO" if msg.accepted else "WARN"))
            case m.ActionResult():
                self._log("actions/events", rr.TextLog(f"{msg.action} {msg.status} {msg.reason}",
                                                       level="INFO" if msg.status == "succeeded" else "WARN"))
            case m.PlanResult():
                self._log("actions/events", rr.TextLog(f"plan {msg.status}"))
            case m.EStop():
                self._log("safety/estop", rr.TextLog(f"STOP from {msg.source}: {msg.reason}", level="WARN"))
            case m.RobotState():
                self.sim_time = msg.sim_time
                self._t()
                if msg.sim_time - self._last_state >= 1.0 / self.settings.state_hz:
                    self._last_state = msg.sim_time
                    self._robot(msg)
            case m.WorldState():
                self.sim_time = max(self.sim_time, msg.sim_time)
                self._world(msg)

    def _latency(self, stage: str, t: float, t_ref: float) -> None:
        if t_ref:
            self._log(f"latency/{stage}_ms", self.rr.Scalars((t - t_ref) * 1000.0))

    def _robot(self, st: m.RobotState) -> None:
        rr = self.rr
        yaw = math.radians(st.yaw)
        self._log("world/robot", rr.Boxes3D(centers=[[st.x, st.y, 0.8]], half_sizes=[[0.2, 0.25, 0.8]],
                                            rotation_axis_angles=[rr.RotationAxisAngle(axis=[0, 0, 1],
                                                                                         radians=yaw)],
                                            colors=[(90, 90, 110)], labels=[st.activity]))
        self._trail.append((st.x, st.y, 0.02))
        self._log("world/robot/path", rr.LineStrips3D([self._trail[-2000:]], colors=[(250, 160, 0)]))
        self._log("robot/speed", rr.Scalars(st.speed))

    def _world(self, w: m.WorldState) -> None:
        rr = self.rr
        if not self._world_logged:
            self._world_logged = True
            if w.places:
                self._log("world/places", rr.Points3D([[p.x, p.y, 0.05] for p in w.places.values()],
                                                      labels=list(w.places), radii=0.08), static=True)
            if w.furniture:
                self._log("world/furniture", rr.Boxes3D(
                    centers=[[f.x, f.y, f.top_z / 2] for f in w.furniture.values()],
                    half_sizes=[[f.half_x, f.half_y, max(f.top_z / 2, 0.01)] for f in w.furniture.values()],
                    labels=list(w.furniture), colors=[(150, 110, 70)] * len(w.furniture)), static=True)
        if w.objects:
            self._log("world/objects", rr.Points3D(
                [[o.x, o.y, o.z] for o in w.objects.values()], labels=list(w.objects), radii=0.05,
                colors=[COLORS.get(o.color, (200, 200, 200)) for o in w.objects.values()]))
        self._log("world/user", rr.Boxes3D(centers=[[w.user.x, w.user.y, 0.85]], half_sizes=[[0.2, 0.2, 0.85]],
                                           colors=[(60, 160, 200)], labels=["user"]))

    async def cleanup(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
