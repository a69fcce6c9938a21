"""Messages of schema 1, read into today's form: what older recordings hold (pure data: stdlib + msgspec only).

Schema 1 carried a plan step as `{"action": name, "args": {...}}` (in plans, parse results and dialog turns) and a
goal as `action` + `args`; schema 2 carries the typed action itself. `upgrade` rewrites a message decoded as plain
msgpack: each step through `as_action` (so its values keep their meaning: a recorded `{"distance": 5}` is a
5 m move), a step no typed action fits as a DomainStep, as it was.
"""
from __future__ import annotations

from typing import Any

import msgspec

from vta_runtime.messages.actions import plan_step
from vta_runtime.messages.core import SCHEMA_VERSION

__all__ = ["upgrade"]

#: message type -> its field that holds plan steps
STEP_FIELDS = {"plan": "steps", "parse_result": "plan", "dialog_turn": "plan"}


def _step(old: Any) -> Any:
    if not isinstance(old, dict) or "args" not in old or not isinstance(old.get("action"), str):
        return old  # not a schema-1 step: left for the decoder to judge
    args = old["args"] if isinstance(old["args"], dict) else {}
    return msgspec.to_builtins(plan_step(old["action"], args))


def upgrade(obj: Any) -> Any | None:
    """The schema-2 form of a schema-1 message decoded as plain msgpack, or None if it is no such message
    (a newer one, or not a message at all)."""
    if not isinstance(obj, dict) or not isinstance(obj.get("schema_version", 1), int) \
            or obj.get("schema_version", 1) >= 2:
        return None
    kind, out = obj.get("type"), dict(obj)
    field = STEP_FIELDS.get(kind)
    if field is not None and isinstance(out.get(field), list):
        out[field] = [_step(s) for s in out[field]]
    elif kind == "action_goal" and "step" not in out:
        args = out.pop("args", None)
        out["step"] = _step({"action": out.pop("action", ""), "args": args if isinstance(args, dict) else {}})
    else:
        return None
    out["schema_version"] = SCHEMA_VERSION
    return out
