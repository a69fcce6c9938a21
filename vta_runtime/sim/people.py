"""People in the home besides the user: who fills which person slot of the MJCF, their posture and gesture drawn
as geometry, and walking (along a path, or behind the robot when it guides them).

A person is a mocap body (kinematic: they go where they are told, the physics does not push them) with five part
geoms and a receiving hand body; `People.step()` writes their poses each control tick.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .layout import GESTURES, MAX_PEOPLE, POSTURES, FurnitureSpec, PersonSpec
from .scene import PERSON_PARTS, person_body

# part colours per slot (shirt); skin for head and hand
_SHIRTS = ((0.2, 0.55, 0.3, 1.0), (0.7, 0.3, 0.55, 1.0), (0.25, 0.4, 0.75, 1.0), (0.8, 0.55, 0.15, 1.0),
           (0.45, 0.3, 0.65, 1.0), (0.3, 0.6, 0.65, 1.0))
_SKIN = (0.95, 0.75, 0.6, 1.0)
_TROUSERS = (0.25, 0.25, 0.3, 1.0)
WAVE_HZ = 1.2  # a waving arm swings this often


@dataclass
class Person:
    """One person's state (the sim's own record; messages.Person is what it publishes)."""

    name: str
    slot: int
    x: float
    y: float
    yaw: float  # radians
    posture: str = "standing"
    gesture: str = ""
    gender: str = ""
    path: list[tuple[float, float]] = field(default_factory=list)
    speed: float = 0.0
    carrying: set[str] = field(default_factory=set)  # objects handed to them

    @property
    def walking(self) -> bool:
        """On their way somewhere."""
        return bool(self.path)


def _capsule(a, b, r: float):
    """(pos, quat, size, rbound) of a capsule from a to b (local frame)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    v = b - a
    n = float(np.linalg.norm(v))
    q = np.zeros(4)
    if n < 1e-9:
        q[:] = (1, 0, 0, 0)
    else:
        mujoco.mju_quatZ2Vec(q, v / n)
    return (a + b) / 2, q, (r, n / 2, 0.0), n / 2 + r


