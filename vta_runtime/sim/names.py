"""What the names and descriptions in a goal refer to in the home: the one place a name is resolved.

`norm` makes a canonical name, `resolve_location` a location (place, furniture, object, the user, a person),
`match_objects` the objects of a phrase, `select_objects` those a description fits ("the heaviest object on the
desk"), `find_people` the people of one; the `describe*` functions say it back in words.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .layout import room_of

if TYPE_CHECKING:
    from ..messages.actions import Find, Pick
    from .body import Body

#: the body's own words for places and people; the world's other names come from the settings' `aliases` (the
#: domain's synonyms, which the humanoid actor passes on), tried first
ALIASES = {"home": "charging station", "base": "charging station", "living": "living room", "bath": "bathroom",
           "table": "kitchen table", "me": "user", "person": "user", "you": "user"}
KIND_ALIASES = {"cups": "cup", "books": "book", "cellphone": "phone", "mobile": "phone", "balls": "ball",
                "apples": "apple"}
COLORS = {"red", "blue", "green", "yellow", "black", "white", "orange", "purple", "brown", "pink"}


def norm(s) -> str:
    """Canonical name: lower case, no 'the', spaces for underscores."""
    s = " ".join(str(s).replace("_", " ").lower().split())
    for art in ("the ", "a ", "an ", "my "):
        if s.startswith(art):
            s = s[len(art):]
    return s


def aliases_from_synonyms(synonyms: dict[str, list[str]]) -> dict[str, str]:
    """`SimSettings.aliases` from a domain's synonyms ({canonical name: [other names]})."""
    return {norm(alias): norm(name) for name, said in synonyms.items() for alias in (said or [])}


def _alias(sim: Body, n: str, own: dict[str, str]) -> str:
    """The canonical name of `n`: the settings' aliases first, then the body's own, else `n` itself."""
    return sim.settings.aliases.get(n) or own.get(n, n)


def resolve_location(sim: Body, name) -> tuple[str, str] | None:
    """('place'|'furniture'|'object'|'user'|'person', canonical name) or None."""
    n = norm(name)
    if n in sim.people:
        return "person", n
    n = _alias(sim, n, ALIASES)
    if n == "user":
        return "user", "user"
    if n in sim.places:
        return "place", n
    if n in sim.furniture:
        return "furniture", n
    objs = match_objects(sim, n, "")
    if len(objs) == 1:
        return "object", objs[0]
    return None


def resolve_person(sim: Body, name) -> str:
    """A person's name, "user" for the user ("me", "you", "person", none given), else the name as said."""
    n = norm(name or "user")
    return n if n in sim.people else _alias(sim, n, ALIASES)


def match_objects(sim: Body, obj, color="") -> list[str]:
    """Objects matching a phrase ("red cup", "cup") and an optional colour."""
    n = norm(obj)
    color = norm(color or "")
    if not color and n in sim.objects:
        return [n]
    words = n.split()
    if words and words[0] in COLORS:
        color = color or words[0]
        words = words[1:]
    kind = " ".join(words)
    kind = _alias(sim, kind, KIND_ALIASES)
    out = [o.name for o in sim.objects.values()
           if (o.kind == kind or o.name == kind) and (not color or o.color == color)]
    return out


def _is(name: str) -> str:
    """'is' or 'are' for an object's name ("the keys are", "the glass is")."""
    last = name.split()[-1] if name.split() else name
    return "are" if last.endswith("s") and not last.endswith(("ss", "us")) else "is"


def where_is(sim: Body, name: str) -> str:
    """Human description of where an object is."""
    if name == sim.held:
        return f"I'm holding the {name}"
    on = sim.support_of(name)
    if on == "user":
        return f"you have the {name}"
    if on in sim.people:
        return f"{on.title()} has the {name}"
    p = sim.object_pos(name)
    room = room_of(p[0], p[1])
    if on and on != "floor":
        return f"the {name} {_is(name)} on the {on}"
    if on == "floor":
        return f"the {name} {_is(name)} on the floor in the {room}"
    return f"the {name} {_is(name)} in the {room}"


def describe(sim: Body) -> str:
    """The status text: activity, room, held object."""
    st = sim.robot_state()
    act = st["activity"]
    held = f"holding the {sim.held}" if sim.held else "holding nothing"
    doing = "idle" if act == "idle" else f"busy ({act})" if act not in ("paused", "stopped") else act
    return f"I am {doing} in the {st['room'] or 'house'}, {held}."


_SUPERLATIVE_KEYS = {"heaviest": ("mass", True), "lightest": ("mass", False), "biggest": ("volume", True),
                     "largest": ("volume", True), "smallest": ("volume", False), "thinnest": ("thin", False),
                     "tallest": ("height", True), "leftmost": ("left", True), "rightmost": ("left", False)}


