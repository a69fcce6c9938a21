"""The parser: text (+ ASR confidence and alternatives) -> intent, slots, plan and a decision."""
from __future__ import annotations

import bisect
import functools
import re
import time
import unicodedata
from dataclasses import dataclass, field

import jellyfish
from rapidfuzz import fuzz, process

from .context import DialogContext
from .corrections import split_correction
from .domain import Domain, Intent, load_domain
from .numbers import FRACTION_HOMOPHONES, NUMBER_RE, NUMBER_WORDS, canonical_units, normalize_numbers, ordinals_as_words, unit_forms, units_in
from .questions import Answers
from .tasks import TaskParser, TaskResult
from .template import SlotRef, Template
from .values import ARTICLES as _ARTICLES
from .vocabulary import Entity, Vocabulary, WorldView, normalize_name

__all__ = ["Parser", "ParserSettings", "ParseOutcome", "OUTCOMES"]

OUTCOMES = ("act", "confirm", "clarify", "reject")
_RANK = {"act": 0, "confirm": 1, "clarify": 2, "reject": 3}
_ENT, _NUMPH = "\u00a7", "#"  # placeholders for slot values in fuzzy skeletons
_TYPE_WORDS = {"location": "place", "surface": "place", "object": "object", "thing": "thing", "person": "person",
               "color": "color", "gesture": "gesture", "linear_direction": "direction", "turn_direction": "direction"}


@dataclass
class ParserSettings:
    """Parser tuning. None means: take the value from the domain's `decision` section."""

    act_threshold: float | None = None  # confidence at/above which a command is acted on
    confirm_threshold: float | None = None  # at/above: ask "did you mean"; below: reject
    asr_weight: float | None = None  # confidence = match_quality * asr_confidence ** asr_weight
    max_chars: int = 400  # longer input is refused (nobody speaks a 10 kB command)
    max_clauses: int = 6  # at most this many steps in one utterance
    max_alternatives: int = 4  # ASR alternatives tried besides the best transcript
    alternative_penalty: float = 0.95  # an alternative must be clearly better to win
    alternative_similarity: float = 60.0  # rapidfuzz ratio to the best transcript an alternative needs to be tried
    fuzzy_cutoff: float = 70.0  # rapidfuzz score (0-100) below which a skeleton does not match
    entity_cutoff: float = 80.0  # rapidfuzz ratio for a near-miss slot word ("kitchin")
    phonetic_cutoff: float = 60.0  # lower ratio accepted when the metaphone keys agree ("cop" ~ "cup")
    fuzzy_factor: float = 0.92  # a fuzzy match is worth at most this much of an exact one
    head_cutoff: float = 80.0  # rapidfuzz ratio of sound keys for a misheard opening phrase ("be cup" ~ "pick up")
    # Loose matching inside a slot's closed value set, where the grammar says which slot a word fills
    # ("walk to the madroom" -> bedroom, "pick up the new cup" -> blue cup, "half a meager" -> meter):
    loose_cutoff: float = 70.0  # word-by-word similarity (spelling or sound, 0-100) to accept a value
    loose_margin: float = 5.0  # ... and by this much better than the best other value (else: unknown)
    head_loose_cutoff: float = 65.0  # down to here a misheard opening phrase is only confirmed ("ramp" ~ "grab")
    echo_cutoff: float = 60.0  # sound-key ratio at which a rejected last clause is a repeat of the start, dropped
    unit_cutoff: float = 70.0  # similarity of a word right after a number to a unit word ("meager" ~ "meter")
    loose_quality: float = 0.8  # match quality of such a value; x fuzzy_factor stays below act: confirmed, not acted
    # Grammar sentences the ASR scored against the audio (hearing.Transcriber rescore): the margin is the mean token
    # log-probability of the sentence minus the transcript's. Calibrated on benchmarks/speech_eval.py --calibrate
    # (its own voices, sentences and seed, not the benchmark's; docs/domain-format.md has the figures).
    rescore_act_margin: float = 0.0  # at/above: the sentence explains the sound as well as the transcript: act
    rescore_confirm_margin: float = -3.0  # at/above: "did you mean ...?"; below: not what was said
    rescore_replace_margin: float = -2.0  # from here a sentence's question replaces the transcript's own one
    rescore_act_gap: float = 0.5  # acting also needs this lead over the best sentence that means something else
    rescore_short_penalty: float = 1.0  # margin lost by a sentence shorter than what was heard, pro rata
    clock: object = None  # a zero-argument callable giving a datetime: what "the time" is (None: the wall clock)
    debug: bool = False  # raise instead of skipping a task reading that failed (tests, benchmarks)


@dataclass
class ParseOutcome:
    """What was understood and decided. `to_json()` is the `vta parse --json` contract."""

    text: str
    outcome: str = "reject"
    intent: str = ""
    slots: dict = field(default_factory=dict)
    plan: list[dict] = field(default_factory=list)
    confidence: float = 0.0
    reply: str = ""
    missing: list[str] = field(default_factory=list)
    parts: list["ParseOutcome"] = field(default_factory=list)  # one per clause of a multi-step utterance
    resolved: dict = field(default_factory=dict)  # slot values filled from context/world (e.g. color)
    quality: float = 0.0  # match quality before the ASR confidence is folded in
    parse_ms: float = 0.0
    unknown: dict = field(default_factory=dict)  # slot -> the unknown value heard
    understood: bool = False  # an intent was recognized (even if the decision is clarify/reject)
    choices: list = field(default_factory=list)
    act_reply: str = ""  # what to say when a confirmed command is executed  # for an ambiguous reference: the values to choose from

    def to_json(self) -> dict:
        return {"outcome": self.outcome, "intent": self.intent or None, "slots": dict(self.slots),
                "plan": [dict(s) for s in self.plan], "confidence": round(float(self.confidence), 4),
                "reply": self.reply}


@dataclass
class _Match:
    intent: Intent
    slots: dict  # name -> Entity | float | str (free text)
    quality: float
    unknown: dict = field(default_factory=dict)
    template: Template | None = None


def _fmt(v) -> str:
    if isinstance(v, float):
        return str(int(v)) if v.is_integer() else f"{v:g}"
    return "you" if v == "user" else str(v)


