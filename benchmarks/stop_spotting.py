"""The stop path's decisions on sets of real and synthesized speech: false stops and real stops caught.

Every clip goes through the stop path as the spotter process runs it (hearing.spotter.StopListener: its own VAD
opens and closes a StopStream; StopSpotter.check_audio on each due look, `whole` on the look at a whole utterance
that the VAD ended), and every due check is run: as many looks as a fast machine gets. A clip is a stop when any
look says stop. Each look is written down (--out, JSON lines), so the decision rules can be compared on the same
looks without a second pass: "before" is the rules without the whole-utterance look (its extra looks left out),
"after" the rules as they are.

Sets (--sets): stops (the real "stop" clips of tests/data and /work/shared), ordinary (benchmarks/latency.py's
false-stop set: tests/data's other words and the synthesized commands), picovoice (picovoice_dev's 310 orders),
words (the 290 shared Speech Commands clips of other words).

    python benchmarks/stop_spotting.py --sets stops,ordinary,picovoice,words --jobs 2 --out /tmp/looks.jsonl
    python benchmarks/stop_spotting.py --from /tmp/looks.jsonl      # the counts again, from the looks written
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
SHARED = Path("/work/shared/data")
SR = 16000


def clip_sets(names: list[str]) -> list[tuple[str, str, str]]:
    """(set, name, how to get its audio: a path, or 'say:VOICE:RATE:TEXT')."""
    from latency import COMMANDS, DATA, LONG, VOICES

    out: list[tuple[str, str, str]] = []
    if "stops" in names:
        stops = {p.name: p for p in sorted((DATA / "stop").glob("*.wav"))}
        shared = SHARED / "speech_commands" / "stop"
        stops.update({p.name: p for p in sorted(shared.glob("*.wav"))} if shared.is_dir() else {})
        out += [("stops", f"stop/{n}", str(p)) for n, p in sorted(stops.items())]
    if "ordinary" in names:
        out += [("ordinary", f"{w}/{p.name}", str(p)) for w in ["go", "left", "right", "yes", "no", "bird", "tree"]
                for p in sorted((DATA / w).glob("*.wav"))]
        out += [("ordinary", f"say {v} {r}: {t}", f"say:{v}:{r}:{t}") for v, r in VOICES for t in COMMANDS + [LONG]]
    if "picovoice" in names:
        out += [("picovoice", p.name, str(p)) for p in sorted((SHARED / "picovoice_dev" / "audio").glob("*.flac"))]
    if "words" in names:
        for d in sorted((SHARED / "speech_commands").iterdir()):
            if d.is_dir() and d.name not in ("stop", "_background_noise_"):
                out += [("words", f"{d.name}/{p.name}", str(p)) for p in sorted(d.glob("*.wav"))]
    return out


_SPOT = None


def _audio(src: str) -> np.ndarray:
    from latency import LEAD_S

    from vta_runtime.hearing import Speaker, load_audio
    from vta_runtime.hearing.commands import synthesize_command

    if src.startswith("say:"):
        _, voice, rate, text = src.split(":", 3)
        x = synthesize_command(text, Speaker(voice, int(rate)))[0]
    else:
        x = load_audio(src)
    return np.concatenate([np.zeros(int(LEAD_S * SR), np.float32), x, np.zeros(SR, np.float32)])


def looks(item: tuple[str, str, str]) -> dict:
    """Every due look of the stop path at one clip: what it heard and what each rule made of it."""
    global _SPOT
    from vta_runtime.hearing import StopSpotter
    from vta_runtime.hearing.spotter import StopListener

    if _SPOT is None:
        _SPOT = StopSpotter().load()
    spot = _SPOT
    kind, name, src = item
    x = _audio(src)
    ls = StopListener()
    rows = []
    t0 = time.perf_counter()
    for i in range(0, x.size, 512):
        ls.feed(x[i:i + 512])
        if ls.due():
            st = ls.stream
            extra = st.whole_look and not st.last_look  # a look the rules before did not take
            tail = ls.take()
            hit = spot.check_audio(tail, whole=st.took_whole)
            res = spot.last
            rows.append({"text": res.text, "conf": round(float(res.confidence), 3), "whole": st.took_whole,
                         "extra": extra, "hit": bool(hit), "text_rule": spot._heard_last(res.text)
                         and res.is_speech and res.confidence >= spot.settings.min_confidence,
                         "rivals": res.rival_scores})
    return {"set": kind, "name": name, "looks": rows, "s": round(time.perf_counter() - t0, 2)}


def summarize(records: list[dict]) -> None:
    by: dict[str, list[dict]] = {}
    for r in records:
        by.setdefault(r["set"], []).append(r)
    for kind, rs in by.items():
        before = [r["name"] for r in rs if any(lk["text_rule"] and not lk["extra"] for lk in r["looks"])]
        after = [r["name"] for r in rs if any(lk["hit"] for lk in r["looks"])]
        n_looks = sum(len(r["looks"]) for r in rs)
        what = "caught" if kind == "stops" else "false stops"
        print(f"{kind}: {what} before {len(before)}/{len(rs)}, after {len(after)}/{len(rs)} ({n_looks} looks)")
        for name in sorted(set(before) ^ set(after)):
            print(f"  {'gained' if name in after else 'lost'}: {name}")
        if kind != "stops":
            for r in rs:
                if r["name"] in after:
                    said = [lk["text"] for lk in r["looks"] if lk["hit"]]
                    print(f"  {r['name']}: {said[:3]}")
    print("summary: " + "; ".join(
        f"{k} {sum(any(lk['hit'] for lk in r['looks']) for r in rs)}/{len(rs)}" for k, rs in by.items()))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", default="stops,ordinary", help="comma-separated: stops, ordinary, picovoice, words")
    ap.add_argument("--jobs", type=int, default=1, help="processes (each loads its own tiny.en)")
    ap.add_argument("--out", help="write every look here (JSON lines)")
    ap.add_argument("--from", dest="src", help="summarize looks written before instead of running")
    args = ap.parse_args()
    if args.src:
        summarize([json.loads(line) for line in Path(args.src).read_text().splitlines() if line.strip()])
        return 0
    items = clip_sets(args.sets.split(","))
    records = []
    out = open(args.out, "w") if args.out else None
    with multiprocessing.get_context("spawn").Pool(max(1, args.jobs)) as pool:
        for rec in pool.imap(looks, items):
            records.append(rec)
            if out:
                out.write(json.dumps(rec) + "\n")
                out.flush()
    if out:
        out.close()
    summarize(records)
    return 0


if __name__ == "__main__":
    sys.exit(main())
