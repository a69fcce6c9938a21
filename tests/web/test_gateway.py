"""The gateway actor in a `vta up` deployment: a real router, one process per actor, the HTTP API on top;
plain, and on the secure profile (TLS router, the gateway's own credential and ACL, the HTTP token)."""
from __future__ import annotations

import subprocess
import time

import httpx
import pytest

from tests.conftest import ROOT, free_port, stop_up, vta_argv, write_deployment
from vta_runtime.security import init_deployment

ACTORS = ["humanoid", "controller", "recovery", "intent", "gateway"]


def up(tmp_path, endpoint: str, gateway: str, security_dir=None) -> tuple[subprocess.Popen, str]:
    toml = write_deployment(tmp_path, endpoint, ACTORS, security_dir=security_dir)
    http = free_port()
    with open(toml, "a") as f:
        f.write(f"[actors.gateway]\nport = {http}\n{gateway}\n")
    log = open(tmp_path / "up.log", "w")  # a file, not a pipe: the router's log would fill an undrained pipe
    proc = subprocess.Popen(vta_argv("up", toml, "--fast"), cwd=ROOT, stdout=log, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    return proc, f"http://127.0.0.1:{http}"


def wait_connected(url: str, headers: dict | None = None, timeout: float = 180.0) -> dict:
    deadline = time.monotonic() + timeout
    st: dict = {}
    while time.monotonic() < deadline:
        try:
            st = httpx.get(url + "/api/v1/robot/status", headers=headers, timeout=2).json()
            if st.get("connected"):
                return st
        except (httpx.HTTPError, ValueError):
            pass
        time.sleep(0.3)
    raise AssertionError(f"the gateway never saw the body: {st}")


@pytest.mark.slow
def test_gateway_in_a_deployment_drives_the_robot(tmp_path):
    proc, url = up(tmp_path, f"tcp/127.0.0.1:{free_port()}", "")
    try:
        wait_connected(url)
        r = httpx.post(url + "/api/v1/robot/execute", json={"command": "go to the kitchen", "wait": True,
                                                            "timeout": 120}, timeout=130)
        assert r.status_code == 200 and r.json()["status"] == "succeeded", r.text
        assert httpx.get(url + "/api/v1/robot/status").json()["room"] == "kitchen"
        r = httpx.post(url + "/api/v1/robot/stop", timeout=10)
        assert r.status_code == 200 and r.json()["stopped"], r.text
    finally:
        stop_up(proc)
    assert "gateway: started" in (tmp_path / "up.log").read_text()


@pytest.mark.slow
def test_gateway_on_the_secure_profile(tmp_path):
    port = free_port()
    sec = tmp_path / "secure"
    init_deployment(sec, actors=ACTORS, port=port)
    token = (sec / "http.token").read_text().strip()
    proc, url = up(tmp_path, f"tls/127.0.0.1:{port}",
                   f'token_file = "{sec / "http.token"}"\nallow_plans = false\nrate_limit = 20', security_dir=sec)
    auth = {"Authorization": f"Bearer {token}"}
    try:
        wait_connected(url, auth)
        assert httpx.get(url + "/api/v1/robot/status").status_code == 401
        # the router's ACL lets the gateway publish typed commands: the robot obeys
        r = httpx.post(url + "/api/v1/robot/execute", headers=auth, json={"command": "go to the kitchen",
                                                                          "wait": True, "timeout": 120}, timeout=130)
        assert r.status_code == 200 and r.json()["status"] == "succeeded", r.text
        r = httpx.post(url + "/api/v1/robot/execute", headers=auth,
                       json={"plan": [{"action": "turn", "parameters": {"direction": "left"}}]})
        assert r.status_code == 403 and r.json()["code"] == "ROBOT_002", r.text
        r = httpx.post(url + "/api/v1/robot/stop", headers=auth, timeout=10)
        assert r.status_code == 200 and r.json()["stopped"], r.text
    finally:
        stop_up(proc)
