"""Goals: a goal's action and arguments checked against the home, then planned, into the skill that runs it.

`make()` looks the action up in `GOALS`, one function per action: it returns the skill's generator, or the
reason (str) to refuse the goal; nothing moves on a refused goal. Bad arguments may also raise TypeError,
ValueError or KeyError, which HomeSim turns into a refusal.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .layout import room_of
from .names import (describe_person_query, find_people, match_objects, norm, resolve_location, resolve_person,
                    select_objects)
from .reach import nav_target, pick_plan, place_plan, pour_plan, walk_goal
from .skills import find, follow, gesture, give, guide, look_at, move, navigate, pick, place, pour, see_objects, turn

if TYPE_CHECKING:
    from .body import Body

GESTURES = {"wave", "nod", "bow", "point"}
DIRS = {"forward": (1, 0), "ahead": (1, 0), "backward": (-1, 0), "backwards": (-1, 0),
        "back": (-1, 0), "left": (0, 1), "right": (0, -1)}


def number(v, what: str) -> float:
    """A finite number, or ValueError naming `what`."""
    if isinstance(v, bool) or v is None:
        raise ValueError(f"{what} must be a number")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite")
    return x


def _phrase(v) -> bool:
    return isinstance(v, str) and bool(v.strip())


def described(args: dict) -> bool:
    """Whether the goal describes its object instead of naming it ("the heaviest object on the desk")."""
    return any(args.get(k) for k in ("superlative", "category", "source", "relation"))


def _nearest_first(sim: Body, names: list[str]) -> list[str]:
    x, y, _ = sim.pose()
    return sorted(names, key=lambda n: float(np.hypot(*(sim.object_pos(n)[:2] - (x, y)))))


def _or_reason(plan, start):
    """The skill `start(plan)` starts, or the plan itself where it is the reason (str) there is none."""
    return plan if isinstance(plan, str) else start(plan)


def _navigate(sim: Body, args: dict):
    loc = args.get("location", args.get("target"))
    if not _phrase(loc):
        return "where should I go?"
    r = resolve_location(sim, loc)
    if r is None:
        objs = match_objects(sim, loc)
        if len(objs) > 1:
            return f"which one: {' or '.join('the ' + o for o in objs)}?"
        return f"I don't know where the {norm(loc)} is"
    return _or_reason(nav_target(sim, *r), lambda target: navigate(sim, r, target))


def _return_home(sim: Body, args: dict):
    home = ("place", "charging station")
    return _or_reason(nav_target(sim, *home), lambda target: navigate(sim, home, target))


def _move(sim: Body, args: dict):
    s = sim.settings
    d = norm(args.get("direction", "forward"))
    if d not in DIRS:
        return f"I can only move forward, backward, left or right, not '{d}'"
    dist = number(args.get("distance_m", args.get("distance", 1.0)), "distance_m")
    if dist <= 0:
        return "the distance must be positive"
    if dist > s.limits.max_move_m:
        return f"I can move at most {s.limits.max_move_m:g} m at a time"
    x, y, yaw = sim.pose()
    ex, ey = DIRS[d]
    c, sn = math.cos(yaw), math.sin(yaw)
    tx, ty = x + dist * (c * ex - sn * ey), y + dist * (sn * ex + c * ey)
    if not sim.in_house(tx, ty):
        return "that would take me outside the house"
    if sim.grid.segment_min_clearance((x, y), (tx, ty)) < s.robot_radius + 0.01 and \
            sim.grid.clearance_at(tx, ty) < sim.grid.clearance_at(x, y) + 0.5:
        return f"something is in the way, I can't move {dist:g} m {d}"
    return move(sim, (tx, ty), yaw, d, dist)


def _turn(sim: Body, args: dict):
    limit = sim.settings.limits.max_turn_deg
    d = norm(args.get("direction", "left"))
    if d not in ("left", "right"):
        return "I can turn left or right"
    ang = number(args.get("angle_deg", args.get("angle", 90.0)), "angle_deg")
    if ang <= 0 or ang > limit:
        return f"the angle must be between 0 and {limit:g} degrees"
    return turn(sim, math.radians(ang) * (1 if d == "left" else -1))


def _done(detail: str):
    """A skill that has nothing left to do: it succeeds at once, saying why."""
    return "succeeded", "", detail
    yield  # a generator, like every skill


def _pick(sim: Body, args: dict):
    obj = args.get("object", "")
    if not _phrase(obj) and described(args):
        # "the heaviest object on the desk": the one the robot sees fits the description
        chosen = select_objects(sim, args)
        if isinstance(chosen, str):
            return chosen
        obj, args = chosen[0], {**args, "color": ""}
    if not _phrase(obj):
        return "what should I pick up?"
    color = args.get("color") or ""
    if not isinstance(color, str):
        return "the colour must be a word"
    names = match_objects(sim, obj, color)
    label = " ".join(w for w in (norm(color), norm(obj)) if w and not norm(obj).startswith(norm(color)))
    if not names:
        return f"I can't find a {label or norm(obj)}"
    if sim.held:
        if sim.held in names:
            # nothing to do, and not a failure: "give it to me" right after a pick may plan the pick again (its
            # world was older than the grasp), and the hand-over after it must still happen
            return _done(f"I'm already holding the {sim.held}")
        return f"my hand is full, I'm holding the {sim.held}"
    if len(names) > 1:
        k = sim.objects[names[0]].kind
        return f"which {k}? {' or '.join('the ' + n for n in names)}"
    name = names[0]
    if name in sim.user_has:
        return f"you have the {name}"
    return _or_reason(pick_plan(sim, name), lambda plan: pick(sim, name, *plan))


def _place(sim: Body, args: dict):
    if not sim.held:
        return "I'm not holding anything"
    tgt = args.get("target", args.get("location", ""))
    if not _phrase(tgt):
        return "where should I put it?"
    r = resolve_location(sim, tgt)
    if r is None:
        return f"I don't know where the {norm(tgt)} is"
    kind, name = r
    if kind == "user":
        return give(sim)
    if kind == "place":
        p = sim.places[name]
        room = room_of(p[0], p[1])
        inroom = [f.name for f in sim.furniture.values() if room_of(f.x, f.y) == room]
        if not inroom:
            return f"there is nothing to put it on in the {name}"
        name = min(inroom, key=lambda n: math.hypot(sim.furniture[n].x - p[0], sim.furniture[n].y - p[1]))
    elif kind == "object":
        return f"I can't put something on the {name}"
    return _or_reason(place_plan(sim, name), lambda plan: place(sim, name, *plan))


def _give(sim: Body, args: dict):
    rec = resolve_person(sim, args.get("recipient", "user"))
    if rec != "user" and rec not in sim.people:
        return f"I don't know anyone called '{rec}'"
    if not sim.held:
        return "I'm not holding anything"
    return give(sim, rec)


def _gesture(sim: Body, args: dict):
    name = norm(args.get("name", ""))
    if name not in GESTURES:
        return f"I don't know the gesture '{name}'"
    return gesture(sim, name)


def _look_at(sim: Body, args: dict):
    tgt = args.get("target", "")
    if not _phrase(tgt):
        return "what should I look at?"
    r = resolve_location(sim, tgt)
    if r is None:
        return f"I don't know where the {norm(tgt)} is"
    return look_at(sim, r)


def _follow(sim: Body, args: dict):
    limit = sim.settings.limits.max_follow_s
    tgt = resolve_person(sim, args.get("target", "user"))
    if tgt != "user" and tgt not in sim.people:
        return f"I don't know anyone called '{tgt}'"
    dur = number(args.get("duration_s", 10.0) if args.get("duration_s") is not None else 10.0, "duration_s")
    if dur <= 0 or dur > limit:
        return f"I can follow for up to {limit:g} s"
    dest = args.get("destination") or ""
    if tgt == "user" or not dest:
        return follow(sim, dur, tgt)
    return _or_reason(walk_goal(sim, dest, tgt), lambda goal: follow(sim, limit, tgt, goal))


def _guide(sim: Body, args: dict):
    who = norm(args.get("target", args.get("person", "")) or "")
    if who not in sim.people:
        return f"I don't know anyone called '{who}'" if who else "whom should I guide?"
    dest = args.get("destination", args.get("location", ""))
    if not _phrase(dest):
        return "where should I take them?"
    r = resolve_location(sim, dest)
    if r is None or r[0] == "object":
        return f"I don't know where the {norm(dest)} is"
    if r == ("person", who):
        return f"I can't take {who.title()} to {who.title()}"
    return _or_reason(nav_target(sim, *r), lambda target: guide(sim, who, r, target))


def _find_person(sim: Body, args: dict):
    desc = {k: norm(args.get(k) or "") for k in ("name", "room", "location", "posture", "gesture", "gender")}
    found = find_people(sim, **desc)
    if not found:
        return f"I don't know of anyone {describe_person_query(desc)}"
    x, y, _ = sim.pose()
    found.sort(key=lambda n: math.hypot(sim.people.pose(n)[0] - x, sim.people.pose(n)[1] - y))
    who = ("person", found[0])
    return _or_reason(nav_target(sim, *who), lambda target: navigate(sim, who, target, found_person=True))


def _find(sim: Body, args: dict):
    obj = args.get("object", "")
    if (not _phrase(obj) or obj == "object") and described(args):
        chosen = select_objects(sim, args)
        if isinstance(chosen, str):
            return chosen
        return see_objects(sim, chosen, args)
    if not _phrase(obj):
        return "what should I look for?"
    color = args.get("color") or ""
    names = match_objects(sim, obj, color if isinstance(color, str) else "")
    if not names:
        label = " ".join(w for w in (norm(color) if isinstance(color, str) else "", norm(obj)) if w)
        return f"I can't find a {label}"
    return find(sim, _nearest_first(sim, names)[0])


def _pour(sim: Body, args: dict):
    if not sim.held:
        return "I'm not holding anything to pour"
    tgt = args.get("target", "")
    if not _phrase(tgt):
        return "what should I pour it into?"
    names = [n for n in match_objects(sim, tgt) if n != sim.held]
    if not names:
        return f"I can't see a {norm(tgt)}"
    target = _nearest_first(sim, names)[0]
    return _or_reason(pour_plan(sim, target), lambda plan: pour(sim, target, *plan))


def _status(sim: Body, args: dict):
    return
    yield  # pragma: no cover  (a generator that ends at once: HomeSim answers a status itself)


#: every action the body does, by name (with the names older plans used): its check-and-plan function
GOALS: dict[str, Callable] = {
    "navigate": _navigate, "go": _navigate, "go_to": _navigate, "return_home": _return_home,
    "move": _move, "turn": _turn, "pick": _pick, "place": _place, "put": _place, "give": _give,
    "gesture": _gesture, "look_at": _look_at, "follow": _follow, "guide": _guide, "find_person": _find_person,
    "find": _find, "pour": _pour, "status": _status,
}


def make(sim: Body, action: str, args: dict):
    """Validate a goal: the skill's generator, or the refusal reason (str)."""
    check = GOALS.get(action)
    if check is None:
        return f"I don't know how to {action or 'do that'}"
    return check(sim, args)
