"""The onboard skills as generators: one `yield` per control tick, `return (status, reason, text)`.

`make()` validates a goal and returns its generator, or a refusal reason (str): nothing moves on a
refused goal. Everything physical happens through the HomeSim commands (base velocity, arm joint
targets, fingers, head) so the safety layer in HomeSim always applies.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .home import HomeSim

ALIASES = {"home": "charging station", "base": "charging station", "charger": "charging station",
           "dock": "charging station", "charging dock": "charging station", "living": "living room",
           "lounge": "living room", "hall": "hallway", "bath": "bathroom", "counter": "kitchen counter",
           "table": "kitchen table", "me": "user", "person": "user", "you": "user"}
KIND_ALIASES = {"mug": "cup", "cups": "cup", "bottle": "water bottle", "water": "water bottle",
                "books": "book", "cellphone": "phone", "mobile": "phone", "key": "keys",
                "balls": "ball", "apples": "apple"}
COLORS = {"red", "blue", "green", "yellow", "black", "white", "orange", "purple", "brown", "pink"}
GESTURES = {"wave", "nod", "bow", "point"}
DIRS = {"forward": (1, 0), "ahead": (1, 0), "backward": (-1, 0), "backwards": (-1, 0),
        "back": (-1, 0), "left": (0, 1), "right": (0, -1)}
SHOULDER_Y = 0.22
REST = np.zeros(7)


def norm(s) -> str:
    """Canonical name: lower case, no 'the', spaces for underscores."""
    s = " ".join(str(s).replace("_", " ").lower().split())
    for art in ("the ", "a ", "an ", "my "):
        if s.startswith(art):
            s = s[len(art):]
    return s


def _num(v, what: str) -> float:
    if isinstance(v, bool) or v is None:
        raise ValueError(f"{what} must be a number")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite")
    return x


# ---- name resolution --------------------------------------------------------

def resolve_location(sim: HomeSim, name) -> tuple[str, str] | None:
    """('place'|'furniture'|'object'|'user'|'person', canonical name) or None."""
    n = norm(name)
    if n in sim.people:
        return "person", n
    n = ALIASES.get(n, n)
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


def match_objects(sim: HomeSim, obj, color="") -> list[str]:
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
    kind = KIND_ALIASES.get(kind, kind)
    out = [o.name for o in sim.layout.objects
           if (o.kind == kind or o.name == kind) and (not color or o.color == color)]
    return out


def describe_object(o: str) -> str:
    return f"the {o}"


def where_is(sim: HomeSim, name: str) -> str:
    """Human description of where an object is."""
    if name == sim.held:
        return f"I'm holding the {name}"
    on = sim.support_of(name)
    if on == "user":
        return f"you have the {name}"
    if on in sim.people:
        return f"{on.title()} has the {name}"
    p = sim.object_pos(name)
    from .layout import room_of
    room = room_of(p[0], p[1])
    if on and on != "floor":
        return f"the {name} is on the {on}"
    if on == "floor":
        return f"the {name} is on the floor in the {room}"
    return f"the {name} is in the {room}"


def describe(sim: HomeSim) -> str:
    """The status text: activity, room, held object."""
    st = sim.robot_state()
    act = st["activity"]
    held = f"holding the {sim.held}" if sim.held else "holding nothing"
    doing = "idle" if act == "idle" else f"busy ({act})" if act not in ("paused", "stopped") else act
    return f"I am {doing} in the {st['room'] or 'house'}, {held}."


# ---- geometry ---------------------------------------------------------------

def _stand_candidates(sim: HomeSim, ox: float, oy: float, furn: str | None, side: str = "r",
                      field=None):
    """Standing poses (x, y, yaw, forward reach) to work at point (ox, oy), best first."""
    s = sim.settings
    lat = -SHOULDER_Y if side == "r" else SHOULDER_Y
    out = []
    if furn:
        f = sim.furniture[furn]
        sides = [((1, 0), f.x + f.hx - ox), ((-1, 0), ox - (f.x - f.hx)),
                 ((0, 1), f.y + f.hy - oy), ((0, -1), oy - (f.y - f.hy))]
        dirs = [((-n[0], -n[1]), d_in + sim.inflation + s.stand_off) for n, d_in in sides]
    else:
        dirs = [((math.cos(a), math.sin(a)), 0.42) for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)]
    for (fx, fy), fwd in dirs:
        if fwd > 0.8:
            continue
        rx, ry = fy, -fx  # the robot's right
        cx = ox - fx * fwd + rx * lat
        cy = oy - fy * fwd + ry * lat
        if sim.grid.clearance_at(cx, cy, field) < sim.inflation:
            continue
        out.append((cx, cy, math.atan2(fy, fx), fwd))
    out.sort(key=lambda c: c[3])
    return out


def _grasp_heights(sim: HomeSim, name: str, pos) -> list[float]:
    """Where the grasp site may go, best first: 4 cm below the top of a tall object, the centre of a low one; a
    flat one low on a low table (the phone on the coffee table) also from up to 3 cm higher, the fingers still
    reach round it."""
    hh = sim.objects[name].half_height
    z = float(pos[2] + max(0.0, hh - 0.04))
    return [z, z + 0.015, z + 0.03] if hh < 0.04 else [z]


def _base_qpos(sim: HomeSim, x: float, y: float, yaw: float) -> np.ndarray:
    q = sim.data.qpos.copy()
    q[sim.qx], q[sim.qy], q[sim.qyaw] = x, y, yaw
    q[sim.ik["r"].qadr] = 0.0
    q[sim.ik["l"].qadr] = 0.0
    return q


SEEDS = [np.array([-0.8, 0, 0, -0.8, 1.5, 0, 0]), np.array([-0.4, 0, 0, -1.4, 1.9, 0, 0]),
         np.array([-1.0, 0, 0, -0.2, 0.6, 0, 0.4])]


def _ik(sim: HomeSim, side: str, qpos, target, tol=0.015):
    q, err = sim.ik[side].solve(qpos, np.asarray(target, dtype=float), seeds=SEEDS)
    return (q if err <= tol else None), err


def _plan_to(sim: HomeSim, x: float, y: float):
    rx, ry, _ = sim.pose()
    return sim.grid.plan((rx, ry), (x, y), sim.inflation, sim.comfort, sim.obstacle_field())


def _user_field(sim: HomeSim):
    """The clearance field with the user and every person in it."""
    return sim.obstacle_field()


def _pick_plan(sim: HomeSim, name: str, side: str = "r"):
    """(stand pose, path) to grasp `name`, or a reason string."""
    p = sim.object_pos(name)
    on = sim.support_of(name)
    furn = on if on in sim.furniture else None
    field = _user_field(sim)
    heights = _grasp_heights(sim, name, p)
    for cx, cy, yaw, _ in _stand_candidates(sim, p[0], p[1], furn, side, field):
        q0 = _base_qpos(sim, cx, cy, yaw)
        if all(_ik(sim, side, q0, (p[0], p[1], zg))[0] is None for zg in heights):
            continue
        path = _plan_to(sim, cx, cy)
        if path is None:
            continue
        return (cx, cy, yaw), path
    return f"the {name} is out of reach"


RELEASE_DZ = (0.0, 0.015, 0.03)  # how far above the surface a held object may be let go, best first


def _place_plan(sim: HomeSim, furn: str, side: str = "r"):
    """(spot xy, stand pose, path) to put the held object on `furn`, or a reason string."""
    f = sim.furniture[furn]
    rx, ry, _ = sim.pose()
    others = [sim.object_pos(o)[:2] for o in sim.objects if o != sim.held]
    spots = []
    for sx in np.arange(f.x - f.hx + 0.1, f.x + f.hx - 0.09, 0.1):
        for sy in (f.y - f.hy + 0.1, f.y + f.hy - 0.1):
            spots.append((sx, sy))
    for sy in np.arange(f.y - f.hy + 0.1, f.y + f.hy - 0.09, 0.1):
        for sx in (f.x - f.hx + 0.1, f.x + f.hx - 0.1):
            spots.append((sx, sy))
    spots = [s for s in spots if all(math.hypot(s[0] - o[0], s[1] - o[1]) > 0.14 for o in others)]
    field = _user_field(sim)
    cands = []
    for sx, sy in spots:
        for c in _stand_candidates(sim, sx, sy, furn, side, field)[:1]:
            cands.append((math.hypot(c[0] - rx, c[1] - ry), (sx, sy), c))
    cands.sort(key=lambda t: t[0])
    z = f.top + 0.15
    if sim.held:  # where the hand goes down to (as place() computes it): a low table must be in reach too
        site = sim.data.site_xpos[sim.grasp_site[sim.held_side or side]]
        down = f.top + float(site[2] - (sim.object_pos(sim.held)[2] - sim.objects[sim.held].half_height)) + 0.015
    else:
        down = z
    for _, spot, (cx, cy, yaw, _) in cands[:8]:
        q0 = _base_qpos(sim, cx, cy, yaw)
        if _ik(sim, side, q0, (spot[0], spot[1], z), tol=0.02)[0] is None or \
                all(_ik(sim, side, q0, (spot[0], spot[1], down + dz), tol=0.03)[0] is None for dz in RELEASE_DZ):
            continue
        path = _plan_to(sim, cx, cy)
        if path is not None:
            return spot, (cx, cy, yaw), path
    return f"I can't reach a free spot on the {furn}"


# ---- validation -------------------------------------------------------------

def make(sim: HomeSim, action: str, args: dict):
    """Validate a goal: the skill's generator, or the refusal reason (str)."""
    s = sim.settings
    if action in ("navigate", "go", "go_to"):
        loc = args.get("location", args.get("target"))
        if not isinstance(loc, str) or not loc.strip():
            return "where should I go?"
        r = resolve_location(sim, loc)
        if r is None:
            objs = match_objects(sim, loc)
            if len(objs) > 1:
                return f"which one: {' or '.join('the ' + o for o in objs)}?"
            return f"I don't know where the {norm(loc)} is"
        target = _nav_target(sim, *r)
        if isinstance(target, str):
            return target
        return navigate(sim, r, target)
    if action == "return_home":
        target = _nav_target(sim, "place", "charging station")
        if isinstance(target, str):
            return target
        return navigate(sim, ("place", "charging station"), target)
    if action == "move":
        d = norm(args.get("direction", "forward"))
        if d not in DIRS:
            return f"I can only move forward, backward, left or right, not '{d}'"
        dist = _num(args.get("distance_m", args.get("distance", 1.0)), "distance_m")
        if dist <= 0:
            return "the distance must be positive"
        if dist > s.limits.max_move_m:
            return f"I can move at most {s.limits.max_move_m:g} m at a time"
        x, y, yaw = sim.pose()
        ex, ey = DIRS[d]
        c, sn = math.cos(yaw), math.sin(yaw)
        tx, ty = x + dist * (c * ex - sn * ey), y + dist * (sn * ex + c * ey)
        if not sim._in_house(tx, ty):
            return "that would take me outside the house"
        if sim.grid.segment_min_clearance((x, y), (tx, ty)) < s.robot_radius + 0.01 and \
                sim.grid.clearance_at(tx, ty) < sim.grid.clearance_at(x, y) + 0.5:
            return f"something is in the way, I can't move {dist:g} m {d}"
        return move(sim, (tx, ty), yaw, d, dist)
    if action == "turn":
        d = norm(args.get("direction", "left"))
        if d not in ("left", "right"):
            return "I can turn left or right"
        ang = _num(args.get("angle_deg", args.get("angle", 90.0)), "angle_deg")
        if ang <= 0 or ang > s.limits.max_turn_deg:
            return f"the angle must be between 0 and {s.limits.max_turn_deg:g} degrees"
        return turn(sim, math.radians(ang) * (1 if d == "left" else -1))
    if action == "pick":
        obj = args.get("object", "")
        if (not isinstance(obj, str) or not obj.strip()) and _described(args):
            # "the heaviest object on the desk": the one the robot sees fits the description
            chosen = select_objects(sim, args)
            if isinstance(chosen, str):
                return chosen
            obj, args = chosen[0], {**args, "color": ""}
        if not isinstance(obj, str) or not obj.strip():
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
                return f"I'm already holding the {sim.held}"
            return f"my hand is full, I'm holding the {sim.held}"
        if len(names) > 1:
            k = sim.objects[names[0]].kind
            return f"which {k}? {' or '.join('the ' + n for n in names)}"
        name = names[0]
        if name in sim.user_has:
            return f"you have the {name}"
        plan = _pick_plan(sim, name)
        if isinstance(plan, str):
            return plan
        return pick(sim, name, *plan)
    if action in ("place", "put"):
        if not sim.held:
            return "I'm not holding anything"
        tgt = args.get("target", args.get("location", ""))
        if not isinstance(tgt, str) or not tgt.strip():
            return "where should I put it?"
        r = resolve_location(sim, tgt)
        if r is None:
            return f"I don't know where the {norm(tgt)} is"
        kind, name = r
        if kind == "user":
            return give(sim)
        if kind == "place":
            from .layout import room_of
            p = sim.places[name]
            room = room_of(p[0], p[1])
            inroom = [f.name for f in sim.layout.furniture if room_of(f.x, f.y) == room]
            if not inroom:
                return f"there is nothing to put it on in the {name}"
            name = min(inroom, key=lambda n: math.hypot(sim.furniture[n].x - p[0], sim.furniture[n].y - p[1]))
        elif kind == "object":
            return f"I can't put something on the {name}"
        plan = _place_plan(sim, name)
        if isinstance(plan, str):
            return plan
        return place(sim, name, *plan)
    if action == "give":
        rec = norm(args.get("recipient", "user") or "user")
        rec = rec if rec in sim.people else ALIASES.get(rec, rec)
        if rec != "user" and rec not in sim.people:
            return f"I don't know anyone called '{rec}'"
        if not sim.held:
            return "I'm not holding anything"
        return give(sim, rec)
    if action == "gesture":
        name = norm(args.get("name", ""))
        if name not in GESTURES:
            return f"I don't know the gesture '{name}'"
        return gesture(sim, name)
    if action == "look_at":
        tgt = args.get("target", "")
        if not isinstance(tgt, str) or not tgt.strip():
            return "what should I look at?"
        r = resolve_location(sim, tgt)
        if r is None:
            return f"I don't know where the {norm(tgt)} is"
        return look_at(sim, r)
    if action == "follow":
        tgt = norm(args.get("target", "user") or "user")
        tgt = tgt if tgt in sim.people else ALIASES.get(tgt, tgt)
        if tgt != "user" and tgt not in sim.people:
            return f"I don't know anyone called '{tgt}'"
        dur = _num(args.get("duration_s", 10.0) if args.get("duration_s") is not None else 10.0,
                   "duration_s")
        if dur <= 0 or dur > s.limits.max_follow_s:
            return f"I can follow for up to {s.limits.max_follow_s:g} s"
        dest = args.get("destination") or ""
        if tgt == "user" or not dest:
            return follow(sim, dur, tgt)
        goal = _walk_goal(sim, dest, tgt)
        if isinstance(goal, str):
            return goal
        return follow(sim, s.limits.max_follow_s, tgt, goal)
    if action == "guide":
        who = norm(args.get("target", args.get("person", "")) or "")
        if who not in sim.people:
            return f"I don't know anyone called '{who}'" if who else "whom should I guide?"
        dest = args.get("destination", args.get("location", ""))
        if not isinstance(dest, str) or not dest.strip():
            return "where should I take them?"
        r = resolve_location(sim, dest)
        if r is None or r[0] == "object":
            return f"I don't know where the {norm(dest)} is"
        if r == ("person", who):
            return f"I can't take {who.title()} to {who.title()}"
        target = _nav_target(sim, *r)
        if isinstance(target, str):
            return target
        return guide(sim, who, r, target)
    if action == "find_person":
        desc = {k: norm(args.get(k) or "") for k in ("name", "room", "location", "posture", "gesture", "gender")}
        found = find_people(sim, **desc)
        if not found:
            return f"I don't know of anyone {describe_person_query(desc)}"
        x, y, _ = sim.pose()
        found.sort(key=lambda n: math.hypot(sim.people.pose(n)[0] - x, sim.people.pose(n)[1] - y))
        target = _nav_target(sim, "person", found[0])
        if isinstance(target, str):
            return target
        return navigate(sim, ("person", found[0]), target, found_person=True)
    if action == "find":
        obj = args.get("object", "")
        if (not isinstance(obj, str) or not obj.strip() or obj == "object") and _described(args):
            chosen = select_objects(sim, args)
            if isinstance(chosen, str):
                return chosen
            return see_objects(sim, chosen, args)
        if not isinstance(obj, str) or not obj.strip():
            return "what should I look for?"
        color = args.get("color") or ""
        names = match_objects(sim, obj, color if isinstance(color, str) else "")
        if not names:
            label = " ".join(w for w in (norm(color) if isinstance(color, str) else "", norm(obj)) if w)
            return f"I can't find a {label}"
        x, y, _ = sim.pose()
        names.sort(key=lambda n: float(np.hypot(*(sim.object_pos(n)[:2] - (x, y)))))
        return find(sim, names[0])
    if action == "pour":
        if not sim.held:
            return "I'm not holding anything to pour"
        tgt = args.get("target", "")
        if not isinstance(tgt, str) or not tgt.strip():
            return "what should I pour it into?"
        names = [n for n in match_objects(sim, tgt) if n != sim.held]
        if not names:
            return f"I can't see a {norm(tgt)}"
        x, y, _ = sim.pose()
        names.sort(key=lambda n: float(np.hypot(*(sim.object_pos(n)[:2] - (x, y)))))
        plan = _pour_plan(sim, names[0])
        if isinstance(plan, str):
            return plan
        return pour(sim, names[0], *plan)
    if action == "status":
        return _nothing()
    return f"I don't know how to {action or 'do that'}"


