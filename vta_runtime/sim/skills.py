"""The onboard skills as generators: one `yield` per control tick, `return (status, reason, text)`.

Each skill starts from a goal that `goals.make` has validated and planned (`reach`), moves through the
motion primitives (`motion`) and touches the body only as `Body` allows, so HomeSim's safety layer always
applies.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .layout import room_of
from .motion import arm_to, carry_pose, go, head_angles, head_to, rotate_by, stow, wait
from .names import describe_person, norm, where_is
from .reach import POUR_ABOVE, RELEASE_DZ, SEEDS, SHOULDER_Y, arm_ik, grasp_heights, nav_target, plan_to

if TYPE_CHECKING:
    from .body import Body

def navigate(sim: Body, resolved, target, found_person: bool = False):
    kind, name = resolved
    x, y, yaw, path = target
    label = "you" if kind == "user" else name.title() if kind == "person" else f"the {name}"
    ok, reason = yield from go(sim, x, y, yaw, path, f"going to {label}")
    if not ok:
        return "failed", reason, ""
    if found_person:  # what was found is the answer: "Robin is sitting at the sofa in the living room"
        return "succeeded", describe_person(sim, name), f"I found {label}"
    return "succeeded", "", f"I'm at {label}"


def move(sim: Body, target, yaw0: float, direction: str, dist: float):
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


def turn(sim: Body, angle: float):
    ok = yield from rotate_by(sim, angle, math.radians(1.0), "turning")
    if not ok:
        return "failed", "I couldn't finish the turn", ""
    return "succeeded", "", f"turned {math.degrees(abs(angle)):.0f} degrees {'left' if angle > 0 else 'right'}"


def pick(sim: Body, name: str, stand, path, side: str = "r"):
    cx, cy, yaw = stand
    ok, reason = yield from go(sim, cx, cy, yaw, path, f"going to the {name}")
    if not ok:
        return "failed", reason, ""
    p = sim.object_pos(name)
    support = sim.support_of(name)
    top = sim.furniture[support].top if support in sim.furniture else 0.0
    pan, tilt = head_angles(sim, p)
    yield from head_to(sim, pan, tilt)
    for zg in grasp_heights(sim, name, p):
        q_pre, _ = arm_ik(sim, side, sim.joints(), (p[0], p[1], zg + 0.12), tol=0.02)
        q_at, _ = arm_ik(sim, side, sim.joints(), (p[0], p[1], zg))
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
    sim.grasp(side, name)
    q_up, _ = arm_ik(sim, side, sim.joints(), (p[0], p[1], zg + 0.17), tol=0.03)
    if q_up is not None:
        yield from arm_to(sim, side, q_up, 0.8)
    lifted = sim.object_pos(name)[2] - sim.objects[name].half_height - top
    if lifted < 0.05:
        sim.release(side, name)
        return "failed", f"I couldn't lift the {name}", ""
    q_carry = carry_pose(sim, side, max(0.95, top + 0.25))
    yield from arm_to(sim, side, q_carry, 0.8)
    return "succeeded", "", f"I have the {name}"


def pour(sim: Body, target: str, stand, path):
    """Go to the container, hold the object above it and tip it (an arm motion: the home has no liquids)."""
    name, side = sim.held, sim.held_side
    cx, cy, yaw = stand
    ok, reason = yield from go(sim, cx, cy, yaw, path, f"taking the {name} to the {target}")
    if not ok:
        return "failed", reason, ""
    p = sim.object_pos(target)
    # the hand goes where the held object's centre ends up above the container
    site = sim.grasp_point(side)
    off = site - sim.object_pos(name)
    q, _ = arm_ik(sim, side, sim.joints(), (p[0] + off[0], p[1] + off[1], p[2] + POUR_ABOVE + off[2]), tol=0.03)
    if q is None:
        return "failed", f"I can't reach above the {target}", ""
    yield from head_to(sim, *head_angles(sim, p))
    yield from arm_to(sim, side, q, 1.0)
    tipped = q.copy()
    tipped[4] -= 1.3  # wrist pitch: the held object tips over the container (about 70 degrees)
    yield from arm_to(sim, side, tipped, 0.8)
    yield from wait(sim, 1.0)
    yield from arm_to(sim, side, q, 0.8)
    yield from stow(sim)
    return "succeeded", "", f"I poured the {name} into the {target}"


def place(sim: Body, furn: str, spot, stand, path):
    name, side = sim.held, sim.held_side
    cx, cy, yaw = stand
    ok, reason = yield from go(sim, cx, cy, yaw, path, f"taking the {name} to the {furn}")
    if not ok:
        return "failed", reason, ""
    f = sim.furniture[furn]
    site = sim.grasp_point(side)
    offset = float(site[2] - (sim.object_pos(name)[2] - sim.objects[name].half_height))
    z = f.top + offset + 0.015
    q_above, _ = arm_ik(sim, side, sim.joints(), (spot[0], spot[1], z + 0.1), tol=0.03)
    q_down = None
    for dz in RELEASE_DZ:  # low on a low table: let go a little higher (keys onto the sofa)
        q_down, _ = arm_ik(sim, side, sim.joints(), (spot[0], spot[1], z + dz), tol=0.03)
        if q_down is not None:
            break
    if q_above is None or q_down is None:
        return "failed", f"I can't reach the {furn}", ""
    # the hand comes in and goes out above the surface, on the robot's side of the spot: swung straight from the
    # carry pose it can bump what it holds into the edge of a high shelf, and dropping from above the object it
    # would sweep a round one (the apple) off the table
    d = math.hypot(cx - spot[0], cy - spot[1]) or 1.0
    back = min(0.2, d) / d
    q_back, _ = arm_ik(sim, side, sim.joints(), (spot[0] + (cx - spot[0]) * back, spot[1] + (cy - spot[1]) * back,
                                               z + 0.12), tol=0.05)
    if q_back is not None:
        yield from arm_to(sim, side, q_back, 0.8)
    yield from arm_to(sim, side, q_above, 0.8 if q_back is not None else 1.2)
    yield from arm_to(sim, side, q_down, 0.8)
    sim.release(side, name)
    yield from wait(sim, 0.4)
    yield from arm_to(sim, side, q_above, 0.6)
    if q_back is not None:
        yield from arm_to(sim, side, q_back, 0.5)
    yield from stow(sim)
    if sim.support_of(name) != furn:
        return "failed", f"the {name} didn't stay on the {furn}", ""
    return "succeeded", "", f"I put the {name} on the {furn}"


def _hand_of(sim: Body, who: str) -> np.ndarray:
    return sim.user_hand() if who == "user" else sim.people.hand(who)


def give(sim: Body, who: str = "user"):
    name, side = sim.held, sim.held_side
    kind = "user" if who == "user" else "person"
    target = nav_target(sim, kind, who)
    if isinstance(target, str):
        return "failed", target, ""
    # stand so the holding hand reaches the receiver's hand
    hand = _hand_of(sim, who)
    ux, uy, _ = sim.user_pose() if who == "user" else sim.people.pose(who)
    rx, ry, _ = sim.pose()
    field = sim.obstacle_field()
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
        path = plan_to(sim, best[1], best[2])
        if path is not None:
            target = (best[1], best[2], best[3], path)
    x, y, yaw, path = target
    ok, reason = yield from go(sim, x, y, yaw, path, "coming to you" if who == "user" else f"going to {who.title()}")
    if not ok:
        return "failed", reason, ""
    hand = _hand_of(sim, who)
    yield from head_to(sim, *head_angles(sim, hand))
    site = sim.grasp_point(side)
    obj = sim.object_pos(name)
    goal_obj = hand + (0.0, 0.0, 0.05 + sim.objects[name].half_height)
    q, err = sim.ik[side].solve(sim.joints(), goal_obj + (site - obj), seeds=SEEDS)
    yield from arm_to(sim, side, q, 1.2)
    near = float(np.linalg.norm(sim.object_pos(name) - goal_obj))
    if near < 0.15:
        sim.hand_over(side, name, who)  # the receiver's hand takes the object, the robot lets go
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


def gesture(sim: Body, name: str):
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


def _target_point(sim: Body, resolved) -> np.ndarray:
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


def look_at(sim: Body, resolved):
    p = _target_point(sim, resolved)
    pan, tilt = head_angles(sim, p)
    if abs(pan) > math.radians(80):  # beyond a comfortable neck twist: turn the body too
        yield from rotate_by(sim, pan, math.radians(3), "turning to look")
        pan, tilt = head_angles(sim, p)
    yield from head_to(sim, pan, tilt, 0.5)
    yield from wait(sim, 0.2)
    label = "you" if resolved[0] == "user" else f"the {resolved[1]}"
    return "succeeded", "", f"looking at {label}"


def follow(sim: Body, duration: float, who: str = "user", goal: tuple[float, float] | None = None):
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
    keep = s.follow_distance  # how far behind; closed up once they arrived, so the robot ends in their room too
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
                # "follow them to the office" ends with the robot in the office, behind them
                there = room_of(x, y) == room_of(ux, uy)
                if not there:
                    keep = min(s.follow_distance, s.person_radius + s.robot_radius + 0.25)
                if (there and d < s.follow_distance + 0.5) or sim.time - arrived_t > 15.0:
                    sim.cmd[:] = 0.0
                    if d < s.follow_distance + 0.5:
                        return "succeeded", "", f"I followed {label}"
                    return "failed", f"I lost {label}", ""
        face = math.atan2(uy - y, ux - x)
        if d < keep + 0.2:
            sim.cmd[:] = (0.0, 0.0, float(np.clip(2.0 * math.atan2(math.sin(face - yaw), math.cos(face - yaw)), -1, 1)))
            pts = None
        else:
            if pts is None or sim.time - plan_t > 0.5:
                gx = ux - (ux - x) / d * keep
                gy = uy - (uy - y) / d * keep
                new = plan_to(sim, gx, gy)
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
                v = 0.0 if abs(alpha) > 0.7 else min(s.max_speed, 0.8 * (d - keep)) * math.cos(alpha)
                sim.cmd[:] = (max(v, 0.0), 0.0, float(np.clip(2.5 * alpha, -s.max_yaw_rate, s.max_yaw_rate)))
            else:
                sim.cmd[:] = 0.0
        yield (1.0 - (t_end - sim.time) / duration, f"following {label}")
    sim.cmd[:] = 0.0
    if goal is not None:
        sim.people.stop(who)
        return "failed", f"{label} didn't get there in time", ""
    return "succeeded", "", f"I followed {label} for {duration:g} s"


def guide(sim: Body, who: str, resolved, target):
    """Lead a person to a place: go to them if they are not close, then drive there with them walking
    guide_distance behind along the robot's track; at the end they step up beside the robot."""
    s = sim.settings
    label = who.title()
    px, py, _ = sim.people.pose(who)
    rx, ry, _ = sim.pose()
    if math.hypot(px - rx, py - ry) > 2.0:
        t = nav_target(sim, "person", who)
        if isinstance(t, str):
            return "failed", t, ""
        ok, reason = yield from go(sim, *t, f"going to {label}")
        if not ok:
            return "failed", reason, ""
        target = nav_target(sim, *resolved)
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