class People:
    """Everyone besides the user, in the MJCF's person slots."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, specs: tuple[PersonSpec, ...],
                 furniture: tuple[FurnitureSpec, ...] = ()) -> None:
        if len(specs) > MAX_PEOPLE:
            raise ValueError(f"at most {MAX_PEOPLE} people fit in the home's person slots, not {len(specs)}")
        self.model, self.data = model, data
        self.furniture = furniture
        self.mocap = [int(model.body_mocapid[model.body(person_body(i)).id]) for i in range(MAX_PEOPLE)]
        self.geoms = [{p: model.geom(f"{person_body(i)}_{p}").id for p in PERSON_PARTS} for i in range(MAX_PEOPLE)]
        self.hand_geom = [model.geom(f"{person_body(i)}_hand").id for i in range(MAX_PEOPLE)]
        self.hand_body = [model.body(f"{person_body(i)}_hand").id for i in range(MAX_PEOPLE)]
        self.people: dict[str, Person] = {}
        self.time = 0.0
        names = [s.name for s in specs]
        if len(set(names)) != len(names):
            raise ValueError("two people have the same name")
        for i, s in enumerate(specs):
            self.people[s.name] = Person(s.name, i, s.x, s.y, math.radians(s.yaw), "standing", "", "")
            self.place(s.name, posture=s.posture, gesture=s.gesture, gender=s.gender)
        for i in range(len(specs), MAX_PEOPLE):
            self._hide(i)
        self._draw_all()

    # ---- queries ------------------------------------------------------------
    def __contains__(self, name: str) -> bool:
        return name in self.people

    def __iter__(self):
        return iter(self.people.values())

    def pose(self, name: str) -> tuple[float, float, float]:
        """(x, y, yaw rad) of a person."""
        p = self.people[name]
        return p.x, p.y, p.yaw

    def hand(self, name: str) -> np.ndarray:
        """World position of a person's receiving hand."""
        return self.data.xpos[self.hand_body[self.people[name].slot]].copy()

    def hand_weld_body(self, name: str) -> str:
        """The body name objects are welded to when handed to this person."""
        return f"{person_body(self.people[name].slot)}_hand"

    # ---- changes ------------------------------------------------------------
    def place(self, name: str, x: float | None = None, y: float | None = None, yaw_deg: float | None = None,
              posture: str | None = None, gesture: str | None = None, gender: str | None = None) -> None:
        """Put someone somewhere and/or change how they are (None: unchanged). Raises ValueError on bad values."""
        p = self.people.get(name)
        if p is None:
            raise ValueError(f"nobody called {name!r} is in the home")
        if posture is not None and posture not in POSTURES:
            raise ValueError(f"posture must be one of {', '.join(POSTURES)}")
        if gesture is not None and gesture not in GESTURES:
            raise ValueError(f"gesture must be one of {', '.join(g for g in GESTURES if g)} or ''")
        for v in (x, y, yaw_deg):
            if v is not None and not math.isfinite(float(v)):
                raise ValueError("a person's position must be finite")
        if x is not None:
            p.x = float(x)
        if y is not None:
            p.y = float(y)
        if yaw_deg is not None:
            p.yaw = math.radians(float(yaw_deg))
        if posture is not None:
            p.posture = posture
        if gesture is not None:
            p.gesture = gesture
        if gender is not None:
            p.gender = gender
        self._draw(p)

    def walk(self, name: str, points: list[tuple[float, float]], speed: float = 0.5) -> None:
        """Walk through `points` at `speed` m/s (standing up first)."""
        p = self.people[name]
        p.path = [(float(a), float(b)) for a, b in points]
        p.speed = float(speed)
        if p.path:
            p.posture = "standing"

    def stop(self, name: str) -> None:
        """Stand still where they are."""
        self.people[name].path = []

    def step(self, dt: float) -> None:
        """One control tick: walkers move, wavers wave."""
        self.time += dt
        for p in self.people.values():
            if p.path:
                tx, ty = p.path[0]
                dx, dy = tx - p.x, ty - p.y
                d = math.hypot(dx, dy)
                stepd = p.speed * dt
                if d <= stepd:
                    p.x, p.y = tx, ty
                    p.path.pop(0)
                else:
                    p.x, p.y = p.x + dx / d * stepd, p.y + dy / d * stepd
                if d > 1e-6:
                    p.yaw = math.atan2(dy, dx)
                self._draw(p)
            elif p.gesture == "waving":
                self._draw(p)

    # ---- drawing --------------------------------------------------------------
    def _support_top(self, x: float, y: float) -> float:
        for f in self.furniture:
            if abs(x - f.x) <= f.hx and abs(y - f.y) <= f.hy:
                return f.top
        return -1.0

    def _parts(self, p: Person):
        """Part capsules (from, to, radius) and the hand position, in the person's frame (x ahead, y left)."""
        top = self._support_top(p.x, p.y)
        if p.posture == "sitting":
            h = top if top > 0 else 0.45
            hip = h + 0.1
            legs = ((0.0, 0.0, hip), (0.45, 0.0, hip), 0.12)
            torso = ((-0.05, 0.0, hip), (-0.05, 0.0, hip + 0.5), 0.16)
            head = (-0.05, 0.0, hip + 0.75)
            sh = hip + 0.5
        elif p.posture == "lying":
            z = max(top, 0.0) + 0.15
            legs = ((-0.85, 0.0, z), (-0.1, 0.0, z), 0.12)
            torso = ((-0.1, 0.0, z), (0.4, 0.0, z), 0.16)
            head = (0.65, 0.0, z)
            sh = z
        else:
            legs = ((0.0, 0.0, 0.1), (0.0, 0.0, 0.85), 0.12)
            torso = ((0.0, 0.0, 0.85), (0.0, 0.0, 1.35), 0.16)
            head = (0.0, 0.0, 1.6)
            sh = 1.35
        sx = torso[1][0] if p.posture != "lying" else 0.4
        left, right = np.array([sx, 0.21, sh]), np.array([sx, -0.21, sh])
        down = np.array([0.0, 0.02, -0.5]) if p.posture != "lying" else np.array([-0.5, 0.02, 0.0])
        up = np.array([0.0, 0.05, 0.5])
        arms = {"l": left + down, "r": right + down * (1, -1, 1)}
        used = ""
        if p.gesture == "raising left arm":
            arms["l"], used = left + up, "l"
        elif p.gesture == "raising right arm":
            arms["r"], used = right + up * (1, -1, 1), "r"
        elif p.gesture == "pointing left":
            arms["l"], used = left + (0.1, 0.55, 0.0), "l"
        elif p.gesture == "pointing right":
            arms["r"], used = right + (0.1, -0.55, 0.0), "r"
        elif p.gesture == "waving":
            swing = 0.18 * math.sin(2 * math.pi * WAVE_HZ * self.time)
            arms["r"], used = right + (0.05, -0.15 + swing, 0.45), "r"
        # the receiving hand: held out in front, on the side the gesture leaves free
        side = "l" if used == "r" else "r"
        sign = 1.0 if side == "l" else -1.0
        if p.posture == "lying":
            hand = np.array([0.35, 0.3 * sign, sh + 0.35])
        else:
            hand = np.array([sx + 0.33, 0.22 * sign, sh - 0.38])
        arms[side] = hand + (-0.03, 0.0, 0.03)
        return {"legs": legs, "torso": torso, "head": head,
                "larm": (left, arms["l"], 0.04), "rarm": (right, arms["r"], 0.04)}, hand

    def _draw(self, p: Person) -> None:
        m, d = self.model, self.data
        parts, hand = self._parts(p)
        mid = self.mocap[p.slot]
        d.mocap_pos[mid] = (p.x, p.y, 0.0)
        d.mocap_quat[mid] = (math.cos(p.yaw / 2), 0.0, 0.0, math.sin(p.yaw / 2))
        for part, g in self.geoms[p.slot].items():
            if part == "head":
                m.geom_pos[g] = parts["head"]
                continue
            a, b, r = parts[part]
            pos, quat, size, rb = _capsule(a, b, r)
            m.geom_pos[g], m.geom_quat[g], m.geom_size[g], m.geom_rbound[g] = pos, quat, size, rb
            m.geom_aabb[g] = (0.0, 0.0, 0.0, r, r, size[1] + r)
        m.body_pos[self.hand_body[p.slot]] = hand

    def _draw_all(self) -> None:
        for p in self.people.values():
            shirt = _SHIRTS[p.slot % len(_SHIRTS)]
            for part, g in self.geoms[p.slot].items():
                self.model.geom_rgba[g] = _SKIN if part == "head" else _TROUSERS if part == "legs" else shirt
            self.model.geom_rgba[self.hand_geom[p.slot]] = _SKIN

    def _hide(self, slot: int) -> None:
        for g in list(self.geoms[slot].values()) + [self.hand_geom[slot]]:
            self.model.geom_rgba[g] = (0.0, 0.0, 0.0, 0.0)
