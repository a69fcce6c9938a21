"""Deciding on a reading: unknown values asked about, references resolved (it, the other one, there), the world
checked (which object, is there one), limits and risk, the plan, and act / confirm / clarify / reject from the
confidence; task readings and multi-clause commands decided the same way."""
from __future__ import annotations

from .context import DialogContext
from .matching import DESCRIBED
from .outcome import RANK, Match, ParseOutcome
from .plans import plan_steps
from .references import at_place
from .replies import did_you_mean, fmt, or_list, plan_phrase, render, with_article
from .tasks import TaskResult
from .values import ARTICLES
from .vocabulary import Entity

__all__ = ["Decision"]

TYPE_WORDS = {"location": "place", "surface": "place", "object": "object", "thing": "thing", "person": "person",
              "someone": "person", "color": "color", "gesture": "gesture", "linear_direction": "direction",
              "turn_direction": "direction"}


class Decision:
    """The Parser's decisions (a mixin: the Parser holds domain, world, vocab, tasks, risks and the thresholds)."""

    # ---- decision -----------------------------------------------------------
    def _decide(self, raw: str, m: Match, ctx: DialogContext, asr: float, held: str) -> ParseOutcome:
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
            known = [fmt(v) for v in self.vocab.canonical.get(tname, []) if v != "user"][:8]
            out.outcome, out.missing, out.unknown = "clarify", [name], dict(m.unknown)
            out.slots = {k: v for k, v in slots.items() if k not in m.unknown}
            word = TYPE_WORDS.get(tname, tname.replace("_", " "))
            if word in ("object", "thing") and DESCRIBED.search(str(val)):
                # "the heaviest object", "the item left of the sink": a description, not a name; ask for the name
                out.reply = f"Which {word} do you mean? I can't tell that from '{val}'; please name it" + \
                    (f", for example: {or_list(known[:3], 'or')}." if known else ".")
                return out
            several = self._same_named(name, tname, val) if word == "place" else []
            if several:  # "go to the table" with a kitchen table and a coffee table: which one
                out.reply = f"Which {val}: {or_list([f'the {n}' for n in several], 'or')}?"
                out.choices = several
                return out
            out.reply = f"I don't know {'an' if word[0] in 'aeiou' else 'a'} {word} called '{val}'." + \
                (f" I know: {', '.join(known)}." if known else "")
            return out
        return self.complete(it.name, slots, ctx, conf, out, held=held)

    def _same_named(self, slot: str, tname: str, val) -> list[str]:
        """The places of this slot's kind that a word names alike ("table": the coffee table and the kitchen
        table); [] when it names none or one."""
        names = self.tasks.furniture_sharing(" ".join(w for w in str(val).split() if w not in ARTICLES))
        allowed = set(self.vocab.canonical.get(tname, []))
        names = [n for n in names if n in allowed]
        return names if len(names) > 1 else []

    def fill_slots(self, text: str, intent, missing: list[str]) -> dict:
        """Values for `missing` slots (and a color) from a short answer: "the blue one", "kitchen", "two meters"."""
        if not isinstance(text, str) or not text.strip() or len(text) > self.settings.max_chars:
            return {}
        words = [w for w in self._strip_edges(self._strip_seq(self.normalize(text), self.fillers))
                 if w not in ARTICLES and w != ","]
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
                out.reply = it.replies.get("ask", {}).get(name) or f"Which {TYPE_WORDS.get(tname, name)} do you mean?"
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
        target_obj, note = None, ""
        if "object" in slots and intent in ("pick", "bring", "place"):
            kind, color = slots["object"], slots.get("color", "")
            cands = world.find(kind, color)
            if not cands:
                others = world.find(kind)
                if others and color:
                    out.outcome, out.missing = "clarify", ["color"]
                    out.reply = f"I don't see a {color} {kind}. I see " + or_list([f"the {o.name}" for o in others], "and") + "."
                    return out
                out.outcome = "reject"
                out.reply = f"I don't see {with_article(kind)} here. {self.examples_reply()}"
                return out
            src = slots.get("source", "")
            if src and world.observed:
                here = [o for o in cands if at_place(world, o, src)]
                if here:
                    cands = here
                else:  # "bring me the apple from the kitchen": it is on the coffee table; not there
                    what = with_article(f"{color} {kind}".strip())
                    note = f"I don't see {what} {'in' if src in world.rooms else 'on'} the {src}."
                    del slots["source"]
                    out.slots = dict(slots)
            if len(cands) > 1:
                free = [o for o in cands if not o.held]
                cands = free or cands
            if len(cands) > 1:
                out.outcome, out.missing = "clarify", ["color"]
                out.reply = f"{note} " * bool(note) + or_list([f"the {o.name}" for o in cands], "or").capitalize() + "?"
                out.choices = [o.color for o in cands]
                return out
            if note:
                out.outcome = "confirm"  # the one there is, from where it is: asked first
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
                out.reply = f"{fmt(v)} is too small; at least {fmt(float(st.min))}, please."
                return out
            over_hard = st.hard_max is not None and v > st.hard_max
            if (st.max is not None and v > st.max) or over_hard:
                policy = self.risks.get(it.risk, {}).get("on_limit", "confirm")
                limit = st.hard_max if over_hard else st.max
                if over_hard or policy == "refuse":
                    out.outcome = "reject"
                    out.reply = render(self.world.people, it.replies.get("refuse") or "I can't do that: {limit} is my limit.",
                                             slots, limit=fmt(float(limit)))
                    return out
                out.outcome = "confirm"
        out.plan = plan_steps(self.world, it, slots, target_obj, held)
        act_reply = render(self.world.people, it.replies.get("act", "Okay."), slots, resolved=out.resolved)
        out.act_reply = act_reply
        if self.risks.get(it.risk, {}).get("always_confirm"):
            out.outcome = "confirm"
        if out.outcome == "confirm":
            out.reply = render(self.world.people, it.replies["confirm"], slots) if "confirm" in it.replies else \
                f"Should I {plan_phrase(out)}? Say yes or no."
            if note:
                where = world.where(target_obj)
                out.note = f"{note} I see the {target_obj.name} {'in' if where in world.rooms else 'on'} the {where}."
                out.reply = f"{out.note} Shall I take that one? Say yes or no."
        elif out.confidence >= self.act_threshold:
            out.outcome, out.reply = "act", act_reply
        elif out.confidence >= self.confirm_threshold:
            out.outcome = "confirm"
            out.reply = did_you_mean(act_reply)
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

    def _from_task(self, text: str, r: TaskResult, asr: float) -> ParseOutcome:
        """A task reading as a ParseOutcome, decided like any other (confidence from how much was explained)."""
        conf = r.quality * (asr ** self.asr_weight if asr > 0 else 0.0)
        out = ParseOutcome(text=text, outcome=r.outcome, intent=r.intent, slots=dict(r.slots), plan=list(r.plan),
                           confidence=conf, reply=r.reply, missing=list(r.missing), quality=r.quality,
                           understood=bool(r.intent), choices=list(r.choices), act_reply=r.act_reply or r.reply,
                           resolved=dict(r.resolved))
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
                out.reply = did_you_mean(r.phrase or r.reply or "do that")
            else:
                out.outcome, out.plan = "reject", []
                out.reply = f"Sorry, I'm not sure what you meant. {self.examples_reply()}"
        elif r.outcome == "reject":
            out.plan = []
        return out

    def _combine(self, text: str, parts: list[ParseOutcome]) -> ParseOutcome:
        worst = max(parts, key=lambda p: RANK[p.outcome])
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
            out.note = " ".join(p.note for p in parts if p.note)
            said = [(p.act_reply or "").strip().rstrip(".") for p in parts]
            asked = "Should I go ahead with " + ", then ".join(x[:1].lower() + x[1:] for x in said) if all(said) \
                else "Should I " + ", then ".join(plan_phrase(p) for p in parts)  # "bringing the cup to you, then ..."
            out.reply = " ".join(p.reply for p in parts if p.reply) if worst.outcome == "act" else \
                f"{out.note} " * bool(out.note) + asked + "? Say yes or no."
        return out

