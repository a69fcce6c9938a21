"""The speakable values of a domain: world names (places, furniture, objects) plus listed values and synonyms."""
from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field

from .values import BARE_ARTICLES, canonical_value, value_keys

__all__ = ["WorldView", "WorldObjectView", "PersonView", "Entity", "Vocabulary", "normalize_name"]



def is_are(name: str) -> str:
    """'is' or 'are' for an object's name ("the keys are", "the glass is")."""
    words = name.split()
    last = words[-1] if words else name
    return "are" if last.endswith("s") and not last.endswith(("ss", "us")) else "is"


def normalize_name(text: str) -> str:
    """A name as the parser sees it: lower case, ascii words, no articles ("Living_Room" -> "living room")."""
    t = unicodedata.normalize("NFKC", str(text)).lower().replace("_", " ").replace("-", " ")
    t = re.sub(r"[^a-z0-9' ]+", " ", t)
    return " ".join(w for w in t.split() if w not in BARE_ARTICLES)


@dataclass
class WorldObjectView:
    """An object as the parser needs it."""

    name: str
    kind: str
    color: str = ""
    room: str = ""
    on: str = ""
    held: bool = False
    visible: bool = False
    # what the physics says (0 / () / "" when the world does not know)
    mass: float = 0.0  # kg
    size: tuple[float, ...] = ()  # full extent x, y, z (m)
    category: str = ""
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass
class PersonView:
    """A person as the parser needs them ("" where the world does not know)."""

    name: str
    room: str = ""
    near: str = ""  # furniture they are at
    posture: str = ""
    gesture: str = ""
    gender: str = ""
    x: float = 0.0
    y: float = 0.0
    known: bool = False  # the world saw them (where they are and how): descriptions resolve against them
    holding: tuple[str, ...] = ()  # the objects in their hands


