"""`vta eval`: labelled audio files -> VAD -> biased ASR -> parse -> dialog, scored by command acceptance.

Labels use the format of public speech-to-intent benchmarks: `{"file.wav": {"intent": "...", "slots": {...}}}`.
`"intent": null` marks an out-of-domain recording: it passes unless the robot would act on it (false acceptance).
A labelled command passes when it is accepted (act/confirm) with the labelled intent and exactly the labelled slots.

Each file is heard as the live pipeline hears a microphone: 32 ms chunks through the preprocessor and the
endpointer, which asks at every pause what the words so far mean (the speculative transcript, judged by the
grammar: understanding.TurnEnd) and holds a started command open; every utterance it ends is transcribed (the
speculative result reused when nothing followed, as the ASR actor does) and goes through the same dialog the
intent actor runs (understanding.DialogManager): what the robot would do is what is scored. A failure is put down
to one of: cut off (the utterance that decided missed speech the file holds), misheard (no transcript, n-best or
rescored sentence holds every labelled value) or misunderstood (the words were there; the parse or dialog erred).
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["EvalError", "EvalSettings", "load_labels", "parse_snrs", "evaluate_audio", "run_eval", "plot_report",
           "bias_for", "utterance_audio", "is_benchmark_domain", "CLEAN", "LOSSES"]

CLEAN = "clean"
_CHUNK = 512  # the mic actor publishes 32 ms chunks
DEFAULT_SNRS = (6.0, 9.0, 12.0, 15.0, 18.0, 21.0, 24.0)


class EvalError(ValueError):
    """Bad evaluation input: missing folder/file, malformed labels, bad SNR list."""


@dataclass
class EvalSettings:
    """One `vta eval` run.

    domain: domain name or YAML file. audio_dir: folder of the labelled files. labels: the labels JSON.
    noise: a noise recording mixed into every file (None: clean audio only).
    snrs: conditions: floats (dB) and/or "clean"; with noise and no SNRs given, 6..24 dB in 3 dB steps.
    seed: seeds the noise offsets (same seed, same mixtures). out: folder for eval.json and eval.png.
    model: ASR model ("tiny.en", "base" or a CTranslate2 folder). limit: only the first N labelled files.
    bias: give the ASR the domain's example phrases and the world's names, as the ASR actor does.
    progress: show a tqdm progress bar on stderr.
    asr: the ASR settings (hearing.AsrSettings; None: the ASR actor's, with `model`: beam 5). beam_size > 1 also
        hands the parser the n-best alternatives, as the ASR actor does.
    prompt: the bias prompt text itself (None: built from `bias_for`); "" for no prompt.
    rescore: score grammar sentences near a transcript that is no exact command against the audio, as the ASR
        actor does (understanding.GrammarCandidates + hearing.Transcriber rescore).
    parser_settings: understanding.ParserSettings for the parser (None: the domain's).
    verdicts: the endpointer holds a started command open and ends a whole one sooner, by the grammar's verdict
        on each pause's speculative transcript, as the VAD and ASR actors do (False: the hangover alone).
    endpointer: hearing.EndpointerSettings fields to change (the VAD actor's settings), e.g. {"hold_ms": 1200}.
    greedy_first: a greedy decode first, kept for a command heard exactly (understanding.TurnEnd.assess), the beam
        for the rest, as the ASR actor does (None: the ASR actor's default).
    """

    domain: str = "home_robot"
    audio_dir: str = ""
    labels: str = ""
    noise: str | None = None
    snrs: list = field(default_factory=list)
    seed: int = 0
    out: str = "out/eval"
    model: str = "tiny.en"
    limit: int | None = None
    bias: bool = True
    progress: bool = True
    asr: object | None = None  # hearing.AsrSettings (typed loosely: no hearing import before it is needed)
    prompt: str | None = None
    rescore: bool = True
    parser_settings: object | None = None
    verdicts: bool = True
    endpointer: dict | None = None
    greedy_first: bool | None = None


def parse_snrs(text, noise: str | None) -> list:
    """ "6,9,12" -> [6.0, 9.0, 12.0]; "clean" allowed; empty -> the default sweep with noise, [clean] without."""
    if isinstance(text, (list, tuple)):
        items = [str(x) for x in text]
    else:
        items = [s.strip() for s in str(text or "").split(",") if s.strip()]
    if not items:
        return list(DEFAULT_SNRS) if noise else [CLEAN]
    out = []
    for s in items:
        if s.lower() == CLEAN:
            out.append(CLEAN)
            continue
        try:
            v = float(s)
        except ValueError:
            raise EvalError(f"--snr: {s!r} is not a number (give dB values like 6,9,12 or 'clean')") from None
        if not math.isfinite(v) or not -20.0 <= v <= 80.0:
            raise EvalError(f"--snr: {s} dB is out of range (-20..80)")
        out.append(v)
    if any(c != CLEAN for c in out) and not noise:
        raise EvalError("--snr needs --noise WAV (the noise to mix in)")
    return out


def load_labels(path: str | Path) -> dict[str, dict]:
    """The labels file: {"file.wav": {"intent": str|null, "slots": {...}}}. Raises EvalError naming the problem."""
    p = Path(path)
    if not p.is_file():
        raise EvalError(f"labels file not found: {p}")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise EvalError(f"{p}: not valid JSON: {e}") from None
    if not isinstance(data, dict) or not data:
        raise EvalError(f"{p}: labels must be a non-empty object {{\"file.wav\": {{\"intent\": ..., \"slots\": ...}}}}")
    for name, lab in data.items():
        if not isinstance(lab, dict):
            raise EvalError(f"{p}: label of {name!r} must be an object with 'intent' and 'slots'")
        if "intent" not in lab or not (lab["intent"] is None or isinstance(lab["intent"], str)):
            raise EvalError(f"{p}: label of {name!r} needs 'intent' (a string, or null for out-of-domain)")
        if not isinstance(lab.get("slots") or {}, dict):
            raise EvalError(f"{p}: slots of {name!r} must be an object")
    return data


def bias_for(parser) -> str:
    """The ASR bias prompt of a domain and world: the same the ASR actor uses (understanding.bias)."""
    from vta_runtime.understanding.bias import bias_prompt

    return bias_prompt(parser)


def _is_ood(label: dict) -> bool:
    return label.get("intent") in (None, "", "null")


@dataclass
class _Heard:
    """What the pipeline made of one file."""

    utterances: list = field(default_factory=list)  # (t_start, t_end, AsrResult | None) per ended utterance
    probabilities: list = field(default_factory=list)  # Silero's per-frame speech probability
    vad_ms: float = 0.0
    pause_decodes: int = 0  # speculative transcripts decoded at pauses
    held: int = 0  # pauses held open as the start of a command


def _hear(endpointer, pre, x: np.ndarray, transcribe, judge) -> _Heard:
    """The mic, VAD and ASR actors on one recording: 32 ms chunks, preprocessed, endpointed with a verdict at every
    pause (transcribe(audio, judge) -> (AsrResult, judge's verdict on its text), judge(text) -> (verdict, wait_ms),
    or None: no verdicts), one result
    per utterance.
    The ASR time counted per utterance is its final transcription (the pause's, when it became the final)."""
    endpointer.reset()
    endpointer.keep_probabilities = True
    endpointer.expect_verdicts = judge is not None
    if pre is not None:
        pre.reset()
    out = _Heard()
    spec = None  # (t_end, AsrResult, verdict) of the last pause
    events: list = []
    vad_s = 0.0
    verdict_s = [0.0]  # endpointer time spent on verdicts (part of the VAD's)

    def step(evs: list) -> list:
        nonlocal spec
        done = []
        queue = list(evs)
        while queue:
            e = queue.pop(0)
            if e.kind == "pause" and judge is not None:
                r, (v, wait) = transcribe(e.audio, judge)
                out.pause_decodes += 1
                spec = (e.t_end, r, v)
                out.held += v == "open"
                t0 = time.perf_counter()
                queue += endpointer.verdict(e.t_end, v, wait)
                verdict_s[0] += time.perf_counter() - t0
            elif e.kind == "wait":
                queue += endpointer.give_up()
            elif e.kind == "end":
                done.append(e)
        return done

    for i in range(0, x.size, _CHUNK):
        c = x[i:i + _CHUNK]
        t0 = time.perf_counter()
        if pre is not None:
            c, _info = pre.process(c)
        evs = endpointer.feed(c)
        vad_s += time.perf_counter() - t0
        events += step(evs)
    t0 = time.perf_counter()
    evs = endpointer.flush()
    vad_s += time.perf_counter() - t0
    events += step(evs)
    for e in events:
        if spec is not None and abs(spec[0] - e.t_end) < 1e-6 and spec[2] != "open":
            r, spec = spec[1], None  # the speculative result is the final (the ASR actor reuses it too)
        else:
            r, _ = transcribe(e.audio, None)
        out.utterances.append((e.t_start, e.t_end, r))
    out.probabilities = list(endpointer.probabilities)
    endpointer.keep_probabilities = False
    out.vad_ms = (vad_s + verdict_s[0]) * 1000.0
    return out


def utterance_audio(x: np.ndarray) -> np.ndarray | None:
    """The audio the VAD actor would hand the ASR for a recording's first utterance (None: no speech)."""
    from vta_runtime.hearing import Endpointer, Preprocessor

    ends = _hear(Endpointer(), Preprocessor(), np.asarray(x, np.float32), lambda a, _j: (a, None), None).utterances
    return ends[0][2] if ends else None


def _missed_speech(heard: _Heard, span: tuple[float, float] | None, threshold: float = 0.5,
                   min_s: float = 0.15) -> float:
    """Seconds of speech (Silero >= threshold) outside the decisive utterance's span (all of it: no span)."""
    frame_s = _CHUNK / 16000.0
    p = np.asarray(heard.probabilities, np.float32)
    t = (np.arange(p.size) + 0.5) * frame_s
    inside = np.zeros(p.size, bool) if span is None else (t >= span[0]) & (t <= span[1] + frame_s)
    missed = float(np.count_nonzero((p >= threshold) & ~inside)) * frame_s
    return missed if missed >= min_s else 0.0


def _holds_values(parser, label: dict, texts: list[str]) -> bool:
    """Whether one of the texts holds every labelled slot value in a form the grammar knows it by."""
    it = parser.domain.intents.get(label.get("intent") or "")
    if it is None:
        return False
    wanted = []
    for name, v in (label.get("slots") or {}).items():
        spec = it.slots.get(name)
        if spec is None or v in (None, ""):
            continue
        want = " ".join(str(v).split())
        table = parser.vocab.by_type.get(spec.type) or {}
        keys = {k for k, e in table.items() if e.value == want} or {" ".join(parser._phrase_words(want))}
        wanted.append(keys)
    # each value in words of its own: "medium roast" heard holds the roast, not also a size "medium"
    wanted.sort(key=lambda keys: -max((len(k.split()) for k in keys), default=0))
    for text in texts:
        if not isinstance(text, str) or not text.strip():
            continue
        heard = parser._phrase_words(text)
        free = [True] * len(heard)

        def take(keys) -> bool:
            for k in sorted(keys, key=lambda k: -len(k.split())):
                kw = k.split()
                for i in range(len(heard) - len(kw) + 1):
                    if heard[i:i + len(kw)] == kw and all(free[i:i + len(kw)]):
                        free[i:i + len(kw)] = [False] * len(kw)
                        return True
            return False

        if all(take(keys) for keys in wanted):
            return True
    return False


def _loss(parser, label: dict, heard: _Heard, decisive: int | None, ok: bool) -> str:
    """Where a failed file was lost: "cut off", "misheard" or "misunderstood" ("" when it passed)."""
    if ok:
        return ""
    if _is_ood(label):
        return "misunderstood"
    span = heard.utterances[decisive][:2] if decisive is not None else None
    if _missed_speech(heard, span) > 0.0:
        return "cut off"
    r = heard.utterances[decisive][2] if decisive is not None else None
    texts = [r.text, *r.alternatives, *r.rescored] if r is not None and r.is_speech else []
    return "misunderstood" if _holds_values(parser, label, texts) else "misheard"


LOSSES = ("cut off", "misheard", "misunderstood")


def evaluate_audio(s: EvalSettings) -> dict:
    """Run the evaluation; returns the report (see `run_eval` for what is in it). Raises EvalError on bad input."""
    from vta_runtime.hearing import AsrSettings, Endpointer, Preprocessor, Transcriber, load_audio
    from vta_runtime.hearing.endpointer import EndpointerSettings
    from vta_runtime.understanding import Parser, load_domain
    from vta_runtime.evaluation.scoring import mix_at_snr, percentile, score_case

    audio_dir = Path(s.audio_dir)
    if not audio_dir.is_dir():
        raise EvalError(f"audio folder not found: {audio_dir}")
    labels = load_labels(s.labels)
    names = list(labels)
    missing = [n for n in names if not (audio_dir / n).is_file()]
    if missing:
        raise EvalError(f"{len(missing)} labelled file(s) not in {audio_dir}: {', '.join(missing[:5])}")
    if s.limit is not None:
        if s.limit < 1:
            raise EvalError("--limit must be at least 1")
        names = names[:s.limit]
    conditions = parse_snrs(s.snrs, s.noise)
    noise = load_audio(s.noise) if s.noise else None
    if noise is not None and float(np.mean(noise ** 2)) <= 0.0:
        raise EvalError(f"noise file is silent: {s.noise}")

    from vta_runtime.understanding import DialogManager
    from vta_runtime.understanding.candidates import GrammarCandidates
    from vta_runtime.understanding.turn_end import OPEN, TurnEnd

    from vta_runtime.actors.asr import AsrActorSettings

    actor = AsrActorSettings()
    parser = Parser(load_domain(s.domain), s.parser_settings)
    grammar = GrammarCandidates(parser) if s.rescore else None
    greedy_first = actor.greedy_first if s.greedy_first is None else bool(s.greedy_first)
    turn_end = TurnEnd(parser) if s.verdicts or greedy_first else None
    judge = turn_end.wait_ms if s.verdicts else None
    if s.asr is not None and not isinstance(s.asr, AsrSettings):
        raise EvalError(f"asr must be a hearing.AsrSettings, got {type(s.asr).__name__}")
    if s.asr is None:
        # the ASR actor's own decoding (beam 5 and its n-best): what is measured is what the robot hears
        asr = AsrSettings(model=s.model, beam_size=actor.beam_size, cpu_threads=actor.cpu_threads)
    else:
        asr = s.asr
    tr = Transcriber(asr).load()
    if not s.bias:
        prompt = tr.set_bias(prompt="")
    elif s.prompt is not None:
        prompt = tr.set_bias(prompt=str(s.prompt))
    else:
        prompt = tr.set_bias(prompt=bias_for(parser))
    ep = Endpointer(EndpointerSettings(**{**(s.endpointer or {}), "verdicts": s.verdicts}))
    pre = Preprocessor()
    audio = {n: load_audio(audio_dir / n) for n in names}
    rng = np.random.default_rng(s.seed)

    def transcribe(pcm, judge=None):
        """As the ASR actor does: a pause's words (judge given) or a final's judged before rescoring; the start of a
        command not rescored; greedy kept for a command heard exactly."""
        verdict = ["unknown", None]
        assessed = {}

        def assess(text):
            if text not in assessed:
                assessed[text] = turn_end.assess(text)
            return assessed[text]

        def on_text(res):
            if res.is_speech and judge is not None:
                verdict[:] = assess(res.text)[:2]

        def rescore(hyps):
            return [] if verdict[0] == OPEN else grammar.for_rescoring(hyps)

        def keep_greedy(res):
            return assess(res.text)[2]  # a command heard exactly, as the ASR actor keeps

        r = tr.transcribe(pcm, rescore=rescore if grammar else None, on_text=on_text if turn_end is not None else None,
                          keep_greedy=keep_greedy if greedy_first else None)
        return r, tuple(verdict)

    from tqdm import tqdm

    rows = []
    bar = tqdm(total=len(names) * len(conditions), desc="vta eval", unit="file", file=sys.stderr,
               disable=not s.progress, dynamic_ncols=True)
    for cond in conditions:
        for n in names:
            x = audio[n] if cond == CLEAN else mix_at_snr(audio[n], noise, float(cond), rng)
            heard = _hear(ep, pre, x, transcribe, judge)
            # the dialog the intent actor runs, fresh per file: every utterance in turn, as the robot hears them
            dm = DialogManager(parser)
            turns, parse_ms, decisive = [], 0.0, None
            for k, (_t0, _t1, r) in enumerate(heard.utterances):
                if not r.is_speech:
                    continue
                t0 = time.perf_counter()
                turn = dm.on_utterance(r.text, float(k), asr_confidence=r.confidence,
                                       alternatives=list(r.alternatives),
                                       rescored=list(zip(r.rescored, r.rescored_margins)))
                parse_ms += (time.perf_counter() - t0) * 1000.0
                turns.append((k, turn))
            # what the robot did or proposed: the first turn that executes, stops or asks "did you mean"; else the
            # last. A stop the parse would ask about ("Start": "Did you mean: stop?") is a stop: the dialog stops
            for k, turn in turns:
                if turn.parse is not None and (turn.action in ("execute", "stop") or
                                               (turn.action == "ask" and turn.parse.outcome == "confirm")):
                    decisive = k
                    break
            else:
                decisive = turns[-1][0] if turns else None
            turn = next((t for k, t in turns if k == decisive), None)
            p = turn.parse if turn is not None else None
            r = heard.utterances[decisive][2] if decisive is not None else None
            got = p.to_json() if p else {"outcome": "reject", "intent": None, "slots": {}, "plan": [],
                                         "confidence": 0.0, "reply": "no speech heard"}
            if turn is not None and turn.action == "stop":
                got = dict(got, outcome="act", intent="stop", plan=list(turn.plan))  # what the robot did
            if _is_ood(labels[n]) and any(t.action in ("execute", "stop") for _k, t in turns):
                got = dict(got, outcome="act")  # any utterance the robot acted on is a false acceptance
            ok, why = score_case(got, labels[n])
            loss = _loss(parser, labels[n], heard, decisive, ok)
            asr_ms = r.asr_ms if r is not None else 0.0
            rescore_ms = r.rescore_ms if r is not None else 0.0
            text = r.text if r is not None and r.is_speech else ""
            rows.append({"file": n, "snr": cond, "ood": _is_ood(labels[n]), "passed": ok, "why": why, "loss": loss,
                         "want": {"intent": labels[n].get("intent"), "slots": labels[n].get("slots") or {}},
                         "transcript": text, "alternatives": list(r.alternatives) if text else [],
                         "asr_confidence": round(r.confidence, 4) if text else 0.0,
                         "rescored": [[c, mg] for c, mg in zip(r.rescored, r.rescored_margins)] if text else [],
                         "heard_as": p.text if p else "", "utterances": len(heard.utterances),
                         "transcripts": [u[2].text for u in heard.utterances],
                         "spans": [[round(u[0], 3), round(u[1], 3)] for u in heard.utterances],
                         "missed_speech_s": round(_missed_speech(
                             heard, heard.utterances[decisive][:2] if decisive is not None else None), 3),
                         "held_pauses": heard.held, "pause_decodes": heard.pause_decodes,
                         "greedy": bool(r is not None and r.greedy),
                         "outcome": got["outcome"], "intent": got["intent"], "slots": got["slots"],
                         "latency_ms": {"vad": round(heard.vad_ms, 2), "asr": round(asr_ms, 2),
                                        "parse": round(parse_ms, 3), "rescore": round(rescore_ms, 2),
                                        "total": round(heard.vad_ms + asr_ms + parse_ms, 2)}})
            bar.update(1)
            if s.progress:
                done = [r for r in rows if not r["ood"]]
                if done:
                    bar.set_postfix(acceptance=f"{sum(r['passed'] for r in done) / len(done):.0%}")
    bar.close()

    def summary(rs: list[dict]) -> dict:
        cmd = [r for r in rs if not r["ood"]]
        ood = [r for r in rs if r["ood"]]
        fa = sum(not r["passed"] for r in ood)
        asked = sum(r["outcome"] == "confirm" for r in ood)  # "did you mean ...?" to speech that was no command
        return {"commands": len(cmd), "accepted": sum(r["passed"] for r in cmd),
                "lost": {k: sum(r["loss"] == k for r in cmd) for k in LOSSES},
                "acceptance": sum(r["passed"] for r in cmd) / len(cmd) if cmd else None,
                "acted": sum(r["passed"] and r["outcome"] == "act" for r in cmd) / len(cmd) if cmd else None,
                "out_of_domain": len(ood), "false_accepts": fa, "false_acceptance": fa / len(ood) if ood else None,
                "ood_confirmed": asked, "ood_confirm_rate": asked / len(ood) if ood else None}

    per_snr = [{"snr": c, **summary([r for r in rows if r["snr"] == c])} for c in conditions]
    tot = [r["latency_ms"]["total"] for r in rows]
    latency = {"p50": percentile(tot, 50), "p95": percentile(tot, 95), "max": max(tot, default=0.0)}
    for stage in ("vad", "asr", "parse"):
        v = [r["latency_ms"][stage] for r in rows]
        latency[stage] = {"p50": percentile(v, 50), "p95": percentile(v, 95)}
    # rescoring (inside the ASR time) runs only on transcripts that are no exact command: its cost there
    v = [r["latency_ms"]["rescore"] for r in rows if r["latency_ms"]["rescore"] > 0]
    latency["rescore"] = {"utterances": len(v), "p50": percentile(v, 50), "p95": percentile(v, 95)}
    return {"domain": parser.domain.path, "audio_dir": str(audio_dir), "labels": str(s.labels), "noise": s.noise,
            "seed": s.seed, "model": tr.settings.model, "asr_prompt": prompt, "files": len(names),
            "asr_settings": {f: getattr(tr.settings, f) for f in tr.settings.__struct_fields__},
            "benchmark": is_benchmark_domain(parser.domain),
            "overall": summary(rows), "per_snr": per_snr, "latency_ms": latency,
            "failures": [r for r in rows if not r["passed"]], "results": rows}


def _cond_label(c) -> str:
    return CLEAN if c == CLEAN else f"{c:g} dB"


# Published command acceptance of the speech-to-intent engines on the Picovoice benchmark (its full set, noise
# added; github.com/Picovoice/speech-to-intent-benchmark, as ../shared/data/picovoice_dev/PROVENANCE.md quotes it):
# Rhino's kitchen-noise row per SNR, and each engine's mean over cafe and kitchen noise at 6..24 dB.
PUBLISHED_RHINO_KITCHEN = {6.0: 0.96, 9.0: 0.97, 12.0: 0.98, 15.0: 0.99, 18.0: 0.99, 21.0: 0.99, 24.0: 0.99}
PUBLISHED_MEANS = {"Rhino": 0.976, "Microsoft LUIS": 0.899, "IBM Watson": 0.868, "Amazon Lex": 0.845,
                   "Google Dialogflow": 0.776}
_BENCHMARK_SLOTS = {"size", "roast", "numberOfShots", "coffeeDrink", "milkAmount", "sugarAmount"}


def is_benchmark_domain(domain) -> bool:
    """Whether a domain is the Picovoice benchmark's coffee-maker grammar (its published figures apply)."""
    it = getattr(domain, "intents", {}).get("orderDrink")
    return it is not None and set(it.slots) == _BENCHMARK_SLOTS


def plot_report(report: dict, path: str | Path) -> Path:
    """A PNG of command acceptance (and false acceptance, if any out-of-domain files) per condition, drawn with
    Pillow; with the published engines' figures beside ours when the domain is the benchmark's (gray: Rhino in
    kitchen noise at that SNR; lines: each engine's mean over its noisy conditions)."""
    from PIL import Image, ImageDraw, ImageFont

    rows = report["per_snr"]
    published = bool(report.get("benchmark"))
    W, H, L, R, T, B = 900, 480, 70, 170 if published else 20, 50, 90
    img = Image.new("RGB", (W, H), "white")
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    d.text((L, 15), f"vta eval: command acceptance per condition ({report['files']} files, model {report['model']})",
           fill="black", font=font)
    d.line([(L, T), (L, H - B), (W - R, H - B)], fill="black")

    def y_of(v: float) -> float:
        return H - B - (H - B - T) * v

    for pct in range(0, 101, 20):
        d.line([(L - 4, y_of(pct / 100)), (W - R, y_of(pct / 100))], fill=(225, 225, 225) if pct else "black")
        d.text((L - 40, y_of(pct / 100) - 6), f"{pct}%", fill="black", font=font)
    if published:
        for k, (engine, v) in enumerate(PUBLISHED_MEANS.items()):
            shade = 120 + 25 * k
            d.line([(L, y_of(v)), (W - R, y_of(v))], fill=(shade, shade, shade))
            d.text((W - R + 6, y_of(v) - 6 + 11 * (k - 2) * (abs(v - 0.88) < 0.03)), f"{engine} {v:.1%}",
                   fill=(90, 90, 90), font=font)
    n = max(1, len(rows))
    slot = (W - L - R) / n
    for i, r in enumerate(rows):
        x0 = L + i * slot + slot * 0.1
        bars = [(r["acceptance"], (52, 110, 200), "")]
        if published and r["snr"] != CLEAN and float(r["snr"]) in PUBLISHED_RHINO_KITCHEN:
            bars.append((PUBLISHED_RHINO_KITCHEN[float(r["snr"])], (160, 160, 160), "Rhino"))
        if r["false_acceptance"] is not None:
            bars.append((r["false_acceptance"], (210, 70, 60), ""))
        bw = slot * 0.8 / len(bars)
        for k, (v, color, _name) in enumerate(bars):
            if v is None:
                continue
            d.rectangle([x0 + k * bw, y_of(v), x0 + (k + 1) * bw - 2, H - B], fill=color)
            d.text((x0 + k * bw, y_of(v) - 14), f"{v:.0%}", fill="black", font=font)
        d.text((L + i * slot + slot * 0.3, H - B + 8), _cond_label(r["snr"]), fill="black", font=font)
        lost = r.get("lost") or {}
        if any(lost.values()):
            d.text((L + i * slot + 2, H - B + 22), "/".join(str(lost.get(k, 0)) for k in LOSSES), fill=(90, 90, 90),
                   font=font)
    lat = report["latency_ms"]
    legend = "blue: command acceptance   red: false acceptance (out-of-domain acted on)"
    if published:
        legend += "   gray: Rhino, kitchen noise (published)"
    d.text((L, H - 50), legend, fill="black", font=font)
    d.text((L, H - 35), f"under each condition, failures lost as cut off / misheard / misunderstood   "
                        f"latency p50 {lat['p50']:.0f} ms, p95 {lat['p95']:.0f} ms", fill="black", font=font)
    path = Path(path)
    img.save(path)
    return path


def print_table(report: dict, out=sys.stdout) -> None:
    """The per-SNR table, the latency and the failures (first 20) as text."""
    print(f"{'SNR':>8} | {'commands':>8} | {'acceptance':>10} | {'OOD':>4} | {'false acc.':>10}", file=out)
    for r in report["per_snr"]:
        acc = f"{r['acceptance']:.1%}" if r["acceptance"] is not None else "-"
        fa = f"{r['false_acceptance']:.1%}" if r["false_acceptance"] is not None else "-"
        print(f"{_cond_label(r['snr']):>8} | {r['commands']:>8} | {acc:>10} | {r['out_of_domain']:>4} | {fa:>10}", file=out)
    lat = report["latency_ms"]
    print(f"latency per file (VAD+ASR+parse): p50 {lat['p50']:.0f} ms, p95 {lat['p95']:.0f} ms "
          f"(ASR p50 {lat['asr']['p50']:.0f} ms, parse p95 {lat['parse']['p95']:.2f} ms)", file=out)
    rs = lat.get("rescore") or {}
    if rs.get("utterances"):
        print(f"grammar rescoring (in the ASR time) on {rs['utterances']} files: p50 {rs['p50']:.0f} ms, "
              f"p95 {rs['p95']:.0f} ms", file=out)
    lost = report["overall"].get("lost") or {}
    if any(lost.values()):
        print("failures lost as: " + ", ".join(f"{k} {v}" for k, v in lost.items()) +
              " (cut off: the deciding utterance missed speech; misheard: no transcript, n-best or rescored sentence "
              "held the values; misunderstood: the words were there)", file=out)
    for f in report["failures"][:20]:
        print(f"  fail [{_cond_label(f['snr'])}] {f['file']}: {f.get('loss') or 'failed'}: heard {f['transcript']!r} "
              f"-> {f['outcome']} {f['intent']} {f['slots']}: {f['why']}", file=out)
    if len(report["failures"]) > 20:
        print(f"  ... {len(report['failures']) - 20} more failures in eval.json", file=out)


def run_eval(domain: str = "home_robot", audio_dir: str = "", labels: str = "", noise: str | None = None,
             snrs="", seed: int = 0, out: str = "out/eval", model: str = "tiny.en", limit: int | None = None,
             progress: bool = True) -> int:
    """`vta eval`: evaluate, print the per-SNR table and latency, write OUT/eval.json and OUT/eval.png.

    eval.json: {"overall": {commands, accepted, acceptance, out_of_domain, false_accepts, false_acceptance},
    "per_snr": [{"snr", ...same}], "latency_ms": {p50, p95, max, vad, asr, parse}, "failures": [...],
    "results": [{"file", "snr", "transcript", "outcome", "intent", "slots", "passed", "why", "latency_ms"}], ...}.
    Returns 0 when the evaluation ran (whatever the score), 2 for bad input (a clear message on stderr).
    """
    s = EvalSettings(domain=domain, audio_dir=audio_dir, labels=labels, noise=noise, seed=int(seed or 0),
                     out=out or "out/eval", model=model or "tiny.en", limit=limit, progress=progress,
                     snrs=snrs if isinstance(snrs, (list, tuple)) else [x for x in str(snrs or "").split(",") if x.strip()])
    try:
        report = evaluate_audio(s)
    except EvalError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    od = Path(s.out)
    od.mkdir(parents=True, exist_ok=True)
    (od / "eval.json").write_text(json.dumps(report, indent=1))
    plot_report(report, od / "eval.png")
    print_table(report)
    o = report["overall"]
    acc = f"{o['acceptance']:.1%}" if o["acceptance"] is not None else "-"
    fa = f"{o['false_acceptance']:.1%}" if o["false_acceptance"] is not None else "-"
    print(f"command acceptance {acc} ({o['accepted']}/{o['commands']}); false acceptance {fa} "
          f"({o['false_accepts']}/{o['out_of_domain']}); wrote {od / 'eval.json'} and {od / 'eval.png'}")
    return 0
