"""The hearing pipeline through the running actors (in-process, embedded bus, real models and physics).

mic -> vad -> asr -> intent -> recovery -> controller -> humanoid, with real audio streamed through
the mic actor or published as AudioChunks on the audio key.
"""
from __future__ import annotations

import asyncio
import math
import time
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.hearing import Speaker, load_audio
from vta_runtime.hearing.commands import synthesize_command
from vta_runtime import operator
from vta_runtime.runtime import EMBEDDED_ORDER, EmbeddedRuntime
from vta_runtime.testing import until

DATA = Path(__file__).resolve().parents[1] / "data" / "speech_commands"
SR = 16000


class Pipeline(EmbeddedRuntime):
    """Every actor but the recorder, in this process, plus an observer and a log of what was published."""

    def __init__(self, tmp: Path, humanoid_fast: bool = True, mic: dict | None = None) -> None:
        over = {"humanoid": {"fast": humanoid_fast},
                "recovery": {"speak": False, "history_dir": str(tmp / "history")},
                "mic": {"source": "none", **(mic or {})}}
        super().__init__([n for n in EMBEDDED_ORDER if n != "recorder"], overrides=over)
        self.tmp = tmp
        self.seen: list[tuple[float, object]] = []

    async def __aenter__(self) -> "Pipeline":
        bus = self.open()
        self.subs = [bus.subscribe(s, on_message=lambda k, msg: self.seen.append((time.monotonic(), msg)))
                     for s in (keys.UTTERANCE, keys.TRANSCRIPT, keys.TURN, keys.PLAN, keys.GOAL, keys.ESTOP)]
        await self.start()
        self.by = self.actors
        await asyncio.wait_for(self.obs.world_ready.wait(), 60)
        await asyncio.sleep(0.6)  # a world state reaches the ASR's bias prompt
        return self

    async def __aexit__(self, *exc) -> None:
        for s in self.subs:
            s.close()
        await self.close()

    def of(self, cls) -> list:
        return [msg for _, msg in self.seen if isinstance(msg, cls)]

    def robot_xy(self) -> tuple[float, float]:
        r = self.obs.robot
        return (r.x, r.y)

    def assert_healthy(self) -> None:
        for a in self.actors.values():
            assert a.state == "running", a.name
            assert a.counters["handler_errors"] == 0, (a.name, a.counters)
            assert a.counters["task_errors"] == 0, (a.name, a.counters)


def write(tmp: Path, name: str, x: np.ndarray, rate: int = SR) -> str:
    p = tmp / name
    sf.write(p, x, rate, subtype="PCM_16" if x.ndim == 1 else "FLOAT")
    return str(p)


async def test_stop_in_a_long_utterance_halts_a_navigating_robot(tmp_path):
    """Navigating; the person says a long sentence that ends in "stop" without a pause. The robot
    stops before the utterance is over (the sentence's own transcript cannot act)."""
    sp = Speaker("en-us", 175)
    x, _, end = synthesize_command("bring me the blue book from the kitchen table and then go to the living "
                                   "room and wait there for me stop", sp, 0.2, 0.8)
    path = write(tmp_path, "long_stop.wav", x)
    async with Pipeline(tmp_path, humanoid_fast=False) as p:
        uid = operator.send_text(p.bus, "go to the bedroom", observer=p.obs)
        await asyncio.wait_for(p.obs.first_command_seen.wait(), 30)
        # under load the body may take more than a second to plan and set off: wait for it (the stop must find it
        # moving), as for an event; a second on its way, as before
        assert await until(lambda: p.obs.robot.speed > 0.1, 15), "the robot is not navigating"
        await asyncio.sleep(1.0)
        await p.by["mic"].play(path)
        await p.obs.wait_all_settled(30)
        stops = [(t, s) for t, s in p.seen if isinstance(s, m.EStop)]
        assert stops, "no e-stop"
        t_stop, first = stops[0]
        assert first.source == "asr"
        # the fast path overtook the long utterance: the stop went out no later than its final transcript
        # (an ordering, not a timing: how fast it is under load is benchmarks/latency.py's business)
        finals = [t for t, s in p.seen if isinstance(s, m.Transcript) and not s.partial and s.source == "asr"]
        assert finals and t_stop <= min(finals), (t_stop, finals)
        nav = p.obs.utterances[uid]
        assert nav.plan_status == "cancelled"
        await asyncio.sleep(0.5)
        assert p.obs.robot.speed < 0.05
        bed = p.obs.world.places["bedroom"]
        assert math.hypot(p.obs.robot.x - bed.x, p.obs.robot.y - bed.y) > 1.0
        # nothing said in that utterance started a motion after the stop
        assert not [g for t, g in p.seen if isinstance(g, m.ActionGoal) and t > t_stop]
        p.assert_healthy()


