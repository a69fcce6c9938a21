"""Speech benchmark: synthesized robot commands and out-of-domain speech, end to end through `vta eval`.

Generates (espeak-ng, several voices and speeds) into OUT/robot and OUT/ood, each with labels.json in the
speech-to-intent format, then runs file -> VAD -> biased ASR -> parse on them clean and with real kitchen
noise mixed in at each SNR (seeded offsets). Prints the per-SNR tables and one SUMMARY line.

Run: .venv/bin/python benchmarks/speech_eval.py [--out out/speech_eval] [--snr clean,24,18,12] [--quick]
     [--no-generate] [--beam-size N] [--no-rescore] [--pad-s S] [--prompt TEXT]
     .venv/bin/python benchmarks/speech_eval.py --calibrate [--snr ...]   (sweeps the rescore margins)
ASR settings go through EvalSettings.asr (hearing.AsrSettings), as the ASR actor would use them: --beam-size > 1
also hands the parser the n-best alternatives.
Targets (issue 4): synthesized robot commands end to end >= 95% command acceptance;
out-of-domain speech acted on (false acceptance) <= 1%.
`--make-test-set DIR` writes the tiny set the `vta eval` integration test uses (tests/data/eval).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from importlib import resources
from pathlib import Path

import numpy as np

from vta_runtime.evaluation import EvalSettings, evaluate_audio, load_cases, plot_report, print_table
from vta_runtime.hearing import SAMPLE_RATE, AsrSettings, Speaker
from vta_runtime.hearing.commands import synthesize_command

ROOT = Path(__file__).resolve().parents[1]
DATA = resources.files("vta_runtime.understanding") / "data"
NOISE = ROOT / "tests" / "data" / "speech_commands" / "doing_the_dishes_10s.wav"
# (espeak-ng voice, words per minute): US and British, male and female variants, slow to fast
VOICES = [("en-us", 160), ("en", 140), ("en-us+f3", 180), ("en-us+m3", 200), ("en-gb-x-rp", 170)]
# Robot commands as people say them (the labelled text set minus its deliberate misspellings, which are ASR
# errors, not things to say): every intent, numbers with units, colors, synonyms, fillers, multi-step plans.
ROBOT_TEXTS = [
    "go to the kitchen", "head over to the living room", "walk to the bedroom", "could you go to the bathroom please",
    "navigate to the hallway", "take me to the charging station", "go to the couch", "walk to the desk",
    "come here", "move forward two meters", "move back 50 centimeters", "step left half a meter",
    "move right one meter", "back up", "turn left", "turn right", "turn around", "turn left 45 degrees",
    "rotate right ninety degrees", "pick up the red cup", "pick up the blue cup", "pick up the glass",
    "grab the water bottle", "pick up the keys", "put the glass on the desk", "put the keys on the bed",
    "give it to me", "bring me the red cup", "bring me a glass of water", "fetch the blue book",
    "bring me my keys", "find the red cup", "where is the blue book", "look for my keys", "look at me",
    "follow me", "wave", "nod your head", "take a bow", "say good morning", "stop", "halt", "pause",
    "resume", "go home", "what are you doing", "go to the kitchen and then wave",
    "move forward two meters then turn left",
]
OOD_COUNT = 60  # the first N of the out-of-domain text set (chit-chat, orders, negations, mentions of rooms)
# Calibration (--calibrate) uses none of the benchmark's voices, sentences or seed: the rest of the labelled text
# set (less its deliberate misspellings), the rest of the out-of-domain set, two other voices.
CALIB_VOICES = [("en-us+m1", 170), ("en-us+f2", 150)]
CALIB_SEED = 1
_MISSPELT = re.compile(r"\b(kitchin|rum|bat room|goto|ofice|bedrom|forwad|lift|rite|cop|pik|blew|brink|fore ward|"
                       r"hall way|bed room|too|to meters)\b")
TEST_SET = [  # tests/data/eval: (file stem, text, voice, rate, intent, slots)
    ("go_to_the_bedroom", "go to the bedroom", "en-us", 160, "navigate", {"location": "bedroom"}),
    ("turn_right", "turn right", "en", 150, "turn", {"direction": "right", "angle_deg": 90.0}),
    ("bring_me_the_red_cup", "bring me the red cup", "en-us", 150, "bring",
     {"object": "cup", "color": "red", "recipient": "user"}),
    ("move_back_one_meter", "move back one meter", "en-us", 150, "move", {"direction": "backward", "distance_m": 1.0}),
    ("tell_me_a_story", "tell me a story", "en-us", 160, None, {}),
]


def _labels_by_text() -> dict[str, dict]:
    return {c["text"]: c for c in load_cases(DATA / "robot_text_cases.json")}


def _write(path: Path, pcm: np.ndarray) -> None:
    import soundfile as sf

    sf.write(path, pcm, SAMPLE_RATE, subtype="PCM_16")


def generate(out: Path, voices=VOICES, ood_count: int = OOD_COUNT, seed: int = 0, texts=None,
             ood_texts=None) -> tuple[Path, Path]:
    """Write OUT/robot and OUT/ood (WAV + labels.json). Leading/trailing silence varies (seeded)."""
    rng = np.random.default_rng(seed)
    by_text = _labels_by_text()
    robot, ood = out / "robot", out / "ood"
    for d in (robot, ood):
        d.mkdir(parents=True, exist_ok=True)
    labels: dict[str, dict] = {}
    for k, text in enumerate(texts or ROBOT_TEXTS):
        lab = by_text[text]
        for voice, rate in voices:
            name = f"r{k:02d}_{voice.replace('+', '_')}_{rate}.wav"
            pcm, _, _ = synthesize_command(text, Speaker(voice, rate), lead_s=float(rng.uniform(0.4, 0.8)),
                                           tail_s=float(rng.uniform(0.5, 0.8)))
            _write(robot / name, pcm)
            labels[name] = {"intent": lab["intent"], "slots": lab.get("slots", {}), "text": text}
    (robot / "labels.json").write_text(json.dumps(labels, indent=1))
    olabels: dict[str, dict] = {}
    texts = ood_texts or [c["text"] for c in load_cases(DATA / "ood_text_cases.json")][:ood_count]
    for k, text in enumerate(texts):
        # two voices each, rotating through the list
        for voice, rate in (voices[k % len(voices)], voices[(k + (2 if len(voices) > 2 else 1)) % len(voices)]):
            name = f"o{k:02d}_{voice.replace('+', '_')}_{rate}.wav"
            pcm, _, _ = synthesize_command(text, Speaker(voice, rate), lead_s=float(rng.uniform(0.4, 0.8)),
                                           tail_s=float(rng.uniform(0.5, 0.8)))
            _write(ood / name, pcm)
            olabels[name] = {"intent": None, "slots": {}, "text": text}
    (ood / "labels.json").write_text(json.dumps(olabels, indent=1))
    return robot, ood


def calibration_texts() -> tuple[list[str], list[str]]:
    """The calibration sentences: labelled robot commands and out-of-domain sentences the benchmark does not use."""
    robot = [c["text"] for c in load_cases(DATA / "robot_text_cases.json")
             if c["text"] not in ROBOT_TEXTS and not _MISSPELT.search(c["text"].lower())]
    ood = [c["text"] for c in load_cases(DATA / "ood_text_cases.json")][OOD_COUNT:]
    return robot, ood


def calibrate(out: Path, noise: str, snrs: list, model: str, asr, regenerate: bool) -> int:
    """Collect the rescored candidates on the calibration set once, then sweep the parser's rescore margins."""
    from vta_runtime.understanding import Parser, ParserSettings
    from vta_runtime.evaluation import score_case

    texts, ood_texts = calibration_texts()
    if regenerate or not (out / "robot" / "labels.json").is_file():
        generate(out, CALIB_VOICES, seed=CALIB_SEED, texts=texts, ood_texts=ood_texts)
    rows_file = out / "rows.json"
    if regenerate or not rows_file.is_file():
        rows = []
        for name in ("robot", "ood"):
            folder = out / name
            r = evaluate_audio(EvalSettings(audio_dir=str(folder), labels=str(folder / "labels.json"), noise=noise,
                                            snrs=snrs, seed=CALIB_SEED, model=model, out=str(folder), asr=asr))
            rows += r["results"]
        rows_file.write_text(json.dumps(rows))
    rows = json.loads(rows_file.read_text())
    labels = {}
    for name in ("robot", "ood"):
        labels.update(json.loads((out / name / "labels.json").read_text()))
    print(f"\ncalibration set: {sum(not r['ood'] for r in rows)} command and {sum(r['ood'] for r in rows)} "
          f"out-of-domain file-conditions, voices {CALIB_VOICES}, seed {CALIB_SEED}")
    print(f"{'confirm':>8} {'act':>5} {'replace':>8} {'short':>6} {'act gap':>8} | {'accepted':>8} {'acted':>6} | "
          f"{'OOD acted':>9} "
          f"{'OOD confirmed':>13}")
    sweep = [None] + [dict(rescore_confirm_margin=conf, rescore_act_margin=act, rescore_act_gap=0.5,
                           rescore_replace_margin=rep, rescore_short_penalty=short)
                      for conf in (-3.0, -2.5, -2.0) for act in (0.0, 0.5) for rep in (-3.0, -2.0, -1.0)
                      for short in (0.0, 1.0)]
    for cfg in sweep:
        # None: the same transcripts without their rescored sentences
        p = Parser("home_robot", ParserSettings(**cfg) if cfg else None)
        ok = acted = fa = fc = n_cmd = n_ood = 0
        for r in rows:
            got = p.parse(r["transcript"], asr_confidence=r["asr_confidence"], alternatives=r["alternatives"],
                          rescored=r["rescored"] if cfg else None) if r["transcript"] else None
            j = got.to_json() if got else {"outcome": "reject", "intent": None, "slots": {}}
            if r["ood"]:
                n_ood += 1
                fa += j["outcome"] == "act"
                fc += j["outcome"] == "confirm"
            else:
                n_cmd += 1
                good, _ = score_case(j, labels[r["file"]])
                ok += good
                acted += good and j["outcome"] == "act"
        label = f"{'no rescoring':>40}" if cfg is None else (
            f"{cfg['rescore_confirm_margin']:>8.1f} {cfg['rescore_act_margin']:>5.1f} "
            f"{cfg['rescore_replace_margin']:>8.1f} {cfg['rescore_short_penalty']:>6.1f} "
            f"{cfg['rescore_act_gap']:>8.1f}")
        print(f"{label} | {ok / n_cmd:>8.1%} {acted / n_cmd:>6.1%} | {fa / n_ood:>9.1%} "
              f"{fc / n_ood:>13.1%}")
    return 0


