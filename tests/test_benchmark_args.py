"""The benchmarks' actor settings on the command line: a bad one is refused at once, saying which and why (not a
run of several minutes that fails, or silently measures something else, at its end)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("script, args, says", [
    ("latency.py", ["--vad", "pause_ms"], "--vad takes KEY=VALUE"),
    ("latency.py", ["--vad", "pasue_ms=32"], "did you mean 'pause_ms'"),
    ("latency.py", ["--vad", "pause_ms=soon"], "pause_ms: Expected `float`"),
    ("latency.py", ["--vad", "pause_ms=-5"], "pause_ms must be within"),
    ("latency.py", ["--asr", "cpu_threads=two"], "cpu_threads: Expected `int`"),
    ("load.py", ["--actors", "--asr", "beam=3"], "did you mean 'beam_size'"),
])
def test_a_bad_actor_setting_is_refused_before_anything_runs(script, args, says):
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args], capture_output=True, text=True,
                       timeout=60, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.returncode == 2, r.stdout + r.stderr
    assert says in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_a_fleet_worker_ends_when_told_to(tmp_path):
    """benchmarks/load.py's text-robot worker, terminated as its parent does on a failure (SIGTERM), is gone within
    seconds, its robots closed; it used to stay until killed with -9."""
    import signal
    import time

    w = tmp_path
    err = (w / "stderr").open("w")
    p = subprocess.Popen([sys.executable, str(ROOT / "benchmarks" / "load.py"), "--worker", "text", "--ids", "robot1",
                          "--period", "1", "--work", str(w), "--ready", str(w / "ready"), "--go", str(w / "go"),
                          "--stop", str(w / "stop"), "--out", str(w / "out.json")], cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.DEVNULL, stderr=err)
    try:
        deadline = time.monotonic() + 120
        while not (w / "ready").exists():
            assert p.poll() is None and time.monotonic() < deadline, "the worker did not come up"
            time.sleep(0.1)
        (w / "go").write_text("go")
        time.sleep(2.0)  # its robot is being driven
        p.send_signal(signal.SIGTERM)
        rc = p.wait(15)
        said = (w / "stderr").read_text()
        assert rc == 128 + signal.SIGTERM and "Traceback" not in said, said
    finally:
        err.close()
        if p.poll() is None:
            p.kill()
            p.wait()
