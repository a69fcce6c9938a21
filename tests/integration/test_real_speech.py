"""Real crowd-sourced spoken orders (tests/data/picovoice) through the live pipeline: the robot decides on each as
`vta eval` reports it, one command per recording, pauses inside a command included."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from vta_runtime.evaluation import EvalSettings, evaluate_audio
from vta_runtime.testing import EmbeddedRobot
from vta_runtime.understanding import import_rhino

DATA = Path(__file__).resolve().parents[1] / "data" / "picovoice"
LABELS = json.loads((DATA / "labels.json").read_text())
HEARING = ["humanoid", "controller", "recovery", "intent", "asr", "vad"]
PAUSED = {"5d9cd8a3-50d2-4202-bf07-9aa6e1268b31.flac",  # "a double shot" (pause) "large drip coffee" (pause) "with ..."
          "b8ab35ed-529a-4b29-b96f-d9f52ef38096.flac",  # "a dark roast cappuccino" (pause) "with a bit of brown sugar"
          "0b2aa010-3b02-470e-aad9-be77fe743084.flac"}  # "a dark roast" (pause) "eight ounce, ice coffee with ..."


@pytest.fixture(scope="module")
def coffee(tmp_path_factory):
    return str(import_rhino(DATA / "coffee_maker.yaml", tmp_path_factory.mktemp("coffee") / "coffee.yaml"))


@pytest.fixture(scope="module")
def evaluated(coffee, tmp_path_factory):
    report = evaluate_audio(EvalSettings(domain=coffee, audio_dir=str(DATA), labels=str(DATA / "labels.json"),
                                         progress=False, out=str(tmp_path_factory.mktemp("eval"))))
    return {r["file"]: r for r in report["results"]}


def _decisive(records):
    """What the robot did or proposed for a recording: the first turn that executes or asks "did you mean"."""
    for r in records:
        if r.dialog == "execute" or (r.dialog == "ask" and r.outcome == "confirm"):
            return r
    return records[-1] if records else None


@pytest.mark.slow
def test_vta_eval_accepts_the_sample_as_labelled(evaluated):
    failed = {f: (r["transcript"], r["loss"], r["why"]) for f, r in evaluated.items() if not r["passed"]}
    assert not failed
    for f in PAUSED:
        assert evaluated[f]["utterances"] == 1, evaluated[f]["transcripts"]  # the pause did not split the command


@pytest.mark.slow
async def test_the_live_pipeline_decides_as_vta_eval_reports(tmp_path, coffee, evaluated):
    settings = {"intent": {"domain": coffee}, "recovery": {"domain": coffee}, "asr": {"domain": coffee}}
    async with EmbeddedRobot(HEARING, fast=True, workdir=tmp_path, settings=settings) as robot:
        for name, label in LABELS.items():
            records = await robot.hear(DATA / name)
            assert len(records) == 1, [r.transcript for r in records]  # one order, one utterance, pauses and all
            r, want = _decisive(records), evaluated[name]
            assert (r.outcome, r.intent, r.slots) == (want["outcome"], want["intent"], want["slots"]), \
                (name, r.transcript, want["transcript"])
            assert r.dialog in ("execute", "ask")
