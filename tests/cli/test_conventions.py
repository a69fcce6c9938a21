"""The `vta` command line follows the conventions of the tools people know: a help string on every flag,
--version, -v/-q on either side of the subcommand, --json and `--report -` on stdout, stdin for `parse -`."""
from __future__ import annotations

import argparse
import json
import subprocess
from importlib.metadata import version
from pathlib import Path

from tests.conftest import ROOT, run_vta, vta_argv
from vta_runtime.cli import build_parser


def _all_parsers(ap: argparse.ArgumentParser, name: str = "vta"):
    yield name, ap
    for action in ap._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub, p in action.choices.items():
                yield from _all_parsers(p, f"{name} {sub}")


def test_every_flag_and_argument_has_a_help_string():
    missing = [f"{name} {a.option_strings or a.dest}" for name, p in _all_parsers(build_parser())
               for a in p._actions if not isinstance(a, argparse._SubParsersAction) and not (a.help or "").strip()]
    assert not missing, missing


def test_version_and_verbosity_after_the_subcommand():
    p = run_vta("--version")
    assert p.returncode == 0 and p.stdout.strip() == f"vta {version('vta-runtime')}"
    for flags in (["-q"], ["-v"], ["-vv"]):
        p = run_vta("parse", "go to the kitchen", *flags, "--json")
        assert p.returncode == 0, p.stderr
        assert json.loads(p.stdout)["intent"] == "navigate"
    p = run_vta("-q", "parse", "go to the kitchen", "-q", "--json")
    assert p.returncode == 0 and json.loads(p.stdout)["slots"] == {"location": "kitchen"}


def test_parse_dash_reads_one_utterance_per_line_and_writes_one_json_per_line():
    p = subprocess.run(vta_argv("parse", "-"), cwd=ROOT, input="go to the kitchen\n\n  turn left  \norder a pizza\n",
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    rows = [json.loads(line) for line in p.stdout.splitlines()]
    assert [r["intent"] for r in rows[:2]] == ["navigate", "turn"]
    assert len(rows) == 3 and rows[2]["outcome"] != "act"  # blank lines are skipped; nothing invented


def test_eval_text_json_and_clear_errors(tmp_path):
    cases = tmp_path / "cases.json"
    cases.write_text(json.dumps({"go to the kichen": {"intent": "navigate", "slots": {"location": "kitchen"}}}))
    p = run_vta("eval-text", "--cases", str(cases))
    assert p.returncode == 0 and "accuracy 100.0% (1/1 commands)" in p.stdout, p.stdout + p.stderr
    p = run_vta("eval-text", "--cases", str(cases), "--json")
    assert p.returncode == 0 and json.loads(p.stdout)["accuracy"] == 1.0
    broken = tmp_path / "broken.json"
    broken.write_text('{"go to the kitchen": {"intent": "navigate",}')
    for path, says in ((broken, "not valid JSON"), (tmp_path, "is a directory"), (tmp_path / "nope.json", "no such file")):
        p = run_vta("eval-text", "--cases", str(path))
        assert p.returncode == 2, p.stderr
        assert p.stderr.strip() == p.stderr.strip().splitlines()[0] and says in p.stderr, p.stderr  # one line
        assert "Traceback" not in p.stderr


def _history(directory: Path, n_utterances: int) -> None:
    lines = []
    for i in range(n_utterances):
        lines.append({"time": 1000.0 + i, "kind": "turn", "utterance_id": f"u{i}", "text": f"command {i}",
                      "action": "execute", "intent": "turn", "slots": {}})
        lines.append({"time": 1000.5 + i, "kind": "result", "utterance_id": f"u{i}", "text": f"command {i}",
                      "status": "succeeded", "results": [{"action": "turn", "status": "succeeded"}]})
    directory.mkdir(parents=True)
    (directory / "history.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))


def test_history_n_counts_utterances_not_lines(tmp_path):
    _history(tmp_path / "h", 5)
    p = run_vta("history", "-n", "3", "--dir", str(tmp_path / "h"))
    assert p.returncode == 0
    shown = p.stdout.splitlines()
    assert len(shown) == 6 and "'command 2'" in shown[0] and "result succeeded" in shown[-1], p.stdout
    p = run_vta("history", "-n", "2", "--dir", str(tmp_path / "h"), "--json")
    rows = [json.loads(x) for x in p.stdout.splitlines()]
    assert [r["utterance_id"] for r in rows] == ["u3", "u4"]
    assert rows[1]["turns"][0]["text"] == "command 4" and rows[1]["results"][0]["status"] == "succeeded"


def test_schemas_write_writes_every_schema_the_domain_schema_too(tmp_path):
    p = run_vta("schemas", "--write", "--dir", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["domain.schema.json", "messages.schema.json"]
    for f in tmp_path.iterdir():
        assert f.read_text() == (ROOT / "schemas" / f.name).read_text()
    assert run_vta("schemas", "--dir", str(tmp_path)).returncode == 0
    (tmp_path / "domain.schema.json").write_text("{}")
    p = run_vta("schemas", "--dir", str(tmp_path))
    assert p.returncode == 1 and "domain.schema.json" in p.stderr


def test_run_json_and_report_dash_put_only_the_report_on_stdout(tmp_path):
    for flag in (["--json"], ["--report", "-"]):
        p = run_vta("run", "--text", "turn left", "--fast", "--no-record", *flag, cwd=tmp_path, timeout=300)
        assert p.returncode == 0, p.stderr[-3000:]
        report = json.loads(p.stdout)  # nothing but the report
        assert [u["intent"] for u in report["utterances"]] == ["turn"]
        assert report["utterances"][0]["results"][0]["status"] == "succeeded"
        assert "heard: 'turn left'" in p.stderr  # the human summary is still there, on stderr


def test_send_json_and_the_robot_api_on_a_running_deployment(tmp_path):
    import math

    from tests.conftest import free_port, stop_up, write_deployment

    endpoint = f"tcp/127.0.0.1:{free_port()}"
    dep = write_deployment(tmp_path, endpoint, ["humanoid", "controller", "recovery", "intent"])
    up = subprocess.Popen(vta_argv("up", dep, "--fast"), cwd=tmp_path, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        for line in up.stdout:
            if "all actors alive" in line:
                break
        p = run_vta("send", "--connect", endpoint, "--text", "go to the kitchen", "--json", "--timeout", "180",
                    cwd=tmp_path, timeout=300)
        from vta_runtime import SyncRobot

        with SyncRobot(connect=[endpoint]) as robot:  # the embedding API joins the same deployment: one robot
            assert robot.distance_to("kitchen") < 0.3
            done = robot.say("go to the bedroom")
            assert done.plan_status == "succeeded" and robot.state.room == "bedroom", done.to_json()
    finally:
        out = stop_up(up)
    assert up.returncode == 0, out
    assert p.returncode == 0, p.stderr[-3000:]
    r = json.loads(p.stdout)
    assert r["utterances"][0]["results"][0]["status"] == "succeeded"
    robot, kitchen = r["world"]["robot"], r["world"]["places"]["kitchen"]
    assert math.hypot(robot["x"] - kitchen["x"], robot["y"] - kitchen["y"]) < 0.3
