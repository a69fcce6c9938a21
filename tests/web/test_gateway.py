"""The gateway actor in a `vta up` deployment: a real router, one process per actor, the HTTP API on top."""
from __future__ import annotations

import subprocess
import time

import httpx
import pytest

from tests.conftest import ROOT, free_port, stop_up, vta_argv


@pytest.mark.slow
def test_gateway_in_a_deployment_drives_the_robot(tmp_path):
    router, http = free_port(), free_port()
    dep = tmp_path / "deploy.toml"
    dep.write_text(f"""
robot = "robot1"
[router]
endpoint = "tcp/127.0.0.1:{router}"
[up]
actors = ["humanoid", "controller", "recovery", "intent", "gateway"]
restart_backoff_s = [0.2, 0.5]
[actors.recovery]
speak = false
history_dir = "{tmp_path / 'history'}"
[actors.gateway]
port = {http}
""")
    proc = subprocess.Popen(vta_argv("up", str(dep), "--fast"), cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    url = f"http://127.0.0.1:{http}"
    try:
        deadline = time.monotonic() + 180
        st = None
        while time.monotonic() < deadline:
            try:
                st = httpx.get(url + "/api/v1/robot/status", timeout=2).json()
                if st["connected"]:
                    break
            except httpx.HTTPError:
                pass
            time.sleep(0.3)
        assert st and st["connected"], "the gateway never saw the body"
        r = httpx.post(url + "/api/v1/robot/execute", json={"command": "go to the kitchen", "wait": True,
                                                            "timeout": 120}, timeout=130)
        assert r.status_code == 200, r.text
        assert r.json()["status"] == "succeeded", r.text
        assert httpx.get(url + "/api/v1/robot/status").json()["room"] == "kitchen"
        r = httpx.post(url + "/api/v1/robot/stop", timeout=10)
        assert r.status_code == 200 and r.json()["stopped"], r.text
    finally:
        out = stop_up(proc)
    assert "gateway: started" in out, out[-3000:]
