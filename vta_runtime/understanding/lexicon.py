"""The words of tasks: the domain's `tasks` word lists and the world's names (places, furniture, people, objects and
their categories, synonyms both ways) as one lexicon; typo repair, inflections, longest-first tagging, and which
piece of furniture a shared word ("the table") means."""
from __future__ import annotations

import re

from rapidfuzz import fuzz, process

from .steps import Tok
from .values import ARTICLES
from .vocabulary import WorldView, normalize_name

__all__ = ["Lexicon", "DETERMINERS", "TO_PREPS", "FROM_PREPS", "AT_PREPS", "COLORS", "BARE_PEOPLE", "POSSESSIVES",
           "PERSON_PRONOUNS", "ROLE_PREPS", "LEADING", "FUNCTION_WORDS", "phrase_key", "plural_of", "prep_before"]

# determiners: the one article set and the demonstratives and possessives
DETERMINERS = ARTICLES | frozenset({"any", "this", "that", "these", "those", "your", "their"})
TO_PREPS = frozenset({"to", "into", "onto", "towards", "toward", "over to", "up to", "down to", "back to", "on to",
                      "in to", "for", "to the top of", "onto the top of", "on to the top of"})
FROM_PREPS = frozenset({"from", "off", "out of", "off of", "away from", "out from"})
AT_PREPS = frozenset({"in", "on", "at", "inside", "near", "by", "beside", "next to", "close to", "within", "of",
                      "around", "on top of", "in front of", "inside of", "located in", "located at", "located on",
                      "over at", "placed on", "placed in", "sitting on", "lying on", "there in", "over by", "is in",
                      "is at", "is on", "are in", "are on", "are at", "standing in", "sitting in", "beside the",
                      "nearby"})
COLORS = frozenset({"red", "blue", "green", "yellow", "black", "white", "orange", "purple", "pink", "brown", "gray",
                    "grey"})
BARE_PEOPLE = frozenset({"someone", "somebody", "anyone", "anybody", "people", "everyone", "everybody"})
POSSESSIVES = frozenset({"their", "his", "her", "my", "your", "its", "our"})
PERSON_PRONOUNS = frozenset({"their", "his", "her", "they", "he", "she", "him", "them"})
ROLE_PREPS = frozenset({"to", "for", "from", "at", "in", "on", "into", "onto", "with", "by", "near", "of"})
LEADING = frozenset({"please", "then", "also", "robot", "you", "can", "could", "would", "will", "and", "try", "to",
                     "i", "need", "want", "go", "now", "first", "finally", "after", "that", "also", "just", "kindly",
                     "lastly", "next", "ok", "okay", "so"})
