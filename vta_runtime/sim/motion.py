"""Motion primitives of the skills, as sub-generators (one `yield` per control tick): hold still, move an arm
or the head, stow the arms, turn in place, drive a planned path. They only set the body's command targets.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .reach import SEEDS, SHOULDER_Y, plan_to

if TYPE_CHECKING:
    from .body import Body

REST = np.zeros(7)


def wait(sim: Body, seconds: float):
    """Hold still for a while."""
    for _ in range(max(1, int(round(seconds / sim.control_dt)))):
        sim.cmd[:] = 0.0
        yield None


def arm_to(sim: Body, side: str, q7, duration: float):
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


def head_to(sim: Body, pan: float, tilt: float, duration: float = 0.4):
    """Move the head to (pan, tilt) radians."""
    p0 = sim.head.copy()
    p1 = np.array([np.clip(pan, -1.7, 1.7), np.clip(tilt, -0.65, 1.0)])
    n = max(1, int(round(duration / sim.control_dt)))
    for k in range(1, n + 1):
        sim.head = p0 + (p1 - p0) * k / n
        yield None


def head_angles(sim: Body, target) -> tuple[float, float]:
    """Pan (relative to the base) and tilt to look at a world point."""
    x, y, yaw = sim.pose()
    eye_z = sim.eye_position()[2]
    dx, dy = target[0] - x, target[1] - y
    pan = math.atan2(dy, dx) - yaw
    pan = math.atan2(math.sin(pan), math.cos(pan))
    tilt = math.atan2(eye_z - target[2], math.hypot(dx, dy))
    return pan, tilt


def carry_pose(sim: Body, side: str, z: float = 0.95):
    """Arm joints that hold the hand close in front of the chest at height z."""
    x, y, yaw = sim.pose()
    lat = -SHOULDER_Y if side == "r" else SHOULDER_Y
    c, s = math.cos(yaw), math.sin(yaw)
    tgt = (x + 0.32 * c - lat * s, y + 0.32 * s + lat * c, z)
    q, err = sim.ik[side].solve(sim.joints(), np.array(tgt), use_waist=False, seeds=SEEDS)
    q[6] = 0.0
    return q


def stow(sim: Body, duration: float = 0.8):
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


def turn_to(sim: Body, yaw_goal: float, tol: float):
    """Rotate in place to an (unwrapped-equivalent) absolute yaw."""
    _, _, yaw = sim.pose()
    goal = yaw + math.atan2(math.sin(yaw_goal - yaw), math.cos(yaw_goal - yaw))
    return (yield from rotate_by(sim, goal - yaw, tol))


def rotate_by(sim: Body, angle: float, tol: float, label: str = ""):
    s = sim.settings
    _, _, y0 = sim.pose()
    goal = y0 + angle
    t_end = sim.time + abs(angle) / 0.3 + 5.0
    while sim.time < t_end:
        _, _, yaw = sim.pose()
        err = goal - yaw
        wz = sim.yaw_rate()
        if abs(err) < tol and abs(wz) < 0.05:
            sim.cmd[:] = 0.0
            return True
        rate = min(s.max_yaw_rate, math.sqrt(2 * s.max_yaw_accel * 0.8 * abs(err)), 3.0 * abs(err) + 0.02)
        sim.cmd[:] = (0.0, 0.0, math.copysign(rate, err))
        yield (1.0 - abs(err) / max(abs(angle), 1e-6), label)
    sim.cmd[:] = 0.0
    return False


def drive_path(sim: Body, path, final_yaw, label: str):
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
                new = plan_to(sim, float(goal[0]), float(goal[1]))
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


def go(sim: Body, x, y, yaw, path, label: str):
    """Stow the arms and drive a planned path. Returns (ok, reason)."""
    yield from stow(sim)
    yield from head_to(sim, 0.0, 0.35)
    sim.stats["planned_path"] = [tuple(map(float, q)) for q in path]
    ok, reason = yield from drive_path(sim, path, yaw, label)
    return ok, reason
