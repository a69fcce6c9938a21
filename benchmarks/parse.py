"""Understanding benchmark: text accuracy, false acceptance, parse latency, GPSR paraphrases, threshold calibration.

Run: .venv/bin/python benchmarks/parse.py [--no-calibration] [--misses] [--json OUT.json]
Targets (issue 14): the package's text sets 100% (in the shipped home's world), out-of-domain text acted on 0%,
parse p95 <= 5 ms with the full world loaded; GPSR paraphrases, val and train, every head: >= 90% right deed and
arguments (benchmarks/gpsr_score.py), none acted on with a wrong deed, object or person. The old figure (five
heads, intent only) is printed beside it.
"""
from __future__ import annotations

import argparse
import json
import re
import time
import xml.etree.ElementTree as ET
from importlib import resources
from pathlib import Path

from vta_runtime.evaluation import evaluate_cases, load_cases, percentile
from vta_runtime.understanding import Parser, ParserSettings
from vta_runtime.understanding.vocabulary import PersonView, WorldObjectView, WorldView, normalize_name

try:
    from gpsr_score import Arena, fill, gold_frame, predicted_frame, roles_right, same_deed
except ImportError:  # run from elsewhere than benchmarks/
    from benchmarks.gpsr_score import Arena, fill, gold_frame, predicted_frame, roles_right, same_deed

ROOT = Path(__file__).resolve().parents[1]
DATA = resources.files("vta_runtime.understanding") / "data"
GPSR = ROOT / "tests" / "data" / "gpsr"
TRAIN = GPSR / "para_train.jsonl"
# paraphrases acted on against their gold logical form, reviewed one by one, each with its reason: reported apart
# from "acted wrong", never counted as right
REVIEWED = Path(__file__).resolve().parent / "gpsr_reviewed.json"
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


def reviewed_cases(split: str) -> dict[str, dict]:
    """utterance -> its reviewed entry (benchmarks/gpsr_reviewed.json) for one split ("val" or "train")."""
    return {c["utterance"]: c for c in json.loads(REVIEWED.read_text())["cases"] if c["split"] == split}


def gpsr_tasks(domain: str, path: Path = GPSR / "para_val.jsonl", show: bool = False,
               reviewed: dict[str, dict] | None = None) -> dict:
    """Every GPSR paraphrase, all heads: the right deed and every placeholder the paraphrase names in the right
    role (benchmarks/gpsr_score.py), acted on or confirmed, or asked back; UNKNOWN logical forms: not acted on.
    A command acted on against a gold form reviewed as mislabelled (`reviewed`) is counted apart, as a miss."""
    reviewed = reviewed or {}
    against_reviewed: list[dict] = []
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
                if d["utterance"] in reviewed and reviewed[d["utterance"]]["gold"] == deed:
                    against_reviewed.append(reviewed[d["utterance"]])
                else:
                    acted_wrong += 1
                    why = f"ACTED WRONG: {why}"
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
            "acted_against_reviewed": against_reviewed,
            "reviewed_stale": sorted(set(reviewed) - {c["utterance"] for c in against_reviewed}),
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


def home_world():
    """The shipped home's world state, as `vta run` publishes it (people included)."""
    from vta_runtime.sim import HomeSim

    return HomeSim().world_state()


def _latency(parser: Parser, texts: list[str], repeat: int = 5) -> list[float]:
    """Warm, every text `repeat` times, one parse per call (as the actor calls it)."""
    for t in texts:
        parser.parse(t)
    lat = []
    for _ in range(repeat):
        for t in texts:
            t0 = time.perf_counter()
            parser.parse(t)
            lat.append((time.perf_counter() - t0) * 1000)
    return lat


