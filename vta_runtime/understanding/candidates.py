"""Grammar sentences that sound like a misheard transcript: the candidates the ASR scores against the audio.

Whisper tiny.en mishears whole words ("rotate right high-tided breeze", "ramp the water bottle"); no text
matching can undo that, but the audio still says "ninety degrees". `GrammarCandidates.candidates()` turns the
recognizer's hypotheses into a short list of complete grammar sentences ("Rotate right 90 degrees.",
"Grab the water bottle.") and the ASR then scores each one against the same audio through the Whisper decoder
(hearing.Transcriber, `rescore`). A sentence that explains the sound about as well as the free transcript
does is what was said; one that explains it much worse was not, and is dropped.

How the list is built: every distinct wording of the domain's templates (slots as placeholders) is aligned to
each hypothesis word by word (a small edit-distance DP where a literal word costs by spelling and sound, and a
slot absorbs 0-3 words at the cost of its nearest value), the best few wordings are kept, and each slot is
filled with its nearest values (numbers: the heard number, or the usual ones). Free-text slots ("say ...")
are not generated.
"""
from __future__ import annotations

import functools
import heapq
import itertools
from dataclasses import dataclass, field

import jellyfish
import numpy as np
from rapidfuzz import fuzz, process

from .numbers import digits_as_words
from .matching import ENT as _SLOT
from .values import ARTICLES, BARE_ARTICLES

__all__ = ["CandidateSettings", "GrammarCandidates"]

_NEEDS_ARTICLE = frozenset({"location", "surface", "object", "thing"})
_COLOR = "\u00a7color"
_COLOR_OR_DET = frozenset({_COLOR, "your", "my", "our", "this", "that"}) | BARE_ARTICLES


@dataclass
class CandidateSettings:
    """Candidate generation. Costs are in words (a missing or extra word costs 1)."""

    wordings: int = 8  # best skeleton wordings kept per hypothesis
    hypotheses: int = 2  # the transcript and this many-1 n-best alternatives are turned into candidates
    fills: int = 8  # value combinations tried per wording (one slot: its 8 nearest values; two: 3 x 3 ...)
    limit: int = 16  # candidates returned in all (the ASR scores at most AsrSettings.rescore_limit)
    # words one slot may absorb (a leading article aside); None: the most content words of the slot type's values,
    # at least 3 ("a little bit of skim milk" is 5)
    max_span: int | None = None
    missing_slot_cost: float = 1.5  # a slot nobody said
    article_cost: float = 0.3  # an article said on one side only ("take bow" for "take a bow")
    max_cost: float = 0.42  # wordings further than this (edit cost per word) from what was heard are not tried
    join_cost: float = 0.5  # two grammar words heard as one ("back up" as "macup"), on top of their difference
    # hypotheses with more content words than the grammar's longest sentence (its longest wording, each slot holding
    # its longest value) and this many more are no single command (or not one misheard): no candidates. None: 7
    max_words: int | None = 2
    # the usual numbers, as Whisper writes them, when the heard one is no number ("high-tided breeze")
    typical_numbers: dict = field(default_factory=lambda: {
        "angle": ["90 degrees", "45 degrees", "180 degrees", "30 degrees"],
        "length": ["1 meter", "2 meters", "half a meter", "50 centimeters", "3 meters"],
    })


@functools.lru_cache(maxsize=65536)
def _key(text: str) -> str:
    return jellyfish.metaphone(text) if text else ""


@functools.lru_cache(maxsize=262144)
def _word_sim(a: str, b: str) -> float:
    """0..1: the two words are spelled or sound alike ("ramp" ~ "grab" a little, "bick" ~ "pick" much)."""
    if a == b:
        return 1.0
    ka, kb = _key(a), _key(b)
    s = max(fuzz.ratio(a, b), 0.9 * fuzz.ratio(ka, kb) if ka and kb else 0.0)
    return s / 100.0


class _Counts:
    """A wording x item count matrix (literal words, slot types or joined pairs of each wording), kept sparse: a
    wording holds a handful of the grammar's items (home_robot: 6262 wordings x 908 items were 22.7 MB as dense
    float32, ~0.5 MB so). `m @ v` is the dense product, summed in float64."""

    def __init__(self, rows: int) -> None:
        self.rows = rows
        self._r: list[int] = []
        self._c: list[int] = []

    def add(self, row: int, cols: list[int]) -> None:
        self._r += [row] * len(cols)
        self._c += cols

    def done(self) -> "_Counts":
        self.r, self.c = np.array(self._r, np.int64), np.array(self._c, np.int64)
        del self._r, self._c
        return self

    def __matmul__(self, v: np.ndarray) -> np.ndarray:
        return np.bincount(self.r, weights=v[self.c], minlength=self.rows).astype(np.float32) if self.r.size \
            else np.zeros(self.rows, np.float32)

    def row_sums(self) -> np.ndarray:
        return np.bincount(self.r, minlength=self.rows).astype(np.float32)


