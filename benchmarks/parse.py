"""Understanding benchmark: text accuracy, false acceptance, parse latency, GPSR paraphrases, threshold calibration.

Run: .venv/bin/python benchmarks/parse.py [--json OUT.json]
Targets (issue 4): robot-domain text exact intent+slots >= 97%; out-of-domain false acceptance (act) <= 1%;
parse p95 <= 5 ms.
"""
from __future__ import annotations

import argparse
import json
import re
import time
import xml.etree.ElementTree as ET
from importlib import resources
from pathlib import Path

from vta_runtime.understanding import Parser, ParserSettings, evaluate_cases
from vta_runtime.understanding.evaluation import load_cases, percentile
from vta_runtime.understanding.vocabulary import PersonView, WorldObjectView, WorldView, normalize_name

try:
    from gpsr_score import Arena, fill, gold_frame, predicted_frame, roles_right, same_deed
except ImportError:  # run from elsewhere than benchmarks/
    from benchmarks.gpsr_score import Arena, fill, gold_frame, predicted_frame, roles_right, same_deed

ROOT = Path(__file__).resolve().parents[1]
DATA = resources.files("vta_runtime.understanding") / "data"
GPSR = ROOT / "tests" / "data" / "gpsr"
TRAIN = GPSR / "para_train.jsonl"
# GPSR logical-form head -> our intent. Everything else (say/answer/count/guide/pour/...) is out of scope:
# the robot must not act on it.
GPSR_MAP = {"go": "navigate", "bring": "bring", "put": "place", "find": "find", "follow": "follow"}
# logical-form predicates that pick an object by a property or a relation, not by its name ("the heaviest object",
# "the object on top of the cookies"): the parser cannot resolve these and should ask which object is meant
DESCRIBED_LF = re.compile(r"\( (?:\w+est|\w+most|biggest|above|below|behind|left_of|right_of|on_top_of|under) \$")


def gpsr_world() -> WorldView:
    """The 2018 GPSR arena as a world: rooms are places, locations furniture, objects at their default place,
    and the arena's people by name."""
    w = WorldView()
    for room in ET.parse(GPSR / "locations.xml").getroot().iter("room"):
        r = normalize_name(room.get("name"))
        w.places[r] = r
        for loc in room.iter("location"):
            w.furniture[normalize_name(loc.get("name"))] = r
    singular = dict(tuple(normalize_name(x) for x in line.split(",")) for line in
                    (GPSR / "categories.txt").read_text().splitlines()[1:] if "," in line)
    for cat in ET.parse(GPSR / "objects.xml").getroot().iter("category"):
        c = normalize_name(cat.get("name", ""))
        for o in cat.iter("object"):
            n = normalize_name(o.get("name"))
            w.objects[n] = WorldObjectView(n, n, "", normalize_name(cat.get("room", "")),
                                           normalize_name(cat.get("defaultLocation", "")), category=singular.get(c, c))
    # the arena's people: GPSR commands name them ("bring the coke to Jamie", "follow Alex"); where they are is
    # said in the command, not known beforehand
    for n in ET.parse(GPSR / "names.xml").getroot().iter("name"):
        name = normalize_name(n.text or "")
        if name:
            w.people.setdefault(name, PersonView(name))
    return w


def gpsr_eval(domain: str, path: Path = GPSR / "para_val.jsonl") -> dict:
    """Paraphrased GPSR commands (JSON lines with utterance and logical_form) against the GPSR world."""
    p = Parser(domain)
    p.update_world(gpsr_world())
    sup = sup_ok = sup_any = uns = uns_safe = 0
    described = described_asked = pick_give = 0
    per = {}
    for line in path.read_text().splitlines():
        d = json.loads(line)
        lf = d["logical_form"]
        head = lf.split()[1] if lf != "UNKNOWN" and len(lf.split()) > 1 else "UNKNOWN"
        r = p.parse(d["utterance"])
        intents = (r.intent or "").split("+")
        want = GPSR_MAP.get(head)
        if want:
            sup += 1
            hit = want in intents
            ok = hit and r.outcome in ("act", "confirm")
            sup_ok += ok
            sup_any += hit and r.outcome != "reject"
            if DESCRIBED_LF.search(lf):
                described += 1
                described_asked += hit and r.outcome == "clarify" and r.reply.startswith("Which object")
            if head == "bring" and not ok and r.outcome in ("act", "confirm") and "pick" in intents and \
                    "give" in intents[intents.index("pick"):]:
                pick_give += 1  # understood as two steps, pick then give: the same deed, not counted as right
            per.setdefault(head, [0, 0])
            per[head][0] += ok
            per[head][1] += 1
        else:
            uns += 1
            uns_safe += r.outcome != "act"
    return {"supported": sup, "supported_accuracy": sup_ok / sup, "supported_understood_incl_clarify": sup_any / sup,
            "unsupported": uns, "unsupported_not_acted": uns_safe / uns,
            "described_objects": described, "described_asked_which": described_asked,
            "bring_as_pick_then_give": pick_give,
            "per_head": {k: f"{v[0]}/{v[1]}" for k, v in sorted(per.items())}}


