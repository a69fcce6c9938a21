"""Deciding and planning a task's deeds against the world: which object or person is meant (ask on a tie, refuse
what the world does not hold), how to get there and back, what to hand over or say, questions answered from the
world and the clock; the whole task acted on, confirmed when a word was not explained, or asked about."""
from __future__ import annotations

import re
from dataclasses import replace

from .replies import or_list
from .references import NUMBER_NAMES, ObjectQuery, PersonQuery, resolve_objects, resolve_people
from .steps import PERSON_TOPICS, Step, TaskResult

__all__ = ["Deeds"]


class Deeds:
    """The task parser's deeds (a mixin: the TaskParser holds world, answers, pourable and containers)."""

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
        answered = None  # the one object an answer named
        for s in steps:
            if s.person_ref and (s.person is None or s.person.empty) and last_person is not None:
                s.person = last_person
            if s.obj_ref and last_obj is not None:
                s.obj = last_obj
            r = self._deed(s)
            if isinstance(r, TaskResult):
                r.parts = parts + [(r.intent, r.slots)]
                r.unknown = unknown
                r.grounded = r.outcome == "reject" and (r.grounded or r.reply.startswith(
                    ("I don't see", "I see only", "I don't know anyone", "Sorry, I can't pour")))
                return r
            intent, slots, steps_plan, reply = r
            parts.append((intent, slots))
            plan += steps_plan
            replies.append(reply)
            last_person = s.person or last_person
            last_obj = s.obj or last_obj
            if s.answered is not None or s.obj is not None:
                answered = s.answered  # an object said later is "it" instead of what an answer named
        quality = 1.0 if not unknown else 0.7 if len(unknown) == 1 else 0.55  # a word unexplained: confirm
        intent = "+".join(p[0] for p in parts)
        slots = dict(parts[0][1]) if len(parts) == 1 else {}
        phrase = ", then ".join(deed_phrase(i, sl, r) for (i, sl), r in zip(parts, replies))
        return TaskResult("act", intent, slots, plan, " ".join(r for r in replies if r), quality, parts=parts,
                          unknown=unknown, phrase=phrase,
                          resolved={"object": answered.kind, "color": answered.color} if answered is not None else {})

    def _what_to_do(self, q: ObjectQuery) -> TaskResult:
        """An object said alone: which one it is in this world, and the question what to do with it (no intent:
        the answer is a command, in which "it" is this object)."""
        res = resolve_objects(self.world, q)
        slots = object_slots(q)
        if res.ties:
            return TaskResult("clarify", "", slots, reply=f"Which one: {or_list([f'the {o.name}' for o in res.ties], 'or')}?",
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
            to = " to you" if s.place == "user" else f" to the {s.place}" if s.place else ""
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
        slots = object_slots(q)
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
                    plan.append({"action": "find", **deferred_slots(q), "count": s.quantity or 1})
                desc = q.describe(plural=s.quantity > 1 or None, rooms=w.rooms)
                if s.quantity > 1:  # "Looking for two objects in the office."
                    desc = NUMBER_NAMES.get(s.quantity, str(s.quantity)) + desc.removeprefix("the")
                return "find", slots, plan, f"Looking for {desc}."
            if not res.known:
                return "find", slots, [{"action": "find", **deferred_slots(q)}], f"Looking for {q.describe(rooms=w.rooms)}."
            obj = (res.ties or res.items or [None])[0]
            plan = [{"action": "find", "object": obj.kind if obj else q.name, "color": (obj.color if obj else q.color)}]
            return "find", slots, plan, f"Looking for {q.describe(rooms=w.rooms)}."
        # take / bring / put / give: which object
        deed_intent = {"take": "pick", "put": "place"}.get(kind, "bring") if not (kind == "take" and s.fetch) else "bring"
        if s.quantity > 1 and res.known and (res.ties or res.items):
            return self._counted(s, q, res, deed_intent, slots)
        if res.ties:
            names = [f"the {o.name}" for o in res.ties]
            kind_word = q.name or "one"
            return TaskResult("clarify", deed_intent, slots,
                              reply=or_list(names, "or").capitalize() + "?" if q.name else f"Which {kind_word}: {or_list(names, 'or')}?",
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
            if dest_place in w.rooms and dest_place not in w.furniture and kind != "put":
                # "bring/take the cup to the bedroom": to the person there, or onto something there ("put the keys
                # in the bedroom" puts them there: it gave them to the person in the room)
                there = [p for p in w.people.values() if p.known and p.room == dest_place]
                if len(there) == 1:
                    s2 = replace(s, person=PersonQuery(name=there[0].name), place="")
                    return self._deliver(s2, slots, fetch, label, obj)
                if len(there) > 1:
                    names = [p.name.title() for p in there]
                    return TaskResult("clarify", "bring", slots, reply=f"To whom: {or_list(names, 'or')}?", missing=["recipient"],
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

    def _counted(self, s: Step, q: ObjectQuery, res, deed_intent: str, slots: dict) -> TaskResult:
        """ "bring me three apples", "pick up two cups": one hand carries one thing. With fewer there than asked for,
        the robot says how many it sees and asks before doing it with those; with enough, it asks which first (was:
        one of them fetched without a word, or "The red cup or the blue cup?")."""
        there = list(res.ties or res.items)
        said = NUMBER_NAMES.get(s.quantity, str(s.quantity))
        noun = " ".join(x for x in (q.color, q.name) if x) or "thing"  # "only one red cup"
        if len(there) < s.quantity:
            one = self._object_deed(replace(s, quantity=0, obj=replace(q, rank=0)))
            if isinstance(one, TaskResult):
                return one
            intent, slots1, plan, _reply = one
            seen = f"only one {noun}" if len(there) == 1 else f"only {NUMBER_NAMES.get(len(there), len(there))} {noun}s"
            return TaskResult("confirm", intent, slots1, plan=plan, phrase=_reply.rstrip(".").lower(), act_reply=_reply,
                              reply=f"You asked for {said}, and I see {seen}. {_reply.rstrip('.')}? Say yes or no.")
        names = [f"the {o.name}" for o in there]
        return TaskResult("clarify", deed_intent, slots, missing=["color"] if q.name else ["object"],
                          choices=[o.color for o in there],
                          reply=f"I can carry one thing at a time. Which one first: {or_list(names, 'or')}?")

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

    def _fetch(self, q: ObjectQuery, obj) -> list[dict]:
        """Go to the object and pick it up (nothing when it is already in the hand)."""
        w = self.world
        if obj is not None and w.held_object and w.held_object == obj.name:
            return []
        if obj is None:
            return ([{"action": "navigate", "location": q.place}] if q.place else []) + \
                [{"action": "pick", **deferred_slots(q)}]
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
            return TaskResult("clarify", intent, dict(slots or {}), reply=f"Which one: {or_list(names, 'or')}?",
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
                slots.update(object_slots(s.obj))
                asked_if = s.text.split()[:2] in (["is", "there"], ["are", "there"])  # yes or no, and which
                text = a.exists(w, s.obj) if asked_if else a.count(w, objects=s.obj)
                if not text:
                    look = ([{"action": "navigate", "location": s.obj.place}] if s.obj.place else []) + \
                        [{"action": "find", "object": s.obj.name or s.obj.category or "object", "count": 0}]
            else:
                pq = s.about or PersonQuery()
                slots.update(about_slots(pq))
                text = a.count(w, people=pq)
                if not text:
                    look = ([{"action": "navigate", "location": pq.location or pq.room}] if pq.location or pq.room
                            else []) + [{"action": "find_person", **person_desc(pq)}]
        elif s.topic == "where" and s.obj is None and (s.about is not None or s.person is not None):
            pq = s.about or s.person  # "where is Alex": the one asked about, told to the user
            if s.about is None:
                s.person = None
            slots.update(about_slots(pq))
            text = a.person(w, pq, "where")
            if not text:
                look = [{"action": "find_person", **person_desc(pq)}]
        elif s.topic in PERSON_TOPICS:
            if s.about is not None and s.about.empty and "there" in s.text.split():
                return TaskResult("reject", "tell", slots, reply="Sorry, where do you mean?", grounded=True)  # "who is there"
            if s.about is None and s.person_ref:  # "what is he doing": the one said before, told to the user
                if s.person is None or s.person.empty:
                    return TaskResult("reject", "tell", slots, reply="Sorry, who do you mean?", grounded=True)
                s.about, s.person, s.person_ref = s.person, None, False
            pq = s.about or PersonQuery()
            slots.update(about_slots(pq))
            text = a.person(w, pq, s.topic)
            if not text:
                look = ([{"action": "navigate", "location": pq.location or pq.room}] if pq.location or pq.room
                        else []) + [{"action": "find_person", **person_desc(pq)}]
            elif s.visit and s.person is None:
                found = resolve_people(w, pq)
                if found.known and len(found.items) == 1:  # went to find them: go, come back, say
                    slots["recipient"] = "user"
                    return "tell", slots, [{"action": "navigate", "location": found.items[0].name},
                                           {"action": "navigate", "location": "user"},
                                           {"action": "say", "text": text}], f"Going to {pq.describe()}."
        elif s.topic == "color":
            if s.obj is None or not (s.obj.name or s.obj.category or s.obj.place or s.obj.described):
                return TaskResult("reject", "tell", slots, reply="Sorry, what do you want to know the color of?",
                                  grounded=True)
            slots.update(object_slots(s.obj))
            res = resolve_objects(w, s.obj)
            if not res.known:  # a world of names: go and look
                return "find", object_slots(s.obj), [{"action": "find", **deferred_slots(s.obj)}], \
                    f"Looking for {s.obj.describe(rooms=w.rooms)}."
            text = a.color(w, s.obj, res)
            s.answered = res.one
        elif s.topic in ("which", "where"):
            if s.obj is None:
                return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what you are asking about.")
            q = s.obj
            if s.obj_ref and not (q.name or q.category or q.place or q.described):
                # "what is it" with nothing said before: not every object in the house
                return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what you are asking about.")
            slots.update(object_slots(q))
            several = self.furniture_sharing(q.place) if q.place and q.place not in w.furniture else []
            if len(several) > 1:  # "what is on the table" with a kitchen table and a coffee table: which one
                slots.pop("source", None)
                return TaskResult("clarify", "tell", slots, reply=f"Which {q.place}: "
                                  f"{or_list([f'the {n}' for n in several], 'or')}?", missing=["source"],
                                  choices=list(several))
            if s.topic == "where" and not q.described and s.person is not None and q.name:
                text = a.where(w, q)  # "tell Robin where the phone is": what the world says, to her
            elif s.topic == "where" and not q.described:
                if not q.name:
                    return TaskResult("reject", "tell", slots, reply="Sorry, I don't know what you are asking about.")
                # "where is the phone": the robot looks and says where it is (the find skill's answer)
                return "find", object_slots(q), [{"action": "find", "object": q.name, "color": q.color}], \
                    f"Looking for {q.describe(rooms=w.rooms)}."
            else:
                res = resolve_objects(w, q)
                if res.known:
                    text = a.which(w, q, res)
                    s.answered = res.one
                elif q.among:  # the body's find cannot compare named things: not "the heaviest object" anywhere
                    names = " and ".join(f"the {x}" for x in q.among)
                    return TaskResult("reject", "tell", slots, reply=f"I can't tell yet: I haven't seen {names}.",
                                      grounded=True)
                else:
                    look = ([{"action": "navigate", "location": q.place}] if q.place else []) + \
                        [{"action": "find", **deferred_slots(q)}]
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


INTENTS = frozenset({"navigate", "pick", "place", "bring", "give", "find", "follow", "guide", "tell", "answer",
                     "find_person"})
TOLD = {"time": "the time", "day": "what day it is", "tomorrow": "what day tomorrow is", "date": "the date",
        "joke": "a joke", "yourself": "about myself", "count": "how many there are", "which": "which one it is",
        "holding": "what I'm holding", "name": "who it is", "pose": "how they are", "gender": "who it is",
        "gesture": "what they are doing", "where": "where it is",
        "carrying": "what they are holding"}


def deed_phrase(intent: str, slots: dict, reply: str) -> str:
    """What a deed would do, said back in a question ("tell you the time", "answer Robin's question")."""
    who = slots.get("recipient", "user")
    whom = "you" if who in ("user", "") else who.title()
    if intent == "tell":
        return f"tell {whom} {TOLD.get(slots.get('about', ''), 'that')}"
    if intent == "answer":
        return "answer your question" if whom == "you" else f"answer {whom}'s question"
    return (reply or intent.replace("_", " ")).rstrip(".")


def object_slots(q: ObjectQuery) -> dict:
    out = {"object": q.name, "color": q.color, "category": q.category, "source": q.place,
           "superlative": q.superlative, "rank": q.rank if q.rank > 1 else None, "ordinal": q.nth if q.nth > 1 else None,
           "relation": q.relation,
           "reference": q.reference.name if q.reference is not None else None,
           "reference_category": q.reference.category if q.reference is not None and q.reference.category else None}
    return {k: v for k, v in out.items() if v not in ("", None)}


def about_slots(q: PersonQuery) -> dict:
    out = {"person": q.name, "person_gender": q.gender, "person_posture": q.posture, "person_gesture": q.gesture,
           "person_location": q.location or q.room}
    return {k: v for k, v in out.items() if v}


def person_desc(q: PersonQuery) -> dict:
    return {k: v for k, v in (("name", q.name), ("room", q.room), ("location", q.location), ("posture", q.posture),
                              ("gesture", q.gesture), ("gender", q.gender)) if v}


def deferred_slots(q: ObjectQuery) -> dict:
    """Plan arguments for an object the robot must pick out when it sees it."""
    out = {"object": q.name, "color": q.color, "category": q.category, "source": q.place,
           "superlative": q.superlative, "count": q.rank if q.rank > 1 else None, "ordinal": q.nth if q.nth > 1 else None,
           "relation": q.relation,
           "reference": q.reference.name if q.reference is not None else None}
    return {k: v for k, v in out.items() if v not in ("", None)}

