"""The ROS 2 bridge in the secure profile, on a real eclipse-zenoh router with the generated rules.

The ROS 2 robot's nodes join the runtime's router with their own credential (``ros2-robot``, as
rmw_zenoh's ZENOH_SESSION_CONFIG_URI); what a user cares about: only the bridge (and the robot's
own nodes) can put a velocity on /cmd_vel or send Nav2 a goal; a microphone's, the web gateway's or
the operator's credential cannot, nor read the ROS 2 domain; the robot's nodes cannot speak as the
bridge (/vta/estop, its node in the graph); and the bridge works with its credential end to end.
"""
from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path

import pytest
import zenoh

from tests.conftest import ROOT, free_port, terminate, vta_argv, write_deployment
from tests.ros2.dds_types import Bool, Twist, Vector3
from tests.ros2.test_bridge import KITCHEN, events, start_standin
from tests.security.conftest import run_secure_router
from vta_runtime.ros2 import Interfaces, data_key
from vta_runtime.security import init_deployment

USERS = ["ros2", "controller", "recovery", "intent", "mic", "gateway"]
H = Interfaces().type_hash
CMD_VEL = data_key(0, "/cmd_vel", "geometry_msgs/msg/Twist", H("geometry_msgs/msg/Twist"))
ESTOP = data_key(0, "/vta/estop", "std_msgs/msg/Bool", H("std_msgs/msg/Bool"))
NAV = "nav2_msgs/action/NavigateToPose_SendGoal"
SEND_GOAL = data_key(0, "/navigate_to_pose/_action/send_goal", NAV, H(NAV))
BRIDGE_TOKEN = "@ros2_lv/0/zid/1/1/NN/%/%/vta_bridge"
MOVE = Twist(Vector3(0.5, 0.0, 0.0), Vector3(0.0, 0.0, 0.0)).serialize()


@pytest.fixture(scope="module")
def ros2_router(tmp_path_factory):
    port = free_port()
    d = tmp_path_factory.mktemp("secure-ros2")
    init_deployment(d, actors=USERS, port=port)
    yield from run_secure_router(d, port)


def session(d: Path, user: str) -> zenoh.Session:
    return zenoh.open(zenoh.Config.from_file(str(d / "clients" / f"{user}.json5")))


