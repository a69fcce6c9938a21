"""The base's collision look-ahead: would driving on at a commanded velocity bring the robot's footprint into a
wall, furniture, the user or a person before it could stop? (Translation only: the round base can always turn.)"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .grid import OccupancyGrid
from .settings import SimSettings


def collision_ahead(grid: OccupancyGrid, s: SimSettings, pose: tuple[float, float, float], vel: np.ndarray,
                    want: np.ndarray, bodies: Sequence[tuple[float, float, float]]) -> bool:
    """Whether the body-frame command `want` (from velocity `vel`) runs into something within its stopping
    distance plus the look-ahead; `bodies` are (x, y, the distance the robot's centre must keep) of the people.
    Moving away from what is already close never counts."""
    v = max(math.hypot(want[0], want[1]), math.hypot(vel[0], vel[1]))
    if v < 1e-3 or math.hypot(want[0], want[1]) < 1e-3:
        return False
    x, y, yaw = pose
    c, s_ = math.cos(yaw), math.sin(yaw)
    ux = (c * want[0] - s_ * want[1]) / math.hypot(want[0], want[1])
    uy = (s_ * want[0] + c * want[1]) / math.hypot(want[0], want[1])
    horizon = v * v / (2 * s.max_accel) + v * s.lookahead_time_s + 0.05
    c0 = grid.clearance_at(x, y)
    d0 = [math.hypot(x - bx, y - by) for bx, by, _ in bodies]
    for t in np.arange(0.04, horizon + 1e-9, 0.04):
        px, py = x + ux * t, y + uy * t
        c1 = grid.clearance_at(px, py)
        if c1 < s.robot_radius + 0.01 and c1 < c0:
            return True
        for (bx, by, need), before in zip(bodies, d0):
            d1 = math.hypot(px - bx, py - by)
            if d1 < need and d1 < before:
                return True
    return False
