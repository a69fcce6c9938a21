"""Dialog state (pure logic, clock injected): clarifications, confirmations, timeouts, help and failure replies."""
from __future__ import annotations

from dataclasses import dataclass, field

from .context import DialogContext, Mention
from .parser import ParseOutcome, Parser
from .values import BARE_ARTICLES
from .vocabulary import normalize_name

__all__ = ["DialogManager", "DialogSettings", "DialogTurn", "failure_reply", "TIMEOUT_REPLY"]

TIMEOUT_REPLY = "I didn't hear an answer, so I'm not doing it."


@dataclass
class DialogSettings:
    """Dialog behaviour."""

    timeout_s: float = 8.0  # a pending question is dropped after this long without an answer
    failures_before_help: int = 3  # consecutive not-understood utterances before example commands are offered
    help_cooldown_s: float = 60.0  # offer examples at most this often


@dataclass
class DialogTurn:
    """What to do after an utterance or a tick.

    action: 'execute' (run `plan`) | 'ask' (say `reply`, wait for an answer) | 'reject' | 'stop' (e-stop now)
    | 'cancelled' (the pending action is dropped) | 'timeout' | 'none'.
    """

    action: str
    plan: list[dict] = field(default_factory=list)
    reply: str = ""
    parse: ParseOutcome | None = None
    pending: ParseOutcome | None = None


