"""Passing a message on: "tell Alex that dinner is ready" is going to Alex and saying it there; "ask Alex to come
to the kitchen" is going and asking. The message is the speaker's own words, quoted."""
from __future__ import annotations

import re

from .steps import TaskResult
from .vocabulary import WorldView, normalize_name

__all__ = ["read_relay"]

_RELAY = re.compile(r"^\s*(?:please\s+|can you\s+|could you\s+)?"
                    r"(?:(?:go to|find|meet|look for)\s+(?P<first>[a-z][\w'-]*)\s*,?\s+and\s+)?"
                    r"(?P<verb>tell|let|ask|remind)\s+(?P<who>[a-z][\w'-]*)"
                    r"(?:\s+know)?\s+(?:(?P<how>that|to)\s+)?(?P<what>.+?)\s*[.!?]*\s*$", re.I)
_PRONOUNS = frozenset({"him", "her", "them"})
#: who a message is never passed to: the speaker, the robot, or someone only a pronoun names
_NOT_SOMEONE = frozenset({"me", "us", "you", "yourself", "myself", "him", "her", "them", "it", "everyone",
                          "everybody", "someone", "somebody"})
_ROBOT_SAYS = {"you": "me", "your": "my", "yours": "mine", "yourself": "myself"}


def read_relay(text: str, world: WorldView, loose: bool = False,
               stop_words: list[list[str]] = ()) -> TaskResult | None:
    """The message and its listener, or None when `text` is no message for someone else. `loose`: also without
    "that" ("find Alex and tell him dinner is ready"): only for words nothing else understood ("tell him the
    time" is the time, not a message). `stop_words`: the domain's, as word lists ("emergency stop")."""
    m = _RELAY.match(text if isinstance(text, str) else "")
    if m is None:
        return None
    said_to = m["who"]
    if said_to.lower() in _PRONOUNS and m["first"]:
        said_to = m["first"]  # "find Alex and tell him ...": Alex
    if said_to.lower() in _NOT_SOMEONE or (m["first"] and said_to != m["first"]
                                           and normalize_name(m["first"]) != normalize_name(said_to)):
        return None
    verb, how, what = m["verb"].lower(), (m["how"] or "").lower(), m["what"].strip(" ,")
    if not how and not loose:
        return None
    how = how or "that"
    if (verb == "let" and how != "that") or (verb == "ask" and how != "to") or not what:
        return None
    who = normalize_name(said_to)
    slots = {"about": "message", "recipient": who}
    if who not in world.people:
        if not said_to[0].isupper():
            return None  # "tell the person pointing left to follow you": a description, for the task parser
        known = ", ".join(p.title() for p in sorted(world.people)) or "nobody yet"
        return TaskResult("reject", "tell", slots, grounded=True,
                          reply=f"I don't know anyone called {said_to}. I know: {known}.")
    name = who.title()
    if how == "that":
        said = f"{name}, a message for you: {what[0].upper()}{what[1:]}."
    else:  # "tell Alex to follow you": the robot, speaking, says "me"
        said = f"{name}, please {re.sub(r'[a-z]+', lambda w: _ROBOT_SAYS.get(w[0], w[0]), what)}."
    # a stop word in it ("tell Alex to stop") may have stopped the robot already: it asks before it moves again
    words = re.findall(r"[a-z']+", what.lower())
    stops = any(words[k:k + len(w)] == list(w) for w in stop_words for k in range(len(words)))
    outcome = "confirm" if stops else "act"
    reply = f"Going to {name} with your message."
    return TaskResult(outcome, "tell", slots, [{"action": "navigate", "location": who}, {"action": "say", "text": said}],
                      reply=reply if outcome == "act" else f"Take your message to {name}? Say yes or no.",
                      act_reply=reply, phrase=f"take your message to {name}")
