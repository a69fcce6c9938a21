"""MJCF generation: the home from the layout table plus the humanoid.

The shipped file is `assets/home.xml`; regenerate it with `python -m vta_runtime.sim.scene`.
Collision bits (contype / conaffinity) keep contacts to the pairs that matter:
static (walls, furniture; floor) 1/4 (floor 1/0), objects 2/3, fingers 2/0, robot base 4/0,
everything else 0/0. So objects rest on furniture and touch fingers, the base touches walls and
furniture (counted as wall contacts), and the limbs touch nothing (no self collision).
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from .layout import MAX_PEOPLE, WALL_H, WALL_T, Layout, body_name

ROBOT_GROUP = 3  # geom group of the robot: excluded from line-of-sight rays


def _f(*v: float) -> str:
    return " ".join(f"{x:.4g}" for x in v)


def _rgba(c) -> str:
    return _f(*c)


def _walls(layout: Layout) -> list[str]:
    out = []
    n = 0
    for x0, y0, x1, y1, gaps in layout.walls:
        length = math.hypot(x1 - x0, y1 - y0)
        ux = (x1 - x0) / length
        # Split the line at its doorways; coordinates along the line are x (horizontal) or y.
        along0 = x0 if abs(ux) > 0.5 else y0
        cuts = [along0] + [c for g in sorted(gaps) for c in g] + [along0 + length]
        for a, b in zip(cuts[0::2], cuts[1::2]):
            if b - a <= 1e-6:
                continue
            # Extend by half the thickness so the corners close.
            a2, b2 = a - WALL_T / 2, b + WALL_T / 2
            mid = (a2 + b2) / 2
            half = (b2 - a2) / 2
            if abs(ux) > 0.5:
                pos, size = (mid, y0, WALL_H / 2), (half, WALL_T / 2, WALL_H / 2)
            else:
                pos, size = (x0, mid, WALL_H / 2), (WALL_T / 2, half, WALL_H / 2)
            out.append(f'    <geom name="wall{n}" type="box" pos="{_f(*pos)}" size="{_f(*size)}" '
                       f'rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>')
            n += 1
    return out


def _furniture(layout: Layout) -> list[str]:
    out = []
    for f in layout.furniture:
        b = body_name(f.name)
        out.append(f'    <body name="{b}" pos="{_f(f.x, f.y, 0)}">')
        out.append(f'      <geom name="{b}" type="box" pos="0 0 {f.top / 2:.4g}" '
                   f'size="{_f(f.hx, f.hy, f.top / 2)}" rgba="{_rgba(f.rgba)}" '
                   f'contype="1" conaffinity="4"/>')
        for i, (dx, dy, cz, hx, hy, hz) in enumerate(f.extras):
            out.append(f'      <geom name="{b}_{i}" type="box" pos="{_f(dx, dy, cz)}" '
                       f'size="{_f(hx, hy, hz)}" rgba="{_rgba(f.rgba)}" contype="1" conaffinity="4"/>')
        out.append("    </body>")
    return out


def _objects(layout: Layout) -> list[str]:
    top = {f.name: f.top for f in layout.furniture}
    out = []
    for o in layout.objects:
        b = body_name(o.name)
        z = top[o.on] + o.half_height + 0.002
        out.append(f'    <body name="{b}" pos="{_f(o.x, o.y, z)}">')
        out.append(f'      <freejoint name="{b}"/>')
        out.append(f'      <geom name="{b}" type="{o.shape}" size="{_f(*o.size)}" '
                   f'rgba="{_rgba(o.rgba)}" mass="{o.mass}" contype="2" conaffinity="3" '
                   f'friction="1.2 0.02 0.002" condim="4"/>')
        out.append("    </body>")
    return out


def _arm(side: str) -> str:
    s = 1.0 if side == "l" else -1.0
    # Roll ranges mirror: the right arm swings out towards -y.
    roll = "-20 95" if side == "l" else "-95 20"
    return f"""
        <body name="{side}_shoulder" pos="0 {0.22 * s:.3g} 0.38">
          <joint name="{side}_shoulder_pitch" axis="0 1 0" range="-175 60"/>
          <joint name="{side}_shoulder_roll" axis="1 0 0" range="{roll}"/>
          <joint name="{side}_shoulder_yaw" axis="0 0 1" range="-100 100"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.32" size="0.045" rgba="0.75 0.75 0.8 1"/>
          <body name="{side}_forearm" pos="0 0 -0.32">
            <joint name="{side}_elbow" axis="0 1 0" range="-150 0"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.04" rgba="0.75 0.75 0.8 1"/>
            <body name="{side}_hand" pos="0 0 -0.3">
              <joint name="{side}_wrist_pitch" axis="0 1 0" range="-120 160"/>
              <joint name="{side}_wrist_roll" axis="0 0 1" range="-120 120"/>
              <geom name="{side}_palm" type="box" pos="0 0 -0.03" size="0.03 0.06 0.03" rgba="0.3 0.3 0.35 1"/>
              <site name="{side}_grasp" pos="0 0 -0.105" size="0.01" rgba="1 1 0 0.3"/>
              <body name="{side}_finger_a" pos="0 0 -0.06">
                <joint name="{side}_finger_a" type="slide" axis="0 1 0" range="0 0.1"/>
                <geom name="{side}_finger_a" type="box" pos="0 0.008 -0.035" size="0.012 0.008 0.035"
                      rgba="0.2 0.2 0.2 1" contype="2" conaffinity="0" friction="1.5 0.02 0.002" condim="4"/>
              </body>
              <body name="{side}_finger_b" pos="0 0 -0.06">
                <joint name="{side}_finger_b" type="slide" axis="0 -1 0" range="0 0.1"/>
                <geom name="{side}_finger_b" type="box" pos="0 -0.008 -0.035" size="0.012 0.008 0.035"
                      rgba="0.2 0.2 0.2 1" contype="2" conaffinity="0" friction="1.5 0.02 0.002" condim="4"/>
              </body>
            </body>
          </body>
        </body>"""


def _leg(side: str) -> str:
    s = 1.0 if side == "l" else -1.0
    return f"""
      <body name="{side}_thigh" pos="0 {0.1 * s:.3g} 0.85">
        <joint name="{side}_hip" axis="0 1 0" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.06" rgba="0.35 0.35 0.4 1"/>
        <body name="{side}_shin" pos="0 0 -0.41">
          <joint name="{side}_knee" axis="0 1 0" range="0 120"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" rgba="0.35 0.35 0.4 1"/>
          <geom type="box" pos="0.05 0 -0.41" size="0.11 0.05 0.025" rgba="0.2 0.2 0.2 1"/>
        </body>
      </body>"""


ARM_JOINTS = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_pitch", "wrist_roll")


def _robot(start: tuple[float, float, float]) -> str:
    return f"""
    <body name="robot" pos="0 0 0" childclass="robot">
      <joint name="base_x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="base_y" type="slide" axis="0 1 0" damping="0"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1" damping="0"/>
      <inertial pos="0 0 0.6" mass="40" diaginertia="2.5 2.5 1.5"/>
      <geom name="base_collision" type="cylinder" pos="0 0 0.55" size="0.25 0.5" rgba="0 0 0 0"
            contype="4" conaffinity="0" mass="0"/>
      <geom name="pelvis" type="box" pos="0 0 0.9" size="0.1 0.16 0.07" rgba="0.35 0.35 0.4 1"/>
      {_leg("l")}{_leg("r")}
      <body name="torso" pos="0 0 0.9">
        <joint name="waist" axis="0 1 0" range="-5 45"/>
        <geom name="torso" type="box" pos="0 0 0.22" size="0.11 0.17 0.2" rgba="0.9 0.9 0.92 1"/>
        <geom type="capsule" fromto="0 -0.2 0.38 0 0.2 0.38" size="0.05" rgba="0.9 0.9 0.92 1"/>
        <body name="neck" pos="0 0 0.46">
          <joint name="head_pan" axis="0 0 1" range="-100 100"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.06" size="0.04" rgba="0.75 0.75 0.8 1"/>
          <body name="head" pos="0 0 0.1">
            <joint name="head_tilt" axis="0 1 0" range="-40 60"/>
            <geom name="head" type="sphere" size="0.1" rgba="0.9 0.9 0.92 1"/>
            <geom type="box" pos="0.085 0 0.01" size="0.025 0.07 0.03" rgba="0.1 0.1 0.15 1"/>
            <site name="eye" pos="0.11 0 0.01" size="0.01"/>
          </body>
        </body>{_arm("l")}{_arm("r")}
      </body>
    </body>"""


def _user(start: tuple[float, float, float]) -> str:
    x, y, yaw = start
    q = (math.cos(math.radians(yaw) / 2), 0, 0, math.sin(math.radians(yaw) / 2))
    return f"""
    <body name="user" mocap="true" pos="{_f(x, y, 0)}" quat="{_f(*q)}">
      <geom name="user_body" type="capsule" fromto="0 0 0.15 0 0 1.35" size="0.17" rgba="0.9 0.6 0.4 1" group="2"
            contype="0" conaffinity="0"/>
      <geom name="user_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.95 0.75 0.6 1" group="2"
            contype="0" conaffinity="0"/>
      <geom name="user_arm" type="capsule" fromto="0 -0.2 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.9 0.6 0.4 1"
            group="2" contype="0" conaffinity="0"/>
      <body name="user_hand" pos="0.33 -0.22 0.97">
        <geom name="user_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2"
              contype="0" conaffinity="0"/>
      </body>
    </body>"""


def person_body(i: int) -> str:
    """Name of the i-th person slot's mocap body (its geoms are `<body>_torso`, `_legs`, `_head`, `_larm`,
    `_rarm`, its receiving hand the body `<body>_hand`)."""
    return f"person{i}"


PERSON_PARTS = ("torso", "legs", "head", "larm", "rarm")


def _person_slot(i: int) -> str:
    """A person slot: a mocap body whose part geoms `sim.people` poses (posture, gesture) and colours at run time.
    Standing pose here; an empty slot is parked outside the house and drawn transparent."""
    b = person_body(i)
    parts = {"torso": 'type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16"',
             "legs": 'type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12"',
             "head": 'type="sphere" pos="0 0 1.6" size="0.11"',
             "larm": 'type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04"',
             "rarm": 'type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04"'}
    geoms = "\n".join(f'      <geom name="{b}_{k}" {v} rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>'
                      for k, v in parts.items())
    return f"""
    <body name="{b}" mocap="true" pos="{_f(-2.0 - i, -2.0, 0)}">
{geoms}
      <body name="{b}_hand" pos="0.33 -0.22 0.97">
        <geom name="{b}_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>"""