def _print_tasks(label: str, g: dict) -> None:
    print(f"{label} {g['right']}/{g['commands']} = {g['accuracy']:.1%} right deed and arguments (target >= 90%): "
          f"acted {g['acted_right']}, confirmed {g['confirmed_right']}, asked back {g['asked_right']}; "
          f"acted with a wrong deed, object or person: {g['acted_wrong']} (target 0)")
    rev = g["acted_against_reviewed"]
    kinds = {v: sum(c["verdict"] == v for c in rev) for v in sorted({c["verdict"] for c in rev})}
    print(f"                   acted against a reviewed gold label (misses, not counted right; {REVIEWED.name}): "
          f"{len(rev)} {kinds}" + (f"; STALE entries (no longer acted against their gold): {g['reviewed_stale']}"
                                   if g["reviewed_stale"] else ""))
    print(f"                   per head (right/all): {g['per_head']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="home_robot")
    ap.add_argument("--json", help="write the full report here")
    ap.add_argument("--no-calibration", action="store_true")
    ap.add_argument("--gpsr-train", default=str(TRAIN), metavar="JSONL",
                    help=f"the GPSR paraphrase train split to score too ('' to skip; default {TRAIN})")
    ap.add_argument("--misses", action="store_true", help="print every GPSR command that was not right")
    a = ap.parse_args()
    robot = load_cases(DATA / "robot_text_cases.json")
    ood = load_cases(DATA / "ood_text_cases.json")
    parser = Parser(a.domain)
    parser.update_world(home_world())  # what `vta run`, `vta parse` and `vta eval-text` see
    rr = evaluate_cases(parser, robot)
    ro = evaluate_cases(parser, ood)
    lat = _latency(parser, [c["text"] for c in robot + ood])
    p50, p95 = percentile(lat, 50), percentile(lat, 95)
    arena = Parser(a.domain)
    arena.update_world(gpsr_world())
    gl = _latency(arena, [json.loads(x)["utterance"] for x in (GPSR / "para_val.jsonl").read_text().splitlines()], 3)
    g50, g95 = percentile(gl, 50), percentile(gl, 95)
    g = gpsr_eval(a.domain)
    tv = gpsr_tasks(a.domain, show=a.misses, reviewed=reviewed_cases("val"))
    print(f"robot-domain text: {rr['accepted']}/{rr['commands']} = {rr['accuracy']:.1%} exact intent+slots in the shipped "
          f"home's world (target 100%)")
    for f in rr["failures"]:
        print(f"   miss: {f['text']!r}: {f['why']}")
    print(f"out-of-domain:     {ro['false_accepts']}/{ro['out_of_domain']} = {ro['false_acceptance']:.1%} acted on (target 0%)")
    for f in ro["failures"]:
        print(f"   false accept: {f['text']!r} -> {f['got']['intent']}")
    print(f"parse latency:     p50 {p50:.2f} ms, p95 {p95:.2f} ms over {len(lat)} parses of the text sets in the home "
          f"world; GPSR val in the arena world: p50 {g50:.2f} ms, p95 {g95:.2f} ms (target p95 <= 5 ms)")
    _print_tasks("GPSR para val:    ", tv)
    tt = None
    if a.gpsr_train:
        tt = gpsr_tasks(a.domain, Path(a.gpsr_train), show=a.misses,
                        reviewed=reviewed_cases("train") if Path(a.gpsr_train) == TRAIN else {})
        _print_tasks("GPSR para train:  ", tt)
    print(f"old figure, val:   supported heads (go/bring/put/find/follow) {g['supported']}: {g['supported_accuracy']:.1%} "
          f"right intent and accepted ({g['supported_understood_incl_clarify']:.1%} incl. clarify), per head "
          f"{g['per_head']}; other heads {g['unsupported']}: {g['unsupported_not_acted']:.1%} not acted on")
    cal = [] if a.no_calibration else calibrate(a.domain, robot, ood)
    if cal:
        print("calibration (act threshold; accuracy / acted / false acceptance at ASR confidence 1.0, 0.8, 0.6):")
        for row in cal:
            print(f"   act>={row['act']:.2f}: " + "  ".join(
                f"asr {k[3:]}: {v['accuracy']:.3f}/{v['acted']:.3f}/{v['false_acceptance']:.3f}"
                for k, v in row.items() if k != "act"))
    ok = rr["accuracy"] >= 1.0 and ro["false_acceptance"] == 0.0 and max(p95, g95) <= 5.0 and \
        tv["accuracy"] >= 0.9 and tv["acted_wrong"] == 0 and (tt is None or (tt["accuracy"] >= 0.9 and tt["acted_wrong"] == 0))
    print(f"SUMMARY text {rr['accuracy']:.1%} (100%) | OOD acted {ro['false_acceptance']:.1%} (0%) | p95 {max(p95, g95):.2f} ms "
          f"(<=5) | GPSR val {tv['accuracy']:.1%}, acted wrong {tv['acted_wrong']} (+{len(tv['acted_against_reviewed'])} "
          f"reviewed)" + (f" | train {tt['accuracy']:.1%}, acted wrong {tt['acted_wrong']} (+"
                          f"{len(tt['acted_against_reviewed'])} reviewed)" if tt else "")
          + f" (>=90%, 0) | old val figure {g['supported_accuracy']:.1%} | {'PASS' if ok else 'FAIL'}")
    if a.json:
        Path(a.json).write_text(json.dumps({"robot": rr, "ood": ro, "latency_ms": {"p50": p50, "p95": p95,
                                                                                   "gpsr_p50": g50, "gpsr_p95": g95},
                                            "gpsr_old": g, "gpsr_val": tv, "gpsr_train": tt, "calibration": cal},
                                           indent=1))


if __name__ == "__main__":
    main()
