"""Whole tasks as people say them: who (people by name or description), what (objects by name, category,
superlative, relation), where, questions and telling, and how clauses compose ("find Robin near the tv and give
her the sponge", "go to the kitchen, find a sitting person and answer their question", "meet Alex at the sofa and
follow them to the office").

The words live in the domain file's `tasks` section; this module is the structure: tag the words, cut the
utterance into clauses, read each clause into a step (a verb and its phrases), merge steps that are one deed
(take + give = bring; meet + tell = tell that person), resolve references against the world (references.py) and
plan (navigate to the person first, then speak or hand over). The template parser handles plain commands; this
one answers when an utterance is a task.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

from rapidfuzz import fuzz, process

from .questions import Answers
from .references import _NUMBER_WORDS, ObjectQuery, PersonQuery, resolve_objects, resolve_people
from .vocabulary import WorldView, normalize_name

__all__ = ["TaskParser", "TaskResult", "Step"]

_DETS = frozenset({"the", "a", "an", "some", "any", "this", "that", "these", "those", "my", "your", "our", "their"})
_TO = frozenset({"to", "into", "onto", "towards", "toward", "over to", "up to", "down to", "back to", "on to", "in to",
                 "for", "to the top of", "onto the top of", "on to the top of"})
_FROM = frozenset({"from", "off", "out of", "off of", "away from", "out from"})
_AT = frozenset({"in", "on", "at", "inside", "near", "by", "beside", "next to", "close to", "within", "of", "around",
                 "on top of", "in front of", "inside of", "located in", "located at", "located on", "over at",
                 "placed on", "placed in", "sitting on", "lying on", "there in", "over by", "is in", "is at", "is on",
                 "are in", "are on", "are at", "standing in", "sitting in", "beside the", "nearby"})
_SEPARATORS = [("and", "then"), ("and", "after", "that"), ("after", "that"), ("and", "also"), ("then",), ("and",),
               (",",), ("afterwards",), ("next",), ("also",), ("plus",), ("so",)]
_SUBORDINATE = [("when", "you", "find"), ("once", "you", "find"), ("after", "you", "find"), ("as", "you"),
                ("while", "you"), ("when", "you"), ("once", "you"), ("after",), ("before",)]
_CUT_WORDS = frozenset(s[0] for s in _SUBORDINATE + _SEPARATORS)
_COLORS = frozenset({"red", "blue", "green", "yellow", "black", "white", "orange", "purple", "pink", "brown", "gray",
                     "grey"})


@dataclass
class Tok:
    """A tagged span of the utterance."""

    kind: str  # verb | place | object | category | thing | name | person | pron | user | gesture | posture |
    #           superlative | relation | topic | pquestion | qword | holding | number | word
    value: str
    words: tuple[str, ...]
    extra: dict = field(default_factory=dict)

    @property
    def text(self) -> str:
        return " ".join(self.words)


@dataclass
class Phrase:
    """An object, a person, the user or a place, as it stands in a clause."""

    kind: str  # obj | person | user | place
    obj: ObjectQuery | None = None
    person: PersonQuery | None = None
    place: str = ""
    prep: str = ""  # for places: the preposition before them
    pronoun: bool = False  # "it", "her": the one mentioned before
    owner: "Phrase | None" = None  # for places: the object or person they locate
    plural: bool = False
    quantity: int = 0  # "three objects": how many
    text: str = ""  # for pronouns: the word said
    room: bool = False  # for places: a room (not furniture)


@dataclass
class Step:
    """One deed of a task."""

    kind: str  # go | meet | find | take | bring | put | give | follow | guide | tell | answer | listed | count | pour
    obj: ObjectQuery | None = None
    obj_ref: bool = False  # "it": the object before
    person: PersonQuery | None = None
    person_ref: bool = False  # "her", "them": the person before
    user: bool = False  # the user is the recipient / the listener / the one followed
    place: str = ""  # go: where; put / bring / follow / guide: where to
    topic: str = ""  # tell: time | day | tomorrow | date | joke | yourself | which | count | where | holding |
    #                  name | pose | gender | gesture
    about: PersonQuery | None = None  # the person a question is about (name, pose, count ...)
    quantity: int = 0  # "find three objects"
    question: str = ""  # listed: the question asked
    unknown: list[str] = field(default_factory=list)  # content words nothing explained
    via: str = ""  # a place said on the way ("go to the kitchen and ...")
    text: str = ""
    fetch: bool = False  # "get the soap from the sink": take it and bring it (to the user unless said)
    lost: bool = False  # an unknown word stands where a role goes ("to Jordan" with no Jordan): no reading
    back: bool = False  # "back", "here": to where the command was given
    go_first: str = ""  # tell: "go to the dining room and tell me what objects are there": go there, then say
    visit: bool = False  # tell about a person found first ("find the person in the office and tell me their name"):
    #                      go to them, come back, then say
    container: ObjectQuery | None = None  # pour: into what


@dataclass
class TaskResult:
    """What the task parser decided (the parser turns it into a ParseOutcome)."""

    outcome: str
    intent: str = ""
    slots: dict = field(default_factory=dict)
    plan: list[dict] = field(default_factory=list)
    reply: str = ""
    quality: float = 1.0
    missing: list[str] = field(default_factory=list)
    choices: list = field(default_factory=list)
    parts: list[tuple[str, dict]] = field(default_factory=list)  # (intent, slots) per deed
    unknown: list[str] = field(default_factory=list)
    task_like: bool = True  # people, descriptions, questions, compositions: more than a plain command
    grounded: bool = False  # a refusal because of what the world says ("I don't see a girl in the kitchen")
    phrase: str = ""  # what it would do, for "did you mean ...?" ("tell you the time")


class TaskParser:
    """Reads tasks against one world. `parse()` gives a TaskResult, or None when the utterance is no task (a
    plain command the template grammar knows better, or nothing at all)."""

    def __init__(self, domain, answers: Answers | None = None):
        self.domain = domain
        self.cfg = domain.get("tasks") or {}
        self.answers = answers or Answers(self.cfg)
        self._static = self._static_lexicon()
        self.pourable = {normalize_name(x) for x in self.cfg.get("pourable") or []}
        self.containers = {normalize_name(x) for x in self.cfg.get("containers") or []}
        self.update_world(WorldView())

    # ---- the words ---------------------------------------------------------------------------------
    def _static_lexicon(self) -> dict[tuple[str, ...], list[tuple[str, str, dict]]]:
        lex: dict[tuple[str, ...], list[tuple[str, str, dict]]] = {}
        c = self.cfg

        def add(phrase: str, kind: str, value: str, **extra) -> None:
            key = _key(phrase)
            if key and (kind, value, extra) not in lex.setdefault(key, []):
                lex[key].append((kind, value, extra))

        for cls, words in (c.get("verbs") or {}).items():
            for w in words:
                add(w, "verb", cls)
        plural = set(c.get("plural_person_nouns") or [])
        for noun, gender in (c.get("person_nouns") or {}).items():
            add(noun, "person", gender or "", plural=noun in plural)
        for w in c.get("person_pronouns") or []:
            add(w, "pron", "person")
        for w in c.get("object_pronouns") or []:
            add(w, "pron", "object")
        for w in c.get("generic_objects") or []:
            add(w, "thing", "", plural=w.endswith("s") or w == "stuff")
        for kind in ("gestures", "postures", "superlatives", "relations", "topics", "person_questions", "categories",
                     "holding"):
            for canon, words in (c.get(kind) or {}).items():
                tag = {"gestures": "gesture", "postures": "posture", "superlatives": "superlative",
                       "relations": "relation", "topics": "topic", "person_questions": "pquestion",
                       "categories": "category", "holding": "holding"}[kind]
                for w in ([canon] if kind in ("gestures", "postures", "superlatives", "categories") else []) + list(words):
                    add(w, tag, canon if kind == "relations" else normalize_name(canon))
        for w in c.get("question_words") or []:
            add(w, "qword", normalize_name(w))
        for w in list(self.domain.get("user_words") or []) + ["me", "us", "myself"]:
            add(w, "user", "user")
        return lex

    def update_world(self, world: WorldView) -> None:
        """Take the parser's current world: its names become words."""
        self.world = world
        lex = {k: list(v) for k, v in self._static.items()}
        syn: dict[str, list[str]] = {}
        for k, v in (self.domain.get("synonyms") or {}).items():
            # a synonym group works both ways: an arena with a "corridor" but no "hallway" hears "hallway" too
            group = [normalize_name(k), *(normalize_name(x) for x in (v or []))]
            for name in group:
                syn.setdefault(name, []).extend(x for x in group if x != name and x not in syn[name])

        rank: dict[tuple[str, ...], list[int]] = {k: [2] * len(v) for k, v in lex.items()}

        def add(phrase: str, kind: str, value: str, prio: int = 0, **extra) -> None:
            """The world's own names first (prio 0), then their synonyms (1), then the domain's words (2):
            "toilet" the arena's fixture before the synonym of bathroom, "water" the drink before a word."""
            key = _key(phrase)
            if not key:
                return
            lst, pr = lex.setdefault(key, []), rank.setdefault(key, [])
            entry = (kind, value, extra)
            if entry in lst:
                return
            k = next((i for i, p in enumerate(pr) if p > prio), len(pr))
            lst.insert(k, entry)
            pr.insert(k, prio)

        rooms = world.rooms
        for r in sorted(rooms):
            add(r, "place", r, room=True)
        for n in world.places:
            add(n, "place", n, room=n in rooms)
        for n in world.furniture:
            add(n, "place", n, room=False)
        for n in world.people:
            add(n, "name", n)
        for o in world.objects.values():
            add(o.kind, "object", o.kind)
            add(_plural(o.kind), "object", o.kind, plural=True)
            if o.color:
                add(f"{o.color} {o.kind}", "object", o.kind, color=o.color)
            if o.name != o.kind:
                add(o.name, "object", o.kind, color=o.color)
            if o.category:
                add(o.category, "category", o.category)
                add(_plural(o.category), "category", o.category)
        heads: dict[str, set[str]] = {}
        for o in world.objects.values():
            words = o.kind.split()
            if len(words) > 1:
                for wd in words:
                    heads.setdefault(wd, set()).add(o.kind)
        for wd, kinds in heads.items():
            if len(kinds) == 1 and len(wd) >= 4 and (wd,) not in lex:
                add(wd, "object", next(iter(kinds)), 1)  # "the tuna": the tuna fish
        # "the table", "the counter": the last word of a piece of furniture's name; one such piece, that one, more
        # than one: the one the rest of the command places (tag)
        fheads: dict[str, list[str]] = {}
        for n in world.furniture:
            if len(n.split()) > 1:
                fheads.setdefault(n.split()[-1], []).append(n)
        self._furniture_heads = {}
        for wd, names in fheads.items():
            if (wd,) in lex or len(wd) < 4:
                continue
            if len(names) == 1:
                add(wd, "place", names[0], 1, room=False)
            else:
                self._furniture_heads[wd] = sorted(names)
        for n in sorted(rooms | set(world.places)):
            for ph in syn.get(n, []):
                add(ph, "place", n, 1, room=n in rooms)
        for n in world.furniture:
            for ph in syn.get(n, []):
                add(ph, "place", n, 1, room=False)
        for o in world.objects.values():
            for ph in syn.get(o.kind, []):
                add(ph, "object", o.kind, 1)
                add(_plural(ph), "object", o.kind, 1, plural=True)
                if o.color:
                    add(f"{o.color} {ph}", "object", o.kind, 1, color=o.color)
        self.lex = lex
        self.max_len = max((len(k) for k in lex), default=1)
        self._known = {w for k in lex for w in k} | _FUNCTION
        self._fuzzy = sorted({w for k in lex for w in k if len(w) >= 4 and w.isalpha()})
        self._repair_cache: dict[str, tuple[str, ...]] = {}

    def is_verb(self, word: str) -> bool:
        """The word alone is a command verb of the domain ("provide", "bring")."""
        return any(kind == "verb" for kind, _, _ in self.lex.get((word,), ()))

    def _repair(self, w: str) -> tuple[str, ...]:
        """A typo of a known word (5+ letters: "cabiinet", "prson"), or two words run together ("tellme")."""
        if w.endswith("'s") and w[:-2] in self._known:
            return (w[:-2],)  # "the living room's name", "Tracy's question"
        if w in self._known or len(w) < 4 or not w.isalpha():
            return (w,)
        if w not in self._repair_cache:
            hit = process.extractOne(w, self._fuzzy, scorer=fuzz.ratio, score_cutoff=84 if len(w) >= 6 else 88)
            if hit is not None and abs(len(hit[0]) - len(w)) <= 2:
                out: tuple[str, ...] = (hit[0],)
            else:
                out = next(((w[:k], w[k:]) for k in range(2, len(w) - 1)
                            if w[:k] in self._known and w[k:] in self._known), (w,))
            self._repair_cache[w] = out
        return self._repair_cache[w]

    def tag(self, words: list[str]) -> list[Tok]:
        """Longest-first tagging of normalized words."""
        ws: list[str] = []
        for w in words:
            ws.extend(self._repair(w))
        for k in range(len(ws) - 1):  # "ask him there name": the homophone people write for "their"
            if ws[k] == "there" and ws[k + 1] in ("name", "names", "question", "questions", "pose", "gender"):
                ws[k] = "their"
        out, i = [], 0
        while i < len(ws):
            for n in range(min(self.max_len, len(ws) - i), 0, -1):
                key = tuple(ws[i:i + n])
                entries = self.lex.get(key)
                if entries:
                    kind, value, extra = entries[0]
                    out.append(Tok(kind, value, key, dict(extra, alts=entries[1:])))
                    i += n
                    break
            else:
                w = ws[i]
                base = self._base(w)
                if base is not None:
                    kind, value, extra = self.lex[(base,)][0]
                    out.append(Tok(kind, value, (w,), dict(extra)))
                else:
                    out.append(Tok("number" if re.fullmatch(r"\d+", w) else "sep" if w == "," else "word", w, (w,)))
                i += 1
        for k in range(1, len(out)):
            if out[k].kind == "verb" and out[k - 1].text in _POSSESSIVES:
                out[k] = Tok("word", out[k].text, out[k].words)  # "their hand", "his way": nouns
        for k, t in enumerate(out):
            if t.kind == "word" and t.text in self._furniture_heads:
                prep = _prep_before(out, k)
                to = prep in _TO or (prep not in _FROM and any(x.kind == "verb" and x.value == "put" for x in out))
                name = self._which_furniture(self._furniture_heads[t.text], out, by_objects=not to)
                if name:
                    out[k] = Tok("place", name, t.words, {"room": False})
        return out

    def _which_furniture(self, names: list[str], toks: list[Tok], by_objects: bool) -> str:
        """Of several pieces of furniture a word may mean ("the table": the kitchen table or the coffee table), the
        one in the room the command names, or (where things are taken from or asked about, not where they go) the
        one every object it names stands on; "" when that says none."""
        w = self.world
        rooms = {t.value for t in toks if t.kind == "place" and t.extra.get("room")}
        here = [n for n in names if w.furniture.get(n) in rooms]
        if len(here) == 1:
            return here[0]
        if rooms or not by_objects:
            return ""
        on = set()
        for t in toks:
            if t.kind == "object":
                on |= {o.on for o in w.objects.values()
                       if o.kind == t.value and (not t.extra.get("color") or o.color == t.extra["color"])}
        under = [n for n in names if n in on]
        return under[0] if len(under) == 1 and on <= set(names) else ""

    def _base(self, w: str) -> str | None:
        """The known word an inflected or possessive one comes from ("meeting" -> meet, "boy's" -> boy)."""
        if len(w) < 4 or not w.replace("'", "").isalpha():
            return None
        cands = []
        if w.endswith("'s"):
            cands.append(w[:-2])
        if w.endswith("ing"):
            cands += [w[:-3], w[:-3] + "e", w[:-4]]
        if w.endswith("es"):
            cands.append(w[:-2])
        if w.endswith("s"):
            cands.append(w[:-1])
        for c in cands:
            e = self.lex.get((c,))
            if e and (e[0][0] in ("verb", "person", "name", "object", "thing", "category") or w.endswith("'s")):
                return c
        return None

    # ---- parse ---------------------------------------------------------------------------------------
    def parse(self, words: list[str], context=None) -> TaskResult | None:
        """Read a task from normalized words (fillers already removed). None: not a task."""
        toks = self.tag(words)
        listed = self.answers.listed(" ".join(w for w in words if w != ","))
        if listed is not None:
            q, a = listed
            return TaskResult("act", "answer", {"question": q}, [{"action": "say", "text": a}], a,
                              parts=[("answer", {"question": q})])
        clauses, moved = self._clauses(toks)
        read = [self._read(c) for c in clauses]
        for k in moved:  # "put the coke on the shelf after you get it from the bedroom": "it" is the coke
            if read[k] is not None and read[k + 1] is not None:
                _cataphora(read[k], read[k + 1])
        steps = [s for s in read if s is not None]
        if not steps or all(s.kind == "none" for s in steps):
            return None
        found = any(s.kind == "find" for s in steps[:-1])
        before = len(steps)
        steps = self._merge(steps)
        merged = len(steps) < before
        if any(s.kind == "none" for s in steps):
            return None
        for s in steps:
            if s.kind == "answer" and s.person is None and not s.user and \
                    (len(steps) == 1 or "my" in s.text.split()):
                s.user = True  # "answer my question", "answer a question" said alone: the user's
        r = self._decide(steps, context)
        if r is None:
            return None
        # "find the coke in the bedroom and bring it to the shelf": one deed, the coke from there; the templates
        # would search and then fetch it from wherever the world has it
        r.task_like = self._is_task(steps) or (found and not any(s.kind == "find" for s in steps)) or \
            (merged and len(steps) == 1 and (steps[0].kind in ("bring", "put", "give") or steps[0].fetch))
        return r

    def complete(self, intent: str, slots: dict) -> TaskResult:
        """Decide a task intent from its slots (a dialog answer filled one in, or a template matched it)."""
        def person(role: str) -> PersonQuery | None:
            name = str(slots.get(role, "") or "")
            if name == "user":
                return None
            q = PersonQuery(name=name if name in self.world.people else "",
                            gender=slots.get(f"{role}_gender", ""), posture=slots.get(f"{role}_posture", ""),
                            gesture=slots.get(f"{role}_gesture", ""))
            where = slots.get("source" if role == "target" else f"{role}_location", "")
            if where:
                self._locate(q, where)
            return q

        obj = None
        if slots.get("object") or slots.get("category") or slots.get("superlative"):
            obj = ObjectQuery(name=slots.get("object", ""), color=slots.get("color", ""),
                              category=slots.get("category", ""), place=slots.get("source", ""),
                              superlative=slots.get("superlative", ""), rank=int(slots.get("rank") or 1))
        if intent == "guide":
            step = Step("guide", person=person("target"), place=slots.get("destination", ""))
        elif intent == "find_person":
            step = Step("meet", person=person("target"))
        elif intent == "tell":
            about = PersonQuery(name=slots.get("person", ""), gender=slots.get("person_gender", ""),
                                posture=slots.get("person_posture", ""), gesture=slots.get("person_gesture", ""))
            if slots.get("person_location"):
                self._locate(about, slots["person_location"])
            step = Step("tell", topic=str(slots.get("about", "")), person=person("recipient"), obj=obj,
                        about=None if about.empty else about)
        elif intent == "answer":
            listed = self.answers.listed(str(slots.get("question", ""))) if slots.get("question") else None
            if listed is not None:
                return TaskResult("act", "answer", {"question": listed[0]}, [{"action": "say", "text": listed[1]}],
                                  listed[1], parts=[("answer", {"question": listed[0]})])
            step = Step("answer", person=person("recipient"))
        else:
            return TaskResult("reject", intent, slots, reply="Sorry, I can't do that.")
        return self._decide([step], None)

    def _is_task(self, steps: list[Step]) -> bool:
        """A task: people other than the user, a described object, a question or telling, guiding, a bring to a
        room, or deeds the template grammar cannot compose. Plain commands are left to it."""
        for s in steps:
            if s.kind in ("none",):
                return False
        for s in steps:
            if s.kind in ("tell", "answer", "guide", "count", "listed", "pour", "meet"):
                return True
            if s.person is not None or s.person_ref:
                return True
            if s.obj is not None and (s.obj.described or s.obj.category or (not s.obj.name and not s.obj_ref)):
                return True
            if s.kind in ("bring", "put", "take") and s.place and s.place in self.world.rooms and \
                    s.place not in self.world.furniture:
                return True
            if s.quantity:
                return True
        return len(steps) > 1 and any(s.kind in ("find",) for s in steps[1:])

    # ---- clauses --------------------------------------------------------------------------------------
    def _clauses(self, toks: list[Tok]) -> tuple[list[list[Tok]], list[int]]:
        """Cut at separators ("and", ",", "then"), before subordinate clauses ("as you look for ...") and before
        a purpose ("go to the microwave to give ..."), where what follows can stand as a clause. In the order of
        the deeds: "A after you B", "A when you B", "before B, A" are B then A. Also: the indices of the clauses
        moved in front of the one they followed (their pronouns may point forward)."""
        out: list[list[Tok]] = [[]]
        first: set[int] = set()  # clauses that happen before the one said before them
        texts = [t.text for t in toks]
        k = 0
        while k < len(toks):
            cut = None
            if texts[k] in _CUT_WORDS:
                for s in _SUBORDINATE + _SEPARATORS:
                    if tuple(texts[k:k + len(s)]) == s:
                        cut = len(s)
                        break
            if cut is None and toks[k].text == "to" and k + 1 < len(toks) and toks[k + 1].kind == "verb" and \
                    any(t.kind == "verb" for t in out[-1]):
                cut = 1
            said = out[-1]
            if cut is None and toks[k].kind == "verb" and said and \
                    (any(t.kind == "verb" for t in said) or (any(t.kind in ("name", "person", "object") for t in said)
                                                             and said[-1].kind == "place")) and \
                    said[-1].kind in ("place", "name", "object", "category", "thing", "person", "pron", "user"):
                out.append([])  # "go to the bedroom find a girl": a new verb after a whole phrase
                out[-1].append(toks[k])
                k += 1
                continue
            # ", who's at the cabinet": a relative clause stays with its person
            nxt = texts[k + 1] if k + 1 < len(toks) else ""
            said_someone = any(t.kind in ("name", "person") for t in out[-1])
            rel = texts[k] == "," and bool(out[-1]) and (
                (nxt in ("who", "who's", "whos", "which", "that", "that's", "where") and
                 (out[-1][-1].kind in ("name", "person", "object", "thing", "category") or said_someone)) or
                (nxt in ("over", "at", "in", "by", "near") and said_someone and out[-1][-1].kind in ("name", "person")))
            bare = bool(out[-1]) and all(t.kind == "verb" or (t.kind == "word" and t.text in _LEADING)
                                         for t in out[-1])
            if cut is not None and out[-1] and not rel and not (bare and texts[k] == "and") and \
                    (toks[k].text == "," or self._clause_like(toks[k + cut:])):
                if texts[k] in ("after", "when", "once") and (texts[k + 1:k + 2] == ["you"] or
                                                              toks[k + 1:k + 2] and toks[k + 1].kind == "verb"):
                    first.add(len(out))
                out.append([])
                k += cut
                continue
            out[-1].append(toks[k])
            k += 1
        clauses = [[t for t in c if t.kind != "sep"] for c in out]
        if len(clauses) > 1 and clauses[0][:1] and clauses[0][0].text == "before" and 1 not in first:
            first.add(1)  # "before you go to the kitchen, bring me the apple"
            moved_back = True
        else:
            moved_back = False
        moved = []
        for k in sorted(first):
            if 0 < k < len(clauses) and clauses[k] and clauses[k - 1]:
                clauses[k - 1], clauses[k] = clauses[k], clauses[k - 1]
                if not moved_back:
                    moved.append(k - 1)
        keep = [k for k, c in enumerate(clauses) if any(t.kind != "sep" for t in c)]
        return [clauses[k] for k in keep], [keep.index(k) for k in moved if k in keep and k + 1 in keep]

    @staticmethod
    def _clause_like(rest: list[Tok]) -> bool:
        for t in rest[:5]:
            if t.kind in ("verb", "qword", "topic"):
                return True
            if t.kind == "word" and t.text in _LEADING:
                continue
            if t.kind == "pron" and t.value == "person":
                continue
            return False
        return False

    # ---- one clause -------------------------------------------------------------------------------------
    def _phrases(self, toks: list[Tok]) -> list[Phrase]:
        """The clause's objects, people, the user and places, with descriptors folded in: superlatives and
        relations into objects, gestures, postures and gender words into people; places get their preposition
        and the phrase they locate."""
        out: list[Phrase] = []
        sup, rank, rel = "", 1, ""
        pend: dict[str, str] = {}
        last: Phrase | None = None  # the object or person a following place belongs to
        for i, t in enumerate(toks):
            prev = toks[i - 1] if i else None
            if t.kind == "superlative":
                sup = t.value
                j = i - 1
                while j >= 0 and toks[j].kind == "word" and toks[j].text in _DETS | {"most", "the"}:
                    j -= 1
                rank = int(toks[j].value) if j >= 0 and toks[j].kind == "number" else 1
                nxt = next((x for x in toks[i + 1:i + 4] if x.kind in ("object", "thing", "category")), None)
                if nxt is None:
                    if last is not None and last.kind == "obj" and not last.obj.superlative and not last.pronoun:
                        last.obj.superlative, last.obj.rank = sup, max(rank, last.obj.rank)
                    else:
                        last = Phrase("obj", obj=ObjectQuery(superlative=sup, rank=rank))
                        out.append(last)
                    sup, rank = "", 1
            elif t.kind == "relation":
                nxt = next((x for x in toks[i + 1:] if x.kind in ("object", "place", "thing", "category")), None)
                target = last if last is not None and last.kind == "obj" else None
                if nxt is not None and nxt.kind == "place":
                    if t.value in ("left_of", "right_of"):
                        # "the object to the left of the bar": the leftmost one there
                        if target is None or target.obj.superlative:
                            target = Phrase("obj", obj=ObjectQuery())
                            out.append(target)
                        target.obj.superlative = "leftmost" if t.value == "left_of" else "rightmost"
                        last = target
                    # "on top of the table": where it is (the place then takes it)
                elif nxt is not None:
                    if target is None:
                        target = Phrase("obj", obj=ObjectQuery())
                        out.append(target)
                        last = target
                    rel = t.value
            elif t.kind in ("object", "thing", "category"):
                q = ObjectQuery(name=t.value if t.kind == "object" else "",
                                category=t.value if t.kind == "category" else "", color=t.extra.get("color", ""))
                if prev is not None and prev.kind == "word" and prev.text in _COLORS:
                    q.color = prev.text
                if sup:
                    q.superlative, q.rank = sup, rank
                    sup, rank = "", 1
                plural = bool(t.extra.get("plural"))
                if rel and last is not None and last.kind == "obj":
                    last.obj.relation, last.obj.reference = rel, q
                    rel = ""
                    continue
                if last is not None and last.kind == "obj" and not last.pronoun and t.kind != "thing" and \
                        not last.obj.name and not last.obj.category and not last.obj.relation and \
                        prev is not None and prev.kind in ("thing", "superlative"):
                    last.obj.name, last.obj.category = q.name, q.category  # "the biggest drink"
                    continue
                if t.kind == "thing" and last is not None and last.kind == "obj" and prev is not None and \
                        prev.kind in ("object", "category") and last.obj.name:
                    continue  # "the coke object"
                last = Phrase("obj", obj=q, plural=plural)
                if prev is not None and prev.kind == "number":
                    last.plural = True
                    last.obj.rank = max(last.obj.rank, 1)
                    out.append(last)
                    out[-1].obj = q
                    last.quantity = int(prev.value)
                    continue
                out.append(last)
            elif t.kind == "pron":
                nxt = toks[i + 1] if i + 1 < len(toks) else None
                if nxt is not None and nxt.kind in ("object", "thing", "category", "person") and t.text in _DETS:
                    continue  # "that melon", "this bowl": a determiner
                if t.text in ("that", "which", "who", "this") and last is not None:
                    continue  # "the object that is ...", "the person who is ..."
                is_person = t.value == "person"
                same = next((ph for ph in reversed(out) if ph.kind == "person" and not ph.pronoun), None)
                if is_person and same is not None and t.text in ("she", "he", "they", "she's", "he's", "they're", "him",
                                                                 "her", "them", "hes", "shes", "theyre"):
                    last = same  # the same person, said again
                    continue
                last = Phrase("person" if is_person else "obj", pronoun=True,
                              person=PersonQuery() if is_person else None, obj=None if is_person else ObjectQuery())
                last.text = t.text
                out.append(last)
            elif t.kind in ("name", "person"):
                if t.kind == "person" and prev is not None and prev.text in ("and", "then", ",") and \
                        t.text not in _BARE_PEOPLE:
                    continue  # "and men wave": a misheard "then", not a person (the word stays unexplained)
                p = PersonQuery(name=t.value if t.kind == "name" else "", gender=t.value if t.kind == "person" else "")
                if last is not None and last.kind == "person" and not last.pronoun and t.kind == "person" and \
                        not last.person.name and (prev is not None and prev.kind in ("gesture", "posture", "place")
                                                  or not last.person.gender):
                    last.person.gender = p.gender or last.person.gender  # "the person ... a girl"
                    continue
                for k, v in pend.items():
                    setattr(p, k, v)
                pend = {}
                last = Phrase("person", person=p, plural=bool(t.extra.get("plural")))
                out.append(last)
            elif t.kind in ("gesture", "posture"):
                tgt = next((ph for ph in reversed(out) if ph.kind == "person"), None)
                if tgt is not None and not getattr(tgt.person, t.kind):
                    setattr(tgt.person, t.kind, t.value)
                else:
                    pend[t.kind] = t.value
            elif t.kind == "user":
                out.append(Phrase("user"))
            elif t.kind == "place":
                if i + 1 < len(toks) and toks[i + 1].kind == "place":
                    continue  # "the kitchen counter", "the bathroom sink": the second names it, the first says where
                ph = Phrase("place", place=t.value, prep=_prep_before(toks, i - 1 if prev is not None and
                                                                       prev.kind == "place" else i), owner=last)
                ph.room = bool(t.extra.get("room"))
                out.append(ph)
        if pend and (any(ph.kind == "person" for ph in out) or not any(ph.kind == "obj" for ph in out)):
            # "a sitting person", "someone raising their left arm"; but "the items sitting on the table" is no one
            tgt = next((ph for ph in reversed(out) if ph.kind == "person"), None)
            if tgt is None:
                tgt = Phrase("person", person=PersonQuery())
                out.append(tgt)
            for k, v in pend.items():
                if not getattr(tgt.person, k):
                    setattr(tgt.person, k, v)
        if sup:
            out.append(Phrase("obj", obj=ObjectQuery(superlative=sup, rank=rank)))
        return out

    def _read(self, clause: list[Tok]) -> Step | None:
        """A clause -> a step: its verb (or question) and what the phrases are to it."""
        verbs = [t for t in clause if t.kind == "verb"]
        lead = [t for t in clause if not (t.kind == "word" and t.text in _LEADING)]
        qw = next((t for t in clause if t.kind == "qword" and t.value in ("how many", "number of")), None) or \
            next((t for t in clause if t.kind == "qword" and (t.value in ("how many", "number of", "how much") or
                                                              (lead and t is lead[0]) or
                                                              (len(lead) > 1 and t is lead[1] and lead[0].kind == "verb"))),
                  None)
        phrases = self._phrases(clause)
        objs = [p for p in phrases if p.kind == "obj"]
        people = [p for p in phrases if p.kind == "person"]
        users = [p for p in phrases if p.kind == "user"]
        places = [p for p in phrases if p.kind == "place"]
        for a, b in zip(places, places[1:]):
            if b.room and not a.room and self.world.furniture.get(a.place) == b.place and b.prep not in _TO and \
                    b.prep not in _FROM:
                places.remove(b)  # "on the desk in the office": the room only says where the desk is
                break
        topic = next((t.value for t in clause if t.kind in ("topic", "pquestion", "holding")), "")
        if topic == "name" and not any(t.kind in ("person", "name", "pron") for t in clause) and \
                any(t.kind in ("thing", "object", "category", "superlative") for t in clause):
            topic = "which"  # "tell me the name of the largest item"
        numbers = [int(t.value) for t in clause if t.kind == "number"]
        unknown = [t.text for t in clause if t.kind == "word" and t.text not in _FUNCTION]
        lost = any(t.kind == "word" and t.text not in _FUNCTION and k > 0 and
                   (clause[k - 1].kind == "verb" or clause[k - 1].text in _ROLE_PREPS or
                    (k > 1 and clause[k - 1].text in _DETS and clause[k - 2].text in _ROLE_PREPS))
                   for k, t in enumerate(clause))
        vclass = verbs[0].value if verbs else ""
        if any(t.text in ("go with", "come with", "walk with") for t in verbs):
            unknown.append("with")  # going with someone: following them or leading them? ask
        fetch = vclass == "fetch"
        vclass = "take" if fetch else vclass
        # "go find", "go get", "go tell", "find and follow": the second verb says what
        gap = clause.index(verbs[1]) - clause.index(verbs[0]) if len(verbs) > 1 else 0
        if len(verbs) > 1 and (vclass in ("go", "meet", "find") or (gap == 1 and fetch) or
                               (gap == 2 and clause[clause.index(verbs[0]) + 1].text == "and")) \
                and verbs[1].value not in ("go",) and clause.index(verbs[1]) - clause.index(verbs[0]) <= 2:
            vclass = verbs[1].value
            fetch = vclass == "fetch"
            vclass = "take" if fetch else vclass
        # a pronoun after an object verb is the object ("bring them to me", "give them to Alex"), after a person
        # verb the person
        for p in list(people):
            if p.pronoun and not objs and (vclass in ("take", "bring", "put") or
                                           (vclass == "give" and (len(people) > 1 or users))):
                people.remove(p)
                p.kind, p.obj, p.person = "obj", ObjectQuery(), None  # the places it owns now belong to the object
                objs.append(p)
        step = Step("none", unknown=unknown, text=" ".join(t.text for t in clause), fetch=fetch, lost=lost)
        if vclass == "answer" or (vclass == "tell" and verbs[0].text == "ask" and not topic and not objs):
            topic = "question"  # "answer what they ask", "ask him something"
        if vclass == "take" and people and not objs and not users and not any(p.kind == "place" and p.prep in _TO
                                                                             for p in places):
            vclass = "meet"  # "get a girl": go and find her
        if topic in ("count",) or (qw is not None and qw.value in ("how many", "number of", "how much")):
            step.kind, step.topic = "tell", "count"
        elif topic == "holding":
            step.kind, step.topic = "tell", "holding"
        elif qw is not None and not verbs or (qw is not None and vclass in ("tell", "find", "go", "meet", "count")
                                               and topic in ("name", "pose", "gender", "gesture", "")):
            step.kind = "tell"
            step.topic = topic or ("where" if qw.value in ("where", "where is", "where are") else
                                   "name" if qw.value in ("who", "whos", "who's") else "which")
        elif vclass and topic in ("time", "day", "tomorrow", "date", "joke", "yourself") and \
                vclass in ("go", "meet", "find", "take", "give", "bring"):
            step.kind, step.topic = "tell", topic  # "come up with a joke", "find the time"
        elif vclass:
            step.kind = vclass
        elif topic:
            step.kind, step.topic = "tell", topic
        else:
            if people or objs or places:
                step.kind = "mention"  # a phrase alone ("The person in the bathroom raising their arm, ...")
            else:
                return None
        if topic == "result" and any(t.kind == "topic" and t.value == "question" for t in clause):
            topic = "question"  # "give the answer to a question"
        if vclass in ("find", "meet") and topic in ("name", "pose", "gender", "gesture"):
            step.kind, step.topic = "tell", topic  # "identify the pose of the person in the living room"
        if topic == "question" and step.kind in ("tell", "answer", "meet", "find", "none", "mention", "go", "give",
                                                "bring"):
            step.kind, step.topic = "answer", ""
            if step.person is None and people:
                step.person, step.person_ref = people[0].person, people[0].pronoun
        if step.kind == "tell" and not step.topic:
            step.topic = topic or ("which" if objs and objs[0].obj.described else
                                   "where" if objs else "")
        if step.kind in ("find", "take", "put", "bring", "give", "meet", "guide", "follow", "count") and \
                not (objs or people or places or users or topic or numbers):
            return Step("none")  # a verb alone ("take a look", "find"): the templates ask what
        if step.kind in ("meet", "find", "go") and users and not people and not objs:
            return Step("none")  # "greet me", "come to me": the templates' commands
        said_of = any(t.kind == "pquestion" and set(t.words) & _PERSON_PRONOUNS for t in clause)
        if step.kind == "tell" and step.topic in ("name", "pose", "gender", "gesture") and not people and \
                not places and not step.via and said_of:
            step.person_ref = True  # "(find the person in the office and) tell me their name": the one said before
        elif step.kind == "tell" and step.topic == "name" and not people and not places and not step.via:
            if not any("there" in t.words for t in clause):
                return Step("none")  # "who are you": not about anyone in the home
            step.about = PersonQuery()  # "(go to the living room and) tell me who is there": the place before
        # verbs that take a person or an object, by what they got
        if step.kind == "go" and people and not objs:
            with_them = any(t.text == "with" for t in clause) and people[0].pronoun
            step.kind = "follow" if with_them else "meet"  # "go to the sink with them"
        elif step.kind == "go" and objs and not people and any(t.text == "with" for t in clause):
            step.kind = "put"  # "go to the dishwasher with the pringles": take them there
        if step.kind == "find":
            if people and not objs:
                step.kind = "meet"
            elif places and not objs and not people:
                step.kind = "go"  # "find the bedroom"
        if step.kind in ("take", "bring") and people and not objs and not users and verbs and \
                _direct_object(clause, verbs[0], people[0]):
            step.kind = "guide"  # "take Robin to the kitchen" (but "deliver to Jordan" is a delivery)
        if step.kind == "count":
            step.kind, step.topic = "tell", "count"
        if step.kind == "tell" and step.topic == "count" and objs and objs[0].obj is not None and \
                objs[0].obj.superlative:
            step.topic = "which"  # "count the three biggest objects": which they are
        if step.kind == "guide" and users and objs and not people:
            step.kind, step.topic = "tell", "which" if objs[0].obj and objs[0].obj.described else "where"  # "show me"
        # roles
        if objs:
            o = objs[0]
            if len(objs) > 1 and o.pronoun and step.kind == "give":
                o = objs[1]
            step.obj, step.obj_ref = (o.obj or ObjectQuery()), o.pronoun
            if o.quantity and step.kind in ("find", "take", "bring"):
                step.quantity = o.quantity
        if people:
            p = next((x for x in people if not x.pronoun), people[0])
            step.person, step.person_ref = p.person, p.pronoun
        step.user = bool(users)
        pour = self._pouring(clause, objs, vclass)
        if pour is not None:
            step.kind, step.obj, step.obj_ref, step.container = "pour", pour[0], False, pour[1]
            objs = [o for o in objs if o.obj is pour[0]]
        used = [o for o in objs if not o.pronoun]
        if len(used) > 1 and step.kind not in ("pour",):
            step.unknown.append(used[1].obj.name or used[1].obj.category or "object")  # a second object: unsure
        if step.kind == "tell" and step.topic in ("name", "pose", "gender", "gesture") and not people and places:
            about = PersonQuery()
            self._locate(about, places[0].place)  # "who is in the kitchen"
            step.about = about
            places = places[1:]
        if step.topic in ("count", "name", "pose", "gender", "gesture") and people:
            step.about, step.person, step.person_ref = people[0].person, None, False
            if people[0].pronoun:
                step.about = None
                step.person_ref = step.kind == "tell" and step.topic != "count"  # "what is he doing": who was said
        if step.kind == "tell" and step.topic in ("pose", "gender", "gesture") and step.about is None and \
                not step.person_ref and not places and not step.via:
            return Step("none")  # "what are you doing": not about anyone in the home
        if step.kind in ("tell",) and step.topic in ("count",) and step.obj is None and step.about is None:
            step.about = PersonQuery() if any(t.kind == "person" for t in clause) else None
        if step.kind == "tell" and step.topic in ("which",) and numbers and step.obj is not None and \
                step.obj.rank == 1 and step.obj.superlative:
            step.obj.rank = numbers[0]
        if step.kind in ("guide", "bring", "take", "follow", "go") and not places and \
                any(t.text in ("back", "here", "return") for t in clause):
            step.back = True  # "escort her back", "bring him here": to where the command was given
            if step.kind == "guide":
                step.place = "user"
        if step.kind == "put" and not any(pl.prep in _TO for pl in places) and step.obj is not None and \
                step.obj.relation in ("next_to", "left_of", "right_of", "behind", "in_front_of", "on_top_of") and \
                step.obj.reference is not None and step.obj.reference.name:
            # "put the apple next to the phone (on the coffee table)": it goes onto what the phone stands on
            ref = step.obj.reference
            on = {o.on for o in self.world.objects.values() if o.kind == ref.name and
                  (not ref.color or o.color == ref.color) and o.on in self.world.furniture}
            where = next(iter(on)) if len(on) == 1 else ""
            if where and all(pl.place in (where, self.world.furniture[where]) for pl in places):
                step.place, places = where, []
                step.obj = replace(step.obj, relation="", reference=None)
        # places: where to, and where things and people are
        for pl in places:
            owner = pl.owner
            if pl.prep in _TO and step.kind == "meet" and step.person is not None and \
                    not (step.person.room or step.person.location):
                self._locate(step.person, pl.place)  # "go to the baby chair where Hayden is"
                continue
            if pl.prep in _TO and not (step.kind in ("meet", "find") and owner is not None):
                if not step.place and not (pl.prep == "for" and step.kind not in ("go",)):
                    step.place = pl.place
                    continue
            if owner is not None and owner.kind == "person" and owner.person is not None:
                if not (owner.person.room or owner.person.location):
                    self._locate(owner.person, pl.place)
                    continue
            if owner is not None and owner.kind == "obj" and owner.obj is not None and not owner.obj.place and \
                    not (step.kind == "put" and pl.prep in ("on", "onto", "in", "into", "on top of", "inside", "")
                         and (owner.obj.place or step.via or pl is places[-1] and len(places) == 1)):
                owner.obj.place = pl.place
                continue
            before_all = not any(phrases.index(x) < phrases.index(pl) for x in phrases if x.kind in ("obj", "person",
                                                                                                     "user"))
            if step.kind in ("put", "go", "guide", "follow", "bring") and not step.place and not \
                    (before_all and step.kind != "go") and \
                    (pl.prep in ("", "on", "onto", "in", "into", "on top of", "inside", "at") or step.kind == "go"):
                if step.kind != "bring" or pl.prep in ("", "on", "onto", "into", "at"):
                    step.place = pl.place
                    continue
            # said before anything it could belong to ("In the kitchen, find ..."): where it all happens
            if not step.via:
                step.via = pl.place
        return step

    def _pouring(self, clause: list[Tok], objs: list[Phrase], vclass: str):
        """(what, into what) when the clause pours: "pour the cereal into the bowl", "put some cereal in the
        bowl", "fill a bowl with milk"; None otherwise."""
        if vclass not in ("pour", "put") or not objs:
            return None
        stuff = [o for o in objs if o.obj is not None and o.obj.name in self.pourable]
        holders = [o for o in objs if o.obj is not None and (o.obj.name in self.containers or o.pronoun)]
        if not stuff or (vclass != "pour" and not holders):
            return None
        what = stuff[0]
        into = next((h for h in holders if h is not what and objs.index(h) > objs.index(what)), None)
        if into is None and vclass == "pour":
            into = next((h for h in holders if h is not what), None)  # "fill the bowl with cereal"
        if into is not None and vclass != "pour" and not any(t.text in ("in", "into", "inside") for t in clause):
            return None  # "put the milk on the bowl" is no pouring
        if into is None:
            return (what.obj, None) if vclass == "pour" else None
        return what.obj, (into.obj if not into.pronoun else None)

    def _locate(self, p: PersonQuery, place: str) -> None:
        if place in self.world.rooms and place not in self.world.furniture:
            p.room = place
        else:
            p.location = place

    # ---- composition ------------------------------------------------------------------------------------
    def _merge(self, steps: list[Step]) -> list[Step]:
        """Steps that are one deed become one, until none are left to merge: go + X (X happens there), meet +
        give/tell/answer/follow/guide (to that person), find/take + bring/give/put (that object), follow + go
        (follow them there), a question + "and tell me" (that answer), a phrase alone + the deed it is about."""
        out = list(steps)
        for s in out:
            self._apply_via(s)
        changed = True
        while changed and len(out) > 1:
            changed = False
            for k in range(len(out) - 1):
                after = out[k + 2] if k + 2 < len(out) else None
                unknown = out[k].unknown + out[k + 1].unknown
                merged = self._merge_pair(out[k], out[k + 1], after)
                if merged is not None:
                    merged.unknown = unknown
                    out[k:k + 2] = [merged]
                    changed = True
                    break
        return out

    def _apply_via(self, s: Step) -> None:
        if not s.via:
            return
        if s.person is not None and not (s.person.room or s.person.location):
            self._locate(s.person, s.via)
        elif s.about is not None and not (s.about.room or s.about.location):
            self._locate(s.about, s.via)
        elif s.obj is not None and not s.obj.place and not s.obj_ref:
            s.obj.place = s.via
        else:
            return
        s.via = ""

    def _merge_pair(self, a: Step, b: Step, after: Step | None) -> Step | None:
        uses_person = lambda x: x is not None and (x.person is None or x.person_ref or x.person.empty) and \
            x.kind in ("give", "tell", "answer", "follow", "guide", "bring", "meet")  # noqa: E731
        if a.kind == "mention":
            # "The person in the bathroom raising their arm, please give them the apple"
            if a.person is not None and (b.person is None or b.person_ref) and b.kind not in ("go",):
                b.person, b.person_ref = _merge_person(a.person, b.person), False
                return b
            if a.obj is not None and (b.obj is None or b.obj_ref):
                b.obj, b.obj_ref = a.obj, False
                return b
            if a.via and not b.via:
                b.via = a.via
                self._apply_via(b)
                return b
        if b.kind == "mention" and b.person is not None and a.person is None and \
                a.kind in ("give", "tell", "answer", "bring"):
            a.person, a.person_ref = b.person, False
            return a
        if b.kind == "mention" and b.person_ref and b.person is not None and a.person is not None and \
                (b.person.room or b.person.location):
            # "Give Taylor the pasta. She's at the stove": said about them afterwards, so where they are
            where = b.person.location or b.person.room
            a.person.room = a.person.location = ""
            self._locate(a.person, where)
            return a
        if a.kind == "go" and a.place and b.kind != "go":
            # "go to the kitchen and find a person": the kitchen is where b happens
            if b.kind == "answer" and b.person is None and not b.user:
                b.person = PersonQuery()  # "go to the kitchen and answer a question": someone's there
            b.via = b.via or a.place
            self._apply_via(b)
            if b.via:  # nothing took it: keep going there first
                b.via = ""
                return None
            if b.kind == "tell" and b.person is None:
                b.go_first = a.place  # the answer is said there, where the user sent the robot
            return b
        if a.kind == "meet" and a.person is not None and b.kind == "go" and b.place:
            if uses_person(after):
                # "look for a girl and navigate to the kitchen to answer her question": she is in the kitchen
                if not (a.person.room or a.person.location):
                    self._locate(a.person, b.place)
                return a
            b.kind, b.person = "follow", a.person  # "meet Morgan at the drawer and go to the bedroom"
            return b
        if a.kind == "meet" and a.person is not None and b.kind == "tell" and \
                b.topic in ("name", "pose", "gender", "gesture") and b.about is None:
            b.about, b.person_ref = a.person, False  # "find the person at the chair and tell me their name"
            b.visit = True
            return b
        if a.kind == "tell" and not a.topic and a.person is not None and b.kind == "answer" and b.person is None:
            b.person = a.person  # "tell the person lying in the living room to answer the question"
            return b
        if a.kind in ("tell", "answer") and a.person is None and not a.user and b.kind == "meet" and \
                b.person is not None and not b.person_ref:
            a.person = b.person  # "say the time then locate a boy in the dining room": to him
            return a
        if a.kind in ("mention", "find", "take") and a.obj is not None and b.kind == "tell" and \
                b.topic in ("which", "count") and b.obj is not None and not b.obj.place and a.obj.place:
            # "Of the objects on the fireplace, which are the three largest?"
            b.obj.place = a.obj.place
            b.obj.category = b.obj.category or a.obj.category
            return b
        if a.kind in ("meet", "follow", "guide") and b.kind == "meet" and b.person_ref and a.person is not None and \
                b.person is not None:
            a.person = _merge_person(a.person, b.person)  # "follow Hayden after meeting them at the rack"
            return a
        if a.kind in ("meet", "follow", "guide") and a.person is not None and b.kind in ("bring", "take", "put") \
                and b.obj_ref and a.obj is None:
            # "meet Jamie, go with them and bring them back": them is Jamie
            b.kind, b.person, b.obj, b.obj_ref, b.person_ref = "guide", a.person, None, False, False
            if not b.place and b.back:
                b.place = "user"
            return self._merge_pair(a, b, after) or b if a.kind != "meet" else b
        if a.kind == "meet" and a.person is not None and uses_person(b):
            b.person, b.person_ref = _merge_person(a.person, b.person), False
            return b
        if a.kind in ("find", "take", "bring") and a.obj is not None and b.kind == "pour" and b.container is None and \
                a.obj.name in self.containers:
            b.container = a.obj  # "get a bowl and put some cereal in it"
            return b
        if a.kind in ("take", "bring", "put") and a.obj is not None and a.place and a.person is None and \
                b.kind in ("give", "bring") and (b.obj is None or b.obj_ref) and b.person is not None and \
                not (b.person.room or b.person.location):
            # "take this glass to the kitchen and hand it to the person raising their right arm": they are there
            self._locate(b.person, a.place)
            b.obj, b.obj_ref, b.kind = a.obj, False, "bring"
            return b
        if a.kind in ("find", "take", "bring", "put") and a.obj is not None and \
                b.kind in ("bring", "give", "put", "take") and (b.obj is None or b.obj_ref) and \
                not (a.kind in ("bring", "put") and (a.person is not None or a.place)):
            b.obj, b.obj_ref = a.obj, False
            b.quantity = b.quantity or a.quantity
            if b.kind == "take" and (b.user or b.person or b.place):
                b.kind = "bring"
            b.fetch = b.fetch or a.fetch
            return b
        if a.kind in ("find", "take") and a.obj is not None and b.kind == "tell" and \
                (b.obj is None or b.obj_ref) and b.topic in ("", "which", "where") and b.about is None:
            # "find the three lightest items in the freezer and tell me what they are"
            b.obj, b.obj_ref, b.topic = a.obj, False, "which" if a.obj.described or a.obj.rank > 1 else "where"
            return b
        if a.kind == "tell" and a.topic and b.kind == "tell" and b.topic in ("", "which", "where", "result") and \
                (b.obj is None or b.obj_ref) and b.about is None:
            # "count the objects in the freezer and tell me the result": the telling is that answer
            if b.person is not None and not b.person_ref:
                a.person = b.person
            return a
        if a.kind in ("answer", "tell") and b.kind == a.kind and b.person is None and not b.topic:
            return a  # "The person in the living room has a question, go answer it"
        if a.kind in ("follow", "guide") and b.kind == "go" and b.place and not a.place:
            a.place = b.place  # "help Jordan find the cupboard", "follow Robin and go to the office"
            return a
        if a.kind in ("follow", "guide") and b.kind in ("follow", "guide") and (b.person_ref or b.person is None):
            # "follow them and escort them (back)": they are led in the end
            a.kind = "guide" if "guide" in (a.kind, b.kind) else a.kind
            a.place = a.place or b.place or ("user" if b.back else "")
            return a
        if a.kind == "follow" and a.person is not None and b.kind == "go" and b.back and not b.place:
            a.kind, a.place = "guide", "user"  # "go with them and come back"
            return a
        return None

    # ---- deciding and planning ----------------------------------------------------------------------------
    def _decide(self, steps: list[Step], context) -> TaskResult | None:
        parts: list[tuple[str, dict]] = []
        plan: list[dict] = []
        replies: list[str] = []
        unknown = [w for s in steps for w in s.unknown]
        if len(unknown) > 1 and any(s.kind in ("tell", "answer") for s in steps):
            return None  # a question half understood ("what time does the bakery open") is not answered
        lost = next((s for s in steps if s.lost), None)
        if lost is not None and len(unknown) > 1:
            return None  # several words nothing explains, one of them where a role goes: not understood
        if lost is not None:
            # an unknown word where a role goes ("to Jordan", "on the table"): ask, never guess; the rest of the
            # reading stays (what the answer will complete)
            word = next((w for w in lost.unknown), "that")
            for s in steps:
                s.lost = False
            r = self._decide(steps, context)
            if r is None:
                return None
            if r.outcome in ("act", "confirm"):
                r.outcome, r.plan = "clarify", []
                r.reply = f"Sorry, I don't know what '{word}' is. What do you mean?"
                r.missing = ["object"]
            return r
        if len(steps) == 1 and steps[0].kind == "mention" and steps[0].obj is not None and steps[0].person is None \
                and not steps[0].obj_ref:
            r = self._what_to_do(steps[0].obj)  # "the smallest thing on the shelf" said alone
            r.parts, r.unknown = [(r.intent, r.slots)], unknown
            return r
        named = getattr(context, "last_person", None)
        last_person = PersonQuery(name=named) if named and named in self.world.people else None
        last_obj = self._it(context)
        for s in steps:
            if s.person_ref and (s.person is None or s.person.empty) and last_person is not None:
                s.person = last_person
            if s.obj_ref and last_obj is not None:
                s.obj = last_obj
            r = self._deed(s)
            if isinstance(r, TaskResult):
                r.parts = parts + [(r.intent, r.slots)]
                r.unknown = unknown
                r.grounded = r.outcome == "reject" and r.reply.startswith(("I don't see", "I don't know anyone",
                                                                           "Sorry, I can't pour"))
                return r
            intent, slots, steps_plan, reply = r
            parts.append((intent, slots))
            plan += steps_plan
            replies.append(reply)
            last_person = s.person or last_person
            last_obj = s.obj or last_obj
        quality = 1.0 if not unknown else 0.7 if len(unknown) == 1 else 0.55  # a word unexplained: confirm
        intent = "+".join(p[0] for p in parts)
        slots = dict(parts[0][1]) if len(parts) == 1 else {}
        phrase = ", then ".join(_phrase(i, sl, r) for (i, sl), r in zip(parts, replies))
        return TaskResult("act", intent, slots, plan, " ".join(r for r in replies if r), quality, parts=parts,
                          unknown=unknown, phrase=phrase)

    def _what_to_do(self, q: ObjectQuery) -> TaskResult:
        """An object said alone: which one it is in this world, and the question what to do with it (no intent:
        the answer is a command, in which "it" is this object)."""
        res = resolve_objects(self.world, q)
        slots = _object_slots(q)
        if res.ties:
            return TaskResult("clarify", "", slots, reply=f"Which one: {_or([f'the {o.name}' for o in res.ties])}?",
                              missing=["object"], choices=[o.name for o in res.ties])
        if res.known and not res.items:
            return TaskResult("reject", "", slots, reply=(res.reason or f"I don't see {q.describe()}") + ".",
                              grounded=True)
        obj = res.items[0] if res.items else None
        if obj is not None:
            slots.update({"object": obj.kind, "color": obj.color} if obj.color else {"object": obj.kind})
        label = f"the {obj.name}" if obj is not None else q.describe(rooms=self.world.rooms)
        return TaskResult("clarify", "", slots, reply=f"What should I do with {label}?", missing=["intent"])

    # each deed: (intent, slots, plan, reply) or a TaskResult that stops the task (ask, refuse)
    def _deed(self, s: Step):
        if s.kind == "pour":
            return self._pour(s)
        if s.kind in ("none", "mention"):
            return TaskResult("reject", "", {}, reply="Sorry, I don't know what to do with that.")
        if s.kind == "go":
            if not s.place:
                return TaskResult("clarify", "navigate", {}, reply="Where should I go?", missing=["location"])
            return "navigate", {"location": s.place}, [{"action": "navigate", "location": s.place}], \
                f"Going to the {s.place}."
        if s.kind == "meet":
            who = self._person(s.person, "find_person", "target")
            if isinstance(who, TaskResult):
                return who
            slots = self._person_slots("target", s.person, who)
            plan = self._approach(s.person, who)
            if re.search(r"\b(?:greet|say (?:hello|hi))\b", s.text) and who and who != "user":
                plan.append({"action": "say", "text": f"Hello, {who.title()}!"})  # "say hello to Alex", "greet Robin"
            return "find_person", slots, plan, f"Looking for {self._say_person(s.person, who)}."
        if s.kind in ("follow", "guide"):
            if s.user and s.person is None:
                return "follow", {"target": "user"}, [{"action": "follow", "target": "user"}], "Following you."
            if s.person is None:
                return TaskResult("clarify", s.kind, {}, reply="Whom should I follow?" if s.kind == "follow" else
                                  "Whom should I guide?", missing=["target"])
            who = self._person(s.person, s.kind, "target", {"destination": s.place} if s.place else {})
            if isinstance(who, TaskResult):
                return who
            slots = self._person_slots("target", s.person, who)
            if s.place:
                slots["destination"] = s.place
            if s.kind == "guide" and not s.place:
                return TaskResult("clarify", "guide", slots, reply=f"Where should I take {self._say_person(s.person, who)}?",
                                  missing=["destination"])
            name = who or "them"
            act = {"action": s.kind, "target": name, **({"destination": s.place} if s.place else {})}
            verb = "Following" if s.kind == "follow" else "Taking"
            to = f" to the {s.place}" if s.place else ""
            return s.kind, slots, self._approach(s.person, who) + [act], f"{verb} {self._say_person(s.person, who)}{to}."
        if s.kind == "tell":
            return self._tell(s)
        if s.kind == "answer":
            if s.person is None and not s.user:
                s.person = PersonQuery()
            who = self._person(s.person, "answer", "recipient") if s.person is not None else "user"
            if isinstance(who, TaskResult):
                return who
            slots = self._person_slots("recipient", s.person, who) if s.person is not None else {"recipient": "user"}
            prompt = self.answers.ask_prompt(who if who and who != "user" else "")
            plan = (self._approach(s.person, who) if s.person is not None else []) + [{"action": "say", "text": prompt}]
            return "answer", slots, plan, ""
        if s.kind in ("take", "find", "bring", "put", "give"):
            return self._object_deed(s)
        return TaskResult("reject", "", {}, reply="Sorry, I can't do that.")

    def _pour(self, s: Step):
        """Fetch what is poured, go to the container and pour it in."""
        w = self.world
        q = s.obj or ObjectQuery()
        slots = {"object": q.name, **({"target": s.container.name} if s.container is not None else {})}
        if s.container is None:
            return TaskResult("clarify", "pour", slots, reply=f"What should I pour the {q.name or 'it'} into?",
                              missing=["target"])
        res, into = resolve_objects(w, q), resolve_objects(w, s.container)
        for r, qq in ((res, q), (into, s.container)):
            if r.known and not r.items:
                return TaskResult("reject", "pour", slots, reply=(r.reason or f"I don't see {qq.describe()}") + ".")
        obj = (res.ties or res.items or [None])[0] if res.known else None
        box = (into.ties or into.items or [None])[0] if into.known else None
        plan = self._fetch(q, obj)
        where = w.where(box) if box is not None else s.container.place
        if where:
            plan.append({"action": "navigate", "location": where})
        plan.append({"action": "pour", "target": box.name if box is not None else s.container.name})
        return "pour", slots, plan, f"Pouring the {q.name} into the {s.container.name}."

    def _object_deed(self, s: Step):
        w = self.world
        kind = s.kind
        if kind == "give" and s.obj is None and not s.obj_ref and (s.person is not None or s.user):
            # "give it to Robin" with nothing before: hand over what is held
            who = self._person(s.person, "give", "recipient") if s.person is not None else "user"
            if isinstance(who, TaskResult):
                return who
            slots = self._person_slots("recipient", s.person, who) if s.person is not None else {"recipient": "user"}
            name = who or "them"
            return "give", slots, self._approach(s.person, who) + [{"action": "give", "recipient": name}], "Here you go."
        q = s.obj or ObjectQuery()
        if kind == "find" and (q.described and not q.relation) and s.quantity == 0:
            # "find the three smallest objects on the fireplace": look and say which
            return self._tell(replace(s, kind="tell", topic="which"))
        res = resolve_objects(w, q)
        slots = _object_slots(q)
        if kind == "find":
            if s.quantity:
                slots["quantity"] = s.quantity
            if not q.name and not q.described:
                # "find the items in the living room", "locate three objects in the bathroom"
                there = [o for o in (res.ties or res.items)] if res.known else []
                if w.observed and q.place and not there:
                    return TaskResult("reject", "find", slots, reply=(res.reason or
                                                                     f"I don't see {q.describe(rooms=w.rooms)}") + ".")
                plan = [{"action": "navigate", "location": q.place}] if q.place else []
                if there:
                    plan += [{"action": "find", "object": o.kind, "color": o.color} for o in there[:s.quantity or 3]]
                else:
                    plan.append({"action": "find", **_deferred(q), "count": s.quantity or 1})
                desc = q.describe(plural=s.quantity > 1 or None, rooms=w.rooms)
                if s.quantity > 1:  # "Looking for two objects in the office."
                    desc = _NUMBER_WORDS.get(s.quantity, str(s.quantity)) + desc.removeprefix("the")
                return "find", slots, plan, f"Looking for {desc}."
            if not res.known:
                return "find", slots, [{"action": "find", **_deferred(q)}], f"Looking for {q.describe(rooms=w.rooms)}."
            obj = (res.ties or res.items or [None])[0]
            plan = [{"action": "find", "object": obj.kind if obj else q.name, "color": (obj.color if obj else q.color)}]
            return "find", slots, plan, f"Looking for {q.describe(rooms=w.rooms)}."
        # take / bring / put / give: which object
        deed_intent = {"take": "pick", "put": "place"}.get(kind, "bring") if not (kind == "take" and s.fetch) else "bring"
        if res.ties:
            names = [f"the {o.name}" for o in res.ties]
            kind_word = q.name or "one"
            return TaskResult("clarify", deed_intent, slots,
                              reply=_or(names).capitalize() + "?" if q.name else f"Which {kind_word}: {_or(names)}?",
                              missing=["color"] if q.name else ["object"], choices=[o.color for o in res.ties])
        if res.known and not res.items:
            return TaskResult("reject", deed_intent, slots, reply=(res.reason or f"I don't see {q.describe()}") + ".")
        obj = res.items[0] if res.items else None
        if obj is not None:
            slots["object"], slots["color"] = obj.kind, obj.color or slots.get("color", "")
            slots = {k: v for k, v in slots.items() if v not in ("", None)}
        fetch = self._fetch(q, obj)
        label = f"the {obj.name}" if obj is not None else q.describe(rooms=w.rooms)
        # where to
        if kind == "take" and not (s.user or s.person or s.place):
            if not s.fetch:
                return "pick", slots, fetch, f"Picking up {label}."
            s = replace(s, user=True)
        dest_place = s.place
        if kind == "put" or (dest_place and not s.user and s.person is None):
            if not dest_place:
                return TaskResult("clarify", "place", slots, reply="Where should I put it?", missing=["target"])
            if dest_place in w.rooms and dest_place not in w.furniture and kind != "put" or \
                    (dest_place in w.rooms and dest_place not in w.furniture and kind == "put" and self._someone_in(dest_place)):
                # "bring the cup to the bedroom": to the person there, or onto something there
                there = [p for p in w.people.values() if p.known and p.room == dest_place]
                if len(there) == 1:
                    s2 = replace(s, person=PersonQuery(name=there[0].name), place="")
                    return self._deliver(s2, slots, fetch, label, obj)
                if len(there) > 1:
                    names = [p.name.title() for p in there]
                    return TaskResult("clarify", "bring", slots, reply=f"To whom: {_or(names)}?", missing=["recipient"],
                                      choices=[p.name for p in there])
            if w.observed and dest_place in w.rooms and dest_place not in w.furniture and \
                    dest_place not in w.furniture.values():
                # nobody there and nothing to put it on: ask before picking anything up
                return TaskResult("clarify", "place", slots, missing=["target"], grounded=True,
                                  reply=f"There is nothing to put it on in the {dest_place}. Where should I put it?")
            slots["target"] = dest_place
            return "place", slots, fetch + [{"action": "place", "target": dest_place}], \
                f"Putting {label} {'in' if dest_place in w.rooms and dest_place not in w.furniture else 'on'} the {dest_place}."
        return self._deliver(s, slots, fetch, label, obj)

    def _deliver(self, s: Step, slots: dict, fetch: list[dict], label: str, obj) -> tuple | TaskResult:
        if s.person is not None:
            who = self._person(s.person, "bring", "recipient", slots)
            if isinstance(who, TaskResult):
                return who
            slots.update(self._person_slots("recipient", s.person, who))
            name = who or "them"
            plan = fetch + self._approach(s.person, who) + [{"action": "give", "recipient": name}]
            return "bring", slots, plan, f"Bringing {label} to {self._say_person(s.person, who)}."
        slots["recipient"] = "user"
        plan = fetch + [{"action": "navigate", "location": "user"}, {"action": "give", "recipient": "user"}]
        return "bring", slots, plan, f"Bringing {label} to you."

    def _someone_in(self, room: str) -> bool:
        return any(p.known and p.room == room for p in self.world.people.values())

    def _fetch(self, q: ObjectQuery, obj) -> list[dict]:
        """Go to the object and pick it up (nothing when it is already in the hand)."""
        w = self.world
        if obj is not None and w.held_object and w.held_object == obj.name:
            return []
        if obj is None:
            return ([{"action": "navigate", "location": q.place}] if q.place else []) + \
                [{"action": "pick", **_deferred(q)}]
        src = q.place if q.place and (q.place in w.furniture or not obj.on) else (w.where(obj) if obj else q.place)
        return ([{"action": "navigate", "location": src}] if src else []) + \
            [{"action": "pick", "object": obj.kind, "color": obj.color}]

    def _it(self, context) -> ObjectQuery | None:
        """What "it" is before anything in this utterance: the object the dialog mentioned last, else the one in
        the hand."""
        mention = getattr(context, "last_object", None)
        if mention is not None and getattr(mention, "kind", ""):
            return ObjectQuery(name=mention.kind, color=mention.color or "")
        held = self.world.objects.get(self.world.held_object) if self.world.held_object else None
        return ObjectQuery(name=held.kind, color=held.color) if held is not None else None

    def _person(self, q: PersonQuery | None, intent: str = "", role: str = "", slots: dict | None = None):
        """The name of the person a description means in this world; "" when the world cannot tell (look for
        them there); a TaskResult to ask (several fit: the answer fills `role` of `intent`) or refuse (nobody
        fits)."""
        if q is None:
            return ""
        res = resolve_people(self.world, q)
        if not res.known:
            return ""
        if res.ties:
            names = [p.name.title() for p in res.ties]
            return TaskResult("clarify", intent, dict(slots or {}), reply=f"Which one: {_or(names)}?",
                              missing=[role] if role else ["person"], choices=[p.name for p in res.ties])
        if not res.items:
            return TaskResult("reject", "", {}, reply=(res.reason or f"I don't see {q.describe()}") + ".")
        return res.items[0].name

    def _approach(self, q: PersonQuery | None, who: str) -> list[dict]:
        """Steps to go to a person: by name when the world knows them, else to where they were said to be and
        look for them there."""
        if q is None:
            return []
        if who:
            p = self.world.people.get(who)
            if p is not None and (p.known or not (q.location or q.room)):
                return [{"action": "navigate", "location": who}]
        plan = []
        where = q.location or q.room
        if where:
            plan.append({"action": "navigate", "location": where})
        desc = {k: v for k, v in (("name", q.name or who), ("room", q.room), ("location", q.location),
                                  ("posture", q.posture), ("gesture", q.gesture), ("gender", q.gender)) if v}
        plan.append({"action": "find_person", **desc})
        return plan

    def _say_person(self, q: PersonQuery | None, who: str) -> str:
        if who and who != "user":
            return who.title()
        return "you" if q is None else q.describe()

    @staticmethod
    def _person_slots(role: str, q: PersonQuery | None, who: str) -> dict:
        if q is None:
            return {role: "user"}
        out = {role: who or q.name or ""}
        for k in ("gender", "posture", "gesture"):
            if getattr(q, k):
                out[f"{role}_{k}"] = getattr(q, k)
        if q.location or q.room:
            out[f"{role}_location" if role != "target" else "source"] = q.location or q.room
        return {k: v for k, v in out.items() if v}

    def _tell(self, s: Step):
        """Questions and telling: the answer from the world and the clock; spoken to the person (after going to
        them) or to the user."""
        w, a = self.world, self.answers
        slots: dict = {"about": s.topic}
        text, look = "", []
        if s.topic in ("time", "day", "tomorrow", "date", "joke", "yourself"):
            text = a.topic(s.topic)
        elif s.topic == "holding":
            text = a.holding(w)
        elif s.topic == "count":
            if s.obj is not None and (s.obj.name or s.obj.category or s.obj.place or s.about is None):
                slots.update(_object_slots(s.obj))
                text = a.count(w, objects=s.obj)
                if not text:
                    look = ([{"action": "navigate", "location": s.obj.place}] if s.obj.place else []) + \
                        [{"action": "find", "object": s.obj.name or s.obj.category or "object", "count": 0}]
            else:
                pq = s.about or PersonQuery()
                slots.update(_about_slots(pq))
                text = a.count(w, people=pq)
                if not text:
                    look = ([{"action": "navigate", "location": pq.location or pq.room}] if pq.location or pq.room
                            else []) + [{"action": "find_person", **_desc(pq)}]
        elif s.topic == "where" and s.obj is None and (s.about is not None or s.person is not None):
            pq = s.about or s.person  # "where is Alex": the one asked about, told to the user
            if s.about is None:
                s.person = None
            slots.update(_about_slots(pq))
            text = a.person(w, pq, "where")
            if not text:
                look = [{"action": "find_person", **_desc(pq)}]
        elif s.topic in ("name", "pose", "gender", "gesture"):
            if s.about is not None and s.about.empty and "there" in s.text.split():
                return TaskResult("reject", "tell", slots, reply="Sorry, where do you mean?")  # "who is there"
            if s.about is None and s.person_ref:  # "what is he doing": the one said before, told to the user
                if s.person is None or s.person.empty:
                    return TaskResult("reject", "tell", slots, reply="Sorry, who do you mean?")
                s.about, s.person, s.person_ref = s.person, None, False
            pq = s.about or PersonQuery()
            slots.update(_about_slots(pq))
            text = a.person(w, pq, s.topic)
            if not text:
                look = ([{"action": "navigate", "location": pq.location or pq.room}] if pq.location or pq.room
                        else []) + [{"action": "find_person", **_desc(pq)}]
            elif s.visit and s.person is None:
                found = resolve_people(w, pq)
                if found.known and len(found.items) == 1:  # went to find them: go, come back, say
                    slots["recipient"] = "user"
                    return "tell", slots, [{"action": "navigate", "location": found.items[0].name},
                                           {"action": "navigate", "location": "user"},
                                           {"action": "say", "text": text}], f"Going to {pq.describe()}."
        elif s.topic in ("which", "where"):
            if s.obj is None:
                return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what you are asking about.")
            q = s.obj
            if s.obj_ref and not (q.name or q.category or q.place or q.described):
                # "what is it" with nothing said before: not every object in the house
                return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what you are asking about.")
            slots.update(_object_slots(q))
            if s.topic == "where" and not q.described and s.person is not None and q.name:
                text = a.where(w, q)  # "tell Robin where the phone is": what the world says, to her
            elif s.topic == "where" and not q.described:
                if not q.name:
                    return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what you are asking about.")
                # "where is the phone": the robot looks and says where it is (the find skill's answer)
                return "find", _object_slots(q), [{"action": "find", "object": q.name, "color": q.color}], \
                    f"Looking for {q.describe(rooms=w.rooms)}."
            else:
                res = resolve_objects(w, q)
                if res.known:
                    text = a.which(w, q, res)
                else:
                    look = ([{"action": "navigate", "location": q.place}] if q.place else []) + \
                        [{"action": "find", **_deferred(q)}]
        else:
            return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what to tell.")
        listener = s.person
        who = "user"
        if listener is not None:
            who = self._person(listener, "tell", "recipient", slots)
            if isinstance(who, TaskResult):
                return who
            slots.update(self._person_slots("recipient", listener, who))
        else:
            slots["recipient"] = "user"
        approach = self._approach(listener, who) if listener is not None else []
        if s.go_first and not approach and not (look and look[0].get("action") == "navigate"):
            approach = [{"action": "navigate", "location": s.go_first}]
            if not look:
                return "tell", slots, approach + [{"action": "say", "text": text}], f"Going to the {s.go_first}."
        if look:
            return "tell", slots, look + approach, "I'll go and look."
        return "tell", slots, approach + [{"action": "say", "text": text}], "" if listener is None else \
            f"Going to {self._say_person(listener, who)}."