def _categories(layout: Layout) -> str:
    """What kind of thing each object is, as MJCF custom text (`category:<body>`), read back by HomeSim."""
    return "\n".join(f'    <text name="category:{body_name(o.name)}" data="{o.category}"/>'
                     for o in layout.objects if o.category)


def _actuators() -> str:
    a = ['    <velocity name="base_x" joint="base_x" kv="3000" ctrlrange="-2 2" forcerange="-800 800"/>',
         '    <velocity name="base_y" joint="base_y" kv="3000" ctrlrange="-2 2" forcerange="-800 800"/>',
         '    <velocity name="base_yaw" joint="base_yaw" kv="400" ctrlrange="-3 3" forcerange="-400 400"/>',
         '    <position name="waist" joint="waist" kp="600" kv="40" ctrlrange="-0.09 0.79"/>',
         '    <position name="head_pan" joint="head_pan" kp="40" kv="2" ctrlrange="-1.75 1.75"/>',
         '    <position name="head_tilt" joint="head_tilt" kp="40" kv="2" ctrlrange="-0.7 1.05"/>']
    for side in ("l", "r"):
        for j in ARM_JOINTS:
            kp = 300 if j.startswith("shoulder") else 150
            a.append(f'    <position name="{side}_{j}" joint="{side}_{j}" kp="{kp}" kv="{kp / 15:.3g}" '
                     f'inheritrange="1"/>')
        for f in ("a", "b"):
            a.append(f'    <position name="{side}_finger_{f}" joint="{side}_finger_{f}" kp="300" kv="10" '
                     f'ctrlrange="0 0.1" forcerange="-15 15"/>')
        for j in ("hip", "knee"):
            a.append(f'    <position name="{side}_{j}" joint="{side}_{j}" kp="200" kv="10" inheritrange="1"/>')
    return "\n".join(a)


