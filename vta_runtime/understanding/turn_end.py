"""End of turn by meaning: whether the words heard so far are a whole command of the grammar that nothing can
follow, a whole command the grammar lets go on ("a latte" ... "with milk"), the start of one (a trailing "with",
"a", "of", an open slot), or none of these. The endpointer ends the first sooner, waits its hangover on the
second and holds the third open."""
from __future__ import annotations

from .values import ARTICLES

__all__ = ["COMPLETE", "CONTINUABLE", "OPEN", "UNKNOWN", "TurnEnd"]

COMPLETE = "complete"  # a whole command that no wording of the grammar goes on from: the turn may end now
CONTINUABLE = "continuable"  # a whole command some wording goes on from ("... with $milk"): the usual hangover
OPEN = "open"  # the start of a command: more is coming (hold the turn open)
UNKNOWN = "unknown"  # nothing the grammar can tell: the endpointer's own rule decides


class TurnEnd:
    """Judges partial or final transcripts against one parser's domain and world (thread-safe for reading).

    A word of the grammar that never ends one of its sentences (a joining word, an article, the first words of
    a multi-word value: "with", "and", "a", "of", "lots", "light" in "light roast") leaves the command open;
    a transcript the parser accepts is complete; one that names an intent but lacks a required slot is open.
    """

    #: silence (ms) after a command heard exactly that other wordings go on from only with words that change nothing
    #: ("go to the kitchen" ... "now" / "please"): the turn ends this soon (a "please" after it is heard on its own)
    SETTLE_MS = 128.0

    def __init__(self, parser, settle_ms: float | None = None):
        self.parser = parser
        self.settle_ms = self.SETTLE_MS if settle_ms is None else float(settle_ms)
        d = parser.domain
        final: set[str] = set()
        words: set[str] = set(ARTICLES)
        by_type = parser.vocab.by_type
        for it in d.intents.values():
            for t in it.templates:
                for sk, refs in t.skeletons("\u00a7"):
                    toks = sk.split()
                    k = 0
                    for w in toks:
                        if w == "\u00a7":
                            st = d.slot_types[refs[k].type]
                            k += 1
                            if not (st.number or st.free):
                                words.update(x for ph in by_type.get(st.name, {}) for x in ph.split())
                        else:
                            words.add(w)
                    if not toks:
                        continue
                    last = toks[-1]
                    if last != "\u00a7":
                        final.add(last)
                        continue
                    st = d.slot_types[refs[-1].type]
                    if not (st.number or st.free):  # ("say ..." ends in anything: it decides nothing)
                        final.update(ph.split()[-1] for ph in by_type.get(st.name, {}) if ph)
        joining = words - final
        self._grammar_words = frozenset(words - set(ARTICLES))
        for sep in parser.separators:
            joining.update(sep)
        self.joining = frozenset(joining)
        # the parser's wordings (values as placeholders, articles out), every start of one, and the starts that
        # another slot may follow (not only words like "please")
        self._wordings = frozenset(parser._sk_strings)
        starts, slot_starts, number_starts = set(), set(), set()
        for sk in parser._sk_strings:
            toks = sk.split()
            for k in range(1, len(toks)):
                start = " ".join(toks[:k])
                starts.add(start)
                if any(t in ("\u00a7", "#") for t in toks[k:]):
                    slot_starts.add(start)
                if "#" in toks[k:]:
                    number_starts.add(start)
        self._starts, self._slot_starts = frozenset(starts), frozenset(slot_starts)
        # the starts that a number may follow ("turn left" ... "ninety degrees", "move forward" ... "two meters"): a
        # quantity the parser now fills by its default, so what follows would change the motion
        self._number_starts = frozenset(number_starts)
        # the ends (last three tokens) of those starts: a wording heard with a misheard head ("mm I have a double
        # shot, large ice coffee") is judged by how it ends
        self._slot_start_ends = frozenset(" ".join(st.split()[-3:]) for st in slot_starts)
        te = d.get("turn_end") or {}
        #: silence (ms) the grammar asks for after a whole command another slot may follow / a started one
        self.continue_ms = te.get("continue_ms")
        self.hold_ms = te.get("hold_ms")

    def wait_ms(self, text: str) -> tuple[str, float | None]:
        """(verdict, the silence in ms the grammar asks for before the turn ends, or None: the endpointer's own)."""
        v, wait, _acts = self.assess(text)
        return v, wait

    def assess(self, text: str) -> tuple[str, float | None, bool]:
        """(verdict, wait in ms as `wait_ms`, whether the words are exactly one of the grammar's wordings, every word
        its own, and the parser acts on them as they stand: a command that a wider search of the audio need not look
        past; a word the grammar must stretch to explain, "smallest espresso", "medium-sized mocha", or a lone word,
        leaves it to that search; never raises)."""
        v, wording, outcome, more = self._judge(text)
        wait = None
        exact = wording in self._wordings
        if v == OPEN:
            wait = self.hold_ms
        elif v == CONTINUABLE and (wording in self._slot_starts or (not exact and (
                " ".join(wording.split()[-3:]) in self._slot_start_ends or more))):
            # a command that another slot may follow; one not heard word for word ("gimme a large drip coffee",
            # "a dog roast cappuccino") by what it reads as: an optional slot of its intent still open
            wait = self.continue_ms
            if wait is None and exact and wording not in self._number_starts and outcome == "act" and \
                    self.settle_ms > 0 and not self._is_stop(text):
                # the grammar asks no silence of its own, and what may follow only narrows a command the parser acts on
                # as it stands ("pick up the red cup" ... "from the table"): a whole command, ended as soon as one that
                # only words may follow; a number may change the motion ("turn left" ... "ninety degrees"): the
                # endpointer's continue_ms
                wait = self.settle_ms
        elif v == UNKNOWN and self.continue_ms and any(w in self._grammar_words for w in wording.split()):
            # words of the grammar the text alone cannot place ("gimme a dog roast cappuccino": the audio's rescoring
            # may): as long a silence as for a command that may go on, not the bare hangover
            wait = self.continue_ms
        elif v == CONTINUABLE and self.settle_ms > 0 and not self._is_stop(text) and (
                exact or (outcome == "act" and not more)):
            # only words may follow, no slot: a whole command, heard exactly, or one the parser acts on with no optional
            # slot left open ("move forward one meter": a number read from words) (not a stop: its turn keeps the
            # hangover, so that the stop spotter, which listens until the turn ends, gets its looks at the whole word)
            wait = self.settle_ms
        # (one word is the least context: its n-best decides, as the parser asks of a lone word)
        return v, wait, outcome == "act" and wording in self._wordings and len(text.split()) > 1

    def _is_stop(self, text: str) -> bool:
        toks = [w for w in self.parser.normalize(text) if w != ","]
        return any(toks[:len(w)] == w for w in getattr(self.parser, "_stop_words", ()))

    def judge(self, text: str) -> str:
        """COMPLETE, CONTINUABLE, OPEN or UNKNOWN for the words heard so far (never raises)."""
        return self._judge(text)[0]

    def _more_may_follow(self, p) -> bool:
        """Whether a reading leaves a slot of its intent that a wording may still add ("... with sugar")."""
        it = self.parser.domain.intents.get(p.intent or "")
        if it is None or p.parts or p.intent == "stop":
            return False
        return any(name not in p.slots and not spec.required for name, spec in it.slots.items())

    def _judge(self, text: str) -> tuple[str, str, str]:
        """(verdict, the wording heard, the parse's outcome or "", whether an optional slot of its reading is open)."""
        if not isinstance(text, str) or not text.strip() or len(text) > self.parser.settings.max_chars:
            return UNKNOWN, "", "", False
        try:
            toks = [w for w in self.parser.normalize(text) if w != ","]
        except Exception:  # a judgement is an optimisation: the endpointer's own rule is the fallback
            return UNKNOWN, "", "", False
        if not toks:
            return UNKNOWN, "", "", False
        if toks[-1] in self.joining:
            return OPEN, "", "", False
        p = self.parser.parse(text, remember=False)
        wording = " ".join(self.parser._spot(self.parser._strip_seq(toks, self.parser.fillers))[0])
        if p.outcome in ("act", "confirm"):
            # a wording heard exactly that nothing follows: the end; else (or not heard exactly) it may go on
            return (COMPLETE if wording in self._wordings and wording not in self._starts else CONTINUABLE), wording, \
                p.outcome, self._more_may_follow(p)
        # the start of a wording (one that begins with the command's own words: a lone value is an answer, "the blue
        # one", not the start of a command), or an intent that lacks a slot ("go ...")
        if (wording in self._starts and wording.split()[0] not in ("\u00a7", "#")) or \
                (p.outcome == "clarify" and p.missing and not p.unknown and p.intent):
            return OPEN, wording, p.outcome, False
        return UNKNOWN, wording, p.outcome, False
