"""What the robot says: reply templates filled with slot values, "did you mean" questions, lists and articles."""
from __future__ import annotations

import re

__all__ = ["fmt", "render", "did_you_mean", "with_article", "or_list", "plan_phrase"]


def fmt(v) -> str:
    if isinstance(v, float):
        return str(int(v)) if v.is_integer() else f"{v:g}"
    return "you" if v == "user" else str(v)


def render(people, tpl: str, slots: dict, resolved: dict | None = None, **extra) -> str:
    """A reply template ("Going to {the_location}.") filled with the slots' values; `people`: the world's people,
    said by name ("Jamie", not "the jamie"); a placeholder without a value says "it"."""
    vals = {k: fmt(v) for k, v in slots.items()}
    for k, v in slots.items():
        vals[f"the_{k}"] = "you" if v == "user" else f"the {fmt(v)}"
        if isinstance(v, str) and v in people:  # a person by name: "Jamie", not "the jamie"
            vals[k] = vals[f"the_{k}"] = v.title()
    color = (resolved or {}).get("color") or slots.get("color")
    if "object" in slots:
        vals["the_object"] = f"the {color + ' ' if color else ''}{slots['object']}"
    vals.setdefault("the_object", "it")
    vals.update(extra)
    try:
        return _ONE_UNIT.sub(r"\1", tpl.format_map(_Missing(vals)))
    except (ValueError, IndexError):
        return tpl


#: "Moving forward 1 meters." -> "1 meter" (a template says its unit in the plural)
_ONE_UNIT = re.compile(r"(?<![\d.])(1 (?:meter|metre|centimeter|centimetre|millimeter|degree|second|minute|hour|"
                       r"ounce|step|time))s\b")


class _Missing(dict):
    def __missing__(self, key):
        return "it"


def did_you_mean(reply: str) -> str:
    """The confirmation question for what would be said on acting: "Okay, going to the kitchen." -> "Did you
    mean: okay, going to the kitchen? Say yes or no." """
    return f"Did you mean: {reply.rstrip('.').lower()}? Say yes or no."


def with_article(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word


def or_list(items: list[str], conj: str) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + f" {conj} " + items[-1]


def plan_phrase(p) -> str:
    """A ParseOutcome's intent and values, said back in "Should I ...?" ("move forward 5")."""
    s = p.intent.replace("_", " ")
    args = " ".join(fmt(v) for v in p.slots.values())
    return f"{s} {args}".strip()