@dataclass
class WorldView:
    """Named places, furniture, objects and people (from a WorldState or the domain's world_defaults).

    `observed`: the world comes from the robot's own model of the home (a WorldState): what it does not list is
    not there. A world built from a list of names (defaults, a competition arena) only says what may be there.
    """

    places: dict[str, str] = field(default_factory=dict)  # name -> room
    furniture: dict[str, str] = field(default_factory=dict)  # name -> room
    objects: dict[str, WorldObjectView] = field(default_factory=dict)
    held_object: str = ""
    people: dict[str, PersonView] = field(default_factory=dict)  # a name -> "" or a room is taken as is
    robot: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, yaw (degrees): where "left" is seen from
    observed: bool = False

    def __post_init__(self) -> None:
        self.people = {n: (p if isinstance(p, PersonView) else PersonView(n, normalize_name(p or "")))
                       for n, p in self.people.items()}

    def names(self) -> tuple:
        """Everything speakable about this world (what the vocabulary is built from): equal names, equal words."""
        return (tuple(sorted(self.places.items())), tuple(sorted(self.furniture.items())),
                tuple(sorted((o.name, o.kind, o.color, o.category) for o in self.objects.values())),
                tuple(sorted(self.people)))

    @property
    def rooms(self) -> set[str]:
        """The names of the rooms (what places and furniture say they are in)."""
        return (set(self.places.values()) | set(self.furniture.values())) - {""}

    @classmethod
    def from_defaults(cls, raw: dict) -> "WorldView":
        w = cls()
        for name, p in (raw.get("places") or {}).items():
            w.places[normalize_name(name)] = normalize_name((p or {}).get("room", name))
        for name, f in (raw.get("furniture") or {}).items():
            w.furniture[normalize_name(name)] = normalize_name((f or {}).get("room", ""))
        for name, o in (raw.get("objects") or {}).items():
            o = o or {}
            n = normalize_name(name)
            w.objects[n] = WorldObjectView(n, normalize_name(o.get("kind", n)), normalize_name(o.get("color", "")),
                                           normalize_name(o.get("room", "")), normalize_name(o.get("on", "")),
                                           bool(o.get("held", False)), bool(o.get("visible", False)))
        w.people = _people(raw.get("people"))
        return w

    @classmethod
    def from_world_state(cls, ws) -> "WorldView":
        """From a messages.WorldState (or anything with places/furniture/objects/held_object)."""
        w = cls()
        for name, p in (getattr(ws, "places", None) or {}).items():
            w.places[normalize_name(name)] = normalize_name(getattr(p, "room", "") or name)
        for name, f in (getattr(ws, "furniture", None) or {}).items():
            w.furniture[normalize_name(name)] = normalize_name(getattr(f, "room", ""))
        for name, o in (getattr(ws, "objects", None) or {}).items():
            n = normalize_name(name)
            if not n:
                continue
            w.objects[n] = WorldObjectView(n, normalize_name(getattr(o, "kind", "") or n),
                                           normalize_name(getattr(o, "color", "")),
                                           normalize_name(getattr(o, "room", "")), normalize_name(getattr(o, "on", "")),
                                           bool(getattr(o, "held", False)), bool(getattr(o, "visible", False)),
                                           _float(getattr(o, "mass", 0.0)), _floats(getattr(o, "size", ())),
                                           normalize_name(getattr(o, "category", "") or ""),
                                           _float(getattr(o, "x", 0.0)), _float(getattr(o, "y", 0.0)),
                                           _float(getattr(o, "z", 0.0)))
        w.people = _people(getattr(ws, "people", None), seen=True)
        pose = getattr(ws, "robot_pose", None)
        if pose is not None:
            w.robot = (_float(getattr(pose, "x", 0.0)), _float(getattr(pose, "y", 0.0)), _float(getattr(pose, "yaw", 0.0)))
        w.observed = True
        w.held_object = normalize_name(getattr(ws, "held_object", "") or "")
        if not w.held_object:
            w.held_object = next((n for n, o in w.objects.items() if o.held), "")
        return w

    def find(self, kind: str, color: str = "") -> list[WorldObjectView]:
        """Objects of a kind (and color, if given)."""
        return [o for o in self.objects.values() if o.kind == kind and (not color or o.color == color)]

    def where(self, obj: WorldObjectView) -> str:
        """Where to go for an object: its furniture, else its room."""
        if obj.on and (obj.on in self.furniture or obj.on in self.places):
            return obj.on
        return obj.room or obj.on


def _float(v) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return 0.0
    return f if f == f and abs(f) != float("inf") else 0.0


def _floats(v) -> tuple[float, ...]:
    try:
        return tuple(_float(x) for x in v)[:3]
    except TypeError:
        return ()


def _people(raw, seen: bool = False) -> dict[str, PersonView]:
    """Known people: a list of names, or name -> {room, near, posture, gesture, gender, x, y, holding} (a dict or an object
    with those attributes). seen: the world observed them (a WorldState), so descriptions resolve against them."""
    out: dict[str, PersonView] = {}
    if isinstance(raw, (list, tuple)):
        raw = {n: None for n in raw}
    if not isinstance(raw, dict):
        return out
    for name, p in raw.items():
        n = normalize_name(name)
        if not n:
            continue
        get = (lambda k, p=p: p.get(k, "")) if isinstance(p, dict) else (lambda k, p=p: getattr(p, k, ""))
        v = PersonView(n, *(normalize_name(get(k) or "") for k in ("room", "near", "posture", "gesture", "gender")),
                       _float(get("x")), _float(get("y")))
        v.known = seen and p is not None
        held = get("holding") or ()
        v.holding = tuple(normalize_name(x) for x in held if isinstance(x, str)) if isinstance(held, (list, tuple)) else ()
        out[n] = v
    return out


@dataclass(frozen=True)
class Entity:
    """A spoken phrase's meaning for one slot type: canonical value, and the color an object name implies."""

    type: str
    value: str
    color: str = ""


