"""Goals: a goal's typed action (messages/actions.py) checked against the home, then planned, into the skill
that runs it.

`make()` is one `match` on the action, one function per action: it returns the skill's generator, or the
reason (str) to refuse the goal; nothing moves on a refused goal. The step's limits are the action contract's
(`check_action` with the settings' limits, the table the controller checks too). Bad arguments may also raise
TypeError, ValueError or KeyError, which HomeSim turns into a refusal.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..messages.actions import (Action, Find, FindPerson, Follow, Gesture, Give, Guide, LookAt, Move, Navigate, Pick,
                                Place, Pour, ReturnHome, Status, Turn, check_action)
from .layout import room_of
from .names import (describe_person_query, find_people, match_objects, norm, resolve_location, resolve_person,
                    select_objects)
from .reach import nav_target, pick_plan, place_plan, pour_plan, walk_goal
from .skills import find, follow, gesture, give, guide, look_at, move, navigate, pick, place, pour, see_objects, turn

if TYPE_CHECKING:
    from .body import Body

GESTURES = {"wave", "nod", "bow", "point"}
DIRS = {"forward": (1, 0), "backward": (-1, 0), "left": (0, 1), "right": (0, -1)}


def _phrase(v) -> bool:
    return isinstance(v, str) and bool(v.strip())


def described(want: Pick | Find) -> bool:
    """Whether the goal describes its object instead of naming it ("the heaviest object on the desk")."""
    return any((want.superlative, want.category, want.source, want.relation))


def _nearest_first(sim: Body, names: list[str]) -> list[str]:
    x, y, _ = sim.pose()
    return sorted(names, key=lambda n: float(np.hypot(*(sim.object_pos(n)[:2] - (x, y)))))


def _or_reason(plan, start):
    """The skill `start(plan)` starts, or the plan itself where it is the reason (str) there is none."""
    return plan if isinstance(plan, str) else start(plan)


def _navigate(sim: Body, loc: str):
    if not _phrase(loc):
        return "where should I go?"
    r = resolve_location(sim, loc)
    if r is None:
        objs = match_objects(sim, loc)
        if len(objs) > 1:
            return f"which one: {' or '.join('the ' + o for o in objs)}?"
        return f"I don't know where the {norm(loc)} is"
    return _or_reason(nav_target(sim, *r), lambda target: navigate(sim, r, target))


def _return_home(sim: Body):
    home = ("place", "charging station")
    return _or_reason(nav_target(sim, *home), lambda target: navigate(sim, home, target))


def _move(sim: Body, a: Move):
    s = sim.settings
    x, y, yaw = sim.pose()
    ex, ey = DIRS[a.direction]
    c, sn = math.cos(yaw), math.sin(yaw)
    dist = a.distance_m
    tx, ty = x + dist * (c * ex - sn * ey), y + dist * (sn * ex + c * ey)
    if not sim.in_house(tx, ty):
        return "that would take me outside the house"
    if sim.grid.segment_min_clearance((x, y), (tx, ty)) < s.robot_radius + 0.01 and \
            sim.grid.clearance_at(tx, ty) < sim.grid.clearance_at(x, y) + 0.5:
        return f"something is in the way, I can't move {dist:g} m {a.direction}"
    return move(sim, (tx, ty), yaw, a.direction, dist)


def _turn(sim: Body, a: Turn):
    return turn(sim, math.radians(a.angle_deg) * (1 if a.direction == "left" else -1))


def _done(detail: str):
    """A skill that has nothing left to do: it succeeds at once, saying why."""
    return "succeeded", "", detail
    yield  # a generator, like every skill


def _pick(sim: Body, a: Pick):
    obj, color = a.object, a.color
    if not _phrase(obj) and described(a):
        # "the heaviest object on the desk": the one the robot sees fits the description
        chosen = select_objects(sim, a)
        if isinstance(chosen, str):
            return chosen
        obj, color = chosen[0], ""
    if not _phrase(obj):
        return "what should I pick up?"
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


def _place(sim: Body, tgt: str):
    if not sim.held:
        return "I'm not holding anything"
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


def _give(sim: Body, recipient: str):
    rec = resolve_person(sim, recipient)
    if rec != "user" and rec not in sim.people:
        return f"I don't know anyone called '{rec}'"
    if not sim.held:
        return "I'm not holding anything"
    return give(sim, rec)


def _gesture(sim: Body, name: str):
    name = norm(name)
    if name not in GESTURES:
        return f"I don't know the gesture '{name}'"
    return gesture(sim, name)


def _look_at(sim: Body, tgt: str):
    if not _phrase(tgt):
        return "what should I look at?"
    r = resolve_location(sim, tgt)
    if r is None:
        return f"I don't know where the {norm(tgt)} is"
    return look_at(sim, r)


def _follow(sim: Body, a: Follow):
    limit = sim.settings.limits.max_follow_s
    tgt = resolve_person(sim, a.target)
    if tgt != "user" and tgt not in sim.people:
        return f"I don't know anyone called '{tgt}'"
    if tgt == "user" or not a.destination:
        return follow(sim, a.duration_s, tgt)
    return _or_reason(walk_goal(sim, a.destination, tgt), lambda goal: follow(sim, limit, tgt, goal))


def _guide(sim: Body, a: Guide):
    who = norm(a.target)
    if who not in sim.people:
        return f"I don't know anyone called '{who}'" if who else "whom should I guide?"
    dest = a.destination
    if not _phrase(dest):
        return "where should I take them?"
    r = resolve_location(sim, dest)
    if r is None or r[0] == "object":
        return f"I don't know where the {norm(dest)} is"
    if r == ("person", who):
        return f"I can't take {who.title()} to {who.title()}"
    return _or_reason(nav_target(sim, *r), lambda target: guide(sim, who, r, target))


def _find_person(sim: Body, a: FindPerson):
    desc = {k: norm(getattr(a, k)) for k in ("name", "room", "location", "posture", "gesture", "gender")}
    found = find_people(sim, **desc)
    if not found:
        return f"I don't know of anyone {describe_person_query(desc)}"
    x, y, _ = sim.pose()
    found.sort(key=lambda n: math.hypot(sim.people.pose(n)[0] - x, sim.people.pose(n)[1] - y))
    who = ("person", found[0])
    return _or_reason(nav_target(sim, *who), lambda target: navigate(sim, who, target, found_person=True))


def _find(sim: Body, a: Find):
    obj = a.object
    if (not _phrase(obj) or obj == "object") and described(a):
        chosen = select_objects(sim, a)
        if isinstance(chosen, str):
            return chosen
        return see_objects(sim, chosen, a.superlative)
    if not _phrase(obj):
        return "what should I look for?"
    names = match_objects(sim, obj, a.color)
    if not names:
        label = " ".join(w for w in (norm(a.color), norm(obj)) if w)
        return f"I can't find a {label}"
    return find(sim, _nearest_first(sim, names)[0])


def _pour(sim: Body, tgt: str):
    if not sim.held:
        return "I'm not holding anything to pour"
    if not _phrase(tgt):
        return "what should I pour it into?"
    names = [n for n in match_objects(sim, tgt) if n != sim.held]
    if not names:
        return f"I can't see a {norm(tgt)}"
    target = _nearest_first(sim, names)[0]
    return _or_reason(pour_plan(sim, target), lambda plan: pour(sim, target, *plan))


def _status():
    return
    yield  # pragma: no cover  (a generator that ends at once: HomeSim answers a status itself)


def make(sim: Body, step: Action):
    """Validate a goal: the skill's generator, or the refusal reason (str)."""
    beyond = check_action(step, sim.settings.limits)  # the contract's limits, as the controller's
    if beyond:
        return beyond
    match step:
        case Navigate(location=loc):
            return _navigate(sim, loc)
        case ReturnHome():
            return _return_home(sim)
        case Move():
            return _move(sim, step)
        case Turn():
            return _turn(sim, step)
        case Pick():
            return _pick(sim, step)
        case Place(target=tgt):
            return _place(sim, tgt)
        case Give(recipient=rec):
            return _give(sim, rec)
        case Gesture(name=name):
            return _gesture(sim, name)
        case LookAt(target=tgt):
            return _look_at(sim, tgt)
        case Follow():
            return _follow(sim, step)
        case Guide():
            return _guide(sim, step)
        case FindPerson():
            return _find_person(sim, step)
        case Find():
            return _find(sim, step)
        case Pour(target=tgt):
            return _pour(sim, tgt)
        case Status():
            return _status()
    return f"I don't know how to {step.action or 'do that'}"
