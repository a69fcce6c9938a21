"""Where the robot can stand to do a thing, and the path there: standing poses, arm reach (IK), the plans of
picking, placing, pouring and going to a location. Pure queries: nothing moves here.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .names import norm, resolve_location

if TYPE_CHECKING:
    from .body import Body

SHOULDER_Y = 0.22


SEEDS = [np.array([-0.8, 0, 0, -0.8, 1.5, 0, 0]), np.array([-0.4, 0, 0, -1.4, 1.9, 0, 0]),
         np.array([-1.0, 0, 0, -0.2, 0.6, 0, 0.4])]


def stand_candidates(sim: Body, ox: float, oy: float, furn: str | None, side: str = "r",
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


def grasp_heights(sim: Body, name: str, pos) -> list[float]:
    """Where the grasp site may go, best first: 4 cm below the top of a tall object, the centre of a low one; a
    flat one low on a low table (the phone on the coffee table) also from up to 3 cm higher, the fingers still
    reach round it."""
    hh = sim.objects[name].half_height
    z = float(pos[2] + max(0.0, hh - 0.04))
    return [z, z + 0.015, z + 0.03] if hh < 0.04 else [z]


def arm_ik(sim: Body, side: str, qpos, target, tol=0.015):
    q, err = sim.ik[side].solve(qpos, np.asarray(target, dtype=float), seeds=SEEDS)
    return (q if err <= tol else None), err


def plan_to(sim: Body, x: float, y: float):
    rx, ry, _ = sim.pose()
    return sim.grid.plan((rx, ry), (x, y), sim.inflation, sim.comfort, sim.obstacle_field())


def pick_plan(sim: Body, name: str, side: str = "r"):
    """(stand pose, path) to grasp `name`, or a reason string."""
    p = sim.object_pos(name)
    on = sim.support_of(name)
    furn = on if on in sim.furniture else None
    field = sim.obstacle_field()
    heights = grasp_heights(sim, name, p)
    for cx, cy, yaw, _ in stand_candidates(sim, p[0], p[1], furn, side, field):
        q0 = sim.joints_at(cx, cy, yaw)
        if all(arm_ik(sim, side, q0, (p[0], p[1], zg))[0] is None for zg in heights):
            continue
        path = plan_to(sim, cx, cy)
        if path is None:
            continue
        return (cx, cy, yaw), path
    return f"the {name} is out of reach"


RELEASE_DZ = (0.0, 0.015, 0.03)  # how far above the surface a held object may be let go, best first


def place_plan(sim: Body, furn: str, side: str = "r"):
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
    field = sim.obstacle_field()
    cands = []
    for sx, sy in spots:
        for c in stand_candidates(sim, sx, sy, furn, side, field)[:1]:
            cands.append((math.hypot(c[0] - rx, c[1] - ry), (sx, sy), c))
    cands.sort(key=lambda t: t[0])
    z = f.top + 0.15
    if sim.held:  # where the hand goes down to (as place() computes it): a low table must be in reach too
        site = sim.grasp_point(sim.held_side or side)
        down = f.top + float(site[2] - (sim.object_pos(sim.held)[2] - sim.objects[sim.held].half_height)) + 0.015
    else:
        down = z
    for _, spot, (cx, cy, yaw, _) in cands[:8]:
        q0 = sim.joints_at(cx, cy, yaw)
        if arm_ik(sim, side, q0, (spot[0], spot[1], z), tol=0.02)[0] is None or \
                all(arm_ik(sim, side, q0, (spot[0], spot[1], down + dz), tol=0.03)[0] is None for dz in RELEASE_DZ):
            continue
        path = plan_to(sim, cx, cy)
        if path is not None:
            return spot, (cx, cy, yaw), path
    return f"I can't reach a free spot on the {furn}"


POUR_ABOVE = 0.2  # m above the container's centre where the held object is tipped


def pour_plan(sim: Body, target: str):
    """(stand pose, path) from which the held object reaches above `target`, or a reason."""
    p = sim.object_pos(target)
    on = sim.support_of(target)
    furn = on if on in sim.furniture else None
    side = sim.held_side
    field = sim.obstacle_field()
    for cx, cy, yaw, _ in stand_candidates(sim, p[0], p[1], furn, side, field):
        q, _ = arm_ik(sim, side, sim.joints_at(cx, cy, yaw), (p[0], p[1], p[2] + POUR_ABOVE), tol=0.03)
        if q is None:
            continue
        path = plan_to(sim, cx, cy)
        if path is not None:
            return (cx, cy, yaw), path
    return f"I can't reach above the {target}"


def nav_target(sim: Body, kind: str, name: str):
    """(x, y, yaw or None, path) for a location, or a reason."""
    s = sim.settings
    if kind == "place":
        x, y, yaw = sim.places[name]
        path = plan_to(sim, x, y)
        if path is None:
            return f"I can't find a way to the {name}"
        return x, y, math.radians(yaw), path
    if kind == "furniture":
        f = sim.furniture[name]
        rx, ry, _ = sim.pose()
        field = sim.obstacle_field()
        cands = []
        for sx, sy in ((f.x + f.hx, f.y), (f.x - f.hx, f.y), (f.x, f.y + f.hy), (f.x, f.y - f.hy)):
            for c in stand_candidates(sim, sx, sy, name, "r", field):
                cands.append((math.hypot(c[0] - rx, c[1] - ry), c))
        for _, (cx, cy, yaw, _) in sorted(cands):
            path = plan_to(sim, cx, cy)
            if path is not None:
                return cx, cy, yaw, path
        return f"I can't find a way to the {name}"
    if kind == "object":
        plan = pick_plan(sim, name)
        if isinstance(plan, str):
            p = sim.object_pos(name)
            path = None
            for a in np.linspace(0, 2 * math.pi, 12, endpoint=False):
                cx, cy = p[0] + 0.7 * math.cos(a), p[1] + 0.7 * math.sin(a)
                if sim.grid.clearance_at(cx, cy) >= sim.inflation:
                    path = plan_to(sim, cx, cy)
                    if path:
                        return cx, cy, math.atan2(p[1] - cy, p[0] - cx), path
            return f"I can't find a way to the {name}"
        (cx, cy, yaw), path = plan
        return cx, cy, yaw, path
    # the user or a person: stand give_distance away (further when that is inside furniture), facing them
    ux, uy, _ = sim.user_pose() if kind == "user" else sim.people.pose(name)
    rx, ry, _ = sim.pose()
    field = sim.obstacle_field()
    base = math.atan2(ry - uy, rx - ux)
    for dist in (s.give_distance, s.give_distance + 0.3, s.give_distance + 0.6):
        for k in range(12):
            a = base + (k + 1) // 2 * (math.pi / 6) * (1 if k % 2 else -1)
            cx, cy = ux + dist * math.cos(a), uy + dist * math.sin(a)
            if sim.grid.clearance_at(cx, cy, field) >= sim.inflation:
                path = plan_to(sim, cx, cy)
                if path:
                    return cx, cy, math.atan2(uy - cy, ux - cx), path
    return "I can't find a way to you" if kind == "user" else f"I can't find a way to {name.title()}"


def walk_goal(sim: Body, dest, who: str):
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
