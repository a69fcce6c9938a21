"""VAD + ASR on real crowd-sourced speech (Speech Commands subset, 8 speakers per word)."""
import numpy as np
import pytest

from vta_runtime.hearing import load_audio

from .conftest import DATA, ROBOT_WORDS, clips, utterances, words_of


def heard(endpointer, transcriber, x) -> list[str]:
    out = []
    for e in utterances(endpointer, x):
        r = transcriber.transcribe(e.audio)
        if r.is_speech:
            out += words_of(r.text)
    return out


def mix_snr(x: np.ndarray, noise: np.ndarray, snr_db: float, seed: int) -> np.ndarray:
    """Mix noise into x at snr_db (speech power measured over the loud part of x)."""
    rng = np.random.default_rng(seed)
    start = rng.integers(0, noise.size - x.size)
    n = noise[start:start + x.size]
    loud = x[np.abs(x) > 0.1 * np.abs(x).max()]
    ps, pn = np.mean(loud ** 2), np.mean(n ** 2) + 1e-12
    return (x + n * np.sqrt(ps / (pn * 10 ** (snr_db / 10)))).astype(np.float32)


def test_robot_words_clean_several_speakers(endpointer, transcriber):
    hits, total, speakers = 0, 0, set()
    for w in ROBOT_WORDS:
        for spk, x in clips(w):
            speakers.add(spk)
            total += 1
            hits += w in heard(endpointer, transcriber, x)
    assert len(speakers) >= 10  # 14 distinct speakers in the subset
    # benchmarks/asr.py measured 45/48 (94%) with tiny.en, short window, bias prompt (30 s window: 100%).
    assert hits / total >= 0.8, f"{hits}/{total}"


@pytest.mark.parametrize("noise", ["doing_the_dishes_10s.wav", "running_tap_10s.wav"])
def test_robot_words_in_background_noise_10db(endpointer, transcriber, noise):
    n = load_audio(DATA / noise)
    hits = total = 0
    for k, w in enumerate(ROBOT_WORDS):
        for j, (_, x) in enumerate(clips(w)):
            total += 1
            hits += w in heard(endpointer, transcriber, mix_snr(x, n, 10.0, seed=k * 100 + j))
    # benchmarks/asr.py measured dishes 62%, tap 85% (its own noise offsets); tiny.en degrades in clatter.
    assert hits / total >= 0.6, f"{hits}/{total}"


def test_out_of_vocabulary_words_give_no_robot_words(endpointer, transcriber, spotter):
    robot_hits, stops = [], 0
    for w in ("bird", "tree"):
        for _, x in clips(w):
            ws = heard(endpointer, transcriber, x)
            robot_hits += [v for v in ws if v in ROBOT_WORDS]
            stops += spotter.check_audio(x)
    assert len(robot_hits) <= 1, robot_hits  # no robot word expected; allow one near-miss
    assert stops == 0
