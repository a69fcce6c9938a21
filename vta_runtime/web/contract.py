"""From what the robot knows (parse outcomes, utterance records, robot state) to the HTTP contract's bodies."""
from __future__ import annotations

import datetime as dt
import math
import time
from typing import Any

from vta_runtime import messages as m
from vta_runtime.observer import UtteranceRecord
from vta_runtime.web import schemas as s

#: plan arguments renamed in the contract (the voice-to-action design's names); the rest keep their names
PARAMETER_NAMES = {"location": "target_location"}
INV_PARAMETER_NAMES = {v: k for k, v in PARAMETER_NAMES.items()}
#: what a dialog decision or a plan's end means as an execution's status
DIALOG_STATUS = {"execute": "executing", "ask": "asked", "reject": "refused", "stop": "stopped",
                 "cancelled": "cancelled", "timeout": "refused", "none": "ignored"}
#: rough durations for the estimate (real-time seconds): the body's skills at their usual speeds
NAV_SPEED_M_S, MOVE_SPEED_M_S, TURN_DEG_S, MANIPULATION_S, OTHER_S = 0.45, 0.4, 60.0, 6.0, 1.5


def _params(args: dict[str, Any]) -> dict[str, Any]:
    return {PARAMETER_NAMES.get(k, k): v for k, v in args.items() if k != "action"}


def intent_of(plan: list[dict[str, Any]], confidence: float, intent_name: str, slots: dict[str, Any]) -> s.Intent:
    """NAVIGATE {target_location} for one step, COMPLEX_TASK with subtasks for several, the intent's
    name (or UNKNOWN) when nothing would be done."""
    conf = round(float(confidence), 4)
    steps = [st for st in plan if st.get("action")]
    if len(steps) == 1:
        return s.Intent(action_type=str(steps[0]["action"]).upper(), parameters=_params(steps[0]), confidence=conf)
    if len(steps) > 1:
        subtasks = [s.Subtask(action_type=str(st["action"]).upper(), parameters=_params(st), confidence=conf)
                    for st in steps]
        return s.Intent(action_type="COMPLEX_TASK", parameters=_params(slots), confidence=conf, subtasks=subtasks)
    name = intent_name.split("+")[0] if intent_name else ""
    return s.Intent(action_type=name.upper() or "UNKNOWN", parameters=_params(slots), confidence=conf)


def extract_response(parse: Any, ms: float, capabilities: list[str]) -> s.ExtractIntentResponse:
    """The contract's answer for one ParseOutcome (what `vta parse --json` prints, plus the intent)."""
    j = parse.to_json()
    intent = intent_of(j["plan"], j["confidence"], j["intent"] or "", j["slots"])
    kinds = [t.action_type for t in intent.subtasks] or ([intent.action_type] if j["plan"] else [])
    caps = {c.upper() for c in capabilities}
    return s.ExtractIntentResponse(intent=intent, outcome=j["outcome"], reply=j["reply"] or "",
                                   intent_name=j["intent"] or "", slots=j["slots"], plan=j["plan"],
                                   processing_time=round(ms / 1000.0, 6),
                                   unsupported=sorted({k for k in kinds if caps and k not in caps}))


def status_of_record(rec: UtteranceRecord) -> str:
    if rec.dropped:
        return "no_speech"
    if rec.plan_status:
        return rec.plan_status
    if rec.dialog:
        return DIALOG_STATUS.get(rec.dialog, rec.dialog)
    return "pending"


def estimate_s(plan: list[dict[str, Any]], robot: m.RobotState | None, world: m.WorldState | None) -> float:
    """A rough duration of a plan in real-time seconds (straight-line distances, usual speeds)."""
    x, y = (robot.x, robot.y) if robot is not None else (0.0, 0.0)
    total = 0.0
    for st in plan:
        a = st.get("action")
        if a == "navigate":
            p = _where(str(st.get("location", "")), world)
            if p is None:
                total += 10.0
            else:
                total += 1.0 + 1.3 * math.hypot(p[0] - x, p[1] - y) / NAV_SPEED_M_S
                x, y = p
        elif a == "move":
            total += 1.0 + float(st.get("distance_m", 1.0) or 1.0) / MOVE_SPEED_M_S
        elif a == "turn":
            total += 0.5 + float(st.get("angle_deg", 90.0) or 90.0) / TURN_DEG_S
        elif a in ("pick", "place", "give"):
            total += MANIPULATION_S
        else:
            total += OTHER_S
    return round(total, 1)


def _where(name: str, world: m.WorldState | None) -> tuple[float, float] | None:
    if world is None:
        return None
    if name == "user":
        return world.user.x, world.user.y
    for table in (world.places, world.furniture, world.objects):
        if name in table:
            return table[name].x, table[name].y
    return None


def iso(t_wall: float) -> str:
    return dt.datetime.fromtimestamp(t_wall, dt.timezone.utc).isoformat(timespec="milliseconds")