def _nothing():
    return
    yield  # pragma: no cover


_SUPERLATIVE_KEYS = {"heaviest": ("mass", True), "lightest": ("mass", False), "biggest": ("volume", True),
                     "largest": ("volume", True), "smallest": ("volume", False), "thinnest": ("thin", False),
                     "tallest": ("height", True), "leftmost": ("left", True), "rightmost": ("left", False)}


def _described(args: dict) -> bool:
    return any(args.get(k) for k in ("superlative", "category", "source", "relation"))


def select_objects(sim: HomeSim, args: dict):
    """The objects a description fits, as the robot sees them now (best first), or why none does:
    category, where (furniture or room), a superlative by mass or size or side (as the robot looks), a relation
    to another object. `count` says how many are wanted (default 1)."""
    from .layout import room_of
    src = norm(args.get("source") or "")
    cat = norm(args.get("category") or "")
    kind = norm(args.get("object") or "")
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
    rel, ref = norm(args.get("relation") or ""), norm(args.get("reference") or "")
    if rel and ref:
        refs = match_objects(sim, ref)
        if not refs:
            return f"I can't see a {ref}"
        cands = _related_objects(sim, [c for c in cands if c != refs[0]], refs[0], rel)
        if not cands:
            return f"I can't see anything {rel.replace('_', ' ')} the {ref}"
    if not cands:
        return f"I can't see any {cat or 'object'}{where}"
    sup = norm(args.get("superlative") or "")
    if sup in _SUPERLATIVE_KEYS:
        what, most = _SUPERLATIVE_KEYS[sup]
        x, y, yaw = sim.pose()
        left = (-math.sin(yaw), math.cos(yaw))

        def key(n):
            if what == "mass":
                return float(sim.model.body_mass[sim.obj_body[n]])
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
    count = args.get("count") or 1
    try:
        count = max(1, int(count))
    except (TypeError, ValueError):
        count = 1
    return cands[:count]


