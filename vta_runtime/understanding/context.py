"""Dialog context: what has been said, for "it", "that", "there" and "the other one"."""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["DialogContext", "Mention"]


@dataclass
class Mention:
    """An object referred to by kind and color (color "" when it has none)."""

    kind: str
    color: str = ""

    @property
    def name(self) -> str:
        return f"{self.color} {self.kind}".strip()


@dataclass
class DialogContext:
    """Dialog history for reference resolution. The parser's world supplies the held and visible objects."""

    last_object: Mention | None = None
    last_place: str | None = None
    history: list[str] = field(default_factory=list)  # recent understood utterances, newest last
    max_history: int = 20
    last_person: str | None = None  # the person named or resolved last ("her", "them" in the next command)

    def remember(self, outcome) -> None:
        """Take the mentions of a parse (any ParseOutcome that understood an intent)."""
        parts = outcome.parts or [outcome]
        for p in parts:
            if not p.intent or p.outcome == "reject":
                continue
            obj = p.slots.get("object") or p.resolved.get("object")  # "what is on the shelf": the book is "it" next
            if isinstance(obj, str) and obj:
                color = p.resolved.get("color", p.slots.get("color", "")) or ""
                self.last_object = Mention(obj, str(color))
            for key in ("location", "source", "target"):
                v = p.slots.get(key)
                if isinstance(v, str) and v and v != "user":
                    self.last_place = v
            # the person given to, guided or found, else the one asked about ("what is Alex doing": "he" next)
            said = (p.slots.get("recipient"), p.slots.get("target") if p.intent in _PERSON_TARGETS else None,
                    p.slots.get("person"))
            who = next((w for w in said if isinstance(w, str) and w and w != "user"), None)
            if who:
                self.last_person = who
        if outcome.text:
            self.history.append(outcome.text)
            del self.history[:-self.max_history]

    def copy(self) -> "DialogContext":
        return DialogContext(self.last_object, self.last_place, list(self.history), self.max_history, self.last_person)


_PERSON_TARGETS = frozenset({"follow", "guide", "find_person"})  # intents whose `target` is a person