def select_objects(sim: Body, want: Pick | Find):
    """The objects a description (a pick's or a find's) fits, as the robot sees them now (best first), or why
    none does: category, where (furniture or room), a superlative by mass or size or side (as the robot looks),
    a relation to another object. `count` says how many are wanted (default 1); `ordinal`, which one in the
    superlative's order (2: the second heaviest)."""
    src = norm(want.source)
    cat = norm(want.category)
    kind = norm(want.object)
    cands = []
    for name, spec in sim.objects.items():
        if name == sim.held or name in sim.user_has or sim.support_of(name) in sim.people:
            continue
        p = sim.object_pos(name)
        if src and sim.support_of(name) != src and room_of(p[0], p[1]) != src:
            continue
        if cat and sim.categories.get(name, "") != cat:
            continue
        if kind and kind not in ("object", spec.kind, name):
            continue
        cands.append(name)
    where = f" on the {src}" if src in sim.furniture else f" in the {src}" if src else ""
    rel, ref = norm(want.relation), norm(want.reference)
    if rel and ref:
        refs = match_objects(sim, ref)
        if not refs:
            return f"I can't see a {ref}"
        cands = _related_objects(sim, [c for c in cands if c != refs[0]], refs[0], rel)
        if not cands:
            return f"I can't see anything {rel.replace('_', ' ')} the {ref}"
    if not cands:
        return f"I can't see any {cat or 'object'}{where}"
    sup = norm(want.superlative)
    if sup in _SUPERLATIVE_KEYS:
        what, most = _SUPERLATIVE_KEYS[sup]
        x, y, yaw = sim.pose()
        left = (-math.sin(yaw), math.cos(yaw))

        def key(n):
            if what == "mass":
                return sim.object_mass(n)
            size = sim.obj_geom_size[n]
            if what == "volume":
                return float(np.prod(size))
            if what == "thin":
                return float(min(size))
            if what == "height":
                return float(size[2])
            p = sim.object_pos(n)
            return float(left[0] * (p[0] - x) + left[1] * (p[1] - y))
        cands.sort(key=key, reverse=most)
        if want.ordinal and want.ordinal > 1:  # "the second heaviest"
            if len(cands) < want.ordinal:
                return f"I can see only {len(cands)} {cat or 'object'}{'s' if len(cands) != 1 else ''}{where}"
            return cands[want.ordinal - 1:want.ordinal]
    return cands[:max(1, want.count or 1)]


def _related_objects(sim: Body, cands: list[str], ref: str, rel: str) -> list[str]:
    x, y, yaw = sim.pose()
    fwd = (math.cos(yaw), math.sin(yaw))
    left = (-fwd[1], fwd[0])
    r = sim.object_pos(ref)
    out = []
    for n in cands:
        p = sim.object_pos(n)
        d = p - r
        ahead, side, flat = d[0] * fwd[0] + d[1] * fwd[1], d[0] * left[0] + d[1] * left[1], math.hypot(d[0], d[1])
        same = sim.support_of(n) == sim.support_of(ref)
        ok = {"on_top_of": flat < 0.12 and d[2] > 0.01, "above": flat < 0.12 and d[2] > 0.01,
              "below": flat < 0.12 and d[2] < -0.01, "behind": same and ahead > 0.03 and abs(side) < 0.35,
              "in_front_of": same and ahead < -0.03 and abs(side) < 0.35, "left_of": same and side > 0.03,
              "right_of": same and side < -0.03, "next_to": same and flat < 0.7}.get(rel, False)
        if ok:
            out.append((flat, n))
    return [n for _, n in sorted(out)]


def find_people(sim: Body, name: str = "", room: str = "", location: str = "", posture: str = "",
                gesture: str = "", gender: str = "") -> list[str]:
    """The people who fit a description (every field that is given)."""
    out = []
    for p in sim.people:
        if name and p.name != name:
            continue
        if room and room_of(p.x, p.y) != room:
            continue
        if location and sim.near(p.x, p.y) != location and room_of(p.x, p.y) != location:
            continue
        if (posture and p.posture != posture) or (gesture and p.gesture != gesture) or (gender and p.gender != gender):
            continue
        out.append(p.name)
    return out


def describe_person_query(desc: dict) -> str:
    """ "called Robin, sitting, in the kitchen" for a find_person description."""
    bits = [f"called {desc['name'].title()}" if desc.get("name") else "", desc.get("gender", ""),
            desc.get("posture", ""), desc.get("gesture", ""),
            f"in the {desc['room']}" if desc.get("room") else "",
            f"at the {desc['location']}" if desc.get("location") else ""]
    return ", ".join(b for b in bits if b) or "here"


def describe_person(sim: Body, name: str) -> str:
    """ "Robin is sitting at the sofa in the living room" """
    p = sim.people.people[name]
    near = sim.near(p.x, p.y)
    where = (f"at the {near} " if near else "") + f"in the {room_of(p.x, p.y)}"
    how = p.posture + (f" and {p.gesture}" if p.gesture else "")
    return f"{name.title()} is {how} {where}"
