"""The event stream: what happens on the robot's bus, as JSON events for web sockets.

One listener on the robot turns each message into an event once (robot state at `state_hz`, the world
at 1 Hz, the planned path when it changes) and hands the encoded text to every client's bounded queue;
a slow client loses its oldest events, never the robot's time.
"""
from __future__ import annotations

import asyncio
import collections
import time
from typing import Any

import msgspec
import numpy as np

from vta_runtime import messages as m
from vta_runtime.messages.actions import step_json
from vta_runtime.recording import wav_bytes  # the robot's voice for the browser: the WAV a recording holds
from vta_runtime.web import contract

_JSON = msgspec.json.Encoder()


class EventHub:
    """Fans the robot's story out to web socket clients."""

    def __init__(self, robot: Any, state_hz: float = 5.0, queue_size: int = 512, replies_kept: int = 20) -> None:
        self.robot = robot
        self.state_period = 1.0 / state_hz
        self.queue_size = queue_size
        self.clients: set[asyncio.Queue[str]] = set()
        self.replies: collections.OrderedDict[str, bytes] = collections.OrderedDict()
        self.replies_kept = replies_kept
        self.dropped = 0
        self._last_state = 0.0
        self._last_world = 0.0
        self._last_path: list[list[float]] = []
        self._unlisten = robot.listen(self._on)

    def close(self) -> None:
        self._unlisten()

    def connect(self) -> asyncio.Queue[str]:
        q: asyncio.Queue[str] = asyncio.Queue(self.queue_size)
        self.clients.add(q)
        return q

    def disconnect(self, q: asyncio.Queue[str]) -> None:
        self.clients.discard(q)

    def emit(self, event: dict[str, Any]) -> None:
        if not self.clients:
            return
        text = _JSON.encode(event).decode()
        for q in self.clients:
            if q.full():
                try:
                    q.get_nowait()
                except asyncio.QueueEmpty:
                    pass
                self.dropped += 1
            q.put_nowait(text)

    def _on(self, key: str, msg: Any) -> None:
        ev = self.event_of(msg)
        if ev is not None:
            self.emit(ev)

    def event_of(self, msg: Any) -> dict[str, Any] | None:
        """The event for one message, or None (not shown, or throttled)."""
        uid = getattr(msg, "utterance_id", "")
        now = time.monotonic()
        match msg:
            case m.TextCommand():
                return {"type": "command", "utterance_id": uid, "text": msg.text}
            case m.SpeechStarted():
                return {"type": "speech_started", "utterance_id": uid}
            case m.SpeechEnded():
                return {"type": "speech_ended", "utterance_id": uid, "duration_s": round(msg.duration_s, 2)}
            case m.Transcript():
                return {"type": "transcript", "utterance_id": uid, "text": msg.text, "partial": msg.partial,
                        "confidence": round(msg.confidence, 3)}
            case m.UtteranceDropped():
                return {"type": "dropped", "utterance_id": uid, "reason": msg.reason}
            case m.ParseResult():
                return {"type": "parse", "utterance_id": uid, "text": msg.text, "outcome": msg.outcome,
                        "intent": msg.intent, "slots": msg.slots, "reply": msg.reply,
                        "plan": [step_json(st) for st in msg.plan]}
            case m.DialogTurn():
                return {"type": "turn", "utterance_id": uid, "action": msg.action, "outcome": msg.outcome,
                        "intent": msg.intent, "reply": msg.reply, "plan_id": msg.plan_id,
                        "plan": [step_json(st) for st in msg.plan]}
            case m.DialogPrompt():
                return {"type": "prompt", "utterance_id": uid, "kind": msg.kind, "text": msg.text,
                        "expects": msg.expects, "timeout_s": msg.timeout_s}
            case m.SpokenReply():
                return {"type": "reply", "utterance_id": uid, "text": msg.text}
            case m.ReplyAudio():
                rid = m.new_id()
                self.replies[rid] = wav_bytes(np.frombuffer(msg.pcm, np.float32), msg.sample_rate)
                while len(self.replies) > self.replies_kept:
                    self.replies.popitem(last=False)
                return {"type": "reply_audio", "utterance_id": uid, "text": msg.text,
                        "url": f"/api/v1/replies/{rid}"}
            case m.ActionAccepted():
                return {"type": "action", "utterance_id": uid, "action": msg.action, "event": "accepted"
                        if msg.accepted else "refused", "reason": msg.reason}
            case m.ActionResult():
                return {"type": "action", "utterance_id": uid, "action": msg.action, "event": msg.status,
                        "reason": msg.reason}
            case m.PlanResult():
                return {"type": "plan_result", "utterance_id": uid, "status": msg.status, "results": msg.results}
            case m.EStop():
                return {"type": "estop", "reason": msg.reason, "source": msg.source}
            case m.RobotState() if now - self._last_state >= self.state_period:
                self._last_state = now
                return {"type": "robot", **contract.robot_json(msg)}
            case m.WorldState() if now - self._last_world >= 1.0:
                self._last_world = now
                return {"type": "world", "objects": contract.objects_of(msg), "people": contract.people_of(msg),
                        "user": {"x": msg.user.x, "y": msg.user.y, "room": msg.user.room}}
            case m.GeomPoses() if msg.planned_path != self._last_path:
                self._last_path = [list(p) for p in msg.planned_path]
                return {"type": "path", "points": self._last_path}
        return None