def _related_objects(sim: HomeSim, cands: list[str], ref: str, rel: str) -> list[str]:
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


def see_objects(sim: HomeSim, names: list[str], args: dict):
    """Look at the objects a description picked out and say which they are."""
    for n in names:
        seen = yield from _scan(sim, n)
        if not seen:
            return "failed", f"I couldn't see the {n}", ""
    what = " and ".join(f"the {n}" for n in names)
    sup = norm(args.get("superlative") or "")
    if sup:
        said = f"The {sup} {'one is' if len(names) == 1 else 'ones are'} {what}."
    else:
        said = f"I see {what}."
    return "succeeded", said, said


def _nav_target(sim: HomeSim, kind: str, name: str):
    """(x, y, yaw or None, path) for a location, or a reason."""
    s = sim.settings
    if kind == "place":
        x, y, yaw = sim.places[name]
        path = _plan_to(sim, x, y)
        if path is None:
            return f"I can't find a way to the {name}"
        return x, y, math.radians(yaw), path
    if kind == "furniture":
        f = sim.furniture[name]
        rx, ry, _ = sim.pose()
        field = _user_field(sim)
        cands = []
        for sx, sy in ((f.x + f.hx, f.y), (f.x - f.hx, f.y), (f.x, f.y + f.hy), (f.x, f.y - f.hy)):
            for c in _stand_candidates(sim, sx, sy, name, "r", field):
                cands.append((math.hypot(c[0] - rx, c[1] - ry), c))
        for _, (cx, cy, yaw, _) in sorted(cands):
            path = _plan_to(sim, cx, cy)
            if path is not None:
                return cx, cy, yaw, path
        return f"I can't find a way to the {name}"
    if kind == "object":
        plan = _pick_plan(sim, name)
        if isinstance(plan, str):
            p = sim.object_pos(name)
            path = None
            for a in np.linspace(0, 2 * math.pi, 12, endpoint=False):
                cx, cy = p[0] + 0.7 * math.cos(a), p[1] + 0.7 * math.sin(a)
                if sim.grid.clearance_at(cx, cy) >= sim.inflation:
                    path = _plan_to(sim, cx, cy)
                    if path:
                        return cx, cy, math.atan2(p[1] - cy, p[0] - cx), path
            return f"I can't find a way to the {name}"
        (cx, cy, yaw), path = plan
        return cx, cy, yaw, path
    # the user or a person: stand give_distance away (further when that is inside furniture), facing them
    ux, uy, _ = sim.user_pose() if kind == "user" else sim.people.pose(name)
    rx, ry, _ = sim.pose()
    field = _user_field(sim)
    base = math.atan2(ry - uy, rx - ux)
    for dist in (s.give_distance, s.give_distance + 0.3, s.give_distance + 0.6):
        for k in range(12):
            a = base + (k + 1) // 2 * (math.pi / 6) * (1 if k % 2 else -1)
            cx, cy = ux + dist * math.cos(a), uy + dist * math.sin(a)
            if sim.grid.clearance_at(cx, cy, field) >= sim.inflation:
                path = _plan_to(sim, cx, cy)
                if path:
                    return cx, cy, math.atan2(uy - cy, ux - cx), path
    return "I can't find a way to you" if kind == "user" else f"I can't find a way to {name.title()}"


