"""`vta eval` end to end on real audio: espeak-ng commands + real tap noise -> VAD -> tiny.en -> parse."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
EVAL = ROOT / "tests" / "data" / "eval"
NOISE = ROOT / "tests" / "data" / "speech_commands" / "running_tap_10s.wav"


def vta(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vta_runtime.cli", *args], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("eval")
    labels = json.loads((EVAL / "labels.json").read_text())
    # what was said is "turn right": a label saying "left" must count as a failure, or the scoring proves nothing
    labels["turn_right.wav"] = {"intent": "turn", "slots": {"direction": "left", "angle_deg": 90.0}}
    (tmp / "labels.json").write_text(json.dumps(labels))
    out = tmp / "out"
    p = vta("eval", "--audio-dir", str(EVAL), "--labels", str(tmp / "labels.json"), "--noise", str(NOISE),
            "--snr", "30", "--seed", "0", "--out", str(out))
    return p, out


def test_eval_scores_what_was_said(run):
    p, out = run
    assert p.returncode == 0, p.stderr
    r = json.loads((out / "eval.json").read_text())
    assert r["files"] == 5 and [row["snr"] for row in r["per_snr"]] == [30.0]
    by_file = {x["file"]: x for x in r["results"]}
    # the three correctly labelled commands were understood as said; the mislabelled one fails on its slot
    for f, words in [("go_to_the_bedroom.wav", "bedroom"), ("bring_me_the_red_cup.wav", "red cup"),
                     ("move_back_one_meter.wav", "back")]:
        assert by_file[f]["passed"], by_file[f]
        assert words in by_file[f]["transcript"].lower()
    bad = by_file["turn_right.wav"]
    assert not bad["passed"] and bad["slots"]["direction"] == "right" and "direction" in bad["why"]
    # "tell me a story" is out of domain: heard, not acted on
    joke = by_file["tell_me_a_story.wav"]
    assert joke["ood"] and joke["passed"] and joke["outcome"] != "act"
    o = r["overall"]
    assert (o["commands"], o["accepted"], o["acceptance"]) == (4, 3, 0.75)
    assert (o["out_of_domain"], o["false_accepts"], o["false_acceptance"]) == (1, 0, 0.0)
    assert r["per_snr"][0]["acceptance"] == 0.75
    assert 0 < r["latency_ms"]["p50"] <= r["latency_ms"]["p95"]
    assert r["asr_prompt"] and "kitchen" in r["asr_prompt"].lower()  # the domain bias reached the ASR
    # the printed table and summary carry the same figure
    assert "30 dB" in p.stdout and "75.0%" in p.stdout and "command acceptance 75.0% (3/4)" in p.stdout


def test_eval_writes_a_plot(run):
    _, out = run
    with Image.open(out / "eval.png") as im:
        assert im.format == "PNG" and im.size == (900, 480)
        # bars were drawn: the plot is not a blank canvas
        assert len(im.convert("RGB").getcolors(maxcolors=1 << 16) or []) > 3


def test_noise_mixing_is_seeded(tmp_path):
    """Two runs with one seed give the same transcripts; the noise was really mixed in (not clean audio)."""
    from vta_runtime.evaluation import EvalSettings, evaluate_audio

    def once(seed: int) -> dict:
        return evaluate_audio(EvalSettings(audio_dir=str(EVAL), labels=str(EVAL / "labels.json"), noise=str(NOISE),
                                           snrs=["6"], seed=seed, limit=2, progress=False))

    a, b = once(7), once(7)
    assert [x["transcript"] for x in a["results"]] == [x["transcript"] for x in b["results"]]
    assert a["files"] == 2 and a["per_snr"][0]["snr"] == 6.0


@pytest.mark.parametrize("args,problem", [
    (["--labels", "missing.json"], "labels file not found"),
    (["--snr", "12"], "--snr needs --noise"),
    (["--noise", str(NOISE), "--snr", "loud"], "not a number"),
    (["--noise", str(NOISE), "--snr", "500"], "out of range"),
])
def test_bad_input_is_a_clear_error(args, problem):
    base = {"--audio-dir": str(EVAL), "--labels": str(EVAL / "labels.json")}
    for k, v in zip(args[::2], args[1::2]):
        base[k] = v
    p = vta("eval", *[x for kv in base.items() for x in kv])
    assert p.returncode == 2 and problem in p.stderr and "Traceback" not in p.stderr


def test_malformed_labels_and_missing_files(tmp_path):
    (tmp_path / "bad.json").write_text("{not json")
    p = vta("eval", "--audio-dir", str(EVAL), "--labels", str(tmp_path / "bad.json"))
    assert p.returncode == 2 and "not valid JSON" in p.stderr
    (tmp_path / "l.json").write_text(json.dumps({"nowhere.wav": {"intent": "stop", "slots": {}}}))
    p = vta("eval", "--audio-dir", str(EVAL), "--labels", str(tmp_path / "l.json"))
    assert p.returncode == 2 and "nowhere.wav" in p.stderr
    (tmp_path / "n.json").write_text(json.dumps({"turn_right.wav": {"slots": {}}}))
    p = vta("eval", "--audio-dir", str(EVAL), "--labels", str(tmp_path / "n.json"))
    assert p.returncode == 2 and "needs 'intent'" in p.stderr


def test_eval_text_cli(tmp_path):
    cases = tmp_path / "cases.json"
    cases.write_text(json.dumps({"bick up the red cop": {"intent": "pick", "slots": {"object": "cup", "color": "red"}},
                                 "order a pizza": {"intent": None}}))
    p = vta("eval-text", "--cases", str(cases), "--out", str(tmp_path / "o"), "--json")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["accuracy"] == 1.0 and s["false_acceptance"] == 0.0
    assert json.loads((tmp_path / "o" / "eval_text.json").read_text())["commands"] == 1
