"""ROS 2 actor: the runtime as a node of a ROS 2 system, over rmw_zenoh, with no ROS installed.

Out (what ROS 2 sees): final transcripts, parse results as JSON, what the robot says, and the e-stop as
std_msgs/Bool (republished, latched-like). As the body (``body = true``, what ``vta run --ros2`` does), the
controller's goals go to the robot instead of the simulation: ``navigate``/``return_home`` become Nav2
NavigateToPose goals to the mapping's places (map frame), ``move``/``turn`` timed velocity commands on /cmd_vel;
it answers the controller as the humanoid does (accepted, feedback, result) and publishes robot state from /odom
and /amcl_pose. In: /vta/command (std_msgs/String) as a typed command.

Safety: a stop publishes a zero Twist, then cancels every NavigateToPose goal and ends the running goal as cancelled;
so do no odometry while moving, a silent controller, a shutdown, a (re)start. Bad CDR in is logged and counted.
"""
from __future__ import annotations

import asyncio
import json
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any

import msgspec
import zenoh

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor, PeerWatch, SettingsError
from vta_runtime.bus import BusConfig
from vta_runtime.messages.actions import ActionLimits, Move, Navigate, Say, Turn, check_action, step_json
from vta_runtime.ros2 import (ActionClient, CdrError, Interfaces, Mapping, MappingError, Node, load_mapping,
                              parse_token, pose_stamped, yaw_deg)
from vta_runtime.ros2.action import ALL_GOALS, new_goal_id

ZERO_TWIST: dict = {}
MAX_COMMAND_CHARS = 500
FEEDBACK_PERIOD_S = 0.2


class Ros2Settings(msgspec.Struct, kw_only=True):
    """How the bridge runs.

    mapping: the TOML mapping file (topics, frames, domain id, actions, places); "" = every default
        (a stock Nav2 robot, deploy/ros2_mapping.toml writes them out).
    connect: zenoh endpoints of the ROS 2 side's router; [] = the mapping's (tcp/127.0.0.1:7447), or
        zenoh_config's.
    zenoh_config: a zenoh client config for the ROS 2 session (TLS, user and password): in the secure
        profile the ROS 2 robot joins the runtime's router and this is the bridge's own credential,
        ``clients/ros2.json5`` of `vta deploy init` (its endpoint is used unless ``connect`` is given).
    body: the ROS 2 robot is the body (goals go to it; run no humanoid beside it); false = only
        mirror the runtime's topics to ROS 2 (the simulation stays the body).
    state_hz: robot state publications per second as the body (default 20).
    watch / watchdog_s: as the body's dead-man, the controller's heartbeat silent this long (wall s)
        stops the robot (default controller, 3 s).
    domain: the domain whose hard limits every goal is held to as the body (messages/actions.py ActionLimits,
        the table the controller checks); max_move_m / max_turn_deg: this robot's lower caps on a timed velocity
        move (default 10 m) or turn (default none beyond the domain's).
    """

    mapping: str = ""
    connect: list[str] = []
    zenoh_config: str = ""
    body: bool = True
    state_hz: float = 20.0
    watch: list[str] = msgspec.field(default_factory=lambda: ["controller"])
    watchdog_s: float = 3.0
    domain: str = "home_robot"
    max_move_m: float | None = 10.0
    max_turn_deg: float | None = None


@dataclass
class Motion:
    """The goal the ROS 2 body is carrying out."""

    goal: m.ActionGoal
    kind: str  # nav2 | cmd_vel | robot_says
    nav_id: bytes = b""
    target: tuple[float, float, float] | None = None
    twist: dict = field(default_factory=dict)
    remaining_s: float = 0.0
    start_distance: float = 0.0
    paused: bool = False
    task: asyncio.Task | None = None
    last_feedback: float = 0.0


