"""Humanoid actor: the MuJoCo home and robot body, stepping on its own clock.

Executes goals with its onboard skill controllers, publishes robot state at the control rate
(>= 30 Hz of sim time) and the world's names and poses. The e-stop goes straight to the body, from zenoh's own
thread at the stop path's priority: zero velocity is commanded the moment it arrives (HomeSim.halt), whatever the
event loop is doing (the physics tick, a path plan, other robots' actors in the same process); the loop's urgent
task then does the rest (the goal's result, the queue dropped).
Real time by default; `fast` steps as fast as possible while something moves.
"""
from __future__ import annotations

import asyncio
import os
import threading
import time
from typing import Any

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor
from vta_runtime.messages.actions import Say

#: hearing.stop.STOP_NICE, the stop path's priority (not imported: the body needs nothing of the hearing package, whose
#: import takes hundreds of ms, too long for the thread of the first stop, and its memory)
_STOP_NICE = -10


class HumanoidSettings(msgspec.Struct, kw_only=True):
    """Simulation pacing and publishing.

    fast: step as fast as possible while a goal runs (default False: real time).
    world_period_s: sim seconds between world-state publications (default 0.5).
    state_every: publish robot state every N control ticks (default 1; 50 Hz at the default control rate).
    poses_period_s: sim seconds between geom-pose publications for 3D views (default 0.1; 0 = never).
    scene_period_s: wall seconds between re-publications of the static scene geometry, so late
        subscribers (a recorder started later) get it too (default 5).
    watch / watchdog_s: the dead-man: when the controller's heartbeat is silent this long (wall s; a
        frozen controller, a silent router) the body stops by itself (default controller, 2.5 s); when its
        liveliness token vanishes (a dead controller, a lost router) or it restarts (a new incarnation in
        its heartbeat), at once. Its goal is dropped, never resumed.
    people: who else is in the home, each {name, x, y, yaw (deg), posture (standing | sitting | lying),
        gesture ("" | waving | raising left arm | raising right arm | pointing left | pointing right),
        gender (female | male | "")} (default []: the shipped household, sim/layout.py PEOPLE).
    domain: the domain whose hard limits the skills hold a move, a turn and a following to, as the controller
        does, and whose synonyms name the world's things for the body too (default "home_robot").
    """

    fast: bool = False
    world_period_s: float = 0.5
    state_every: int = 1
    poses_period_s: float = 0.1
    scene_period_s: float = 5.0
    watch: list[str] = msgspec.field(default_factory=lambda: ["controller"])
    watchdog_s: float = 2.5
    people: list[dict[str, str | float]] = []
    domain: str = "home_robot"