def _walk_goal(sim: HomeSim, dest, who: str):
    """Where a person walks to for a destination (a place, furniture or the user), or a reason."""
    if not isinstance(dest, str) or not dest.strip():
        return "where are they going?"
    r = resolve_location(sim, dest)
    if r is None or r[0] in ("object", "person"):
        return f"I don't know where the {norm(dest)} is"
    kind, name = r
    if kind == "place":
        return sim.places[name][:2]
    if kind == "user":
        ux, uy, _ = sim.user_pose()
        return ux + 0.7, uy
    f = sim.furniture[name]
    field = sim.obstacle_field(skip=who)
    px, py, _ = sim.people.pose(who)
    best = None
    for a in np.linspace(0, 2 * math.pi, 16, endpoint=False):
        cx = f.x + math.cos(a) * (f.hx + 0.45)
        cy = f.y + math.sin(a) * (f.hy + 0.45)
        if sim.grid.clearance_at(cx, cy, field) >= sim.settings.person_radius + 0.05:
            d = math.hypot(cx - px, cy - py)
            if best is None or d < best[0]:
                best = (d, (cx, cy))
    return best[1] if best else f"there is no room for {who.title()} at the {name}"


def find_people(sim: HomeSim, name: str = "", room: str = "", location: str = "", posture: str = "",
                gesture: str = "", gender: str = "") -> list[str]:
    """The people who fit a description (every field that is given)."""
    from .layout import room_of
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
            f"in the {desc['room']}" if desc.get("room") else "", f"at the {desc['location']}" if desc.get("location") else ""]
    return ", ".join(b for b in bits if b) or "here"


def describe_person(sim: HomeSim, name: str) -> str:
    """ "Robin is sitting at the sofa in the living room" """
    from .layout import room_of
    p = sim.people.people[name]
    near = sim.near(p.x, p.y)
    where = (f"at the {near} " if near else "") + f"in the {room_of(p.x, p.y)}"
    how = p.posture + (f" and {p.gesture}" if p.gesture else "")
    return f"{name.title()} is {how} {where}"


# ---- motion primitives (sub-generators) --------------------------------------

def wait(sim: HomeSim, seconds: float):
    """Hold still for a while."""
    for _ in range(max(1, int(round(seconds / sim.control_dt)))):
        sim.cmd[:] = 0.0
        yield None


def arm_to(sim: HomeSim, side: str, q7, duration: float):
    """Joint-space interpolation of one arm (6 joints) and the waist to q7."""
    q0 = np.concatenate([sim.arm_q[side], [sim.waist_q]])
    q1 = np.asarray(q7, dtype=float)
    n = max(1, int(round(duration / sim.control_dt)))
    for k in range(1, n + 1):
        t = k / n
        t = t * t * (3 - 2 * t)  # smoothstep: gentle start and stop
        q = q0 + (q1 - q0) * t
        sim.arm_q[side] = q[:6].copy()
        sim.waist_q = float(q[6])
        sim.cmd[:] = 0.0
        yield None
    for _ in range(8):  # let the position servos settle
        yield None


def head_to(sim: HomeSim, pan: float, tilt: float, duration: float = 0.4):
    """Move the head to (pan, tilt) radians."""
    p0 = sim.head.copy()
    p1 = np.array([np.clip(pan, -1.7, 1.7), np.clip(tilt, -0.65, 1.0)])
    n = max(1, int(round(duration / sim.control_dt)))
    for k in range(1, n + 1):
        sim.head = p0 + (p1 - p0) * k / n
        yield None


def _head_angles(sim: HomeSim, target) -> tuple[float, float]:
    """Pan (relative to the base) and tilt to look at a world point."""
    x, y, yaw = sim.pose()
    eye_z = sim.data.site_xpos[sim.eye_site][2]
    dx, dy = target[0] - x, target[1] - y
    pan = math.atan2(dy, dx) - yaw
    pan = math.atan2(math.sin(pan), math.cos(pan))
    tilt = math.atan2(eye_z - target[2], math.hypot(dx, dy))
    return pan, tilt


def carry_pose(sim: HomeSim, side: str, z: float = 0.95):
    """Arm joints that hold the hand close in front of the chest at height z."""
    x, y, yaw = sim.pose()
    lat = -SHOULDER_Y if side == "r" else SHOULDER_Y
    c, s = math.cos(yaw), math.sin(yaw)
    tgt = (x + 0.32 * c - lat * s, y + 0.32 * s + lat * c, z)
    q, err = sim.ik[side].solve(sim.data.qpos, np.array(tgt), use_waist=False, seeds=SEEDS)
    q[6] = 0.0
    return q


def stow(sim: HomeSim, duration: float = 0.8):
    """Arms to their travel pose: the holding arm carries, the free arms hang."""
    for side in ("r", "l"):
        if sim.held and side == sim.held_side:
            q = carry_pose(sim, side)
        else:
            q = REST
            sim.fingers[side] = 0.02
        cur = np.concatenate([sim.arm_q[side], [sim.waist_q]])
        if np.abs(cur - q).max() > 0.05:
            yield from arm_to(sim, side, q, duration)


def turn_to(sim: HomeSim, yaw_goal: float, tol: float):
    """Rotate in place to an (unwrapped-equivalent) absolute yaw."""
    _, _, yaw = sim.pose()
    goal = yaw + math.atan2(math.sin(yaw_goal - yaw), math.cos(yaw_goal - yaw))
    return (yield from rotate_by(sim, goal - yaw, tol))


