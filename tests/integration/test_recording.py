"""A real `vta run` leaves a Rerun recording with what a user needs to see and hear the session.

One run (typed "bring me the red cup" and "stop", then the bundled spoken "go to the kitchen" through
VAD + faster-whisper), read back with Rerun's own RRD reader; the viewer asked for is missing.
"""
from __future__ import annotations

import collections
import io
import json
import math

import numpy as np
import pyarrow as pa
import pytest
import soundfile

from vta_runtime.cli import DEMO_DIR

from tests.conftest import run_vta


class Rrd:
    """Rows of each entity of a .rrd, merged across chunks (read with rerun.chunk.RrdReader)."""

    def __init__(self, path) -> None:
        import rerun as rr

        store = rr.chunk.RrdReader(str(path)).stream().collect()
        self.rows: dict[str, list[dict]] = collections.defaultdict(list)
        self.static: dict[str, dict] = collections.defaultdict(dict)
        for chunk in store.stream():
            batch = chunk.to_record_batch()
            # timelines as integer nanoseconds (wall timestamps do not fit Python datetimes)
            d = {f.name: (col.cast(pa.int64()) if pa.types.is_temporal(f.type) else col).to_pylist()
                 for f, col in zip(batch.schema, batch.columns)}
            path_ = chunk.entity_path.lstrip("/")
            n = chunk.num_rows
            rows = [{k: v[i] for k, v in d.items() if not k.startswith("rerun.")} for i in range(n)]
            if chunk.is_static:
                for r in rows:
                    self.static[path_].update({k: v for k, v in r.items() if v is not None})
            else:
                self.rows[path_].extend(rows)

    def column(self, entity: str, component: str, order: str = "wall") -> list:
        rows = [r for r in self.rows.get(entity, []) if r.get(component) is not None]
        rows.sort(key=lambda r: (r.get(order) is None, r.get(order)))
        return [r[component] for r in rows]

    def texts(self, entity: str) -> list[str]:
        return [t[0] for t in self.column(entity, "TextLog:text")]

    def scalars(self, entity: str, order: str = "wall") -> list[float]:
        return [v[0] for v in self.column(entity, "Scalars:scalars", order)]

    def entities(self) -> set[str]:
        return set(self.rows) | set(self.static)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("recording")
    (tmp / "vta.toml").write_text('[actors.recorder]\nviewer_executable = "/nonexistent/bin/rerun"\n'
                                  '[actors.recovery]\nhistory_dir = ""\n')
    proc = run_vta("run", "--fast", "--viewer", "--config", str(tmp / "vta.toml"), "--report", str(tmp / "r.json"),
                   "--record", str(tmp / "run.rrd"), "--text", "bring me the red cup", "--text", "stop",
                   "--audio", str(DEMO_DIR / "go_to_the_kitchen.wav"), timeout=600, cwd=tmp)
    assert proc.returncode == 0, f"vta run failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr[-4000:]}"
    return json.loads((tmp / "r.json").read_text()), Rrd(tmp / "run.rrd"), proc.stderr


def test_recording_has_every_documented_stream(run):
    report, rrd, stderr = run
    # (asr/partial is left out: whether a partial comes before the final depends on timing)
    want = {"audio/level", "audio/vad", "operator/text", "asr/transcript", "asr/confidence", "safety/estop",
            "intent/parse", "dialog/turn", "dialog/reply", "actions/plan", "actions/events", "actions/progress",
            "latency/asr_ms", "latency/parse_ms", "latency/decision_ms", "latency/first_command_ms",
            "latency/done_ms", "robot/speed", "robot/held", "world/places", "world/furniture", "world/robot/trail",
            "world/robot/plan", "world/held", "world/geoms/torso/torso", "world/geoms/red_cup/red_cup"}
    assert want <= rrd.entities(), sorted(want - rrd.entities())


def test_each_spoken_utterance_has_playable_audio_a_waveform_and_one_transcript(run):
    report, rrd, stderr = run
    spoken = [u for u in report["utterances"] if u["source"] == "audio"]
    assert len(spoken) == 1, report["utterances"]
    for u in spoken:
        entity = f"audio/utterances/{u['utterance_id']}"
        blobs = rrd.column(entity, "AssetAudio:blob")
        assert len(blobs) == 1
        pcm, rate = soundfile.read(io.BytesIO(bytes(blobs[0][0])))
        assert rate == 16000 and 0.8 < len(pcm) / rate < 6.0 and np.abs(pcm).max() > 0.05
        wave = rrd.scalars(f"{entity}/waveform", order="audio")
        assert len(wave) > 200 and max(wave) > 0.05 and min(wave) < -0.05
        assert all(r.get("audio") is not None and r.get("wall") is not None for r in rrd.rows[f"{entity}/waveform"])
    # one final transcript per spoken utterance, with the words the report has
    transcripts = rrd.texts("asr/transcript")
    assert len(transcripts) == len(spoken)
    assert all(u["transcript"] in t for u, t in zip(spoken, transcripts))
    # the VAD's cut: speech started, then ended, for each utterance
    assert rrd.scalars("audio/vad") == [0.0, 1.0, 1.0, 0.0] * len(spoken)