def wait_for(cond, timeout: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


def test_only_the_bridge_and_the_robot_drive_and_nobody_speaks_as_the_bridge(ros2_router):
    endpoint, d, log = ros2_router
    got: list[tuple[str, str, bytes]] = []  # (receiver, key, payload)
    goals: list[str] = []
    tokens: set[str] = set()  # the graph as a robot node sees it
    graph: set[str] = set()  # as the bridge sees it
    names = ["ros2", "ros2-robot", "mic", "gateway", "operator"]
    s = {u: session(d, u) for u in names}
    watcher = session(d, "ros2-robot")  # a second robot node: sees what reaches the ROS 2 side
    snoop = session(d, "mic")  # a second mic session: what a mic could read of the ROS 2 domain
    try:
        subs = [watcher.declare_subscriber("0/**", lambda x: got.append(("robot", str(x.key_expr), x.payload.to_bytes()))),
                snoop.declare_subscriber("0/**", lambda x: got.append(("mic", str(x.key_expr), x.payload.to_bytes()))),
                watcher.liveliness().declare_subscriber(
                    "@ros2_lv/0/**", lambda x: (tokens.add if x.kind == zenoh.SampleKind.PUT else tokens.discard)(
                        str(x.key_expr))),
                s["ros2"].liveliness().declare_subscriber("@ros2_lv/0/**", lambda x: graph.add(str(x.key_expr))),
                # the robot's Nav2: accepts every goal it is sent, and says whose
                watcher.declare_queryable(SEND_GOAL, lambda q: (goals.append(q.payload.to_bytes().decode()),
                                                                q.reply(SEND_GOAL, b"accepted")))]
        time.sleep(1.0)  # declarations reach the router
        for u in ("mic", "gateway", "operator", "ros2"):
            s[u].put(CMD_VEL, MOVE)
            replies = list(s[u].get(SEND_GOAL, payload=u.encode(), timeout=2.0))
            assert bool([r for r in replies if r.ok]) == (u == "ros2"), (u, replies)
        s["ros2-robot"].put(ESTOP, Bool(True).serialize())  # the robot forging the bridge's e-stop
        s["ros2"].put(ESTOP, Bool(False).serialize())
        tok_bridge = s["ros2"].liveliness().declare_token(BRIDGE_TOKEN)
        tok_forged = s["ros2-robot"].liveliness().declare_token(BRIDGE_TOKEN.replace("/zid/", "/zid2/"))
        tok_robot = s["ros2-robot"].liveliness().declare_token("@ros2_lv/0/zid3/1/1/NN/%/%/bt_navigator")
        tok_other = s["ros2"].liveliness().declare_token("@ros2_lv/0/zid4/1/1/NN/%/%/bt_navigator")
        assert wait_for(lambda: sum(k == CMD_VEL for _r, k, _p in got) >= 1 and len(tokens) >= 2)
        time.sleep(1.0)  # anything denied would have arrived by now
        # only the bridge's velocity and goal reached the robot
        assert [(r, k) for r, k, _p in got if k == CMD_VEL] == [("robot", CMD_VEL)], got
        assert goals == ["ros2"], goals
        # the robot's nodes' forged e-stop reached nobody; the bridge's own reached the robot
        assert [(r, Bool.deserialize(p).data) for r, k, p in got if k == ESTOP] == [("robot", False)], got
        # the mic reads nothing of the ROS 2 domain
        assert not [g for g in got if g[0] == "mic"]
        # in the graph: the bridge's node and the robot's own, not a forged bridge nor the bridge posing as Nav2
        assert tokens == {BRIDGE_TOKEN, "@ros2_lv/0/zid3/1/1/NN/%/%/bt_navigator"}, tokens
        assert "@ros2_lv/0/zid3/1/1/NN/%/%/bt_navigator" in graph, graph  # the bridge watches Nav2's tokens
        for t in (tok_bridge, tok_forged, tok_robot, tok_other):
            t.undeclare()
        for sub in subs:
            sub.undeclare()
    finally:
        for x in [*s.values(), watcher, snoop]:
            x.close()
    text = log.read_text(errors="replace")
    assert "Username(mic)" in text and f"unauthorized to Put (ingress) on {CMD_VEL}" in text
    assert " is authorized to " not in text


def test_the_bridge_drives_a_nav2_robot_with_its_credential_end_to_end(tmp_path):
    """`vta up` on a secure deployment like the ros2-secure profile: the stand-in Nav2 robot joins the same
    TLS router with the ros2-robot credential, as an rmw_zenoh node would (ZENOH_SESSION_CONFIG_URI)."""
    port = free_port()
    sec = tmp_path / "secure"
    actors = ["ros2", "controller", "recovery", "intent"]
    init_deployment(sec, actors=actors, port=port)
    endpoint = f"tls/127.0.0.1:{port}"
    toml = Path(write_deployment(tmp_path, endpoint, actors, security_dir=sec))
    # the router is started here (the robot must be up before the command is sent), `vta up` joins it
    toml.write_text(toml.read_text().replace("[router]\n", "[router]\nstart = false\n", 1)
                    + f'[actors.ros2]\nzenoh_config = "{sec / "clients/ros2.json5"}"\n'
                    '[actors.controller]\nwatch = ["ros2", "intent", "recovery"]\n')
    robot_events = tmp_path / "robot.jsonl"
    env = dict(os.environ, ZENOH_SESSION_CONFIG_URI=str(sec / "clients/ros2-robot.json5"),
               ZENOH_CONFIG_OVERRIDE=f'connect/endpoints=["{endpoint}"]')
    router = None
    standin = None
    try:
        router = subprocess.Popen(vta_argv("router", "--config", str(sec / "router.json5")), cwd=ROOT,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        standin = start_standin(f"tcp/127.0.0.1:{port}", robot_events, env=env)
        report = tmp_path / "r.json"
        proc = subprocess.run(vta_argv("up", str(toml), "--text", "go to the kitchen", "--report", str(report)),
                              cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        r = json.loads(report.read_text())
        assert r["utterances"][0]["results"] == [{"action": "navigate", "status": "succeeded", "reason": ""}]
        goals = [e for e in events(robot_events) if e["event"] == "goal"]
        assert len(goals) == 1 and (goals[0]["x"], goals[0]["y"]) == pytest.approx(KITCHEN[:2]), goals
        assert [e["status"] for e in events(robot_events) if e["event"] == "result"] == [4]  # SUCCEEDED
    finally:
        for p in (standin, router):
            if p is not None:
                terminate(p)
