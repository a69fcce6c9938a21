"""Scoring the parser on GPSR paraphrases against their logical forms: the right deed and the right arguments.

Each logical form says the deed (its head: go, bring, put, find, follow, guide, say ..., refined for `say` into
tell / answer / count / which / person_name / person_pose / person_gender) and which roles its placeholders fill
(object, category, source, destination, person, person_place, gesture, reference). The logical forms are
anonymized, so each placeholder is filled with the entity the paraphrase names for it: the arena names of that
class (rooms and locations are one class, places) found in the utterance, in order. A placeholder the paraphrase
does not name is not required. A parse is right when it is acted on or confirmed (or asked back about something
the utterance did not say) with the same deed and every named placeholder in the right role.
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

from vta_runtime.understanding.vocabulary import normalize_name

# ---- the logical form ------------------------------------------------------------------------------------


def _sexpr(lf: str):
    toks = re.findall(r'\(|\)|"[^"]*"|[^\s()"]+', lf)
    pos = 0

    def read():
        nonlocal pos
        t = toks[pos]
        pos += 1
        if t == "(":
            out = []
            while toks[pos] != ")":
                out.append(read())
            pos += 1
            return out
        return t.strip('"').strip() if t.startswith('"') else t

    return read()


def _lambda_body(e):
    """( lambda $1 e body... ) -> [body...]"""
    if isinstance(e, list) and e and e[0] == "lambda":
        return [x for x in e[3:]]
    return [e]


def _flatten(preds):
    out = []
    for p in preds:
        if isinstance(p, list) and p and p[0] == "and":
            out += _flatten(p[1:])
        elif isinstance(p, list) and p and p[0] == "lambda":
            out += _flatten(_lambda_body(p))
        else:
            out.append(p)
    return out


_SUPER = {"largest": "biggest", "biggest": "biggest", "smallest": "smallest", "heaviest": "heaviest",
          "lightest": "lightest", "thinnest": "thinnest", "leftmost": "leftmost", "rightmost": "rightmost"}


def _object_roles(expr, roles: list):
    """Placeholders of an object description: object / category, source, reference (of a relation)."""
    preds = _flatten(_lambda_body(expr))
    for p in preds:
        if not isinstance(p, list) or not p:
            continue
        if p[0] == "is_a" and len(p) == 3 and p[1] == "$1":
            roles.append(("category" if p[2] == "<category>" else "object", p[2]))
        elif p[0] == "is_a" and len(p) == 3 and p[1] == "$2":
            roles.append(("reference", p[2]))
        elif p[0] == "at" and len(p) == 3:
            roles.append(("source", p[2]))
        elif p[0] in ("leftmost", "rightmost") and len(p) == 3:
            roles.append(("source", p[2]))


def _person_roles(expr, roles: list, prefix: str = "person"):
    for p in _flatten(_lambda_body(expr)):
        if not isinstance(p, list) or not p:
            continue
        if p[0] == "name" and len(p) == 3 and p[2].startswith("<"):
            roles.append((prefix, p[2]))
        elif p[0] == "at" and len(p) == 3:
            roles.append((f"{prefix}_place", p[2]))
        elif p[0] == "is" and len(p) == 3:
            roles.append(("gesture", p[2]))


def gold_frame(lf: str) -> tuple[str, list[tuple[str, str]]]:
    """(deed, [(role, placeholder or literal)]) of a logical form; deed 'unknown' for UNKNOWN."""
    if lf.strip() == "UNKNOWN":
        return "unknown", []
    e = _sexpr(lf)
    roles: list[tuple[str, str]] = []
    if e[0] == "lambda":  # ( lambda $1 e ( sequence ( follow ... ) ( guide $1 current ) ) )
        seq = e[3]
        fol = seq[1]
        _person_roles(["lambda", "$1", "e", *fol[1:]], roles)
        roles.append(("destination", "user"))
        return "guide", roles
    head = e[0]
    if head == "sequence":
        _person_roles(e[1][1], roles)
        if len(e) > 2 and e[2][0] == "go":
            roles.append(("destination", e[2][1]))
        return "follow", roles
    if head == "go":
        roles.append(("destination", e[1]))
        return "go", roles
    if head in ("find", "count"):
        _object_roles(e[1], roles)
        return head, roles
    if head == "bring":
        _object_roles(e[1], roles)
        if len(e) > 2:
            if isinstance(e[2], list):
                _person_roles(e[2], roles)
            else:
                roles.append(("source", e[2]))
        return "bring", roles
    if head == "put":
        _object_roles(e[1], roles)
        roles.append(("destination", e[2]))
        return "put", roles
    if head in ("follow", "guide"):
        _person_roles(e[1], roles)
        if len(e) > 2 and isinstance(e[2], str) and e[2] != "UNKNOWN":
            roles.append(("destination", e[2]))
        return head, roles
    if head == "pour":
        return "pour", roles
    if head == "say":
        what = e[1]
        if len(e) > 2:
            _person_roles(e[2], roles)
        if isinstance(what, str):
            return "tell", roles
        if what[0] == "answer":
            return "answer", roles
        if what[0] == "count":
            body = _flatten(_lambda_body(what[1]))
            if any(isinstance(p, list) and p[0] == "person" for p in body):
                _person_roles(what[1], roles)
            else:
                _object_roles(what[1], roles)
            return "count", roles
        inner = _flatten(_lambda_body(what))
        if any(isinstance(p, list) and p[0] == "person" for p in inner):
            kind = next((p[0] for p in inner if isinstance(p, list) and p[0] in ("name", "pose", "gender")), "name")
            _person_roles(["lambda", "$1", "e", *[p for p in inner if not (isinstance(p, list) and p[0] in
                                                                            ("name", "pose", "gender"))]], roles)
            return f"person_{kind}", roles
        _object_roles(what, roles)
        return "which", roles
    return head, roles


# ---- the paraphrase's entities ------------------------------------------------------------------------------

class Arena:
    """The GPSR 2018 arena's names by class, to find what a paraphrase names."""

    def __init__(self, gpsr_dir: Path):
        self.places, self.rooms, self.objects, self.names, self.categories = set(), set(), set(), set(), {}
        for room in ET.parse(gpsr_dir / "locations.xml").getroot().iter("room"):
            r = normalize_name(room.get("name"))
            self.rooms.add(r)
            self.places.add(r)
            for loc in room.iter("location"):
                self.places.add(normalize_name(loc.get("name")))
        singular = {"cutlery": "cutlery", "containers": "container", "drinks": "drink", "food": "food",
                    "fruits": "fruit", "snacks": "snack", "tableware": "tableware", "toiletries": "toiletry"}
        for cat in ET.parse(gpsr_dir / "objects.xml").getroot().iter("category"):
            c = normalize_name(cat.get("name"))
            self.categories[c] = singular.get(c, c)
            self.categories[singular.get(c, c)] = singular.get(c, c)
            for o in cat.iter("object"):
                self.objects.add(normalize_name(o.get("name")))
        for n in ET.parse(gpsr_dir / "names.xml").getroot().iter("name"):
            if (n.text or "").strip():
                self.names.add(normalize_name(n.text))

    def mentions(self, text: str) -> dict[str, list[str]]:
        """The entities a paraphrase names, per class, in order (longest names first; typos are not found)."""
        words = normalize_name(text.replace(",", " ").replace(".", " ")).split()
        out: dict[str, list[str]] = {"place": [], "object": [], "category": [], "name": [], "gesture": []}
        self.cues = []  # for each place named: the word before it ("to", "from", "on" ...)
        last_place_end = -1
        i = 0
        while i < len(words):
            for n in (3, 2, 1):
                ph = " ".join(words[i:i + n])
                cls = None
                if ph in self.places:
                    cls, val = "place", ph
                elif ph in self.objects:
                    cls, val = "object", ph
                elif ph.rstrip("s") in self.objects and len(ph) > 3:
                    cls, val = "object", ph.rstrip("s")
                elif ph in self.names:
                    cls, val = "name", ph
                elif ph in self.categories:
                    cls, val = "category", self.categories[ph]
                if cls:
                    joined = cls == "place" and last_place_end == i and out["place"]
                    if joined:
                        out["place"].pop()  # "the kitchen counter": the second names it, after the first's word
                    out[cls].append(val)
                    if cls == "place":
                        last_place_end = i + n
                        # the preposition before it, past articles and a word or two ("on the high chair")
                        k = i - 1
                        while k >= 0 and i - k <= 3 and words[k] not in _PREPOSITIONS:
                            k -= 1
                        if not joined:
                            self.cues.append(words[k] if k >= 0 and i - k <= 3 else "")
                    i += n
                    break
            else:
                i += 1
        g = gesture_of(text)
        if g:
            out["gesture"].append(g)
        return out