def make_test_set(out: Path) -> Path:
    """The tiny committed set for tests/integration/test_eval_cli.py: 4 commands and 1 out-of-domain sentence."""
    out.mkdir(parents=True, exist_ok=True)
    labels = {}
    for stem, text, voice, rate, intent, slots in TEST_SET:
        pcm, _, _ = synthesize_command(text, Speaker(voice, rate), lead_s=0.5, tail_s=0.6)
        _write(out / f"{stem}.wav", pcm)
        labels[f"{stem}.wav"] = {"intent": intent, "slots": slots, "text": text, "voice": voice, "rate": rate}
    (out / "labels.json").write_text(json.dumps(labels, indent=1) + "\n")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/speech_eval")
    ap.add_argument("--noise", default=str(NOISE))
    ap.add_argument("--snr", default="clean,24,18,12", help="conditions: 'clean' and/or dB values")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--model", default="tiny.en")
    ap.add_argument("--quick", action="store_true", help="two voices and 20 out-of-domain sentences")
    ap.add_argument("--no-generate", action="store_true", help="reuse OUT/robot and OUT/ood")
    ap.add_argument("--make-test-set", metavar="DIR", help="only write the tiny integration-test set to DIR")
    ap.add_argument("--beam-size", type=int, default=5,
                    help="ASR beam size (the ASR actor's default, 5); > 1 also gives n-best alternatives")
    ap.add_argument("--no-rescore", action="store_true",
                    help="do not score grammar sentences against the audio (the ASR actor does by default)")
    ap.add_argument("--calibrate", action="store_true",
                    help="sweep the parser's rescore margins on the calibration set (own voices, sentences, seed)")
    ap.add_argument("--pad-s", type=float, default=None, help="ASR short-window padding in seconds")
    ap.add_argument("--prompt", default=None, help="the ASR bias prompt text (default: built from the domain)")
    a = ap.parse_args()
    if a.make_test_set:
        print(f"wrote {make_test_set(Path(a.make_test_set))}")
        return 0
    out = Path(a.out)
    if a.calibrate:
        return calibrate(out / "calibration", a.noise, [x.strip() for x in a.snr.split(",") if x.strip()], a.model,
                         AsrSettings(model=a.model, beam_size=a.beam_size), not a.no_generate)  # --no-generate: re-sweep
    voices = VOICES[:2] if a.quick else VOICES
    if a.no_generate:
        robot, ood = out / "robot", out / "ood"
    else:
        robot, ood = generate(out, voices, 20 if a.quick else OOD_COUNT, a.seed)
    snrs = [s.strip() for s in a.snr.split(",") if s.strip()]
    try:
        asr = AsrSettings(model=a.model, beam_size=a.beam_size,
                          **({"pad_s": a.pad_s} if a.pad_s is not None else {}))
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    reports = {}
    for name, folder in (("robot", robot), ("ood", ood)):
        print(f"\n== {name}: {folder}", flush=True)
        r = evaluate_audio(EvalSettings(audio_dir=str(folder), labels=str(folder / "labels.json"), noise=a.noise,
                                        snrs=snrs, seed=a.seed, model=a.model, out=str(out / name),
                                        asr=asr, prompt=a.prompt, rescore=not a.no_rescore))
        (out / name).mkdir(parents=True, exist_ok=True)
        (out / name / "eval.json").write_text(json.dumps(r, indent=1))
        plot_report(r, out / name / "eval.png")
        print_table(r)
        reports[name] = r
    acc = reports["robot"]["overall"]["acceptance"]
    fa = reports["ood"]["overall"]["false_acceptance"]
    asked = reports["ood"]["overall"]["ood_confirm_rate"]
    acted = reports["robot"]["overall"]["acted"]
    per = ", ".join(f"{'clean' if x['snr'] == 'clean' else str(x['snr']) + ' dB'} {x['acceptance']:.1%}"
                    for x in reports["robot"]["per_snr"])
    lat = reports["robot"]["latency_ms"]
    ok = acc >= 0.95 and fa <= 0.01
    print(f"\nSUMMARY speech robot commands {acc:.1%} (>=95%; {per}) over {reports['robot']['overall']['commands']} "
          f"file-conditions, {len(voices)} voices | OOD speech acted on {fa:.1%} (<=1%) over "
          f"{reports['ood']['overall']['out_of_domain']}, asked 'did you mean' {asked:.1%} | "
          f"acted at once on {acted:.1%} of commands | latency p50 {lat['p50']:.0f} ms p95 {lat['p95']:.0f} ms | "
          f"beam {asr.beam_size}, {'no rescoring' if a.no_rescore else 'grammar rescoring'} | "
          f"{'PASS' if ok else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
