"""Observing one robot's run from the outside: what each utterance became, and the report.

The observer subscribes to the streams that tell an utterance's story (transcript -> parse ->
dialog turn -> plan -> action results) and knows when an utterance has settled: it was dropped as
non-speech, the dialog asked or refused, or its plan ended. `vta run`, `vta send`, `vta up --text`,
the tests and the benchmarks all read runs through it.
"""
from __future__ import annotations

import asyncio
import json
import time
from dataclasses import dataclass, field
from typing import Any

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, DecodeFailure
from vta_runtime.messages.actions import step_json


@dataclass
class UtteranceRecord:
    """Everything observed about one utterance."""

    utterance_id: str
    source: str = ""
    t_ref: float = 0.0  # monotonic: end of speech (audio) or the moment the text was sent
    transcript: str = ""
    confidence: float | None = None
    partials: list[str] = field(default_factory=list)
    outcome: str = ""
    intent: str = ""
    slots: dict[str, Any] = field(default_factory=dict)
    plan: list[dict[str, Any]] = field(default_factory=list)
    proposed: list[dict[str, Any]] = field(default_factory=list)  # the parse's plan (asked about, or executed)
    dialog: str = ""
    reply: str = ""
    plan_id: str = ""
    results: list[dict[str, str]] = field(default_factory=list)
    plan_status: str = ""
    dropped: str = ""
    parse_confidence: float = 0.0  # the parser's confidence in what it understood
    steps_done: int = 0  # plan steps that ended (any status), while the plan runs
    step_progress: float = 0.0  # the running step's own progress (0..1), from the body's feedback
    current_action: str = ""
    t_transcript: float = 0.0
    t_parse: float = 0.0
    t_turn: float = 0.0
    t_first_command: float = 0.0
    t_done: float = 0.0
    settled: asyncio.Event = field(default_factory=asyncio.Event)
    decided: asyncio.Event = field(default_factory=asyncio.Event)  # the dialog's turn came (or it was dropped)

    def latency_ms(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for name, t in (("transcript", self.t_transcript), ("parse", self.t_parse), ("decision", self.t_turn),
                        ("first_command", self.t_first_command), ("done", self.t_done)):
            if t and self.t_ref:
                out[name] = round((t - self.t_ref) * 1000.0, 1)
        return out

    def to_json(self) -> dict[str, Any]:
        return {
            "utterance_id": self.utterance_id, "source": self.source, "transcript": self.transcript,
            "confidence": self.confidence, "outcome": self.outcome or ("dropped" if self.dropped else ""),
            "intent": self.intent or None, "slots": self.slots, "plan": self.plan, "dialog": self.dialog,
            "reply": self.reply, "results": self.results, "plan_status": self.plan_status,
            "dropped": self.dropped, "latency_ms": self.latency_ms(),
        }


@dataclass
class StopRecord:
    """How fast the body came to rest after an e-stop (sim time)."""

    t_mono: float
    source: str
    reason: str
    sim_time_at_stop: float | None = None
    speed_at_stop: float | None = None
    time_to_still_s: float | None = None
    max_speed_after_0_3s: float = 0.0


#: the streams that tell an utterance's story (the secure profile lets a console read these)
OBSERVED = (keys.TEXT, keys.SPEECH, keys.UTTERANCE, keys.UNHEARD, keys.TRANSCRIPT, keys.DROPPED, keys.PARSE, keys.TURN, keys.PROMPT,
            keys.REPLY, keys.PLAN_RESULT, keys.ACTION, keys.ROBOT_STATE, keys.WORLD, keys.ESTOP, keys.AUDIO)


class RunObserver:
    """Collects a run's story from the bus; `wait_settled` blocks until an utterance is done."""

    def __init__(self, bus: Bus, trace_limit: int | None = None) -> None:
        self.bus = bus
        #: keep at most this many robot states in `trace` (a long-running server); None: all of them
        self.trace_limit = trace_limit
        #: called as fn(key, message) after the observer took each message in (event streams)
        self.listeners: list[Any] = []
        self._state_waiters: list[asyncio.Future[None]] = []
        self.utterances: dict[str, UtteranceRecord] = {}
        self.order: list[str] = []
        self.world: m.WorldState | None = None
        self.robot: m.RobotState | None = None
        self.robot_start: m.RobotState | None = None
        self.trace: list[tuple[float, float, float, float]] = []  # sim_time, x, y, speed
        self.stops: list[StopRecord] = []
        self.prompts: list[m.DialogPrompt] = []
        self.replies: list[str] = []
        self.audio_done = asyncio.Event()
        #: audio streams the VAD has taken in to their end (m.StreamEnded): what it heard of them is published
        self.streams_ended = 0
        #: the utterance the VAD hears now (speech started, not yet ended): it is still to come
        self.speech_open = ""
        self.world_ready = asyncio.Event()
        self.decode_errors = 0
        self._subs: list[Any] = []
        self.first_command_seen = asyncio.Event()

    def start(self) -> None:
        for stream in OBSERVED:
            self._subs.append(self.bus.subscribe(stream, on_message=self._on))

    def close(self) -> None:
        for s in self._subs:
            s.close()
        self._subs.clear()

    def record(self, utterance_id: str, source: str = "", t_ref: float = 0.0) -> UtteranceRecord:
        rec = self.utterances.get(utterance_id)
        if rec is None:
            rec = self.utterances[utterance_id] = UtteranceRecord(utterance_id, source=source, t_ref=t_ref)
            self.order.append(utterance_id)
        if t_ref and not rec.t_ref:
            rec.t_ref = t_ref
        if source and not rec.source:
            rec.source = source
        return rec

    def _settle(self, rec: UtteranceRecord) -> None:
        if not rec.t_done:
            rec.t_done = time.monotonic()
        rec.decided.set()
        rec.settled.set()

    async def state_changed(self, timeout: float = 0.5) -> None:
        """Return at the next robot state (or after `timeout`)."""
        fut = asyncio.get_running_loop().create_future()
        self._state_waiters.append(fut)
        try:
            await asyncio.wait_for(fut, timeout)
        except asyncio.TimeoutError:
            pass

    def _on(self, key: str, msg: Any) -> None:
        self._take(msg)
        for fn in self.listeners:
            fn(key, msg)

    def _take(self, msg: Any) -> None:
        now = time.monotonic()
        uid = getattr(msg, "utterance_id", "")
        match msg:
            case DecodeFailure():
                self.decode_errors += 1
            case m.AudioChunk(end_of_stream=True):
                self.audio_done.set()
            case m.SpeechStarted():
                self.speech_open = uid
            case m.SpeechEnded():
                if self.speech_open == uid:
                    self.speech_open = ""
            case m.StreamEnded():
                self.streams_ended += 1
                self.speech_open = ""
            case m.AudioChunk():
                pass
            case m.TextCommand():
                self.record(uid, "text", msg.t_mono).transcript = msg.text
            case m.UtteranceAudio(partial=False):
                self.record(uid, "audio", msg.t_speech_end_mono)
            case m.Transcript(partial=True):
                self.record(uid).partials.append(msg.text)
            case m.Transcript():
                # heard audio, whichever comes first: the ASR's final (a speculative one is out when the turn
                # ends) or the VAD's utterance (was "asr": the HTTP execution then showed no transcription)
                rec = self.record(uid, "audio")
                rec.transcript, rec.confidence, rec.t_transcript = msg.text, round(msg.confidence, 3), now
            case m.UtteranceDropped():
                rec = self.record(uid)
                rec.dropped = msg.reason or "no speech"
                self._settle(rec)
            case m.ParseResult():
                rec = self.record(uid)
                rec.t_parse = rec.t_parse or now
                rec.parse_confidence = msg.confidence
                rec.proposed = [step_json(s) for s in msg.plan]
                if not rec.transcript:
                    rec.transcript = msg.text
            case m.DialogTurn():
                rec = self.record(uid)
                rec.t_turn = now
                rec.dialog, rec.outcome, rec.intent, rec.slots = msg.action, msg.outcome, msg.intent, dict(msg.slots)
                rec.plan = [step_json(s) for s in msg.plan]
                rec.reply, rec.plan_id = msg.reply, msg.plan_id
                rec.decided.set()
                if msg.action != "execute":
                    self._settle(rec)
            case m.DialogPrompt():
                self.prompts.append(msg)
            case m.SpokenReply():
                self.replies.append(msg.text)
            case m.ActionAccepted(accepted=True):
                rec = self.record(uid)
                rec.t_first_command = rec.t_first_command or now
                self.first_command_seen.set()
            case m.ActionFeedback() if uid:
                rec = self.record(uid)
                rec.current_action, rec.step_progress = msg.action, max(0.0, min(1.0, msg.progress))
            case m.ActionResult() if uid:
                rec = self.record(uid)
                rec.steps_done += 1
                rec.step_progress, rec.current_action = 0.0, ""
            case m.PlanResult():
                rec = self.record(uid)
                rec.results, rec.plan_status = list(msg.results), msg.status
                self._settle(rec)
            case m.RobotState():
                self.robot = msg
                if self.robot_start is None:
                    self.robot_start = msg
                self.trace.append((msg.sim_time, msg.x, msg.y, msg.speed))
                if self.trace_limit is not None and len(self.trace) > 2 * self.trace_limit:
                    del self.trace[:-self.trace_limit]
                self._track_stops(msg)
                waiters, self._state_waiters = self._state_waiters, []
                for f in waiters:
                    if not f.done():
                        f.set_result(None)
            case m.WorldState():
                self.world = msg
                self.world_ready.set()
            case m.EStop():
                st = self.robot
                self.stops.append(StopRecord(now, msg.source, msg.reason,
                                             st.sim_time if st else None, st.speed if st else None))
                if self.trace_limit is not None and len(self.stops) > 100:
                    del self.stops[:-100]
            case _:
                pass

    def _track_stops(self, st: m.RobotState) -> None:
        for s in self.stops:
            if s.sim_time_at_stop is None:
                s.sim_time_at_stop, s.speed_at_stop = st.sim_time, st.speed
            dt = st.sim_time - s.sim_time_at_stop
            if s.time_to_still_s is None and st.speed < 0.05:
                s.time_to_still_s = round(max(0.0, dt), 4)
            if dt >= 0.3:
                s.max_speed_after_0_3s = max(s.max_speed_after_0_3s, st.speed)

    async def wait_settled(self, utterance_id: str, timeout: float) -> bool:
        rec = self.record(utterance_id)
        try:
            await asyncio.wait_for(rec.settled.wait(), timeout)
            return True
        except asyncio.TimeoutError:
            return False

    async def wait_stream_heard(self, before: int, timeout: float) -> bool:
        """Wait until the VAD took in the end of one more audio stream than `before` (streams_ended then): every
        utterance of a file played since is known. False after `timeout` (no VAD, or an older one)."""
        deadline = time.monotonic() + timeout
        while self.streams_ended <= before:
            if time.monotonic() >= deadline:
                return False
            await asyncio.sleep(0.02)
        return True

    async def wait_all_settled(self, timeout: float, quiet_s: float = 0.5, at_least: int = 0) -> bool:
        """Wait until every known utterance settled and nothing new appeared for `quiet_s`.

        `at_least`: wait (within `timeout`) until that many utterances are known at all, e.g. the ones
        a replayed recording holds: the end of a replayed turn can come well after its last frame.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            pending = [r for r in self.utterances.values() if not r.settled.is_set()]
            if not pending and not self.speech_open and len(self.utterances) >= at_least:
                n = len(self.utterances)
                await asyncio.sleep(quiet_s)
                if len(self.utterances) == n and not self.speech_open and \
                        all(r.settled.is_set() for r in self.utterances.values()):
                    return True
                continue
            await asyncio.sleep(0.05)
        return False

    # ---- report ----------------------------------------------------------------
    def world_json(self) -> dict[str, Any]:
        w, r = self.world, self.robot
        out: dict[str, Any] = {"robot": {}, "user": {}, "places": {}, "furniture": {}, "objects": {}, "people": {}}
        if r is not None:
            out["robot"] = {"x": r.x, "y": r.y, "yaw": r.yaw, "held_object": r.held_object, "room": r.room,
                            "speed": r.speed, "sim_time": r.sim_time, "wall_contacts": r.wall_contacts,
                            "distance_travelled": r.distance_travelled}
        if w is not None:
            out["user"] = {"x": w.user.x, "y": w.user.y, "yaw": w.user.yaw, "room": w.user.room}
            out["places"] = {k: {"x": p.x, "y": p.y, "yaw": p.yaw} for k, p in w.places.items()}
            out["furniture"] = {k: {"x": f.x, "y": f.y, "top_z": f.top_z, "room": f.room}
                                for k, f in w.furniture.items()}
            out["objects"] = {k: {"x": o.x, "y": o.y, "z": o.z, "kind": o.kind, "color": o.color, "on": o.on,
                                  "held": o.held, "room": o.room} for k, o in w.objects.items()}
            out["people"] = {k: {"x": p.x, "y": p.y, "room": p.room, "near": p.near, "posture": p.posture,
                                 "gesture": p.gesture, "holding": list(p.holding)} for k, p in w.people.items()}
            if r is None:
                out["robot"] = {"x": w.robot_pose.x, "y": w.robot_pose.y, "yaw": w.robot_pose.yaw,
                                "held_object": w.held_object}
        return out

    def report(self) -> dict[str, Any]:
        s = self.robot_start
        return {
            "utterances": [self.utterances[u].to_json() for u in self.order],
            "robot_start": {"x": s.x, "y": s.y, "yaw": s.yaw, "sim_time": s.sim_time} if s else {},
            "world": self.world_json(),
            "stops": [s.__dict__ for s in self.stops],
            "prompts": [p.text for p in self.prompts],
            "replies": self.replies,
            "trace": [[round(t, 3), round(x, 3), round(y, 3), round(v, 3)] for t, x, y, v in self.trace[::5]],
        }

    def print_summary(self, out: Any) -> None:
        for u in self.order:
            r = self.utterances[u]
            print(f"[{r.utterance_id}] heard: {r.transcript!r}" + (f" (conf {r.confidence})"
                                                                   if r.confidence is not None else ""), file=out)
            if r.dropped:
                print(f"    no speech: {r.dropped}", file=out)
                continue
            print(f"    outcome: {r.outcome or '-'}  intent: {r.intent or '-'}  slots: {json.dumps(r.slots)}",
                  file=out)
            if r.plan:
                print(f"    plan: {json.dumps(r.plan)}", file=out)
            if r.reply:
                print(f"    robot says: {r.reply!r}", file=out)
            for res in r.results:
                print(f"    -> {res['action']}: {res['status']}" + (f" ({res['reason']})" if res.get('reason')
                                                                    else ""), file=out)
            lat = r.latency_ms()
            if lat:
                print("    latency ms: " + ", ".join(f"{k} {v:.0f}" for k, v in lat.items()), file=out)
        if self.robot is not None:
            rb = self.robot
            print(f"robot at ({rb.x:.2f}, {rb.y:.2f}) yaw {rb.yaw:.0f} deg in {rb.room or '?'}, "
                  f"holding {rb.held_object or 'nothing'}", file=out)