_INTENTS = frozenset({"navigate", "pick", "place", "bring", "give", "find", "follow", "guide", "tell", "answer",
                      "find_person"})
_TOLD = {"time": "the time", "day": "what day it is", "tomorrow": "what day tomorrow is", "date": "the date",
         "joke": "a joke", "yourself": "about myself", "count": "how many there are", "which": "which one it is",
         "holding": "what I'm holding", "name": "who it is", "pose": "how they are", "gender": "who it is",
         "gesture": "what they are doing", "where": "where it is"}


def _phrase(intent: str, slots: dict, reply: str) -> str:
    """What a deed would do, said back in a question ("tell you the time", "answer Robin's question")."""
    who = slots.get("recipient", "user")
    whom = "you" if who in ("user", "") else who.title()
    if intent == "tell":
        return f"tell {whom} {_TOLD.get(slots.get('about', ''), 'that')}"
    if intent == "answer":
        return "answer your question" if whom == "you" else f"answer {whom}'s question"
    return (reply or intent.replace("_", " ")).rstrip(".")


def _key(phrase: str) -> tuple[str, ...]:
    """A phrase as the words the parser's normalizer gives (articles kept: "to the left of")."""
    t = re.sub(r"[^a-z0-9' ]+", " ", str(phrase).lower().replace("_", " ").replace("-", " "))
    return tuple(t.split())