def gesture_of(text: str) -> str:
    """The gesture a paraphrase names (read independently of the parser's word lists)."""
    t = text.lower()
    if re.search(r"\bwav", t):
        return "waving"
    point = re.search(r"\bpoint", t)
    left, right = re.search(r"\bleft\b", t), re.search(r"\bright\b", t)
    if point:
        return "pointing left" if left else "pointing right" if right else "pointing"
    if re.search(r"\b(arm|hand)s?\b", t):
        return "raising left arm" if left else "raising right arm" if right else "raising arm"
    return ""


_CLASS = {"<room>": "place", "<location>": "place", "<object>": "object", "<category>": "category",
          "<name>": "name", "<gesture>": "gesture"}


_TO_CUES = {"to", "into", "onto", "towards", "toward"}
_PREPOSITIONS = _TO_CUES | {"from", "in", "on", "at", "by", "near", "inside", "off", "of", "out", "beside", "under",
                            "behind", "above", "over", "with"}


def fill(roles: list[tuple[str, str]], mentions: dict[str, list[str]], cues: list[str] | None = None,
         head: str = "") -> dict[str, str]:
    """Role -> the entity the paraphrase names for it (placeholders of a class take that class's mentions in
    order; literals such as "user" stay). Placeholders the paraphrase does not name are left out. When fewer
    places are named than the form has, the word before each named place says whether it is where to ("to the
    sofa") or where something is ("from the sofa", "in the kitchen")."""
    left = {k: list(v) for k, v in mentions.items()}
    out: dict[str, str] = {}
    places = [(r, ph) for r, ph in roles if _CLASS.get(ph) == "place"]
    informative = cues is not None and any(c in _TO_CUES for c in cues) and any(c not in _TO_CUES for c in cues) \
        and any(r == "destination" for r, _ in places)
    if cues is not None and 0 < len(left["place"]) and (len(left["place"]) < len(places) or informative):
        pairs = list(zip(left["place"], cues))
        chosen: dict[int, str] = {}
        for name, cue in pairs:
            to = cue in _TO_CUES or (head == "put" and len(pairs) == 1 and cue in ("on", "in", "inside", "onto", "into"))
            idx = next((k for k, (r, _) in enumerate(places) if k not in chosen and (r == "destination") == to), None)
            if idx is None:
                idx = next((k for k in range(len(places)) if k not in chosen), None)
            if idx is not None:
                chosen[idx] = name
        for k, name in chosen.items():
            out[places[k][0]] = name
        left["place"] = []
    for role, ph in roles:
        cls = _CLASS.get(ph)
        if cls is None:
            if not ph.startswith("<"):
                out.setdefault(role, normalize_name(ph))
            continue
        if left.get(cls) and role not in out:
            out[role] = left[cls].pop(0)
    return out


