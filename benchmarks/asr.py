"""ASR benchmark: per-utterance ms (30 s window vs short window), real-time factor, bias gain, stop spotting.

Run: .venv/bin/python benchmarks/asr.py   (prints numbers and a one-line summary; not a test)
"""
from __future__ import annotations

import argparse
import functools
import re
import time
from pathlib import Path

import numpy as np

from vta_runtime.hearing import (AsrSettings, Endpointer, Speaker, StopSpotter, Transcriber, load_audio)
from vta_runtime.hearing.commands import DEMO_COMMANDS, synthesize_command
from vta_runtime.evaluation import percentile

pct = functools.partial(percentile, empty=float("nan"))  # NaN, not 0, for an empty list: nothing measured

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "speech_commands"
ROBOT_WORDS = ["stop", "go", "left", "right", "yes", "no"]
KEY = {"go_to_the_kitchen": ["kitchen"], "move_forward_two_meters": ["forward", "two"],
       "turn_left": ["turn", "left"], "pick_up_the_red_cup": ["pick", "red", "cup"],
       "bring_me_the_blue_book": ["bring", "blue", "book"], "stop": ["stop"]}
PHRASES = [t.rstrip(".!").lower() for t, _, _ in DEMO_COMMANDS.values()] + ["turn right", "put it on the table"]
NAMES = ["kitchen", "living room", "bedroom", "red cup", "blue book", "green bottle", "table", "sofa"]
VOICES = [("en-us", 160), ("en", 150), ("en-us+f3", 180), ("en-gb-x-rp", 170), ("en-us+m3", 200)]


def words(t: str) -> list[str]:
    return re.sub(r"[^a-z' ]+", " ", t.lower()).split()


def utterance(ep: Endpointer, x: np.ndarray) -> np.ndarray | None:
    ep.reset()
    ev = ep.feed(np.concatenate([np.zeros(8000, np.float32), x, np.zeros(8000, np.float32)])) + ep.flush()
    ends = [e for e in ev if e.kind == "end"]
    return max(ends, key=lambda e: e.audio.size).audio if ends else None


def mix(x, noise, snr_db, rng):
    s = rng.integers(0, noise.size - x.size)
    n = noise[s:s + x.size]
    loud = x[np.abs(x) > 0.1 * np.abs(x).max()]
    return (x + n * np.sqrt(np.mean(loud ** 2) / ((np.mean(n ** 2) + 1e-12) * 10 ** (snr_db / 10)))).astype(np.float32)




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    ep = Endpointer()
    # Synthesized command set: 6 commands x 5 voices/speeds.
    synth = []
    for v, r in VOICES:
        sp = Speaker(v, r)
        for stem, (text, _, _) in DEMO_COMMANDS.items():
            x, _, _ = synthesize_command(text, sp)
            synth.append((stem, utterance(ep, x)))
    real = [(w, utterance(ep, load_audio(p))) for w in ROBOT_WORDS for p in sorted((DATA / w).glob("*.wav"))]
    noise = {n: load_audio(DATA / f"{n}_10s.wav") for n in ("doing_the_dishes", "running_tap")}
    rng = np.random.default_rng(0)
    noisy = [(w, n, utterance(ep, mix(load_audio(p), noise[n], 10.0, rng)))
             for n in noise for w in ROBOT_WORDS for p in sorted((DATA / w).glob("*.wav"))]

    tr = Transcriber(AsrSettings(cpu_threads=args.threads)).load()
    tr.transcribe(np.zeros(16000, np.float32) + 0.01 * np.random.default_rng(1).standard_normal(16000).astype(np.float32))

    def run(items, window="short", use_prompt=True):
        out, ms, audio_s = [], [], 0.0
        for item in items:
            a = item[-1]
            if a is None:
                out.append(""); continue
            res = tr.transcribe(a, window=window, use_prompt=use_prompt)
            out.append(res.text if res.is_speech else "")
            ms.append(res.asr_ms); audio_s += a.size / 16000
        return out, ms, audio_s

    def synth_acc(texts):
        return sum(all(k in words(t) for k in KEY[s]) for (s, _), t in zip(synth, texts)) / len(synth)

    tr.set_bias(phrases=PHRASES, names=NAMES)
    print(f"bias prompt ({len(tr._prompt_ids)} tokens): {tr.prompt}")
    res = {}
    for window in ("full", "short"):
        for bias in (False, True):
            t, ms, au = run(synth, window, bias)
            res[(window, bias)] = (synth_acc(t), ms, au)
            print(f"synth commands  window={window:5s} bias={bias!s:5s}: all key words {synth_acc(t):6.1%}  "
                  f"asr ms p50 {pct(ms, 50):6.1f} p95 {pct(ms, 95):6.1f}  RTF {sum(ms) / 1000 / au:.3f}")
    tr.set_bias(prompt="Stop. Go. Turn left. Turn right. Yes. No.")
    for window in ("full", "short"):
        t, ms, au = run(real, window)
        acc = sum(w in words(x) for (w, _), x in zip(real, t)) / len(real)
        res[("real", window)] = (acc, ms)
        print(f"speech_commands clean  window={window:5s}: word heard {acc:6.1%} ({len(real)} clips)  "
              f"asr ms p50 {pct(ms, 50):6.1f} p95 {pct(ms, 95):6.1f}")
    t, ms, _ = run(noisy)
    for n in noise:
        sel = [(w, x) for (w, nn, _), x in zip(noisy, t) if nn == n]
        acc = sum(w in words(x) for w, x in sel) / len(sel)
        res[("noisy", n)] = acc
        print(f"speech_commands +{n} 10 dB SNR, short window: word heard {acc:6.1%}")

    spot = StopSpotter().load()
    stop_clips = [load_audio(p) for p in sorted((DATA / "stop").glob("*.wav"))]
    others = [load_audio(p) for w in ROBOT_WORDS[1:] + ["bird", "tree"] for p in sorted((DATA / w).glob("*.wav"))]
    others += [a for s, a in synth if s != "stop" and a is not None]
    ms = []
    hits = 0
    for x in stop_clips:
        t0 = time.perf_counter(); hits += spot.check_audio(x); ms.append((time.perf_counter() - t0) * 1000)
    false = 0
    for x in others:
        t0 = time.perf_counter(); false += spot.check_audio(x); ms.append((time.perf_counter() - t0) * 1000)
    print(f"stop spotter (audio, 1 thread): hits {hits}/{len(stop_clips)} real 'stop' clips, "
          f"false stops {false}/{len(others)} ({false / len(others):.1%}), check ms p50 {pct(ms, 50):.1f} p95 {pct(ms, 95):.1f}")

    full_ms, short_ms = res[("full", True)][1], res[("short", True)][1]
    print(f"SUMMARY asr p50 short {pct(short_ms, 50):.0f} ms vs 30s-window {pct(full_ms, 50):.0f} ms "
          f"({pct(full_ms, 50) / pct(short_ms, 50):.1f}x), RTF {sum(short_ms) / 1000 / res[('short', True)][2]:.3f}; "
          f"synth acc bias {res[('short', True)][0]:.0%} vs none {res[('short', False)][0]:.0%}; "
          f"real words clean {res[('real', 'short')][0]:.0%} (30s window {res[('real', 'full')][0]:.0%}), "
          f"10dB {min(res[('noisy', n)] for n in noise):.0%}+; false stops {false}/{len(others)}, stop hits {hits}/{len(stop_clips)}")


if __name__ == "__main__":
    main()
