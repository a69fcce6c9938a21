"""The HTTP contract, endpoint by endpoint, against a real `vta serve` (embedded robot) with httpx."""
from __future__ import annotations

import base64
import json
import math

import pytest

from tests.conftest import run_vta
from tests.web.conftest import ASSETS, EVAL, wait_until


def b64(path) -> str:
    return base64.b64encode(path.read_bytes()).decode()


def status(client) -> dict:
    r = client.get("/api/v1/robot/status")
    assert r.status_code == 200, r.text
    return r.json()


def moved(a: dict, b: dict) -> float:
    """Metres between two poses, plus a metre per 100 degrees of turn (settling physics moves millimetres)."""
    return math.hypot(a["x"] - b["x"], a["y"] - b["y"]) + abs((a["yaw"] - b["yaw"] + 180) % 360 - 180) / 100


def distance_to(client, place: str) -> float:
    m = client.get("/api/v1/map").json()
    p, pose = m["places"][place], status(client)["pose"]
    return math.hypot(pose["x"] - p["x"], pose["y"] - p["y"])


def test_openapi_document_and_docs_page(client):
    spec = client.get("/openapi.json").json()
    for path in ("/api/v1/asr/transcribe", "/api/v1/nlp/extract-intent", "/api/v1/vla/process-voice-command",
                 "/api/v1/robot/execute", "/api/v1/robot/status", "/api/v1/executions/{execution_id}",
                 "/api/v1/robot/stop", "/api/v1/history", "/v1/audio/transcriptions"):
        assert path in spec["paths"], path
    page = client.get("/docs")
    assert page.status_code == 200 and "ASR_002" in page.text and "/api/v1/robot/stop" in page.text


def test_transcribe_real_speech_with_word_timestamps(client):
    r = client.post("/api/v1/asr/transcribe", json={"audio_data": b64(EVAL / "bring_me_the_red_cup.wav"),
                                                    "language": "en", "model": "tiny.en", "format": "wav"})
    assert r.status_code == 200, r.text
    out = r.json()
    assert "red cup" in out["transcription"].lower()
    words = [w["word"].lower() for w in out["word_timestamps"]]
    assert words[-2:] == ["red", "cup"], words
    starts = [w["start"] for w in out["word_timestamps"]]
    assert starts == sorted(starts) and out["word_timestamps"][-1]["end"] <= out["audio_duration"] + 0.05
    assert 0 < out["confidence"] <= 1 and out["processing_time"] > 0


def test_extract_intent_single_and_complex(client):
    r = client.post("/api/v1/nlp/extract-intent", json={
        "text": "go to the kitchen", "context": {"robot_state": {"battery": 0.9}, "environment": {}, "timestamp": 1.0},
        "robot_capabilities": ["NAVIGATE"]})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["intent"]["action_type"] == "NAVIGATE" and out["intent"]["parameters"] == {"target_location": "kitchen"}
    assert out["outcome"] == "act" and out["reply"] and out["processing_time"] < 1.0
    r = client.post("/api/v1/nlp/extract-intent", json={"text": "bring me the blue book",
                                                        "robot_capabilities": ["NAVIGATE"]})
    out = r.json()
    assert out["intent"]["action_type"] == "COMPLEX_TASK"
    assert [t["action_type"] for t in out["intent"]["subtasks"]] == ["NAVIGATE", "PICK", "NAVIGATE", "GIVE"]
    assert out["unsupported"] == ["GIVE", "PICK"]
    assert all(0 < t["confidence"] <= 1 for t in out["intent"]["subtasks"])


@pytest.mark.parametrize("text", ["go to the kitchen", "bring me the blue book", "turn left 90 degrees",
                                  "pick up the cup", "make me a sandwich", "go to the garage",
                                  "bring me something to eat", "is there anything on the bed",
                                  "what color is the book", "bring me the sixth biggest object"])
def test_extract_intent_agrees_with_vta_parse(client, text):
    """Two doors, one understanding: the HTTP parse decides as `vta parse` does."""
    http = client.post("/api/v1/nlp/extract-intent", json={"text": text}).json()
    cli = json.loads(run_vta("parse", text, "--json").stdout)
    assert (http["outcome"], http["intent_name"] or None, http["slots"]) == (cli["outcome"], cli["intent"], cli["slots"])


def test_typed_command_decided_as_extract_intent_said(client):
    """The robot's own decision (intent actor, dialog) matches what extract-intent answered, plan included."""
    said = client.post("/api/v1/nlp/extract-intent", json={"text": "bring me the red book"}).json()
    r = client.post("/api/v1/robot/execute", json={"command": "bring me the red book", "wait": True, "timeout": 240})
    assert r.status_code == 200, r.text
    ex = r.json()["execution"]
    assert (ex["outcome"], ex["plan"]) == (said["outcome"], said["plan"])
    assert ex["status"] == "succeeded" and ex["progress"] == 1.0 and ex["steps_done"] == 4


