"""What the parser decided about one utterance (ParseOutcome, the `vta parse --json` contract), the four outcomes in
the order a better reading beats a worse one, and a grammar match before it is decided."""
from __future__ import annotations

from dataclasses import dataclass, field

from .domain import Intent
from .template import Template

__all__ = ["OUTCOMES", "RANK", "ParseOutcome", "Match"]

OUTCOMES = ("act", "confirm", "clarify", "reject")
RANK = {"act": 0, "confirm": 1, "clarify": 2, "reject": 3}  # lower is better: acting beats asking beats refusing


@dataclass
class ParseOutcome:
    """What was understood and decided. `to_json()` is the `vta parse --json` contract."""

    text: str
    outcome: str = "reject"
    intent: str = ""
    slots: dict = field(default_factory=dict)
    plan: list[dict] = field(default_factory=list)
    confidence: float = 0.0
    reply: str = ""
    missing: list[str] = field(default_factory=list)
    parts: list["ParseOutcome"] = field(default_factory=list)  # one per clause of a multi-step utterance
    resolved: dict = field(default_factory=dict)  # slot values filled from context/world (e.g. color)
    quality: float = 0.0  # match quality before the ASR confidence is folded in
    parse_ms: float = 0.0
    unknown: dict = field(default_factory=dict)  # slot -> the unknown value heard
    understood: bool = False  # an intent was recognized (even if the decision is clarify/reject)
    choices: list = field(default_factory=list)
    act_reply: str = ""  # what to say when a confirmed command is executed
    note: str = ""  # why it asks first, said before the question ("I don't see an apple in the kitchen. ...")

    def to_json(self) -> dict:
        return {"outcome": self.outcome, "intent": self.intent or None, "slots": dict(self.slots),
                "plan": [dict(s) for s in self.plan], "confidence": round(float(self.confidence), 4),
                "reply": self.reply}



@dataclass
class Match:
    """An expression of the grammar matched: its intent, slot values and how well (1.0 exact)."""

    intent: Intent
    slots: dict  # name -> Entity | float | str (free text)
    quality: float
    unknown: dict = field(default_factory=dict)
    template: Template | None = None

