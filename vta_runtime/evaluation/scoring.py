"""Scoring: command acceptance per the speech-to-intent benchmark convention, on text cases (`vta eval-text`) or
any parses; the labelled-cases format, percentiles, and noise mixed in at an SNR."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

__all__ = ["score_case", "evaluate_cases", "eval_text", "load_cases", "mix_at_snr", "percentile", "CasesError"]


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) or isinstance(b, (int, float)):
        try:
            return math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=1e-6)
        except (TypeError, ValueError):
            return False
    return str(a).strip().lower() == str(b).strip().lower()


def score_case(parse, label: dict) -> tuple[bool, str]:
    """(passed, why). A labelled command passes when it is accepted (act/confirm) with the labelled intent and
    exactly the labelled slots (values equal after trimming; a wrong or extra slot fails). A label with
    intent None (out of domain) passes unless the outcome is 'act'."""
    intent = label.get("intent")
    got = parse.to_json() if hasattr(parse, "to_json") else dict(parse)
    if intent in (None, "", "null"):
        return (got["outcome"] != "act", "accepted an out-of-domain utterance" if got["outcome"] == "act" else "")
    if got["outcome"] not in ("act", "confirm"):
        return False, f"{got['outcome']}: {got.get('reply', '')}"
    if got.get("intent") != intent:
        return False, f"intent {got.get('intent')!r} != {intent!r}"
    want = {k: v for k, v in (label.get("slots") or {}).items() if v not in (None, "")}
    have = {k: v for k, v in (got.get("slots") or {}).items() if v not in (None, "")}
    for k, v in want.items():
        if k not in have:
            return False, f"missing slot {k!r}"
        if not _same(have[k], v):
            return False, f"slot {k!r}: {have[k]!r} != {v!r}"
    extra = set(have) - set(want)
    if extra:
        return False, f"extra slots {sorted(extra)}"
    return True, ""


def percentile(values, q: float, empty: float = 0.0) -> float:
    """The q-th percentile (0-100) of the values; `empty` when there are none."""
    return float(np.percentile(np.asarray(values, dtype=float), q)) if len(values) else empty


class CasesError(ValueError):
    """A cases file that is missing, not JSON, or not shaped like labelled cases (a user error)."""

    user_error = True  # the user can fix it from the message: `vta` prints it without a traceback


def load_cases(path: str | Path) -> list[dict]:
    """Cases as a list of {"text", "intent", "slots"}; also accepts {"text": {"intent", "slots"}}."""
    p = Path(path)
    if p.is_dir():
        raise CasesError(f"{path} is a directory, not a JSON file of cases")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CasesError(f"{path}: no such file") from None
    except UnicodeDecodeError as exc:
        raise CasesError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise CasesError(f"{path}: not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    if isinstance(data, dict) and all(v is None or isinstance(v, dict) for v in data.values()):
        data = [{"text": k, **(v or {})} for k, v in data.items()]
    if not isinstance(data, list) or not all(isinstance(c, dict) and isinstance(c.get("text"), str) for c in data):
        raise CasesError(f"{path}: cases must be a list of objects with a 'text' string, "
                         'or an object {"TEXT": {"intent": ..., "slots": {...}}}')
    return data


def evaluate_cases(parser, cases: list[dict], context_factory=None) -> dict:
    """Parse every case (fresh context each) and score it. Returns accuracy, false acceptance, latency, failures."""
    from vta_runtime.understanding.context import DialogContext

    n_cmd = n_ok = n_ood = n_fa = 0
    lat, fails, per_intent = [], [], {}
    for c in cases:
        ctx = context_factory() if context_factory else DialogContext()
        p = parser.parse(c["text"], context=ctx, asr_confidence=float(c.get("asr_confidence", 1.0)),
                         alternatives=c.get("alternatives"))
        lat.append(p.parse_ms)
        ok, why = score_case(p, c)
        if c.get("intent") in (None, "", "null"):
            n_ood += 1
            n_fa += not ok
        else:
            n_cmd += 1
            n_ok += ok
            pi = per_intent.setdefault(c["intent"], [0, 0])
            pi[0] += ok
            pi[1] += 1
        if not ok:
            fails.append({"text": c["text"], "want": {"intent": c.get("intent"), "slots": c.get("slots", {})},
                          "got": p.to_json(), "why": why})
    return {
        "commands": n_cmd, "accepted": n_ok, "accuracy": n_ok / n_cmd if n_cmd else None,
        "out_of_domain": n_ood, "false_accepts": n_fa, "false_acceptance": n_fa / n_ood if n_ood else None,
        "latency_ms": {"p50": percentile(lat, 50), "p95": percentile(lat, 95), "max": max(lat, default=0.0)},
        "per_intent": {k: {"accuracy": v[0] / v[1], "n": v[1]} for k, v in sorted(per_intent.items())},
        "failures": fails,
    }


def eval_text(domain_path, cases_path, world_state=None) -> dict:
    """`vta eval-text --domain FILE --cases CASES.json`: the evaluation report as a dict."""
    from vta_runtime.understanding import Parser

    parser = Parser(str(domain_path))
    if world_state is not None:
        parser.update_world(world_state)
    report = evaluate_cases(parser, load_cases(cases_path))
    report["domain"], report["cases"] = str(domain_path), str(cases_path)
    return report


def mix_at_snr(speech: np.ndarray, noise: np.ndarray, snr_db: float, rng: np.random.Generator) -> np.ndarray:
    """Speech plus noise at `snr_db` (from signal energies), the noise taken at a random seeded offset."""
    speech = np.asarray(speech, dtype=np.float32)
    noise = np.asarray(noise, dtype=np.float32)
    if noise.size == 0 or speech.size == 0:
        return speech.copy()
    if noise.size < speech.size:
        noise = np.tile(noise, int(np.ceil(speech.size / noise.size)) + 1)
    off = int(rng.integers(0, noise.size - speech.size + 1))
    seg = noise[off:off + speech.size]
    ps, pn = float(np.mean(speech ** 2)), float(np.mean(seg ** 2))
    if pn <= 0.0 or ps <= 0.0:
        return speech.copy()
    gain = math.sqrt(ps / (pn * 10 ** (snr_db / 10.0)))
    out = speech + gain * seg
    peak = float(np.max(np.abs(out)))
    return (out / peak * 0.99 if peak > 1.0 else out).astype(np.float32)