def rotate_by(sim: HomeSim, angle: float, tol: float, label: str = ""):
    s = sim.settings
    _, _, y0 = sim.pose()
    goal = y0 + angle
    t_end = sim.time + abs(angle) / 0.3 + 5.0
    while sim.time < t_end:
        _, _, yaw = sim.pose()
        err = goal - yaw
        wz = sim.data.qvel[sim.vyaw_i]
        if abs(err) < tol and abs(wz) < 0.05:
            sim.cmd[:] = 0.0
            return True
        rate = min(s.max_yaw_rate, math.sqrt(2 * s.max_yaw_accel * 0.8 * abs(err)), 3.0 * abs(err) + 0.02)
        sim.cmd[:] = (0.0, 0.0, math.copysign(rate, err))
        yield (1.0 - abs(err) / max(abs(angle), 1e-6), label)
    sim.cmd[:] = 0.0
    return False


def drive_path(sim: HomeSim, path, final_yaw, label: str):
    """Pure pursuit along `path`, a holonomic final approach, then the final heading.

    Returns (ok, reason). Replans when the safety layer stops the base.
    """
    s = sim.settings
    pts = np.array(path, dtype=float)
    goal = pts[-1]
    total = max(float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))), 1e-6)
    t_end = sim.time + total / 0.25 + 25.0
    blocked_since = None
    replans = 0
    while sim.time < t_end:
        x, y, yaw = sim.pose()
        rem_vec = goal - (x, y)
        dist_goal = float(np.hypot(*rem_vec))
        if dist_goal < s.position_tolerance and sim.speed() < 0.05:
            break
        # progress along the path: nearest segment point
        seg_a, seg_b = pts[:-1], pts[1:]
        ab = seg_b - seg_a
        L2 = np.maximum((ab ** 2).sum(axis=1), 1e-12)
        t = np.clip(((np.array([x, y]) - seg_a) * ab).sum(axis=1) / L2, 0, 1)
        proj = seg_a + ab * t[:, None]
        i = int(np.argmin(np.hypot(*(proj - (x, y)).T)))
        # the lookahead point
        look = s.pursuit_lookahead
        p = proj[i]
        k = i
        remaining = float(np.hypot(*(pts[i + 1] - p)))
        while remaining < look and k + 1 < len(pts) - 1:
            k += 1
            remaining += float(np.hypot(*(pts[k + 1] - pts[k])))
        seg_len = float(np.hypot(*(pts[k + 1] - pts[k])))
        over = remaining - look
        tgt = pts[k + 1] - (pts[k + 1] - pts[k]) / max(seg_len, 1e-9) * max(over, 0.0) if over > 0 else pts[k + 1]
        path_left = float(np.hypot(*(pts[i + 1] - p))) + float(
            np.sum(np.linalg.norm(np.diff(pts[i + 1:], axis=0), axis=1))) if i + 1 < len(pts) else 0.0
        c, sn = math.cos(yaw), math.sin(yaw)
        if path_left < 0.4 or dist_goal < 0.4:
            # holonomic final approach: straight to the goal, turning on the way
            ex = c * rem_vec[0] + sn * rem_vec[1]
            ey = -sn * rem_vec[0] + c * rem_vec[1]
            v = min(s.max_speed, 1.5 * dist_goal, math.sqrt(2 * s.max_accel * 0.7 * dist_goal))
            n = max(dist_goal, 1e-9)
            wz = 0.0
            if final_yaw is not None:
                wz = float(np.clip(2.0 * math.atan2(math.sin(final_yaw - yaw), math.cos(final_yaw - yaw)), -1, 1))
            sim.cmd[:] = (v * ex / n, v * ey / n, wz)
        else:
            dx, dy = tgt[0] - x, tgt[1] - y
            alpha = math.atan2(-sn * dx + c * dy, c * dx + sn * dy)
            slow = min(1.0, math.sqrt(2 * s.max_accel * 0.7 * path_left) / s.max_speed)
            if abs(alpha) > 0.7:
                sim.cmd[:] = (0.0, 0.0, math.copysign(min(s.max_yaw_rate, 2.5 * abs(alpha)), alpha))
            else:
                v = s.max_speed * slow * max(0.2, math.cos(alpha) ** 2)
                sim.cmd[:] = (v, 0.0, 2.5 * alpha)
        if sim.blocked:
            blocked_since = blocked_since if blocked_since is not None else sim.time
            if sim.time - blocked_since > 1.0:
                if replans >= 3:
                    sim.cmd[:] = 0.0
                    return False, "something is in the way"
                replans += 1
                new = _plan_to(sim, float(goal[0]), float(goal[1]))
                if new is None:
                    sim.cmd[:] = 0.0
                    return False, "something is in the way"
                pts = np.array(new, dtype=float)
                sim.stats["planned_path"] = [tuple(map(float, q)) for q in pts]
                blocked_since = None
        else:
            blocked_since = None
        yield (min(1.0, 1.0 - path_left / total), label)
    else:
        sim.cmd[:] = 0.0
        return False, "I got stuck on the way"
    sim.cmd[:] = 0.0
    if final_yaw is not None:
        ok = yield from turn_to(sim, final_yaw, math.radians(s.yaw_tolerance_deg))
        if not ok:
            return False, "I couldn't turn to the final heading"
    return True, ""


def go(sim: HomeSim, x, y, yaw, path, label: str):
    """Stow the arms and drive a planned path. Returns (ok, reason)."""
    yield from stow(sim)
    yield from head_to(sim, 0.0, 0.35)
    sim.stats["planned_path"] = [tuple(map(float, q)) for q in path]
    ok, reason = yield from drive_path(sim, path, yaw, label)
    return ok, reason


# ---- skills -----------------------------------------------------------------

def navigate(sim: HomeSim, resolved, target, found_person: bool = False):
    kind, name = resolved
    x, y, yaw, path = target
    label = "you" if kind == "user" else name.title() if kind == "person" else f"the {name}"
    ok, reason = yield from go(sim, x, y, yaw, path, f"going to {label}")
    if not ok:
        return "failed", reason, ""
    if found_person:  # what was found is the answer: "Robin is sitting at the sofa in the living room"
        return "succeeded", describe_person(sim, name), f"I found {label}"
    return "succeeded", "", f"I'm at {label}"


def move(sim: HomeSim, target, yaw0: float, direction: str, dist: float):
    s = sim.settings
    tx, ty = target
    x0, y0, _ = sim.pose()
    t_end = sim.time + dist / 0.2 + 10.0
    while sim.time < t_end:
        x, y, yaw = sim.pose()
        ex, ey = tx - x, ty - y
        e = math.hypot(ex, ey)
        if e < 0.01 and sim.speed() < 0.03:
            sim.cmd[:] = 0.0
            return "succeeded", "", f"moved {dist:.2f} m {direction}"
        c, sn = math.cos(yaw), math.sin(yaw)
        v = min(s.max_speed, 2.0 * e, math.sqrt(2 * s.max_accel * 0.7 * e))
        bx, by = c * ex + sn * ey, -sn * ex + c * ey
        sim.cmd[:] = (v * bx / max(e, 1e-9), v * by / max(e, 1e-9), 2.0 * (yaw0 - yaw))
        if sim.blocked:
            done = math.hypot(x - x0, y - y0)
            yield from wait(sim, 0.3)
            return "failed", f"something is in the way, I stopped after {done:.1f} m", ""
        yield (1.0 - e / dist, f"moving {direction}")
    sim.cmd[:] = 0.0
    return "failed", "I couldn't finish the move", ""


