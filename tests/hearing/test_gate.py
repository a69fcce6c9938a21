"""The energy gate before Silero and the quiet batching of the mic: cheaper listening, the same utterances."""
import numpy as np

from vta_runtime.hearing import Endpointer, Preprocessor, SileroVAD, load_audio
from vta_runtime.hearing.commands import commands_dir
from vta_runtime.hearing.gate import GatedVAD, QuietBatcher, frame_dbfs

from .conftest import DATA, ROBOT_WORDS, clips


def hiss(n: int, level: float, seed: int = 0) -> np.ndarray:
    return (level * np.random.default_rng(seed).standard_normal(n)).astype(np.float32)


def cuts(x: np.ndarray, vad) -> list[tuple[str, float]]:
    """The endpointer's decisions on x streamed through the VAD actor's preprocessing: (kind, time)."""
    ep, pre = Endpointer(vad=vad), Preprocessor()
    ev = []
    for i in range(0, x.size, 512):
        ev += ep.feed(pre.process(x[i:i + 512])[0])
    ev += ep.flush()
    return [(e.kind, e.t_audio if e.kind == "start" else e.t_end) for e in ev if e.kind in ("start", "end", "discard")]


def test_the_gate_hears_the_same_utterances_and_sleeps_in_a_quiet_room():
    """Real speech with room hiss around it: the same utterances, starts and ends within a frame or two;
    in the second of quiet around each clip the model mostly does not run."""
    recordings = [x for w in ROBOT_WORDS for _, x in clips(w)[:3]]
    recordings += [load_audio(p) for p in sorted(commands_dir().glob("*.wav"))[:4]]
    slept = 0.0
    for level in (0.0005, 0.002):  # -66 and -54 dBFS
        for k, x in enumerate(recordings):
            y = np.concatenate([hiss(16000, level, k), x + hiss(x.size, level, k + 1), hiss(16000, level, k + 2)])
            plain, gated = cuts(y, SileroVAD()), cuts(y, g := GatedVAD(SileroVAD()))
            assert [c[0] for c in plain] == [c[0] for c in gated], (k, level, plain, gated)
            assert all(abs(a[1] - b[1]) <= 0.07 for a, b in zip(plain, gated)), (k, level, plain, gated)
            slept += 1.0 - g.model_frames / g.frames
    assert slept / (2 * len(recordings)) > 0.25, "the model should sleep through most of the quiet"


def test_a_loud_room_keeps_the_model_awake_and_speech_in_it_is_heard():
    """A running tap close by (-30 dBFS, above the gate's ceiling): the model always runs, and a real
    "stop" said over it gives the same utterance as without a gate."""
    tap = load_audio(DATA / "running_tap_10s.wav")[:3 * 16000]
    tap = tap * np.float32(0.0316 / max(float(np.sqrt(np.mean(tap ** 2))), 1e-9))
    _, word = clips("stop")[0]
    y = tap.copy()
    y[16000:16000 + word.size] += word
    g = GatedVAD(SileroVAD())
    gated = cuts(y, g)
    assert g.model_frames == g.frames
    assert gated == cuts(y, SileroVAD()) and [c[0] for c in gated][:1] == ["start"], gated


def test_quiet_batches_hold_nothing_with_sound_in_it():
    """What the mic sends is exactly what it heard; a chunk with sound (and everything within 0.5 s
    after sound) goes out the moment it is pushed; long quiet goes out four chunks at a time."""
    _, word = clips("stop")[0]
    x = np.concatenate([hiss(48000, 0.0005), word, hiss(48000, 0.0005)])
    b = QuietBatcher(batch=4, hold=16)
    sent, last_sound, held_max = [], -1000, 0
    for i, k in enumerate(range(0, x.size - 511, 512)):
        chunk = x[k:k + 512]
        out = b.push(chunk)
        if frame_dbfs(chunk) > -45 or i - last_sound <= 16:
            assert out and out[-1] is chunk, f"chunk {i} with sound (or just after it) was held back"
        if frame_dbfs(chunk) > -45:
            last_sound = i
        held_max = max(held_max, max((o.size for o in out), default=0))
        sent += out
    sent += b.flush()
    assert np.array_equal(np.concatenate(sent), x[:(x.size // 512) * 512])
    assert held_max == 4 * 512
    assert len(sent) < 0.5 * (x.size // 512)



def starts(x: np.ndarray, ep: Endpointer) -> int:
    """Utterances the endpointer opens on x (streamed on: ep's state is the stream's)."""
    return sum(e.kind == "start" for i in range(0, x.size, 512) for e in ep.feed(x[i:i + 512]))


def played(x: np.ndarray, lead_s: float = 0.3, tail_s: float = 1.0) -> np.ndarray:
    """A clip as the mic actor plays a file: digital silence before and after (to whole frames: the same frame
    boundaries in the clip wherever it comes in a stream)."""
    lead, tail = int(lead_s * 16000) // 512 * 512, int(tail_s * 16000)
    tail += -(lead + x.size + tail) % 512
    return np.concatenate([np.zeros(lead, np.float32), x, np.zeros(tail, np.float32)])


def endpointer(vad) -> Endpointer:
    ep = Endpointer(vad=vad)
    ep.expect_verdicts = False  # the hangover decides (no ASR answers)
    return ep


def test_a_long_stream_hears_each_word_as_a_fresh_one_does():
    """64 real words of many speakers played one after another into one listening VAD (the robot's stream, minutes
    long): every word opens an utterance exactly when it does on a fresh stream (the same preprocessed audio).
    Silero's LSTM state drifts on a long stream (its cell state grows through silence and the model grows deaf);
    the stream now restarts in quiet. Before, 7 of these 64 were never heard on the plain stream (a real "stop"
    among them), 5 behind the gate."""
    files = [p for w in ROBOT_WORDS + ["bird", "tree"] for p in sorted((DATA / w).glob("*.wav"))]
    pre = Preprocessor()
    xs = [pre.process(played(load_audio(p)))[0] for p in files]
    for make in (SileroVAD, lambda: GatedVAD(SileroVAD())):
        ep = endpointer(make())
        heard = [starts(x, ep) for x in xs]
        assert heard == [starts(x, endpointer(make())) for x in xs], [p.name for p, n in zip(files, heard) if not n]


def test_a_stop_after_a_minute_of_silence_is_heard():
    """A robot that listened a minute to a silent room (digital silence: no gate, as in a loud room, and behind the
    gate) still hears each real "stop" (before: 2 of 8 missed after 30 s without the gate)."""
    for make in (SileroVAD, lambda: GatedVAD(SileroVAD())):
        for name, x in clips("stop"):
            assert starts(Preprocessor().process(played(x, lead_s=60.0))[0], endpointer(make())) == 1, name
