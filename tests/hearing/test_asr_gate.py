"""The ASR's non-speech gate (Transcriber._heard_speech) answers as Silero over the whole clip does."""
import numpy as np

from .conftest import clips


def test_the_gate_decides_as_the_whole_clip_does(transcriber):
    g = transcriber.settings.vad_gate_s
    rng = np.random.default_rng(0)
    xs = [x for w in ("stop", "go", "bird", "house") for _, x in clips(w)[:3]]
    xs += [np.concatenate([np.zeros(16000, np.float32), x]) for x in xs[:4]]  # speech after the first 0.8 s
    xs += [(0.05 * rng.standard_normal(32000)).astype(np.float32), np.zeros(40000, np.float32)]  # hiss, silence
    got = [transcriber._heard_speech(x) for x in xs]
    assert got == [transcriber._vad.speech_seconds(x) >= g for x in xs]
    assert any(got) and not all(got)