class DialogManager:
    """Holds the pending parse of one robot and merges short answers into it."""

    def __init__(self, parser: Parser, settings: DialogSettings | None = None, context: DialogContext | None = None):
        self.parser, self.settings = parser, settings or DialogSettings()
        self.context = context or DialogContext()
        self.pending: ParseOutcome | None = None
        self.pending_since = 0.0
        # (a "Which one?" asked about an object said alone, the command that asked for that object): while the
        # first is pending, the object it settles on goes to the command ("What should I bring?" "The heaviest
        # object on the table." "Which one: the red cup or the blue cup?" "The red one." -> bring the red cup)
        self._tie_for: tuple[ParseOutcome, ParseOutcome] | None = None
        self.failures = 0
        self.last_help = float("-inf")
        ans = parser.domain.get("answers") or {}
        self._answers = {k: {normalize_name(x) for x in ans.get(k, [])} for k in ("yes", "no", "cancel")}

    # ---- input --------------------------------------------------------------
    def on_utterance(self, text: str, now: float, asr_confidence: float = 1.0,
                     alternatives: list[str] | None = None,
                     rescored: list[tuple[str, float]] | None = None) -> DialogTurn:
        """One utterance (a transcript or typed text) at time `now` (seconds, any monotonic clock); the one
        parse of it (with the ASR's n-best `alternatives` and `rescored` grammar sentences) decides."""
        self._expire(now)
        p = self.parser.parse(text, context=self.context, asr_confidence=asr_confidence,
                              alternatives=alternatives, remember=False, rescored=rescored)
        if p.intent == "stop" and p.outcome in ("act", "confirm"):
            self.pending = None  # "stop" always wins, in any dialog state
            self.failures = 0
            return DialogTurn("stop", p.plan or [{"action": "stop"}], p.reply or "Stopping.", p)
        norm = normalize_name(text if isinstance(text, str) else "").strip(" ,.!?")
        if self.pending is not None:
            if norm in self._answers["no"] or norm in self._answers["cancel"]:
                self.pending = None
                return DialogTurn("cancelled", [], "Okay, I won't.", p)
            if norm in self._answers["yes"]:
                if self.pending.outcome == "confirm":
                    return self._execute(self.pending)
                return self._ask(self.pending, now, repeat=True)
            if p.outcome != "reject" and p.understood and not self._is_fragment(p):
                return self._handle_new(p, now)  # a new full command replaces the pending one
            merged = self._merge(text, now)
            if merged is not None:
                return merged
            if p.outcome == "clarify" and not p.intent and p.slots:
                # an object said alone: the object the pending command asked for ("What should I bring?" "The
                # smallest thing on the shelf."), else the question is about that one now
                deed = self._tie_for[1] if self._tie_for and self._tie_for[0] is self.pending else self.pending
                merged = self._merge(text, now, said=p, into=deed)
                if merged is not None:
                    return merged
                turn = self._handle_new(p, now)
                if deed.intent and "object" in deed.missing and "object" in p.missing and self.pending is p:
                    self._tie_for = (p, deed)  # a tie among the objects that answer it: which one, for the deed
                return turn
            return self._ask(self.pending, now, repeat=True)
        if norm in self._answers["yes"] or norm in self._answers["no"]:
            return DialogTurn("none", [], "", p)
        return self._handle_new(p, now)

    def on_tick(self, now: float) -> DialogTurn:
        """Call periodically; a pending question past its timeout is dropped with a notice."""
        if self.pending is not None and now - self.pending_since > self.settings.timeout_s:
            self.pending = None
            return DialogTurn("timeout", [], TIMEOUT_REPLY)
        return DialogTurn("none")

    def on_action_result(self, action: str, status: str, reason: str = "") -> str | None:
        """A controller result -> a spoken explanation (None when there is nothing to say)."""
        return failure_reply(self.parser.domain, action, status, reason)

    # ---- internals ----------------------------------------------------------
    def _expire(self, now: float) -> None:
        if self.pending is not None and now - self.pending_since > self.settings.timeout_s:
            self.pending = None

    @staticmethod
    def _is_fragment(p: ParseOutcome) -> bool:
        # "the red one" parsed on its own is not a new command
        return p.outcome == "clarify" and not p.slots and p.intent in ("", None)

    def _handle_new(self, p: ParseOutcome, now: float) -> DialogTurn:
        if p.outcome == "act":
            return self._execute(p)
        if p.outcome in ("clarify", "confirm"):
            self.failures = 0
            return self._ask(p, now)
        self.pending = None
        self.failures += 1
        reply = p.reply
        if self.failures >= self.settings.failures_before_help:
            if now - self.last_help >= self.settings.help_cooldown_s:
                self.last_help = now
                self.failures = 0
                reply = "I'm having trouble understanding. " + self.parser.examples_reply(5)
        elif now - self.last_help < self.settings.help_cooldown_s:
            reply = reply.split(" You can say")[0]  # no nagging during the cooldown
        return DialogTurn("reject", [], reply, p)

    def _execute(self, p: ParseOutcome) -> DialogTurn:
        self.pending = None
        self.failures = 0
        self.context.remember(p)
        reply = p.act_reply if p.outcome == "confirm" and p.act_reply else p.reply
        return DialogTurn("execute", list(p.plan), reply, p)

    def _ask(self, p: ParseOutcome, now: float, repeat: bool = False) -> DialogTurn:
        self.pending, self.pending_since = p, now
        if not p.intent and isinstance(p.slots.get("object"), str) and p.slots["object"]:
            # "What should I do with the blue book?": in the answer ("bring it to me") "it" is that book
            self.context.last_object = Mention(p.slots["object"], str(p.slots.get("color", "") or ""))
        reply = p.reply if not repeat else (p.reply if p.outcome == "clarify" else "Please say yes or no.")
        return DialogTurn("ask", [], reply, p, p)

    def _merge(self, text: str, now: float, said: ParseOutcome | None = None,
               into: ParseOutcome | None = None) -> DialogTurn | None:
        """Fill the pending parse's missing slot from a short answer ("the blue one", "kitchen", "two meters"), or
        its missing object from an object said alone (`said`, already found in the world)."""
        pend = into or self.pending
        part, idx = pend, None
        if pend.parts:
            idx = next((k for k, q in enumerate(pend.parts) if q.outcome == "clarify"), None)
            if idx is None:
                return None
            part = pend.parts[idx]
        if part.outcome == "clarify" and not part.intent and part.choices and not pend.parts:
            # "Which one: the red cup or the blue cup?" about an object said alone: "the red one" picks the red cup,
            # and the question becomes what to do with it
            hits = named_choices(text, part.choices)
            if len(hits) != 1:
                return None
            picked = self.parser.parse(f"the {hits[0]}", context=self.context, remember=False)
            if self._tie_for is not None and self._tie_for[0] is pend:
                done = self._merge(text, now, said=picked, into=self._tie_for[1])
                if done is not None:
                    return done
            return self._handle_new(picked, now)
        if part.outcome != "clarify" or not part.missing or not part.intent:
            return None
        intent = self.parser.domain.intents[part.intent]
        if said is None and not pend.parts and not any(m in intent.slots for m in part.missing):
            return self._said_again(text, part, now)
        if said is not None:
            obj = said.slots.get("object")
            values = {k: said.slots[k] for k in ("object", "color") if said.slots.get(k) and k in intent.slots} \
                if obj and "object" in part.missing and "object" in intent.slots else {}
        else:
            values = self._chosen(text, intent, part) or self.parser.fill_slots(text, intent, part.missing)
        if not values:
            return None
        slots = {k: v for k, v in part.slots.items() if k not in part.missing or k in values}
        slots.update(values)
        new = self.parser.complete(part.intent, slots, self.context, confidence=min(1.0, part.quality or 1.0))
        new.text = f"{part.text} ({text})"
        if idx is not None:
            parts = list(pend.parts)
            parts[idx] = new
            new = self.parser._combine(pend.text, parts)
        return self._handle_new(new, now) if new.outcome != "reject" else self._reject_merge(new)

    def _chosen(self, text: str, intent, part: ParseOutcome) -> dict:
        """The one of the choices asked about that the answer names part of: "the kitchen one" for "Which table:
        the coffee table or the kitchen table?" (the kitchen table, not the kitchen)."""
        slot = part.missing[0] if len(part.missing) == 1 else ""
        if not part.choices or slot not in intent.slots or \
                not set(part.choices) <= set(self.parser.vocab.canonical.get(intent.slots[slot].type, [])):
            return {}
        hits = named_choices(text, part.choices)
        return {slot: hits[0]} if len(hits) == 1 else {}

    def _said_again(self, text: str, part: ParseOutcome, now: float) -> DialogTurn | None:
        """The answer to a question about something no slot of the intent holds ("what is on the table": "Which
        table: the coffee table or the kitchen table?" "The kitchen one."): the command again, with the one of the
        choices the answer names in the place of the word it shares with it ("what is on the kitchen table")."""
        hits = [str(c) for c in named_choices(text, part.choices)]
        if len(hits) != 1:
            return None
        words = norm_words(part.text)
        at = next((k for k, w in enumerate(words) if w in hits[0].split()), None)
        if at is None or hits[0] in " ".join(words):
            return None
        again = " ".join(words[:at] + [hits[0]] + words[at + 1:])
        new = self.parser.parse(again, context=self.context, remember=False)
        new.text = f"{part.text} ({text})"
        return self._handle_new(new, now) if new.outcome != "reject" else self._reject_merge(new)

    def _reject_merge(self, p: ParseOutcome) -> DialogTurn:
        self.pending = None
        return DialogTurn("reject", [], p.reply, p)


