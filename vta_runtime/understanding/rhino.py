"""Import a Picovoice Rhino context (YAML) into a vta domain file."""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from .domain import DomainError, load_domain

__all__ = ["import_rhino", "convert_rhino"]

RHINO_ENDPOINT_MS = 1000.0  # Rhino's default endpoint_duration_sec (its documentation: within 0.5..5 s)
_SLOT = re.compile(r"\$([A-Za-z_][A-Za-z0-9_.]*):([A-Za-z_][A-Za-z0-9_]*)")


def _ident(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def convert_rhino(ctx: dict, name: str = "imported") -> dict:
    """A Rhino context mapping -> a domain mapping (same intents, slot types and expressions)."""
    if not isinstance(ctx, dict) or not isinstance(ctx.get("context"), dict):
        raise ValueError("not a Rhino context: expected a top-level 'context:' mapping")
    c = ctx["context"]
    expressions = c.get("expressions") or {}
    slots_in = c.get("slots") or {}
    if not isinstance(expressions, dict) or not expressions:
        raise ValueError("Rhino context has no 'expressions'")
    slot_types = {}
    for tname, values in slots_in.items():
        if isinstance(values, dict):  # newer exports: {value: [synonyms]}
            vals = {str(k): [str(x) for x in (v or [])] for k, v in values.items()}
        else:
            vals = {str(v): [] for v in (values or [])}
        slot_types[_ident(tname)] = {"values": vals}
    intents = {}
    for iname, templates in expressions.items():
        slots, out = {}, []
        for t in templates or []:
            t = str(t)

            def sub(m):
                tname, sname = _ident(m.group(1)), _ident(m.group(2))
                if tname not in slot_types:
                    # Rhino built-ins (pv.TwoDigitInteger, ...) become numbers
                    slot_types.setdefault(tname, {"number": "length", "unit": "unit"} if m.group(1).startswith("pv.")
                                          else {"free": True})
                slots[sname] = {"type": tname}
                return f"${tname}:{sname}"
            out.append(_SLOT.sub(sub, t))
        intents[_ident(iname)] = {"expressions": out, "slots": slots}
    dom = {"name": _ident(name), "version": 1, "description": "Imported from a Picovoice Rhino context.",
           # Rhino ends a command after its endpoint duration of silence (1.0 s by default): a whole command that
           # another slot may follow waits as long ("a mocha" ... "with soy milk")
           "turn_end": {"continue_ms": RHINO_ENDPOINT_MS},
           "slot_types": slot_types or {"text": {"free": True}}, "intents": intents}
    if any(t.get("number") for t in slot_types.values()):
        dom["units"] = {"unit": {"words": ["unit", "units"], "dimension": "length", "scale": 1.0}}
    return dom


def import_rhino(src_path: str | Path, dst_path: str | Path) -> Path:
    """Convert a Rhino context file into our format, write it, and check that it loads. Returns dst_path."""
    src, dst = Path(src_path), Path(dst_path)
    try:
        ctx = yaml.safe_load(src.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise DomainError(str(src), None, f"cannot read: {e}") from e
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise DomainError(str(src), mark.line + 1 if mark else None, f"YAML syntax: {getattr(e, 'problem', e)}") from e
    try:
        dom = convert_rhino(ctx, src.stem)
    except ValueError as e:
        raise DomainError(str(src), 1, str(e)) from e
    dst.write_text(yaml.safe_dump(dom, sort_keys=False, allow_unicode=True), encoding="utf-8")
    load_domain(dst)  # the result must be a valid domain
    return dst
