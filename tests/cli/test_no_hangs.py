"""Nothing hangs silently: no router means a clear wait and a timeout (rc 1); Ctrl-C stops the robot at once
(rc 130); the web viewer serves until Ctrl-C, or says why it cannot."""
from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import time
import urllib.parse
import urllib.request

import pytest

from tests.conftest import ROOT, free_port, run_vta, terminate, vta_argv


@pytest.mark.parametrize("command", [["send", "--text", "go to the kitchen"], ["record", "x.vtarec"],
                                     ["actor", "intent"]])
def test_no_router_says_so_and_honours_the_timeout(tmp_path, command):
    endpoint = f"tcp/127.0.0.1:{free_port()}"  # nothing listens there
    t0 = time.monotonic()
    p = run_vta(*command, "--connect", endpoint, "--timeout", "2", cwd=tmp_path, timeout=60)
    took = time.monotonic() - t0
    assert p.returncode == 1, p.stdout + p.stderr
    assert f"waiting for the router at {endpoint}" in p.stderr
    assert f"no router answered at {endpoint} within 2 s" in p.stderr and "Traceback" not in p.stderr
    assert took < 30, f"gave up only after {took:.0f} s"
    assert not (tmp_path / "x.vtarec").exists() or command[0] == "record"


def test_waiting_for_the_router_without_a_timeout_ends_on_ctrl_c(tmp_path):
    # PYTHONFAULTHANDLER: should it hang, SIGABRT makes it print where each of its threads is
    proc = subprocess.Popen(vta_argv("actor", "intent", "--connect", f"tcp/127.0.0.1:{free_port()}"), cwd=tmp_path,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ, PYTHONFAULTHANDLER="1"))
    try:
        assert "waiting for the router" in proc.stderr.readline()
        proc.send_signal(signal.SIGINT)
        try:
            rc = proc.wait(20)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGABRT)
            pytest.fail("no exit within 20 s of Ctrl-C; its threads:\n" + proc.communicate(timeout=10)[1][-6000:])
        assert rc == 130
    finally:
        terminate(proc)


def _read_until(proc: subprocess.Popen, marker: str, timeout: float = 240) -> list[str]:
    """The output lines up to the first one containing `marker` (the process keeps running)."""
    lines: list[str] = []
    deadline = time.monotonic() + timeout
    for line in proc.stdout:
        lines.append(line)
        if marker in line or time.monotonic() > deadline:
            break
    assert lines and marker in lines[-1], "".join(lines)
    return lines


def test_ctrl_c_during_a_real_time_run_stops_the_robot_and_exits_130(tmp_path):
    report = tmp_path / "r.json"
    proc = subprocess.Popen(vta_argv("run", "--text", "go to the kitchen", "--no-record", "--report", str(report)),
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        _read_until(proc, "Ctrl-C stops the robot")  # the navigation has begun (it takes ~14 s in real time)
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(30)
        out = proc.stdout.read()
    finally:
        terminate(proc)
    assert rc == 130, out
    assert "stopping the robot" in out
    r = json.loads(report.read_text())  # the report is still written
    robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
    assert abs(robot["x"] - kitchen["x"]) + abs(robot["y"] - kitchen["y"]) > 2.0, "it did not stop on the way"
    assert r["stops"] and r["stops"][-1]["source"] == "operator" and r["stops"][-1]["time_to_still_s"] is not None
    assert r["utterances"][0]["results"][0]["status"] != "succeeded"


def test_serve_web_keeps_serving_after_the_run_until_ctrl_c(tmp_path):
    """Two served runs at once on one machine (two web ports): each keeps serving its own recording."""
    procs = []
    try:
        for i in range(2):
            (tmp_path / str(i)).mkdir()
            procs.append(subprocess.Popen(vta_argv("run", "--text", "turn left", "--fast", "--serve-web",
                                                   "--web-port", str(free_port()), "--record", str(tmp_path / f"{i}.rrd")),
                                          cwd=tmp_path / str(i), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
        grpc_ports = set()
        for proc in procs:
            lines = _read_until(proc, "keeps serving")
            assert any("turn: succeeded" in x for x in lines)  # the run is over...
            url = lines[-1].split(" at ", 1)[1].split("; Ctrl-C", 1)[0]
            assert urllib.request.urlopen(url, timeout=10).status == 200  # ...and the printed URL still works
            grpc = urllib.parse.urlparse(urllib.parse.parse_qs(urllib.parse.urlparse(url).query)["url"][0])
            socket.create_connection((grpc.hostname, grpc.port), 5).close()  # so does the data it shows
            grpc_ports.add(grpc.port)
        assert len(grpc_ports) == 2, "two runs on one machine must not share the recording's gRPC port"
        for proc in procs:
            assert proc.poll() is None
            proc.send_signal(signal.SIGINT)
            assert proc.wait(30) == 0  # Ctrl-C is how a served run ends
    finally:
        for proc in procs:
            terminate(proc)


def test_serve_web_on_a_taken_port_is_one_clear_error(tmp_path):
    with socket.socket() as taken:
        taken.bind(("0.0.0.0", 0))
        taken.listen()
        port = taken.getsockname()[1]
        p = run_vta("run", "--text", "turn left", "--fast", "--serve-web", "--web-port", str(port),
                    "--record", str(tmp_path / "r.rrd"), cwd=tmp_path, timeout=120)
    assert p.returncode == 2, p.stdout + p.stderr
    errors = [x for x in p.stderr.splitlines() if x.strip()]
    assert len(errors) == 1 and f"port {port}" in errors[0] and "--web-port" in errors[0], p.stderr
