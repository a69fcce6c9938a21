"""`vta send --audio`: a file streamed in real time as a remote microphone into a running `vta up`."""
from __future__ import annotations

import json
import math
import subprocess

import pytest

from tests.conftest import ROOT, free_port, stop_up, vta_argv, write_deployment
from vta_runtime.cli import DEMO_DIR

AUDIO_ACTORS = ["humanoid", "controller", "recovery", "intent", "asr", "vad", "mic"]


@pytest.mark.slow
def test_a_spoken_file_sent_to_a_deployment_moves_the_robot(tmp_path):
    """The bundled spoken "go to the kitchen", sent from another process: heard by the deployment's own
    VAD and ASR processes, the robot ends in the kitchen, and the sender reports what became of it."""
    port = free_port()
    up = subprocess.Popen(vta_argv("up", write_deployment(tmp_path, f"tcp/127.0.0.1:{port}", AUDIO_ACTORS), "--fast"),
                          cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          start_new_session=True)
    try:
        send = vta_argv("send", "--connect", f"tcp/127.0.0.1:{port}", "--timeout", "240")
        bad = subprocess.run(send + ["--audio", str(tmp_path / "missing.wav")], cwd=ROOT, capture_output=True,
                             text=True, timeout=60)
        assert bad.returncode == 2 and "missing.wav" in bad.stderr, bad.stderr
        proc = subprocess.run(send + ["--audio", str(DEMO_DIR / "go_to_the_kitchen.wav"), "--report", "-"],
                              cwd=ROOT, capture_output=True, text=True, timeout=400)
        assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
        r = json.loads(proc.stdout)
        heard = [u for u in r["utterances"] if u["transcript"]]
        assert heard and "kitchen" in heard[0]["transcript"].lower(), r["utterances"]
        assert heard[0]["latency_ms"].get("first_command"), heard[0]
        robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
        assert math.hypot(robot["x"] - kitchen["x"], robot["y"] - kitchen["y"]) < 0.3
    finally:
        out = stop_up(up)
    assert "restart" not in out, out[-3000:]