class Ros2Actor(Actor):
    """A ROS 2 node for the runtime; the body when the robot is a ROS 2 robot."""

    name = "ros2"
    settings_type = Ros2Settings
    subscribes = (keys.TRANSCRIPT, keys.PARSE, keys.REPLY, keys.GOAL, keys.ESTOP, keys.HEALTH)
    publishes = (keys.ACTION, keys.ROBOT_STATE, keys.WORLD, keys.TEXT)

    # ---- setup and teardown ---------------------------------------------------------------------
    async def setup(self) -> None:
        try:
            self.map: Mapping = load_mapping(self.settings.mapping)
        except MappingError as exc:
            raise SettingsError(str(exc)) from None
        self.loop = asyncio.get_running_loop()
        self.body = self.settings.body
        from vta_runtime.understanding import load_domain

        domain = await asyncio.to_thread(load_domain, self.settings.domain)
        self.limits = ActionLimits.from_domain(domain).tightened(max_move_m=self.settings.max_move_m,
                                                                 max_turn_deg=self.settings.max_turn_deg)
        self.interfaces = await asyncio.to_thread(Interfaces, self.map.interface_dirs)
        self.session = await asyncio.to_thread(zenoh.open, self._ros2_config())
        self.node = Node(self.session, self.interfaces, self.map.node_name, namespace=self.map.namespace,
                         domain_id=self.map.domain_id)
        t = self.map.topics
        self.out = {n: self.node.publisher(getattr(t, n), "std_msgs/msg/String")
                    for n in ("transcript", "intent", "robot_says") if getattr(t, n)}
        self.estop_pub = self.node.publisher(t.estop, "std_msgs/msg/Bool", express=True) if t.estop else None
        if t.command:
            self.node.subscription(t.command, "std_msgs/msg/String", self._zenoh(self._on_command, t.command))
        self.estopped = False
        self.estops = 0
        self.motion: Motion | None = None
        self.cmd_vel = self.nav = None
        self.t0 = time.monotonic()
        self.pose = (0.0, 0.0, 0.0)
        self.vel = (0.0, 0.0, 0.0)
        self.last_odom = 0.0
        self.have_map_pose = False
        self.nav_server: set[str] = set()  # liveliness keys of the Nav2 send_goal service(s)
        if self.body:
            self._setup_body()
        self._publish_estop()
        self.spawn(self._estop_latch(), "estop-latch")

    def _ros2_config(self) -> zenoh.Config:
        s = self.settings
        if s.zenoh_config:
            if not os.path.isfile(s.zenoh_config):
                raise SettingsError(f"ros2: zenoh_config {s.zenoh_config!r} does not exist (the secure profile's "
                                    "is clients/ros2.json5, written by `vta deploy init DIR --ros2`)")
            # a client with its credential, as the runtime's actors are: no listener of its own that
            # would let anyone bypass the router's access control
            conf = BusConfig(robot=self.robot, mode="client", connect=list(s.connect),
                             config_file=s.zenoh_config).zenoh_config()
            if not s.connect:  # the file's endpoint: keep trying it, as for `connect`
                conf.insert_json5("connect/timeout_ms", "-1")
                conf.insert_json5("connect/exit_on_failure", "false")
            return conf
        # a peer, as rmw_zenoh's nodes are: it opens at once and keeps trying a robot that is not up yet
        # (a client would block here until the router answers)
        return BusConfig(robot=self.robot, mode="peer", connect=list(s.connect or self.map.connect)).zenoh_config()

    def _setup_body(self) -> None:
        t, nav = self.map.topics, self.map.nav2
        if t.cmd_vel:
            self.cmd_vel = self.node.publisher(t.cmd_vel, "geometry_msgs/msg/Twist", express=True)
        if t.odom:
            self.node.subscription(t.odom, "nav_msgs/msg/Odometry", self._zenoh(self._on_odom, t.odom))
        if t.pose:
            self.node.subscription(t.pose, "geometry_msgs/msg/PoseWithCovarianceStamped",
                                   self._zenoh(self._on_pose, t.pose))
        self.nav = ActionClient(self.node, nav.action, nav.type,
                                on_feedback=lambda p: self._hand_over(self._on_feedback, p))
        # a (re)started bridge starts from rest: a bridge killed mid-navigation left Nav2 driving its goal
        self.start_cancel_pending = self.map.cancel_on_start
        expr = f"@ros2_lv/{self.map.domain_id}/**"
        self._graph = self.session.liveliness().declare_subscriber(
            expr, lambda s: self._hand_over(self._on_graph, str(s.key_expr), s.kind == zenoh.SampleKind.PUT),
            history=True)
        self.places = self._places()
        self.watch = PeerWatch(self.settings.watch, self.settings.watchdog_s)
        self._cancel_at_start()
        self.spawn(self._state_loop(), "state")
        self.spawn(self._watchdog(), "watchdog")

    def _places(self) -> dict[str, tuple[float, float, float]]:
        if self.map.places:
            return {n: (p.x, p.y, p.yaw_deg) for n, p in self.map.places.items()}
        from vta_runtime.sim.layout import PLACES  # the demo home, whose map the domain speaks of

        return dict(PLACES)

    async def cleanup(self) -> None:
        if self.body:
            self._halt_ros("bridge shutdown", retries=0)
            self._graph.undeclare()
        self.node.close()
        await asyncio.sleep(0.05)  # let the zero Twist and the cancel leave before the session closes
        self.session.close()

    # ---- zenoh threads -> the loop ----------------------------------------------------------------
    def _hand_over(self, fn: Any, *args: Any) -> None:
        try:
            self.loop.call_soon_threadsafe(fn, *args)
        except RuntimeError:
            pass  # loop closed during shutdown

    def _zenoh(self, fn: Any, topic: str) -> Any:
        return lambda payload, _att: self._hand_over(fn, topic, payload)

    def _decode(self, topic: str, ros_type: str, payload: bytes) -> Any:
        try:
            return self.interfaces.decode(ros_type, payload)
        except CdrError as exc:
            self.counters["decode_errors"] += 1
            self.log.warning("undecodable %s on ROS 2 topic %s (%d bytes): %s", ros_type, topic, len(payload), exc)
            return None

    # ---- out: what ROS 2 sees -----------------------------------------------------------------------
    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.Health():
                if self.body:
                    self.watch.seen(msg.actor, time.monotonic())
            case m.Transcript(partial=False) if msg.text.strip():
                self._say_out("transcript", msg.text)
            case m.ParseResult():
                self._say_out("intent", json.dumps({
                    "utterance_id": msg.utterance_id, "text": msg.text, "outcome": msg.outcome, "intent": msg.intent,
                    "slots": msg.slots,
                    "plan": [{"action": s.action, "args": {k: v for k, v in step_json(s).items() if k != "action"}}
                             for s in msg.plan],
                    "confidence": round(msg.confidence, 3), "reply": msg.reply, "ignored": msg.ignored}))
            case m.SpokenReply() if msg.text:
                self._say_out("robot_says", msg.text)
            case m.ActionGoal() if self.body:
                await self._start(msg)
            case m.ActionCancel(mode="pause") if self.body:
                self._pause()
            case m.ActionCancel(mode="resume") if self.body:
                self._resume()
            case m.ActionCancel() if self.body:
                mo = self.motion
                if mo is not None and (not msg.goal_id or msg.goal_id == mo.goal.goal_id):
                    self._halt("cancelled", "cancelled", everything=False)

    def _say_out(self, name: str, text: str) -> None:
        pub = self.out.get(name)
        if pub is not None:
            pub.publish({"data": text})

    def _publish_estop(self) -> None:
        if self.estop_pub is not None:
            self.estop_pub.publish({"data": self.estopped})

    async def _estop_latch(self) -> None:
        # rmw_zenoh's transient-local needs its advanced publisher protocol; republishing gives late
        # subscribers the state within a period instead
        while True:
            await asyncio.sleep(self.map.estop_period_s)
            self._publish_estop()

    # ---- the stop -------------------------------------------------------------------------------------
    async def handle_urgent(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.EStop):
            self.estops += 1
            self.estopped = True
            if self.body:
                self._halt(f"stopped ({msg.reason or 'stop'})", "cancelled")
            self._publish_estop()
            # nothing queued before the stop may move the robot; what is only news for ROS 2 still goes out
            kept = [(k, q) for k, q in self.drop_queued() if not isinstance(q, (m.ActionGoal, m.ActionCancel))]
            for k, q in kept:
                self.inbox.put(k, q, droppable=False)
            self.counters["dropped_after_stop"] -= len(kept)

    def _halt(self, reason: str, status: str, *, everything: bool = True) -> None:
        """Zero the base and cancel every Nav2 goal (only ours: `everything=False`), then end the running
        goal with `status`."""
        mo, self.motion = self.motion, None
        self._halt_ros(reason, goal_id=ALL_GOALS if everything or mo is None else mo.nav_id or ALL_GOALS)
        if mo is not None:
            if mo.task is not None and mo.task is not asyncio.current_task():
                mo.task.cancel()
            self._result(mo.goal, status, reason)

    def _cancel_at_start(self) -> None:
        """Zero Twist and cancel every Nav2 goal; asked again whenever the Nav2 server appears in the graph
        (a robot unreachable when the bridge started), until Nav2 answered or a goal of ours came first."""
        if self.start_cancel_pending:
            self._halt_ros("bridge start", retries=0, then=lambda: setattr(self, "start_cancel_pending", False))

    def _halt_ros(self, reason: str, *, goal_id: bytes = ALL_GOALS, retries: int = 2,
                  then: Any = None) -> None:
        """Zero Twist on cmd_vel, then cancel `goal_id` on the Nav2 server (ALL_GOALS: a zero id and stamp,
        every goal of the server: a stop stops the robot, whoever sent its goal); `then()` once Nav2 answered."""
        if self.cmd_vel is not None:
            self.cmd_vel.publish(ZERO_TWIST)  # first: a base that takes velocities stops now
        if self.nav is None:
            return

        def answered(payload: bytes | None, err: str) -> None:
            if payload is not None:
                if then is not None:
                    then()
                return
            if retries:
                self.log.warning("Nav2 did not answer the cancel (%s): %s; asking again", reason, err)
                self.loop.call_later(0.3, lambda: self._halt_ros(reason, goal_id=goal_id, retries=retries - 1))
            else:
                self.log.info("no answer from Nav2 to the cancel (%s): %s", reason, err)

        self.nav.cancel(goal_id, lambda p, e: self._hand_over(answered, p, e), self.map.nav2.answer_timeout_s)

    async def _watchdog(self) -> None:
        while True:
            await asyncio.sleep(0.1)
            gone, _back = self.watch.check(time.monotonic())
            if gone:
                reason = f"watchdog: lost contact with {', '.join(gone)}"
                self.log.warning("%s; stopping the ROS 2 robot", reason)
                self._halt(reason, "cancelled")
                self.estop(reason)
            lost = self._body_lost()
            if lost and self.motion is not None:
                self.log.warning("%s; stopping the ROS 2 robot", lost)
                self._halt(lost, "failed")

    def _body_lost(self) -> str:
        """Why the ROS 2 robot cannot be trusted to move now ('' if it can)."""
        topic = self.map.topics.odom
        if not topic:
            return ""
        if not self.last_odom:
            return f"no odometry from the ROS 2 robot on {topic} yet"
        silent = time.monotonic() - self.last_odom
        if silent > self.map.odom_timeout_s:
            return f"lost the ROS 2 robot: no odometry on {topic} for {silent:.1f} s"
        return ""

    # ---- goals as the body ------------------------------------------------------------------------
    async def _start(self, goal: m.ActionGoal) -> None:
        self.start_cancel_pending = False  # from now on, cancel only on a stop: never this goal at start
        if self.motion is not None:
            self._halt(f"preempted by a new goal ({goal.action})", "cancelled", everything=False)
        iface = self.map.actions.get(goal.action)
        if iface is None:
            return self._accept(goal, False, f"this ROS 2 robot has no interface for '{goal.action}' "
                                             "(see [actions] in the ROS 2 mapping)")
        if iface == "robot_says":
            text = goal.step.text if isinstance(goal.step, Say) else ""
            self._say_out("robot_says", text)
            mo = self.motion = Motion(goal, iface)
            self._accept(goal, True, "")
            mo.task = self.spawn(self._finish_after(mo, 0.4 + 0.06 * len(text)), f"say:{goal.goal_id}")
            return
        lost = self._body_lost()
        if lost:
            return self._accept(goal, False, lost)
        if iface == "nav2":
            await self._navigate(goal)
        else:
            plan = self._velocity_plan(goal)
            if isinstance(plan, str):
                return self._accept(goal, False, plan)
            mo = self.motion = Motion(goal, iface, twist=plan[0], remaining_s=plan[1])
            self._release_estop()
            self._accept(goal, True, "")
            mo.task = self.spawn(self._drive(mo), f"drive:{goal.goal_id}")

    def _target(self, goal: m.ActionGoal) -> tuple[float, float, float] | str:
        name = self.map.home if goal.action == "return_home" else \
            goal.step.location if isinstance(goal.step, Navigate) else ""
        if not name.strip():
            return "where should I go?"
        name = name.strip().lower()
        if name == "user":
            return "I don't know where you are on the ROS 2 robot's map"
        if name not in self.places:
            return f"I have no pose for '{name}' on the ROS 2 robot's map (add it to [places] in the mapping)"
        return self.places[name]

    def _call(self, send: Any) -> asyncio.Future:
        """Run one service call; a future of (payload | None, error)."""
        fut = self.loop.create_future()

        def done(payload: bytes | None, err: str) -> None:
            if not fut.done():
                fut.set_result((payload, err))

        send(lambda p, e: self._hand_over(done, p, e))
        return fut

    async def _navigate(self, goal: m.ActionGoal, *, announce: bool = True) -> None:
        """Send a NavigateToPose goal; `announce=False` on a resume (the goal is accepted already)."""
        def refuse(reason: str) -> None:
            if announce:
                self._accept(goal, False, reason)
            else:
                self._result(goal, "failed", reason)

        target = self._target(goal)
        if isinstance(target, str):
            return refuse(target)
        nav_id, epoch = new_goal_id(), self.estops
        x, y, yaw = target
        request = {"pose": pose_stamped(x, y, yaw, self.map.frames.map), "behavior_tree": self.map.nav2.behavior_tree}
        payload, err = await self._call(lambda r: self.nav.send_goal(nav_id, request, r, self.map.nav2.answer_timeout_s))
        accepted = False
        if payload is not None:
            try:
                accepted = self.nav.decode_accepted(payload)
            except CdrError as exc:
                self.counters["decode_errors"] += 1
                err = f"unreadable answer from Nav2 ({exc})"
        if self.estops != epoch:  # a stop came while the goal was on its way: the stop wins
            if accepted:
                self._halt_ros("stopped before it started")
            return refuse("stopped before it started")
        if not accepted:
            return refuse(f"the ROS 2 navigation server did not answer ({err})" if payload is None or err
                          else "Nav2 refused the goal")
        mo = self.motion = Motion(goal, "nav2", nav_id=nav_id, target=target,
                                  start_distance=math.hypot(x - self.pose[0], y - self.pose[1]))
        self._release_estop()
        if announce:
            self._accept(goal, True, "")
        mo.task = self.spawn(self._await_result(mo), f"nav:{goal.goal_id}")

    async def _await_result(self, mo: Motion) -> None:
        payload, err = await self._call(lambda r: self.nav.get_result(mo.nav_id, r, self.map.nav2.result_timeout_s))
        if self.motion is not mo or mo.paused:
            return  # already ended (a stop, a cancel, a new goal), or cancelled by a pause
        if payload is None:
            return self._halt(f"no result from Nav2 ({err})", "failed")
        try:
            out = self.nav.decode_outcome(payload)
        except CdrError as exc:
            self.counters["decode_errors"] += 1
            return self._halt(f"unreadable result from Nav2 ({exc})", "failed")
        status = {4: "succeeded", 5: "cancelled"}.get(out.status, "failed")
        reason = "" if status == "succeeded" else f"Nav2: goal {out.name}"
        code = getattr(out.result, "error_code", 0)
        if code:
            reason += f" (error {code}{': ' + out.result.error_msg if getattr(out.result, 'error_msg', '') else ''})"
        self.motion = None
        if status != "succeeded" and self.cmd_vel is not None:
            self.cmd_vel.publish(ZERO_TWIST)
        self._result(mo.goal, status, reason.strip())

    def _velocity_plan(self, goal: m.ActionGoal) -> tuple[dict, float] | str:
        v = self.map.velocity
        if self.cmd_vel is None:
            return "this ROS 2 robot has no velocity topic (topics.cmd_vel in the mapping)"
        beyond = check_action(goal.step, self.limits)  # the contract's limits, as the controller's
        if beyond:
            return beyond
        match goal.step:
            case Turn(direction=d, angle_deg=ang):
                return {"angular": {"z": (1 if d == "left" else -1) * math.radians(v.angular_dps)}}, ang / v.angular_dps
            case Move(direction=d, distance_m=dist):
                x, y = {"forward": (1, 0), "backward": (-1, 0), "left": (0, 1), "right": (0, -1)}[d]
                return {"linear": {"x": x * v.linear_mps, "y": y * v.linear_mps}}, dist / v.linear_mps
        return f"this ROS 2 robot drives only moves and turns by velocity, not '{goal.action}'"

    async def _drive(self, mo: Motion) -> None:
        """A timed velocity command: the twist at the mapping's rate, then zero. The time it runs is wall time (a
        late wake-up under load counts as driven: a quarter turn never grows into a third)."""
        period = 1.0 / self.map.velocity.rate_hz
        try:
            while mo.remaining_s > 0 and self.motion is mo:
                if not mo.paused:
                    self.cmd_vel.publish(mo.twist)
                t = time.monotonic()
                await asyncio.sleep(min(period, mo.remaining_s))
                if not mo.paused:
                    mo.remaining_s -= time.monotonic() - t
        finally:
            self.cmd_vel.publish(ZERO_TWIST)
        if self.motion is mo:
            self.motion = None
            self._result(mo.goal, "succeeded", "")

    async def _finish_after(self, mo: Motion, seconds: float) -> None:
        await asyncio.sleep(seconds)
        if self.motion is mo:
            self.motion = None
            self._result(mo.goal, "succeeded", "")

    def _pause(self) -> None:
        mo = self.motion
        if mo is None or mo.paused:
            return
        mo.paused = True
        if mo.kind == "nav2":  # Nav2 cannot pause: cancel it, send the same pose again on resume
            self._halt_ros("paused", goal_id=mo.nav_id)
        elif self.cmd_vel is not None:
            self.cmd_vel.publish(ZERO_TWIST)

    def _resume(self) -> None:
        mo = self.motion
        if mo is None or not mo.paused or self.estopped:
            return
        mo.paused = False
        if mo.kind == "nav2":
            self.motion = None
            self.spawn(self._navigate(mo.goal, announce=False), f"resume:{mo.goal.goal_id}")

    def _release_estop(self) -> None:
        if self.estopped:
            self.estopped = False
            self._publish_estop()

    # ---- answers to the controller, as the humanoid gives them ---------------------------------------------------
    def _accept(self, goal: m.ActionGoal, ok: bool, reason: str) -> None:
        self.publish(keys.ACTION, m.ActionAccepted(goal_id=goal.goal_id, action=goal.action, accepted=ok,
                                                   reason=reason, utterance_id=goal.utterance_id))

    def _result(self, goal: m.ActionGoal, status: str, reason: str) -> None:
        self.publish(keys.ACTION, m.ActionResult(goal_id=goal.goal_id, plan_id=goal.plan_id, action=goal.action,
                                                 status=status, reason=reason, utterance_id=goal.utterance_id))

    # ---- in: what ROS 2 says ----------------------------------------------------------------------
    def _on_command(self, topic: str, payload: bytes) -> None:
        msg = self._decode(topic, "std_msgs/msg/String", payload)
        if msg is None:
            return
        text = " ".join(str(msg.data).split())
        if not text:
            return
        if len(text) > MAX_COMMAND_CHARS:
            self.counters["refused_commands"] += 1
            self.log.warning("command on %s refused: %d characters (at most %d)", topic, len(text), MAX_COMMAND_CHARS)
            return
        self.publish(keys.TEXT, m.TextCommand(text=text, utterance_id=m.new_id()))

    def _on_odom(self, topic: str, payload: bytes) -> None:
        msg = self._decode(topic, "nav_msgs/msg/Odometry", payload)
        if msg is None:
            return
        self.last_odom = time.monotonic()
        tw = msg.twist.twist
        self.vel = (float(tw.linear.x), float(tw.linear.y), float(tw.angular.z))
        if not self.have_map_pose:  # without a map-frame pose, odometry's is the best there is
            p = msg.pose.pose
            self.pose = (float(p.position.x), float(p.position.y), yaw_deg(p.orientation))

    def _on_pose(self, topic: str, payload: bytes) -> None:
        msg = self._decode(topic, "geometry_msgs/msg/PoseWithCovarianceStamped", payload)
        if msg is None:
            return
        p = msg.pose.pose
        self.have_map_pose = True
        self.pose = (float(p.position.x), float(p.position.y), yaw_deg(p.orientation))

    def _on_feedback(self, payload: bytes) -> None:
        mo = self.motion
        try:
            goal_id, fb = self.nav.decode_feedback(payload)
        except CdrError as exc:
            self.counters["decode_errors"] += 1
            self.log.warning("undecodable NavigateToPose feedback (%d bytes): %s", len(payload), exc)
            return
        if mo is None or goal_id != mo.nav_id:
            return
        now = time.monotonic()
        if now - mo.last_feedback < FEEDBACK_PERIOD_S:
            return
        mo.last_feedback = now
        left = float(fb.distance_remaining)
        progress = 1.0 - left / mo.start_distance if mo.start_distance > 0 else 0.0
        self.publish(keys.ACTION, m.ActionFeedback(goal_id=mo.goal.goal_id, action=mo.goal.action,
                                                   progress=min(1.0, max(0.0, progress)),
                                                   text=f"{left:.1f} m to go", utterance_id=mo.goal.utterance_id))

    def _on_graph(self, key: str, alive: bool) -> None:
        tok = parse_token(key)
        if tok is None or tok.kind.value != "SS" or tok.name != f"{self.nav.name}/_action/send_goal":
            return
        if alive:
            self.nav_server.add(key)
            self._cancel_at_start()
            if tok.type_hash != self.nav.send_goal_hash:
                self.log.warning("the Nav2 server's %s type hash is %s, this bridge's %s: its nav2_msgs differ "
                                 "(put its NavigateToPose.action in an interface_dirs folder)", tok.dds_type,
                                 tok.type_hash, self.nav.send_goal_hash)
        else:
            self.nav_server.discard(key)
            if not self.nav_server and self.motion is not None and self.motion.kind == "nav2":
                self._halt("lost the ROS 2 navigation server", "failed")

    # ---- state, as the body ------------------------------------------------------------------------
    async def _state_loop(self) -> None:
        period = 1.0 / max(1.0, self.settings.state_hz)
        last_world = -1e9
        while True:
            now = time.monotonic()
            if now - last_world >= 2.0:
                last_world = now
                self.publish(keys.WORLD, m.WorldState(
                    sim_time=now - self.t0, places={n: m.Place(x=x, y=y, yaw=yaw) for n, (x, y, yaw) in self.places.items()},
                    robot_pose=m.Pose2D(x=self.pose[0], y=self.pose[1], yaw=self.pose[2])))
            mo = self.motion
            vx, vy, wz = self.vel
            activity = "stopped" if self.estopped else ("paused" if mo and mo.paused else
                                                         (mo.goal.action if mo else "idle"))
            self.publish(keys.ROBOT_STATE, m.RobotState(
                sim_time=now - self.t0, x=self.pose[0], y=self.pose[1], yaw=self.pose[2], vx=vx, vy=vy, wz=wz,
                speed=math.hypot(vx, vy), activity=activity, goal_id=mo.goal.goal_id if mo else "",
                paused=bool(mo and mo.paused), stopped=self.estopped))
            await asyncio.sleep(period)
