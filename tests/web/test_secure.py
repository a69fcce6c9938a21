"""The server's security: a token on every API request, a rate limit that never holds back the stop,
and no listening beyond localhost without a token. A real `vta serve` with a token file."""
from __future__ import annotations

import asyncio
import json

import httpx
import pytest

from tests.conftest import run_vta, terminate
from tests.web.conftest import start_server

TOKEN = "s3cret-token-for-tests"


@pytest.fixture(scope="module")
def secured(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("secure")
    (tmp / "token").write_text(TOKEN + "\n")
    proc, url = start_server(tmp, "--fast", "--no-hearing", "--token-file", str(tmp / "token"), "--rate-limit", "5")
    try:
        yield url
    finally:
        terminate(proc)


AUTH = {"Authorization": f"Bearer {TOKEN}"}


def test_token_required_on_the_api_not_on_the_page(secured):
    for path in ("/api/v1/robot/status", "/api/v1/history"):
        r = httpx.get(secured + path)
        assert r.status_code == 401 and r.json()["code"] == "AUTH_001", r.text
        assert httpx.get(secured + path, headers={"Authorization": "Bearer wrong"}).status_code == 401
    r = httpx.post(secured + "/api/v1/robot/execute", json={"command": "go to the kitchen"})
    assert r.status_code == 401
    assert httpx.get(secured + "/api/v1/robot/status", headers=AUTH).status_code == 200
    assert httpx.get(secured + "/api/v1/robot/status", headers={"X-API-Key": TOKEN}).status_code == 200
    for public in ("/", "/docs", "/openapi.json", "/static/console.js"):
        assert httpx.get(secured + public).status_code == 200, public


def test_web_socket_needs_the_token(secured):
    import websockets

    async def go():
        ws_url = secured.replace("http://", "ws://") + "/api/v1/events"
        async with websockets.connect(ws_url) as ws:
            with pytest.raises(websockets.ConnectionClosed) as closed:
                await asyncio.wait_for(ws.recv(), 10)
            assert closed.value.rcvd.code == 4401
        async with websockets.connect(ws_url + f"?token={TOKEN}") as ws:
            first = json.loads(await asyncio.wait_for(ws.recv(), 10))
            assert first["type"] == "map" and first["places"]

    asyncio.run(go())


def test_rate_limit_never_holds_back_the_stop(secured):
    with httpx.Client(base_url=secured, headers=AUTH) as c:
        codes = [c.get("/api/v1/robot/status").status_code for _ in range(15)]
        assert 429 in codes, codes
        limited = c.get("/api/v1/robot/status")
        assert limited.status_code == 429 and limited.json()["code"] == "AUTH_002"
        stops = [c.post("/api/v1/robot/stop", json={"reason": "flood test"}) for _ in range(8)]
        assert all(r.status_code == 200 and r.json()["stopped"] for r in stops), [r.text for r in stops]
        # an unauthenticated stop is still refused: "every authenticated client", not everyone
        assert httpx.post(secured + "/api/v1/robot/stop").status_code == 401


def test_no_listening_beyond_localhost_without_a_token(tmp_path):
    proc = run_vta("serve", "--host", "0.0.0.0", "--port", "0", "--no-hearing", timeout=60, cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "without a token" in proc.stderr


def test_secure_profile_gives_the_gateway_a_token_and_only_operator_and_mic_keys(tmp_path):
    import stat

    from vta_runtime.security import Deployment, acl_config, init_deployment, may_publish

    init_deployment(tmp_path / "s", actors=["humanoid", "gateway"])
    dep = Deployment.load(tmp_path / "s")
    assert len(dep.http_token.read_text().strip()) >= 32
    assert stat.S_IMODE(dep.http_token.stat().st_mode) == 0o600
    assert dep.endpoint.startswith("tls/") and dep.client_config("gateway").is_file()
    for key, ok in (("vta/robot1/operator/text", True), ("vta/robot1/mic/audio", True), ("vta/robot1/gateway/x", True),
                    ("vta/robot1/gateway/estop", True), ("vta/robot1/intent/parse", False),
                    ("vta/robot1/recovery/plan", False), ("vta/robot1/controller/goal", False)):
        assert may_publish("gateway", key) is ok, key
    assert not may_publish("humanoid", "vta/robot1/operator/text")
    rule = next(r for r in acl_config(["gateway"])["rules"] if r["id"] == "own-gateway")
    assert set(rule["key_exprs"]) == {"vta/*/gateway/**", "vta/*/operator/text", "vta/*/mic/audio"}