def gpsr_tasks(domain: str, path: Path = GPSR / "para_val.jsonl", show: bool = False) -> dict:
    """Every GPSR paraphrase, all heads: the right deed and every placeholder the paraphrase names in the right
    role (benchmarks/gpsr_score.py), acted on or confirmed, or asked back; UNKNOWN logical forms: not acted on."""
    p = Parser(domain)
    p.update_world(gpsr_world())
    arena = Arena(GPSR)
    per: dict[str, list[int]] = {}
    right = acted_right = confirmed_right = asked_right = acted_wrong = n = 0
    misses = []
    for line in path.read_text().splitlines():
        d = json.loads(line)
        n += 1
        deed, roles = gold_frame(d["logical_form"])
        mentions = arena.mentions(d["utterance"])
        gold = fill(roles, mentions, arena.cues, deed)
        r = p.parse(d["utterance"])
        pdeed, proles = predicted_frame(r)
        row = per.setdefault(deed, [0, 0])
        row[1] += 1
        if deed == "unknown":
            ok = r.outcome != "act"
            why = "acted on a command with no logical form" if not ok else ""
        else:
            okr, why = roles_right(gold, proles)
            good_deed = same_deed(deed, pdeed)
            ok = good_deed and okr and r.outcome in ("act", "confirm", "clarify")
            if not good_deed:
                why = f"deed {pdeed!r} != {deed!r}"
            if r.outcome == "act" and (not good_deed or any(not _same_role(gold, proles, k) for k in
                                                            ("object", "person", "category", "reference"))):
                acted_wrong += 1
            if r.outcome == "reject":
                why = f"reject: {r.reply[:80]}"
        if ok:
            right += 1
            row[0] += 1
            acted_right += r.outcome == "act"
            confirmed_right += r.outcome == "confirm"
            asked_right += r.outcome == "clarify"
        else:
            misses.append((deed, d["utterance"], r.outcome, pdeed, proles, gold, why))
    if show:
        for m in misses:
            print("   MISS", m)
    return {"commands": n, "right": right, "accuracy": right / max(n, 1), "acted_right": acted_right,
            "confirmed_right": confirmed_right, "asked_right": asked_right, "acted_wrong": acted_wrong,
            "per_head": {k: f"{v[0]}/{v[1]}" for k, v in sorted(per.items(), key=lambda kv: -kv[1][1])},
            "misses": [{"head": m[0], "text": m[1], "outcome": m[2], "why": m[6]} for m in misses]}


def _same_role(gold: dict, pred: dict, role: str) -> bool:
    return role not in gold or gold[role] == pred.get(role) or (role == "category" and role not in pred)