def mix_snr(x: np.ndarray, noise: np.ndarray, snr_db: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    s = rng.integers(0, noise.size - x.size)
    n = noise[s:s + x.size]
    loud = x[np.abs(x) > 0.1 * np.abs(x).max()]
    return (x + n * np.sqrt(np.mean(loud ** 2) / ((np.mean(n ** 2) + 1e-12) * 10 ** (snr_db / 10)))).astype(np.float32)


async def _hear_clips(p: Pipeline, clips: list[np.ndarray]) -> list[str]:
    """Play clips through the mic actor (fast), one at a time; the final transcripts of each."""
    out = []
    for i, x in enumerate(clips):
        n0, streams = len(p.of(m.Transcript)), p.obs.streams_ended
        await p.by["mic"].play(write(p.tmp, f"clip{i}.wav", x))
        p.by["mic"].end_of_stream()  # a clip's words are its own (under load, the next clip took them)
        assert await p.obs.wait_stream_heard(streams, 20), "the VAD never took in the clip's end"
        await p.obs.wait_all_settled(20, quiet_s=0.3)
        out.append(" ".join(t.text.lower() for t in p.of(m.Transcript)[n0:] if not t.partial))
    return out


@pytest.mark.parametrize("snr", [None, 10.0])
async def test_real_robot_words_several_speakers(tmp_path, snr):
    """stop/go/left/right/yes/no from real speakers, clean and at 10 dB SNR in the dataset's own noise."""
    noises = [load_audio(DATA / "doing_the_dishes_10s.wav"), load_audio(DATA / "running_tap_10s.wav")]
    words = ["stop", "go", "left", "right", "yes", "no"]
    clips, labels, speakers = [], [], set()
    for k, w in enumerate(words):
        for j, f in enumerate(sorted((DATA / w).glob("*.wav"))[:4]):
            x = load_audio(f)
            clips.append(x if snr is None else mix_snr(x, noises[(k + j) % 2], snr, seed=k * 10 + j))
            labels.append(w)
            speakers.add(f.name.split("_")[0])
    assert len(speakers) >= 6
    async with Pipeline(tmp_path, mic={"realtime": False, "fast_factor": 10.0}) as p:
        heard = await _hear_clips(p, clips)
        p.assert_healthy()
    hits = sum(w in t.replace(".", " ").replace(",", " ").split() for w, t in zip(labels, heard))
    # Measured through the actors (domain + world bias prompt): 18/24 clean, 9-10/24 at 10 dB. The library
    # with a short command prompt does better in noise (benchmarks/asr.py: 62-85%): the long domain
    # prompt costs single words in clatter. "stop" heard as "start" is tiny.en's commonest miss.
    assert hits / len(labels) >= (0.65 if snr is None else 0.3), list(zip(labels, heard))


async def test_out_of_vocabulary_words_move_nothing(tmp_path):
    clips = [load_audio(f) for w in ("bird", "tree") for f in sorted((DATA / w).glob("*.wav"))[:5]]
    async with Pipeline(tmp_path, mic={"realtime": False, "fast_factor": 10.0}) as p:
        home = p.robot_xy()
        await _hear_clips(p, clips)
        await asyncio.sleep(0.5)
        assert not p.of(m.Plan) and not p.of(m.ActionGoal) and not p.of(m.EStop)
        assert math.dist(home, p.robot_xy()) < 0.02
        p.assert_healthy()


def music(seconds: float = 3.0) -> np.ndarray:
    t = np.arange(int(seconds * SR)) / SR
    f = np.repeat([262, 330, 392, 523], t.size // 4 + 1)[: t.size] * (1 + 0.01 * np.sin(2 * np.pi * 5 * t))
    ph = 2 * np.pi * np.cumsum(f) / SR
    return (0.3 * (np.sin(ph) + 0.5 * np.sin(2 * ph) + 0.25 * np.sin(3 * ph))).astype(np.float32)


async def test_bad_input_through_the_actors(tmp_path):
    """Silence, noise, music, corrupt/truncated/missing files, a 10-minute file, NaN/inf and wrong
    chunks on the audio key: no transcript, no plan, the robot never moves, no actor fails."""
    rng = np.random.default_rng(0)
    good = Path(write(tmp_path, "good.wav", synthesize_command("Stop.", Speaker())[0])).read_bytes()
    (tmp_path / "trunc.wav").write_bytes(good[: len(good) // 2])
    (tmp_path / "corrupt.wav").write_bytes(b"RIFF\x10\x00\x00\x00WAVEjunkjunk" + bytes(range(256)))
    (tmp_path / "empty.wav").write_bytes(b"")
    files = [write(tmp_path, "silence.wav", np.zeros(2 * SR, np.float32)),
             write(tmp_path, "white.wav", (0.3 * rng.standard_normal(3 * SR)).astype(np.float32)),
             write(tmp_path, "music.wav", music()),
             # stereo 8 kHz noise
             write(tmp_path, "noise8k.wav", (0.2 * rng.standard_normal((16000, 2))).astype(np.float32), 8000),
             # ten minutes of quiet room hiss
             write(tmp_path, "ten_minutes.wav", (0.003 * rng.standard_normal(600 * SR)).astype(np.float32)),
             str(tmp_path / "trunc.wav"), str(tmp_path / "corrupt.wav"), str(tmp_path / "empty.wav"),
             str(tmp_path / "missing.wav")]
    async with Pipeline(tmp_path, mic={"realtime": False, "fast_factor": 100.0}) as p:
        home = p.robot_xy()
        mic = p.by["mic"]
        results = [await mic.play(f) for f in files]
        assert results[-4:] == [False] * 4, "truncated, corrupt, empty and missing files are refused"
        assert any("truncated" in e for e in mic.errors) and any("not found" in e for e in mic.errors)
        # bad chunks straight on the audio key
        x = np.full(512, np.nan, np.float32)
        x[::3] = np.inf
        bad = [m.AudioChunk(pcm=x.tobytes()), m.AudioChunk(pcm=b"\x00" * 7),
               m.AudioChunk(pcm=b"\x00" * 64, dtype="complex64"),
               m.AudioChunk(pcm=np.zeros(512, np.float32).tobytes(), sample_rate=8000),
               m.AudioChunk(pcm=(np.ones(512) * 1e30).astype("<f8").tobytes(), dtype="float64")]
        for _ in range(20):
            for c in bad:
                p.bus.publish(keys.AUDIO, c, actor="mic")
        await asyncio.sleep(1.0)
        await p.obs.wait_all_settled(30)
        assert p.by["vad"].bad_chunks >= 60
        assert not [t for t in p.of(m.Transcript) if not t.partial], [t.text for t in p.of(m.Transcript)]
        assert not p.of(m.Plan) and not p.of(m.ActionGoal) and not p.of(m.EStop)
        assert math.dist(home, p.robot_xy()) < 0.02
        p.assert_healthy()
        # and the pipeline still hears a real command afterwards
        await mic.play(str(Path(__file__).resolve().parents[2] / "vta_runtime/assets/commands/turn_left.wav"))
        await p.obs.wait_all_settled(60)
        finals = [t.text.lower() for t in p.of(m.Transcript) if not t.partial]
        assert any("left" in t for t in finals), (finals, p.by["vad"].counters, len(p.of(m.UtteranceAudio)))


async def test_a_misheard_command_is_rescued_by_the_audio_and_done_after_a_yes(tmp_path):
    """espeak's British voice at 140 wpm says "grab the water bottle"; tiny.en writes "Ramp the water bottle."
    (measured). The ASR scores the grammar's sentences against the same audio, the robot asks "did you mean:
    grab ...?" instead of giving up, and after "yes" the bottle is in its hand."""
    x, _, _ = synthesize_command("grab the water bottle", Speaker("en", 140), 0.5, 0.7)
    async with Pipeline(tmp_path) as p:
        await p.by["mic"].play(write(tmp_path, "grab.wav", x))
        await p.obs.wait_all_settled(30)
        finals = [t for t in p.of(m.Transcript) if not t.partial]
        assert finals, "nothing heard"
        asked_or_done = p.of(m.Plan) or any(t.action == "ask" for t in p.of(m.DialogTurn))
        assert asked_or_done, (finals[-1].text, finals[-1].rescored[:3], finals[-1].rescored_margins[:3],
                               p.of(m.DialogTurn))
        if not p.of(m.Plan):
            operator.send_text(p.bus, "yes", observer=p.obs)
        assert await until(lambda: "bottle" in (p.obs.robot.held_object or ""), 90), p.obs.robot.held_object
        p.assert_healthy()