class Parser:
    """Understands commands of one domain against the current world. `parse` never raises."""

    def __init__(self, domain: Domain | str = "home_robot", settings: ParserSettings | None = None):
        self.domain = load_domain(domain) if isinstance(domain, str) else domain
        s = settings or ParserSettings()
        dec = self.domain.get("decision") or {}
        self.settings = s
        self.act_threshold = s.act_threshold if s.act_threshold is not None else float(dec.get("act", 0.74))
        self.confirm_threshold = s.confirm_threshold if s.confirm_threshold is not None else float(dec.get("confirm", 0.5))
        self.asr_weight = s.asr_weight if s.asr_weight is not None else float(dec.get("asr_weight", 0.5))
        d = self.domain
        self.units = {}
        self.unit_info = {}
        for canon, u in (d.get("units") or {}).items():
            self.unit_info[canon] = (u["dimension"], float(u["scale"]))
            for w in u["words"]:
                self.units[w.lower()] = canon
        self._unit_words_long = sorted(w for w in self.units if len(w) >= 4)
        # unit words the grammar's values hold without declaring a unit ("twelve ounce"): "12 oz" must meet them
        self._value_units = units_in([p for t in d.slot_types.values() for v, syn in t.values.items()
                                      for p in (v, *syn)]) - set(self.units)
        # ... read as units after a number ("one liter" is "1 liter"), the domain's own units first
        self._number_units = {**unit_forms(self._value_units), **self.units}
        self.edge_fillers = sorted((normalize_name(f).split() for f in d.get("edge_fillers") or []), key=len, reverse=True)
        self.fillers = sorted((normalize_name(f).split() for f in d.get("fillers") or []), key=len, reverse=True)
        self.negations = sorted((normalize_name(f).split() for f in d.get("negations") or []), key=len, reverse=True)
        self._negation_words = {w for n in self.negations for w in n}
        self.separators = sorted((s.lower().split() for s in d.get("separators") or []), key=len, reverse=True)
        self.literals = {w for it in d.intents.values() for t in it.templates for w in _literal_words(t)}
        self._literal_list = sorted(self.literals)
        risks = d.get("risk_classes") or {}
        self.risks = {k: dict(v or {}) for k, v in risks.items()}
        # skeletons are world-independent: build once
        self._skeletons: list[tuple[str, Intent, Template, tuple[SlotRef, ...]]] = []
        for it in d.intents.values():
            for t in it.templates:
                if any(d.slot_types[r.type].free for r in t.slots):
                    continue  # free text cannot be matched fuzzily
                for sk, refs in t.skeletons(_ENT):
                    sk = " ".join(_NUMPH if (w == _ENT and r_is_num) else w for w, r_is_num in
                                  _mark_numbers(sk, refs, d))
                    self._skeletons.append((sk, it, t, refs))
        # one entry per distinct wording (many templates share them): fewer strings to score
        self._sk_index: dict[str, list[int]] = {}
        for k, (sk, *_rest) in enumerate(self._skeletons):
            self._sk_index.setdefault(sk, []).append(k)
        self._sk_strings = sorted(self._sk_index, key=len)
        self._sk_lens = [len(x) for x in self._sk_strings]
        # the same wordings with their words sorted: token_sort_ratio is ratio of these, sorted once here
        # instead of on every fuzzy parse (same scores, same lengths, so the same length window applies)
        self._sk_sorted = [" ".join(sorted(x.split())) for x in self._sk_strings]
        # sound keys of the grammar words a command starts with ("pick up", "nod your head"): the recognizer's
        # worst errors are whole-word mishearings there ("be cup the red cup", "add your head")
        heads: dict[str, set[str]] = {}
        for sk in self._sk_index:
            lead = []
            for w in sk.split():
                if w in (_ENT, _NUMPH) or len(lead) == 3:
                    break
                lead.append(w)
                heads.setdefault(_sound_key(lead), set()).add(" ".join(lead))
        self._heads = {k: sorted(v) for k, v in heads.items() if len(k) >= 3}
        self._head_keys = sorted(self._heads)
        # whole tasks (people, described objects, questions, compositions): tasks.py, words in the domain's `tasks`
        self.tasks = TaskParser(self.domain, Answers(self.domain.get("tasks") or {}, clock=s.clock))
        self.task_errors: list[str] = []  # task readings that failed (kept short): never a crash, but not silent
        self._stop_words = sorted((normalize_name(w).split() for w in d.get("stop_words") or []), key=len, reverse=True)
        self._corrections = sorted((normalize_name(w).split() for w in d.get("corrections") or []), key=len,
                                   reverse=True)
        self.update_world(None)

    # ---- world --------------------------------------------------------------
    def update_world(self, world_state) -> None:
        """Take a messages.WorldState (None: the domain's world_defaults). Its names become slot values."""
        if world_state is None:
            world = WorldView.from_defaults(self.domain.get("world_defaults") or {})
        elif isinstance(world_state, WorldView):
            world = world_state
        else:
            world = WorldView.from_world_state(world_state)
            if not (world.places or world.furniture or world.objects):
                world = WorldView.from_defaults(self.domain.get("world_defaults") or {})
            elif not world.people:
                # a WorldState names no people (no field for them yet): the household the domain lists stays known
                world.people = WorldView.from_defaults(self.domain.get("world_defaults") or {}).people
        if getattr(self, "vocab", None) is not None and world.names() == self.world.names():
            # the body republishes the world twice a second; rebuilding the vocabulary costs tens of ms on the
            # caller's loop, and the same names give the same vocabulary: only where things are is new
            self.world = world
            self.vocab.world = world
            self.tasks.world = world
            return
        self.world = world
        self.vocab = Vocabulary(self.domain, self.world, key=self._phrase_words)
        self._longest = max((len(p.split()) for p in self.vocab.phrases), default=1)
        self._article_phrases: dict[tuple[str, int], list[str]] = {}  # (article, words) -> values beginning so
        for ph in self.vocab.phrases:
            first = ph.split()[0]
            if first in _ARTICLES and " " in ph:
                self._article_phrases.setdefault((first, len(ph.split())), []).append(ph)
        self._compile()
        self.tasks.update_world(self.world)

    def _phrase_words(self, phrase: str) -> list[str]:
        """A value or name in the words the parser reads speech as: it is found by these."""
        return [w for w in self.normalize(phrase) if w != ","]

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
                    if any(r.type in _COLORED_TYPES for r in wild):
                        # a described object is longer than a name ("the object on top of the cookies")
                        pats.update({r.type: _DESCRIBED_SPAN for r in wild if r.type in _COLORED_TYPES})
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
        self._bare_keys = {ph: _sound_key(ph.split()) for ph, *_ in self._bare}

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
        toks = [w.strip("'") for w in t.split()]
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
            best = max(((_word_similarity(w, u), u) for u in self._unit_words_long), default=(0.0, ""))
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

    # ---- parse --------------------------------------------------------------
    def parse(self, text, context: DialogContext | None = None, asr_confidence: float = 1.0,
              alternatives: list[str] | None = None, remember: bool = True,
              rescored: list[tuple[str, float]] | None = None) -> ParseOutcome:
        """Understand one utterance. With a context, its mentions are remembered (remember=False: not).

        rescored: grammar sentences the ASR scored against the audio, best first, as (text, margin) (see
        ParserSettings.rescore_*); used only when the transcript and its alternatives give no act.
        """
        t0 = time.perf_counter()
        try:
            asr = float(asr_confidence)
            asr = 0.0 if asr != asr else min(max(asr, 0.0), 1.0)
        except (TypeError, ValueError):
            asr = 0.0
        texts = [text] + self._usable_alternatives(text, alternatives)
        best = None
        for k, tx in enumerate(texts):
            p = self._parse_one(tx, context, asr * (self.settings.alternative_penalty if k else 1.0))
            if best is None or (_RANK[p.outcome], -p.confidence) < (_RANK[best.outcome], -best.confidence):
                best = p
            if k == 0 and p.outcome == "act" and p.quality >= 1.0:
                break  # an exact match of the best transcript: a penalized alternative cannot rank higher
        if best.outcome != "act" and rescored:
            best = self._rescued(best, texts, context, asr, rescored)
        if best.outcome == "act" and len(texts) > 1 and any(self._negated(self.normalize(t)) for t in texts) \
                and not self._negated(self.normalize(best.text)):
            # the recognizer is unsure whether "don't" was said: never act on the reading without it
            best.outcome = "confirm"
            best.reply = _did_you_mean(best.act_reply or best.reply)
        best.parse_ms = (time.perf_counter() - t0) * 1000.0
        if context is not None and remember and best.outcome != "reject":
            context.remember(best)
        return best

    def _rescued(self, best: ParseOutcome, texts: list, context, asr: float, rescored) -> ParseOutcome:
        """The best grammar sentence that sounds like what was said, if it beats the transcript's reading."""
        s = self.settings
        if any(isinstance(t, str) and self._negated(self.normalize(t)) for t in texts):
            return best  # "don't ..." was heard: no sentence without the "don't" may stand in
        try:
            pairs = [(str(c), float(m)) for c, m in rescored][:s.max_alternatives * 4]
        except (TypeError, ValueError):
            return best
        def content(text: str) -> int:  # words that carry the command: no articles, fillers or politeness
            toks = self._strip_edges(self._strip_seq(self.normalize(text), self.fillers))
            return len([w for w in toks if w not in _ARTICLES and w != ","])

        heard = content(texts[0]) if isinstance(texts[0], str) else 0
        readings = []  # (margin, parse) of the sentences that read as a command, best first
        for cand, margin in pairs:
            if not (margin == margin) or len(cand) > s.max_chars:
                continue  # NaN
            # the decoder's per-token mean favours a sentence that leaves the hard part out ("Turn left." for
            # "turn left forty-five degrees"): a sentence shorter than what was heard pays for the words it drops
            words = content(cand)
            if heard:
                margin -= s.rescore_short_penalty * max(0.0, 1.0 - words / heard)
            if margin < s.rescore_confirm_margin:
                continue
            p = self._parse_one(cand, context, asr)
            if p.outcome in ("act", "confirm"):
                readings.append((margin, p))
        if not readings:
            return best
        readings.sort(key=lambda r: -r[0])
        margin, p = readings[0]
        # the next best sentence that means something else: a near tie between two commands is no answer
        rival = next((m for m, q in readings[1:] if (q.intent, q.slots) != (p.intent, p.slots)), None)
        if p.outcome == "act" and (margin < s.rescore_act_margin or
                                   (rival is not None and margin - rival < s.rescore_act_gap)):
            p.outcome = "confirm"
            p.reply = _did_you_mean(p.act_reply or p.reply)
        if _RANK[p.outcome] < _RANK[best.outcome]:
            return p  # a question beats giving up; acting beats a question
        if p.outcome == best.outcome == "confirm" and margin >= s.rescore_replace_margin and p.confidence > best.confidence:
            return p  # two questions: the one the audio supports well enough
        return best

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

    def _negated(self, tokens: list[str]) -> bool:
        toks = [w for w in tokens if w != ","]
        return any(toks[i:i + len(n)] == n for n in self.negations for i in range(len(toks)))

    def _reject(self, text: str, reply: str, examples: bool = True) -> ParseOutcome:
        if examples:
            reply = f"{reply} {self.examples_reply()}"
        return ParseOutcome(text=text, outcome="reject", reply=reply)

    def examples_reply(self, n: int = 3) -> str:
        """ "You can say, for example: 'a', 'b' or 'c'." """
        ex = [f"'{e}'" for e in self.domain.examples[:n]] or ["'stop'"]
        return "You can say, for example: " + (", ".join(ex[:-1]) + " or " + ex[-1] if len(ex) > 1 else ex[0]) + "."

    def _parse_one(self, text, context, asr: float) -> ParseOutcome:
        """One transcript: a stop-led clause is a stop; a self-correction replaces what it corrects; a task (people,
        described objects, questions, compositions) is read by the task parser; the rest by the templates."""
        if not isinstance(text, str) or not text.strip() or len(text) > self.settings.max_chars:
            return self._parse_templates(text, context, asr)
        tokens = self._strip_seq(self.normalize(text), self.fillers)
        if self._stop_led(tokens):
            return ParseOutcome(text=text, outcome="act", intent="stop", plan=[{"action": "stop"}], confidence=1.0,
                                quality=1.0, reply=self.domain.intents["stop"].replies.get("act", "Stopping."),
                                understood=True)
        fix = split_correction(tokens, self._corrections, self._negation_words)
        if fix is not None:
            return self._corrected(text, fix, context, asr)
        if self._negated(tokens):
            return self._parse_templates(text, context, asr)
        try:
            task = self.tasks.parse(tokens, context)
        except (ValueError, KeyError, IndexError, AttributeError, TypeError) as exc:  # a reading gone wrong is none
            if self.settings.debug:
                raise
            self.task_errors[:] = self.task_errors[-9:] + [f"{type(exc).__name__}: {exc}"]
            task = None
        if task is not None and task.task_like and task.outcome != "reject" and not task.unknown:
            return self._from_task(text, task, asr)  # every word explained: the templates have nothing to add
        base = self._parse_templates(text, context, asr)
        if task is None:
            return base
        if not task.task_like:
            # a plain command: the templates know it best, unless they could not act on it (or were unsure and the
            # task reading explains every word and acts)
            if task.outcome == "clarify" and base.outcome == "reject" and not task.unknown:
                return self._from_task(text, task, asr)  # "the red cup" alone: asking what to do beats refusing
            if task.outcome not in ("act", "confirm") or (base.outcome in ("act", "confirm") and (
                    task.unknown or not (base.quality < 1.0 and task.outcome == "act"))):
                return base
        elif task.outcome == "reject":
            if base.outcome in ("act", "confirm") or not task.grounded:
                return base
        elif base.outcome in ("act", "confirm") and task.unknown:
            return base  # the task reading left words out; the templates explained them
        return self._from_task(text, task, asr)

    def _stop_led(self, tokens: list[str]) -> bool:
        """Some clause begins with a stop word ("stop walking immediately", "ok, halt"): never missed."""
        for c in self._clauses(tokens):
            c = self._strip_edges(c)
            if any(c[:len(w)] == w for w in self._stop_words):
                return True
        return False

    def _corrected(self, text: str, fix: tuple[list[str], list[str]], context, asr: float) -> ParseOutcome:
        """ "go to the kitchen, no wait, the bedroom": the part after the correction replaces what it corrects; a
        whole command replaces the whole, a value (the bedroom, the blue one) the slot of its kind."""
        before, after = (" ".join(w for w in part if w != ",") for part in fix)
        if not after:
            return self._parse_one(before, context, asr)
        new = self._parse_one(after, context, asr)
        if not before or (new.outcome in ("act", "confirm") and new.intent and new.understood and new.plan):
            new.text = text
            return new
        old = self._parse_one(before, context, asr)
        parts = old.parts or [old]
        for k in range(len(parts) - 1, -1, -1):
            part = parts[k]
            if not part.intent or part.intent not in self.domain.intents:
                continue
            intent = self.domain.intents[part.intent]
            names = [n for n in intent.slots if n in part.slots]
            values = self.fill_slots(after, intent, names) if names else {}
            if not values:
                continue
            slots = {n: v for n, v in part.slots.items() if n not in values}
            slots.update(values)
            if "color" in values and "object" not in values and part.slots.get("object"):
                slots["object"] = part.slots["object"]
            fixed = self.complete(part.intent, slots, context, confidence=min(1.0, part.quality or 1.0))
            fixed.text = text
            if len(parts) == 1:
                return fixed
            parts = list(parts)
            parts[k] = fixed
            return self._combine(text, parts)
        new.text = text
        if new.outcome == "reject":
            new.reply = "Sorry, I didn't get what you meant instead. " + self.examples_reply()
        return new

    def _from_task(self, text: str, r: TaskResult, asr: float) -> ParseOutcome:
        """A task reading as a ParseOutcome, decided like any other (confidence from how much was explained)."""
        conf = r.quality * (asr ** self.asr_weight if asr > 0 else 0.0)
        out = ParseOutcome(text=text, outcome=r.outcome, intent=r.intent, slots=dict(r.slots), plan=list(r.plan),
                           confidence=conf, reply=r.reply, missing=list(r.missing), quality=r.quality,
                           understood=bool(r.intent), choices=list(r.choices), act_reply=r.reply)
        if len(r.parts) > 1:
            out.parts = [ParseOutcome(text=text, outcome="act" if k < len(r.parts) - 1 else r.outcome, intent=i,
                                      slots=dict(sl), quality=r.quality, understood=True, confidence=conf,
                                      missing=list(r.missing) if k == len(r.parts) - 1 else [])
                         for k, (i, sl) in enumerate(r.parts)]
        if r.outcome == "act":
            if conf >= self.act_threshold:
                out.outcome = "act"
            elif conf >= self.confirm_threshold:
                out.outcome = "confirm"
                out.reply = _did_you_mean(r.phrase or r.reply or "do that")
            else:
                out.outcome, out.plan = "reject", []
                out.reply = f"Sorry, I'm not sure what you meant. {self.examples_reply()}"
        elif r.outcome == "reject":
            out.plan = []
        return out

    def _parse_templates(self, text, context, asr: float) -> ParseOutcome:
        if not isinstance(text, str):
            return self._reject(str(type(text).__name__), "I can only understand text.", False)
        shown = text if len(text) <= 200 else text[:200] + "..."
        if not text.strip():
            return self._reject(text, "I didn't hear a command.")
        if len(text) > self.settings.max_chars:
            return self._reject(shown, "That is too long for a command; please say one thing at a time.")
        tokens = self._strip_seq(self.normalize(text), self.fillers)
        clauses = self._clauses(tokens)
        clauses = [c for c in clauses if self._strip_edges(c)]  # "hey robot, ..." is no step
        if not clauses:
            return self._reject(text, "I didn't hear a command.")
        if len(clauses) > self.settings.max_clauses:
            return self._reject(text, f"That is too many steps at once; at most {self.settings.max_clauses}, please.", False)
        ctx = (context or DialogContext()).copy()
        held = self.world.held_object
        parts, spans = [], []
        for c in clauses:
            part = self._parse_clause(" ".join(c), c, ctx, asr, held)
            if part.outcome in ("reject", "confirm") and spans and len(c) >= 2 and _misheard_then(c[0]) and \
                    c[0] not in self.literals and c[0] not in self._negation_words:
                # a misheard "then" after "and" ("and men wave", "Nem turn left"): the rest may be a command
                rest = self._parse_clause(" ".join(c[1:]), c[1:], ctx, asr * self.settings.alternative_penalty, held)
                if _RANK[rest.outcome] < _RANK[part.outcome]:
                    part = rest
            if part.outcome == "reject" and spans and parts[-1].outcome != "reject" and c is clauses[-1] and \
                    self._echo(c, [w for sp in spans for w in sp]):
                # the recognizer ran on and repeated the start, garbled ("Turn right. Don ride"): not a second step
                parts[-1].confidence *= self.settings.alternative_penalty
                continue
            if part.outcome == "reject" and spans:
                # ASR punctuation splits too eagerly ("Pick up, the red cup."): a clause that means nothing on
                # its own is tried joined to the one before it
                joined = spans[-1] + c
                merged = self._parse_clause(" ".join(joined), joined, ctx, asr, held)
                if merged.outcome != "reject":
                    parts[-1], spans[-1], part = merged, joined, merged
                    if part.intent == "pick":
                        held = "picked"
                    ctx.remember(part)
                    continue
            parts.append(part)
            spans.append(c)
            if part.outcome != "reject":
                ctx.remember(part)
                if part.intent == "pick":
                    held = "picked"
        if len(parts) == 1:
            p = parts[0]
            p.text = text
            return p
        return self._combine(text, parts)

    def _echo(self, tail: list[str], before: list[str]) -> bool:
        """tail sounds like the start of what came before (a garbled repeat at the end of a transcript); a tail
        with a command verb of its own ("..., and provide a fact") is a step not understood, never an echo."""
        if any(self.tasks.is_verb(w) and w not in before for w in tail):
            return False
        k_tail = _sound_key([w for w in tail if w not in _ARTICLES])
        k_head = _sound_key([w for w in before if w not in _ARTICLES])[:len(k_tail) + 1]
        return len(k_tail) >= 2 and fuzz.ratio(k_tail, k_head) >= self.settings.echo_cutoff

    def _combine(self, text: str, parts: list[ParseOutcome]) -> ParseOutcome:
        worst = max(parts, key=lambda p: _RANK[p.outcome])
        out = ParseOutcome(text=text, outcome=worst.outcome, intent="+".join(p.intent or "?" for p in parts),
                           slots={}, confidence=min(p.confidence for p in parts), parts=parts,
                           quality=min(p.quality for p in parts), understood=all(p.understood for p in parts))
        if worst.outcome == "reject":
            ok = [p for p in parts if p.outcome != "reject"]
            bad = next(p for p in parts if p.outcome == "reject")
            out.reply = (f"I understood '{ok[0].text}' but not '{bad.text}'. " if ok else "") + bad.reply
            out.plan = []
        elif worst.outcome == "clarify":
            out.reply, out.missing = worst.reply, list(worst.missing)
        else:
            out.plan = [s for p in parts for s in p.plan]
            out.act_reply = " ".join(p.act_reply or p.reply for p in parts)
            out.reply = " ".join(p.reply for p in parts if p.reply) if worst.outcome == "act" else \
                "Should I " + ", then ".join(_plan_phrase(p) for p in parts) + "? Say yes or no."
        return out

    # ---- one clause ---------------------------------------------------------
    def _parse_clause(self, raw: str, tokens: list[str], ctx, asr: float, held: str) -> ParseOutcome:
        full = self._strip_seq(tokens, self.fillers)
        core = self._strip_edges(full)
        if not core:
            return self._reject(raw, "I didn't hear a command.")
        # "say thank you" needs its edge words; "go to the kitchen now" does not
        m = self._match_exact(full) if full != core else None
        if m is None:
            m = self._match_exact(core)
        if m is None:
            neg = any(core[:len(n)] == n for n in self.negations)
            if neg:
                return self._reject(raw, "Okay, I won't do that.")
            m = self._match_wild(core)
            if m is None or m.unknown:
                # a near miss ("go too the kitchen") beats an unknown value
                f = self._match_fuzzy(core)  # (_spot keeps an article only where a value begins with it)
                if f is not None and (m is None or f.quality >= self.confirm_threshold):
                    m = f
        if m is None:
            m = self._match_misheard_head(core)
        if m is None or m.unknown:
            # "take a move": rather "take a bow?" than "I don't know a direction called 'move'"
            m = self._match_bare_value(core) or m
        if m is None:
            return self._reject(raw, "Sorry, I can't do that.")
        return self._decide(raw, m, ctx, asr, held)

    def _match_misheard_head(self, core: list[str]) -> _Match | None:
        """A clause whose first 1-3 words sound like a grammar phrase ("be cup" ~ "pick up", voicing folded):
        the phrase put in their place must then make the clause match an expression, or nothing is taken.

        Sound keys at least `head_cutoff` alike give a fuzzy match; down to `head_loose_cutoff` ("ramp the water
        bottle" ~ "grab ..."), or a clause that is all head ("macup" ~ "back up", the keys must be equal), or a
        rest that only matches with loosely matched values, give a loose match: confirmed, never acted on.
        """
        st = self.settings
        best = None
        for n in (3, 2, 1):
            if n > len(core) or all(w in self.literals for w in core[:n]) or core[0] in _ARTICLES:
                continue
            whole = n == len(core)  # nothing left to check the repair against: only the same sound will do
            if whole and n > 1:
                continue  # "the blue one" answers a question; only a lone misheard word ("macup") is repaired
            key = _sound_key(core[:n])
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

    def _match_bare_value(self, core: list[str]) -> _Match | None:
        """A clause that sounds like one value of an expression that is that value alone ("take a move" ~
        "take a bow", "add your head" ~ "nod your head"): word by word or by the sound of the whole phrase, clearly
        closer to it than to any other value. A loose match: confirmed, never acted on."""
        words = [w for w in core if w not in _ARTICLES]
        if len(words) < 2 or len(words) > 5 or not self._bare or not all(w.isalpha() for w in words):
            return None  # a lone word is too little to guess from ("nobody" is no "nod"); numbers are no gesture
        st = self.settings
        heard_key = _sound_key(words)
        scores: dict[tuple[str, str], tuple[float, Entity, Intent, Template]] = {}
        for ph, ent, it, t in self._bare:
            pw = ph.split()
            sc = _words_similarity(words, pw)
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
        return _Match(it, {ref.name: ent}, st.fuzzy_factor * st.loose_quality, template=t)

    def _match_exact(self, core: list[str]) -> _Match | None:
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
                best = (n, _Match(it, slots, 1.0, template=t))
        return best[1] if best else None

    def _with_articles(self, s: str, mm, ref: SlotRef) -> str:
        """A matched slot's words, with the articles just before them when the value itself begins with those
        ("with some milk": "some milk", a value apart from "milk"; the template's articles took them)."""
        g = mm.group(ref.name).strip()
        before = s[:mm.start(ref.name)].split()
        table = self.vocab.by_type.get(ref.type) or {}
        for n in range(min(3, len(before)), 0, -1):
            lead = before[-n:]
            if all(w in _ARTICLES for w in lead) and " ".join(lead + [g]) in table:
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
        return table.get(text) or table.get(" ".join(w for w in text.split() if w not in _ARTICLES))

    def _resolve_fuzzy(self, tname: str, text: str) -> tuple[Entity | None, float]:
        table = self.vocab.by_type[tname]
        if text in table:
            return table[text], 1.0
        text = " ".join(w for w in text.split() if w not in _ARTICLES)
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
        words = [w for w in text.split() if w not in _ARTICLES]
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
                sc = _words_similarity(hw, pw, _MIN_WORD_SIMILARITY_COLORED if col else _MIN_WORD_SIMILARITY)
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

    def _match_wild(self, core: list[str]) -> _Match | None:
        s = " ".join(core) + " "
        m = self._match_wild_in(s, self._wild)
        if m is None and _DESCRIBED.search(s):
            # "bring me the object on top of the cookies in the shower": too long for a name, but a description
            # of one; taken only as that (the clarify then asks for the name), never as some other unknown value
            m = self._match_wild_in(s, self._wild_described)
            if m is not None and not (m.unknown and all(
                    m.intent.slots[k].type in _COLORED_TYPES and _DESCRIBED.search(v) for k, v in m.unknown.items())):
                m = None
        return m

    def _match_wild_in(self, s: str, regexes) -> _Match | None:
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
                    col = col.value if isinstance(col, Entity) and ref.type in _COLORED_TYPES else ""
                    ent = self._resolve_loose(ref.type, g.strip(), col)
                    sc = self.settings.loose_quality
                val = " ".join(w for w in g.split() if w not in _ARTICLES)
                if ent is None and val:
                    unknown[ref.name] = val
                elif ent is not None:
                    slots[ref.name] = ent
                    q = min(q, sc)
            key = (len(unknown), -len(slots))
            if best is None or key < best[0]:
                best = (key, _Match(it, slots, q * self.settings.fuzzy_factor if q < 1 else 1.0, unknown, t))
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
            if w in _ARTICLES:
                # an article is a value's own only when a value begins with it ("some skin milk": some skim milk)
                hit = hit or self._article_value_at(words, i)
                if hit is None:
                    i += 1
                    continue
            if hit is None and re.fullmatch(NUMBER_RE, w):
                j = i + 1
                if j < len(words) and words[j] in self.unit_info:
                    j += 1
                out.append(_NUMPH)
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
                out.append(_ENT)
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
                sims = [_word_similarity(a, b) for a, b in zip(heard, ph.split())]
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
            elif len(r[0].split()) == n and min(_word_similarity(a, b) for a, b in
                                                zip(words[i:i + n], r[0].split())) < st.loose_cutoff:
                continue  # a word of another sound in a multi-word value ("was soy milk" is no "some soy milk")
            if any(ch.isdigit() for ch in r[0]) and not any(ch.isdigit() for ch in ph):
                continue  # a value's number is heard as a number, never made up ("once" is no "8 ounce")
            value_words = r[0].split()
            if len(value_words) > n and max(_word_similarity(value_words[-1], b) for b in words[i:i + n]) \
                    < st.loose_cutoff:
                continue  # a value's opening words without its last one name none ("a little bit of" ... no sugar)
            if r[1] >= st.entity_cutoff or key_ok:
                return n, self.vocab.phrases[r[0]], r[0], max(r[1], st.entity_cutoff) / 100.0
        return None

    def _match_fuzzy(self, words: list[str]) -> _Match | None:
        if not words:
            return None
        ties: list[str] = []
        m = self._match_fuzzy_spotted(words, False, ties)
        if m is None and ties:
            m = self._match_fuzzy_spotted(words, True)  # "bick up the red cop": "bick" is "pick", not "back"
        return m

    def _match_fuzzy_spotted(self, words: list[str], literal_first: bool, ties: list | None = None) -> _Match | None:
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

    def _rank(self, query, sk, found, pool, lo, scorer, factor) -> _Match | None:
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
            return _Match(it, slots, q, template=t)
        return None

    def _covered(self, query: list[str], tpl: list[str]) -> bool:
        """Every spoken word must be close to a template word (one stray word allowed in longer sentences)."""
        stray = 0
        for w in query:
            if w in (_ENT, _NUMPH) or w in tpl:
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

    # ---- decision -----------------------------------------------------------
    def _decide(self, raw: str, m: _Match, ctx: DialogContext, asr: float, held: str) -> ParseOutcome:
        it = m.intent
        conf = m.quality * (asr ** self.asr_weight if asr > 0 else 0.0)
        out = ParseOutcome(text=raw, intent=it.name, quality=m.quality, confidence=conf, understood=True)
        slots: dict = dict(m.template.fixed) if m.template else {}
        colors_from_names = {}
        for name, v in m.slots.items():
            if isinstance(v, Entity):
                slots[name] = v.value
                if v.color:
                    colors_from_names[name] = v.color
            else:
                slots[name] = v
        # an object named with its color ("red cup" matched as a whole) keeps the color apart
        if "object" in colors_from_names and "color" in it.slots and not slots.get("color"):
            slots["color"] = colors_from_names["object"]
        if m.unknown:
            name, val = next(iter(m.unknown.items()))
            tname = it.slots[name].type
            known = [_fmt(v) for v in self.vocab.canonical.get(tname, []) if v != "user"][:8]
            out.outcome, out.missing, out.unknown = "clarify", [name], dict(m.unknown)
            out.slots = {k: v for k, v in slots.items() if k not in m.unknown}
            word = _TYPE_WORDS.get(tname, tname.replace("_", " "))
            if word in ("object", "thing") and _DESCRIBED.search(str(val)):
                # "the heaviest object", "the item left of the sink": a description, not a name; ask for the name
                out.reply = f"Which {word} do you mean? I can't tell that from '{val}'; please name it" + \
                    (f", for example: {_or_list(known[:3], 'or')}." if known else ".")
                return out
            out.reply = f"I don't know {'an' if word[0] in 'aeiou' else 'a'} {word} called '{val}'." + \
                (f" I know: {', '.join(known)}." if known else "")
            return out
        return self.complete(it.name, slots, ctx, conf, out, held=held)

    def fill_slots(self, text: str, intent, missing: list[str]) -> dict:
        """Values for `missing` slots (and a color) from a short answer: "the blue one", "kitchen", "two meters"."""
        if not isinstance(text, str) or not text.strip() or len(text) > self.settings.max_chars:
            return {}
        words = [w for w in self._strip_edges(self._strip_seq(self.normalize(text), self.fillers))
                 if w not in _ARTICLES and w != ","]
        _, found = self._spot(words)
        out: dict = {}
        wanted = list(missing) + [n for n in ("color",) if n in intent.slots and n not in missing]
        for name in wanted:
            spec = intent.slots.get(name)
            if spec is None:
                continue
            st = self.domain.slot_types[spec.type]
            for ents, ph, _ in found:
                if st.number and not ents:
                    out[name] = self._value(spec.type, ph)
                    break
                e = next((e for e in ents if e.type == spec.type and not e.value.startswith("<")), None)
                if e is not None:
                    out[name] = e.value
                    if e.color and "color" in intent.slots:
                        out.setdefault("color", e.color)
                    break
            if st.free and name not in out and words:
                out[name] = " ".join(words)
        # only what was asked for counts as an answer; a color alone may answer "which one"
        return out if any(k in out for k in missing) else {}

    def complete(self, intent: str, slots: dict, context: DialogContext | None = None, confidence: float = 1.0,
                 out: ParseOutcome | None = None, held: str | None = None) -> ParseOutcome:
        """Decide on an intent with (merged) slots: resolve references, check world and limits, build the plan."""
        it = self.domain.intents[intent]
        if it.expand == "task":
            r = self.tasks.complete(intent, {k: v for k, v in slots.items() if v not in (None, "")})
            done = self._from_task(out.text if out is not None else "", r, confidence)
            return done
        ctx = context or DialogContext()
        out = out or ParseOutcome(text="", intent=intent, quality=confidence, confidence=confidence, understood=True)
        held = self.world.held_object if held is None else held
        slots = {k: v for k, v in slots.items() if v is not None and v != ""}
        out.outcome, out.missing, out.resolved = "act", [], {}
        world = self.world
        # references: it / the other one / the red one / there
        for name in list(slots):
            v = slots[name]
            if not (isinstance(v, str) and v.startswith("<")):
                continue
            tname = it.slots[name].type
            res = self._resolve_ref(v, tname, slots, ctx, held)
            if res is None:
                out.outcome, out.missing = "clarify", [name]
                out.slots = {k: x for k, x in slots.items() if k != name}
                out.reply = it.replies.get("ask", {}).get(name) or f"Which {_TYPE_WORDS.get(tname, name)} do you mean?"
                return out
            slots.update(res)
        for name, spec in it.slots.items():
            if name not in slots and spec.default is not None:
                slots[name] = float(spec.default) if isinstance(spec.default, (int, float)) and not isinstance(spec.default, bool) else spec.default
        out.slots = dict(slots)
        missing = [n for n, s in it.slots.items() if s.required and n not in slots]
        if missing:
            out.outcome, out.missing = "clarify", missing
            out.reply = it.replies.get("ask", {}).get(missing[0]) or f"What {missing[0].replace('_', ' ')}?"
            return out
        # grounding objects in the world: which one, and is there one at all
        target_obj = None
        if "object" in slots and intent in ("pick", "bring", "place"):
            kind, color = slots["object"], slots.get("color", "")
            cands = world.find(kind, color)
            if not cands:
                others = world.find(kind)
                if others and color:
                    out.outcome, out.missing = "clarify", ["color"]
                    out.reply = f"I don't see a {color} {kind}. I see " + _or_list([f"the {o.name}" for o in others], "and") + "."
                    return out
                out.outcome = "reject"
                out.reply = f"I don't see {_a(kind)} here. {self.examples_reply()}"
                return out
            if len(cands) > 1:
                free = [o for o in cands if not o.held]
                cands = free or cands
            if len(cands) > 1:
                out.outcome, out.missing = "clarify", ["color"]
                out.reply = _or_list([f"the {o.name}" for o in cands], "or").capitalize() + "?"
                out.choices = [o.color for o in cands]
                return out
            target_obj = cands[0]
            if target_obj.color and not slots.get("color"):
                out.resolved["color"] = target_obj.color
        # limits
        for name, v in slots.items():
            spec = it.slots.get(name)
            if spec is None or not isinstance(v, float):
                continue
            st = self.domain.slot_types[spec.type]
            if st.min is not None and v < st.min:
                out.outcome = "reject"
                out.reply = f"{_fmt(v)} is too small; at least {_fmt(float(st.min))}, please."
                return out
            over_hard = st.hard_max is not None and v > st.hard_max
            if (st.max is not None and v > st.max) or over_hard:
                policy = self.risks.get(it.risk, {}).get("on_limit", "confirm")
                limit = st.hard_max if over_hard else st.max
                if over_hard or policy == "refuse":
                    out.outcome = "reject"
                    out.reply = self._render(it.replies.get("refuse") or "I can't do that: {limit} is my limit.",
                                             slots, limit=_fmt(float(limit)))
                    return out
                out.outcome = "confirm"
        out.plan = self._plan(it, slots, target_obj, held)
        act_reply = self._render(it.replies.get("act", "Okay."), slots, resolved=out.resolved)
        out.act_reply = act_reply
        if self.risks.get(it.risk, {}).get("always_confirm"):
            out.outcome = "confirm"
        if out.outcome == "confirm":
            out.reply = self._render(it.replies["confirm"], slots) if "confirm" in it.replies else \
                f"Should I {_plan_phrase(out)}? Say yes or no."
        elif out.confidence >= self.act_threshold:
            out.outcome, out.reply = "act", act_reply
        elif out.confidence >= self.confirm_threshold:
            out.outcome = "confirm"
            out.reply = _did_you_mean(act_reply)
        else:
            out.outcome = "reject"
            out.reply = f"Sorry, I'm not sure what you meant. {self.examples_reply()}"
            out.plan = []
        return out

    def _resolve_ref(self, ref: str, tname: str, slots: dict, ctx: DialogContext, held: str) -> dict | None:
        world = self.world
        if ref == "<there>":
            return {k: ctx.last_place for k in [n for n, v in slots.items() if v == ref]} if ctx.last_place else None
        name = next(n for n, v in slots.items() if v == ref)
        def as_slot(kind: str, color: str) -> dict:
            if tname == "thing":
                return {name: f"{color} {kind}".strip()}
            return {name: kind, **({"color": color} if color else {})}
        if ref == "<it>":
            if ctx.last_object:
                return as_slot(ctx.last_object.kind, ctx.last_object.color)
            if held and held in world.objects:
                o = world.objects[held]
                return as_slot(o.kind, o.color)
            vis = [o for o in world.objects.values() if o.visible]
            return as_slot(vis[0].kind, vis[0].color) if len(vis) == 1 else None
        if ref == "<other>":
            last = ctx.last_object
            if not last:
                return None
            others = [o for o in world.find(last.kind) if o.color != last.color]
            return as_slot(others[0].kind, others[0].color) if len(others) == 1 else None
        if ref == "<one>":
            color = slots.get("color", "")
            if ctx.last_object and (not color or world.find(ctx.last_object.kind, color)):
                return as_slot(ctx.last_object.kind, color or ctx.last_object.color)
            if color:
                objs = [o for o in world.objects.values() if o.color == color]
                if len(objs) == 1:
                    return as_slot(objs[0].kind, color)
            return None
        return None

    def _plan(self, it: Intent, slots: dict, obj, held: str) -> list[dict]:
        a = it.name
        if a in ("stop", "pause", "resume", "return_home", "status"):
            return [{"action": a}]
        if it.expand == "fetch":
            rec = slots.get("recipient", "user")
            color = slots.get("color", "") or (obj.color if obj else "")
            held_obj = self.world.objects.get(held) if held else None
            steps = []
            if not (held_obj and obj and held_obj.name == obj.name):
                src = slots.get("source") or (self.world.where(obj) if obj else "")
                if src:
                    steps.append({"action": "navigate", "location": src})
                steps.append({"action": "pick", "object": slots["object"], "color": color})
            steps += [{"action": "navigate", "location": rec}, {"action": "give", "recipient": rec}]
            return steps
        if a == "pick":
            return [{"action": "pick", "object": slots["object"], "color": slots.get("color", "") or (obj.color if obj else "")}]
        if a == "place":
            steps = []
            if "object" in slots and obj is not None and obj.name != held:
                steps += [{"action": "navigate", "location": self.world.where(obj)},
                          {"action": "pick", "object": slots["object"], "color": slots.get("color", "") or obj.color}]
            return steps + [{"action": "place", "target": slots["target"]}]
        if a == "find":
            return [{"action": "find", "object": slots["object"], "color": slots.get("color", "")}]
        args = {k: v for k, v in slots.items() if k in it.slots}
        return [{"action": a, **args}]

    def _render(self, tpl: str, slots: dict, resolved: dict | None = None, **extra) -> str:
        vals = {k: _fmt(v) for k, v in slots.items()}
        for k, v in slots.items():
            vals[f"the_{k}"] = "you" if v == "user" else f"the {_fmt(v)}"
            if isinstance(v, str) and v in self.world.people:  # a person by name: "Jamie", not "the jamie"
                vals[k] = vals[f"the_{k}"] = v.title()
        color = (resolved or {}).get("color") or slots.get("color")
        if "object" in slots:
            vals["the_object"] = f"the {color + ' ' if color else ''}{slots['object']}"
        vals.setdefault("the_object", "it")
        vals.update(extra)
        try:
            return tpl.format_map(_Missing(vals))
        except (ValueError, IndexError):
            return tpl