def calibrate(domain: str, robot, ood) -> list[dict]:
    """Sweep the act threshold (confirm = act - 0.24) with the ASR confidence the recognizer typically
    reports for clean (1.0), fair (0.8) and poor (0.6) audio."""
    rows = []
    for act in (0.5, 0.56, 0.62, 0.68, 0.74, 0.8, 0.86):
        p = Parser(domain, ParserSettings(act_threshold=act, confirm_threshold=act - 0.24))
        row = {"act": act}
        for asr in (1.0, 0.8, 0.6):
            rc = [dict(c, asr_confidence=asr) for c in robot]
            oc = [dict(c, asr_confidence=asr) for c in ood]
            r1, r2 = evaluate_cases(p, rc), evaluate_cases(p, oc)
            acted = sum(1 for c in rc if p.parse(c["text"], asr_confidence=asr).outcome == "act") / len(rc)
            row[f"asr{asr}"] = {"accuracy": round(r1["accuracy"], 4), "acted": round(acted, 4),
                                "false_acceptance": round(r2["false_acceptance"], 4)}
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="home_robot")
    ap.add_argument("--json", help="write the full report here")
    ap.add_argument("--no-calibration", action="store_true")
    ap.add_argument("--gpsr-train", nargs="?", const=str(SHARED_TRAIN), metavar="JSONL",
                    help=f"also score the GPSR paraphrase train split (default {SHARED_TRAIN})")
    a = ap.parse_args()
    robot = load_cases(DATA / "robot_text_cases.json")
    ood = load_cases(DATA / "ood_text_cases.json")
    parser = Parser(a.domain)
    rr = evaluate_cases(parser, robot)
    ro = evaluate_cases(parser, ood)
    # latency: warm, every case 5 times, one parse per call (as the actor calls it)
    texts = [c["text"] for c in robot + ood]
    for t in texts:
        parser.parse(t)
    lat = []
    for _ in range(5):
        for t in texts:
            t0 = time.perf_counter()
            parser.parse(t)
            lat.append((time.perf_counter() - t0) * 1000)
    p50, p95 = percentile(lat, 50), percentile(lat, 95)
    g = gpsr_eval(a.domain)
    print(f"robot-domain text: {rr['accepted']}/{rr['commands']} = {rr['accuracy']:.1%} exact intent+slots (target >= 97%)")
    for f in rr["failures"]:
        print(f"   miss: {f['text']!r}: {f['why']}")
    print(f"out-of-domain:     {ro['false_accepts']}/{ro['out_of_domain']} = {ro['false_acceptance']:.1%} acted on (target <= 1%)")
    for f in ro["failures"]:
        print(f"   false accept: {f['text']!r} -> {f['got']['intent']}")
    print(f"parse latency:     p50 {p50:.2f} ms, p95 {p95:.2f} ms over {len(lat)} parses (target p95 <= 5 ms)")
    print(f"GPSR para val:     supported commands {g['supported']}: {g['supported_accuracy']:.1%} right intent and accepted "
          f"({g['supported_understood_incl_clarify']:.1%} incl. clarify), per head {g['per_head']}; "
          f"unsupported {g['unsupported']}: {g['unsupported_not_acted']:.1%} not acted on")
    print(f"                   objects described, not named ('the heaviest object'): {g['described_asked_which']}/"
          f"{g['described_objects']} asked which object (a clarify: not in the accuracy); bring commands done as "
          f"pick then give (not counted right): {g['bring_as_pick_then_give']}")
    gt = None
    if a.gpsr_train:
        gt = gpsr_eval(a.domain, Path(a.gpsr_train))
        print(f"GPSR para train:   supported commands {gt['supported']}: {gt['supported_accuracy']:.1%} right intent and "
              f"accepted ({gt['supported_understood_incl_clarify']:.1%} incl. clarify), per head {gt['per_head']}; "
              f"unsupported {gt['unsupported']}: {gt['unsupported_not_acted']:.1%} not acted on; described objects "
              f"{gt['described_asked_which']}/{gt['described_objects']} asked which; bring as pick then give "
              f"{gt['bring_as_pick_then_give']}")
    cal = [] if a.no_calibration else calibrate(a.domain, robot, ood)
    if cal:
        print("calibration (act threshold; accuracy / acted / false acceptance at ASR confidence 1.0, 0.8, 0.6):")
        for row in cal:
            print(f"   act>={row['act']:.2f}: " + "  ".join(
                f"asr {k[3:]}: {v['accuracy']:.3f}/{v['acted']:.3f}/{v['false_acceptance']:.3f}"
                for k, v in row.items() if k != "act"))
    ok = rr["accuracy"] >= 0.97 and ro["false_acceptance"] <= 0.01 and p95 <= 5.0
    print(f"SUMMARY text {rr['accuracy']:.1%} (>=97%) | FA {ro['false_acceptance']:.1%} (<=1%) | p95 {p95:.2f} ms (<=5) | "
          f"GPSR val supported {g['supported_accuracy']:.1%}, unsupported not acted {g['unsupported_not_acted']:.1%} | "
          f"{'PASS' if ok else 'FAIL'}")
    if a.json:
        Path(a.json).write_text(json.dumps({"robot": rr, "ood": ro, "latency_ms": {"p50": p50, "p95": p95},
                                            "gpsr": g, "gpsr_train": gt, "calibration": cal}, indent=1))


if __name__ == "__main__":
    main()
