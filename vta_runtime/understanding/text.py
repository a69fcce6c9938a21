"""The words of an utterance: normalizing (numbers, units, punctuation), fillers and edges, clauses, negation, stop
clauses, garbled repeats, which ASR alternatives may stand in, and how alike two words look or sound (sound keys).
The one article set is values.ARTICLES."""
from __future__ import annotations

import functools
import re
import unicodedata

import jellyfish
from rapidfuzz import fuzz

from .numbers import FRACTION_HOMOPHONES, NUMBER_RE, NUMBER_WORDS, canonical_units, normalize_numbers, ordinals_as_words
from .values import ARTICLES

__all__ = ["TextReading", "sound_key", "word_similarity", "words_similarity", "same_onset", "misheard_then"]


class TextReading:
    """The Parser's reading of words (a mixin: the Parser holds the domain's word lists it uses: units, fillers,
    edge_fillers, separators, negations, literals, _stop_words, tasks, settings)."""

    # ---- text ---------------------------------------------------------------
    def normalize(self, text: str) -> list[str]:
        """Tokens: lower-case words, digits for spoken numbers, canonical unit words, ',' kept."""
        t = unicodedata.normalize("NFKC", text).lower().replace("\u2019", "'").replace("\u00b0", " deg ")
        t = ordinals_as_words(t.replace("%", " percent "))
        t = re.sub(r"(\d),(\d)", r"\1\2", t)
        t = re.sub(r"(\d)([a-z])", r"\1 \2", t)
        t = re.sub(r"[,;:!?]+", " , ", t)
        t = re.sub(r"(?<!\d)\.|\.(?!\d)", " , ", t)
        t = re.sub(r"[^a-z0-9'., ]+", " ", t)
        toks = [x for w in t.split() for x in _INFORMAL.get(w.strip("'"), (w.strip("'"),))]
        toks = [w for w in toks if w]
        return canonical_units(normalize_numbers(self._misheard_units(toks), self._number_units), self._value_units)

    def _misheard_units(self, toks: list[str]) -> list[str]:
        """A word right after a number that sounds like a unit is that unit ("half a meager", "50 centenigers")."""
        out = list(toks)
        for i in range(1, len(out)):
            w, prev = out[i], out[i - 1]
            if len(w) < 4 or w in self.units or w in self.literals or w in _NOT_UNITS or w in NUMBER_WORDS:
                continue
            after_number = re.fullmatch(NUMBER_RE, prev) or prev in NUMBER_WORDS or \
                (prev in ("a", "an") and i >= 2 and (out[i - 2] in NUMBER_WORDS or out[i - 2] in FRACTION_HOMOPHONES))
            if not after_number:
                continue
            best = max(((word_similarity(w, u), u) for u in self._unit_words_long), default=(0.0, ""))
            if best[0] >= self.settings.unit_cutoff:
                out[i] = best[1]
        return out

    @staticmethod
    def _strip_seq(tokens: list[str], seqs: list[list[str]]) -> list[str]:
        out, i = [], 0
        while i < len(tokens):
            for s in seqs:
                if s and tokens[i:i + len(s)] == s:
                    i += len(s)
                    break
            else:
                out.append(tokens[i])
                i += 1
        return out

    def _strip_edges(self, tokens: list[str]) -> list[str]:
        changed = True
        while changed and tokens:
            changed = False
            for s in self.edge_fillers:
                if s and tokens[:len(s)] == s:
                    tokens, changed = tokens[len(s):], True
                if s and len(tokens) >= len(s) and tokens[-len(s):] == s:
                    tokens, changed = tokens[:-len(s)], True
        return tokens

    def _clauses(self, tokens: list[str]) -> list[list[str]]:
        clauses, cur, i = [], [], 0
        while i < len(tokens):
            for s in self.separators:
                if tokens[i:i + len(s)] == s:
                    clauses.append(cur)
                    cur = []
                    i += len(s)
                    break
            else:
                cur.append(tokens[i])
                i += 1
        clauses.append(cur)
        return [[w for w in c if w != ","] for c in clauses if [w for w in c if w != ","]]

    def _negated(self, tokens: list[str]) -> bool:
        toks = [w for w in tokens if w != ","]
        return any(toks[i:i + len(n)] == n for n in self.negations for i in range(len(toks)))

    def _stop_led(self, tokens: list[str]) -> bool:
        """Some clause begins with a stop word ("stop walking immediately", "ok, halt"): never missed."""
        for c in self._clauses(tokens):
            c = self._strip_edges(c)
            if any(c[:len(w)] == w for w in self._stop_words):
                return True
        return False

    def _echo(self, tail: list[str], before: list[str]) -> bool:
        """tail sounds like the start of what came before (a garbled repeat at the end of a transcript); a tail
        with a command verb of its own ("..., and provide a fact") is a step not understood, never an echo."""
        if any(self.tasks.is_verb(w) and w not in before for w in tail):
            return False
        k_tail = sound_key([w for w in tail if w not in ARTICLES])
        k_head = sound_key([w for w in before if w not in ARTICLES])[:len(k_tail) + 1]
        return len(k_tail) >= 2 and fuzz.ratio(k_tail, k_head) >= self.settings.echo_cutoff

    def _usable_alternatives(self, text, alternatives) -> list[str]:
        """The ASR's n-best alternatives that may stand in for the best transcript.

        An alternative never drops a negation the best one heard ("Don't go to the kitchen" -> "Go to the
        kitchen."), and must stay close to it: a beam that wandered off ("Call my mom" -> "Go home.") is no
        second reading of the same sound.
        """
        alts = [a for a in (alternatives or []) if isinstance(a, str) and a.strip()][:self.settings.max_alternatives]
        if not alts or not isinstance(text, str) or len(text) > self.settings.max_chars:
            return alts if isinstance(text, str) and text.strip() else alts[:0]
        base = self.normalize(text)
        negated = self._negated(base)
        out, seen = [], {tuple(base)}
        for a in alts:
            if len(a) > self.settings.max_chars:
                continue
            toks = self.normalize(a)
            if tuple(toks) in seen:
                continue  # the same words again ("Go home." / "Go home"): nothing new to parse
            seen.add(tuple(toks))
            if negated and not self._negated(toks):
                continue
            if fuzz.ratio(" ".join(base), " ".join(toks)) < self.settings.alternative_similarity:
                continue
            out.append(a)
        return out