class HumanoidActor(Actor):
    """The simulated body."""

    name = "humanoid"
    settings_type = HumanoidSettings
    subscribes = (keys.GOAL, keys.ESTOP, keys.HEALTH)
    publishes = (keys.ACTION, keys.ROBOT_STATE, keys.WORLD, keys.SCENE, keys.POSES)

    async def setup(self) -> None:
        from vta_runtime.messages.actions import ActionLimits
        from vta_runtime.sim import HomeSim, SimSettings
        from vta_runtime.sim.layout import PersonSpec
        from vta_runtime.sim.names import aliases_from_synonyms
        from vta_runtime.understanding import load_domain

        people = tuple(PersonSpec(**p) for p in self.settings.people) if self.settings.people else None
        domain = await asyncio.to_thread(load_domain, self.settings.domain)
        limits = ActionLimits.from_domain(domain)
        # the body knows the world's names by the domain's synonyms too (a plan sent as is, not parsed, may use them)
        aliases = aliases_from_synonyms(domain.get("synonyms") or {})
        self.sim = await asyncio.to_thread(HomeSim, SimSettings(people=people, limits=limits, aliases=aliases))
        self._goal_utt: dict[str, tuple[str, str]] = {}  # goal_id -> (utterance_id, plan_id)
        self._say_until: dict[str, float] = {}
        self._last_world = -1e9
        self.estops = 0
        self._sim_lock = asyncio.Lock()
        self.halts = 0  # e-stops commanded from zenoh's thread (HomeSim.halt), ahead of the loop's _stop
        self._halt_tids: set[int] = set()
        self._halt_sub = self.bus.subscribe_in_thread(keys.ESTOP, self._on_estop_thread)
        self.watch_peers(self.settings.watch, self.settings.watchdog_s)

    def _on_estop_thread(self, key: str, msg: Any) -> None:
        """zenoh's thread: zero velocity now. At load 12-15 the event loop of 3 full robots in one process stalled
        for up to 0.7 s (benchmarks/stop_trace.py), and the body's stop waited behind it."""
        if not isinstance(msg, m.EStop):
            return
        tid = threading.get_native_id()
        if tid not in self._halt_tids:  # the thread that delivers stops runs at the stop path's priority
            self._halt_tids.add(tid)
            try:
                os.setpriority(os.PRIO_PROCESS, tid, _STOP_NICE)
            except OSError:
                pass  # not permitted: its own priority
        self.halts += 1
        self.sim.halt(msg.reason[:200] or "stop")

    async def cleanup(self) -> None:
        sub = getattr(self, "_halt_sub", None)
        if sub is not None:
            sub.close()

    async def peers_lost(self, names: list[str], reason: str) -> None:
        self.log.warning("watchdog: %s; stopping the body", reason)
        self._stop(f"watchdog: {reason}")
        self.estop(f"watchdog: {reason}", lost=names)

    async def peer_left(self, name: str) -> None:
        self.log.info("the %s shut down; the body holds still", name)
        self._stop(f"the {name} shut down")

    def _stop(self, reason: str) -> None:
        """Zero velocity now; the running goal and everything queued are dropped, never resumed."""
        self.estops += 1
        self.sim.estop(reason)
        for gid in list(self._say_until):
            del self._say_until[gid]
            self._result(gid, "say", "cancelled", "stopped")
        self.drop_queued()

    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.Health():
                pass  # the peer watch took it on arrival
            case m.ActionGoal(step=Say(text=text)):
                self._accept(msg, True, "")
                self._goal_utt[msg.goal_id] = (msg.utterance_id, msg.plan_id)
                self._say_until[msg.goal_id] = self.sim.robot_state()["sim_time"] + 0.4 + 0.06 * len(text)
            case m.ActionGoal():
                # planning a path takes ~100 ms: do it off the loop (the stop path shares it), with the
                # stepping paused by the lock; a stop that arrives meanwhile wins over the new goal
                async with self._sim_lock:
                    epoch = self.estops, self.halts
                    ok, reason = await asyncio.to_thread(self.sim.submit, msg.goal_id, msg.step)
                    if ok and (self.estops, self.halts) != epoch:
                        self.sim.cancel(msg.goal_id)
                self._goal_utt[msg.goal_id] = (msg.utterance_id, msg.plan_id)
                self._accept(msg, ok, reason)  # a refusal's result event comes from the sim's next tick
            case m.ActionCancel(mode="pause"):
                self.sim.pause()
            case m.ActionCancel(mode="resume"):
                self.sim.resume()
            case m.ActionCancel():
                self.sim.cancel(msg.goal_id)  # its 'cancelled' result comes with the next tick

    async def handle_urgent(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.EStop):
            self._stop(msg.reason[:200] or "stop")

    def _accept(self, goal: m.ActionGoal, ok: bool, reason: str) -> None:
        self.publish(keys.ACTION, m.ActionAccepted(goal_id=goal.goal_id, action=goal.action, accepted=ok,
                                                   reason=reason, utterance_id=goal.utterance_id))

    def _result(self, goal_id: str, action: str, status: str, reason: str) -> None:
        utt, plan = self._goal_utt.pop(goal_id, ("", ""))
        self.publish(keys.ACTION, m.ActionResult(goal_id=goal_id, plan_id=plan, action=action, status=status,
                                                 reason=reason, utterance_id=utt))

    def _flush_events(self, events: list[Any]) -> None:
        for ev in events:
            if ev.kind == "result":
                self._result(ev.goal_id, ev.action, ev.status, ev.reason)
            elif ev.kind == "feedback":
                utt, _ = self._goal_utt.get(ev.goal_id, ("", ""))
                self.publish(keys.ACTION, m.ActionFeedback(goal_id=ev.goal_id, action=ev.action,
                                                           progress=ev.progress, text=ev.text, utterance_id=utt))

    def publish_world(self) -> None:
        self.publish(keys.WORLD, self.sim.world_state())

    def publish_scene(self) -> None:
        geoms = [m.Geom(name=g["name"], body=g["body"], type=g["type"], size=[float(v) for v in g["size"]],
                        rgba=[float(v) for v in g["rgba"]], group=int(g.get("group", 0)))
                 for g in self.sim.scene_geoms()]
        self.publish(keys.SCENE, m.SceneGeometry(geoms=geoms))

    def publish_poses(self, sim_time: float) -> None:
        names, pos, rot = self.sim.geom_poses()
        path = [[float(x), float(y)] for x, y in (self.sim.stats.get("planned_path") or [])]
        self.publish(keys.POSES, m.GeomPoses(sim_time=sim_time, names=list(names), pos=pos.ravel().tolist(),
                                             rot=rot.ravel().tolist(), planned_path=path))

    async def run(self) -> None:
        sim = self.sim
        self.publish_world()
        self.publish_scene()
        last_scene, last_poses = time.monotonic(), -1e9
        tick = 0
        wall0, sim0 = time.monotonic(), sim.robot_state()["sim_time"]
        while not self.stopping.is_set():
            async with self._sim_lock:
                events = sim.step_control()
            self._flush_events(events)
            st = sim.robot_state()
            now_sim = st["sim_time"]
            for gid, until in list(self._say_until.items()):
                if now_sim >= until:
                    del self._say_until[gid]
                    self._result(gid, "say", "succeeded", "")
            tick += 1
            if tick % max(1, self.settings.state_every) == 0:
                self.publish(keys.ROBOT_STATE, m.RobotState(**st, wall_contacts=int(sim.stats["wall_contacts"]),
                                                            distance_travelled=float(sim.stats["distance_travelled"]),
                                                            estops=self.estops))
            if self.settings.poses_period_s > 0 and now_sim - last_poses >= self.settings.poses_period_s:
                last_poses = now_sim
                self.publish_poses(now_sim)
            if time.monotonic() - last_scene >= self.settings.scene_period_s:
                last_scene = time.monotonic()
                self.publish_scene()
            if now_sim - self._last_world >= self.settings.world_period_s:
                self._last_world = now_sim
                self.publish_world()
            busy = bool(st.get("goal_id")) or st.get("speed", 0.0) > 1e-3 or bool(self._say_until)
            if self.settings.fast and busy:
                await asyncio.sleep(0)
                wall0, sim0 = time.monotonic(), now_sim
            else:
                # real-time pacing against the sim clock (no drift accumulation)
                ahead = (now_sim - sim0) - (time.monotonic() - wall0)
                if ahead < -0.5:  # fell far behind (a slow machine): re-anchor instead of racing
                    wall0, sim0 = time.monotonic(), now_sim
                    ahead = 0.0
                await asyncio.sleep(max(0.0, ahead))