def test_a_question_shows_the_intent_extract_intent_said(client):
    """Asked to confirm, the robot shows what it understood as extract-intent does, and runs nothing."""
    text = "bring me 3 apples"  # one apple in the home: it asks first
    said = client.post("/api/v1/nlp/extract-intent", json={"text": text}).json()
    assert said["outcome"] == "confirm" and said["intent"]["action_type"] == "COMPLEX_TASK"
    r = client.post("/api/v1/robot/execute", json={"command": text, "wait": True, "timeout": 240}).json()
    try:
        assert r["status"] == "asked" and r["intent"] == said["intent"], r
        assert r["execution"]["plan"] == [] and r["execution"]["steps_done"] == 0
    finally:
        client.post("/api/v1/robot/execute", json={"command": "no", "wait": True, "timeout": 240})


def test_process_voice_command_goes_to_the_kitchen(client):
    r = client.post("/api/v1/vla/process-voice-command", json={"audio_data": b64(ASSETS / "go_to_the_kitchen.wav"),
                                                                "format": "wav"})
    assert r.status_code == 200, r.text
    out = r.json()
    assert "kitchen" in out["transcription"].lower()
    assert out["intent"]["action_type"] == "NAVIGATE" and out["intent"]["parameters"]["target_location"] == "kitchen"
    assert out["status"] in ("executing", "succeeded") and out["execution_id"]
    if out["status"] == "executing":
        assert out["estimated_completion"]
    done = wait_until(lambda: client.get(f"/api/v1/executions/{out['execution_id']}").json()["status"] != "executing",
                      timeout=120)
    assert done
    ex = client.get(f"/api/v1/executions/{out['execution_id']}").json()
    assert ex["status"] == "succeeded", ex
    assert status(client)["room"] == "kitchen" and distance_to(client, "kitchen") < 0.3


def test_execute_plan_status_history(client):
    before = status(client)["pose"]["yaw"]
    r = client.post("/api/v1/robot/execute", json={"plan": [{"action": "turn", "parameters":
                                                             {"direction": "left", "angle_deg": 90}}], "wait": True})
    assert r.status_code == 200, r.text
    eid = r.json()["execution_id"]
    turned = (status(client)["pose"]["yaw"] - before + 180) % 360 - 180
    assert abs(turned - 90) <= 5, turned
    hist = client.get("/api/v1/history", params={"limit": 3}).json()["executions"]
    assert hist[0]["execution_id"] == eid and hist[0]["status"] == "succeeded"
    # a plan beyond the controller's limits is refused by the controller, and nothing moves
    pose = status(client)["pose"]
    r = client.post("/api/v1/robot/execute", json={"plan": [{"action": "move", "parameters":
                                                             {"direction": "forward", "distance_m": 500}}], "wait": True})
    assert r.json()["status"] == "rejected", r.text
    assert moved(status(client)["pose"], pose) < 0.02


def test_stop_answers_after_zero_velocity(client):
    r = client.post("/api/v1/robot/execute", json={"command": "go to the bedroom"})
    eid = r.json()["execution_id"]
    if status(client)["room"] == "bedroom":
        pytest.skip("already in the bedroom")
    assert wait_until(lambda: status(client)["speed"] > 0.1, timeout=60), "the robot never moved"
    r = client.post("/api/v1/robot/stop", json={"reason": "test"})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["stopped"] is True and out["status"]["stopped"] is True and out["status"]["current_action"] == "stopped"
    assert wait_until(lambda: client.get(f"/api/v1/executions/{eid}").json()["status"] == "cancelled", timeout=30)
    assert wait_until(lambda: status(client)["speed"] < 0.05, timeout=5)
    assert distance_to(client, "bedroom") > 0.5


def test_map_has_the_home_people_objects_and_robot(client):
    m = client.get("/api/v1/map").json()
    assert len(m["walls"]) >= 10 and "kitchen" in m["places"] and "kitchen table" in m["furniture"]
    assert "red cup" in m["objects"] and m["user"] and m["robot"]
    assert m["people"], "no people on the map"
    assert all({"x", "y", "room", "posture"} <= set(p) for p in m["people"].values())


def test_unknown_execution_and_path(client):
    r = client.get("/api/v1/executions/nope")
    assert r.status_code == 404 and r.json()["code"] == "EXEC_001"
    r = client.get("/api/v1/nothing")
    assert r.status_code == 404 and r.json()["code"] == "REQ_003"