def named_choices(text: str, choices: list) -> list:
    """The choices asked about that an answer names part of ("the red one": the red cup; "the kitchen one": the
    kitchen table)."""
    said = set(norm_words(text)) - BARE_ARTICLES - {"one", "this", "that"}
    return [c for c in choices if said and said <= set(str(c).split())]


def norm_words(text: str) -> list[str]:
    return normalize_name(text if isinstance(text, str) else "").replace(",", " ").replace(".", " ").split()


def failure_reply(domain, action: str, status: str, reason: str = "") -> str | None:
    """A controller result -> a spoken explanation from the domain's failure replies (None: nothing to say)."""
    if status in ("succeeded", "cancelled"):
        return None
    reason = (reason or status or "something went wrong").strip().rstrip(".")
    low = reason.lower()
    what = {"navigate": "get there", "pick": "pick it up", "place": "put it down", "give": "hand it over",
            "move": "move", "turn": "turn", "find": "find it", "follow": "follow", "look_at": "look there",
            "gesture": "do that gesture", "bring": "bring it"}.get(action, f"do '{action}'")
    for f in domain.get("failures") or []:
        if not f["match"] or any(m in low for m in f["match"]):
            msg = f["reply"].replace("{action}", what).replace("{reason}", reason)
            alt = f.get("alternative") or ""
            return f"{msg} {alt}".strip()
    return f"I couldn't {what}: {reason}."
