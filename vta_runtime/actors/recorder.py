"""Recorder actor: one Rerun recording of the session (a `.rrd` file, optionally a live viewer).

Timelines: ``wall`` (the publisher's wall clock, every entity), ``sim`` (MuJoCo time: the latest
sim time seen, every entity) and ``audio`` (seconds of the microphone stream: audio entities only).

Entity paths (the one list; docs/recording.md repeats it for users):
    audio/level                     scalar: peak level of each mic chunk
    audio/vad                       scalar: the VAD gate, a step 0 -> 1 at speech start, 1 -> 0 at its end (the cut)
    audio/utterances/<id>           AssetAudio (WAV) of the utterance, plus a TextLog summary
    audio/utterances/<id>/waveform  scalars: min/max envelope of the utterance (``waveform_hz`` points/s)
    operator/text                   TextLog: typed commands (--text)
    asr/transcript                  TextLog: final transcripts with confidence and the best rescored grammar
                                    sentences with their margins ("no speech" drops at DEBUG)
    asr/partial                     TextLog: partial transcripts
    asr/confidence                  scalar: confidence of each final transcript
    intent/parse                    TextLog: outcome, intent, slots, confidence, text
    intent/confidence               scalar: the parse confidence
    dialog/turn, dialog/prompt, dialog/reply   TextLogs: decision, question, what the robot says
    dialog/reply/audio              AssetAudio: the robot's voice
    actions/plan                    TextLog: plans and pause/resume/cancel commands
    actions/events                  TextLog: goals, cancels, acceptance, feedback text, results, plan ends
    actions/progress                scalar: feedback progress of the running goal
    safety/estop                    TextLog (WARN): every stop, with its source
    latency/<stage>_ms              scalars, ms from end of speech (or from the typed text):
                                    asr, parse, decision, first_command, done
    robot/speed                     scalar: base speed (m/s), ``robot_hz`` per sim second
    robot/activity, robot/held      TextLogs when the activity / the object in hand changes
    world/geoms/<body>/<geom>       the MuJoCo geoms (Boxes3D, Ellipsoids3D, Capsules3D, Cylinders3D with
                                    their rgba), static shapes; a Transform3D per geom over sim time
    world/robot/trail               LineStrips3D: where the base has been
    world/robot/plan                LineStrips3D: the planned path (GeomPoses.planned_path)
    world/held                      Points3D: the object in hand, labelled
    world/places                    Points3D: named places, labelled (static)
    world/furniture                 Points3D: furniture labels at their tops (static)

Costs: handlers only copy numbers; geom poses are buffered and written every ``flush_s`` with
``send_columns`` (one call per geom that moved), so the recorder never holds up the loop the
stop path shares in embedded mode.
"""
from __future__ import annotations

import asyncio
import collections
import os
import socket
import sys
import threading
import time
import urllib.parse
from pathlib import Path
from typing import Any

import msgspec
import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor
from vta_runtime.messages.actions import step_json
from vta_runtime.errors import UserError
from vta_runtime.recording import (claim_recording_path, default_blueprint, default_recording_path, envelope,
                                   geom_archetype, rerun_allocator, viewer_executable, wav_bytes)