KITCHEN = base64.b64encode((ASSETS / "go_to_the_kitchen.wav").read_bytes()).decode()
BAD = [
    ("/api/v1/asr/transcribe", {"audio_data": "not base64!!"}, 400, "ASR_002"),
    ("/api/v1/asr/transcribe", {"audio_data": KITCHEN, "format": "aac"}, 415, "ASR_003"),
    ("/api/v1/asr/transcribe", {"audio_data": ""}, 400, "ASR_004"),
    ("/api/v1/asr/transcribe", {"audio_data": base64.b64encode(b"RIFF....WAVEjunk" * 20).decode()}, 422, "ASR_001"),
    ("/api/v1/asr/transcribe", {"audio_data": KITCHEN, "model": "large-v3"}, 400, "ASR_006"),
    ("/api/v1/asr/transcribe", {"audio_data": KITCHEN, "language": "fr"}, 400, "ASR_007"),
    ("/api/v1/asr/transcribe", {"audio_data": KITCHEN, "colour": "red"}, 400, "REQ_001"),
    ("/api/v1/asr/transcribe", {"audio_data": 12}, 400, "REQ_001"),
    ("/api/v1/nlp/extract-intent", {"text": "   "}, 400, "NLP_001"),
    ("/api/v1/nlp/extract-intent", {"text": "go " * 400}, 413, "NLP_002"),
    ("/api/v1/nlp/extract-intent", {}, 400, "REQ_001"),
    ("/api/v1/vla/process-voice-command", {"audio_data": "%%%"}, 400, "ASR_002"),
    ("/api/v1/robot/execute", {"command": "go to the kitchen", "plan": []}, 400, "ROBOT_001"),
    ("/api/v1/robot/execute", {}, 400, "ROBOT_001"),
    ("/api/v1/robot/execute", {"plan": [{"action": "turn", "parameters": {"angle_deg": [1]}}]}, 400, "REQ_001"),
    # a parameter the action does not have is refused, never dropped (the move read as the 1 m default)
    ("/api/v1/robot/execute", {"plan": [{"action": "move", "parameters": {"distanc": 5}}]}, 400, "ROBOT_001"),
    ("/api/v1/robot/execute", {"plan": [{"action": "move", "parameters": {"direction": "up"}}]}, 400, "ROBOT_001"),
    ("/api/v1/robot/execute", {"command": "x" * 1000}, 413, "NLP_002"),
]


@pytest.mark.parametrize("path,body,code,err", BAD)
def test_bad_input_is_a_clear_4xx_and_no_action(client, path, body, code, err):
    before = status(client)
    n = len(client.get("/api/v1/history", params={"limit": 500}).json()["executions"])
    r = client.post(path, json=body)
    assert r.status_code == code, r.text
    out = r.json()
    assert out["code"] == err and out["error"] and out["message"], out
    assert moved(status(client)["pose"], before["pose"]) < 0.02
    assert len(client.get("/api/v1/history", params={"limit": 500}).json()["executions"]) == n


def test_audio_over_the_length_limit(client):
    import io

    import numpy as np
    import soundfile as sf

    buf = io.BytesIO()
    sf.write(buf, np.zeros(16000 * 31, np.float32), 16000, format="WAV", subtype="PCM_16")
    r = client.post("/api/v1/asr/transcribe", json={"audio_data": base64.b64encode(buf.getvalue()).decode()})
    assert r.status_code == 413 and r.json()["code"] == "ASR_005", r.text


def test_mic_socket_is_a_remote_microphone_and_events_tell_the_story(server):
    """Push-to-talk as the console does it: float32 16 kHz frames on /api/v1/mic; the event stream shows
    the transcript, the parse, the decision and the robot's state."""
    import asyncio

    import numpy as np
    import websockets

    from vta_runtime.hearing import load_audio

    pcm = load_audio(ASSETS / "turn_left.wav")
    ws_base = server.replace("http://", "ws://")

    async def go():
        async with websockets.connect(ws_base + "/api/v1/events") as ev, \
                websockets.connect(ws_base + "/api/v1/mic") as mic:
            assert json.loads(await ev.recv())["type"] == "map"
            await mic.send(json.dumps({"type": "start"}))
            assert json.loads(await mic.recv())["type"] == "listening"
            audio = np.concatenate([np.zeros(4800, np.float32), pcm, np.zeros(8000, np.float32)])
            for i in range(0, len(audio), 2048):
                await mic.send(audio[i:i + 2048].astype("<f4").tobytes())
                await asyncio.sleep(2048 / 16000 / 8)
            await mic.send(json.dumps({"type": "end"}))
            seen: dict[str, dict] = {}
            async def collect():
                while not ("turn" in seen and "transcript" in seen and "robot" in seen and "plan_result" in seen):
                    e = json.loads(await ev.recv())
                    if e["type"] != "transcript" or not e["partial"]:
                        seen.setdefault(e["type"], e)
            await asyncio.wait_for(collect(), 90)
            return seen

    seen = asyncio.run(go())
    assert "left" in seen["transcript"]["text"].lower(), seen["transcript"]
    assert seen["parse"]["intent"] == "turn" and seen["turn"]["action"] == "execute"
    assert seen["plan_result"]["status"] == "succeeded"
    assert {"x", "y", "yaw", "room"} <= set(seen["robot"])
