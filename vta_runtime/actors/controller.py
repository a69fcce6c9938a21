"""Controller actor: the action server between dialog and body.

Takes plans, checks each step against the robot's limits, sends goals to the humanoid one at a
time, waits for their results, and reports the plan's end. A new plan preempts the running one.
The e-stop cancels everything at once and discards whatever was queued before it.
"""
from __future__ import annotations

import asyncio
import collections
import json
import logging
import os
import time
from pathlib import Path
from typing import Any

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor
from vta_runtime.messages.actions import ActionLimits, check_action

log = logging.getLogger("vta.controller")


class ControllerSettings(msgspec.Struct, kw_only=True):
    """Controller limits and timeouts.

    domain: the domain whose hard limits every step is held to (messages/actions.py ActionLimits: its
        move's distance and turn's angle `hard_max`; default "home_robot": 20 m, 720 deg), as the body is.
    max_move_m / max_turn_deg: a lower cap on this robot's single move (m) or turn (deg) than the domain's
        (default none).
    goal_timeout_s: wall seconds to wait for one goal's result before failing the plan (default 180).
    accept_timeout_s: wall seconds for the body to accept or refuse a goal (default 5).
    watch: actors whose heartbeats the controller depends on (default humanoid, intent, recovery).
    watchdog_s: a watched actor silent this long (wall s) stops the robot (default 2.5); one that vanishes
        (its process died, the router went) or restarts stops it at once. The running plan ends
        "aborted"; commands are refused until the actor is back; no old motion ever resumes on its own.
    journal: where the plan in progress is kept, so that a restarted controller reports how it ended
        ("aborted") instead of leaving it open (default "auto": out/state/controller-<robot>.json when the
        controller runs as its own process, none in the embedded single process; "" = none).
    """

    domain: str = "home_robot"
    max_move_m: float | None = None
    max_turn_deg: float | None = None
    goal_timeout_s: float = 180.0
    accept_timeout_s: float = 5.0
    watch: list[str] = msgspec.field(default_factory=lambda: ["humanoid", "intent", "recovery"])
    watchdog_s: float = 2.5
    journal: str = "auto"