def _direct_object(clause: list[Tok], verb: Tok, person: Phrase) -> bool:
    """The person stands right after the verb ("take Robin", "bring the girl"), not after a preposition."""
    k = clause.index(verb) + 1
    while k < len(clause) and clause[k].kind == "word" and clause[k].text in _DETS:
        k += 1
    return k < len(clause) and clause[k].kind in ("name", "person", "pron")


def _cataphora(sub: Step, main: Step) -> None:
    """A clause moved in front of the one it followed: its pronoun points at what the main clause names ("put the
    coke on the shelf after you get it from the bedroom", "answer Tracy's question after you find her")."""
    if sub.obj_ref and main.obj is not None and not main.obj_ref and main.obj.name and sub.obj is not None:
        sub.obj = replace(main.obj, place=sub.obj.place or main.obj.place)
        sub.obj_ref, main.obj, main.obj_ref = False, None, True
    if sub.person_ref and main.person is not None and not main.person_ref and not main.person.empty:
        sub.person = _merge_person(main.person, sub.person)
        sub.person_ref, main.person_ref = False, True


def _merge_person(a: PersonQuery, b: PersonQuery | None) -> PersonQuery:
    if b is None:
        return a
    out = replace(a)
    for k in ("name", "gender", "posture", "gesture", "room", "location"):
        if not getattr(out, k) and getattr(b, k):
            setattr(out, k, getattr(b, k))
    return out


