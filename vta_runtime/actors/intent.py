"""Intent actor: the one decision per utterance. Each transcript or typed command is parsed once, with the ASR's
n-best and rescored sentences, in its dialog (understanding.DialogManager: a short answer fills the pending
question, "yes" confirms it), against the active domain and the names the world publishes; the ParseResult says
what was understood and what the dialog does with it now, and the recovery actor carries that out. A "stop" is
also sent to the e-stop key right here."""
from __future__ import annotations

import asyncio
import time
from typing import Any

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor


class IntentSettings(msgspec.Struct, kw_only=True):
    """Intent settings.

    domain: domain name (shipped) or path to a domain YAML file (default "home_robot").
    own_voice_similarity: a transcript at least this similar (0-100, rapidfuzz) to something the robot
        itself said recently is its own voice heard back through the microphone, never a command
        (default 80).
    own_voice_window_s: how long after a reply its echo is expected (default 4 s plus the reply's length).
    (How long a question waits for its answer is the recovery actor's answer_timeout_s: its timeout turn drops
    the pending question here too.)
    """

    domain: str = "home_robot"
    own_voice_similarity: float = 80.0
    own_voice_window_s: float = 4.0


_PENDING_BOUND_S = 3600.0


def _norm(text: str) -> str:
    return " ".join("".join(c if c.isalnum() else " " for c in text.lower()).split())


class IntentActor(Actor):
    """Understands what was said."""

    name = "intent"
    settings_type = IntentSettings
    subscribes = (keys.TRANSCRIPT, keys.TEXT, keys.WORLD, keys.REPLY, keys.TURN, keys.ESTOP)
    publishes = (keys.PARSE, keys.ESTOP)

    async def setup(self) -> None:
        from vta_runtime.understanding import DialogManager, DialogSettings, Parser, load_domain

        self.parser = Parser(await asyncio.to_thread(load_domain, self.settings.domain))
        # the recovery actor times questions out (its timeout turn reaches us); this bound only frees memory
        self.dm = DialogManager(self.parser, DialogSettings(timeout_s=_PENDING_BOUND_S))
        self._pending_uid = ""  # the utterance whose question is pending
        self._said: list[tuple[str, float]] = []  # (normalized reply, monotonic deadline of its echo)
        self._parsed: dict[str, None] = {}  # utterance ids already parsed (insertion-ordered, bounded)

    def already_parsed(self, uid: str) -> bool:
        """True for a second final of one utterance: a VAD re-sends what a vanished ASR may have answered
        already, and one command must never run twice ("turn left" turning twice)."""
        if not uid:
            return False
        if uid in self._parsed:
            return True
        self._parsed[uid] = None
        while len(self._parsed) > 1024:
            self._parsed.pop(next(iter(self._parsed)))
        return False

    def own_voice(self, text: str) -> bool:
        """True when a transcript is the robot's own recent reply, heard back."""
        from rapidfuzz import fuzz

        now = time.monotonic()
        self._said = [(s, until) for s, until in self._said if until >= now]
        heard = _norm(text)
        if not heard:
            return False
        for said, _ in self._said:
            # partial_ratio: the echo may be cut by the endpointer, or be part of a longer reply
            short, long_ = sorted((heard, said), key=len)
            if fuzz.ratio(heard, said) >= self.settings.own_voice_similarity or (
                    len(short) >= 6 and fuzz.partial_ratio(short, long_) >= self.settings.own_voice_similarity + 10):
                return True
        return False

    async def handle_urgent(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.EStop):
            self.dm.pending = None  # a stop from anywhere (the spotter, another actor) also drops a pending question

    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.WorldState():
                self.parser.update_world(msg)
            case m.DialogTurn(action="timeout"):
                if self.dm.pending is not None:
                    self.dm.pending = None  # the question went unanswered: an answer now starts afresh
            case m.SpokenReply():
                self._said.append((_norm(msg.text), time.monotonic() + self.settings.own_voice_window_s
                                   + 0.08 * len(msg.text)))
            case m.Transcript(partial=False) | m.TextCommand() if self.already_parsed(msg.utterance_id):
                self.counters["duplicates"] += 1
                self.log.info("utterance %s was parsed already: its second final is dropped", msg.utterance_id)
            case m.Transcript(partial=False) if self.own_voice(msg.text):
                self.counters["own_voice"] += 1
                self.log.info("ignored the robot's own voice: %r", msg.text)
                self.publish(keys.PARSE, m.ParseResult(text=msg.text, outcome="reject", ignored="own voice",
                                                       t_speech_end_mono=msg.t_speech_end_mono,
                                                       utterance_id=msg.utterance_id))
            case m.Transcript(partial=False):
                self._parse(msg.text, msg.utterance_id, msg.confidence, list(msg.alternatives), msg.t_speech_end_mono,
                            list(zip(msg.rescored, msg.rescored_margins)))
            case m.TextCommand():
                self._parse(msg.text, msg.utterance_id, 1.0, [], msg.t_mono)

    def _parse(self, text: str, uid: str, conf: float, alts: list[str], t_ref: float,
               rescored: list[tuple[str, float]] | None = None) -> None:
        limit = self.parser.settings.max_chars
        if len(text) > limit:  # refused here, and only its start travels on: nothing re-publishes it whole
            text = text[:limit + 1] + "…"
        t0 = time.perf_counter()
        turn = self.dm.on_utterance(text, time.monotonic(), asr_confidence=conf, alternatives=alts, rescored=rescored)
        ms = (time.perf_counter() - t0) * 1000.0
        p = turn.parse
        if turn.action == "stop":
            self.estop("stop command", uid, t_ref)
        j = p.to_json() if p is not None else {"outcome": "reject", "intent": None, "slots": {}, "plan": [],
                                                "confidence": 0.0, "reply": ""}
        # the plan that runs now (execute), else the one the parse proposes (a confirmation's)
        plan = turn.plan if turn.action in ("execute", "stop") else j["plan"]
        self.publish(keys.PARSE, m.ParseResult(
            text=text, outcome=j["outcome"], intent=j["intent"] or "", slots=dict(j["slots"]),
            plan=[m.PlanStep(action=s["action"], args={k: v for k, v in s.items() if k != "action"}) for s in plan],
            confidence=float(j["confidence"]), reply=j["reply"] or "", missing=list(getattr(p, "missing", []) or []),
            parse_ms=ms, t_speech_end_mono=t_ref, utterance_id=uid, action=turn.action, say=turn.reply or ""))
