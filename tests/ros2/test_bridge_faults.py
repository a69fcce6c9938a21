"""The ROS 2 bridge under `vta up`, killed with kill -9 in the middle of a Nav2 navigation.

Nav2 does not cancel a goal whose client vanished: until the bridge is back, the robot drives on.
What a user cares about: the restarted bridge starts from rest (it cancels every NavigateToPose
goal and zeroes /cmd_vel as it starts), the robot stops, nothing resumes by itself, and the command
that was running ends with a result. The window between the kill and the stop is printed.
"""
from __future__ import annotations

import os
import signal
import subprocess
import time

from tests.conftest import stop_up, terminate, vta_argv, write_deployment
from tests.integration.test_up_faults import Heartbeats, send
from tests.ros2.dds_types import Twist, Vector3
from tests.ros2.test_bridge import events, start_standin
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.observer import RunObserver
from vta_runtime.testing import until

ACTORS = ["ros2", "controller", "recovery", "intent"]
ZERO = Twist(Vector3(0.0, 0.0, 0.0), Vector3(0.0, 0.0, 0.0))


async def test_a_killed_bridge_restarts_from_rest_and_nothing_resumes(router, tmp_path):
    robot_events = tmp_path / "robot.jsonl"
    standin = start_standin(router, robot_events, speed=0.3)  # slow: the navigation outlasts the restart
    toml = write_deployment(tmp_path, router, ACTORS)
    with open(toml, "a") as f:
        f.write(f'[actors.ros2]\nconnect = ["{router}"]\n[actors.controller]\nwatch = ["ros2", "intent", "recovery"]\n')
    with open(toml) as f:
        text = f.read().replace("[router]\n", "[router]\nstart = false\n", 1)
    with open(toml, "w") as f:
        f.write(text)
    log = open(tmp_path / "up.log", "w")
    up = subprocess.Popen(vta_argv("up", toml), cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT,
                          start_new_session=True)
    bus = Bus.open(BusConfig(mode="client", connect=[router]))
    obs, beats = RunObserver(bus), Heartbeats(bus)
    obs.start()
    try:
        assert await until(lambda: obs.robot is not None and set(ACTORS) <= set(beats.latest), 180, poll=0.1), \
            f"deployment not up: heartbeats from {sorted(beats.latest)}"
        uid = send(bus, obs, "go to the bedroom")
        assert await until(lambda: any(e["event"] == "goal" for e in events(robot_events)) and obs.robot.speed > 0.1,
                           60), "the robot never set off"
        goal = next(e for e in events(robot_events) if e["event"] == "goal")
        old = beats.pid("ros2")
        t_kill = time.monotonic()
        os.kill(old, signal.SIGKILL)
        assert await beats.restarted("ros2", old), "the bridge was not restarted"

        def cancels():
            return [e for e in events(robot_events) if e["event"] == "cancel" and e["t_mono"] > t_kill]
        assert await until(lambda: any(goal["goal_id"] in c["cancelled"] for c in cancels()), 30, poll=0.05), \
            "the restarted bridge did not cancel the goal it left running"
        t_cancel = cancels()[0]["t_mono"]
        ev = events(robot_events)
        twists = [Twist.deserialize(bytes.fromhex(e["cdr"])) for e in ev if e["event"] == "cmd_vel" and e["t_mono"] > t_kill]
        assert twists and twists[0] == ZERO and all(t == ZERO for t in twists), twists[:3]
        assert [e["status"] for e in ev if e["event"] == "result" and e["goal_id"] == goal["goal_id"]] == [5]
        print(f"kill -9 of the bridge -> Nav2 goal cancelled after {t_cancel - t_kill:.2f} s "
              f"(new bridge's first heartbeat {beats.first_seen[beats.pid('ros2')] - t_kill:.2f} s)")
        # at rest, and nothing resumes by itself: no new goal, the base stays where it stopped
        await until(lambda: obs.robot.speed < 0.01, 5)
        at_rest = obs.robot
        time.sleep(2.0)
        assert abs(obs.robot.x - at_rest.x) + abs(obs.robot.y - at_rest.y) < 0.02, "the robot moved on by itself"
        assert [e for e in events(robot_events) if e["event"] == "goal"] == [goal], "a goal was sent again"
        # the command that ran ends with a result, with the reason
        assert await obs.wait_settled(uid, 30), "the interrupted command never got a result"
        rec = obs.utterances[uid]
        assert rec.plan_status in ("aborted", "failed", "cancelled"), rec.to_json()
        assert rec.results and rec.results[-1]["reason"], rec.results
        print(f"the command ended {rec.plan_status}: {rec.results[-1]['reason']}")
    finally:
        beats.close()
        obs.close()
        bus.close()
        stop_up(up)
        log.close()
        terminate(standin)
