"""`vta eval`: labelled audio files -> VAD -> biased ASR -> parse, scored by command acceptance.

Labels use the format of public speech-to-intent benchmarks: `{"file.wav": {"intent": "...", "slots": {...}}}`.
`"intent": null` marks an out-of-domain recording: it passes unless the robot would act on it (false acceptance).
A labelled command passes when it is accepted (act/confirm) with the labelled intent and exactly the labelled slots.

Each file is one utterance: the endpointer finds the speech, and the audio from the first speech start to the
last speech end is transcribed once (a slow speaker's pause inside a command must not split the label).
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["EvalSettings", "load_labels", "parse_snrs", "evaluate_audio", "run_eval", "plot_report",
           "bias_for", "CLEAN"]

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
    asr: the ASR settings (hearing.AsrSettings; None: the defaults with `model`). beam_size > 1 also hands the
        parser the n-best alternatives, as the ASR actor would with the same settings.
    prompt: the bias prompt text itself (None: built from `bias_for`); "" for no prompt.
    rescore: score grammar sentences near a transcript that is no exact command against the audio, as the ASR
        actor does (understanding.GrammarCandidates + hearing.Transcriber rescore).
    parser_settings: understanding.ParserSettings for the parser (None: the domain's).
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


def bias_for(parser) -> tuple[list[str], list[str]]:
    """The ASR bias of a domain and world: example phrases and the world's names.

    The ASR actor builds its phrases with actors.asr.domain_phrases (one filled-in command per intent, then the
    examples); on benchmarks/speech_eval.py (beam 5) the two prompts scored within 0.3 points of each other.
    """
    w = parser.world
    names = sorted({*w.places, *w.furniture, *w.objects})
    return list(parser.domain.examples), names


def _is_ood(label: dict) -> bool:
    return label.get("intent") in (None, "", "null")


def _speech_span(endpointer, pre, x: np.ndarray) -> tuple[np.ndarray | None, int, float]:
    """What the mic and VAD actors would hand the ASR: 32 ms chunks, preprocessed, endpointed.

    Returns (the audio from the first utterance's start to the last one's end, number of utterances, VAD ms).
    """
    t0 = time.perf_counter()
    endpointer.reset()
    if pre is not None:
        pre.reset()
    events, chunks = [], []
    for i in range(0, x.size, _CHUNK):
        c = x[i:i + _CHUNK]
        if pre is not None:
            c, _info = pre.process(c)
        chunks.append(c)
        events += endpointer.feed(c)
    events += endpointer.flush()
    ends = [e for e in events if e.kind == "end"]
    ms = (time.perf_counter() - t0) * 1000.0
    if not ends:
        return None, 0, ms
    if len(ends) == 1:
        return ends[0].audio, 1, ms
    y = np.concatenate(chunks)
    # each utterance's audio runs from its start (pre-roll included) to its detection time (hangover included)
    a, b = int(round(ends[0].t_start * 16000)), int(round(ends[-1].t_detect * 16000))
    return y[a:b], len(ends), ms


def evaluate_audio(s: EvalSettings) -> dict:
    """Run the evaluation; returns the report (see `run_eval` for what is in it). Raises EvalError on bad input."""
    from vta_runtime.hearing import AsrSettings, Endpointer, Preprocessor, Transcriber, load_audio
    from vta_runtime.understanding import Parser, load_domain
    from vta_runtime.understanding.evaluation import mix_at_snr, percentile, score_case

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

    from vta_runtime.understanding.candidates import GrammarCandidates

    parser = Parser(load_domain(s.domain), s.parser_settings)
    grammar = GrammarCandidates(parser) if s.rescore else None
    if s.asr is not None and not isinstance(s.asr, AsrSettings):
        raise EvalError(f"asr must be a hearing.AsrSettings, got {type(s.asr).__name__}")
    tr = Transcriber(s.asr or AsrSettings(model=s.model)).load()
    if not s.bias:
        prompt = tr.set_bias(prompt="")
    elif s.prompt is not None:
        prompt = tr.set_bias(prompt=str(s.prompt))
    else:
        prompt = tr.set_bias(*bias_for(parser))
    ep, pre = Endpointer(), Preprocessor()
    audio = {n: load_audio(audio_dir / n) for n in names}
    rng = np.random.default_rng(s.seed)

    from tqdm import tqdm

    rows = []
    bar = tqdm(total=len(names) * len(conditions), desc="vta eval", unit="file", file=sys.stderr,
               disable=not s.progress, dynamic_ncols=True)
    for cond in conditions:
        for n in names:
            x = audio[n] if cond == CLEAN else mix_at_snr(audio[n], noise, float(cond), rng)
            span, n_utts, vad_ms = _speech_span(ep, pre, x)
            text, conf, alts, asr_ms, rescored, rescore_ms = "", 0.0, [], 0.0, [], 0.0
            if span is not None:
                r = tr.transcribe(span, rescore=grammar.for_rescoring if grammar else None)
                asr_ms, rescore_ms = r.asr_ms, r.rescore_ms
                if r.is_speech:
                    text, conf, alts = r.text, r.confidence, list(r.alternatives)
                    rescored = [[c, m] for c, m in zip(r.rescored, r.rescored_margins)]
            t0 = time.perf_counter()
            p = parser.parse(text, asr_confidence=conf, alternatives=alts, rescored=rescored) if text else None
            parse_ms = (time.perf_counter() - t0) * 1000.0 if p else 0.0
            got = p.to_json() if p else {"outcome": "reject", "intent": None, "slots": {}, "plan": [],
                                         "confidence": 0.0, "reply": "no speech heard"}
            ok, why = score_case(got, labels[n])
            rows.append({"file": n, "snr": cond, "ood": _is_ood(labels[n]), "passed": ok, "why": why,
                         "want": {"intent": labels[n].get("intent"), "slots": labels[n].get("slots") or {}},
                         "transcript": text, "alternatives": alts, "asr_confidence": round(conf, 4),
                         "rescored": rescored, "heard_as": p.text if p else "",
                         "utterances": n_utts,
                         "outcome": got["outcome"], "intent": got["intent"], "slots": got["slots"],
                         "latency_ms": {"vad": round(vad_ms, 2), "asr": round(asr_ms, 2), "parse": round(parse_ms, 3),
                                        "rescore": round(rescore_ms, 2),
                                        "total": round(vad_ms + asr_ms + parse_ms, 2)}})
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
            "overall": summary(rows), "per_snr": per_snr, "latency_ms": latency,
            "failures": [r for r in rows if not r["passed"]], "results": rows}


def _cond_label(c) -> str:
    return CLEAN if c == CLEAN else f"{c:g} dB"


def plot_report(report: dict, path: str | Path) -> Path:
    """A PNG of command acceptance (and false acceptance, if any out-of-domain files) per SNR, drawn with Pillow."""
    from PIL import Image, ImageDraw, ImageFont

    rows = report["per_snr"]
    W, H, L, R, T, B = 900, 480, 70, 20, 50, 70
    img = Image.new("RGB", (W, H), "white")
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    d.text((L, 15), f"vta eval: command acceptance per SNR ({report['files']} files, model {report['model']})",
           fill="black", font=font)
    d.line([(L, T), (L, H - B), (W - R, H - B)], fill="black")
    for pct in range(0, 101, 20):
        y = H - B - (H - B - T) * pct / 100
        d.line([(L - 4, y), (W - R, y)], fill=(225, 225, 225) if pct else "black")
        d.text((L - 40, y - 6), f"{pct}%", fill="black", font=font)
    n = max(1, len(rows))
    slot = (W - L - R) / n
    for i, r in enumerate(rows):
        x0 = L + i * slot + slot * 0.15
        bars = [(r["acceptance"], (52, 110, 200))]
        if r["false_acceptance"] is not None:
            bars.append((r["false_acceptance"], (210, 70, 60)))
        bw = slot * 0.7 / len(bars)
        for k, (v, color) in enumerate(bars):
            if v is None:
                continue
            y = H - B - (H - B - T) * v
            d.rectangle([x0 + k * bw, y, x0 + (k + 1) * bw - 2, H - B], fill=color)
            d.text((x0 + k * bw, y - 14), f"{v:.0%}", fill="black", font=font)
        d.text((L + i * slot + slot * 0.3, H - B + 8), _cond_label(r["snr"]), fill="black", font=font)
    lat = report["latency_ms"]
    d.text((L, H - 35), f"blue: command acceptance   red: false acceptance (out-of-domain acted on)   "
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
    for f in report["failures"][:20]:
        print(f"  fail [{_cond_label(f['snr'])}] {f['file']}: heard {f['transcript']!r} -> {f['outcome']} "
              f"{f['intent']} {f['slots']}: {f['why']}", file=out)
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
