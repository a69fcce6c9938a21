"""Intent + slots -> plan steps for the template grammar's commands (tasks.py plans its own deeds)."""
from __future__ import annotations

from .domain import Intent

__all__ = ["plan_steps"]


def plan_steps(world, it: Intent, slots: dict, obj, held: str) -> list[dict]:
    """The plan of a template command: its intent's steps with the slot values, driven by the domain (an intent
    that `expand`s to fetch goes, picks and hands over; place picks first what is not in the hand)."""
    a = it.name
    if a in ("stop", "pause", "resume", "return_home", "status"):
        return [{"action": a}]
    if it.expand == "fetch":
        rec = slots.get("recipient", "user")
        color = slots.get("color", "") or (obj.color if obj else "")
        held_obj = world.objects.get(held) if held else None
        steps = []
        if not (held_obj and obj and held_obj.name == obj.name):
            src = slots.get("source") or (world.where(obj) if obj else "")
            if src:
                steps.append({"action": "navigate", "location": src})
            steps.append({"action": "pick", "object": slots["object"], "color": color})
        steps += [{"action": "navigate", "location": rec}, {"action": "give", "recipient": rec}]
        return steps
    if a == "pick":
        return [{"action": "pick", "object": slots["object"], "color": slots.get("color", "") or (obj.color if obj else "")}]
    if a == "place":
        steps = []
        if "object" in slots and obj is not None and obj.name != held:
            steps += [{"action": "navigate", "location": world.where(obj)},
                      {"action": "pick", "object": slots["object"], "color": slots.get("color", "") or obj.color}]
        return steps + [{"action": "place", "target": slots["target"]}]
    if a == "find":
        return [{"action": "find", "object": slots["object"], "color": slots.get("color", "")}]
    args = {k: v for k, v in slots.items() if k in it.slots}
    return [{"action": a, **args}]