def scan(sim: Body, name: str):
    """Sweep the head across; True as soon as the object is seen."""
    if sim.visible(name):
        return True
    p = sim.object_pos(name)
    pan, tilt = head_angles(sim, p)
    for pan_t in (pan, -1.2, -0.6, 0.0, 0.6, 1.2):
        yield from head_to(sim, pan_t, tilt if pan_t == pan else 0.45, 0.3)
        if sim.visible(name):
            return True
    return False


def find(sim: Body, name: str):
    if name == sim.held:
        return "succeeded", f"I'm holding the {name}", f"I'm holding the {name}"
    if name in sim.user_has:
        return "succeeded", f"you have the {name}", f"you have the {name}"
    seen = yield from scan(sim, name)
    if not seen:
        # search: places nearest to where the object was last seen first (the world model)
        p = sim.object_pos(name)
        cands = []
        for pname, (px, py, _) in sim.places.items():
            cands.append((math.hypot(px - p[0], py - p[1]), "place", pname))
        t = nav_target(sim, "object", name)
        if not isinstance(t, str):
            cands.append((0.0, "object", name))
        for _, kind, pname in sorted(cands)[:3]:
            target = nav_target(sim, kind, pname)
            if isinstance(target, str):
                continue
            x, y, _, path = target
            yaw = math.atan2(p[1] - y, p[0] - x)
            ok, _ = yield from go(sim, x, y, yaw, path, f"looking for the {name}")
            if not ok:
                continue
            seen = yield from scan(sim, name)
            if seen:
                break
    if not seen:
        return "failed", f"I couldn't see the {name} anywhere", ""
    where = where_is(sim, name)
    return "succeeded", where, f"I see it: {where}"


def see_objects(sim: Body, names: list[str], superlative: str = ""):
    """Look at the objects a description picked out and say which they are (the `superlative` it named)."""
    for n in names:
        seen = yield from scan(sim, n)
        if not seen:
            return "failed", f"I couldn't see the {n}", ""
    what = " and ".join(f"the {n}" for n in names)
    sup = norm(superlative)
    if sup:
        said = f"The {sup} {'one is' if len(names) == 1 else 'ones are'} {what}."
    else:
        said = f"I see {what}."
    return "succeeded", said, said
