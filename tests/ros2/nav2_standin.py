"""A stand-in ROS 2 robot at the world's edge: a Nav2 NavigateToPose server and a base with odometry.

Written with zenoh-ros2-sdk (not with the bridge's library): its service servers, publishers,
keys, liveliness tokens and attachments are the SDK's; message types come from rosbags' Jazzy store
and the type hashes it announces from tests/data/ros2/type_hashes.json (ROS 2's published values).
The base drives toward the goal at 2 m/s, publishes /odom at 20 Hz and NavigateToPose feedback
at 10 Hz, and takes cancels (a zero goal id: all goals). Everything it sees goes as JSON lines to
--out: goals, cancels, every /cmd_vel sample (raw CDR and attachment, for the test to decode).

    python tests/ros2/nav2_standin.py --router tcp/127.0.0.1:7447 --out events.jsonl
"""
import argparse
import json
import math
import threading
import time
from pathlib import Path

import numpy as np
import zenoh
from rosbags.typesys import Stores, get_typestore, get_types_from_msg
from zenoh_ros2_sdk import ROS2Publisher, ROS2ServiceServer, ZenohSession
from zenoh_ros2_sdk.keyexpr import topic_keyexpr

HASHES = {**(d := json.loads((Path(__file__).resolve().parents[1] / "data/ros2/type_hashes.json").read_text()))
          ["published"]["hashes"], **d["nav2_generated"]["hashes"]}
NAV = "nav2_msgs/action/NavigateToPose"
GOAL = "geometry_msgs/PoseStamped pose\nstring behavior_tree"
RESULT = "uint16 error_code\nstring error_msg"
FEEDBACK = ("geometry_msgs/PoseStamped current_pose\nbuiltin_interfaces/Duration navigation_time\n"
            "builtin_interfaces/Duration estimated_time_remaining\nint16 number_of_recoveries\nfloat32 distance_remaining")
SPEED = 2.0