class Vocabulary:
    """Phrase -> entities, per slot type, built from the domain and the world.

    key: how a phrase becomes the words it is found by; the parser passes its own normalization, so a value and
    what was heard meet in one form ("twelve ounce" and "12-oz" are both "12 ounce"). A listed value is also found
    without its articles ("lot of milk" for "a lot of milk") where no other value is known by those words, and
    always reports the grammar's own value (values.canonical_value).
    """

    def __init__(self, domain, world: WorldView, key=None):
        self.domain, self.world = domain, world
        keyed = key or (lambda ph: normalize_name(ph).split())
        syn = {normalize_name(k): [normalize_name(x) for x in (v or [])] for k, v in (domain.get("synonyms") or {}).items()}
        user_words = [normalize_name(x) for x in domain.get("user_words") or ["me"]]
        pron = {k: [normalize_name(x) for x in v] for k, v in (domain.get("pronouns") or {}).items()}
        self.by_type: dict[str, dict[str, Entity]] = {}
        self.canonical: dict[str, list[str]] = {}
        for tname, t in domain.slot_types.items():
            table: dict[str, Entity] = {}
            canon: list[str] = []
            aliases: list[tuple[str, Entity]] = []  # article-free keys, taken only where no value has them

            def add(value: str, phrases, color: str = "") -> None:
                if value not in canon:
                    canon.append(value)
                for ph in [value, *phrases]:
                    exact, bare = value_keys(keyed(ph))
                    if exact and exact not in table:
                        table[exact] = Entity(tname, value, color)
                    if bare and bare != exact:
                        aliases.append((bare, Entity(tname, value, color)))

            for src in t.world:
                if src == "places":
                    for n in world.places:
                        add(n, syn.get(n, []))
                elif src == "furniture":
                    for n in world.furniture:
                        add(n, syn.get(n, []))
                elif src == "user":
                    add("user", user_words)
                elif src == "people":
                    for n in world.people:
                        add(n, syn.get(n, []))
                elif src == "object_kinds":
                    for o in world.objects.values():
                        add(o.kind, syn.get(o.kind, []))
                    for o in world.objects.values():
                        if o.color:  # "red cup" as one phrase: the kind, with its color
                            for ph in [o.kind, *syn.get(o.kind, [])]:
                                table.setdefault(normalize_name(f"{o.color} {ph}"), Entity(tname, o.kind, o.color))
                elif src == "object_colors":
                    for o in world.objects.values():
                        if o.color:
                            add(o.color, [])
                elif src == "object_names":
                    for o in world.objects.values():
                        phrases = [f"{o.color} {s}" for s in [o.kind, *syn.get(o.kind, [])]] if o.color else syn.get(o.kind, [])
                        add(o.name, phrases + ([o.kind] if len(world.find(o.kind)) == 1 else []), o.color)
            for value, phrases in t.values.items():
                add(canonical_value(value), phrases)
            for bare, ent in aliases:
                table.setdefault(bare, ent)
            for p in t.pronouns:
                for ph in pron.get(p, []):
                    table.setdefault(ph, Entity(tname, f"<{p}>"))
            self.by_type[tname] = table
            self.canonical[tname] = canon
        # every phrase any slot type knows, for spotting slot values in a sentence
        self.phrases: dict[str, list[Entity]] = {}
        for table in self.by_type.values():
            for ph, ent in table.items():
                self.phrases.setdefault(ph, []).append(ent)
        self.phrase_list = sorted(self.phrases, key=len, reverse=True)

    def pattern(self, tname: str) -> str:
        """Regex alternation (each phrase followed by a space) of a type's phrases, longest first."""
        phrases = sorted(self.by_type.get(tname, {}), key=len, reverse=True)
        if not phrases:
            return r"(?!x)x"
        return "(?:" + "|".join(re.escape(p) + " " for p in phrases) + ")"