def turn(sim: HomeSim, angle: float):
    ok = yield from rotate_by(sim, angle, math.radians(1.0), "turning")
    if not ok:
        return "failed", "I couldn't finish the turn", ""
    return "succeeded", "", f"turned {math.degrees(abs(angle)):.0f} degrees {'left' if angle > 0 else 'right'}"


def pick(sim: HomeSim, name: str, stand, path, side: str = "r"):
    cx, cy, yaw = stand
    ok, reason = yield from go(sim, cx, cy, yaw, path, f"going to the {name}")
    if not ok:
        return "failed", reason, ""
    p = sim.object_pos(name)
    support = sim.support_of(name)
    top = sim.furniture[support].top if support in sim.furniture else 0.0
    pan, tilt = _head_angles(sim, p)
    yield from head_to(sim, pan, tilt)
    for zg in _grasp_heights(sim, name, p):
        q_pre, _ = _ik(sim, side, sim.data.qpos, (p[0], p[1], zg + 0.12), tol=0.02)
        q_at, _ = _ik(sim, side, sim.data.qpos, (p[0], p[1], zg))
        if q_pre is not None and q_at is not None:
            break
    else:
        return "failed", f"the {name} is out of reach", ""
    sim.fingers[side] = 0.1
    yield from arm_to(sim, side, q_pre, 1.2)
    yield from arm_to(sim, side, q_at, 0.8)
    # close until both fingers touch the object, then the grasp weld holds it
    grip = False
    for _ in range(int(1.5 / sim.control_dt)):
        a, b = sim.finger_contacts(name, side)
        if a and b:
            grip = True
            break
        sim.fingers[side] = max(0.0, sim.fingers[side] - 0.12 * sim.control_dt)
        yield (0.6, f"grasping the {name}")
    if not grip:
        sim.fingers[side] = 0.1
        yield from arm_to(sim, side, q_pre, 0.6)
        yield from stow(sim)
        return "failed", f"I couldn't get a grip on the {name}", ""
    hand = f"{side}_hand"
    sim.set_weld(hand, name, True)
    qf = sim.data.qpos[sim.q_finger[side]]
    sim.fingers[side] = max(0.0, float(np.mean(qf)) - 0.003)
    sim.held, sim.held_side = name, side
    q_up, _ = _ik(sim, side, sim.data.qpos, (p[0], p[1], zg + 0.17), tol=0.03)
    if q_up is not None:
        yield from arm_to(sim, side, q_up, 0.8)
    a, b = sim.finger_contacts(name, side)
    lifted = sim.object_pos(name)[2] - sim.objects[name].half_height - top
    if lifted < 0.05:
        sim.set_weld(hand, name, False)
        sim.held = ""
        sim.fingers[side] = 0.1
        return "failed", f"I couldn't lift the {name}", ""
    q_carry = carry_pose(sim, side, max(0.95, top + 0.25))
    yield from arm_to(sim, side, q_carry, 0.8)
    return "succeeded", "", f"I have the {name}"


POUR_ABOVE = 0.2  # m above the container's centre where the held object is tipped


def _pour_plan(sim: HomeSim, target: str):
    """(stand pose, path) from which the held object reaches above `target`, or a reason."""
    p = sim.object_pos(target)
    on = sim.support_of(target)
    furn = on if on in sim.furniture else None
    side = sim.held_side
    field = _user_field(sim)
    for cx, cy, yaw, _ in _stand_candidates(sim, p[0], p[1], furn, side, field):
        q, _ = _ik(sim, side, _base_qpos(sim, cx, cy, yaw), (p[0], p[1], p[2] + POUR_ABOVE), tol=0.03)
        if q is None:
            continue
        path = _plan_to(sim, cx, cy)
        if path is not None:
            return (cx, cy, yaw), path
    return f"I can't reach above the {target}"


def pour(sim: HomeSim, target: str, stand, path):
    """Go to the container, hold the object above it and tip it (an arm motion: the home has no liquids)."""
    name, side = sim.held, sim.held_side
    cx, cy, yaw = stand
    ok, reason = yield from go(sim, cx, cy, yaw, path, f"taking the {name} to the {target}")
    if not ok:
        return "failed", reason, ""
    p = sim.object_pos(target)
    # the hand goes where the held object's centre ends up above the container
    site = sim.data.site_xpos[sim.grasp_site[side]].copy()
    off = site - sim.object_pos(name)
    q, _ = _ik(sim, side, sim.data.qpos, (p[0] + off[0], p[1] + off[1], p[2] + POUR_ABOVE + off[2]), tol=0.03)
    if q is None:
        return "failed", f"I can't reach above the {target}", ""
    yield from head_to(sim, *_head_angles(sim, p))
    yield from arm_to(sim, side, q, 1.0)
    tipped = q.copy()
    tipped[4] -= 1.3  # wrist pitch: the held object tips over the container (about 70 degrees)
    yield from arm_to(sim, side, tipped, 0.8)
    yield from wait(sim, 1.0)
    yield from arm_to(sim, side, q, 0.8)
    yield from stow(sim)
    return "succeeded", "", f"I poured the {name} into the {target}"


def place(sim: HomeSim, furn: str, spot, stand, path):
    name, side = sim.held, sim.held_side
    cx, cy, yaw = stand
    ok, reason = yield from go(sim, cx, cy, yaw, path, f"taking the {name} to the {furn}")
    if not ok:
        return "failed", reason, ""
    f = sim.furniture[furn]
    site = sim.data.site_xpos[sim.grasp_site[side]]
    offset = float(site[2] - (sim.object_pos(name)[2] - sim.objects[name].half_height))
    z = f.top + offset + 0.015
    q_above, _ = _ik(sim, side, sim.data.qpos, (spot[0], spot[1], z + 0.1), tol=0.03)
    q_down = None
    for dz in RELEASE_DZ:  # low on a low table: let go a little higher (keys onto the sofa)
        q_down, _ = _ik(sim, side, sim.data.qpos, (spot[0], spot[1], z + dz), tol=0.03)
        if q_down is not None:
            break
    if q_above is None or q_down is None:
        return "failed", f"I can't reach the {furn}", ""
    # the hand comes in and goes out above the surface, on the robot's side of the spot: swung straight from the
    # carry pose it can bump what it holds into the edge of a high shelf, and dropping from above the object it
    # would sweep a round one (the apple) off the table
    d = math.hypot(cx - spot[0], cy - spot[1]) or 1.0
    back = min(0.2, d) / d
    q_back, _ = _ik(sim, side, sim.data.qpos, (spot[0] + (cx - spot[0]) * back, spot[1] + (cy - spot[1]) * back,
                                               z + 0.12), tol=0.05)
    if q_back is not None:
        yield from arm_to(sim, side, q_back, 0.8)
    yield from arm_to(sim, side, q_above, 0.8 if q_back is not None else 1.2)
    yield from arm_to(sim, side, q_down, 0.8)
    sim.set_weld(f"{side}_hand", name, False)
    sim.fingers[side] = 0.1
    sim.held = ""
    yield from wait(sim, 0.4)
    yield from arm_to(sim, side, q_above, 0.6)
    if q_back is not None:
        yield from arm_to(sim, side, q_back, 0.5)
    yield from stow(sim)
    if sim.support_of(name) != furn:
        return "failed", f"the {name} didn't stay on the {furn}", ""
    return "succeeded", "", f"I put the {name} on the {furn}"


