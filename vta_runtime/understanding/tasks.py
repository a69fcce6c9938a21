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

from .clauses import ClauseReading
from .composition import Composition, cataphora
from .deeds import Deeds
from .lexicon import Lexicon
from .questions import Answers
from .references import ObjectQuery, PersonQuery
from .steps import Step, TaskResult
from .vocabulary import WorldView, normalize_name

__all__ = ["TaskParser", "TaskResult", "Step"]


class TaskParser(Lexicon, ClauseReading, Composition, Deeds):
    """Reads tasks against one world. `parse()` gives a TaskResult, or None when the utterance is no task (a
    plain command the template grammar knows better, or nothing at all).

    The words are tagged in lexicon.py, clauses read into steps in clauses.py, steps merged in composition.py,
    deeds decided and planned in deeds.py."""

    def __init__(self, domain, answers: Answers | None = None):
        self.domain = domain
        self.cfg = domain.get("tasks") or {}
        self.answers = answers or Answers(self.cfg)
        self._static = self._static_lexicon()
        self.pourable = {normalize_name(x) for x in self.cfg.get("pourable") or []}
        self.containers = {normalize_name(x) for x in self.cfg.get("containers") or []}
        # "something to eat" is food, and an apple (a fruit) is food too: the categories each one includes
        self.category_includes = {normalize_name(k): tuple(normalize_name(x) for x in v or [])
                                  for k, v in (self.cfg.get("category_includes") or {}).items()}
        self.update_world(WorldView())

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
                cataphora(read[k], read[k + 1])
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

