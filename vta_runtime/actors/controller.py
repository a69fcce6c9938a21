"""Controller actor: the action server between dialog and body.

Takes plans, checks each step against the robot's limits, sends goals to the humanoid one at a
time, waits for their results, and reports the plan's end. A new plan preempts the running one.
The e-stop cancels everything at once and discards whatever was queued before it.
"""
from __future__ import annotations

import asyncio
import time
from typing import Any

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor, PeerWatch

KNOWN_ACTIONS = {
    "navigate", "move", "turn", "pick", "place", "give", "find", "look_at", "follow", "gesture",
    "say", "return_home", "status", "guide", "find_person", "pour",
}


class ControllerSettings(msgspec.Struct, kw_only=True):
    """Controller limits and timeouts.

    max_move_m: longest single move accepted (default 10 m).
    max_turn_deg: largest single turn accepted (default 720 deg).
    goal_timeout_s: wall seconds to wait for one goal's result before failing the plan (default 180).
    accept_timeout_s: wall seconds for the body to accept or refuse a goal (default 5).
    watch: actors whose heartbeats the controller depends on (default humanoid, intent, recovery).
    watchdog_s: a watched actor silent this long (wall s) stops the robot (default 3); commands are
        refused until it is back, and no old motion ever resumes on its own.
    """

    max_move_m: float = 10.0
    max_turn_deg: float = 720.0
    goal_timeout_s: float = 180.0
    accept_timeout_s: float = 5.0
    watch: list[str] = msgspec.field(default_factory=lambda: ["humanoid", "intent", "recovery"])
    watchdog_s: float = 3.0


def check_step(step: m.PlanStep, s: ControllerSettings) -> str:
    """'' if the step is within limits, else the reason to refuse it."""
    a = step.args
    if step.action not in KNOWN_ACTIONS:
        return f"I can't do '{step.action}'"
    if step.action == "move":
        d = a.get("distance_m", 1.0)
        if not isinstance(d, (int, float)) or d != d or not 0 < d <= s.max_move_m:
            return f"a move of {d} m is beyond my limit of {s.max_move_m:g} m"
        if a.get("direction", "forward") not in ("forward", "backward", "left", "right"):
            return f"unknown direction {a.get('direction')!r}"
    if step.action == "turn":
        ang = a.get("angle_deg", 90.0)
        if not isinstance(ang, (int, float)) or ang != ang or not 0 < ang <= s.max_turn_deg:
            return f"a turn of {ang} degrees is beyond my limit of {s.max_turn_deg:g}"
        if a.get("direction", "left") not in ("left", "right"):
            return f"unknown direction {a.get('direction')!r}"
    return ""