# ---- the parse ------------------------------------------------------------------------------------------------

_TELL = {"time", "day", "tomorrow", "date", "joke", "yourself"}


def predicted_frame(r) -> tuple[str, dict[str, str]]:
    """(deed, role -> value) of a ParseOutcome, in the logical forms' terms."""
    parts = r.parts or [r]
    roles: dict[str, str] = {}
    # a pick and then a hand-over or a put of it ("get the fork and give it to me") is the one deed bring / put
    for k in range(len(parts) - 1):
        a, b = parts[k], parts[k + 1]
        if a.intent == "pick" and b.intent in ("give", "bring", "place") and a.slots.get("object"):
            merged = dict(b.slots)
            for key in ("object", "color", "source", "superlative", "category", "relation", "reference"):
                if a.slots.get(key) and not merged.get(key):
                    merged[key] = a.slots[key]
            intent = "place" if b.intent == "place" else "bring"
            parts = parts[:k] + [type(b)(text=b.text, outcome=b.outcome, intent=intent, slots=merged)] + parts[k + 2:]
            break
    main = None
    for p in parts:
        if p.intent == "navigate" and len(parts) > 1:
            loc = p.slots.get("location")
            if loc:
                roles.setdefault("via", loc)
            continue
        main = p
    if main is None:
        main = parts[-1]
    it, s = main.intent, main.slots
    if it == "navigate":
        deed = "go"
    elif it == "place":
        deed = "put"
    elif it in ("bring", "find", "follow", "guide", "answer"):
        deed = it
    elif it == "give":
        deed = "bring"
    elif it == "tell":
        about = s.get("about", "")
        deed = "tell" if about in _TELL else "count" if about == "count" else "which" if about == "which" else \
            "find" if about == "where" else f"person_{about}" if about in ("name", "pose", "gender") else "tell"
    elif it == "find_person":
        deed = "find_person"
    else:
        deed = it or "none"
    # person roles
    for role in ("recipient", "target", "person"):
        v = s.get(role)
        if v and v != "user" and not (role == "target" and it in ("place", "look_at")):
            roles.setdefault("person", v)
    for k in ("recipient_location", "person_location"):
        if s.get(k):
            roles.setdefault("person_place", s[k])
    if it in ("follow", "guide", "find_person") and s.get("source"):
        roles.setdefault("person_place", s["source"])
    for k in ("recipient_gesture", "target_gesture", "person_gesture"):
        if s.get(k):
            roles.setdefault("gesture", s[k])
    if it in ("bring", "place", "find", "tell") and s.get("source"):
        roles["source"] = s["source"]
    if s.get("object"):
        roles["object"] = s["object"]
    if s.get("category"):
        roles["category"] = s["category"]
    if s.get("reference"):
        roles["reference"] = s["reference"]
    if it == "place" and s.get("target"):
        roles["destination"] = s["target"]
    if s.get("destination"):
        roles["destination"] = s["destination"]
    if it == "navigate" and s.get("location"):
        roles["destination"] = s["location"]
    if it in ("follow", "guide") and s.get("destination") == "user":
        roles["destination"] = "user"
    return deed, roles


def same_deed(gold: str, pred: str) -> bool:
    return gold == pred or (gold, pred) in {("count", "count"), ("find", "find")}


def roles_right(gold: dict[str, str], pred: dict[str, str]) -> tuple[bool, str]:
    """Every named placeholder in the right role (a place said on the way may stand for where things are)."""
    for role, want in gold.items():
        have = pred.get(role)
        if have is None and role in ("source", "person_place") and pred.get("via") == want:
            continue
        if have is None and role == "category":
            continue  # "the items": named as generic objects; the category is any
        if have != want:
            return False, f"{role}: {have!r} != {want!r}"
    return True, ""