class _Missing(dict):
    def __missing__(self, key):
        return "it"


def _did_you_mean(reply: str) -> str:
    """The confirmation question for what would be said on acting: "Okay, going to the kitchen." -> "Did you
    mean: okay, going to the kitchen? Say yes or no." """
    return f"Did you mean: {reply.rstrip('.').lower()}? Say yes or no."


def _a(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word


def _or_list(items: list[str], conj: str) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + f" {conj} " + items[-1]


def _plan_phrase(p: ParseOutcome) -> str:
    s = p.intent.replace("_", " ")
    args = " ".join(_fmt(v) for v in p.slots.values())
    return f"{s} {args}".strip()


# descriptions instead of names: superlatives, relative positions, generic nouns ("the heaviest object")
_DESCRIBED = re.compile(r"\b(\w+est|most|\w+most|object|objects|thing|things|item|items|whatever|left|right|top|"
                        r"above|below|under|behind|next|near|beside)\b")
_DESCRIBED_SPAN = r"(?:[^ ]+ ){1,10}?"  # how many words a described object may take
_VOICING = str.maketrans("BDGVZM", "PTKFSP")  # b/p, d/t, g/k, v/f, z/s, m/b: what a recognizer confuses most


# words after a number that are real words, not misheard units ("five minutes" is no "five meters")
_NOT_UNITS = frozenset({"minute", "minutes", "second", "seconds", "hour", "hours", "times", "percent", "people",
                        "persons", "more", "less", "items", "things", "objects", "steps"})
_MIN_WORD_SIMILARITY = 55.0  # every word of a loosely matched value must be at least this close
_MIN_WORD_SIMILARITY_COLORED = 40.0  # ... after a heard color, among that color's objects ("blue board" ~ blue book)
_COLORED_TYPES = frozenset({"object", "thing"})  # slot types whose names may carry a color ("blue book")


@functools.lru_cache(maxsize=65536)  # a closed vocabulary against what a recognizer says: few distinct pairs
def _word_similarity(a: str, b: str) -> float:
    """0-100: how alike two words look or sound (rapidfuzz ratio of the words, or of their sound keys)."""
    if a == b:
        return 100.0
    r = fuzz.ratio(a, b)
    ka, kb = _sound_key([a]), _sound_key([b])
    if ka and kb:
        # sound keys are short: the same key is strong evidence, a near key only as good as the spelling
        r = max(r, 90.0 if ka == kb else fuzz.ratio(ka, kb) * 0.9)
    return r


def _words_similarity(heard: list[str], value: list[str], min_word: float = 55.0) -> float:
    """0-100: word by word when the counts agree ("new cup" ~ "blue cup"), else as one run-together word
    ("mad room" ~ "bedroom"); extra heard words before a value cost ("turn bathroom" ~ "bathroom")."""
    if len(heard) == len(value):
        # a changed word must at least start with the same sound ("madroom" ~ bedroom; "room" is no bedroom)
        sims = [_word_similarity(a, b) if _same_onset(a, b) else 0.0 for a, b in zip(heard, value)]
        # one right word must not carry a wrong one ("to car" is not "to right")
        return sum(sims) / len(sims) if min(sims) >= min_word else 0.0
    if len(heard) == len(value) + 1 and heard[1:] == value:
        return 75.0  # one stray word before an exact value ("go turn the bathroom": "to" misheard)
    if min(len(heard), len(value)) == 1 and max(len(heard), len(value)) == 2:
        return _word_similarity("".join(heard), "".join(value)) * 0.95  # "mad room" ~ "bedroom"
    return 0.0


def _same_onset(a: str, b: str) -> bool:
    """Equal words, or words whose sound keys begin alike."""
    if a == b:
        return True
    ka, kb = _sound_key([a]), _sound_key([b])
    return bool(ka and kb and ka[0] == kb[0])


def _misheard_then(word: str) -> bool:
    """A short word that may be "then" misheard ("men", "n", "nem", "ten"): it keeps the nasal."""
    return len(word) <= 4 and ("n" in word or "m" in word)


def _sound_key(words: list[str]) -> str:
    """Metaphone of the words run together, voicing folded: "be cup", "beacop" and "pick up" -> "PKP"."""
    return jellyfish.metaphone("".join(words)).translate(_VOICING)


def _literal_words(t: Template) -> set[str]:
    from .template import Choice, Word
    out = set()
    for e in t.elements:
        if isinstance(e, Word):
            out.add(e.text)
        elif isinstance(e, Choice):
            for o in e.options:
                out.update(x for x in o if isinstance(x, str))
    return out


def _mark_numbers(sk: str, refs, domain):
    it = iter(refs)
    for w in sk.split():
        if w == _ENT:
            r = next(it)
            yield w, bool(domain.slot_types[r.type].number)
        else:
            yield w, False