def execution_of(rec: UtteranceRecord, robot: m.RobotState | None, world: m.WorldState | None,
                 confidence: float | None = None) -> s.Execution:
    """One utterance's story as the contract's Execution."""
    status = status_of_record(rec)
    plan = [dict(p) for p in rec.plan]
    total = len(plan)
    done = total if status in ("succeeded",) else min(rec.steps_done, total)
    progress = 1.0 if status == "succeeded" else ((done + rec.step_progress) / total if total else 0.0)
    # what was understood, as extract-intent says it: the plan asked about when nothing runs yet
    understood = plan or (rec.proposed if rec.dialog == "ask" else [])
    intent = intent_of(understood, rec.parse_confidence if confidence is None else confidence, rec.intent,
                       rec.slots) if (rec.intent or understood) else None
    est = est_at = None
    if status == "executing" and total:
        est = estimate_s(plan[done:], robot, world)
        est_at = iso(time.time() + est)
    return s.Execution(
        execution_id=rec.utterance_id, status=status, source=rec.source, text=rec.transcript,
        transcription=rec.transcript if rec.source == "audio" else "", intent=intent, outcome=rec.outcome,
        reply=rec.reply, plan=plan, steps_total=total, steps_done=done, progress=round(min(1.0, progress), 3),
        current_action=rec.current_action, results=list(rec.results), latency_ms=rec.latency_ms(),
        estimated_completion=est_at, estimated_duration_s=est)


def command_response(recs: list[UtteranceRecord], robot: m.RobotState | None,
                     world: m.WorldState | None) -> s.CommandResponse:
    """The answer to a command: the first utterance that was heard as speech leads."""
    execs = [execution_of(r, robot, world) for r in recs]
    lead = next((e for e in execs if e.status != "no_speech"), execs[0])
    return s.CommandResponse(status=lead.status, transcription=lead.text, intent=lead.intent,
                             execution_id=lead.execution_id, estimated_completion=lead.estimated_completion,
                             reply=lead.reply, outcome=lead.outcome, execution=lead, utterances=execs)


def robot_status(st: m.RobotState | None, current: str | None) -> s.RobotStatus:
    if st is None:
        return s.RobotStatus(connected=False, pose=None, room="", held_object="", current_action="", speed=0.0,
                             stopped=False, paused=False, sim_time=0.0, current_execution=None, estops=0)
    return s.RobotStatus(connected=True, pose=s.Pose(x=round(st.x, 4), y=round(st.y, 4), yaw=round(st.yaw, 2)),
                         room=st.room, held_object=st.held_object, current_action=st.activity,
                         speed=round(st.speed, 4), stopped=st.stopped, paused=st.paused,
                         sim_time=round(st.sim_time, 3), current_execution=current, estops=st.estops)


def map_of(world: m.WorldState | None, robot: m.RobotState | None, scene: m.SceneGeometry | None,
           poses: m.GeomPoses | None) -> dict[str, Any]:
    """The home in 2D for the console: walls, furniture, places, objects, people, the user and the robot (metres)."""
    walls: list[list[float]] = []
    if scene is not None and poses is not None:
        where = {n: i for i, n in enumerate(poses.names)}
        for g in scene.geoms:
            i = where.get(g.name)
            if g.body != "world" or g.type != "box" or i is None or len(g.size) < 2:
                continue
            walls.append([round(poses.pos[3 * i], 3), round(poses.pos[3 * i + 1], 3),
                          round(g.size[0], 3), round(g.size[1], 3)])
    out: dict[str, Any] = {"walls": walls, "places": {}, "furniture": {}, "objects": {}, "people": {}, "user": None,
                           "robot": None, "path": [list(p) for p in (poses.planned_path if poses else [])]}
    if world is not None:
        out["places"] = {k: {"x": p.x, "y": p.y, "room": p.room} for k, p in world.places.items()}
        out["furniture"] = {k: {"x": f.x, "y": f.y, "half_x": f.half_x, "half_y": f.half_y, "room": f.room}
                            for k, f in world.furniture.items()}
        out["objects"] = objects_of(world)
        out["people"] = people_of(world)
        out["user"] = {"x": world.user.x, "y": world.user.y, "yaw": world.user.yaw, "room": world.user.room}
    if robot is not None:
        out["robot"] = robot_json(robot)
    return out


def objects_of(world: m.WorldState) -> dict[str, Any]:
    return {k: {"x": round(o.x, 3), "y": round(o.y, 3), "color": o.color, "kind": o.kind, "held": o.held,
                "on": o.on} for k, o in world.objects.items()}


def people_of(world: m.WorldState) -> dict[str, Any]:
    """The home's people besides the user, by name (an older body publishes none)."""
    return {k: {"x": round(p.x, 3), "y": round(p.y, 3), "room": p.room, "posture": p.posture, "gesture": p.gesture}
            for k, p in getattr(world, "people", {}).items()}


def robot_json(st: m.RobotState) -> dict[str, Any]:
    return {"x": round(st.x, 3), "y": round(st.y, 3), "yaw": round(st.yaw, 1), "speed": round(st.speed, 3),
            "room": st.room, "held_object": st.held_object, "activity": st.activity, "stopped": st.stopped}
