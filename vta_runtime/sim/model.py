"""What HomeSim reads back from the compiled MuJoCo model (object categories, geom sizes) and the one thing it
changes in it: the weld that holds an object in a hand."""
from __future__ import annotations

from collections.abc import Iterable

import mujoco
import numpy as np

from .layout import body_name


def set_weld(m: mujoco.MjModel, d: mujoco.MjData, hand: str, obj: str, on: bool) -> None:
    """(De)activate the weld hand<->object, holding their current relative pose."""
    eq = m.equality(f"{hand}:{body_name(obj)}").id
    if on:
        b1, b2 = m.eq_obj1id[eq], m.eq_obj2id[eq]
        p1, q1 = d.xpos[b1], d.xquat[b1]
        p2, q2 = d.xpos[b2], d.xquat[b2]
        q1inv = np.zeros(4)
        mujoco.mju_negQuat(q1inv, q1)
        rel_p = np.zeros(3)
        mujoco.mju_rotVecQuat(rel_p, p2 - p1, q1inv)
        rel_q = np.zeros(4)
        mujoco.mju_mulQuat(rel_q, q1inv, q2)
        # eq_data for a weld: anchor(3), relpos(3), relquat(4), torquescale(1)
        m.eq_data[eq, 0:3] = 0.0
        m.eq_data[eq, 3:6] = rel_p
        m.eq_data[eq, 6:10] = rel_q
        m.eq_data[eq, 10] = 1.0
    d.eq_active[eq] = 1 if on else 0


def read_categories(m: mujoco.MjModel, objects: Iterable[str]) -> dict[str, str]:
    """Object categories from the model's custom text (`category:<body>`)."""
    objects = list(objects)
    out = {}
    for i in range(m.ntext):
        key = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TEXT, i) or ""
        if key.startswith("category:"):
            adr, n = int(m.text_adr[i]), int(m.text_size[i])
            body = key.removeprefix("category:")
            name = next((o for o in objects if body_name(o) == body), None)
            if name:
                out[name] = bytes(m.text_data[adr:adr + n - 1]).decode()
    return out


def geom_extent(m: mujoco.MjModel, g: int) -> tuple[float, float, float]:
    """Full size (x, y, z, metres) of a geom as modelled."""
    t, sz = m.geom_type[g], m.geom_size[g]
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return float(2 * sz[0]), float(2 * sz[1]), float(2 * sz[2])
    if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return float(2 * sz[0]), float(2 * sz[0]), float(2 * sz[1])
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return float(2 * sz[0]), float(2 * sz[0]), float(2 * (sz[1] + sz[0]))
    return float(2 * sz[0]), float(2 * sz[0]), float(2 * sz[0])


def geom_table(m: mujoco.MjModel) -> list[dict]:
    """Static description of every geom (for 3D logging): name, body, type, size, rgba, group."""
    return [{"name": m.geom(g).name or f"geom{g}", "body": m.body(m.geom_bodyid[g]).name,
             "type": mujoco.mjtGeom(m.geom_type[g]).name.removeprefix("mjGEOM_").lower(),
             "size": m.geom_size[g].tolist(), "rgba": m.geom_rgba[g].tolist(), "group": int(m.geom_group[g])}
            for g in range(m.ngeom)]
