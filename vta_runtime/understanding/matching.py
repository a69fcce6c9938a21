"""Matching a clause against the grammar's expressions: exact, with a wildcard for an unknown value (or a described
object), fuzzy skeletons (values spotted and replaced by placeholders), a misheard opening phrase, a bare value;
values resolved exactly, as near misses, or loosely inside a slot's closed set."""
from __future__ import annotations

import bisect
import re

import jellyfish
from rapidfuzz import fuzz, process

from .domain import Intent
from .numbers import NUMBER_RE
from .outcome import Match
from .template import SlotRef, Template
from .text import sound_key, word_similarity, words_similarity
from .values import ARTICLES
from .vocabulary import Entity

__all__ = ["Matching", "ENT", "NUMPH", "DESCRIBED", "COLORED_TYPES", "literal_words", "mark_numbers"]

ENT, NUMPH = "\u00a7", "#"  # placeholders for slot values in fuzzy skeletons
# descriptions instead of names: superlatives, relative positions, generic nouns ("the heaviest object")
DESCRIBED = re.compile(r"\b(\w+est|most|\w+most|object|objects|thing|things|item|items|whatever|left|right|top|"
                        r"above|below|under|behind|next|near|beside)\b")
DESCRIBED_SPAN = r"(?:[^ ]+ ){1,10}?"  # how many words a described object may take

_MIN_WORD_SIMILARITY = 55.0  # every word of a loosely matched value must be at least this close
_MIN_WORD_SIMILARITY_COLORED = 40.0  # ... after a heard color, among that color's objects ("blue board" ~ blue book)
COLORED_TYPES = frozenset({"object", "thing"})  # slot types whose names may carry a color ("blue book")


