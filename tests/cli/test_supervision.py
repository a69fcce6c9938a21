"""Settings mistakes are errors before anything starts; `vta up` restarts only what a restart can fix
(an actor exiting with 2 is not restarted, restarts are capped), says why, and exits non-zero."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import time

import pytest

from tests.conftest import ROOT, free_port, run_vta, stop_up, vta_argv


def _deployment(tmp_path, body: str) -> str:
    p = tmp_path / "deploy.toml"
    p.write_text(f'[router]\nendpoint = "tcp/127.0.0.1:{free_port()}"\n' + body)
    return str(p)


@pytest.mark.parametrize("body, says", [
    ('[up]\nactors = ["intent", "controler"]\n', "[up] actors: unknown actor 'controler' (did you mean 'controller'?)"),
    ('[up]\nactors = ["intent"]\nrestart_backoff_s = 0.5\n', "[up] restart_backoff_s: Expected `array`"),
    ('[up]\nactors = ["intent"]\nrestart_backoff_s = [0.5, -1]\n', "[up] restart_backoff_s[1]: Expected `float` > 0"),
    ('[up]\nactors = ["intent"]\n[actors.controler]\nspeed = 1\n', "unknown actor 'controler' (did you mean 'controller'?)"),
    ('[up]\nactors = ["asr"]\n[actors.asr]\nmodle = "base"\n', "[actors.asr]: unknown setting 'modle' (did you mean 'model'?)"),
    ('[rooter]\nstart = false\n', "unknown setting 'rooter' (did you mean 'router'?)"),
])
def test_settings_mistakes_are_one_error_before_anything_starts(tmp_path, body, says):
    p = run_vta("up", _deployment(tmp_path, body), cwd=tmp_path, timeout=60)
    assert p.returncode == 2, p.stdout + p.stderr
    assert says in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert "started" not in p.stdout  # no router, no actor: nothing was started


def test_run_and_actor_settings_are_strict_too(tmp_path):
    (tmp_path / "vta.toml").write_text('[actors.intent]\ndomian = "home_robot"\n')
    p = run_vta("run", "--text", "turn left", "--config", str(tmp_path / "vta.toml"), cwd=tmp_path)
    assert p.returncode == 2 and "unknown setting 'domian' (did you mean 'domain'?)" in p.stderr, p.stderr
    p = run_vta("actor", "humanoid", "--set", '{"fsat": true}', cwd=tmp_path)
    assert p.returncode == 2 and "unknown setting 'fsat' (did you mean 'fast'?)" in p.stderr, p.stderr


def test_an_actor_that_exits_2_is_not_restarted_and_up_says_why_and_exits_2(tmp_path):
    missing = tmp_path / "no-such-domain.yaml"
    dep = _deployment(tmp_path, f'[up]\nactors = ["intent"]\nrestart_backoff_s = [0.2]\n'
                                f'[actors.intent]\ndomain = "{missing}"\n')
    p = subprocess.run(vta_argv("up", dep), cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stdout + p.stderr
    assert re.search(r"intent: exited \(rc 2\): .*no-such-domain\.yaml.*; not restarting", p.stdout), p.stdout
    assert "restart #" not in p.stdout and "router: stopped" in p.stdout


def test_restarts_are_capped_by_a_burst_limit(tmp_path):
    dep = _deployment(tmp_path, '[up]\nactors = ["intent"]\nrestart_backoff_s = [0.2]\n'
                                'restart_limit_burst = 2\nrestart_limit_interval_s = 120\n')
    up = subprocess.Popen(vta_argv("up", dep), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                          text=True, start_new_session=True)
    lines: list[str] = []
    try:
        for line in up.stdout:  # kill -9 every intent process as soon as it is started
            lines.append(line)
            if m := re.search(r"intent: started \(pid (\d+)\)", line):
                time.sleep(0.3)  # let it get going: a crash of a running actor, not of its exec
                os.kill(int(m.group(1)), signal.SIGKILL)
            if "giving up" in line:
                break
        lines.append(up.stdout.read())  # the rest, up to its exit
        rc = up.wait(60)
    finally:
        out = stop_up(up) if up.poll() is None else ""
    text = "".join(lines) + out
    assert rc == 1, text
    assert "restart #2" in text and "restart #3" not in text
    assert "restarted 2 times within 120 s; giving up" in text and "router: stopped" in text
