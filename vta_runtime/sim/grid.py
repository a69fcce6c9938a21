"""Occupancy grid derived from the scene's static geometry, with a clearance field and A*."""
from __future__ import annotations

import heapq
import math

import mujoco
import numpy as np


class OccupancyGrid:
    """2D grid over the home: `occupied` cells and `clearance` (metres to the nearest obstacle).

    Built from every static box geom that the robot base can touch (walls, furniture), so the map
    always matches the physics scene.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, resolution: float = 0.05,
                 max_clearance: float = 0.9) -> None:
        self.res = resolution
        boxes = []
        for g in range(model.ngeom):
            body = model.geom_bodyid[g]
            static = model.body_weldid[body] == 0 and model.body_mocapid[body] < 0
            if not static or model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
                continue
            if not (model.geom_conaffinity[g] & 4):  # only what the base collides with
                continue
            boxes.append((data.geom_xpos[g].copy(), data.geom_xmat[g].reshape(3, 3).copy(),
                          model.geom_size[g].copy()))
        lo = np.min([p[:2] - np.abs(r[:2, :2]) @ s[:2] for p, r, s in boxes], axis=0) - 0.2
        hi = np.max([p[:2] + np.abs(r[:2, :2]) @ s[:2] for p, r, s in boxes], axis=0) + 0.2
        self.origin = lo
        self.nx = int(math.ceil((hi[0] - lo[0]) / resolution))
        self.ny = int(math.ceil((hi[1] - lo[1]) / resolution))
        xs = lo[0] + (np.arange(self.nx) + 0.5) * resolution
        ys = lo[1] + (np.arange(self.ny) + 0.5) * resolution
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        occ = np.zeros((self.nx, self.ny), dtype=bool)
        for pos, rot, size in boxes:
            # Cell centres in the box frame (only yaw matters for floor-standing boxes).
            dx, dy = gx - pos[0], gy - pos[1]
            lx = dx * rot[0, 0] + dy * rot[1, 0]
            ly = dx * rot[0, 1] + dy * rot[1, 1]
            occ |= (np.abs(lx) <= size[0] + resolution / 2) & (np.abs(ly) <= size[1] + resolution / 2)
        self.occupied = occ
        self.clearance = self._distance_field(occ, max_clearance)
        self.xs, self.ys = xs, ys

    def _distance_field(self, occ: np.ndarray, max_d: float) -> np.ndarray:
        # Exact Euclidean distance up to max_d by sweeping cell offsets (numpy, once at start-up).
        r = int(math.ceil(max_d / self.res))
        dist = np.full(occ.shape, max_d, dtype=np.float64)
        dist[occ] = 0.0
        big = np.pad(occ, r, constant_values=False)
        nx, ny = occ.shape
        for i in range(-r, r + 1):
            for j in range(-r, r + 1):
                d = math.hypot(i, j) * self.res
                if d == 0.0 or d >= max_d:
                    continue
                shifted = big[r + i:r + i + nx, r + j:r + j + ny]
                np.minimum(dist, np.where(shifted, d, max_d), out=dist)
        # A cell next to an obstacle is about half a cell from its surface.
        return np.maximum(dist - self.res / 2, 0.0) * (~occ)

    # ---- queries -----------------------------------------------------------
    def cell(self, x: float, y: float) -> tuple[int, int]:
        """Grid index of a world point (clamped to the grid)."""
        i = int((x - self.origin[0]) / self.res)
        j = int((y - self.origin[1]) / self.res)
        return min(max(i, 0), self.nx - 1), min(max(j, 0), self.ny - 1)

    def point(self, i: int, j: int) -> tuple[float, float]:
        """World centre of a cell."""
        return float(self.xs[i]), float(self.ys[j])

    def inside(self, x: float, y: float) -> bool:
        """Whether a point lies on the grid at all."""
        return (self.origin[0] <= x < self.origin[0] + self.nx * self.res
                and self.origin[1] <= y < self.origin[1] + self.ny * self.res)

    def clearance_at(self, x: float, y: float, field: np.ndarray | None = None) -> float:
        """Clearance (m) of the cell containing (x, y)."""
        if not self.inside(x, y):
            return 0.0
        f = self.clearance if field is None else field
        return float(f[self.cell(x, y)])

    def with_disc(self, cx: float, cy: float, radius: float) -> np.ndarray:
        """The clearance field with a round obstacle (the user) added."""
        d = np.hypot(self.xs[:, None] - cx, self.ys[None, :] - cy) - radius
        return np.minimum(self.clearance, np.maximum(d, 0.0))

    def nearest_free(self, x: float, y: float, min_clear: float, field: np.ndarray | None = None,
                     max_dist: float = 0.6) -> tuple[float, float] | None:
        """The closest point to (x, y) with clearance >= min_clear, within max_dist."""
        f = self.clearance if field is None else field
        d = np.hypot(self.xs[:, None] - x, self.ys[None, :] - y)
        d = np.where(f >= min_clear, d, np.inf)
        k = np.unravel_index(int(np.argmin(d)), d.shape)
        if not np.isfinite(d[k]) or d[k] > max_dist:
            return None
        return (x, y) if d[k] < self.res else self.point(*k)

    def segment_min_clearance(self, a, b, field: np.ndarray | None = None) -> float:
        """Smallest clearance along the straight segment a-b."""
        n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / (self.res / 2)) + 1)
        t = np.linspace(0.0, 1.0, n)
        xs = a[0] + (b[0] - a[0]) * t
        ys = a[1] + (b[1] - a[1]) * t
        ii = np.clip(((xs - self.origin[0]) / self.res).astype(int), 0, self.nx - 1)
        jj = np.clip(((ys - self.origin[1]) / self.res).astype(int), 0, self.ny - 1)
        f = self.clearance if field is None else field
        return float(f[ii, jj].min())

    # ---- planning ----------------------------------------------------------
    def plan(self, start, goal, min_clear: float, comfort: float,
             field: np.ndarray | None = None) -> list[tuple[float, float]] | None:
        """A* from start to goal over cells with clearance >= min_clear; None if no path.

        Cells closer than `comfort` cost extra, so paths keep to the middle of corridors and doors.
        The cell path is shortcut where the straight line keeps the clearance the path had.
        """
        f = self.clearance if field is None else field
        s = self.nearest_free(start[0], start[1], min_clear, f)
        g = self.nearest_free(goal[0], goal[1], min_clear, f, max_dist=0.4)
        if s is None or g is None:
            return None
        si, gi = self.cell(*s), self.cell(*g)
        # flat indices into the grid with a border of blocked cells (no bounds checks in the loop); the index order
        # is that of (i, j), so the heap breaks ties as it would on the grid itself: the same path
        nx, w = self.nx, self.ny + 2
        free_g = np.zeros((nx + 2, w), dtype=bool)
        free_g[1:-1, 1:-1] = f >= min_clear
        mult_g = np.ones((nx + 2, w))
        mult_g[1:-1, 1:-1] = 1.0 + np.clip(comfort - f, 0.0, None) * (6.0 / max(comfort, 1e-6))
        free, mult = free_g.ravel().tolist(), mult_g.ravel().tolist()
        size = len(free)
        start_k, goal_k = (si[0] + 1) * w + si[1] + 1, (gi[0] + 1) * w + gi[1] + 1
        gx, gy = gi[0] + 1, gi[1] + 1
        steps = [(-w, 1.0, -1, 0), (w, 1.0, 1, 0), (-1, 1.0, 0, -1), (1, 1.0, 0, 1),
                 (-w - 1, 1.4142, -1, -1), (-w + 1, 1.4142, -1, 1), (w - 1, 1.4142, 1, -1), (w + 1, 1.4142, 1, 1)]
        best = [math.inf] * size
        parent = [-2] * size  # -2: not reached
        best[start_k], parent[start_k] = 0.0, -1
        heap = [(0.0, start_k)]
        done = bytearray(size)
        push, pop, hypot = heapq.heappush, heapq.heappop, math.hypot
        while heap:
            _, k = pop(heap)
            if k == goal_k:
                break
            if done[k]:
                continue
            done[k] = 1
            i, j = divmod(k, w)
            gk = best[k]
            for d, c, di, dj in steps:
                n = k + d
                if not free[n] or done[n]:
                    continue
                cost = gk + c * mult[n]
                if cost < best[n]:
                    best[n] = cost
                    parent[n] = k
                    push(heap, (cost + hypot(i + di - gx, j + dj - gy), n))
        if parent[goal_k] == -2:
            return None
        cells = []
        k = goal_k
        while k != -1:
            i, j = divmod(k, w)
            cells.append((i - 1, j - 1))
            k = parent[k]
        cells.reverse()
        pts = [self.point(i, j) for i, j in cells]
        pts[0], pts[-1] = s, g
        return self._shortcut(pts, f, comfort)

    def _shortcut(self, pts, f, comfort):
        """From each kept point, the farthest later point whose straight line keeps the clearance the path had
        (min of `comfort` and the path's own clearance in between); the next point when none does. The same
        sampling as `segment_min_clearance`, for a block of candidate ends at once (farthest first)."""
        clear = np.array([self.clearance_at(x, y, f) for x, y in pts])
        px, py = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
        half = self.res / 2
        out = [pts[0]]
        i, last = 0, len(pts) - 1
        while i < last:
            need = np.minimum(comfort, np.minimum.accumulate(clear[i:]))  # need[j - i] for the end j
            ax, ay = pts[i]
            nxt = i + 1
            hi = last
            while hi > i + 1:
                js = np.arange(hi, max(i + 1, hi - 16), -1)
                mins = self._segment_mins(ax, ay, px[js], py[js], [pts[j] for j in js], half, f)
                ok = np.flatnonzero(mins >= need[js - i] - 1e-9)
                if ok.size:
                    nxt = int(js[ok[0]])
                    break
                hi -= 16
            out.append(pts[nxt])
            i = nxt
        return out

    def _segment_mins(self, ax, ay, bx, by, ends, half, f) -> np.ndarray:
        """segment_min_clearance((ax, ay), end) for each of `ends` (bx, by: their coordinates), in one pass."""
        ns = np.array([max(2, int(math.hypot(b[0] - ax, b[1] - ay) / half) + 1) for b in ends])
        starts = np.concatenate([[0], np.cumsum(ns)[:-1]])
        seg = np.repeat(np.arange(ns.size), ns)
        k = np.arange(seg.size) - starts[seg]
        t = k * (1.0 / (ns - 1))[seg]  # np.linspace(0, 1, n): arange(n) * (1 / (n - 1)), the last exactly 1
        t[starts + ns - 1] = 1.0
        xs = ax + (bx - ax)[seg] * t
        ys = ay + (by - ay)[seg] * t
        ii = np.clip(((xs - self.origin[0]) / self.res).astype(int), 0, self.nx - 1)
        jj = np.clip(((ys - self.origin[1]) / self.res).astype(int), 0, self.ny - 1)
        return np.minimum.reduceat(f[ii, jj], starts)
