"""What a command describes, resolved against the world: objects by name, category, place, superlative and spatial
relation; people by name, place, posture, gesture and gender; and counts of either.

A world the robot observed (`WorldView.observed`) decides: what it does not list is not there, and two equal
candidates are a tie to ask about. A world of names only (an arena's vocabulary) cannot decide; the reference is
left for the robot to resolve when it gets there (`Resolved.known` is False).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .numbers import ordinal_name
from .vocabulary import PersonView, WorldObjectView, WorldView

__all__ = ["ObjectQuery", "PersonQuery", "Resolved", "resolve_objects", "resolve_people", "SUPERLATIVES",
           "RELATIONS", "GESTURES", "POSTURES"]

# superlative -> (what is compared, whether the largest value wins)
SUPERLATIVES = {"heaviest": ("mass", True), "lightest": ("mass", False), "biggest": ("volume", True),
                "largest": ("volume", True), "smallest": ("volume", False), "thinnest": ("thickness", False),
                "tallest": ("height", True), "leftmost": ("left", True), "rightmost": ("left", False)}
RELATIONS = ("on_top_of", "above", "below", "behind", "in_front_of", "next_to", "left_of", "right_of")
GESTURES = ("waving", "raising left arm", "raising right arm", "raising arm", "pointing left", "pointing right",
            "pointing")
POSTURES = ("standing", "sitting", "lying")
_TIE = 0.02  # values within 2% are the same to the eye (and to a kitchen scale): ask
_NEAR = 0.35  # m: "next to", "behind", "left of" look this far across the same surface
_STACK = 0.12  # m: "on top of", "above", "below": within this horizontally


@dataclass
class ObjectQuery:
    """An object as a command describes it ("the three lightest drinks on the counter", "the thing behind the
    glass"). Empty fields say nothing."""

    name: str = ""  # an object's name or kind ("red cup", "cup")
    color: str = ""
    category: str = ""
    kinds: tuple[str, ...] = ()  # the categories `category` includes (food: fruit), any of them is one
    place: str = ""  # furniture or room it is at
    superlative: str = ""  # one of SUPERLATIVES
    rank: int = 1  # how many of the top ones ("the three lightest")
    nth: int = 1  # which one of them in order ("the second heaviest": 2)
    among: tuple[str, ...] = ()  # only these, by name or kind ("which is heavier, the glass or the water bottle")
    claim: str = ""  # the one said to be it, asked yes or no ("is the glass heavier than the water bottle")
    relation: str = ""  # one of RELATIONS, to `reference`
    reference: "ObjectQuery | None" = None

    @property
    def described(self) -> bool:
        """Picked by a property or relation rather than by name alone."""
        return bool(self.superlative or self.relation)

    def describe(self, plural: bool | None = None, rooms: frozenset | set = frozenset()) -> str:
        """ "the heaviest object on the kitchen table", "the object left of the red cup" (`rooms`: the place
        names that are rooms, said "in the")."""
        many = self.rank > 1 if plural is None else plural
        noun = self.name or self.category or "object"
        noun = f"{self.color} {noun}".strip()
        if many:
            noun = _plural(noun)
        head = f"the {NUMBER_NAMES.get(self.rank, str(self.rank)) + ' ' if self.rank > 1 else ''}" \
               f"{ORDINAL_NAMES.get(self.nth, f'{self.nth}th') + ' ' if self.nth > 1 and self.superlative else ''}" \
               f"{self.superlative + ' ' if self.superlative else ''}{noun}"
        if self.among:
            head += " of " + " and ".join(f"the {a}" for a in self.among)
        if self.relation and self.reference is not None:
            head += f" {self.relation.replace('_', ' ')} {self.reference.describe(rooms=rooms)}"
        if self.place:
            head += f" {'in' if self.place in rooms else 'on'} the {self.place}"
        return head


@dataclass
class PersonQuery:
    """A person as a command describes them ("the girl in the kitchen who is waving", "Alex at the sofa")."""

    name: str = ""
    gender: str = ""  # female | male
    posture: str = ""  # one of POSTURES
    gesture: str = ""  # one of GESTURES
    room: str = ""
    location: str = ""  # furniture (or a room, when said with "at")

    @property
    def empty(self) -> bool:
        return not any((self.name, self.gender, self.posture, self.gesture, self.room, self.location))

    def describe(self) -> str:
        """ "Alex", "the woman sitting in the kitchen" """
        if self.name:
            where = f" at the {self.location}" if self.location else f" in the {self.room}" if self.room else ""
            return self.name.title() + where
        noun = {"female": "woman", "male": "man"}.get(self.gender, "person")
        bits = [f"the {noun}"]
        if self.posture:
            bits.append(self.posture)
        if self.gesture:
            bits.append(self.gesture)
        if self.location:
            bits.append(f"at the {self.location}")
        if self.room:
            bits.append(f"in the {self.room}")
        return " ".join(bits)


@dataclass
class Resolved:
    """What a reference came to: the chosen items, or the tie to ask about, or why there is none."""

    items: list = field(default_factory=list)
    ties: list = field(default_factory=list)  # two or more equally good: ask which
    known: bool = True  # False: the world cannot tell; the robot must look when it gets there
    reason: str = ""  # why nothing fits

    @property
    def one(self):
        """The one item it came to (None: none, several, or a tie)."""
        return self.items[0] if len(self.items) == 1 and not self.ties else None


def _plural(noun: str) -> str:
    return noun if noun.endswith("s") else noun + ("es" if noun.endswith(("sh", "ch", "x")) else "s")


NUMBER_NAMES = {2: "two", 3: "three", 4: "four", 5: "five"}
#: "the second heaviest" ... "the twentieth heaviest": which one in the order a superlative makes (the text
#: normalizer writes "2nd" as "second"; "the first heaviest" is the heaviest)
ORDINAL_NAMES = {n: ordinal_name(n) for n in range(2, 21)}
ORDINALS = {word: n for n, word in ORDINAL_NAMES.items()}


def at_place(world: WorldView, o: WorldObjectView, place: str) -> bool:
    """The object is on that furniture, or in that room (on something there or on its floor)."""
    if not place:
        return True
    if o.on == place:
        return True
    return place in world.rooms and o.room == place and o.on not in world.people and o.on != "user"


def _matches(world: WorldView, o: WorldObjectView, q: ObjectQuery) -> bool:
    if q.name and q.name not in (o.name, o.kind):
        return False
    if q.among and not any(a in (o.name, o.kind) for a in q.among):
        return False
    if q.color and o.color != q.color:
        return False
    if q.category and o.category != q.category and o.category not in q.kinds:
        return False
    if o.on == "user" or o.on in world.people:
        return False  # someone has it: it is not on a table any more
    return at_place(world, o, q.place)


def _volume(o: WorldObjectView) -> float:
    return math.prod(o.size) if len(o.size) == 3 else 0.0


def _knows(o: WorldObjectView, what: str) -> bool:
    if what == "mass":
        return o.mass > 0
    if what in ("volume", "thickness", "height"):
        return len(o.size) == 3 and min(o.size) > 0
    return True  # positions: every observed object has one


def _view(world: WorldView, at: tuple[float, float]) -> tuple[float, float]:
    """The robot's line of sight towards a point, as a unit vector (its heading when it stands on the point)."""
    rx, ry, yaw = world.robot
    dx, dy = at[0] - rx, at[1] - ry
    n = math.hypot(dx, dy)
    if n < 0.3:
        return math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    return dx / n, dy / n


def _key(world: WorldView, o: WorldObjectView, what: str, fwd: tuple[float, float]) -> float:
    if what == "mass":
        return o.mass
    if what == "volume":
        return _volume(o)
    if what == "thickness":
        return min(o.size)
    if what == "height":
        return o.size[2]
    # "left": how far to the left as the robot sees it (its view turned a quarter to the left)
    return -fwd[1] * o.x + fwd[0] * o.y


def resolve_objects(world: WorldView, q: ObjectQuery, exclude: tuple[str, ...] = ()) -> Resolved:
    """The object(s) a query means. An observed world decides (ties to ask about, or why nothing fits); a world
    of names only decides only for plain names and leaves described objects to be looked for (known=False)."""
    cands = [o for o in world.objects.values() if _matches(world, o, q) and o.name not in exclude]
    if q.relation and q.reference is not None:
        ref = resolve_objects(world, q.reference)
        if not ref.known or not world.observed:
            return Resolved(known=False)
        if ref.ties:
            return Resolved(ties=ref.ties, reason=f"which {q.reference.name or 'one'}?")
        if not ref.items:
            return Resolved(reason=ref.reason or f"I don't see {q.reference.describe(rooms=world.rooms)}")
        r = ref.items[0]
        cands = _related(world, [o for o in cands if o.name != r.name], r, q.relation)
        if not cands:
            return Resolved(reason=f"I don't see anything {q.relation.replace('_', ' ')} the {r.name}")
    if not cands:
        if not world.observed:
            return Resolved(known=False)  # a list of names does not say what is where: look there
        return Resolved(reason=f"I don't see {q.describe(False, world.rooms)}")
    if q.superlative:
        what, largest = SUPERLATIVES[q.superlative]
        if not world.observed or not all(_knows(o, what) for o in cands):
            return Resolved(known=False)
        if q.place in world.furniture:
            # as the robot will see them: looking at the furniture from where it is now
            fwd = _view(world, (sum(o.x for o in cands) / len(cands), sum(o.y for o in cands) / len(cands)))
        else:
            fwd = _view(world, (cands[0].x, cands[0].y))
        ranked = sorted(cands, key=lambda o: _key(world, o, what, fwd), reverse=largest)
        if q.nth > 1:
            return _nth(world, q, ranked, [_key(world, o, what, fwd) for o in ranked], what)
        k = max(1, min(q.rank, len(ranked)))
        chosen = ranked[:k]
        if len(ranked) > k:
            a, b = _key(world, ranked[k - 1], what, fwd), _key(world, ranked[k], what, fwd)
            scale = _tie_scale(what, a, b)
            if abs(a - b) <= scale:
                tied = [o for o in ranked if abs(_key(world, o, what, fwd) - a) <= scale]
                return Resolved(items=chosen, ties=tied)
        return Resolved(items=chosen)
    if len(cands) > 1 and q.rank <= 1:
        return Resolved(items=cands, ties=list(cands))
    return Resolved(items=cands[:max(1, q.rank)] if q.rank > 1 else cands)


def _tie_scale(what: str, *keys: float) -> float:
    """How close two values of a superlative's key are the same: 3 cm sideways, else 2% of the larger."""
    return 0.03 if what == "left" else max(*(abs(k) for k in keys), 1e-9) * _TIE


def _nth(world: WorldView, q: ObjectQuery, ranked: list, keys: list[float], what: str) -> Resolved:
    """"the second heaviest": the one at that place in the order (ranked, best first, with their keys); the ones
    as heavy as it are a tie to ask about; fewer than that many is said."""
    if len(ranked) < q.nth:
        n = len(ranked)
        some = replace(q, superlative="", nth=1, rank=1).describe(plural=n != 1, rooms=world.rooms).removeprefix("the ")
        return Resolved(reason=f"I see only {NUMBER_NAMES.get(n, 'one' if n == 1 else str(n))} {some}")
    a = keys[q.nth - 1]
    scale = _tie_scale(what, a)
    tied = [o for o, k in zip(ranked, keys) if abs(k - a) <= scale]
    return Resolved(items=[ranked[q.nth - 1]], ties=tied if len(tied) > 1 else [])


def _related(world: WorldView, cands: list, r: WorldObjectView, relation: str) -> list:
    """Candidates in `relation` to r, nearest first; a near tie for the nearest keeps both (ask)."""
    fwd = _view(world, (r.x, r.y))
    left = (-fwd[1], fwd[0])
    out = []
    for o in cands:
        dx, dy, dz = o.x - r.x, o.y - r.y, o.z - r.z
        ahead, side = dx * fwd[0] + dy * fwd[1], dx * left[0] + dy * left[1]
        flat = math.hypot(dx, dy)
        same = o.on == r.on and bool(o.on)
        ok = {"on_top_of": flat < _STACK and dz > 0.01, "above": flat < _STACK and dz > 0.01,
              "below": flat < _STACK and dz < -0.01,
              "behind": same and ahead > 0.03 and abs(side) < _NEAR and ahead < _NEAR * 2,
              "in_front_of": same and ahead < -0.03 and abs(side) < _NEAR and -ahead < _NEAR * 2,
              "left_of": same and side > 0.03 and abs(ahead) < _NEAR and side < _NEAR * 2,
              "right_of": same and side < -0.03 and abs(ahead) < _NEAR and -side < _NEAR * 2,
              "next_to": same and flat < _NEAR * 2}.get(relation, False)
        if ok:
            out.append((math.hypot(dx, dy) + abs(dz), o))
    out.sort(key=lambda t: t[0])
    if len(out) > 1 and out[1][0] - out[0][0] < 0.02:
        return [o for _, o in out]
    return [o for _, o in out[:1]]


def _gesture_fits(have: str, want: str) -> bool:
    if not want:
        return True
    if want in ("raising arm", "pointing"):
        return have.startswith(want.split()[0])
    return have == want


def resolve_people(world: WorldView, q: PersonQuery) -> Resolved:
    """The person a description means: one (items), several (ties: ask which), none (reason), or, in a world
    that has not seen its people, the description to look for there (known=False)."""
    if q.name:
        p = world.people.get(q.name)
        if p is None:
            return Resolved(reason=f"I don't know anyone called {q.name.title()}")
        return Resolved(items=[p])
    seen = [p for p in world.people.values() if p.known]
    if not seen or not world.observed:
        return Resolved(known=False)
    out = [p for p in seen if _person_fits(world, p, q)]
    if not out:
        return Resolved(reason=f"I don't see {q.describe()}")
    return Resolved(items=out, ties=out if len(out) > 1 else [])


def _person_fits(world: WorldView, p: PersonView, q: PersonQuery) -> bool:
    if q.gender and p.gender != q.gender:
        return False
    if q.posture and p.posture != q.posture:
        return False
    if not _gesture_fits(p.gesture, q.gesture):
        return False
    if q.room and p.room != q.room:
        return False
    if q.location and p.near != q.location and p.room != q.location:
        return False
    return True


def count_people(world: WorldView, q: PersonQuery) -> int | None:
    """How many people fit (None: the world has not seen its people)."""
    seen = [p for p in world.people.values() if p.known]
    if not world.observed or not seen:
        return None
    return sum(1 for p in seen if _person_fits(world, p, replace(q, name="")))


def count_objects(world: WorldView, q: ObjectQuery) -> int | None:
    """How many objects fit (None: the world only has names, it cannot count what is there)."""
    found = objects_fitting(world, q)
    return None if found is None else len(found)


def objects_fitting(world: WorldView, q: ObjectQuery) -> list[WorldObjectView] | None:
    """Every object that fits, superlative aside (None: the world only has names)."""
    if not world.observed:
        return None
    return [o for o in world.objects.values() if _matches(world, o, replace(q, superlative="", rank=1))]


__all__ += ["count_people", "count_objects", "objects_fitting", "at_place", "PersonView", "WorldObjectView"]