def _object_slots(q: ObjectQuery) -> dict:
    out = {"object": q.name, "color": q.color, "category": q.category, "source": q.place,
           "superlative": q.superlative, "rank": q.rank if q.rank > 1 else None, "relation": q.relation,
           "reference": q.reference.name if q.reference is not None else None,
           "reference_category": q.reference.category if q.reference is not None and q.reference.category else None}
    return {k: v for k, v in out.items() if v not in ("", None)}


def _about_slots(q: PersonQuery) -> dict:
    out = {"person": q.name, "person_gender": q.gender, "person_posture": q.posture, "person_gesture": q.gesture,
           "person_location": q.location or q.room}
    return {k: v for k, v in out.items() if v}


def _desc(q: PersonQuery) -> dict:
    return {k: v for k, v in (("name", q.name), ("room", q.room), ("location", q.location), ("posture", q.posture),
                              ("gesture", q.gesture), ("gender", q.gender)) if v}


def _deferred(q: ObjectQuery) -> dict:
    """Plan arguments for an object the robot must pick out when it sees it."""
    out = {"object": q.name, "color": q.color, "category": q.category, "source": q.place,
           "superlative": q.superlative, "count": q.rank if q.rank > 1 else None, "relation": q.relation,
           "reference": q.reference.name if q.reference is not None else None}
    return {k: v for k, v in out.items() if v not in ("", None)}