FUNCTION_WORDS = frozenset("""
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


_BE = ("is", "are", "was", "were", "been", "being")
#: what a person helped along does ("help Jordan navigate to the sofa"), and the words that say it is going somewhere
_GOING = frozenset({"navigate", "get", "go", "walk", "move", "find", "make", "come"})
_ALONG = frozenset({"to", "from", "into", "back", "over", "out", "up", "down", "towards", "toward", "across"})
#: what may stand between "of" and the things counted ("two of the cups")
_OF_DETERMINERS = frozenset({"the", "those", "these", "them", "your", "my", "our", "its"})


class Lexicon:
    """The task parser's words (a mixin: the TaskParser holds domain, cfg and world)."""

    # ---- the words ---------------------------------------------------------------------------------
    def _static_lexicon(self) -> dict[tuple[str, ...], list[tuple[str, str, dict]]]:
        lex: dict[tuple[str, ...], list[tuple[str, str, dict]]] = {}
        c = self.cfg

        def add(phrase: str, kind: str, value: str, **extra) -> None:
            key = phrase_key(phrase)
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
            key = phrase_key(phrase)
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
            add(plural_of(o.kind), "object", o.kind, plural=True)
            if o.color:
                add(f"{o.color} {o.kind}", "object", o.kind, color=o.color)
            if o.name != o.kind:
                add(o.name, "object", o.kind, color=o.color)
            if o.category:
                add(o.category, "category", o.category)
                add(plural_of(o.category), "category", o.category)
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
                add(plural_of(ph), "object", o.kind, 1, plural=True)
                if o.color:
                    add(f"{o.color} {ph}", "object", o.kind, 1, color=o.color)
        self.lex = lex
        self.max_len = max((len(k) for k in lex), default=1)
        self._known = {w for k in lex for w in k} | FUNCTION_WORDS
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
        """Longest-first tagging of normalized words, then the readings that look at the tags around a word."""
        out = self._longest_first(self._spelled(words))
        for reading in (self._counts_of, self._is_there, self._holding_asked, self._compared, self._helped_along,
                        self._verbs_as_nouns, self._shared_furniture, self._what_is_on):
            out = reading(out)
        return out

    def _spelled(self, words: list[str]) -> list[str]:
        """The words repaired (typos, words run together) and a few said for others."""
        ws: list[str] = []
        for w in words:
            ws.extend(self._repair(w))
        for k in range(len(ws) - 1):  # "bring the apple to whoever is in the bedroom": the person there
            if ws[k] in ("whoever", "whomever") and ws[k + 1] in ("is", "s"):
                ws[k:k + 2] = ["the", "person"]
        for k in range(len(ws) - 1):  # "ask him there name": the homophone people write for "their"
            if ws[k] == "there" and ws[k + 1] in ("name", "names", "question", "questions", "pose", "gender"):
                ws[k] = "their"
        return ws

    def _longest_first(self, ws: list[str]) -> list[Tok]:
        """Each word or phrase as the longest entry of the lexicon it begins; inflections by their base."""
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
                elif w == "both":  # "bring me both cups": two
                    out.append(Tok("number", "2", (w,)))
                else:
                    out.append(Tok("number" if re.fullmatch(r"\d+", w) else "sep" if w == "," else "word", w, (w,)))
                i += 1
        return out

    @staticmethod
    def _counts_of(out: list[Tok]) -> list[Tok]:
        """"two of the cups", "one of those apples": a count of them."""
        k = 0
        while k + 2 < len(out):
            if (out[k].kind == "number" or out[k].text == "one") and out[k + 1].text == "of":
                det = k + 3 if out[k + 2].text in _OF_DETERMINERS else k + 2
                j = det
                while j < min(len(out), det + 2) and out[j].kind == "word" and out[j].text not in ("of", "and", "or"):
                    j += 1  # "two of the red cups": what describes them
                if j < len(out) and out[j].kind in ("object", "category", "thing"):
                    if out[k].kind != "number":
                        out[k] = Tok("number", "1", out[k].words)
                    del out[k + 1:det]
            k += 1
        return out

    def _is_there(self, out: list[Tok]) -> list[Tok]:
        """"are there any apples", "is there anything on the bed": how many, answered yes or no from what the robot
        has seen (deeds._tell); "is there a coke in the kitchen" in a world of names only: it goes and looks."""
        if len(out) > 2 and out[0].text in ("is", "are") and out[1].text == "there" and \
                any(t.kind in ("object", "category", "thing", "person") for t in out[2:]) and \
                (self.world.observed or not any(t.kind == "place" for t in out[2:])):
            out[:2] = [Tok("qword", "how many", tuple(out[0].words + out[1].words))]
        return out

    @staticmethod
    def _holding_asked(out: list[Tok]) -> list[Tok]:
        """"what is Alex holding (now)": what a person carries, no command to hold."""
        end = len(out) - (1 if out and out[-1].text == "now" else 0)
        if end >= 3 and out[end - 1].text in ("holding", "carrying") and any(t.text == "what" for t in out[:end - 2]):
            out[end - 1] = Tok("pquestion", "carrying", out[end - 1].words)
        return out

    @staticmethod
    def _compared(out: list[Tok]) -> list[Tok]:
        """"which is heavier, the glass or the water bottle", "which of the apple and the phone is lighter": the
        objects named are the only candidates (one thing, `among` them); "is the glass heavier than the water
        bottle": the same, asked of the first ("claim")."""
        sup = next((k for k, t in enumerate(out) if t.kind == "superlative"), None)
        if sup is None or any(t.kind == "verb" for t in out):
            return out
        if len(out) > sup + 2 and out[0].text in ("is", "are") and out[sup + 1].text == "than":
            first = [t for t in out[1:sup] if t.kind == "object"]
            rest = [t for t in out[sup + 2:] if t.kind == "object"]
            if len(first) == 1 and len(rest) == 1 and \
                    all(t.kind == "object" or t.text in ARTICLES for t in out[1:sup] + out[sup + 2:]):
                names = (_object_name(first[0]), _object_name(rest[0]))
                return [Tok("qword", "which", ("which",)), Tok("word", "is", ("is",)), out[sup],
                        Tok("thing", "", tuple(w for t in first + rest for w in t.words),
                            {"among": names, "claim": names[0]})]
        if not out or out[0].kind != "qword" or out[0].value not in ("which", "what"):
            return out
        for i in range(1, len(out)):
            j, names = i, []
            while j < len(out) and (out[j].kind == "object" or out[j].text in ARTICLES or
                                    out[j].text in ("or", "and", ",")):
                if out[j].kind == "object":
                    names.append(_object_name(out[j]))
                j += 1
            if len(names) >= 2:
                while out[j - 1].kind != "object":
                    j -= 1
                thing = Tok("thing", "", tuple(w for t in out[i:j] for w in t.words), {"among": tuple(names)})
                return out[:i] + [thing] + out[j:]  # "which is heavier, the glass or ...": one clause
        return out

    @staticmethod
    def _helped_along(out: list[Tok]) -> list[Tok]:
        """"help Jordan navigate from the dresser to the sofa", "help Alex get to the shower", "help Jamie find his
        way to the door": guiding them; the verb after the person is their going, not a deed of the robot's (it
        was: go to the dresser)."""
        for k in range(len(out) - 2):
            if out[k].kind == "verb" and out[k].value == "guide" and out[k].text == "help" and \
                    out[k + 1].kind in ("name", "person") and out[k + 2].kind == "verb" and \
                    out[k + 2].text in _GOING:
                after = [t.text for t in out[k + 3:k + 5]] + ["", ""]
                n = 3 if after[1] == "way" else 2 if after[0] == "it" else 1  # "find his way", "make it to"
                if n == 1 and (after[0] not in _ALONG or out[k + 2].text in ("find", "make")):
                    continue  # "help Alex get the coke", "help Alex find the coke": what they want
                del out[k + 2:k + 2 + n]
                break
        return out

    @staticmethod
    def _verbs_as_nouns(out: list[Tok]) -> list[Tok]:
        """"their hand", "his way": nouns; "my keys are served": said of them, not asked."""
        for k in range(1, len(out)):
            if out[k].kind == "verb" and (out[k - 1].text in POSSESSIVES or out[k - 1].text in _BE):
                out[k] = Tok("word", out[k].text, out[k].words)
        return out

    def furniture_sharing(self, word: str) -> list[str]:
        """The pieces of furniture a word names alike ("table": the coffee table and the kitchen table); [] when
        it names one or none."""
        return list(self._furniture_heads.get(word, []))

    def _shared_furniture(self, out: list[Tok]) -> list[Tok]:
        """"the table" where there are several: the one the rest of the command places (_which_furniture)."""
        for k, t in enumerate(out):
            if t.kind == "word" and t.text in self._furniture_heads:
                prep = prep_before(out, k)
                to = prep in TO_PREPS or (prep not in FROM_PREPS and any(x.kind == "verb" and x.value == "put" for x in out))
                name = self._which_furniture(self._furniture_heads[t.text], out, by_objects=not to)
                if name:
                    out[k] = Tok("place", name, t.words, {"room": False})
        return out

    def _what_is_on(self, out: list[Tok]) -> list[Tok]:
        """"what is on the kitchen table": the objects there ("the table" where there are several: the decision asks
        which)."""
        k = next((i + 1 for i, t in enumerate(out) if t.kind == "qword" and t.value in ("what", "what's", "whats")), 0)
        k += 1 if k and k < len(out) and out[k].text in ("is", "are") else 0
        if k and k + 1 < len(out) and out[k].text in ("on", "in", "inside", "under", "at") and ("objects",) in self.lex:
            for j in range(k + 1, min(k + 4, len(out))):
                if out[j].kind == "word" and out[j].text in self._furniture_heads:  # asked which (the decision)
                    out[j] = Tok("place", out[j].text, out[j].words, {"room": False})
            if not any(t.kind == "place" for t in out[k + 1:k + 4]):
                return out
            kind, value, extra = self.lex[("objects",)][0]
            out.insert(k, Tok(kind, value, ("objects",), dict(extra)))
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


def phrase_key(phrase: str) -> tuple[str, ...]:
    """A phrase as the words the parser's normalizer gives (articles kept: "to the left of")."""
    t = re.sub(r"[^a-z0-9' ]+", " ", str(phrase).lower().replace("_", " ").replace("-", " "))
    return tuple(t.split())


def plural_of(noun: str) -> str:
    return noun if noun.endswith("s") else noun + ("es" if noun.endswith(("sh", "ch", "x")) else "s")


def _object_name(t: Tok) -> str:
    """An object token's name as the world says it ("red cup": its colour and kind)."""
    return f"{t.extra.get('color', '')} {t.value}".strip()


def prep_before(toks: list[Tok], i: int) -> str:
    """The preposition right before a place ("from the", "to the", "on top of the"); '' if none."""
    j = i - 1
    while j >= 0 and toks[j].kind in ("word", "pron") and toks[j].text in DETERMINERS:
        j -= 1
    words: list[str] = []
    best = ""
    while j >= 0 and toks[j].kind in ("word", "relation", "verb", "pron") and len(words) < 4:
        words.insert(0, toks[j].text)
        cand = " ".join(words)
        if cand in TO_PREPS or cand in FROM_PREPS or cand in AT_PREPS:
            best = cand
        j -= 1
    return best

