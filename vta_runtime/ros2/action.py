"""A ROS 2 action client as rcl_action makes one, over rmw_zenoh.

An action ``/navigate_to_pose`` of type ``nav2_msgs/action/NavigateToPose`` is three services and
two topics under ``/navigate_to_pose/_action/``: ``send_goal`` (goal id + goal -> accepted),
``get_result`` (goal id -> status + result, answered when the goal ends), ``cancel_goal``
(action_msgs/srv/CancelGoal), ``feedback`` (goal id + feedback) and ``status``
(action_msgs/msg/GoalStatusArray). Replies and samples arrive on zenoh's threads as CDR; the
``decode_*`` methods turn them into values (CdrError for bytes that are not).
"""
from __future__ import annotations

import math
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .interfaces import CdrError
from .keys import Durability, Qos
from .node import Node

#: action_msgs/msg/GoalStatus
STATUS = {0: "unknown", 1: "accepted", 2: "executing", 3: "canceling", 4: "succeeded", 5: "canceled", 6: "aborted"}
TERMINAL = {4, 5, 6}
#: action_msgs/srv/CancelGoal return codes
CANCEL_CODES = {0: "none", 1: "rejected", 2: "unknown goal id", 3: "goal terminated"}
#: a zero goal id with a zero stamp cancels every goal of the server
ALL_GOALS = bytes(16)
#: rcl_action's status topic: reliable, transient local, keep last 1
STATUS_QOS = Qos(durability=Durability.TRANSIENT_LOCAL, depth=1)

Reply = Callable[[bytes | None, str], None]


def new_goal_id() -> bytes:
    return uuid.uuid4().bytes


def pose_stamped(x: float, y: float, yaw_deg: float, frame_id: str) -> dict:
    """A geometry_msgs/PoseStamped in `frame_id`, stamp zero (Nav2: 'the latest transform')."""
    half = math.radians(yaw_deg) / 2
    return {"header": {"frame_id": frame_id},
            "pose": {"position": {"x": float(x), "y": float(y)},
                     "orientation": {"z": math.sin(half), "w": math.cos(half)}}}


def yaw_deg(q: Any) -> float:
    """Yaw in degrees of a geometry_msgs/Quaternion."""
    return math.degrees(math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)))


@dataclass(frozen=True)
class Outcome:
    """The end of a goal as get_result tells it."""

    status: int
    result: Any = None
    note: str = ""

    @property
    def name(self) -> str:
        return STATUS.get(self.status, f"status {self.status}")


class ActionClient:
    """The client half of one ROS 2 action."""

    def __init__(self, node: Node, name: str, action_type: str, *,
                 on_feedback: Callable[[bytes], None] | None = None,
                 on_status: Callable[[bytes], None] | None = None,
                 send_goal_hash: str = "", get_result_hash: str = "") -> None:
        self.node, self.action_type = node, action_type
        self.name = node.resolve(name)
        base = f"{self.name}/_action"
        self._send = node.client(f"{base}/send_goal", f"{action_type}_SendGoal", type_hash=send_goal_hash)
        self._result = node.client(f"{base}/get_result", f"{action_type}_GetResult", type_hash=get_result_hash)
        self._cancel = node.client(f"{base}/cancel_goal", "action_msgs/srv/CancelGoal")
        self._subs = []
        if on_feedback is not None:
            self._subs.append(node.subscription(f"{base}/feedback", f"{action_type}_FeedbackMessage",
                                                lambda p, _a: on_feedback(p)))
        if on_status is not None:
            self._subs.append(node.subscription(f"{base}/status", "action_msgs/msg/GoalStatusArray",
                                                lambda p, _a: on_status(p), STATUS_QOS))

    @property
    def send_goal_key(self) -> str:
        return self._send.key

    @property
    def send_goal_hash(self) -> str:
        return self._send.type_hash

    def send_goal(self, goal_id: bytes, goal: dict, on_reply: Reply, timeout_s: float) -> None:
        self._send.call({"goal_id": {"uuid": list(goal_id)}, "goal": goal}, on_reply, timeout_s)

    def get_result(self, goal_id: bytes, on_reply: Reply, timeout_s: float) -> None:
        self._result.call({"goal_id": {"uuid": list(goal_id)}}, on_reply, timeout_s)

    def cancel(self, goal_id: bytes, on_reply: Reply, timeout_s: float) -> None:
        """Cancel one goal (ALL_GOALS: every goal of the server)."""
        self._cancel.call({"goal_info": {"goal_id": {"uuid": list(goal_id)}}}, on_reply, timeout_s)

    # ---- decoding -------------------------------------------------------------------------------
    def _decode(self, suffix: str, payload: bytes) -> Any:
        return self.node.interfaces.decode(f"{self.action_type}_{suffix}", payload)

    def decode_accepted(self, payload: bytes) -> bool:
        return bool(self._decode("SendGoal_Response", payload).accepted)

    def decode_outcome(self, payload: bytes) -> Outcome:
        """The goal's end; a result that does not decode still gives its status (the first field)."""
        try:
            r = self._decode("GetResult_Response", payload)
            return Outcome(int(r.status), r.result)
        except CdrError as exc:
            if len(payload) >= 5:  # CDR header, then int8 status: readable whatever the result type
                return Outcome(int.from_bytes(payload[4:5], "little", signed=True), None,
                               f"result not readable ({exc})")
            raise

    def decode_feedback(self, payload: bytes) -> tuple[bytes, Any]:
        fb = self._decode("FeedbackMessage", payload)
        return bytes(fb.goal_id.uuid), fb.feedback

    def decode_status(self, payload: bytes) -> dict[bytes, int]:
        msg = self.node.interfaces.decode("action_msgs/msg/GoalStatusArray", payload)
        return {bytes(s.goal_info.goal_id.uuid): int(s.status) for s in msg.status_list}

    def decode_cancel(self, payload: bytes) -> tuple[int, list[bytes]]:
        r = self.node.interfaces.decode("action_msgs/srv/CancelGoal_Response", payload)
        return int(r.return_code), [bytes(g.goal_id.uuid) for g in r.goals_canceling]

    def close(self) -> None:
        for c in (self._send, self._result, self._cancel, *self._subs):
            c.close()