class PlanJournal:
    """The plan in progress, on disk (one small JSON file, replaced atomically), so that the next start
    of the controller can report how a plan of a crashed one ended."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)

    def write(self, plan: m.Plan, results: list[dict[str, str]], step: int) -> None:
        rec = {"plan_id": plan.plan_id, "utterance_id": plan.utterance_id, "robot": plan.robot,
               "actions": [s.action for s in plan.steps], "results": results, "step": step, "t_wall": time.time()}
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.write_text(json.dumps(rec))
        os.replace(tmp, self.path)

    def clear(self) -> None:
        self.path.unlink(missing_ok=True)

    def take(self) -> dict[str, Any] | None:
        """The plan a previous run left open (and forget it), or None."""
        try:
            rec = json.loads(self.path.read_text())
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            log.warning("unreadable plan journal %s (%s): ignored", self.path, exc)
            rec = None
        self.clear()
        return rec if isinstance(rec, dict) and rec.get("plan_id") else None


def abandoned_result(rec: dict[str, Any], reason: str) -> m.PlanResult:
    """The PlanResult of a journalled plan that nobody finished: its done steps, then the running one aborted."""
    actions = [str(a) for a in rec.get("actions") or []]
    results = [dict(r) for r in rec.get("results") or [] if isinstance(r, dict)]
    step = min(len(results), max(len(actions) - 1, 0))
    results.append({"action": actions[step] if actions else "", "status": "aborted", "reason": reason})
    return m.PlanResult(plan_id=str(rec["plan_id"]), status="aborted", results=results,
                        utterance_id=str(rec.get("utterance_id") or ""), robot=str(rec.get("robot") or "robot1"))


def check_step(step: m.PlanStep, limits: ActionLimits) -> str:
    """'' if the step is an action for the body within the limits, else the reason to refuse it (a control
    step, an imported domain's action, one beyond a limit)."""
    return check_action(step, limits)


class ControllerActor(Actor):
    """Executes plans step by step through the humanoid's skills."""

    name = "controller"
    settings_type = ControllerSettings
    subscribes = (keys.PLAN, keys.ACTION, keys.ESTOP, keys.HEALTH)
    publishes = (keys.GOAL, keys.PLAN_RESULT)

    async def setup(self) -> None:
        from vta_runtime.understanding import load_domain

        domain = await asyncio.to_thread(load_domain, self.settings.domain)
        self.limits = ActionLimits.from_domain(domain).tightened(max_move_m=self.settings.max_move_m,
                                                                 max_turn_deg=self.settings.max_turn_deg)
        self._plan_task: asyncio.Task[Any] | None = None
        self._current: m.Plan | None = None
        self._waiters: dict[str, asyncio.Future[m.ActionResult]] = {}
        self._accepts: dict[str, asyncio.Future[m.ActionAccepted]] = {}
        self._stop_epoch = 0
        self._reported: set[str] = set()  # plans whose PlanResult went out (exactly one each)
        self.last_estop_mono = 0.0
        self._cancel = ("cancelled", "preempted")  # how the plan being cancelled ends: (status, reason)
        # results the dialog may not have heard (published during a loss, or left by a crashed controller):
        # published again when it is heard from again; the dialog and observers take a plan's end once
        self._recent: collections.deque[tuple[float, m.PlanResult]] = collections.deque(maxlen=64)
        self._unheard: dict[str, m.PlanResult] = {}
        path = self.settings.journal
        if path == "auto":
            path = "" if self.bus.config.mode == "embedded" else f"out/state/controller-{self.robot}.json"
        self.journal = PlanJournal(path) if path else None
        left = self.journal.take() if self.journal is not None else None
        if left is not None:
            res = abandoned_result(left, "the controller restarted while it ran")
            self.log.warning("plan %s of an earlier controller never ended: reporting it aborted", res.plan_id)
            self._unheard[res.plan_id] = res
        # start from "stopped": whatever an earlier controller left running on the body is cancelled
        self.publish(keys.GOAL, m.ActionCancel(mode="cancel"))
        self.watch_peers(self.settings.watch, self.settings.watchdog_s)
        if self._unheard:
            self.spawn(self._deliver_when_heard(), "deliver")

    # ---- faults --------------------------------------------------------------------------------
    async def peers_lost(self, names: list[str], reason: str) -> None:
        self.log.warning("watchdog: %s; stopping", reason)
        now = time.monotonic()
        # what went out just before the loss was noticed may have been lost with it
        for t, res in self._recent:
            if now - t <= self.settings.watchdog_s + 1.0:
                self._unheard[res.plan_id] = res
        self.estop(f"watchdog: {reason}", lost=names)
        await self._halt(reason)

    async def peers_back(self, names: list[str]) -> None:
        self._resend()  # taking commands again, too (a Plan is refused only while a peer is lost)

    async def peer_left(self, name: str) -> None:
        await self._halt(f"the {name} shut down")

    async def _deliver_when_heard(self) -> None:
        """Results left by an earlier controller go out once the dialog is listening (bounded wait)."""
        deadline = time.monotonic() + 30.0
        while "recovery" in self.watch.names and "recovery" not in self.watch.last_seen \
                and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
        self._resend()

    def _resend(self) -> None:
        pending, self._unheard = list(self._unheard.values()), {}
        for res in pending:
            self.log.info("publishing the end of plan %s again (%s)", res.plan_id, res.status)
            self.publish(keys.PLAN_RESULT, res)

    async def _halt(self, reason: str) -> None:
        """A fault: cancel what runs and what is queued; the plan ends aborted with the reason."""
        self._stop_epoch += 1
        for _key, queued in self.drop_queued():
            if isinstance(queued, m.Plan):
                self._finish(queued, "aborted", [{"action": s.action, "status": "aborted",
                                                 "reason": f"stopped before it started: {reason}"}
                                                for s in queued.steps[:1]])
        self.publish(keys.GOAL, m.ActionCancel(mode="cancel"))
        await self._preempt(reason, status="aborted")

    # ---- messages ------------------------------------------------------------------------------
    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.Health():
                pass  # the peer watch took it on arrival
            case m.Plan() if self.watch.lost:
                reason = f"I can't act while I can't hear the {', '.join(sorted(self.watch.lost))} actor"
                first = msg.steps[0].action if msg.steps else ""
                self._finish(msg, "rejected", [{"action": first, "status": "rejected", "reason": reason}])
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
            # a dead-man stop from a watchdog (the body's or this one's) is a fault, anything else a person's stop
            fault = bool(msg.lost) and key.split("/")[2] in ("controller", "humanoid")
            status = "aborted" if fault else "cancelled"
            for _key, queued in self.drop_queued():
                if isinstance(queued, m.Plan):  # it never started: say so, so nobody waits for it
                    self._finish(queued, status, [{"action": s.action, "status": status,
                                                   "reason": "stopped before it started"} for s in queued.steps[:1]])
            # the body got the same e-stop directly; this cancels what the controller would send next
            self.publish(keys.GOAL, m.ActionCancel(mode="cancel", utterance_id=msg.utterance_id))
            await self._preempt(f"stopped ({msg.reason[:200] or 'stop'})", status=status)

    async def shutdown(self, drain_timeout: float = 2.0) -> None:
        if self.state == "running":  # a plan that runs now ends here, and says why
            await self._halt("the controller shut down")
        await super().shutdown(drain_timeout)

    async def _preempt(self, reason: str, status: str = "cancelled") -> None:
        task, plan = self._plan_task, self._current
        if task is None or task.done() or plan is None:
            return
        self._cancel = (status, reason)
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
            for i, step in enumerate(plan.steps):
                if epoch != self._stop_epoch:
                    status = "cancelled"
                    break
                reason = check_step(step, self.limits)
                if reason:
                    results.append({"action": step.action, "status": "rejected", "reason": reason})
                    status = "rejected"
                    break
                if self.journal is not None:
                    self.journal.write(plan, results, i)
                res = await self._run_goal(plan, step)
                results.append({"action": step.action, "status": res.status, "reason": res.reason})
                if res.status != "succeeded":
                    status = res.status
                    break
        except asyncio.CancelledError:
            status, why = self._cancel
            done = len(results)
            if done < len(plan.steps):
                results.append({"action": plan.steps[done].action, "status": status,
                                "reason": why if status == "aborted" else
                                ("stopped" if epoch != self._stop_epoch else "preempted")})
            self._finish(plan, status, results)
            raise
        self._finish(plan, status, results)

    def _finish(self, plan: m.Plan, status: str, results: list[dict[str, str]]) -> None:
        if plan.plan_id in self._reported:
            return
        self._reported.add(plan.plan_id)
        if self._current is plan:
            self._current = None
            if self.journal is not None:
                self.journal.clear()
        res = m.PlanResult(plan_id=plan.plan_id, status=status, results=results, utterance_id=plan.utterance_id)
        self.publish(keys.PLAN_RESULT, res)
        self._recent.append((time.monotonic(), res))
        if self.watch is not None and "recovery" in self.watch.lost:
            self._unheard[res.plan_id] = res

    async def _run_goal(self, plan: m.Plan, step: m.PlanStep) -> m.ActionResult:
        loop = asyncio.get_running_loop()
        # the body gets the typed step the check read, as it is
        goal = m.ActionGoal(goal_id=m.new_id(), plan_id=plan.plan_id, step=step, utterance_id=plan.utterance_id)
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
