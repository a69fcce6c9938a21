"""Domain files: load, validate (JSON Schema + references) and compile a YAML command grammar."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import yaml

from .template import Template, TemplateError, parse_template

__all__ = ["DomainError", "Domain", "Intent", "SlotSpec", "SlotType", "load_domain", "domain_path", "DOMAINS"]

DOMAINS = ("home_robot",)


class DomainError(ValueError):
    """A malformed domain file; the message names the file, the line and the problem."""

    user_error = True  # the user can fix it from the message: `vta` prints it without a traceback

    def __init__(self, path: str, line: int | None, problem: str):
        self.path, self.line, self.problem = path, line, problem
        super().__init__(f"{path}:{line if line else '?'}: {problem}")


@dataclass
class SlotType:
    """What a slot can hold: world names, listed values with synonyms, a number with a unit, or free text."""

    name: str
    world: list[str] = field(default_factory=list)
    values: dict[str, list[str]] = field(default_factory=dict)
    pronouns: list[str] = field(default_factory=list)
    number: str | None = None  # "length" | "angle"
    unit: str = ""
    min: float | None = None
    max: float | None = None
    hard_max: float | None = None
    free: bool = False


@dataclass
class SlotSpec:
    """A slot of an intent."""

    name: str
    type: str
    required: bool = False
    default: object = None


@dataclass
class Intent:
    """An intent: its slots, expressions, risk class and reply templates."""

    name: str
    slots: dict[str, SlotSpec]
    templates: list[Template]
    risk: str = "low"
    expand: str | None = None
    replies: dict = field(default_factory=dict)


@dataclass
class Domain:
    """A compiled domain. Build it with `load_domain`."""

    name: str
    path: str
    intents: dict[str, Intent]
    slot_types: dict[str, SlotType]
    raw: dict

    def get(self, key: str, default=None):
        return self.raw.get(key, default)

    @property
    def examples(self) -> list[str]:
        return list(self.raw.get("examples") or [])


#: the domain format's JSON Schema: shipped in the package, so an installed copy validates too
#: (`vta schemas --write` copies it to schemas/ for readers of the repository)
SCHEMA_FILE = "domain.schema.json"


def domain_schema() -> dict:
    """The JSON Schema every domain file is validated against."""
    return json.loads((resources.files(__package__) / SCHEMA_FILE).read_text(encoding="utf-8"))


def domain_path(name_or_path: str | Path) -> Path:
    """A shipped domain's file by name ("home_robot"), or the path given."""
    s = str(name_or_path)
    if s in DOMAINS:
        return Path(str(resources.files(__package__) / "domains" / f"{s}.yaml"))
    return Path(s)


def _line_map(node, path=(), out=None) -> dict:
    """(key path) -> 1-based line, from the YAML node tree."""
    out = {} if out is None else out
    out[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            key = k.value
            out[path + (key,)] = k.start_mark.line + 1
            _line_map(v, path + (key,), out)
            out[path + (key,)] = k.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            _line_map(v, path + (i,), out)
    return out


def _line(lines: dict, path) -> int | None:
    path = tuple(path)
    while path and path not in lines:
        path = path[:-1]
    return lines.get(path)


def load_domain(name_or_path: str | Path = "home_robot") -> Domain:
    """Load and compile a domain by shipped name or path; malformed -> DomainError(file, line, problem)."""
    path = domain_path(name_or_path)
    spath = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise DomainError(spath, None, f"cannot read the domain file: {e}") from e
    try:
        # YAML aliases are refused: a domain needs none, and nested aliases ("billion laughs")
        # expand exponentially in everything that walks the loaded tree
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent):
                raise DomainError(spath, event.start_mark.line + 1,
                                  f"YAML aliases (*{event.anchor}) are not allowed in domain files")
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        problem = getattr(e, "problem", None) or str(e)
        raise DomainError(spath, mark.line + 1 if mark else None, f"YAML syntax: {problem}") from e
    if not isinstance(raw, dict):
        raise DomainError(spath, 1, "a domain file must be a mapping with name, slot_types and intents")
    lines = _line_map(node)
    import jsonschema  # imported here: only loading needs it

    errors = sorted(jsonschema.Draft202012Validator(domain_schema()).iter_errors(raw),
                    key=lambda e: list(map(str, e.path)))
    if errors:
        e = errors[0]
        path = list(e.path)
        if e.validator == "additionalProperties" and isinstance(e.instance, dict):
            extra = [k for k in e.instance if k not in (e.schema.get("properties") or {})]
            if extra:  # point at the unexpected key itself
                path.append(extra[0])
        where = "/".join(map(str, e.path)) or "(top level)"
        raise DomainError(spath, _line(lines, path), f"at {where}: {e.message}")
    return _compile(raw, spath, lines)


def _compile(raw: dict, spath: str, lines: dict) -> Domain:
    types: dict[str, SlotType] = {}
    for tname, t in raw["slot_types"].items():
        values = {str(k): [str(x) for x in (v or [])] for k, v in (t.get("values") or {}).items()}
        types[tname] = SlotType(tname, list(t.get("world") or []), values, list(t.get("pronouns") or []),
                                t.get("number"), t.get("unit", ""), t.get("min"), t.get("max"), t.get("hard_max"),
                                bool(t.get("free", False)))
        if types[tname].number and types[tname].unit and types[tname].unit not in (raw.get("units") or {}):
            raise DomainError(spath, _line(lines, ("slot_types", tname, "unit")),
                              f"slot type {tname!r}: unknown unit {types[tname].unit!r}")
    risks = raw.get("risk_classes") or {"low": {}}
    intents: dict[str, Intent] = {}
    for iname, it in raw["intents"].items():
        slots = {}
        for sname, s in (it.get("slots") or {}).items():
            if s["type"] not in types:
                raise DomainError(spath, _line(lines, ("intents", iname, "slots", sname)),
                                  f"intent {iname!r} slot {sname!r}: unknown slot type {s['type']!r}")
            slots[sname] = SlotSpec(sname, s["type"], bool(s.get("required", False)), s.get("default"))
        risk = it.get("risk", "low")
        if risk not in risks:
            raise DomainError(spath, _line(lines, ("intents", iname, "risk")),
                              f"intent {iname!r}: unknown risk class {risk!r} (known: {', '.join(risks)})")
        templates = []
        for k, e in enumerate(it["expressions"]):
            text, fixed = (e, {}) if isinstance(e, str) else (e["text"], e.get("set") or {})
            where = _line(lines, ("intents", iname, "expressions", k))
            try:
                tpl = parse_template(text, fixed)
            except TemplateError as err:
                raise DomainError(spath, where, f"intent {iname!r}: {err}") from err
            for ref in tpl.slots:
                if ref.name not in slots:
                    raise DomainError(spath, where, f"intent {iname!r}: expression uses slot {ref.name!r} "
                                                    f"that the intent does not declare")
                if slots[ref.name].type != ref.type and ref.type in types:
                    pass  # a slot may be spoken as another type (e.g. bring's source as a surface)
                if ref.type not in types:
                    raise DomainError(spath, where, f"intent {iname!r}: unknown slot type {ref.type!r}")
            for k2 in fixed:
                if k2 not in slots:
                    raise DomainError(spath, where, f"intent {iname!r}: 'set' names undeclared slot {k2!r}")
            templates.append(tpl)
        intents[iname] = Intent(iname, slots, templates, risk, it.get("expand"), dict(it.get("replies") or {}))
    return Domain(str(raw["name"]), spath, intents, types, raw)