def _welds(layout: Layout) -> str:
    out = []
    for o in layout.objects:
        b = body_name(o.name)
        for hand in ("r_hand", "l_hand", "user_hand", *(f"{person_body(i)}_hand" for i in range(MAX_PEOPLE))):
            out.append(f'    <weld name="{hand}:{b}" body1="{hand}" body2="{b}" active="false" '
                       f'solref="0.01 1"/>')
    return "\n".join(out)


def build_mjcf(layout: Layout | None = None) -> str:
    """The full MJCF document of the home, its objects, the user, the person slots and the humanoid."""
    layout = layout or Layout()
    start = layout.places["charging station"]
    parts = [
        '<mujoco model="vta_home">',
        '  <compiler angle="degree" autolimits="true"/>',
        '  <option timestep="0.002" integrator="implicitfast" cone="elliptic"/>',
        '  <visual><global offwidth="1280" offheight="720"/></visual>',
        "  <default>",
        '    <geom contype="0" conaffinity="0" condim="3" friction="1 0.01 0.001" solref="0.01 1"/>',
        '    <default class="robot">',
        f'      <geom group="{ROBOT_GROUP}" density="300"/>',
        '      <joint damping="2" armature="0.05"/>',
        "    </default>",
        "  </default>",
        "  <asset>",
        '    <texture name="grid" type="2d" builtin="checker" rgb1="0.8 0.75 0.7" rgb2="0.75 0.7 0.65" '
        'width="256" height="256"/>',
        '    <material name="floor" texture="grid" texrepeat="10 8"/>',
        "  </asset>",
        "  <worldbody>",
        '    <light pos="5 4 6" dir="0 0 -1" directional="true"/>',
        '    <geom name="floor" type="plane" pos="5 4 0" size="5.5 4.5 0.1" material="floor" '
        'contype="1" conaffinity="0"/>',
        *_walls(layout),
        *_furniture(layout),
        *_objects(layout),
        _user(layout.user_start),
        *(_person_slot(i) for i in range(MAX_PEOPLE)),
        _robot(start),
        "  </worldbody>",
        "  <actuator>",
        _actuators(),
        "  </actuator>",
        "  <equality>",
        _welds(layout),
        "  </equality>",
        "  <custom>",
        _categories(layout),
        "  </custom>",
        "</mujoco>",
    ]
    return "\n".join(parts) + "\n"


def shipped_mjcf_path() -> Path:
    """Path of the shipped `assets/home.xml`."""
    return Path(str(resources.files("vta_runtime.sim") / "assets" / "home.xml"))


def main() -> None:
    """Regenerate the shipped MJCF from the layout table."""
    p = shipped_mjcf_path()
    p.write_text(build_mjcf())
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