class GrammarCandidates:
    """Candidate grammar sentences for hypotheses, over one Parser's domain and world.

    Rebuild (a new instance) when the parser's world changes. Thread-safe for reading; never raises on
    bad hypotheses (non-strings and empty strings are skipped).
    """

    def __init__(self, parser, settings: CandidateSettings | None = None):
        self.parser = parser
        self.settings = settings or CandidateSettings()
        d = parser.domain
        # distinct wordings: tokens, with slots as (placeholder, slot type); articles kept for saying them back
        # (numbers are told apart by their slot type: _number_dim)
        from .template import parse_template

        self._wordings: list[tuple[tuple, tuple, int, tuple]] = []  # (tokens, literals less articles, slots, joins)
        seen = set()
        for it in d.intents.values():
            for t in it.templates:
                if any(d.slot_types[r.type].free for r in t.slots):
                    continue  # free text ("say ...") is not generated
                spoken = parse_template(t.source, t.fixed, keep_articles=True)
                for sk, refs in spoken.skeletons(_SLOT):
                    toks, k = [], 0
                    for w in sk.split():
                        if w == _SLOT:
                            r = refs[k]
                            k += 1
                            toks.append((_SLOT, r.type))
                        else:
                            toks.append(w)
                    toks = tuple(toks)
                    if toks not in seen:
                        seen.add(toks)
                        lits = tuple(t for t in toks if isinstance(t, str) and t not in ARTICLES)
                        # literal pairs next to each other (may be heard as one word): "back up"
                        joins = tuple((a, b, a + b) for a, b in zip(toks, toks[1:]) if isinstance(a, str) and
                                      isinstance(b, str) and a not in ARTICLES and b not in ARTICLES)
                        self._wordings.append((toks, lits, sum(1 for t in toks if not isinstance(t, str)), joins))
        self._bound_tables()
        # the most content words one sentence of the grammar can have
        longest_value = {t: max((len([w for w in p.split() if w not in ARTICLES]) for p in by), default=1)
                         for t, by in parser.vocab.by_type.items()}
        longest = max((len(lits) + sum(longest_value.get(t[1], 1) for t in toks if not isinstance(t, str))
                       for toks, lits, _n, _j in self._wordings), default=7)
        self._max_words = 7 if self.settings.max_words is None else longest + self.settings.max_words
        ms = self.settings.max_span
        self._span = {t: max(3, longest_value.get(t, 1)) if ms is None else ms for t in d.slot_types}
        self._widest = max(self._span.values(), default=3)
        self._number_dim = {n: t.number for n, t in d.slot_types.items() if t.number}
        # canonical unit token ("deg") -> the word Whisper writes ("degrees")
        self._unit_display = {}
        self._dim_units: dict[str, list[str]] = {}  # dimension -> its units as said ("meters", "centimeters")
        for canon, u in (d.get("units") or {}).items():
            words = [w for w in u["words"] if w.isalpha()]
            self._unit_display[canon] = max(words, key=len) if words else canon
            self._dim_units.setdefault(u["dimension"], []).append(self._unit_display[canon])
        # slot phrases by type (what can fill a slot), with their sound keys
        self._phrases: dict[str, list[str]] = {}
        self._value_of: dict[str, dict] = {}  # phrase -> the entity it means (several phrases may mean one)
        for tname, by in parser.vocab.by_type.items():
            self._phrases[tname] = sorted(p for p, e in by.items() if not e.value.startswith("<"))
            self._value_of[tname] = dict(by)

        # how a value is said, articles kept ("take bow" -> "take a bow"): Whisper writes them, and a
        # candidate without them explains the sound worse
        from .vocabulary import normalize_name

        self._surface: dict[str, str] = {}
        for t in d.slot_types.values():
            for canon, syns in (t.values or {}).items():
                for raw in [canon, *(syns or [])]:
                    raw = str(raw).replace("_", " ")
                    if normalize_name(raw) != raw.lower():
                        self._surface.setdefault(normalize_name(raw), raw)
        # a listed value is said as the grammar writes it, not as it is keyed ("8 ounce" is "eight ounce")
        for tname, by in parser.vocab.by_type.items():
            if d.slot_types[tname].values:
                for key, ent in by.items():
                    if key != ent.value and not ent.value.startswith("<"):
                        self._surface.setdefault(key, ent.value)
        # sound keys of what a slot can hold, numbers said as words ("12 ounce" sounds like "twelve ounce")
        self._phrase_keys = {t: [_key(digits_as_words(self._surface.get(p, p))) for p in ps]
                             for t, ps in self._phrases.items()}

    def _bound_tables(self) -> None:
        """Count matrices (wording x literal word / slot type / joined pair) for the vectorised lower bounds."""
        lit_ix, type_ix, join_ix = {}, {}, {}
        for _toks, lits, _n, joins in self._wordings:
            for w in lits:
                lit_ix.setdefault(w, len(lit_ix))
            for a, b, j in joins:
                join_ix.setdefault((a, b, j), len(join_ix))
            for t in _toks:
                if not isinstance(t, str):
                    type_ix.setdefault(t[1], len(type_ix))
        n = len(self._wordings)
        self._lit_words, self._types, self._joins = list(lit_ix), list(type_ix), list(join_ix)
        lits, types, joins = _Counts(n), _Counts(n), _Counts(n)
        for k, (toks, ls, _n, js) in enumerate(self._wordings):
            lits.add(k, [lit_ix[w] for w in ls])
            joins.add(k, [join_ix[jn] for jn in js])
            types.add(k, [type_ix[t[1]] for t in toks if not isinstance(t, str)])
        self._L, self._T, self._J = lits.done(), types.done(), joins.done()
        self._join_a = np.array([lit_ix[a] for a, _b, _j in self._joins], np.int64)
        self._join_b = np.array([lit_ix[b] for _a, b, _j in self._joins], np.int64)
        self._n_lits = self._L.row_sums()
        self._n_slots = self._T.row_sums()
        self._size = np.maximum(1.0, self._n_lits + self._n_slots)

    # ---- public -------------------------------------------------------------
    def for_rescoring(self, hypotheses) -> list[str]:
        """The candidates worth scoring against the audio: none when the transcript already reads as an exact
        command, none for a stop (nothing may delay it) and none past "don't ...".
        The callback for hearing.Transcriber.transcribe(rescore=...)."""
        hyps = [h for h in (hypotheses or []) if isinstance(h, str) and h.strip()]
        if not hyps:
            return []
        p = self.parser.parse(hyps[0], alternatives=hyps[1:], remember=False)
        if p.intent == "stop" or (p.outcome == "act" and p.quality >= 1.0):
            return []
        if any(self.parser._negated(self.parser.normalize(h)) for h in hyps):
            return []
        if len(p.parts) > 1:
            return []  # several steps: candidates are single commands, they would drop one
        return self.candidates(hyps[:self.settings.hypotheses])

    def candidates(self, hypotheses, limit: int | None = None) -> list[str]:
        """Complete grammar sentences, best first, in Whisper's style ("Pick up the red cup.")."""
        limit = self.settings.limit if limit is None else limit
        out: list[str] = []
        seen = set()
        per_hyp = []
        heard = set()
        for h in hypotheses or []:
            if not isinstance(h, str) or not h.strip() or len(h) > self.parser.settings.max_chars:
                continue
            words = [w for w in self.parser.normalize(h) if w != ","]
            content = [w for w in words if w not in ARTICLES]
            if not content or len(content) > self._max_words or tuple(words) in heard:
                continue  # "Kitchen go to." and "Kitchen go to" are one hypothesis
            heard.add(tuple(words))
            per_hyp.append(self._for_words(words))
        # interleave the hypotheses' lists so the best of each comes first
        for group in itertools.zip_longest(*per_hyp):
            for c in group:
                if c and c.lower() not in seen:
                    seen.add(c.lower())
                    out.append(c)
        return out[:limit]

    # ---- alignment ----------------------------------------------------------
    def _for_words(self, words: list[str]) -> list[str]:
        """Candidates for one hypothesis' words (articles included: they decide "take a bow" vs "take bow")."""
        s = self.settings
        content = [w for w in words if w not in ARTICLES]
        n = len(content)
        span_cost = {}

        def slot_fill(tname: str, i: int, j: int):
            """Cost and values of a slot holding words[i:j] (its articles aside; none but articles: no fill)."""
            k = (tname, i, j)
            if k not in span_cost:
                inner = [w for w in words[i:j] if w not in ARTICLES]
                span_cost[k] = self._slot_values(tname, " ".join(inner)) if inner and words[j - 1] not in ARTICLES \
                    else (float("inf"), ())
                if inner and words[i] in ARTICLES and span_cost[k][0] < float("inf"):
                    # the article said first may be the value's own ("with some soy milk": some soy milk, a value
                    # apart from soy milk): the span as heard, when it is as near a value
                    heard = self._slot_values(tname, " ".join(words[i:j]))
                    if heard[0] <= span_cost[k][0]:
                        span_cost[k] = heard
            return span_cost[k]

        def content_fill(tname: str, i: int, j: int):
            return self._slot_values(tname, " ".join(content[i:j]))

        # Branch and bound: a literal word costs at least 1 - its best similarity to any heard word, so wordings
        # are aligned in order of that bound until the bound alone is worse than the kept ones.
        # A slot costs at least its cheapest span (or being left out); all wordings at once.
        near = np.array([1.0 - max(_word_sim(t, w) for w in content) for t in self._lit_words], np.float32)
        if self._joins:  # a pair heard as one word saves at most what its two bounds exceed the joined one by
            joined = np.array([1.0 - max(_word_sim(j, w) for w in content) for _a, _b, j in self._joins], np.float32)
            jnear = np.maximum(0.0, near[self._join_a] + near[self._join_b] - joined - s.join_cost)
        else:
            jnear = np.zeros(1, np.float32)
        slot_lb = np.array([min([s.missing_slot_cost] + [
            content_fill(tname, i, j)[0] for i in range(n) for j in range(i + 1, min(n, i + self._span[tname]) + 1)])
            for tname in self._types], np.float32) if self._types else np.zeros(1, np.float32)
        bounds = self._L @ near + self._T @ slot_lb - self._J @ jnear
        bounds = np.maximum(bounds, n - self._n_lits - self._widest * self._n_slots) / np.maximum(self._size, n)
        order = np.argsort(bounds, kind="stable")
        bounded = ((float(bounds[k]), self._wordings[k][0], float(self._size[k])) for k in order)
        scored = []
        keep = 2 * s.wordings  # some kept ones differ only by an article
        top: list[float] = []  # max-heap (negated) of the `keep` best costs so far
        for lb, toks, size in bounded:
            if lb > s.max_cost or (len(top) >= keep and lb >= -top[0]):
                break
            cost, fills = self._align(toks, words, slot_fill)
            cost /= max(size, n)
            if cost > s.max_cost:
                continue
            scored.append((cost, toks, fills))
            heapq.heappush(top, -cost)
            if len(top) > keep:
                heapq.heappop(top)
        scored.sort(key=lambda x: x[0])
        kept, seen = [], set()
        for _c, toks, fills in scored:
            bare = tuple(t for t in toks if t not in ARTICLES)
            if bare not in seen:  # "rotate the right" after "rotate right": an article is no new reading
                seen.add(bare)
                kept.append((toks, fills))
        # the nearest fill of every kept wording first, then the second ones, ...
        renders = [self._render(toks, fills) for toks, fills in kept[:s.wordings]]
        return [c for group in itertools.zip_longest(*renders) for c in group if c]

    def _align(self, toks: tuple, words: list[str], slot_fill):
        """Edit distance of the wording to the words; slot spans chosen on the way (their values kept).

        Articles cost `article_cost` when said on one side only; they never stand for another word.
        """
        s = self.settings
        n = len(words)
        inf = float("inf")
        # dp[j] = (cost, fills) after aligning the wording so far with words[:j]
        art = s.article_cost
        extra = [art if w in ARTICLES else 1.0 for w in words]  # cost of a heard word the wording lacks
        first = [0.0]
        for c in extra:
            first.append(first[-1] + c)
        prev = [(first[j], ()) for j in range(n + 1)]  # words before the wording: extra words
        before, last = None, None  # the column before the previous token, and that token
        for t in toks:
            cur = [(inf, ())] * (n + 1)
            if isinstance(t, str):
                is_art = t in ARTICLES
                # two grammar words heard as one ("back up" -> "macup")
                joined = last + t if before is not None and isinstance(last, str) and last not in ARTICLES \
                    and not is_art else None
                cur[0] = (prev[0][0] + (art if is_art else 1.0), prev[0][1])
                for j in range(1, n + 1):
                    w = words[j - 1]
                    if is_art:
                        sub = 0.0 if w == t else (0.1 if w in ARTICLES else inf)
                    else:
                        sub = inf if w in ARTICLES else 1.0 - _word_sim(t, w)
                    best = min((prev[j - 1][0] + sub, prev[j - 1][1]),
                               (prev[j][0] + (art if is_art else 1.0), prev[j][1]),  # the wording's word was not heard
                               (cur[j - 1][0] + extra[j - 1], cur[j - 1][1]),  # an extra word was heard
                               key=lambda x: x[0])
                    if joined and w not in ARTICLES:
                        c = before[j - 1][0] + 1.0 - _word_sim(joined, w) + s.join_cost
                        if c < best[0]:
                            best = (c, before[j - 1][1])
                    cur[j] = best
            else:
                tname = t[1]
                for j in range(n + 1):
                    best = (prev[j][0] + s.missing_slot_cost, prev[j][1] + ((tname, None),))
                    for k in range(1, self._span.get(tname, 3) + 2):  # + 1 for a leading article
                        i = j - k
                        if i < 0:
                            break
                        c, vals = slot_fill(tname, i, j)
                        if prev[i][0] + c < best[0]:
                            best = (prev[i][0] + c, prev[i][1] + ((tname, vals),))
                    if j and cur[j - 1][0] + extra[j - 1] < best[0]:
                        best = (cur[j - 1][0] + extra[j - 1], cur[j - 1][1])
                    cur[j] = best
            before, last, prev = prev, t, cur
        return prev[n]

    def _slot_values(self, tname: str, text: str) -> tuple[float, tuple[str, ...]]:
        """(cost 0..1 of filling slot type `tname` with the heard text, the nearest values)."""
        s = self.settings
        dim = self._number_dim.get(tname)
        if dim is not None:
            nums = [w for w in text.split() if any(ch.isdigit() for ch in w)]
            if nums:  # the parser's normalize() already made "ninety" 90 and "meters" m
                units = [self._unit_display[w] for w in text.split() if w in self._unit_display] or \
                    self._dim_units.get(dim, [])
                extra = len(text.split()) - len(nums[:1]) - (1 if units and units[0] in text else 0)
                return 0.1 + 0.2 * max(0, extra), tuple(f"{nums[0]} {u}".strip() for u in units or [""])
            return 0.6, tuple(s.typical_numbers.get(dim, [])[:s.fills])
        phrases = self._phrases.get(tname) or []
        if not phrases:
            return 1.0, ()
        by_text = process.extract(text, phrases, scorer=fuzz.ratio, limit=s.fills)
        by_sound = process.extract(_key(digits_as_words(text)), self._phrase_keys[tname], scorer=fuzz.ratio,
                                   limit=s.fills)
        best: dict[str, float] = {}
        for p, sc, _ in by_text:
            best[p] = max(best.get(p, 0.0), sc)
        for _k, sc, idx in by_sound:
            p = phrases[idx]
            best[p] = max(best.get(p, 0.0), 0.9 * sc)
        ranked, meant = [], set()
        for p, sc in sorted(best.items(), key=lambda x: -x[1]):
            v = self._value_of[tname].get(p, p)
            if v not in meant:  # "a lot of milk" and "lot of milk" are one value: one candidate
                meant.add(v)
                ranked.append((p, sc))
        ranked = ranked[:s.fills]
        return 1.0 - ranked[0][1] / 100.0, tuple(p for p, _ in ranked)

    def _render(self, toks: tuple, fills: tuple) -> list[str]:
        s = self.settings
        slots = sum(1 for t in toks if not isinstance(t, str))
        per_slot = max(2, int(round(s.fills ** (1.0 / slots)))) if slots else 1
        options, k, prev = [], 0, None
        for t in toks:
            if isinstance(t, str):
                options.append([t])
                prev = t
                continue
            tname, vals = fills[k] if k < len(fills) else (t[1], None)
            k += 1
            if not vals:
                return []  # a slot nobody said: this wording is not what was heard
            # "the" before a thing or place, once before "red cup", never after "your"/"my"
            art = "the " if (tname in _NEEDS_ARTICLE or tname == "color") and prev not in _COLOR_OR_DET else ""
            options.append([(art + self._surface.get(v, v)).strip() for v in vals[:per_slot] if v])
            prev = _COLOR if tname == "color" else tname
        out = []
        for combo in itertools.islice(itertools.product(*options), s.fills):
            words = " ".join(w for w in combo if w)
            if words:
                out.append(words[0].upper() + words[1:] + ".")
        return out