class Matching:
    """The Parser's grammar matching (a mixin: the Parser holds domain, vocab, settings, literals and the compiled
    expressions and skeletons)."""

    def _compile(self) -> None:
        pats_strict, pats_wild = {}, {}
        for tname, t in self.domain.slot_types.items():
            if t.number:
                units = [u for u, (dim, _) in self.unit_info.items() if dim == t.number]
                num = rf"{NUMBER_RE} (?:(?:{'|'.join(map(re.escape, units))}) )?" if units else rf"{NUMBER_RE} "
                pats_strict[tname] = pats_wild[tname] = num
            elif t.free:
                pats_strict[tname] = pats_wild[tname] = r"(?:[^ ]+ )+"
            else:
                pats_strict[tname] = self.vocab.pattern(tname)
                pats_wild[tname] = r"(?:[^ ]+ ){1,4}?"
        self._strict, self._wild, self._wild_described = [], [], []
        for it in self.domain.intents.values():
            for t in it.templates:
                self._strict.append((re.compile(t.regex(pats_strict)), it, t))
                wild = [r for r in t.slots if it.slots[r.name].required and not
                        (self.domain.slot_types[r.type].number or self.domain.slot_types[r.type].free)]
                if t.has_literal and wild:
                    # only the required slots may hold an unknown value; the rest must be known words
                    pats = dict(pats_strict)
                    pats.update({r.type: pats_wild[r.type] for r in wild})
                    self._wild.append((re.compile(t.regex(pats)), it, t))
                    if any(r.type in COLORED_TYPES for r in wild):
                        # a described object is longer than a name ("the object on top of the cookies")
                        pats.update({r.type: DESCRIBED_SPAN for r in wild if r.type in COLORED_TYPES})
                        self._wild_described.append((re.compile(t.regex(pats)), it, t))
        self._phrase_keys = {p: jellyfish.metaphone(p) for p in self.vocab.phrase_list if len(p) >= 3}
        self._loose_cache: dict[tuple[str, str, str], Entity | None] = {}  # per world: its values decide
        # expressions that are one slot value alone ("$gesture:name (...)"): their values, for _match_bare_value
        self._bare = []
        for it in self.domain.intents.values():
            for t in it.templates:
                refs = t.slots
                st = self.domain.slot_types[refs[0].type] if len(refs) == 1 else None
                if st is None or t.has_literal or st.number or st.free or not isinstance(t.elements[0], SlotRef):
                    continue
                for ph, ent in self.vocab.by_type.get(refs[0].type, {}).items():
                    if not ent.value.startswith("<"):
                        self._bare.append((ph, ent, it, t))
        self._bare_keys = {ph: sound_key(ph.split()) for ph, *_ in self._bare}

    def _match_misheard_head(self, core: list[str]) -> Match | None:
        """A clause whose first 1-3 words sound like a grammar phrase ("be cup" ~ "pick up", voicing folded):
        the phrase put in their place must then make the clause match an expression, or nothing is taken.

        Sound keys at least `head_cutoff` alike give a fuzzy match; down to `head_loose_cutoff` ("ramp the water
        bottle" ~ "grab ..."), or a clause that is all head ("macup" ~ "back up", the keys must be equal), or a
        rest that only matches with loosely matched values, give a loose match: confirmed, never acted on.
        """
        st = self.settings
        best = None
        for n in (3, 2, 1):
            if n > len(core) or all(w in self.literals for w in core[:n]) or core[0] in ARTICLES:
                continue
            whole = n == len(core)  # nothing left to check the repair against: only the same sound will do
            if whole and n > 1:
                continue  # "the blue one" answers a question; only a lone misheard word ("macup") is repaired
            key = sound_key(core[:n])
            if len(key) < 3:
                continue
            # loosely, only one misheard word: a few words like "I had coffee" always sound like some phrase
            cutoff = 100.0 if whole else min(st.head_cutoff, st.head_loose_cutoff) if n == 1 else st.head_cutoff
            tried: set[str] = set()
            for hk, score, _ in process.extract(key, self._head_keys, scorer=fuzz.ratio, limit=6,
                                                score_cutoff=cutoff):
                for phrase in self._heads[hk]:
                    words = phrase.split() + core[n:]
                    if phrase in tried:
                        continue
                    tried.add(phrase)
                    m = self._match_exact(words)
                    if m is None and not whole:
                        m = self._match_wild(words)
                        if m is not None and m.unknown:
                            m = None
                    if m is None:
                        continue
                    complete = all(k in m.slots or k in (m.template.fixed if m.template else {}) or
                                   not spec.required or spec.default is not None for k, spec in m.intent.slots.items())
                    loose = whole or score < st.head_cutoff or m.quality < 1.0
                    if loose and (not complete or abs(len(phrase.replace(" ", "")) - len("".join(core[:n]))) > 2):
                        # a loose repair must give a whole command, not a question ("the blue one"), and put a
                        # phrase of about the same length in ("I had coffee in the kitchen" is no "go in ...")
                        continue
                    rank = (complete, not loose, score, -abs(len(phrase) - len(" ".join(core[:n]))))
                    if best is None or rank > best[0]:
                        best = (rank, m)
        if best is None:
            return None
        (_complete, strict, score, _), m = best
        m.quality = st.fuzzy_factor * score / 100.0 * 0.95 if strict else st.fuzzy_factor * st.loose_quality
        return m

    def _match_bare_value(self, core: list[str]) -> Match | None:
        """A clause that sounds like one value of an expression that is that value alone ("take a move" ~
        "take a bow", "add your head" ~ "nod your head"): word by word or by the sound of the whole phrase, clearly
        closer to it than to any other value. A loose match: confirmed, never acted on."""
        words = [w for w in core if w not in ARTICLES]
        if len(words) < 2 or len(words) > 5 or not self._bare or not all(w.isalpha() for w in words):
            return None  # a lone word is too little to guess from ("nobody" is no "nod"); numbers are no gesture
        st = self.settings
        heard_key = sound_key(words)
        scores: dict[tuple[str, str], tuple[float, Entity, Intent, Template]] = {}
        for ph, ent, it, t in self._bare:
            pw = ph.split()
            sc = words_similarity(words, pw)
            pk = self._bare_keys[ph]
            if len(heard_key) >= 4 and len(pk) >= 4:
                sc = max(sc, fuzz.ratio(heard_key, pk) * 0.9)
            k = (it.name, ent.value)
            if sc > scores.get(k, (-1.0,))[0]:
                scores[k] = (sc, ent, it, t)
        ranked = sorted(scores.values(), key=lambda x: -x[0])
        if not ranked:
            return None
        best, ent, it, t = ranked[0]
        second = ranked[1][0] if len(ranked) > 1 else 0.0
        if best < st.loose_cutoff or best - second < st.loose_margin:
            return None
        ref = t.slots[0]
        return Match(it, {ref.name: ent}, st.fuzzy_factor * st.loose_quality, template=t)

    def _match_exact(self, core: list[str]) -> Match | None:
        s = " ".join(core) + " "
        best = None
        for rx, it, t in self._strict:
            mm = rx.fullmatch(s)
            if not mm:
                continue
            slots = {}
            for ref in t.slots:
                g = mm.group(ref.name)
                if g is None:
                    continue
                v = self._value(ref.type, self._with_articles(s, mm, ref))
                if v is not None:
                    slots[ref.name] = v
            n = sum(1 for v in slots.values() if not (isinstance(v, Entity) and v.value.startswith("<"))) + len(t.fixed)
            if best is None or n > best[0]:
                best = (n, Match(it, slots, 1.0, template=t))
        return best[1] if best else None

    def _with_articles(self, s: str, mm, ref: SlotRef) -> str:
        """A matched slot's words, with the articles just before them when the value itself begins with those
        ("with some milk": "some milk", a value apart from "milk"; the template's articles took them)."""
        g = mm.group(ref.name).strip()
        before = s[:mm.start(ref.name)].split()
        table = self.vocab.by_type.get(ref.type) or {}
        for n in range(min(3, len(before)), 0, -1):
            lead = before[-n:]
            if all(w in ARTICLES for w in lead) and " ".join(lead + [g]) in table:
                return " ".join(lead + [g])
        return g

    def _value(self, tname: str, text: str):
        t = self.domain.slot_types[tname]
        if t.number:
            parts = text.split()
            v = float(parts[0])
            if len(parts) > 1:
                v *= self.unit_info[parts[1]][1] / self.unit_info.get(t.unit, (None, 1.0))[1]
            return round(v, 4)
        if t.free:
            return text
        table = self.vocab.by_type[tname]
        # the value's own words first: "some milk" is a value apart from "milk"
        return table.get(text) or table.get(" ".join(w for w in text.split() if w not in ARTICLES))

    def _resolve_fuzzy(self, tname: str, text: str) -> tuple[Entity | None, float]:
        table = self.vocab.by_type[tname]
        if text in table:
            return table[text], 1.0
        text = " ".join(w for w in text.split() if w not in ARTICLES)
        if text in table:
            return table[text], 1.0
        if not text or not table or text in self.vocab.phrases:
            # a name the world knows as something else ("find Tracy": a person) is no near miss of a value
            # of this type (the tray): it stays unknown here
            return None, 0.0
        hit = process.extractOne(text, list(table), scorer=fuzz.ratio, score_cutoff=self.settings.phonetic_cutoff)
        if hit is None:
            return None, 0.0
        ph, score, _ = hit
        if score >= self.settings.entity_cutoff or (len(text) >= 3 and jellyfish.metaphone(text) == jellyfish.metaphone(ph)):
            return table[ph], max(score, self.settings.entity_cutoff) / 100.0
        return None, 0.0

    def _resolve_loose(self, tname: str, text: str, color: str = "") -> Entity | None:
        key = (tname, text, color)
        if key not in self._loose_cache:
            if len(self._loose_cache) > 4096:
                self._loose_cache.clear()
            self._loose_cache[key] = self._resolve_loose_uncached(tname, text, color)
        return self._loose_cache[key]

    def _resolve_loose_uncached(self, tname: str, text: str, color: str = "") -> Entity | None:
        """The value of a closed set that the heard words are clearly closest to, word by word, by spelling or by
        sound ("madroom" -> bedroom, "new cup" -> blue cup, "turn bathroom" -> bathroom); None when not clear.

        Only used where the grammar has already placed the words in a slot, so the set is small and known.
        color: a color heard just before an object slot ("the blue board"): the object's colored names compete too.
        """
        words = [w for w in text.split() if w not in ARTICLES]
        table = self.vocab.by_type.get(tname) or {}
        if not words or len(words) > 4 or not table or " ".join(words) in self.vocab.phrases:
            return None  # (a name of something else, "find Tracy", is not this type's value misheard)
        st = self.settings
        heard = [([color] + words, color)] if color else []
        heard.append((words, ""))
        scores: dict[str, tuple[float, Entity]] = {}
        for ph, ent in table.items():
            if ent.value.startswith("<"):
                continue  # pronouns are resolved from context, never guessed
            pw = ph.split()
            for hw, col in heard:
                if col and ent.color != col:
                    continue
                # a heard color narrows the set to the objects of that color: a weaker word match will do there
                sc = words_similarity(hw, pw, _MIN_WORD_SIMILARITY_COLORED if col else _MIN_WORD_SIMILARITY)
                if sc > scores.get(ent.value, (-1.0, None))[0]:
                    scores[ent.value] = (sc, ent)
        if not scores:
            return None
        ranked = sorted(scores.values(), key=lambda x: -x[0])
        best, ent = ranked[0]
        second = ranked[1][0] if len(ranked) > 1 else 0.0
        if best >= st.loose_cutoff and best - second >= st.loose_margin:
            return ent
        return None

    def _match_wild(self, core: list[str]) -> Match | None:
        s = " ".join(core) + " "
        m = self._match_wild_in(s, self._wild)
        if m is None and DESCRIBED.search(s):
            # "bring me the object on top of the cookies in the shower": too long for a name, but a description
            # of one; taken only as that (the clarify then asks for the name), never as some other unknown value
            m = self._match_wild_in(s, self._wild_described)
            if m is not None and not (m.unknown and all(
                    m.intent.slots[k].type in COLORED_TYPES and DESCRIBED.search(v) for k, v in m.unknown.items())):
                m = None
        return m

    def _match_wild_in(self, s: str, regexes) -> Match | None:
        best = None
        for rx, it, t in regexes:
            mm = rx.fullmatch(s)
            if not mm:
                continue
            slots, unknown, q = {}, {}, 1.0
            for ref in t.slots:
                g = mm.group(ref.name)
                if g is None:
                    continue
                st = self.domain.slot_types[ref.type]
                if st.number or st.free:
                    slots[ref.name] = self._value(ref.type, g.strip())
                    continue
                ent, sc = self._resolve_fuzzy(ref.type, self._with_articles(s, mm, ref))
                if ent is None:
                    col = slots.get("color")
                    col = col.value if isinstance(col, Entity) and ref.type in COLORED_TYPES else ""
                    ent = self._resolve_loose(ref.type, g.strip(), col)
                    sc = self.settings.loose_quality
                val = " ".join(w for w in g.split() if w not in ARTICLES)
                if ent is None and val:
                    unknown[ref.name] = val
                elif ent is not None:
                    slots[ref.name] = ent
                    q = min(q, sc)
            key = (len(unknown), -len(slots))
            if best is None or key < best[0]:
                best = (key, Match(it, slots, q * self.settings.fuzzy_factor if q < 1 else 1.0, unknown, t))
        return best[1] if best else None

    def _spot(self, words: list[str], literal_first: bool = False,
              ties: list | None = None) -> tuple[list[str], list[tuple[list[Entity], str, float]]]:
        """Replace slot values in the sentence by placeholders; return the skeleton and the values found.

        literal_first: a word as close to a grammar word as to a slot value ("bick": "pick" or "back") stays a word.
        ties: if given, collects the words taken as slot values although a grammar word was as close.
        """
        out, found, i = [], [], 0
        while i < len(words):
            w = words[i]
            # a value that begins with a number ("12 ounce") before the number alone
            hit = self._exact_at(words, i, range(max(4, self._longest), 1, -1))
            if w in ARTICLES:
                # an article is a value's own only when a value begins with it ("some skin milk": some skim milk)
                hit = hit or self._article_value_at(words, i)
                if hit is None:
                    i += 1
                    continue
            if hit is None and re.fullmatch(NUMBER_RE, w):
                j = i + 1
                if j < len(words) and words[j] in self.unit_info:
                    j += 1
                out.append(NUMPH)
                found.append(([], " ".join(words[i:j]), 1.0))
                i = j
                continue
            if hit is None and w not in self.literals and len(w) >= 2:
                hit = self._fuzzy_at(words, i, (3, 2))
            if hit is None:
                hit = self._exact_at(words, i, (1,))
            if hit is None and w not in self.literals and len(w) >= 3:
                hit = self._fuzzy_at(words, i, (1,), literal_first, ties)
            if hit:
                n, ents, ph, q = hit
                out.append(ENT)
                found.append((ents, ph, q))
                i += n
            else:
                out.append(w)
                i += 1
        return out, found

    def _exact_at(self, words, i, sizes):
        for n in sizes:
            ph = " ".join(words[i:i + n])
            if i + n <= len(words) and ph in self.vocab.phrases:
                return n, self.vocab.phrases[ph], ph, 1.0
        return None

    def _article_value_at(self, words, i):
        """A value that begins with the article at words[i], heard with near misses word by word."""
        st = self.settings
        for n in range(min(self._longest, len(words) - i), 1, -1):
            heard = words[i:i + n]
            best = None
            for ph in self._article_phrases.get((words[i], n), ()):
                sims = [word_similarity(a, b) for a, b in zip(heard, ph.split())]
                score = sum(sims) / n
                if min(sims) >= st.loose_cutoff and score >= st.entity_cutoff and (best is None or score > best[0]):
                    best = (score, ph)
            if best is not None:
                return n, self.vocab.phrases[best[1]], best[1], best[0] / 100.0
        return None

    def _fuzzy_at(self, words, i, sizes, literal_first: bool = False, ties: list | None = None):
        st = self.settings
        for n in sizes:
            if i + n > len(words) or any(x in self.literals and x not in self.vocab.phrases for x in words[i + 1:i + n]):
                continue
            ph = " ".join(words[i:i + n])
            r = process.extractOne(ph, self.vocab.phrase_list, scorer=fuzz.ratio, score_cutoff=st.phonetic_cutoff)
            if r is None:
                continue
            key_ok = self._phrase_keys.get(r[0]) == jellyfish.metaphone(ph)
            if n == 1:
                # a near-miss of a grammar word ("bick" ~ "pick") is not a slot value
                lit = process.extractOne(ph, self._literal_list, scorer=fuzz.ratio)
                if lit and (lit[1] > r[1] or (lit[1] == r[1] and (literal_first or not key_ok))):
                    continue
                if lit and lit[1] == r[1] and ties is not None:
                    ties.append(ph)
            elif len(r[0].split()) == n and min(word_similarity(a, b) for a, b in
                                                zip(words[i:i + n], r[0].split())) < st.loose_cutoff:
                continue  # a word of another sound in a multi-word value ("was soy milk" is no "some soy milk")
            if any(ch.isdigit() for ch in r[0]) != any(ch.isdigit() for ch in ph):
                # a value's number is heard as a number, never made up ("once" is no "8 ounce"), and a number heard
                # is no part of a value without one ("forward 1" is no "forwards": 'move forward 1 m' moves 1 m)
                continue
            value_words = r[0].split()
            if len(value_words) > n and max(word_similarity(value_words[-1], b) for b in words[i:i + n]) \
                    < st.loose_cutoff:
                # a value's opening words without its last one name none ("a little bit of" ... no sugar); the
                # value may run on past the window ("lots of almonds" milk: lots of almond milk)
                longer = self._longer_value(words, i, r[0])
                if longer is not None:
                    return longer
                continue
            if r[1] >= st.entity_cutoff or key_ok:
                return n, self.vocab.phrases[r[0]], r[0], max(r[1], st.entity_cutoff) / 100.0
        return None

    def _longer_value(self, words, i, value: str):
        """The words from i as long as `value`, when they are a near miss of it word by word."""
        st = self.settings
        vw = value.split()
        heard = words[i:i + len(vw)]
        if len(heard) < len(vw) or any(x in self.literals and x not in self.vocab.phrases for x in heard[1:]):
            return None
        score = fuzz.ratio(" ".join(heard), value)
        if score < st.entity_cutoff or min(word_similarity(a, b) for a, b in zip(heard, vw)) < st.loose_cutoff:
            return None
        return len(vw), self.vocab.phrases[value], value, score / 100.0

    def _match_fuzzy(self, words: list[str]) -> Match | None:
        if not words:
            return None
        ties: list[str] = []
        m = self._match_fuzzy_spotted(words, False, ties)
        if m is None and ties:
            m = self._match_fuzzy_spotted(words, True)  # "bick up the red cop": "bick" is "pick", not "back"
        return m

    def _match_fuzzy_spotted(self, words: list[str], literal_first: bool, ties: list | None = None) -> Match | None:
        sk, found = self._spot(words, literal_first, ties)
        query = " ".join(sk)
        st = self.settings
        # ratio >= c needs the lengths within [c/(2-c), (2-c)/c] of each other: score only those
        c = st.fuzzy_cutoff / 100.0
        lo = bisect.bisect_left(self._sk_lens, len(query) * c / (2 - c))
        hi = bisect.bisect_right(self._sk_lens, len(query) * (2 - c) / c)
        pool = self._sk_strings[lo:hi]
        m = self._rank(query, sk, found, pool, lo, fuzz.ratio, 1.0)
        # word order changed ("the kitchen go to"): only when the plain order found nothing
        if m is not None or len(sk) > 6:
            return m
        return self._rank(" ".join(sorted(sk)), sk, found, self._sk_sorted[lo:hi], lo, fuzz.ratio, 0.95)

    def _rank(self, query, sk, found, pool, lo, scorer, factor) -> Match | None:
        st = self.settings
        cands = {}
        for _, score, idx in process.extract(query, pool, scorer=scorer, limit=8, score_cutoff=st.fuzzy_cutoff):
            cands[idx + lo] = score * factor
        ranked = [(k, score) for idx, score in sorted(cands.items(), key=lambda kv: -kv[1])
                  for k in self._sk_index[self._sk_strings[idx]]]
        for idx, score in ranked:
            if score < st.fuzzy_cutoff:
                break
            sk_words, it, t, refs = self._skeletons[idx]
            if not self._covered(sk, sk_words.split()):
                continue
            slots = self._assign(refs, found)
            if slots is None:
                continue
            q = min([score / 100.0] + [f[2] for f in found]) * st.fuzzy_factor
            return Match(it, slots, q, template=t)
        return None

    def _covered(self, query: list[str], tpl: list[str]) -> bool:
        """Every spoken word must be close to a template word (one stray word allowed in longer sentences)."""
        stray = 0
        for w in query:
            if w in (ENT, NUMPH) or w in tpl:
                continue
            r = process.extractOne(w, tpl, scorer=fuzz.ratio)
            if r and (r[1] >= 70 or (len(w) >= 3 and jellyfish.metaphone(w) == jellyfish.metaphone(r[0]))):
                continue
            stray += 1
        return stray <= (1 if len(query) >= 5 else 0)

    def _assign(self, refs: tuple[SlotRef, ...], found) -> dict | None:
        if len(refs) != len(found):
            return None
        slots, left = {}, list(found)
        for ref in refs:
            st = self.domain.slot_types[ref.type]
            for k, (ents, ph, _) in enumerate(left):
                if st.number and not ents:
                    slots[ref.name] = self._value(ref.type, ph)
                    break
                e = next((e for e in ents if e.type == ref.type), None)
                if e is not None:
                    slots[ref.name] = e
                    break
            else:
                return None
            del left[k]
        return slots


def literal_words(t: Template) -> set[str]:
    from .template import Choice, Word
    out = set()
    for e in t.elements:
        if isinstance(e, Word):
            out.add(e.text)
        elif isinstance(e, Choice):
            for o in e.options:
                out.update(x for x in o if isinstance(x, str))
    return out


def mark_numbers(sk: str, refs, domain):
    it = iter(refs)
    for w in sk.split():
        if w == ENT:
            r = next(it)
            yield w, bool(domain.slot_types[r.type].number)
        else:
            yield w, False

