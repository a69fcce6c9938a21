"""HomeSim: the MuJoCo home with the humanoid, its safety layer, and the body (`Body`) its onboard skills drive."""
from __future__ import annotations

import math
from collections.abc import Generator
from pathlib import Path

import mujoco
import numpy as np

from ..messages.actions import Action, ActionError, as_action
from ..messages.core import Furniture, Person, Place, Pose2D, UserState, WorldObject, WorldState
from .arm import ArmIK
from .event import SimEvent
from .goals import make
from .grid import OccupancyGrid
from .layout import HOUSE_X, HOUSE_Y, Layout, body_name, room_of
from .model import geom_extent, geom_table, read_categories, set_weld
from .names import describe, norm
from .people import People
from .safety import collision_ahead
from .scene import ARM_JOINTS, ROBOT_GROUP, shipped_mjcf_path
from .settings import SimSettings


def wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


class Goal:
    """A running skill: its id, action name, typed step and the generator that drives it tick by tick."""

    def __init__(self, goal_id: str, action: str, step: Action, gen: Generator) -> None:
        self.goal_id, self.action, self.step, self.gen = goal_id, action, step, gen
        self.last_feedback = -1e9


class HomeSim:
    """The simulated home. Step it with `step_control()`; drive it with `submit()` and friends.

    Submit/cancel/estop return at once; their events ('accepted', 'result') come back from the next
    `step_control()` together with that tick's feedback and results.
    """

    def __init__(self, settings: SimSettings | None = None, layout: Layout | None = None) -> None:
        self.settings = s = settings or SimSettings()
        self.layout = layout or Layout()
        path = Path(s.mjcf_path) if s.mjcf_path else shipped_mjcf_path()
        self.model = m = mujoco.MjModel.from_xml_path(str(path))
        m.opt.timestep = s.physics_dt
        if s.sleep:
            m.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        self.n_sub = max(1, round(s.control_dt / s.physics_dt))
        self.data = d = mujoco.MjData(m)
        self._index()
        hx, hy, hyaw = self.layout.places["charging station"]
        d.qpos[self.qx], d.qpos[self.qy], d.qpos[self.qyaw] = hx, hy, math.radians(hyaw)
        mujoco.mj_forward(m, d)
        self.grid = OccupancyGrid(m, d, s.grid_resolution)
        self.inflation = s.robot_radius + s.inflation_margin
        self.comfort = self.inflation + s.comfort_margin
        self.ik = {side: ArmIK(m, side) for side in ("r", "l")}
        self.places: dict[str, tuple[float, float, float]] = dict(self.layout.places)
        self.furniture = {f.name: f for f in self.layout.furniture}
        self.objects = {o.name: o for o in self.layout.objects}
        specs = s.people if s.people is not None else self.layout.people
        self.people = People(m, d, tuple(specs), self.layout.furniture)
        for p in self.people:
            if not self.in_house(p.x, p.y):
                raise ValueError(f"{p.name} must be inside the house")
        self.categories = read_categories(m, self.objects)
        # commands
        self.cmd = np.zeros(3)  # desired body-frame (vx, vy, wz) from the running skill
        self.vel = np.zeros(3)  # limited body-frame command actually sent
        self.arm_q = {side: np.zeros(6) for side in ("r", "l")}
        self.waist_q = 0.0
        self.fingers = {side: 0.1 for side in ("r", "l")}
        self.head = np.zeros(2)  # pan, tilt
        self.gait_phase = 0.0
        # goals and state
        self.goal: Goal | None = None
        self.pending: list[SimEvent] = []
        self.paused = False
        self.stopped = False
        self._halt: str | None = None  # halt() from another thread: the e-stop the next step_control carries out
        self.blocked = False
        self.held: str = ""  # object in the robot's hand
        self.held_side = "r"
        self.user_has: set[str] = set()
        self.user_path: list[tuple[float, float]] = []
        self.user_speed = 0.0
        self.stats: dict = {"wall_contacts": 0, "distance_travelled": 0.0, "planned_path": [],
                            "collision_stops": 0, "goals": 0}
        self._last_xy = np.array([hx, hy])
        for _ in range(25):  # let the objects settle on their furniture
            self._physics()

    # ---- model indices ------------------------------------------------------
    def _index(self) -> None:
        m = self.model
        jq = lambda n: int(m.jnt_qposadr[m.joint(n).id])  # noqa: E731
        jv = lambda n: int(m.jnt_dofadr[m.joint(n).id])  # noqa: E731
        self.qx, self.qy, self.qyaw = jq("base_x"), jq("base_y"), jq("base_yaw")
        self.vx_i, self.vy_i, self.vyaw_i = jv("base_x"), jv("base_y"), jv("base_yaw")
        act = lambda n: int(m.actuator(n).id)  # noqa: E731
        self.a_base = [act("base_x"), act("base_y"), act("base_yaw")]
        self.a_arm = {side: [act(f"{side}_{j}") for j in ARM_JOINTS] for side in ("r", "l")}
        self.a_finger = {side: [act(f"{side}_finger_a"), act(f"{side}_finger_b")] for side in ("r", "l")}
        self.a_waist, self.a_pan, self.a_tilt = act("waist"), act("head_pan"), act("head_tilt")
        self.a_legs = [act(n) for n in ("l_hip", "l_knee", "r_hip", "r_knee")]
        self.q_finger = {side: [jq(f"{side}_finger_a"), jq(f"{side}_finger_b")] for side in ("r", "l")}
        self.q_arm = {side: [jq(f"{side}_{j}") for j in ARM_JOINTS] for side in ("r", "l")}
        self.q_waist = jq("waist")
        self.q_pan, self.q_tilt = jq("head_pan"), jq("head_tilt")
        robot_body = m.body("robot").id
        self.robot_geoms = np.array([m.body_rootid[m.geom_bodyid[g]] == robot_body
                                     for g in range(m.ngeom)])
        self.base_geom = m.geom("base_collision").id
        static = np.zeros(m.ngeom, dtype=bool)
        for g in range(m.ngeom):
            b = m.geom_bodyid[g]
            static[g] = m.body_weldid[b] == 0 and m.body_mocapid[b] < 0 and m.geom_conaffinity[g] & 4
        self.static_geoms = static
        self.finger_geoms = {side: (m.geom(f"{side}_finger_a").id, m.geom(f"{side}_finger_b").id)
                             for side in ("r", "l")}
        self.obj_geom = {o.name: m.geom(body_name(o.name)).id for o in self.layout.objects}
        self.obj_body = {o.name: m.body(body_name(o.name)).id for o in self.layout.objects}
        self.obj_qadr = {o.name: int(m.jnt_qposadr[m.joint(body_name(o.name)).id])
                         for o in self.layout.objects}
        self.obj_geom_size = {o.name: geom_extent(m, self.obj_geom[o.name]) for o in self.layout.objects}
        self.user_mocap = int(m.body_mocapid[m.body("user").id])
        self.user_hand_body = m.body("user_hand").id
        self.eye_site = m.site("eye").id
        self.grasp_site = {side: m.site(f"{side}_grasp").id for side in ("r", "l")}
        self.hand_body = {side: m.body(f"{side}_hand").id for side in ("r", "l")}

    # ---- public API ---------------------------------------------------------
    @property
    def physics_dt(self) -> float:
        """Physics time step (s)."""
        return float(self.model.opt.timestep)

    @property
    def control_dt(self) -> float:
        """Control period (s): the time one `step_control()` advances."""
        return self.n_sub * self.physics_dt

    @property
    def time(self) -> float:
        """Simulation time (s)."""
        return float(self.data.time)

    def step_control(self) -> list[SimEvent]:
        """Advance the physics by one control period; returns the events of this tick."""
        self._take_halt()
        events, self.pending = self.pending, []
        if self.goal is not None and not self.paused:
            try:
                out = next(self.goal.gen)
                if out is not None:
                    progress, text = out
                    if self.time - self.goal.last_feedback >= self.settings.feedback_period_s:
                        self.goal.last_feedback = self.time
                        events.append(SimEvent(kind="feedback", goal_id=self.goal.goal_id,
                                               action=self.goal.action, progress=float(progress),
                                               text=text))
            except StopIteration as stop:
                status, reason, text = stop.value if stop.value else ("succeeded", "", "")
                events.append(SimEvent(kind="result", goal_id=self.goal.goal_id,
                                       action=self.goal.action, status=status, reason=reason,
                                       progress=1.0 if status == "succeeded" else 0.0, text=text))
                self.goal = None
                self.cmd[:] = 0.0
        if self.goal is None or self.paused:
            self.cmd[:] = 0.0
        self._take_halt()  # a halt() while the goal's skill ran: nothing it commanded moves the base
        self._apply_base()
        self._apply_body()
        self._move_user()
        self.people.step(self.control_dt)
        self._take_halt()
        self._physics()
        xy = np.array([self.data.qpos[self.qx], self.data.qpos[self.qy]])
        self.stats["distance_travelled"] += float(np.linalg.norm(xy - self._last_xy))
        self._last_xy = xy
        return events

    def submit(self, goal_id: str, action: Action | str, args: dict | None = None) -> tuple[bool, str]:
        """Validate and start a goal: a typed action, or its dict form (an action's name and its arguments, read
        through the action contract); a running goal is preempted (cancelled). -> (ok, reason)."""
        goal_id = str(goal_id or "")
        if isinstance(action, str):
            name = action.strip().lower()
            if args is None:
                args = {}
            if not isinstance(args, dict):
                return self._reject(goal_id, name, "the arguments must be a mapping")
            try:
                action = as_action(name, args)
            except ActionError as exc:
                return self._reject(goal_id, name, str(exc))
        step, action = action, action.action
        try:
            gen_or_reason = make(self, step)
        except (TypeError, ValueError, KeyError) as exc:  # malformed arguments: refuse, don't crash
            gen_or_reason = f"I can't {action} with those arguments ({exc})"
        if isinstance(gen_or_reason, str):
            return self._reject(goal_id, action, gen_or_reason)
        if action == "status":  # answers at once and never preempts the running goal
            self.pending.append(SimEvent(kind="accepted", goal_id=goal_id, action=action))
            text = describe(self)
            self.pending.append(SimEvent(kind="result", goal_id=goal_id, action=action,
                                         status="succeeded", reason=text, progress=1.0, text=text))
            return True, ""
        if self.goal is not None:
            self._finish(self.goal, "cancelled", f"preempted by a new goal ({action})")
        self.stopped = False
        self.paused = False
        self.goal = Goal(goal_id, action, step, gen_or_reason)
        self.stats["goals"] += 1
        self.pending.append(SimEvent(kind="accepted", goal_id=goal_id, action=action))
        return True, ""

    def cancel(self, goal_id: str = "") -> bool:
        """Cancel the running goal (if `goal_id` is "" or matches). -> whether one was cancelled."""
        if self.goal is None or (goal_id and goal_id != self.goal.goal_id):
            return False
        self._finish(self.goal, "cancelled", "cancelled")
        self.goal = None
        self.cmd[:] = 0.0
        return True

    def estop(self, reason: str = "") -> None:
        """Emergency stop: cancel everything, command zero base velocity now, brake hard."""
        if self.goal is not None:
            self._finish(self.goal, "cancelled", f"emergency stop{': ' + reason if reason else ''}")
            self.goal = None
        self.cmd[:] = 0.0
        self.vel[:] = 0.0  # skip the acceleration limit: the actuators brake at full force
        self.stopped = True
        self.paused = False
        self._write_base_ctrl()

    def halt(self, reason: str = "") -> None:
        """The e-stop from any thread, without waiting for the one that steps (a busy event loop, a loaded machine):
        zero base velocity is commanded to the actuators at once; the next step_control carries out the whole
        `estop` (the goal cancelled, its result) before anything it steps can move the base again."""
        self._halt = reason or "stop"
        self.cmd[:] = 0.0
        self.vel[:] = 0.0
        self._write_base_ctrl()

    def _take_halt(self) -> None:
        reason, self._halt = self._halt, None
        if reason is not None:
            self.estop(reason)

    def pause(self) -> None:
        """Hold still; the running goal resumes with `resume()`."""
        self.paused = True

    def resume(self) -> None:
        """Continue the paused goal (and clear an e-stop flag)."""
        self.paused = False
        self.stopped = False

    def robot_state(self) -> dict:
        """The humanoid's state; keys are the fields of messages.RobotState.

        vx, vy are body-frame (forward, left) m/s, wz rad/s, yaw degrees.
        """
        d = self.data
        x, y, yaw = self.pose()
        vxw, vyw = d.qvel[self.vx_i], d.qvel[self.vy_i]
        c, s_ = math.cos(yaw), math.sin(yaw)
        activity = "stopped" if self.stopped else ("paused" if self.paused and self.goal else
                                                  (self.goal.action if self.goal else "idle"))
        return {"sim_time": self.time, "x": x, "y": y, "yaw": math.degrees(wrap(yaw)),
                "vx": c * vxw + s_ * vyw, "vy": -s_ * vxw + c * vyw, "wz": float(d.qvel[self.vyaw_i]),
                "speed": math.hypot(vxw, vyw), "held_object": self.held, "room": room_of(x, y),
                "activity": activity, "goal_id": self.goal.goal_id if self.goal else "",
                "paused": self.paused, "stopped": self.stopped}

    def world_state(self) -> WorldState:
        """Everything nameable: places, furniture, objects (with room, support, visibility), user."""
        places = {n: Place(x=p[0], y=p[1], yaw=p[2], room=room_of(p[0], p[1]))
                  for n, p in self.places.items()}
        furn = {f.name: Furniture(x=f.x, y=f.y, room=room_of(f.x, f.y), half_x=f.hx, half_y=f.hy,
                                  top_z=f.top) for f in self.layout.furniture}
        objs = {}
        for name, spec in self.objects.items():
            p = self.object_pos(name)
            objs[name] = WorldObject(kind=spec.kind, color=spec.color, x=float(p[0]), y=float(p[1]),
                                     z=float(p[2]), room=room_of(p[0], p[1]), on=self.support_of(name),
                                     held=name == self.held, visible=self.visible(name),
                                     mass=float(self.model.body_mass[self.obj_body[name]]),
                                     size=list(self.obj_geom_size[name]), category=self.categories.get(name, ""))
        people = {p.name: Person(x=p.x, y=p.y, yaw=math.degrees(wrap(p.yaw)), room=room_of(p.x, p.y),
                                 near=self.near(p.x, p.y), posture=p.posture, gesture=p.gesture, gender=p.gender,
                                 holding=sorted(p.carrying)) for p in self.people}
        ux, uy, uyaw = self.user_pose()
        x, y, yaw = self.pose()
        return WorldState(sim_time=self.time, places=places, furniture=furn, objects=objs,
                          user=UserState(x=ux, y=uy, yaw=math.degrees(uyaw), room=room_of(ux, uy)),
                          robot_pose=Pose2D(x=x, y=y, yaw=math.degrees(wrap(yaw))),
                          held_object=self.held, people=people)

    def scene_geoms(self) -> list[dict]:
        """Static description of every geom (for 3D logging): name, body, type, size, rgba, group."""
        return geom_table(self.model)

    def geom_poses(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """(names, positions Nx3, rotation matrices Nx3x3) of all geoms, in scene_geoms order."""
        if not hasattr(self, "_geom_names"):
            self._geom_names = [g["name"] for g in self.scene_geoms()]
        return (self._geom_names, self.data.geom_xpos.copy(),
                self.data.geom_xmat.reshape(-1, 3, 3).copy())

    def set_user_path(self, points: list[tuple[float, float]], speed: float = 0.5) -> None:
        """Script the user to walk through `points` at `speed` m/s (kinematic)."""
        pts = []
        for p in points:
            x, y = float(p[0]), float(p[1])
            if not (math.isfinite(x) and math.isfinite(y)) or not self.in_house(x, y):
                raise ValueError(f"user path point {p!r} is outside the house")
            pts.append((x, y))
        speed = float(speed)
        if not (0.0 < speed <= 2.0):
            raise ValueError("user speed must be in (0, 2] m/s")
        self.user_path, self.user_speed = pts, speed

    def set_user_pose(self, x: float, y: float, yaw_deg: float = 0.0) -> None:
        """Put the user somewhere at once (tests, scripted scenes)."""
        if not self.in_house(x, y):
            raise ValueError("the user must stand inside the house")
        self.data.mocap_pos[self.user_mocap] = [x, y, 0.0]
        a = math.radians(yaw_deg)
        self.data.mocap_quat[self.user_mocap] = [math.cos(a / 2), 0, 0, math.sin(a / 2)]
        mujoco.mj_kinematics(self.model, self.data)

    def place_person(self, name: str, x: float | None = None, y: float | None = None, yaw_deg: float | None = None,
                     posture: str | None = None, gesture: str | None = None) -> None:
        """Put someone of the household somewhere, and/or change their posture or gesture (tests, scenarios)."""
        px, py, _ = self.people.pose(name) if name in self.people else (0.0, 0.0, 0.0)
        if not self.in_house(x if x is not None else px, y if y is not None else py):
            raise ValueError(f"{name} must be inside the house")
        self.people.place(name, x, y, yaw_deg, posture, gesture)
        mujoco.mj_kinematics(self.model, self.data)

    def near(self, x: float, y: float, within: float = 1.0) -> str:
        """The furniture whose edge is closest to (x, y) in the same room, if within `within` m ("" none)."""
        room = room_of(x, y)
        best = ("", within)
        for f in self.layout.furniture:
            if room_of(f.x, f.y) != room:
                continue
            d = math.hypot(max(abs(x - f.x) - f.hx, 0.0), max(abs(y - f.y) - f.hy, 0.0))
            if d <= best[1]:
                best = (f.name, d)
        return best[0]

    def obstacle_field(self, skip: str = "") -> np.ndarray:
        """The planning clearance field with the user and every person (but `skip`) as round obstacles."""
        ux, uy, _ = self.user_pose()
        f = self.grid.with_disc(ux, uy, self.settings.user_radius)
        for p in self.people:
            if p.name != skip:
                f = np.minimum(f, self.grid.with_disc(p.x, p.y, self.settings.person_radius))
        return f

    def add_place(self, name: str, x: float, y: float, yaw: float = 0.0) -> None:
        """Add a named place (yaw degrees); it must be inside the house and free for the robot."""
        name = norm(name)
        if not name:
            raise ValueError("a place needs a name")
        if not all(math.isfinite(v) for v in (x, y, yaw)) or not self.in_house(x, y):
            raise ValueError(f"({x}, {y}) is outside the house")
        if self.grid.clearance_at(x, y) < self.inflation:
            raise ValueError(f"({x:.2f}, {y:.2f}) is too close to a wall or furniture")
        self.places[name] = (float(x), float(y), float(yaw))

    def set_object_position(self, name: str, x: float, y: float, z: float) -> None:
        """Teleport a free object (tests, scripted scenes)."""
        a = self.obj_qadr[name]
        self.data.qpos[a:a + 7] = [x, y, z, 1, 0, 0, 0]
        self.data.qvel[self.model.jnt_dofadr[self.model.joint(body_name(name)).id]:][:6] = 0
        mujoco.mj_forward(self.model, self.data)

    # ---- state helpers used by the skills ----------------------------------
    def pose(self) -> tuple[float, float, float]:
        """(x, y, yaw rad, unwrapped) of the base."""
        q = self.data.qpos
        return float(q[self.qx]), float(q[self.qy]), float(q[self.qyaw])

    def speed(self) -> float:
        """Base translational speed (m/s)."""
        return float(math.hypot(self.data.qvel[self.vx_i], self.data.qvel[self.vy_i]))

    def user_pose(self) -> tuple[float, float, float]:
        """(x, y, yaw rad) of the user."""
        p = self.data.mocap_pos[self.user_mocap]
        q = self.data.mocap_quat[self.user_mocap]
        return float(p[0]), float(p[1]), 2.0 * math.atan2(q[3], q[0])

    def object_pos(self, name: str) -> np.ndarray:
        """World position of an object's centre."""
        return self.data.xpos[self.obj_body[name]].copy()

    def support_of(self, name: str) -> str:
        """Furniture the object rests on, "user" or a person's name if they hold it, "" otherwise."""
        if name in self.user_has:
            return "user"
        for p in self.people:
            if name in p.carrying:
                return p.name
        if name == self.held:
            return ""
        p = self.object_pos(name)
        hh = self.objects[name].half_height
        for f in self.layout.furniture:
            if abs(p[0] - f.x) <= f.hx + 0.02 and abs(p[1] - f.y) <= f.hy + 0.02 \
                    and abs(p[2] - hh - f.top) < 0.04:
                return f.name
        return "floor" if p[2] < hh + 0.04 else ""

    def visible(self, name: str) -> bool:
        """In the head's field of view and in line of sight (mj_ray), no rendering."""
        m, d = self.model, self.data
        eye = d.site_xpos[self.eye_site]
        rot = d.site_xmat[self.eye_site].reshape(3, 3)
        target = self.object_pos(name)
        v = target - eye
        dist = float(np.linalg.norm(v))
        if dist < 1e-6:
            return True
        local = rot.T @ v
        if local[0] <= 0:
            return False
        h = math.degrees(math.atan2(local[1], local[0]))
        vv = math.degrees(math.atan2(local[2], math.hypot(local[0], local[1])))
        if abs(h) > self.settings.hfov_deg / 2 or abs(vv) > self.settings.vfov_deg / 2:
            return False
        groups = np.array([1, 1, 1, 0, 1, 1], dtype=np.uint8)
        groups[ROBOT_GROUP] = 0
        gid = np.array([-1], dtype=np.int32)
        hit = mujoco.mj_ray(m, d, eye, v / dist, groups, 1, -1, gid)
        return hit >= 0 and int(gid[0]) == self.obj_geom[name]

    def finger_contacts(self, name: str, side: str) -> tuple[bool, bool]:
        """Whether finger a / finger b touch the object."""
        d = self.data
        og = self.obj_geom[name]
        fa, fb = self.finger_geoms[side]
        a = b = False
        if d.ncon:
            g = d.contact.geom[:d.ncon]
            for g1, g2 in g:
                other = g2 if g1 == og else (g1 if g2 == og else -1)
                if other == fa:
                    a = True
                elif other == fb:
                    b = True
        return a, b

    def yaw_rate(self) -> float:
        """Base yaw rate (rad/s)."""
        return float(self.data.qvel[self.vyaw_i])

    def user_hand(self) -> np.ndarray:
        """World position of the user's hand."""
        return self.data.xpos[self.user_hand_body].copy()

    def object_mass(self, name: str) -> float:
        """An object's mass (kg) as modelled."""
        return float(self.model.body_mass[self.obj_body[name]])

    def joints(self) -> np.ndarray:
        """The joint positions now (a copy: a start for the arm's IK)."""
        return self.data.qpos.copy()

    def joints_at(self, x: float, y: float, yaw: float) -> np.ndarray:
        """The joint positions with the base at (x, y, yaw) and both arms straight down (for reach checks)."""
        q = self.data.qpos.copy()
        q[self.qx], q[self.qy], q[self.qyaw] = x, y, yaw
        q[self.ik["r"].qadr] = 0.0
        q[self.ik["l"].qadr] = 0.0
        return q

    def eye_position(self) -> np.ndarray:
        """World position of the head's camera."""
        return self.data.site_xpos[self.eye_site].copy()

    def grasp_point(self, side: str) -> np.ndarray:
        """World position of a hand's grasp site."""
        return self.data.site_xpos[self.grasp_site[side]].copy()

    def grasp(self, side: str, name: str) -> None:
        """Hold `name` in the hand (weld it where it is) and close the fingers where they touch it."""
        set_weld(self.model, self.data, f"{side}_hand", name, True)
        self.fingers[side] = max(0.0, float(np.mean(self.data.qpos[self.q_finger[side]])) - 0.003)
        self.held, self.held_side = name, side

    def release(self, side: str, name: str) -> None:
        """Let go of `name` and open the hand."""
        set_weld(self.model, self.data, f"{side}_hand", name, False)
        self.fingers[side] = 0.1
        self.held = ""

    def hand_over(self, side: str, name: str, who: str) -> None:
        """The user's or a person's hand takes `name` from the robot's, which lets go."""
        self.release(side, name)
        if who == "user":
            set_weld(self.model, self.data, "user_hand", name, True)
            self.user_has.add(name)
        else:
            set_weld(self.model, self.data, self.people.hand_weld_body(who), name, True)
            self.people.people[who].carrying.add(name)

    # ---- control internals -------------------------------------------------
    def _finish(self, goal: Goal, status: str, reason: str) -> None:
        self.pending.append(SimEvent(kind="result", goal_id=goal.goal_id, action=goal.action,
                                     status=status, reason=reason))
        goal.gen.close()

    def _reject(self, goal_id: str, action: str, reason: str) -> tuple[bool, str]:
        self.pending.append(SimEvent(kind="result", goal_id=goal_id, action=action,
                                     status="rejected", reason=reason))
        return False, reason

    def in_house(self, x: float, y: float) -> bool:
        """Whether (x, y) is inside the house's outer walls."""
        return 0.0 < x < HOUSE_X and 0.0 < y < HOUSE_Y

    def _apply_base(self) -> None:
        s = self.settings
        dt = self.control_dt
        want = self.cmd.copy()
        sp = math.hypot(want[0], want[1])
        if sp > s.max_speed:
            want[:2] *= s.max_speed / sp
        want[2] = float(np.clip(want[2], -s.max_yaw_rate, s.max_yaw_rate))
        # Stop on a predicted collision (translation only: the round base can always turn).
        cx, cy, _ = self.user_pose()
        # the user and everyone else: (x, y, the distance the robot's centre must keep)
        bodies = [(cx, cy, s.robot_radius + s.user_radius)] + \
            [(p.x, p.y, s.robot_radius + s.person_radius) for p in self.people]
        self.blocked = collision_ahead(self.grid, s, self.pose(), self.vel, want, bodies)
        if self.blocked:
            want[:2] = 0.0
            if math.hypot(self.vel[0], self.vel[1]) > 0.05:
                self.stats["collision_stops"] += 1
            self.vel[:2] = 0.0  # brake at once, the actuators' force limit decelerates
        dv = want[:2] - self.vel[:2]
        n = float(np.linalg.norm(dv))
        lim = s.max_accel * dt
        if n > lim:
            dv *= lim / n
        self.vel[:2] += dv
        self.vel[2] += float(np.clip(want[2] - self.vel[2], -s.max_yaw_accel * dt, s.max_yaw_accel * dt))
        self._write_base_ctrl()

    def _write_base_ctrl(self) -> None:
        _, _, yaw = self.pose()
        c, s_ = math.cos(yaw), math.sin(yaw)
        ctrl = self.data.ctrl
        ctrl[self.a_base[0]] = c * self.vel[0] - s_ * self.vel[1]
        ctrl[self.a_base[1]] = s_ * self.vel[0] + c * self.vel[1]
        ctrl[self.a_base[2]] = self.vel[2]

    def _apply_body(self) -> None:
        ctrl = self.data.ctrl
        for side in ("r", "l"):
            ctrl[self.a_arm[side]] = self.arm_q[side]
            ctrl[self.a_finger[side]] = self.fingers[side]
        ctrl[self.a_waist] = self.waist_q
        ctrl[self.a_pan], ctrl[self.a_tilt] = self.head
        # Legs swing with the base speed (animation only; the base is a planar joint).
        v = math.hypot(self.vel[0], self.vel[1]) + 0.15 * abs(self.vel[2])
        self.gait_phase += 2 * math.pi * v * self.control_dt / 0.6
        amp = min(1.0, v / 0.3)
        sw = math.sin(self.gait_phase)
        ctrl[self.a_legs] = [0.35 * amp * sw, 0.6 * amp * max(0.0, -sw),
                             -0.35 * amp * sw, 0.6 * amp * max(0.0, sw)]

    def _move_user(self) -> None:
        if not self.user_path:
            return
        x, y, _ = self.user_pose()
        tx, ty = self.user_path[0]
        dx, dy = tx - x, ty - y
        dist = math.hypot(dx, dy)
        step = self.user_speed * self.control_dt
        if dist <= step:
            self.user_path.pop(0)
            nx, ny = tx, ty
        else:
            nx, ny = x + dx / dist * step, y + dy / dist * step
        yaw = math.atan2(dy, dx) if dist > 1e-6 else self.user_pose()[2]
        self.data.mocap_pos[self.user_mocap] = [nx, ny, 0.0]
        self.data.mocap_quat[self.user_mocap] = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]

    def _physics(self) -> None:
        m, d = self.model, self.data
        touched = False
        for _ in range(self.n_sub):
            mujoco.mj_step(m, d)
            if d.ncon and not touched:
                g = d.contact.geom[:d.ncon]
                base = (g[:, 0] == self.base_geom) | (g[:, 1] == self.base_geom)
                if base.any():
                    other = np.where(g[:, 0] == self.base_geom, g[:, 1], g[:, 0])[base]
                    touched = bool(self.static_geoms[other].any())
        if touched:
            self.stats["wall_contacts"] += 1