def _free_port() -> int:
    """A TCP port free on this machine now (the OS picks it)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class RecorderSettings(msgspec.Struct, kw_only=True):
    """Recording settings.

    path: the .rrd file to write (default "" = "out/recordings/vta-<time>.rrd"). An existing file is never
        overwritten: the recording goes to "<stem>-1.rrd" (the first free number) instead.
    viewer: also spawn the Rerun viewer (default False); a missing viewer is reported, the file still written.
    serve_web: also serve the web viewer (default False).
    robot_hz: robot speed / trail samples per sim second (default 10).
    poses_hz: geom poses logged per sim second at most (default 10).
    flush_s: wall seconds between batched writes of geom poses (default 0.5).
    waveform_hz: envelope points per second of an utterance's waveform (default 400).
    viewer_executable: the viewer binary for `viewer` (default "": `rerun` on PATH or next to this Python).
    viewer_port: the gRPC port of the spawned viewer (default 9876, Rerun's own).
    web_port: the HTTP port of the web viewer for `serve_web` (default 9090).
    grpc_port: the gRPC port the web viewer reads the recording from, for `serve_web` (default 0: any free
        port, so two runs on one machine do not collide; Rerun's own default would be 9876).
    """

    path: str = ""
    viewer: bool = False
    serve_web: bool = False
    robot_hz: float = 10.0
    poses_hz: float = 10.0
    flush_s: float = 0.5
    waveform_hz: float = 400.0
    viewer_executable: str = ""
    viewer_port: int = 9876
    web_port: int = 9090
    grpc_port: int = 0


class RecorderActor(Actor):
    """Logs everything a user needs to see and hear the session, on one timeline."""

    name = "recorder"
    settings_type = RecorderSettings
    subscribes = (keys.AUDIO, keys.TEXT, keys.SPEECH, keys.UTTERANCE, keys.TRANSCRIPT, keys.DROPPED, keys.PARSE,
                  keys.TURN, keys.PROMPT, keys.REPLY, keys.REPLY_AUDIO, keys.PLAN, keys.GOAL, keys.ACTION,
                  keys.PLAN_RESULT, keys.ROBOT_STATE, keys.WORLD, keys.SCENE, keys.POSES, keys.ESTOP)

    async def setup(self) -> None:
        with rerun_allocator():  # its allocator's settings, read as the library loads
            import rerun as rr

        self.rr = rr
        s = self.settings
        wanted = s.path or default_recording_path()
        self.path = claim_recording_path(wanted)
        if self.path != wanted:
            self.log.warning("%s exists (an earlier run, maybe cut off by a crash): recording to %s", wanted, self.path)
        self.rec = rr.RecordingStream("vta_runtime", recording_id=m.new_id())
        sinks: list[Any] = [rr.FileSink(self.path)]
        self.viewer_error = ""
        if s.viewer:
            url, self.viewer_error = await self._spawn_viewer()
            if url:
                sinks.append(rr.GrpcSink(url=url))
            else:
                # a missing viewer must not stop the robot: say so, keep the file
                self.log.debug("viewer: %s", self.viewer_error)
                print(f"warning: {self.viewer_error}; the recording is still written to {self.path}",
                      file=sys.stderr)
        self.rec.set_sinks(*sinks)
        self.rec.send_blueprint(default_blueprint())
        self.web_url = ""
        if s.serve_web:
            try:
                uri = self.rec.serve_grpc(grpc_port=s.grpc_port or _free_port())
                rr.serve_web_viewer(web_port=s.web_port, connect_to=uri, open_browser=False)
            except (RuntimeError, OSError) as exc:
                # asked for a viewer and got none: a clear error (a busy port is the usual cause), not a log line
                raise UserError(f"could not serve the Rerun web viewer on port {s.web_port} ({exc}); "
                                "is another viewer running? pick a free port with --web-port") from None
            self.web_url = f"http://127.0.0.1:{s.web_port}/?url={urllib.parse.quote(uri, safe='')}"
            print(f"Rerun web viewer: {self.web_url}", file=sys.stderr)
        self.sim_time = 0.0
        self.logged = 0
        self._last_robot = -1e9
        self._last_pose_t = -1e9
        self._trail: list[list[float]] = []
        self._activity = ""
        self._held = ""
        self._statics_logged = False
        self._box_logged = False
        self._geoms: dict[str, m.Geom] = {}  # geom name -> geom, from SceneGeometry
        self._paths: dict[str, str] = {}  # geom name -> entity path
        self._pose_names: list[str] = []
        self._pose_buf: list[tuple[float, float, np.ndarray]] = []  # (sim, wall, N x 12)
        self._last_logged: np.ndarray | None = None  # N x 12, what each geom entity shows now
        self._planned: list[list[float]] = []
        self._flush_lock = threading.Lock()
        # mic stream time -> wall time of recent chunks, to put utterance waveforms on the wall timeline
        self._audio_clock: collections.deque[tuple[float, float]] = collections.deque(maxlen=4000)
        self._utt_ref: collections.OrderedDict[str, float] = collections.OrderedDict()  # utterance -> t_ref mono
        self._first_cmd: set[str] = set()
        self._feedback: dict[str, str] = {}  # goal -> last feedback text logged

    async def _spawn_viewer(self) -> tuple[str, str]:
        """(grpc url, "") of a spawned native viewer, or ("", why not)."""
        exe = self.settings.viewer_executable or viewer_executable()
        if not exe or not (Path(exe).is_file() and os.access(exe, os.X_OK)):
            return "", (f"the Rerun viewer binary {exe!r} does not exist" if exe else
                        "the Rerun viewer binary `rerun` was not found (install rerun-sdk here or put it on PATH)")
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            return "", "no display for the Rerun viewer (DISPLAY and WAYLAND_DISPLAY are unset); try --serve-web"
        port = self.settings.viewer_port
        try:
            await asyncio.to_thread(self.rr.spawn, port=port, connect=False, executable_path=exe, recording=self.rec)
        except (RuntimeError, OSError) as exc:
            return "", f"could not spawn the Rerun viewer {exe}: {exc}"
        try:  # spawn() does not fail when the viewer dies at once; a sink to nobody would block the flush
            socket.create_connection(("127.0.0.1", port), 1.0).close()
        except OSError:
            return "", f"the Rerun viewer {exe} did not start (nothing listens on port {port})"
        return f"rerun+http://127.0.0.1:{port}/proxy", ""

    async def run(self) -> None:
        # pose batches are written on a timer as well, so an idle robot's last moves appear promptly
        # in a worker thread: the Arrow conversion of a batch takes milliseconds, and in embedded mode
        # this loop is also the one the stop path runs on
        while not self.stopping.is_set():
            await asyncio.sleep(self.settings.flush_s)
            await asyncio.to_thread(self._flush_poses)

    # ---- timing helpers ----------------------------------------------------------------------
    def _t(self, msg: Any, audio_t: float | None = None) -> None:
        rr = self.rr
        wall = getattr(msg, "t_wall", 0.0) or time.time()
        rr.set_time("wall", timestamp=wall, recording=self.rec)
        rr.set_time("sim", duration=self.sim_time, recording=self.rec)
        if audio_t is not None:
            rr.set_time("audio", duration=max(0.0, audio_t), recording=self.rec)
        else:
            self.rec.disable_timeline("audio")

    def _log(self, path: str, *items: Any, static: bool = False) -> None:
        for item in items:
            self.rec.log(path, item, static=static)
            self.logged += 1

    def _ref(self, uid: str, t_ref: float) -> None:
        if uid and t_ref and uid not in self._utt_ref:
            self._utt_ref[uid] = t_ref
            while len(self._utt_ref) > 512:
                self._utt_ref.popitem(last=False)

    def _latency(self, stage: str, msg: Any) -> None:
        t_ref = self._utt_ref.get(msg.utterance_id) or getattr(msg, "t_speech_end_mono", 0.0)
        if t_ref and msg.t_mono >= t_ref:
            self._log(f"latency/{stage}_ms", self.rr.Scalars((msg.t_mono - t_ref) * 1000.0))

    # ---- messages ---------------------------------------------------------------------------
    async def handle(self, key: str, msg: Any) -> None:
        rr = self.rr
        match msg:
            case m.AudioChunk():
                self._audio_clock.append((msg.t_audio, msg.t_wall))
                if msg.pcm and msg.dtype == "float32" and len(msg.pcm) % 4 == 0:
                    pcm = np.frombuffer(msg.pcm, np.float32)
                    self._t(msg, msg.t_audio)
                    self._log("audio/level", rr.Scalars(float(np.nanmax(np.abs(pcm))) if pcm.size else 0.0))
                return
            case m.SpeechStarted():
                self._t(msg, msg.t_audio)
                self._log("audio/vad", rr.Scalars(0.0), rr.Scalars(1.0))  # both at one time: a step, not a ramp
                return
            case m.SpeechEnded():
                self._t(msg, msg.t_audio)
                self._log("audio/vad", rr.Scalars(1.0), rr.Scalars(0.0))
                return
            case m.UtteranceAudio(partial=False):
                self._ref(msg.utterance_id, msg.t_speech_end_mono)
                self._utterance(msg)
                return
            case m.UtteranceAudio():
                return  # growing utterances: the final one is logged whole
            case m.RobotState():
                self.sim_time = max(self.sim_time, msg.sim_time)
                self._robot(msg)
                return
            case m.GeomPoses():
                self.sim_time = max(self.sim_time, msg.sim_time)
                self._poses(msg)
                return
            case m.SceneGeometry():
                self._t(msg)
                self._scene(msg)
                return
            case m.WorldState():
                self.sim_time = max(self.sim_time, msg.sim_time)
                self._t(msg)
                self._world(msg)
                return
        self._t(msg)
        match msg:
            case m.TextCommand():
                self._ref(msg.utterance_id, msg.t_mono)
                self._log("operator/text", rr.TextLog(f"typed: {msg.text}"))
            case m.Transcript(partial=True):
                self._log("asr/partial", rr.TextLog(msg.text))
            case m.Transcript():
                heard = f"{msg.text}  (conf {msg.confidence:.2f})"
                if msg.rescored:  # what the audio says best among the grammar's sentences
                    heard += "  rescored: " + "; ".join(
                        f"{t} ({mg:+.2f})" for t, mg in list(zip(msg.rescored, msg.rescored_margins))[:3])
                self._log("asr/transcript", rr.TextLog(heard))
                self._log("asr/confidence", rr.Scalars(msg.confidence))
                self._latency("asr", msg)
            case m.UtteranceDropped():
                self._log("asr/transcript", rr.TextLog(f"(no speech: {msg.reason})", level="DEBUG"))
            case m.ParseResult():
                self._log("intent/parse", rr.TextLog(
                    f"{msg.outcome} {msg.intent or '-'} {dict(msg.slots)} conf {msg.confidence:.2f} :: {msg.text}",
                    level="INFO" if msg.outcome in ("act", "confirm", "clarify") else "WARN"))
                self._log("intent/confidence", rr.Scalars(msg.confidence))
                self._latency("parse", msg)
            case m.DialogTurn():
                self._log("dialog/turn", rr.TextLog(f"{msg.action}: {msg.reply}"))
                self._latency("decision", msg)
            case m.DialogPrompt():
                self._log("dialog/prompt", rr.TextLog(f"[{msg.kind}] {msg.text}"))
            case m.SpokenReply():
                self._log("dialog/reply", rr.TextLog(msg.text))
            case m.ReplyAudio() if msg.pcm and len(msg.pcm) % 4 == 0:
                self._log("dialog/reply/audio", rr.AssetAudio(
                    contents=wav_bytes(np.frombuffer(msg.pcm, np.float32), msg.sample_rate), media_type="audio/wav"))
            case m.Plan():
                steps = ", ".join(str(step_json(s)) for s in msg.steps)
                self._log("actions/plan", rr.TextLog(f"plan {msg.plan_id}: {steps}"))
            case m.ControlCommand():
                self._log("actions/plan", rr.TextLog(f"control: {msg.command}"))
            case m.ActionGoal():
                self._log("actions/events", rr.TextLog(f"goal {step_json(msg.step)}"))
            case m.ActionCancel():
                self._log("actions/events", rr.TextLog(f"{msg.mode} {msg.goal_id or 'all'}"))
            case m.ActionAccepted():
                self._log("actions/events", rr.TextLog(
                    f"{msg.action} {'accepted' if msg.accepted else 'refused: ' + msg.reason}",
                    level="INFO" if msg.accepted else "WARN"))
                if msg.accepted and msg.utterance_id and msg.utterance_id not in self._first_cmd:
                    self._first_cmd.add(msg.utterance_id)
                    self._latency("first_command", msg)
            case m.ActionFeedback():
                self._log("actions/progress", rr.Scalars(msg.progress))
                if msg.text and self._feedback.get(msg.goal_id) != msg.text:  # new feedback text only
                    self._feedback[msg.goal_id] = msg.text
                    while len(self._feedback) > 64:
                        self._feedback.pop(next(iter(self._feedback)))
                    self._log("actions/events", rr.TextLog(f"{msg.action}: {msg.text}", level="DEBUG"))
            case m.ActionResult():
                self._log("actions/events", rr.TextLog(f"{msg.action} {msg.status} {msg.reason}".rstrip(),
                                                       level="INFO" if msg.status == "succeeded" else "WARN"))
            case m.PlanResult():
                self._log("actions/events", rr.TextLog(f"plan {msg.status}"))
                self._latency("done", msg)
            case m.EStop():
                self._log("safety/estop", rr.TextLog(f"STOP from {msg.source}: {msg.reason}", level="WARN"))

    def _utterance(self, msg: m.UtteranceAudio) -> None:
        rr = self.rr
        if not msg.pcm or len(msg.pcm) % 4 or msg.sample_rate <= 0:
            return
        pcm = np.frombuffer(msg.pcm, np.float32)
        base = f"audio/utterances/{rr.escape_entity_path_part(msg.utterance_id or 'unknown')}"
        self._t(msg, msg.t_end)
        dur = len(pcm) / msg.sample_rate
        self._log(base, rr.AssetAudio(contents=wav_bytes(pcm, msg.sample_rate), media_type="audio/wav"),
                  rr.TextLog(f"{dur:.2f} s, speech {msg.t_start:.2f}-{msg.t_end:.2f} s of the stream, "
                             f"peak {msg.peak:.2f}" + (" CLIPPED" if msg.clipped else "")))
        t_off, lo, hi = envelope(pcm, msg.sample_rate, self.settings.waveform_hz)
        if not len(t_off):
            return
        t_audio = msg.t_start + t_off
        if len(self._audio_clock) >= 2:
            a, w = np.array(self._audio_clock).T
            order = np.argsort(a)
            t_wall = np.interp(t_audio, a[order], w[order])
        else:  # no mic chunks seen (replayed from the vad stage): count back from the message
            t_wall = msg.t_wall - (dur - t_off)
        # min and max as two points per window: the familiar filled waveform look
        times_a = np.repeat(t_audio, 2)
        times_w = np.repeat(t_wall, 2)
        vals = np.column_stack([lo, hi]).ravel()
        self.rec.send_columns(f"{base}/waveform",
                              indexes=[rr.TimeColumn("audio", duration=times_a),
                                       rr.TimeColumn("wall", timestamp=times_w)],
                              columns=rr.Scalars.columns(scalars=vals))
        self.logged += 1

    def _robot(self, st: m.RobotState) -> None:
        rr = self.rr
        due = st.sim_time - self._last_robot >= 1.0 / max(self.settings.robot_hz, 1e-3)
        changed = st.activity != self._activity or st.held_object != self._held
        if not (due or changed):
            return  # most states (50 Hz of sim time) log nothing: keep this path cheap
        self._t(st)
        if st.activity != self._activity:
            self._activity = st.activity
            self._log("robot/activity", rr.TextLog(st.activity or "idle"))
        if st.held_object != self._held:
            self._held = st.held_object
            self._log("robot/held", rr.TextLog(f"holding {st.held_object}" if st.held_object else "hand empty"))
            if not st.held_object:
                self._log("world/held", rr.Clear(recursive=False))
        if not due:
            return
        self._last_robot = st.sim_time
        self._log("robot/speed", rr.Scalars(st.speed))
        self._trail.append([st.x, st.y, 0.02])
        if len(self._trail) % 5 == 1:  # the trail is cumulative: re-log it at 1/5 of the rate
            self._log("world/robot/trail", rr.LineStrips3D([self._trail[-3000:]], colors=[(250, 160, 0)],
                                                          radii=0.015))
        if not self._geoms:  # no scene geometry (yet): a stand-in box so the robot is visible
            self._box_logged = True
            self._log("world/robot", rr.Boxes3D(centers=[[st.x, st.y, 0.8]], half_sizes=[[0.2, 0.25, 0.8]],
                                                colors=[(90, 90, 110)], labels=[st.activity]))

    def _scene(self, sc: m.SceneGeometry) -> None:
        rr = self.rr
        if self._geoms:
            return  # the humanoid re-publishes the same scene for late subscribers
        if self._box_logged:
            self._log("world/robot", rr.Clear(recursive=False))
        for g in sc.geoms:
            if not g.name or g.name in self._geoms:
                continue
            path = (f"world/geoms/{rr.escape_entity_path_part(g.body or 'world')}/"
                    f"{rr.escape_entity_path_part(g.name)}")
            self._geoms[g.name] = g
            shape = geom_archetype(rr, g)
            if shape is not None:
                self._log(path, shape, static=True)
                self._paths[g.name] = path  # only drawn geoms get transforms

    def _poses(self, p: m.GeomPoses) -> None:
        if not self._geoms:
            return  # shapes first; the humanoid re-publishes the scene
        if p.sim_time - self._last_pose_t < 1.0 / max(self.settings.poses_hz, 1e-3) - 1e-6:
            return
        n = len(p.names)
        if len(p.pos) != 3 * n or len(p.rot) != 9 * n or n == 0:
            return
        if p.names != self._pose_names:
            self._flush_poses()
            self._pose_names = list(p.names)
            self._last_logged = None
        self._last_pose_t = p.sim_time
        frame = np.concatenate([np.asarray(p.pos, np.float64).reshape(n, 3),
                                np.asarray(p.rot, np.float64).reshape(n, 9)], axis=1)
        self._pose_buf.append((p.sim_time, p.t_wall, frame))
        if p.planned_path != self._planned:
            self._planned = [list(q) for q in p.planned_path]
            self.rr.set_time("wall", timestamp=p.t_wall, recording=self.rec)
            self.rr.set_time("sim", duration=p.sim_time, recording=self.rec)
            self.rec.disable_timeline("audio")
            if self._planned:
                self._log("world/robot/plan", self.rr.LineStrips3D(
                    [[[float(q[0]), float(q[1]), 0.03] for q in self._planned if len(q) >= 2]],
                    colors=[(40, 200, 120)], radii=0.02))
            else:
                self._log("world/robot/plan", self.rr.Clear(recursive=False))

    def _flush_poses(self) -> None:
        """Write the buffered poses: one send_columns per geom that moved (static ones once)."""
        with self._flush_lock:  # the timer's worker thread and cleanup may both flush
            self._flush_poses_locked()

    def _flush_poses_locked(self) -> None:
        if not self._pose_buf:
            return
        rr = self.rr
        buf, self._pose_buf = self._pose_buf, []
        sims = np.array([b[0] for b in buf])
        walls = np.array([b[1] for b in buf])
        frames = np.stack([b[2] for b in buf])  # F x N x 12
        prev = self._last_logged
        if prev is None:
            changed = np.ones(frames.shape[:2], bool)
            changed[1:] = np.abs(np.diff(frames, axis=0)).max(axis=2) > 1e-5
        else:
            ref = np.concatenate([prev[None], frames], axis=0)
            changed = np.abs(np.diff(ref, axis=0)).max(axis=2) > 1e-5
        for j, name in enumerate(self._pose_names):
            path = self._paths.get(name)
            g = self._geoms.get(name)
            if path is None or g is None:
                continue
            rows = np.flatnonzero(changed[:, j])
            if not len(rows):
                continue
            if g.body == "world":  # fixed to the world: a static transform, written once
                if prev is None:
                    f = frames[rows[0], j]
                    self.rec.log(path, rr.Transform3D(translation=f[:3], mat3x3=f[3:].reshape(3, 3)), static=True)
                    self.logged += 1
                continue
            f = frames[rows, j]
            self.rec.send_columns(path, indexes=[rr.TimeColumn("sim", duration=sims[rows]),
                                                 rr.TimeColumn("wall", timestamp=walls[rows])],
                                  columns=rr.Transform3D.columns(translation=f[:, :3],
                                                                 mat3x3=f[:, 3:].reshape(-1, 3, 3)))
            self.logged += 1
        self._last_logged = frames[-1].copy()
        self._held_marker(sims[-1], walls[-1], frames[-1])

    def _held_marker(self, sim: float, wall: float, frame: np.ndarray) -> None:
        if not self._held:
            return
        body = self._held.replace(" ", "_")
        idx = next((j for j, n in enumerate(self._pose_names)
                    if n == body or self._geoms.get(n, m.Geom()).body == body), None)
        if idx is None:
            return
        rr = self.rr
        rr.set_time("wall", timestamp=wall, recording=self.rec)
        rr.set_time("sim", duration=sim, recording=self.rec)
        self.rec.disable_timeline("audio")
        self._log("world/held", rr.Points3D([frame[idx, :3]], radii=0.07, colors=[(255, 220, 0, 90)],
                                            labels=[f"in hand: {self._held}"]))

    def _world(self, w: m.WorldState) -> None:
        rr = self.rr
        if self._statics_logged:
            return
        self._statics_logged = True
        if w.places:
            self._log("world/places", rr.Points3D([[p.x, p.y, 0.05] for p in w.places.values()],
                                                  labels=list(w.places), radii=0.06, colors=[(60, 160, 220)]),
                      static=True)
        if w.furniture:
            self._log("world/furniture", rr.Points3D(
                [[f.x, f.y, f.top_z + 0.05] for f in w.furniture.values()], labels=list(w.furniture),
                radii=0.01, colors=[(150, 110, 70)]), static=True)

    async def cleanup(self) -> None:
        self._flush_poses()
        if self._trail:
            self.rr.set_time("sim", duration=self.sim_time, recording=self.rec)
            self.rec.log("world/robot/trail", self.rr.LineStrips3D([self._trail[-3000:]], colors=[(250, 160, 0)],
                                                                   radii=0.015))
        self.rec.flush(timeout_sec=10.0)  # bounded: a viewer that went away must not hang the shutdown
        self.rec.disconnect()
