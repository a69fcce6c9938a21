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