# words after a number that are real words, not misheard units ("five minutes" is no "five meters")
# how recognizers write some spoken contractions: the words the grammar knows them by
_INFORMAL = {"gimme": ("give", "me"), "lemme": ("let", "me")}
_NOT_UNITS = frozenset({"minute", "minutes", "second", "seconds", "hour", "hours", "times", "percent", "people",
                        "persons", "more", "less", "items", "things", "objects", "steps"})
_VOICING = str.maketrans("BDGVZM", "PTKFSP")  # b/p, d/t, g/k, v/f, z/s, m/b: what a recognizer confuses most





@functools.lru_cache(maxsize=65536)  # a closed vocabulary against what a recognizer says: few distinct pairs
def word_similarity(a: str, b: str) -> float:
    """0-100: how alike two words look or sound (rapidfuzz ratio of the words, or of their sound keys)."""
    if a == b:
        return 100.0
    r = fuzz.ratio(a, b)
    ka, kb = sound_key([a]), sound_key([b])
    if ka and kb:
        # sound keys are short: the same key is strong evidence, a near key only as good as the spelling
        r = max(r, 90.0 if ka == kb else fuzz.ratio(ka, kb) * 0.9)
    return r


def words_similarity(heard: list[str], value: list[str], min_word: float = 55.0) -> float:
    """0-100: word by word when the counts agree ("new cup" ~ "blue cup"), else as one run-together word
    ("mad room" ~ "bedroom"); extra heard words before a value cost ("turn bathroom" ~ "bathroom")."""
    if len(heard) == len(value):
        # a changed word must at least start with the same sound ("madroom" ~ bedroom; "room" is no bedroom)
        sims = [word_similarity(a, b) if same_onset(a, b) else 0.0 for a, b in zip(heard, value)]
        # one right word must not carry a wrong one ("to car" is not "to right")
        return sum(sims) / len(sims) if min(sims) >= min_word else 0.0
    if len(heard) == len(value) + 1 and heard[1:] == value:
        return 75.0  # one stray word before an exact value ("go turn the bathroom": "to" misheard)
    if min(len(heard), len(value)) == 1 and max(len(heard), len(value)) == 2:
        return word_similarity("".join(heard), "".join(value)) * 0.95  # "mad room" ~ "bedroom"
    return 0.0


def same_onset(a: str, b: str) -> bool:
    """Equal words, or words whose sound keys begin alike."""
    if a == b:
        return True
    ka, kb = sound_key([a]), sound_key([b])
    return bool(ka and kb and ka[0] == kb[0])


def misheard_then(word: str) -> bool:
    """A short word that may be "then" misheard ("men", "n", "nem", "ten"): it keeps the nasal."""
    return len(word) <= 4 and ("n" in word or "m" in word)


def sound_key(words: list[str]) -> str:
    """Metaphone of the words run together, voicing folded: "be cup", "beacop" and "pick up" -> "PKP"."""
    return jellyfish.metaphone("".join(words)).translate(_VOICING)