def _or(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def _plural(noun: str) -> str:
    return noun if noun.endswith("s") else noun + ("es" if noun.endswith(("sh", "ch", "x")) else "s")


def _prep_before(toks: list[Tok], i: int) -> str:
    """The preposition right before a place ("from the", "to the", "on top of the"); '' if none."""
    j = i - 1
    while j >= 0 and toks[j].kind in ("word", "pron") and toks[j].text in _DETS:
        j -= 1
    words: list[str] = []
    best = ""
    while j >= 0 and toks[j].kind in ("word", "relation", "verb", "pron") and len(words) < 4:
        words.insert(0, toks[j].text)
        cand = " ".join(words)
        if cand in _TO or cand in _FROM or cand in _AT:
            best = cand
        j -= 1
    return best


_BARE_PEOPLE = frozenset({"someone", "somebody", "anyone", "anybody", "people", "everyone", "everybody"})
_POSSESSIVES = frozenset({"their", "his", "her", "my", "your", "its", "our"})
_PERSON_PRONOUNS = frozenset({"their", "his", "her", "they", "he", "she", "him", "them"})
_ROLE_PREPS = frozenset({"to", "for", "from", "at", "in", "on", "into", "onto", "with", "by", "near", "of"})
_LEADING = frozenset({"please", "then", "also", "robot", "you", "can", "could", "would", "will", "and", "try", "to",
                      "i", "need", "want", "go", "now", "first", "finally", "after", "that", "also", "just", "kindly",
                      "lastly", "next", "ok", "okay", "so"})
_FUNCTION = frozenset("""
a an the some any this that these those my your our their his her its me us you i it them they he she him we
to into onto in on at of from for with by near inside off out over up down around about behind above below under
and then also so or but if as while when once after before where which who whom whose what that's thats there
here is are was were be been being am do does did done can could would will should shall may might must has have
please kindly robot hey ok okay now just quickly right away ahead let lets let's try make sure way
want need like would'd id i'd i'll ill gonna wanna something anything everything one ones currently
is's what's whats where's wheres who's whos it's its there's theres they're theyre you're youre
all both each every other another same such very really too much many more most less least located placed
find found get got back here there again first finally then next lastly over front top side floor ground
today currently presently house making showing
""".split())