def _hand_of(sim: HomeSim, who: str) -> np.ndarray:
    return sim.data.xpos[sim.user_hand_body].copy() if who == "user" else sim.people.hand(who)


def give(sim: HomeSim, who: str = "user"):
    name, side = sim.held, sim.held_side
    kind = "user" if who == "user" else "person"
    target = _nav_target(sim, kind, who)
    if isinstance(target, str):
        return "failed", target, ""
    # stand so the holding hand reaches the receiver's hand
    hand = _hand_of(sim, who)
    ux, uy, _ = sim.user_pose() if who == "user" else sim.people.pose(who)
    rx, ry, _ = sim.pose()
    field = _user_field(sim)
    best = None
    for a in np.linspace(0, 2 * math.pi, 16, endpoint=False):
        fx, fy = math.cos(a), math.sin(a)
        rgt = (fy, -fx)
        lat = -SHOULDER_Y if side == "r" else SHOULDER_Y  # the holding shoulder lines up with the hand
        cx, cy = hand[0] - fx * 0.42 + rgt[0] * lat, hand[1] - fy * 0.42 + rgt[1] * lat
        if math.hypot(cx - ux, cy - uy) < 0.65 or sim.grid.clearance_at(cx, cy, field) < sim.inflation:
            continue
        d = math.hypot(cx - rx, cy - ry)
        if best is None or d < best[0]:
            best = (d, cx, cy, a)
    if best is not None:
        path = _plan_to(sim, best[1], best[2])
        if path is not None:
            target = (best[1], best[2], best[3], path)
    x, y, yaw, path = target
    ok, reason = yield from go(sim, x, y, yaw, path, "coming to you" if who == "user" else f"going to {who.title()}")
    if not ok:
        return "failed", reason, ""
    hand = _hand_of(sim, who)
    yield from head_to(sim, *_head_angles(sim, hand))
    site = sim.data.site_xpos[sim.grasp_site[side]].copy()
    obj = sim.object_pos(name)
    goal_obj = hand + (0.0, 0.0, 0.05 + sim.objects[name].half_height)
    q, err = sim.ik[side].solve(sim.data.qpos, goal_obj + (site - obj), seeds=SEEDS)
    yield from arm_to(sim, side, q, 1.2)
    near = float(np.linalg.norm(sim.object_pos(name) - goal_obj))
    if near < 0.15:
        # hand-over: the receiver's hand takes the object (weld to their hand), the robot lets go
        sim.set_weld(f"{side}_hand", name, False)
        if who == "user":
            sim.set_weld("user_hand", name, True)
            sim.user_has.add(name)
        else:
            sim.set_weld(sim.people.hand_weld_body(who), name, True)
            sim.people.people[who].carrying.add(name)
        sim.fingers[side] = 0.1
        sim.held = ""
        yield from wait(sim, 0.3)
        yield from stow(sim)
        return "succeeded", "", f"here is the {name}"
    # out of the receiver's reach: keep holding it out, close to them
    whom = "you" if who == "user" else who.title()
    return "succeeded", f"I'm holding the {name} out for {whom}", f"here is the {name}"


GESTURE_KEYS = {
    "wave": [(0.6, [-2.7, -0.3, 0, -0.6, 0, 0]), (0.3, [-2.7, -0.3, 0, -1.2, 0, 0]),
             (0.3, [-2.7, -0.3, 0, -0.5, 0, 0]), (0.3, [-2.7, -0.3, 0, -1.2, 0, 0]),
             (0.3, [-2.7, -0.3, 0, -0.5, 0, 0]), (0.6, [0, 0, 0, 0, 0, 0])],
    "point": [(0.7, [-1.5, -0.1, 0, 0, 0, 0]), (1.0, [-1.5, -0.1, 0, 0, 0, 0]), (0.7, [0, 0, 0, 0, 0, 0])],
}


def gesture(sim: HomeSim, name: str):
    side = "l" if sim.held and sim.held_side == "r" else "r"
    if name in GESTURE_KEYS:
        for dur, q in GESTURE_KEYS[name]:
            q = np.array(q, dtype=float)
            if side == "l":
                q[1] = -q[1]
            yield from arm_to(sim, side, np.concatenate([q, [sim.waist_q]]), dur)
    elif name == "nod":
        for tilt in (0.45, 0.0, 0.45, 0.0):
            yield from head_to(sim, sim.head[0], tilt, 0.3)
    elif name == "bow":
        q = np.concatenate([sim.arm_q[side], [0.6]])
        yield from arm_to(sim, side, q, 0.8)
        yield from wait(sim, 0.5)
        yield from arm_to(sim, side, np.concatenate([sim.arm_q[side], [0.0]]), 0.8)
    return "succeeded", "", f"{name}"


def _target_point(sim: HomeSim, resolved) -> np.ndarray:
    kind, name = resolved
    if kind == "user":
        ux, uy, _ = sim.user_pose()
        return np.array([ux, uy, 1.55])
    if kind == "object":
        return sim.object_pos(name)
    if kind == "furniture":
        f = sim.furniture[name]
        return np.array([f.x, f.y, f.top])
    x, y, _ = sim.places[name]
    return np.array([x, y, 0.8])


def look_at(sim: HomeSim, resolved):
    p = _target_point(sim, resolved)
    pan, tilt = _head_angles(sim, p)
    if abs(pan) > math.radians(80):  # beyond a comfortable neck twist: turn the body too
        yield from rotate_by(sim, pan, math.radians(3), "turning to look")
        pan, tilt = _head_angles(sim, p)
    yield from head_to(sim, pan, tilt, 0.5)
    yield from wait(sim, 0.2)
    label = "you" if resolved[0] == "user" else f"the {resolved[1]}"
    return "succeeded", "", f"looking at {label}"