class ControllerActor(Actor):
    """Executes plans step by step through the humanoid's skills."""

    name = "controller"
    settings_type = ControllerSettings
    subscribes = (keys.PLAN, keys.ACTION, keys.ESTOP, keys.HEALTH)
    publishes = (keys.GOAL, keys.PLAN_RESULT)

    async def setup(self) -> None:
        self._plan_task: asyncio.Task[Any] | None = None
        self._current: m.Plan | None = None
        self._waiters: dict[str, asyncio.Future[m.ActionResult]] = {}
        self._accepts: dict[str, asyncio.Future[m.ActionAccepted]] = {}
        self._stop_epoch = 0
        self._reported: set[str] = set()  # plans whose PlanResult went out (exactly one each)
        self.last_estop_mono = 0.0
        self.watch = PeerWatch(self.settings.watch, self.settings.watchdog_s)
        self.spawn(self._watchdog(), "watchdog")

    async def _watchdog(self) -> None:
        while True:
            await asyncio.sleep(0.2)
            gone, back = self.watch.check(time.monotonic())
            if gone:
                names = ", ".join(gone)
                self.log.warning("watchdog: lost contact with %s; stopping", names)
                self.estop(f"watchdog: lost contact with {names}")
            if back:
                self.log.warning("watchdog: %s back; taking commands again", ", ".join(back))

    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.Health():
                self.watch.seen(msg.actor, time.monotonic())
            case m.Plan() if self.watch.lost:
                reason = f"I can't act while I can't hear the {', '.join(sorted(self.watch.lost))} actor"
                first = msg.steps[0].action if msg.steps else ""
                self.publish(keys.PLAN_RESULT, m.PlanResult(
                    plan_id=msg.plan_id, status="rejected", utterance_id=msg.utterance_id,
                    results=[{"action": first, "status": "rejected", "reason": reason}]))
            case m.Plan():
                await self._preempt("preempted by a new command")
                self._current = msg
                self._plan_task = self.spawn(self._execute(msg, self._stop_epoch), f"plan:{msg.plan_id}")
            case m.ControlCommand(command="pause" | "resume" as cmd):
                self.publish(keys.GOAL, m.ActionCancel(mode=cmd, utterance_id=msg.utterance_id))
            case m.ControlCommand(command="cancel"):
                await self._preempt("cancelled")
            case m.ActionAccepted():
                fut = self._accepts.pop(msg.goal_id, None)
                if fut and not fut.done():
                    fut.set_result(msg)
            case m.ActionResult():
                fut = self._waiters.pop(msg.goal_id, None)
                if fut and not fut.done():
                    fut.set_result(msg)
            case m.ActionFeedback():
                pass
            case _:
                self.log.debug("ignored %s on %s", type(msg).__name__, key)

    async def handle_urgent(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.EStop):
            self.last_estop_mono = time.monotonic()
            self._stop_epoch += 1
            for _key, queued in self.drop_queued():
                if isinstance(queued, m.Plan):  # it never started: say so, so nobody waits for it
                    self.publish(keys.PLAN_RESULT, m.PlanResult(
                        plan_id=queued.plan_id, status="cancelled", utterance_id=queued.utterance_id,
                        results=[{"action": s.action, "status": "cancelled", "reason": "stopped before it started"}
                                 for s in queued.steps[:1]]))
            # the body got the same e-stop directly; this cancels what the controller would send next
            self.publish(keys.GOAL, m.ActionCancel(mode="cancel", utterance_id=msg.utterance_id))
            await self._preempt(f"stopped ({msg.reason or 'stop'})", status="cancelled")

    async def _preempt(self, reason: str, status: str = "cancelled") -> None:
        task, plan = self._plan_task, self._current
        if task is None or task.done() or plan is None:
            return
        task.cancel()
        try:
            await task
        except (asyncio.CancelledError, Exception):
            pass
        if plan.plan_id not in self._reported:  # cancelled before its first step ran
            self._finish(plan, status, [{"action": plan.steps[0].action if plan.steps else "", "status": status,
                                         "reason": reason}])
        for fut in list(self._waiters.values()) + list(self._accepts.values()):
            if not fut.done():
                fut.cancel()
        self._waiters.clear()
        self._accepts.clear()
        self._plan_task = None

    async def _execute(self, plan: m.Plan, epoch: int) -> None:
        results: list[dict[str, str]] = []
        status = "succeeded"
        try:
            for step in plan.steps:
                if epoch != self._stop_epoch:
                    status = "cancelled"
                    break
                reason = check_step(step, self.settings)
                if reason:
                    results.append({"action": step.action, "status": "rejected", "reason": reason})
                    status = "rejected"
                    break
                res = await self._run_goal(plan, step)
                results.append({"action": step.action, "status": res.status, "reason": res.reason})
                if res.status != "succeeded":
                    status = res.status
                    break
        except asyncio.CancelledError:
            status = "cancelled"
            done = len(results)
            if done < len(plan.steps):
                results.append({"action": plan.steps[done].action, "status": "cancelled",
                                "reason": "stopped" if epoch != self._stop_epoch else "preempted"})
            self._finish(plan, status, results)
            raise
        self._finish(plan, status, results)

    def _finish(self, plan: m.Plan, status: str, results: list[dict[str, str]]) -> None:
        if plan.plan_id in self._reported:
            return
        self._reported.add(plan.plan_id)
        if self._current is plan:
            self._current = None
        self.publish(keys.PLAN_RESULT, m.PlanResult(plan_id=plan.plan_id, status=status, results=results,
                                                    utterance_id=plan.utterance_id))

    async def _run_goal(self, plan: m.Plan, step: m.PlanStep) -> m.ActionResult:
        loop = asyncio.get_running_loop()
        goal = m.ActionGoal(goal_id=m.new_id(), plan_id=plan.plan_id, action=step.action, args=dict(step.args),
                            utterance_id=plan.utterance_id)
        accepted = self._accepts[goal.goal_id] = loop.create_future()
        done = self._waiters[goal.goal_id] = loop.create_future()
        self.publish(keys.GOAL, goal)
        try:
            acc = await asyncio.wait_for(accepted, self.settings.accept_timeout_s)
        except asyncio.TimeoutError:
            self._waiters.pop(goal.goal_id, None)
            return m.ActionResult(goal_id=goal.goal_id, action=goal.action, status="failed",
                                  reason="the body did not answer")
        if not acc.accepted:
            self._waiters.pop(goal.goal_id, None)
            if done.done():
                return done.result()
            return m.ActionResult(goal_id=goal.goal_id, action=goal.action, status="rejected", reason=acc.reason)
        try:
            return await asyncio.wait_for(done, self.settings.goal_timeout_s)
        except asyncio.TimeoutError:
            self.publish(keys.GOAL, m.ActionCancel(goal_id=goal.goal_id))
            return m.ActionResult(goal_id=goal.goal_id, action=goal.action, status="failed",
                                  reason=f"{goal.action} took longer than {self.settings.goal_timeout_s:g} s")
