"""A real `vta serve` (the embedded robot, fast simulation, hearing on) on a free port, shared by the web tests."""
from __future__ import annotations

import subprocess
import time
from pathlib import Path

import httpx
import pytest

from tests.conftest import ROOT, free_port, terminate, vta_argv

ASSETS = ROOT / "vta_runtime" / "assets" / "commands"
EVAL = ROOT / "tests" / "data" / "eval"


def start_server(tmp: Path, *args: str, timeout: float = 180.0) -> tuple[subprocess.Popen, str]:
    """`vta serve ARGS --port P` in tmp; (process, base url) once it answers."""
    port = free_port()
    log = open(tmp / "serve.log", "w")
    proc = subprocess.Popen(vta_argv("serve", "--port", str(port), "--history-dir", str(tmp / "history"), *args),
                            cwd=tmp, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"vta serve exited {proc.returncode}:\n{(tmp / 'serve.log').read_text()[-3000:]}")
        try:
            if httpx.get(url + "/openapi.json", timeout=1.0).status_code == 200:
                return proc, url
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    terminate(proc)
    raise TimeoutError(f"vta serve did not answer in {timeout:g} s:\n{(tmp / 'serve.log').read_text()[-3000:]}")


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    """The base URL of one embedded `vta serve --fast` for the whole web test session."""
    tmp = tmp_path_factory.mktemp("serve")
    proc, url = start_server(tmp, "--fast")
    try:
        yield url
    finally:
        terminate(proc)


@pytest.fixture(scope="session")
def client(server):
    with httpx.Client(base_url=server, timeout=120.0) as c:
        yield c


def wait_until(predicate, timeout: float = 60.0, poll: float = 0.05):
    """Poll the server's observable state until predicate() is truthy; its last value."""
    deadline = time.monotonic() + timeout
    while True:
        got = predicate()
        if got or time.monotonic() > deadline:
            return got
        time.sleep(poll)
