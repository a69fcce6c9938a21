"""A generated secure deployment and a real eclipse-zenoh router running it (TLS, user/password, ACL)."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ROOT, free_port, terminate, vta_argv, wait_port
from vta_runtime.security import ROUTER_LOG_FILTER, init_deployment

#: the users the router tests need (the full actor set would only make key generation slower)
USERS = ["humanoid", "controller", "recovery", "intent", "mic", "asr", "vad"]


@pytest.fixture(scope="module")
def secure_dir(tmp_path_factory) -> tuple[Path, int]:
    """A `vta deploy init` directory for the users above, on a free port."""
    port = free_port()
    d = tmp_path_factory.mktemp("secure")
    init_deployment(d, actors=USERS, port=port)
    return d, port


@pytest.fixture(scope="module")
def secure_router(secure_dir):
    """`vta router` on the generated config, its log (with zenoh's ACL denials) in a file."""
    yield from run_secure_router(*secure_dir)


def run_secure_router(d: Path, port: int):
    """Run `vta router` on the deployment in ``d``; yields (endpoint, d, log file)."""
    log = d / "router.log"
    env = dict(os.environ, RUST_LOG=ROUTER_LOG_FILTER, PYTHONUNBUFFERED="1")
    with open(log, "wb") as out:
        proc = subprocess.Popen(vta_argv("router", "--config", str(d / "router.json5")), cwd=ROOT, env=env,
                                stdout=out, stderr=subprocess.STDOUT)
    try:
        wait_port(port)
        yield f"tls/127.0.0.1:{port}", d, log
    finally:
        terminate(proc)
