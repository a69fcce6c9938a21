"""The ROS 2 bridge end to end, over a real zenoh router, with a stand-in Nav2 robot written with
another library (tests/ros2/nav2_standin.py: zenoh-ros2-sdk), and no ROS installed.

What a user of a ROS 2 robot cares about: "go to the kitchen" becomes a NavigateToPose goal to the
kitchen's pose in the map frame and the plan step succeeds when Nav2 says so; "stop" during the
navigation zeroes /cmd_vel within the stop latency and cancels the goal; the topics a ROS 2
machine sees decode (Cyclone DDS's CDR) into the right values and the graph shows the node and
its endpoints; a typed command on /vta/command drives the robot; garbage on an input is counted.
"""
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest
import zenoh

from tests.conftest import ROOT, run_report, terminate
from tests.ros2.dds_types import Bool, String, Twist, Vector3

from vta_runtime.ros2 import Attachment, Interfaces, data_key
from vta_runtime.testing import EmbeddedRobot, until

KITCHEN = (2.0, 5.4, 90.0)
BEDROOM = (2.4, 2.2, -90.0)
STOP_LATENCY_S = 0.3  # the runtime's stop target (tests/integration/test_physical_outcomes.py)


def events(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.exists() else []


def start_standin(router: str, out: Path, *, speed: float = 2.0, env: dict | None = None) -> subprocess.Popen:
    """Start the stand-in Nav2 robot on `router` (tcp/HOST:PORT) and wait until it is ready."""
    proc = subprocess.Popen([sys.executable, str(ROOT / "tests/ros2/nav2_standin.py"), "--router", router,
                             "--out", str(out), "--speed", str(speed)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not any(e["event"] == "ready" for e in events(out)):
        if proc.poll() is not None or time.monotonic() > deadline:
            terminate(proc)
            raise AssertionError("the stand-in robot did not start: " + proc.stderr.read().decode()[-3000:])
        time.sleep(0.1)
    return proc


@pytest.fixture
def nav2_robot(router, tmp_path):
    """The stand-in Nav2 robot on the router; yields (endpoint, events file)."""
    out = tmp_path / "robot.jsonl"
    proc = start_standin(router, out)
    try:
        yield router, out
    finally:
        terminate(proc)


class Sniffer:
    """What a ROS 2 machine on the router sees: every sample under <domain>/** and the graph's tokens."""

    def __init__(self, endpoint: str) -> None:
        conf = zenoh.Config()
        conf.insert_json5("mode", '"client"')
        conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(conf)
        self.samples: list[tuple[str, bytes, bytes]] = []
        self.tokens: set[str] = set()
        self._sub = self.session.declare_subscriber("0/**", lambda s: self.samples.append(
            (str(s.key_expr), s.payload.to_bytes(), s.attachment.to_bytes() if s.attachment else b"")))
        self._lv = self.session.liveliness().declare_subscriber("@ros2_lv/0/**", self._token, history=True)

    def _token(self, s: zenoh.Sample) -> None:
        (self.tokens.add if s.kind == zenoh.SampleKind.PUT else self.tokens.discard)(str(s.key_expr))

    def on(self, key: str) -> list[tuple[bytes, bytes]]:
        return [(p, a) for k, p, a in self.samples if k == key]

    def close(self) -> None:
        self.session.close()


def test_go_to_the_kitchen_is_a_nav2_goal_that_succeeds(nav2_robot, tmp_path):
    endpoint, robot_events = nav2_robot
    r = run_report(tmp_path, "--ros2", endpoint, "--text", "go to the kitchen", "--fast", timeout=240)
    utt = r["utterances"][0]
    assert utt["intent"] == "navigate"
    assert utt["results"] == [{"action": "navigate", "status": "succeeded", "reason": ""}]
    goals = [e for e in events(robot_events) if e["event"] == "goal"]
    assert len(goals) == 1, goals
    g = goals[0]
    assert g["frame_id"] == "map"
    assert (g["x"], g["y"]) == pytest.approx(KITCHEN[:2]) and g["yaw_deg"] == pytest.approx(KITCHEN[2])
    assert [e["status"] for e in events(robot_events) if e["event"] == "result"] == [4]  # SUCCEEDED
    bot = r["world"]["robot"]  # the robot state came from the stand-in's /odom
    assert math.hypot(bot["x"] - KITCHEN[0], bot["y"] - KITCHEN[1]) < 0.1


def test_turn_left_is_a_timed_velocity_command(nav2_robot, tmp_path):
    """A turn goes to the ROS 2 robot as the typed step the controller checked: a quarter turn to the left at
    the mapping's angular speed (30 deg/s for 3 s), then zero."""
    endpoint, robot_events = nav2_robot
    r = run_report(tmp_path, "--ros2", endpoint, "--text", "turn left", "--fast", timeout=240)
    utt = r["utterances"][0]
    assert utt["plan"] == [{"action": "turn", "direction": "left", "angle_deg": 90.0}], utt
    assert utt["results"] == [{"action": "turn", "status": "succeeded", "reason": ""}], utt
    twists = [(e["t_mono"], Twist.deserialize(bytes.fromhex(e["cdr"]))) for e in events(robot_events)
              if e["event"] == "cmd_vel"]
    turning = [t for t, tw in twists if tw.angular.z > 0]
    assert turning and all(tw.angular.z == pytest.approx(math.radians(30.0)) for _t, tw in twists if tw.angular.z)
    assert 2.0 < turning[-1] - turning[0] < 3.5, (turning[0], turning[-1])
    assert twists[-1][1] == Twist(Vector3(0.0, 0.0, 0.0), Vector3(0.0, 0.0, 0.0))


def test_stop_during_navigation_zeroes_cmd_vel_and_cancels_the_goal(nav2_robot, tmp_path):
    endpoint, robot_events = nav2_robot
    r = run_report(tmp_path, "--ros2", endpoint, "--text", "go to the bedroom", "--text", "stop",
                   "--interrupt-after", "1.0", "--fast", timeout=240)
    nav = r["utterances"][0]
    assert nav["results"][0]["action"] == "navigate" and nav["results"][0]["status"] == "cancelled", nav["results"]
    assert r["stops"], "no e-stop was published"
    t_stop = min(s["t_mono"] for s in r["stops"])
    ev = events(robot_events)
    goal = next(e for e in ev if e["event"] == "goal")
    assert goal["t_mono"] < t_stop
    twists = [(e["t_mono"], Twist.deserialize(bytes.fromhex(e["cdr"]))) for e in ev if e["event"] == "cmd_vel"]
    zero = Twist(Vector3(0.0, 0.0, 0.0), Vector3(0.0, 0.0, 0.0))
    after = [(t, tw) for t, tw in twists if t >= t_stop]
    assert after and after[0][1] == zero, f"no zero Twist after the stop: {after[:3]}"
    assert after[0][0] - t_stop <= STOP_LATENCY_S, f"zero Twist {after[0][0] - t_stop:.3f} s after the stop"
    assert all(tw == zero for _t, tw in after), "a non-zero velocity after the stop"
    # the cancel that ended the goal (it can reach the robot a few ms before the run's own observer stamps
    # the e-stop: compare with the stop, not with the cancels that came after it)
    cancels = [e for e in ev if e["event"] == "cancel" and goal["goal_id"] in e["cancelled"]]
    assert cancels, [e for e in ev if e["event"] == "cancel"]
    assert cancels[0]["t_mono"] - t_stop <= STOP_LATENCY_S
    assert [e["status"] for e in ev if e["event"] == "result" and e["goal_id"] == goal["goal_id"]] == [5]  # CANCELED
    bot = r["world"]["robot"]
    assert math.hypot(bot["x"] - BEDROOM[0], bot["y"] - BEDROOM[1]) > 1.0, "the robot went on after the stop"
    first = next(e for e in ev if e["event"] == "cmd_vel" and e["t_mono"] >= t_stop)
    assert len(Attachment.decode(bytes.fromhex(first["attachment"])).gid) == 16


async def test_ros2_sees_the_node_its_topics_and_right_values(nav2_robot):
    endpoint, _ = nav2_robot
    from zenoh_ros2_sdk.discovery import _parse_liveliness_keyexpr  # how the SDK's `topic list` reads tokens

    sniff = Sniffer(endpoint)
    h = Interfaces().type_hash

    def values(topic: str, typ: str, cls):
        return [(cls.deserialize(p), Attachment.decode(a)) for p, a in sniff.on(data_key(0, topic, typ, h(typ)))]

    try:
        async with EmbeddedRobot(["ros2", "controller", "recovery", "intent"], settings={
                "ros2": {"connect": [endpoint]}, "controller": {"watch": ["ros2", "intent", "recovery"]}}) as robot:
            assert await until(lambda: any("/NN/" in t and t.endswith("/vta_bridge") for t in sniff.tokens), 10), \
                "the node is not in the ROS 2 graph"
            graph = {(p["kind"], p["qualified_name"], p["dds_type"]) for p in map(_parse_liveliness_keyexpr, sniff.tokens) if p}
            for kind, name, typ in [("MP", "/vta/transcript", "std_msgs::msg::dds_::String_"),
                                    ("MP", "/vta/intent", "std_msgs::msg::dds_::String_"),
                                    ("MP", "/vta/robot_says", "std_msgs::msg::dds_::String_"),
                                    ("MP", "/vta/estop", "std_msgs::msg::dds_::Bool_"),
                                    ("MP", "/cmd_vel", "geometry_msgs::msg::dds_::Twist_"),
                                    ("MS", "/vta/command", "std_msgs::msg::dds_::String_"),
                                    ("MS", "/odom", "nav_msgs::msg::dds_::Odometry_"),
                                    ("SC", "/navigate_to_pose/_action/send_goal",
                                     "nav2_msgs::action::dds_::NavigateToPose_SendGoal_"),
                                    ("SC", "/navigate_to_pose/_action/cancel_goal", "action_msgs::srv::dds_::CancelGoal_"),
                                    ("MS", "/navigate_to_pose/_action/feedback",
                                     "nav2_msgs::action::dds_::NavigateToPose_FeedbackMessage_")]:
                assert (kind, name, typ) in graph, (kind, name)

            # a typed command from ROS 2 drives the robot, through the same understanding as speech
            cmd = data_key(0, "/vta/command", "std_msgs/msg/String", h("std_msgs/msg/String"))
            sniff.session.put(cmd, b"\x00\x01\x00\x00\xff\xff\xff\x7fgarbage")  # malformed CDR first
            sniff.session.put(cmd, String("go to the kitchen").serialize())
            assert await until(lambda: robot.obs.robot and math.hypot(robot.state.x - KITCHEN[0],
                                                                      robot.state.y - KITCHEN[1]) < 0.1, 60)
            assert await until(lambda: any(r.results for r in robot.obs.utterances.values()), 10)
            assert robot.actors["ros2"].counters["decode_errors"] == 1  # counted, survived
            await robot.say("stop")
            assert await until(lambda: len(values("/vta/intent", "std_msgs/msg/String", String)) >= 2 and
                               any(b.data for b, _ in values("/vta/estop", "std_msgs/msg/Bool", Bool)), 10)

        intents = [(json.loads(s.data), a) for s, a in values("/vta/intent", "std_msgs/msg/String", String)]
        says = [s.data for s, _ in values("/vta/robot_says", "std_msgs/msg/String", String)]
        estops = [b.data for b, _ in values("/vta/estop", "std_msgs/msg/Bool", Bool)]
        assert [i["intent"] for i, _ in intents] == ["navigate", "stop"]
        assert intents[0][0]["slots"] == {"location": "kitchen"} and intents[0][0]["outcome"] == "act"
        assert "Going to the kitchen." in says
        assert estops[0] is False and estops[-1] is True  # released at start, latched on the stop
        seqs = [a.sequence_number for _, a in intents]
        assert seqs == sorted(seqs) and len({a.gid for _, a in intents}) == 1 and len(intents[0][1].gid) == 16
        assert all(abs(a.timestamp_ns - time.time_ns()) < 120e9 for _, a in intents)
    finally:
        sniff.close()
