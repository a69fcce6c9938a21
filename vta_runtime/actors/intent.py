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
from vta_runtime.actor import Actor, SeenIds
from vta_runtime.messages.actions import ACTIONS, ActionLimits, DomainStep, check_action, plan_step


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


_CLAUSE_END = ",.;:?!"
_LONG_ECHO_WORDS = 6
_ECHO_WORD_SIMILARITY = 60.0  # rapidfuzz ratio of two words: 'cap'/'cup' 67, 'go'/'going' 57


class Reply(msgspec.Struct, frozen=True):
    """Something the robot said, as its echo would be heard: its words and where its clauses begin and end."""

    text: str
    words: tuple[str, ...]
    bounds: frozenset[int]  # word indices where a clause begins or ends (the reply's start and end included)

    @classmethod
    def of(cls, said: str) -> "Reply":
        words: list[str] = []
        bounds = {0}
        clause = []
        for c in said.lower() + ".":
            if c in _CLAUSE_END:
                words += _norm("".join(clause)).split()
                bounds.add(len(words))
                clause = []
            else:
                clause.append(c)
        return cls(" ".join(words), tuple(words), frozenset(bounds))


def _words_heard_in(heard: list[str], said: list[str]) -> bool:
    """Every heard word sounds like a word of what was said (a long echo may have one misheard word more)."""
    from rapidfuzz import fuzz

    missing = sum(1 for h in heard if max(fuzz.ratio(h, w) for w in said) < _ECHO_WORD_SIMILARITY)
    return missing <= (1 if len(heard) >= _LONG_ECHO_WORDS else 0)


def is_echo(heard: str, reply: Reply, similarity: float = 80.0) -> bool:
    """Whether a transcript is the robot's reply, or a stretch of it, heard back through the microphone.

    The whole reply, or a stretch of its words from a clause boundary to a clause boundary (the endpointer cuts a
    played reply at its pauses, which fall between its clauses), or of at least six words anywhere: similar as
    text, and each heard word like one of the stretch's (numbers compared as words). So a command that merely
    occurs inside a longer reply ("go to the kitchen" in "I am idle in the kitchen", "the red cup" in "Which one:
    the red cup or the blue cup?") or differs from it by a word ("go to the kitchen" after "Going to the kitchen.")
    is not its echo.
    """
    from rapidfuzz import fuzz

    from vta_runtime.understanding.numbers import digits_as_words

    h = _norm(digits_as_words(_norm(heard)))
    if not h or not reply.words:
        return False
    hw = h.split()
    w = [x for word in reply.words for x in (digits_as_words(word).split() if word.isdigit() else [word])] \
        if any(x.isdigit() for x in reply.words) else list(reply.words)
    bounds = reply.bounds if len(w) == len(reply.words) else frozenset({0, len(w)})
    n = len(hw)
    for size in (n, n - 1, n + 1):
        if not 1 <= size <= len(w):
            continue
        for start in range(len(w) - size + 1):
            end = start + size
            if size < len(w) and not ((start in bounds and end in bounds) or (n >= _LONG_ECHO_WORDS
                                                                                and size >= _LONG_ECHO_WORDS)):
                continue
            span = w[start:end]
            if fuzz.ratio(h, " ".join(span)) >= similarity and _words_heard_in(hw, span):
                return True
    return False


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
        self._said: list[tuple[Reply, float]] = []  # (a reply, monotonic deadline of its echo)
        self._parsed = SeenIds()  # utterance ids already parsed

    def already_parsed(self, uid: str) -> bool:
        """True for a second final of one utterance: a VAD re-sends what a vanished ASR may have answered
        already, and one command must never run twice ("turn left" turning twice)."""
        return bool(uid) and self._parsed.seen_before(uid)

    def own_voice(self, text: str) -> bool:
        """True when a transcript is the robot's own recent reply, heard back (`is_echo`)."""
        now = time.monotonic()
        self._said = [(r, until) for r, until in self._said if until >= now]
        return any(is_echo(text, r, self.settings.own_voice_similarity) for r, _ in self._said)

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
                self._said.append((Reply.of(msg.text), time.monotonic() + self.settings.own_voice_window_s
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
        plan = [plan_step(s["action"], s) for s in (turn.plan if turn.action in ("execute", "stop") else j["plan"])]
        for s in plan:  # a step the parser planned for one of the body's actions but that does not fit it
            if isinstance(s, DomainStep) and s.name in ACTIONS:
                self.log.warning("planned step does not fit the action contract (the controller will refuse it): %s",
                                 check_action(s, ActionLimits()))
        self.publish(keys.PARSE, m.ParseResult(
            text=text, outcome=j["outcome"], intent=j["intent"] or "", slots=dict(j["slots"]), plan=plan,
            confidence=float(j["confidence"]), reply=j["reply"] or "", missing=list(getattr(p, "missing", []) or []),
            parse_ms=ms, t_speech_end_mono=t_ref, utterance_id=uid, action=turn.action, say=turn.reply or ""))