def test_parse_results_and_decisions_match_the_run(run):
    report, rrd, stderr = run
    parses = rrd.texts("intent/parse")
    assert len(parses) == len(report["utterances"]) == 3
    for u, p in zip(report["utterances"], parses):
        assert p.startswith(f"{u['outcome']} {u['intent']}") and u["transcript"] in p
    assert rrd.texts("operator/text") == ["typed: bring me the red cup", "typed: stop"]
    assert [t.split(":")[0] for t in rrd.texts("dialog/turn")] == ["execute", "stop", "execute"]
    assert len(rrd.texts("safety/estop")) >= 1 and "STOP from intent" in rrd.texts("safety/estop")[0]
    assert any("give succeeded" in t for t in rrd.texts("actions/events"))
    for stage in ("asr", "parse", "first_command", "done"):
        assert all(0 < v < 120_000 for v in rrd.scalars(f"latency/{stage}_ms")), stage


def _poses(rrd, entity):
    rows = [r for r in rrd.rows[entity] if r.get("Transform3D:translation") is not None]
    rows.sort(key=lambda r: r["sim"])
    return [r["Transform3D:translation"][0] for r in rows]


def test_the_robot_moves_in_3d_from_its_start_to_the_kitchen_with_the_cup_in_between(run):
    report, rrd, stderr = run
    # the real MuJoCo shapes: the torso box and the cup cylinder with their sizes and colours
    torso = rrd.static["world/geoms/torso/torso"]
    assert torso["Boxes3D:half_sizes"][0] == pytest.approx([0.11, 0.17, 0.2], abs=1e-3)
    cup = rrd.static["world/geoms/red_cup/red_cup"]
    assert cup["Cylinders3D:radii"][0] == pytest.approx(0.035, abs=1e-3) and cup["Cylinders3D:colors"][0] > 0
    assert "Transform3D:translation" in rrd.static["world/geoms/world/wall0"]  # walls: one static pose
    # the torso's transform follows the robot over sim time: from where it started to the kitchen
    path = _poses(rrd, "world/geoms/torso/torso")
    assert len(path) > 30
    start, end = report["robot_start"], report["world"]["robot"]
    kitchen = report["world"]["places"]["kitchen"]
    assert math.hypot(path[0][0] - start["x"], path[0][1] - start["y"]) < 0.3
    assert math.hypot(path[-1][0] - end["x"], path[-1][1] - end["y"]) < 0.3
    assert math.hypot(path[-1][0] - kitchen["x"], path[-1][1] - kitchen["y"]) < 0.4
    # the cup went from the counter into the hand to the user: its geom moved, it was shown in hand
    cup_path = _poses(rrd, "world/geoms/red_cup/red_cup")
    assert math.dist(cup_path[0][:2], cup_path[-1][:2]) > 1.0
    assert "holding red cup" in rrd.texts("robot/held")
    held = rrd.column("world/held", "Points3D:labels")
    assert held and held[0] == ["in hand: red cup"]
    # the planned paths were drawn
    strips = rrd.column("world/robot/plan", "LineStrips3D:strips")
    assert strips and len(strips[0][0]) >= 2


def test_a_missing_viewer_is_a_clear_warning_and_the_recording_is_still_written(run):
    # the run asked for --viewer with a viewer binary that does not exist: it said so, exited 0, and
    # everything the tests above read came from its file
    report, rrd, stderr = run
    assert "warning: the Rerun viewer binary '/nonexistent/bin/rerun' does not exist" in stderr
    assert "the recording is still written to" in stderr and "Traceback" not in stderr
    assert report["recording"].endswith("run.rrd") and len(rrd.texts("asr/transcript")) == 1


def test_the_recorders_allocator_settings_reach_rerun_and_stay_in_its_process():
    # rerun's allocator (mimalloc) is given the recorder's settings as rerun loads (it prints its options with
    # MIMALLOC_VERBOSE), a value the user set wins, and the environment is the user's again afterwards: a viewer or
    # any process started later gets mimalloc's own defaults
    import os
    import subprocess
    import sys

    code = ("import json, os\nfrom vta_runtime.recording import RERUN_ALLOCATOR_ENV, rerun_allocator\n"
            "with rerun_allocator():\n    import rerun\n"
            "print(json.dumps({k: os.environ.get(k) for k in RERUN_ALLOCATOR_ENV}))\n")
    env = dict(os.environ, MIMALLOC_VERBOSE="1", MIMALLOC_ARENA_EAGER_COMMIT="1")
    env.pop("MIMALLOC_PURGE_DELAY", None)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "option 'purge_delay': 0" in proc.stderr  # the recorder's
    assert "option 'arena_eager_commit': 1" in proc.stderr  # the user's
    after = json.loads(proc.stdout.strip().splitlines()[-1])
    assert after == {"MIMALLOC_PURGE_DELAY": None, "MIMALLOC_ARENA_EAGER_COMMIT": "1"}
