"""Shared fixtures: a real zenoh router in a subprocess, real `vta` processes."""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port: int, timeout: float = 15.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), 0.2):
                return
        except OSError:
            time.sleep(0.05)
    raise TimeoutError(f"nothing listening on port {port}")


def vta_argv(*args: str) -> list[str]:
    return [sys.executable, "-m", "vta_runtime.cli", *args]


def run_vta(*args: str, timeout: float = 600, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run the real `vta` CLI and return its completed process (output captured)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(vta_argv(*args), cwd=cwd or ROOT, env=env, capture_output=True, text=True,
                          timeout=timeout)


def run_report(tmp_path: Path, *args: str, timeout: float = 600) -> dict:
    """`vta run ... --report` and the parsed report (fails with the CLI's output on a bad exit)."""
    report = tmp_path / "report.json"
    proc = run_vta("run", *args, "--report", str(report), "--record", str(tmp_path / "run.rrd"),
                   timeout=timeout, cwd=tmp_path)
    assert proc.returncode == 0, f"vta run failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr[-4000:]}"
    return json.loads(report.read_text())


def terminate(proc: subprocess.Popen, timeout: float = 10) -> None:
    """SIGTERM, then SIGKILL if the process does not exit in time."""
    if proc.poll() is None:
        proc.terminate()
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def write_deployment(tmp_path: Path, endpoint: str, actors: list[str], security_dir: Path | None = None) -> str:
    """A `vta up` deployment TOML for tests: quick restarts, a silent recovery, history under tmp_path."""
    security = f'[security]\ndir = "{security_dir}"\n' if security_dir else ""
    p = tmp_path / "deploy.toml"
    p.write_text(f"""
robot = "robot1"
{security}[router]
endpoint = "{endpoint}"
[up]
actors = {json.dumps(actors)}
restart_backoff_s = [0.2, 0.5]
[actors.recovery]
speak = false
history_dir = "{tmp_path / 'history'}"
""")
    return str(p)


def stop_up(proc: subprocess.Popen, timeout: float = 60) -> str:
    """Ctrl-C a `vta up` (started with start_new_session) and return its output; SIGKILL if it hangs."""
    import signal

    proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
    return out or ""


@pytest.fixture
def router():
    """A real eclipse-zenoh router (`vta router`) on a free port; yields its endpoint."""
    port = free_port()
    # DEVNULL, not an unread pipe: a router that logs much would fill the pipe and stall
    proc = subprocess.Popen(vta_argv("router", "--listen", f"tcp/127.0.0.1:{port}"), cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_port(port)
        yield f"tcp/127.0.0.1:{port}"
    finally:
        terminate(proc)


@pytest.fixture
def spawn():
    """Start `vta` subprocesses that are stopped (SIGTERM, then SIGKILL) at the end of the test."""
    procs: list[subprocess.Popen] = []

    def _spawn(*args: str, **kw) -> subprocess.Popen:
        p = subprocess.Popen(vta_argv(*args), cwd=kw.pop("cwd", ROOT), stdout=kw.pop("stdout", subprocess.DEVNULL),
                             stderr=kw.pop("stderr", subprocess.DEVNULL), start_new_session=True, **kw)
        procs.append(p)
        return p

    yield _spawn
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        terminate(p)
