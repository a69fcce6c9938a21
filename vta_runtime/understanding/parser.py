"""The parser: text (+ ASR confidence and alternatives) -> intent, slots, plan and a decision."""
from __future__ import annotations

import time
from dataclasses import dataclass

from .context import DialogContext
from .corrections import split_correction
from .decision import Decision
from .domain import Domain, Intent, load_domain
from .matching import ENT, NUMPH, Matching, literal_words, mark_numbers
from .numbers import unit_forms, units_in
from .outcome import OUTCOMES, RANK, ParseOutcome
from .questions import Answers
from .relay import read_relay
from .replies import did_you_mean
from .tasks import TaskParser
from .template import SlotRef, Template
from .text import TextReading, misheard_then, sound_key
from .values import ARTICLES
from .vocabulary import Vocabulary, WorldView, normalize_name

__all__ = ["Parser", "ParserSettings", "ParseOutcome", "OUTCOMES"]


_QUESTION_WORDS = ("where", "what", "which", "why", "when", "how")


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


class Parser(TextReading, Matching, Decision):
    """Understands commands of one domain against the current world. `parse` never raises.

    The orchestration: which transcript, stop clauses, self-corrections, the task reading or the templates, clause
    by clause. The words are read in text.py, matched against the grammar in matching.py, decided in decision.py."""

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
        self.literals = {w for it in d.intents.values() for t in it.templates for w in literal_words(t)}
        self._literal_list = sorted(self.literals)
        risks = d.get("risk_classes") or {}
        self.risks = {k: dict(v or {}) for k, v in risks.items()}
        # skeletons are world-independent: build once
        self._skeletons: list[tuple[str, Intent, Template, tuple[SlotRef, ...]]] = []
        for it in d.intents.values():
            for t in it.templates:
                if any(d.slot_types[r.type].free for r in t.slots):
                    continue  # free text cannot be matched fuzzily
                for sk, refs in t.skeletons(ENT):
                    sk = " ".join(NUMPH if (w == ENT and r_is_num) else w for w, r_is_num in
                                  mark_numbers(sk, refs, d))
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
                if w in (ENT, NUMPH) or len(lead) == 3:
                    break
                lead.append(w)
                heads.setdefault(sound_key(lead), set()).add(" ".join(lead))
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
            if first in ARTICLES and " " in ph:
                self._article_phrases.setdefault((first, len(ph.split())), []).append(ph)
        self._compile()
        self.tasks.update_world(self.world)

    def _phrase_words(self, phrase: str) -> list[str]:
        """A value or name in the words the parser reads speech as: it is found by these."""
        return [w for w in self.normalize(phrase) if w != ","]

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
        best = first = None
        for k, tx in enumerate(texts):
            p = self._parse_one(tx, context, asr * (self.settings.alternative_penalty if k else 1.0))
            first = first or p
            if k and p.outcome == "clarify" and p.confidence < self.confirm_threshold:
                # another reading too unsure for "did you mean ...?" asks no question of its own: "Go to the kitchen."
                # refused as unsure must not become "What should I put there?" (n-best "Built on the kitchen.")
                continue
            if best is None or (RANK[p.outcome], -p.confidence) < (RANK[best.outcome], -best.confidence):
                best = p
            if k == 0 and p.outcome == "act" and p.quality >= 1.0:
                break  # an exact match of the best transcript: a penalized alternative cannot rank higher
        lone = best.outcome == "act" and best is first and best.intent != "stop" and \
            self._lone_word_in_doubt(texts, alternatives)
        if best.outcome == "act" and ((best is not first and first.outcome == "reject") or lone):
            # the best transcript means nothing to the grammar; that another reading of the same sound does is no
            # reason to act ("It's cold in the hallway" -> n-best "It is holding the hallway" -> pick); or one word
            # that another reading hears otherwise ("Pause." / "House.", said "house"): ask (a stop, "Hold.", never)
            best.outcome = "confirm"
            best.reply = did_you_mean(best.act_reply or best.reply)
        if best.outcome != "act" and rescored:
            rescued = self._rescued(best, texts, context, asr, rescored)
            # the question about one word in doubt is about that word; only a stop that the sound backs stands in
            # for it (said "hold", heard "Pause." / "Hold."): a stop is never weakened
            best = rescued if not lone or (rescued.intent, rescued.outcome) == ("stop", "act") else best
        elif best.outcome == "act" and best.quality < 1.0 and rescored:
            best = self._checked_by_sound(best, texts, context, asr, rescored)
        if best.outcome == "act" and len(texts) > 1 and any(self._negated(self.normalize(t)) for t in texts) \
                and not self._negated(self.normalize(best.text)):
            # the recognizer is unsure whether "don't" was said: never act on the reading without it
            best.outcome = "confirm"
            best.reply = did_you_mean(best.act_reply or best.reply)
        best.parse_ms = (time.perf_counter() - t0) * 1000.0
        if context is not None and remember and best.outcome != "reject":
            context.remember(best)
        return best

    def _lone_word_in_doubt(self, texts: list, alternatives=None) -> bool:
        """One word heard (no stop word: a stop is never questioned), and a reading of the same sound that is not that
        word: one the grammar rejects, or any other word at all in the n-best ("Pause." / "Pouse", said "house"). One
        word is the least evidence there is (no other words to agree with it, and the bias prompt pulls a short sound
        towards the grammar's words): it is acted on only when every reading hears it alike."""
        toks = [w for w in self.normalize(texts[0]) if w != ","]
        if len(toks) != 1 or any(toks[:len(w)] == w for w in self._stop_words):
            return False
        raw = [a for a in (alternatives or []) if isinstance(a, str) and a.strip()][:self.settings.max_alternatives]
        # (the same word said again, "Pause. Pause.", agrees)
        if any(set(w for w in self.normalize(a) if w != ",") - set(toks) for a in raw if len(a) <= self.settings.max_chars):
            return True
        return any(self._parse_one(t, None, 1.0).outcome == "reject" for t in texts[1:])

    def _checked_by_sound(self, best: ParseOutcome, texts: list, context, asr: float, rescored) -> ParseOutcome:
        """An act on a repaired reading (near misses, a stray word left out) that the audio does not back: when the
        grammar sentence that explains the sound best means something else, that one is asked about instead
        ("a small laced coffee" read as "a small coffee"; the sound says "a small iced coffee")."""
        readings = self._readings(best, texts, context, asr, rescored)
        if not readings:
            return best
        margin, p = readings[0]
        if (p.intent, p.slots) == (best.intent, best.slots) or margin < self.settings.rescore_replace_margin:
            return best
        # did the audio back the transcript's own reading at all, nearly as well?
        own = next((m for m, q in readings if (q.intent, q.slots) == (best.intent, best.slots)), None)
        if own is not None and margin - own < self.settings.rescore_act_gap:
            return best
        p.outcome = "confirm"
        p.reply = did_you_mean(p.act_reply or p.reply)
        return p

    def _readings(self, best: ParseOutcome, texts: list, context, asr: float, rescored) -> list:
        """(margin, parse) of the rescored grammar sentences that read as a command, best first; a sentence that
        leaves out a value the transcript's reading holds is not what was said (the decoder's per-token mean
        favours a sentence without the hard part), and one shorter than what was heard pays for the words it
        drops."""
        s = self.settings
        if any(isinstance(t, str) and self._negated(self.normalize(t)) for t in texts):
            return []  # "don't ..." was heard: no sentence without the "don't" may stand in
        try:
            pairs = [(str(c), float(m)) for c, m in rescored][:s.max_alternatives * 4]
        except (TypeError, ValueError):
            return []

        def content(text: str) -> int:  # words that carry the command: no articles, fillers or politeness
            toks = self._strip_edges(self._strip_seq(self.normalize(text), self.fillers))
            return len([w for w in toks if w not in ARTICLES and w != ","])

        heard = content(texts[0]) if isinstance(texts[0], str) else 0
        held = {k for k, v in best.slots.items() if v not in (None, "")} \
            if best.intent and best.understood and not best.parts else set()
        readings = []
        for cand, margin in pairs:
            if not (margin == margin) or len(cand) > s.max_chars:
                continue  # NaN
            words = content(cand)
            if heard:
                margin -= s.rescore_short_penalty * max(0.0, 1.0 - words / heard)
            if margin < s.rescore_confirm_margin:
                continue
            p = self._parse_one(cand, context, asr)
            if p.outcome not in ("act", "confirm"):
                continue
            if held and p.intent == best.intent and (not held <= set(p.slots) or any(
                    self._shortened(best.slots[k], p.slots[k]) for k in held)):
                continue
            readings.append((margin, p))
        readings.sort(key=lambda r: -r[0])
        return readings

    def _shortened(self, heard, said) -> bool:
        """Whether a value is a heard value with words left out ("skim milk" -> "milk")."""
        if not isinstance(heard, str) or not isinstance(said, str) or heard == said:
            return False
        a, b = set(self._phrase_words(said)), set(self._phrase_words(heard))
        return a < b

    def _rescued(self, best: ParseOutcome, texts: list, context, asr: float, rescored) -> ParseOutcome:
        """The best grammar sentence that sounds like what was said, if it beats the transcript's reading."""
        s = self.settings
        readings = self._readings(best, texts, context, asr, rescored)
        if not readings:
            return best
        margin, p = readings[0]
        # the next best sentence that means something else: a near tie between two commands is no answer
        rival = next((m for m, q in readings[1:] if (q.intent, q.slots) != (p.intent, p.slots)), None)
        if p.outcome == "act" and (margin < s.rescore_act_margin or
                                   (rival is not None and margin - rival < s.rescore_act_gap)):
            p.outcome = "confirm"
            p.reply = did_you_mean(p.act_reply or p.reply)
        if RANK[p.outcome] < RANK[best.outcome]:
            return p  # a question beats giving up; acting beats a question
        if p.outcome == best.outcome == "confirm" and margin >= s.rescore_replace_margin and p.confidence > best.confidence:
            return p  # two questions: the one the audio supports well enough
        return best

    def _reject(self, text: str, reply: str, examples: bool = True) -> ParseOutcome:
        if examples:
            reply = f"{reply} {self.examples_reply()}"
        return ParseOutcome(text=text, outcome="reject", reply=reply)

    def examples_reply(self, n: int = 3) -> str:
        """ "You can say, for example: 'a', 'b' or 'c'." """
        ex = [f"'{e}'" for e in self.domain.examples[:n]] or ["'stop'"]
        return "You can say, for example: " + (", ".join(ex[:-1]) + " or " + ex[-1] if len(ex) > 1 else ex[0]) + "."

    def _parse_one(self, text, context, asr: float) -> ParseOutcome:
        out = self._read_one(text, context, asr)
        if out.outcome == "reject" and not out.understood and "tell" in self.domain.intents:
            relay = read_relay(text, self.world, loose=True, stop_words=self._stop_words)  # "find Alex and tell him dinner is ready"
            if relay is not None:
                return self._from_task(text, relay, asr)
        return out

    def _read_one(self, text, context, asr: float) -> ParseOutcome:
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
        past = self._past_question(text, tokens, context, asr)
        if past is not None:
            return past
        relay = read_relay(text, self.world, stop_words=self._stop_words) if "tell" in self.domain.intents else None
        if relay is not None:
            return self._from_task(text, relay, asr)  # "tell Alex that dinner is ready"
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
            if base.intent == "give" and not self.world.held_object and task.outcome == "act" and \
                    task.intent == "bring" and not task.unknown:
                return self._from_task(text, task, asr)  # "give it to me" with nothing in hand: fetch "it" first
            if task.outcome == "clarify" and not task.unknown and (
                    base.outcome == "reject" or (base.outcome == "clarify" and base.unknown)):
                # "the red cup" alone: asking what to do beats refusing; "pick up the cup from the table": asking
                # which cup beats "I don't know an object called 'cup from table'"
                return self._from_task(text, task, asr)
            if task.outcome not in ("act", "confirm") or (base.outcome in ("act", "confirm") and (
                    task.unknown or not (base.quality < 1.0 and task.outcome == "act"))):
                return base
        elif task.outcome == "reject":
            if base.outcome in ("act", "confirm") or not task.grounded:
                return base
        elif base.outcome in ("act", "confirm") and task.unknown:
            return base  # the task reading left words out; the templates explained them
        return self._from_task(text, task, asr)

    def _past_question(self, text: str, tokens: list[str], context, asr: float) -> ParseOutcome | None:
        """A question about what the robot did is no command to do it: "where did you put the red cup" is where the
        cup is now (read as "where is the red cup"); "did you bring the cup?" / "what did you take" are refused
        (was: "Where should I put it?", "The red cup or the blue cup?")."""
        words = [w for w in tokens if w != ","]
        k = 1 if words and words[0] in _QUESTION_WORDS else 0
        if len(words) < k + 3 or words[k + 1] != "you" or words[k] not in (("did", "have", "had") if k else ("did",)):
            return None
        if k and words[0] == "where" and len(words) > k + 3:
            out = self._parse_one("where is " + " ".join(words[k + 3:]), context, asr)
            out.text = text
            return out
        if k == 0 and words[k] != "did":
            return None
        return ParseOutcome(text=text, outcome="reject", confidence=0.0, quality=0.0,
                            reply=f"Sorry, I can't answer questions about what I did. {self.examples_reply()}")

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
            if part.outcome in ("reject", "confirm") and spans and len(c) >= 2 and misheard_then(c[0]) and \
                    c[0] not in self.literals and c[0] not in self._negation_words:
                # a misheard "then" after "and" ("and men wave", "Nem turn left"): the rest may be a command
                rest = self._parse_clause(" ".join(c[1:]), c[1:], ctx, asr * self.settings.alternative_penalty, held)
                if RANK[rest.outcome] < RANK[part.outcome]:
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