class Robot:
    def __init__(self, router: str, out: Path, domain_id: int) -> None:
        host, port = router.removeprefix("tcp/").rsplit(":", 1)
        self.sdk = ZenohSession.get_instance(host, int(port))
        self.out = out.open("a", buffering=1)
        self.lock = threading.Lock()
        self.x, self.y, self.yaw = 9.3, 3.75, math.pi  # docked at the charging station
        self.goals: dict[bytes, dict] = {}  # goal id -> {"target", "status", "done": Event}
        self.vx = 0.0
        self._types()
        kw = dict(router_ip=host, router_port=int(port), domain_id=domain_id, node_name="bt_navigator")
        base = "/navigate_to_pose/_action"
        self.send_goal = ROS2ServiceServer(f"{base}/send_goal", "nav2_msgs/action/NavigateToPose_SendGoal",
                                           callback=self.on_goal, type_hash=HASHES[f"{NAV}_SendGoal"],
                                           request_definition=f"unique_identifier_msgs/UUID goal_id\n{NAV}_Goal goal",
                                           response_definition="bool accepted\nbuiltin_interfaces/Time stamp", **kw)
        self.get_result = ROS2ServiceServer(f"{base}/get_result", "nav2_msgs/action/NavigateToPose_GetResult",
                                            mode="queue", type_hash=HASHES[f"{NAV}_GetResult"],
                                            request_definition="unique_identifier_msgs/UUID goal_id",
                                            response_definition=f"int8 status\n{NAV}_Result result", **kw)
        self.cancel = ROS2ServiceServer(f"{base}/cancel_goal", "action_msgs/srv/CancelGoal", callback=self.on_cancel,
                                        type_hash=HASHES["action_msgs/srv/CancelGoal"],
                                        request_definition="action_msgs/GoalInfo goal_info",
                                        response_definition="int8 return_code\naction_msgs/GoalInfo[] goals_canceling",
                                        **kw)
        self.feedback = ROS2Publisher(f"{base}/feedback", f"{NAV}_FeedbackMessage", type_hash=HASHES[f"{NAV}_FeedbackMessage"], **kw)
        self.odom = ROS2Publisher("/odom", "nav_msgs/msg/Odometry", type_hash=HASHES["nav_msgs/msg/Odometry"], **kw)
        key = topic_keyexpr(domain_id, "/cmd_vel", "geometry_msgs::msg::dds_::Twist_", HASHES["geometry_msgs/msg/Twist"])
        self.cmd_sub = self.sdk.session.declare_subscriber(key, self.on_cmd_vel)
        self.T = self.sdk.store.types
        threading.Thread(target=self.serve_results, daemon=True).start()
        threading.Thread(target=self.drive, daemon=True).start()
        self.event("ready")

    def _types(self) -> None:
        """The SDK's store gets Jazzy's messages from rosbags and the Nav2 action's parts (the SDK would
        fetch definitions from the network otherwise)."""
        jazzy = get_typestore(Stores.ROS2_JAZZY)
        self.sdk.store.register(dict(jazzy.fielddefs))
        for name, text in ((f"{NAV}_Goal", GOAL), (f"{NAV}_Result", RESULT), (f"{NAV}_Feedback", FEEDBACK),
                           (f"{NAV}_FeedbackMessage", f"unique_identifier_msgs/UUID goal_id\n{NAV}_Feedback feedback")):
            self.sdk.store.register(get_types_from_msg(text, name))
        for name in list(self.sdk.store.fielddefs):
            self.sdk._registered_types.setdefault(name, name)

    def event(self, kind: str, **data) -> None:
        self.out.write(json.dumps({"event": kind, "t_mono": time.monotonic(), "t_wall": time.time(), **data}) + "\n")

    # ---- the action server ------------------------------------------------------------------------
    def on_goal(self, req):
        gid = bytes(req.goal_id.uuid)
        p = req.goal.pose
        q = p.pose.orientation
        target = (p.pose.position.x, p.pose.position.y, math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z))
        with self.lock:
            for other in self.goals.values():  # Nav2 preempts the running goal
                if other["status"] == 2:
                    other["status"] = 6
                    other["done"].set()
            self.goals[gid] = {"target": target, "status": 2, "done": threading.Event()}
        self.event("goal", goal_id=gid.hex(), x=target[0], y=target[1], yaw_deg=math.degrees(target[2]),
                   frame_id=p.header.frame_id, behavior_tree=req.goal.behavior_tree)
        return self.T["nav2_msgs/srv/msg/NavigateToPose_SendGoal_Response"](
            accepted=True, stamp=self.T["builtin_interfaces/msg/Time"](sec=int(time.time()), nanosec=0))

    def on_cancel(self, req):
        gid = bytes(req.goal_info.goal_id.uuid)
        cancelled = []
        with self.lock:
            for g, goal in self.goals.items():
                if goal["status"] == 2 and (gid == bytes(16) or g == gid):
                    goal["status"] = 5
                    goal["done"].set()
                    cancelled.append(g)
            self.vx = 0.0
        self.event("cancel", goal_id=gid.hex(), cancelled=[g.hex() for g in cancelled])
        info = self.T["action_msgs/msg/GoalInfo"]
        return self.T["action_msgs/srv/msg/CancelGoal_Response"](
            return_code=0 if cancelled else 2,
            goals_canceling=[info(goal_id=self.T["unique_identifier_msgs/msg/UUID"](uuid=np.frombuffer(g, np.uint8)),
                                  stamp=self.T["builtin_interfaces/msg/Time"](sec=0, nanosec=0)) for g in cancelled])

    def serve_results(self) -> None:
        while True:
            key, req = self.get_result.take_request()
            gid = bytes(req.goal_id.uuid)
            threading.Thread(target=self.answer_result, args=(key, gid), daemon=True).start()

    def answer_result(self, key, gid: bytes) -> None:
        goal = self.goals.get(gid)
        if goal is None:
            status = 0
        else:
            goal["done"].wait()
            status = goal["status"]
        self.event("result", goal_id=gid.hex(), status=status)
        result = self.T[f"{NAV}_Result"](error_code=0 if status == 4 else 9000, error_msg="")
        self.get_result.send_response(key, self.T["nav2_msgs/srv/msg/NavigateToPose_GetResult_Response"](
            status=status, result=result))

    # ---- the base -------------------------------------------------------------------------------------
    def on_cmd_vel(self, sample: zenoh.Sample) -> None:
        att = sample.attachment
        self.event("cmd_vel", cdr=sample.payload.to_bytes().hex(), attachment=att.to_bytes().hex() if att else "")

    def drive(self) -> None:
        T, tick, dt = self.T, 0, 0.05
        while True:
            time.sleep(dt)
            tick += 1
            with self.lock:
                active = [(g, goal) for g, goal in self.goals.items() if goal["status"] == 2]
                left = 0.0
                if active:
                    gid, goal = active[-1]
                    tx, ty, tyaw = goal["target"]
                    left = math.hypot(tx - self.x, ty - self.y)
                    step = min(left, SPEED * dt)
                    if left > 1e-6:
                        self.x += step * (tx - self.x) / left
                        self.y += step * (ty - self.y) / left
                    self.vx = SPEED if left > 0.05 else 0.0
                    if left <= 0.05:
                        self.yaw, goal["status"] = tyaw, 4
                        goal["done"].set()
                else:
                    self.vx = 0.0
                x, y, yaw, vx = self.x, self.y, self.yaw, self.vx
            half = yaw / 2
            pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                               orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)))
            header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id="odom")
            v3 = T["geometry_msgs/msg/Vector3"]
            self.odom.publish(header=header, child_frame_id="base_link",
                              pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                              twist=T["geometry_msgs/msg/TwistWithCovariance"](
                                  twist=T["geometry_msgs/msg/Twist"](linear=v3(x=vx, y=0.0, z=0.0), angular=v3(x=0.0, y=0.0, z=0.0)),
                                  covariance=np.zeros(36)))
            if active and tick % 2 == 0:
                dur = T["builtin_interfaces/msg/Duration"]
                fb = T[f"{NAV}_Feedback"](current_pose=T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose),
                                          navigation_time=dur(sec=0, nanosec=0), estimated_time_remaining=dur(sec=int(left / SPEED), nanosec=0),
                                          number_of_recoveries=0, distance_remaining=float(left))
                self.feedback.publish(goal_id=T["unique_identifier_msgs/msg/UUID"](uuid=np.frombuffer(gid, np.uint8)), feedback=fb)


def main() -> None:
    global SPEED
    ap = argparse.ArgumentParser()
    ap.add_argument("--router", required=True)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--domain-id", type=int, default=0)
    ap.add_argument("--speed", type=float, default=2.0, help="m/s toward the goal (default 2)")
    a = ap.parse_args()
    SPEED = a.speed
    Robot(a.router, a.out, a.domain_id)
    threading.Event().wait()


if __name__ == "__main__":
    main()