def follow(sim: HomeSim, duration: float, who: str = "user", goal: tuple[float, float] | None = None):
    """Keep follow_distance behind the user or a person. With a goal, the person walks there (waiting while the
    robot falls far behind) and the skill ends when they have arrived with the robot behind them."""
    s = sim.settings
    t_end = sim.time + duration
    yield from stow(sim)
    label = "you" if who == "user" else who.title()
    route: list = []
    if goal is not None:
        px, py, _ = sim.people.pose(who)
        path = sim.grid.plan((px, py), goal, s.person_radius + 0.05, s.person_radius + 0.3,
                             sim.obstacle_field(skip=who))
        if path is None:
            return "failed", f"{label} can't get there from here", ""
        route = [tuple(map(float, q)) for q in path[1:]]
    plan_t = -1e9
    pts = None
    arrived_t = None
    while sim.time < t_end:
        x, y, yaw = sim.pose()
        ux, uy, _ = sim.user_pose() if who == "user" else sim.people.pose(who)
        d = math.hypot(ux - x, uy - y)
        if goal is not None:
            # they walk on while the robot keeps up, and wait for it when it falls behind
            person = sim.people.people[who]
            if d > 3.0 and person.walking:
                route = person.path + route if not route else route
                sim.people.stop(who)
            elif d <= 2.5 and route:
                sim.people.walk(who, route, s.person_speed)
                route = []
            if not person.walking and not route:
                arrived_t = sim.time if arrived_t is None else arrived_t
                if d < s.follow_distance + 0.5 or sim.time - arrived_t > 15.0:
                    sim.cmd[:] = 0.0
                    if d < s.follow_distance + 0.5:
                        return "succeeded", "", f"I followed {label}"
                    return "failed", f"I lost {label}", ""
        face = math.atan2(uy - y, ux - x)
        if d < s.follow_distance + 0.2:
            sim.cmd[:] = (0.0, 0.0, float(np.clip(2.0 * math.atan2(math.sin(face - yaw), math.cos(face - yaw)), -1, 1)))
            pts = None
        else:
            if pts is None or sim.time - plan_t > 0.5:
                gx = ux - (ux - x) / d * s.follow_distance
                gy = uy - (uy - y) / d * s.follow_distance
                new = _plan_to(sim, gx, gy)
                plan_t = sim.time
                if new is not None:
                    pts = np.array(new, dtype=float)
                    sim.stats["planned_path"] = [tuple(map(float, q)) for q in pts]
            if pts is not None and len(pts) >= 2:
                # pursue the point ~0.45 m ahead on the path
                tgt = pts[-1]
                for q in pts[1:]:
                    if math.hypot(q[0] - x, q[1] - y) > s.pursuit_lookahead:
                        tgt = q
                        break
                dx, dy = tgt[0] - x, tgt[1] - y
                c, sn = math.cos(yaw), math.sin(yaw)
                alpha = math.atan2(-sn * dx + c * dy, c * dx + sn * dy)
                v = 0.0 if abs(alpha) > 0.7 else min(s.max_speed, 0.8 * (d - s.follow_distance)) * math.cos(alpha)
                sim.cmd[:] = (max(v, 0.0), 0.0, float(np.clip(2.5 * alpha, -s.max_yaw_rate, s.max_yaw_rate)))
            else:
                sim.cmd[:] = 0.0
        yield (1.0 - (t_end - sim.time) / duration, f"following {label}")
    sim.cmd[:] = 0.0
    if goal is not None:
        sim.people.stop(who)
        return "failed", f"{label} didn't get there in time", ""
    return "succeeded", "", f"I followed {label} for {duration:g} s"


def guide(sim: HomeSim, who: str, resolved, target):
    """Lead a person to a place: go to them if they are not close, then drive there with them walking
    guide_distance behind along the robot's track; at the end they step up beside the robot."""
    s = sim.settings
    label = who.title()
    px, py, _ = sim.people.pose(who)
    rx, ry, _ = sim.pose()
    if math.hypot(px - rx, py - ry) > 2.0:
        t = _nav_target(sim, "person", who)
        if isinstance(t, str):
            return "failed", t, ""
        ok, reason = yield from go(sim, *t, f"going to {label}")
        if not ok:
            return "failed", reason, ""
        target = _nav_target(sim, *resolved)
        if isinstance(target, str):
            return "failed", target, ""
    x, y, yaw, path = target
    trail = [sim.pose()[:2]]
    person = sim.people.people[who]

    def lead():  # the person walks along the track the robot left, guide_distance behind it
        rxy = sim.pose()[:2]
        if math.hypot(rxy[0] - trail[-1][0], rxy[1] - trail[-1][1]) > 0.05:
            trail.append(rxy)
        along, j = 0.0, len(trail) - 1
        while j > 0 and along < s.guide_distance:
            along += math.hypot(trail[j][0] - trail[j - 1][0], trail[j][1] - trail[j - 1][1])
            j -= 1
        if along < s.guide_distance:
            return
        k = min(range(len(trail)), key=lambda i: math.hypot(trail[i][0] - person.x, trail[i][1] - person.y))
        if k <= j:
            sim.people.walk(who, trail[k:j + 1], s.max_speed + 0.1)

    where = "you" if resolved[0] == "user" else resolved[1].title() if resolved[0] == "person" else f"the {resolved[1]}"
    gen = go(sim, x, y, yaw, path, f"taking {label} to {where}")
    while True:
        try:
            out = next(gen)
        except StopIteration as done:
            ok, reason = done.value
            break
        lead()
        yield out
    if not ok:
        sim.people.stop(who)
        return "failed", reason, ""
    # at the destination: they come up beside the robot, on the side that is free
    from .layout import room_of
    rx, ry, ryaw = sim.pose()
    room = room_of(rx, ry)
    field = sim.obstacle_field(skip=who)
    field = np.minimum(field, sim.grid.with_disc(rx, ry, s.robot_radius))
    spot = None
    for a in (math.pi / 2, -math.pi / 2, math.pi / 4, -math.pi / 4, 0.0, 3 * math.pi / 4, -3 * math.pi / 4):
        cx, cy = rx + 0.9 * math.cos(ryaw + a), ry + 0.9 * math.sin(ryaw + a)
        if room_of(cx, cy) == room and sim.grid.clearance_at(cx, cy, field) >= s.person_radius + 0.05:
            walk = sim.grid.plan((person.x, person.y), (cx, cy), s.person_radius, s.person_radius + 0.2, field)
            if walk:
                spot = walk
                break
    if spot:
        sim.people.walk(who, spot[1:], s.person_speed)
    t_end = sim.time + 15.0
    while person.walking and sim.time < t_end:
        sim.cmd[:] = 0.0
        yield (1.0, f"waiting for {label}")
    sim.people.stop(who)
    if math.hypot(person.x - rx, person.y - ry) > s.guide_distance + 1.0:
        return "failed", f"{label} didn't keep up", ""
    return "succeeded", "", f"I brought {label} to {where}"


def _scan(sim: HomeSim, name: str):
    """Sweep the head across; True as soon as the object is seen."""
    if sim.visible(name):
        return True
    p = sim.object_pos(name)
    pan, tilt = _head_angles(sim, p)
    for pan_t in (pan, -1.2, -0.6, 0.0, 0.6, 1.2):
        yield from head_to(sim, pan_t, tilt if pan_t == pan else 0.45, 0.3)
        if sim.visible(name):
            return True
    return False


def find(sim: HomeSim, name: str):
    if name == sim.held:
        return "succeeded", f"I'm holding the {name}", f"I'm holding the {name}"
    if name in sim.user_has:
        return "succeeded", f"you have the {name}", f"you have the {name}"
    seen = yield from _scan(sim, name)
    if not seen:
        # search: places nearest to where the object was last seen first (the world model)
        p = sim.object_pos(name)
        cands = []
        for pname, (px, py, _) in sim.places.items():
            cands.append((math.hypot(px - p[0], py - p[1]), "place", pname))
        t = _nav_target(sim, "object", name)
        if not isinstance(t, str):
            cands.append((0.0, "object", name))
        for _, kind, pname in sorted(cands)[:3]:
            target = _nav_target(sim, kind, pname)
            if isinstance(target, str):
                continue
            x, y, _, path = target
            yaw = math.atan2(p[1] - y, p[0] - x)
            ok, _ = yield from go(sim, x, y, yaw, path, f"looking for the {name}")
            if not ok:
                continue
            seen = yield from _scan(sim, name)
            if seen:
                break
    if not seen:
        return "failed", f"I couldn't see the {name} anywhere", ""
    where = where_is(sim, name)
    return "succeeded", where, f"I see it: {where}"
