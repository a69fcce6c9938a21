"""How the steps of a task compose: steps that are one deed become one (go + X happens there; meet + give / tell /
answer / follow / guide is to that person; find / take + bring / give / put is that object; a question + "and tell
me" is that answer; a phrase alone + the deed it is about), and pronouns that point forward."""
from __future__ import annotations

from dataclasses import replace

from .references import PersonQuery
from .steps import PERSON_TOPICS, Step, merge_person

__all__ = ["Composition", "cataphora"]


class Composition:
    """The task parser's merging of steps (a mixin: the TaskParser holds world and containers; _locate from
    ClauseReading)."""

    # ---- composition ------------------------------------------------------------------------------------
    def _merge(self, steps: list[Step]) -> list[Step]:
        """Steps that are one deed become one, until none are left to merge: go + X (X happens there), meet +
        give/tell/answer/follow/guide (to that person), find/take + bring/give/put (that object), follow + go
        (follow them there), a question + "and tell me" (that answer), a phrase alone + the deed it is about."""
        out = list(steps)
        for s in out:
            self._apply_via(s)
        changed = True
        while changed and len(out) > 1:
            changed = False
            for k in range(len(out) - 1):
                after = out[k + 2] if k + 2 < len(out) else None
                unknown = out[k].unknown + out[k + 1].unknown
                merged = self._merge_pair(out[k], out[k + 1], after)
                if merged is not None:
                    merged.unknown = unknown
                    out[k:k + 2] = [merged]
                    changed = True
                    break
        return out

    def _apply_via(self, s: Step) -> None:
        if not s.via:
            return
        if s.person is not None and not (s.person.room or s.person.location):
            self._locate(s.person, s.via)
        elif s.about is not None and not (s.about.room or s.about.location):
            self._locate(s.about, s.via)
        elif s.obj is not None and not s.obj.place and not s.obj_ref:
            s.obj.place = s.via
        else:
            return
        s.via = ""

    def _merge_pair(self, a: Step, b: Step, after: Step | None) -> Step | None:
        uses_person = lambda x: x is not None and (x.person is None or x.person_ref or x.person.empty) and \
            x.kind in ("give", "tell", "answer", "follow", "guide", "bring", "meet")  # noqa: E731
        if a.kind == "mention":
            # "The person in the bathroom raising their arm, please give them the apple"
            if a.person is not None and (b.person is None or b.person_ref) and b.kind not in ("go",):
                b.person, b.person_ref = merge_person(a.person, b.person), False
                return b
            if a.obj is not None and (b.obj is None or b.obj_ref):
                b.obj, b.obj_ref = a.obj, False
                return b
            if a.via and not b.via:
                b.via = a.via
                self._apply_via(b)
                return b
        if b.kind == "mention" and b.person is not None and a.person is None and \
                a.kind in ("give", "tell", "answer", "bring"):
            a.person, a.person_ref = b.person, False
            return a
        if b.kind == "mention" and b.person_ref and b.person is not None and a.person is not None and \
                (b.person.room or b.person.location):
            # "Give Taylor the pasta. She's at the stove": said about them afterwards, so where they are
            where = b.person.location or b.person.room
            a.person.room = a.person.location = ""
            self._locate(a.person, where)
            return a
        if a.kind == "go" and a.place and b.kind != "go":
            # "go to the kitchen and find a person": the kitchen is where b happens
            if b.kind == "answer" and b.person is None and not b.user:
                b.person = PersonQuery()  # "go to the kitchen and answer a question": someone's there
            b.via = b.via or a.place
            self._apply_via(b)
            if b.via:  # nothing took it: keep going there first
                b.via = ""
                return None
            if b.kind == "tell" and b.person is None:
                b.go_first = a.place  # the answer is said there, where the user sent the robot
            return b
        if a.kind == "meet" and a.person is not None and b.kind == "go" and b.place:
            if uses_person(after):
                # "look for a girl and navigate to the kitchen to answer her question": she is in the kitchen
                if not (a.person.room or a.person.location):
                    self._locate(a.person, b.place)
                return a
            b.kind, b.person = "follow", a.person  # "meet Morgan at the drawer and go to the bedroom"
            return b
        if a.kind == "meet" and a.person is not None and b.kind == "tell" and \
                b.topic in PERSON_TOPICS and b.about is None:
            b.about, b.person_ref = a.person, False  # "find the person at the chair and tell me their name"
            b.visit = True
            return b
        if a.kind == "tell" and not a.topic and a.person is not None and b.kind == "answer" and b.person is None:
            b.person = a.person  # "tell the person lying in the living room to answer the question"
            return b
        if a.kind in ("tell", "answer") and a.person is None and not a.user and b.kind == "meet" and \
                b.person is not None and not b.person_ref:
            a.person = b.person  # "say the time then locate a boy in the dining room": to him
            return a
        if a.kind in ("mention", "find", "take") and a.obj is not None and b.kind == "tell" and \
                b.topic in ("which", "count") and b.obj is not None and not b.obj.place and a.obj.place:
            # "Of the objects on the fireplace, which are the three largest?"
            b.obj.place = a.obj.place
            b.obj.category = b.obj.category or a.obj.category
            return b
        if a.kind in ("meet", "follow", "guide") and b.kind == "meet" and b.person_ref and a.person is not None and \
                b.person is not None:
            a.person = merge_person(a.person, b.person)  # "follow Hayden after meeting them at the rack"
            return a
        if a.kind in ("meet", "follow", "guide") and a.person is not None and b.kind in ("bring", "take", "put") \
                and b.obj_ref and a.obj is None:
            # "meet Jamie, go with them and bring them back": them is Jamie
            b.kind, b.person, b.obj, b.obj_ref, b.person_ref = "guide", a.person, None, False, False
            if not b.place and b.back:
                b.place = "user"
            return self._merge_pair(a, b, after) or b if a.kind != "meet" else b
        if a.kind == "meet" and a.person is not None and uses_person(b):
            b.person, b.person_ref = merge_person(a.person, b.person), False
            return b
        if a.kind in ("find", "take", "bring") and a.obj is not None and b.kind == "pour" and b.container is None and \
                a.obj.name in self.containers:
            b.container = a.obj  # "get a bowl and put some cereal in it"
            return b
        if a.kind in ("take", "bring", "put") and a.obj is not None and a.place and a.person is None and \
                b.kind in ("give", "bring") and (b.obj is None or b.obj_ref) and b.person is not None and \
                not (b.person.room or b.person.location):
            # "take this glass to the kitchen and hand it to the person raising their right arm": they are there
            self._locate(b.person, a.place)
            b.obj, b.obj_ref, b.kind = a.obj, False, "bring"
            return b
        if a.kind in ("find", "take", "bring", "put") and a.obj is not None and \
                b.kind in ("bring", "give", "put", "take") and (b.obj is None or b.obj_ref) and \
                not (a.kind in ("bring", "put") and (a.person is not None or a.place)):
            b.obj, b.obj_ref = a.obj, False
            b.quantity = b.quantity or a.quantity
            if b.kind == "take" and (b.user or b.person or b.place):
                b.kind = "bring"
            b.fetch = b.fetch or a.fetch
            return b
        if a.kind in ("find", "take") and a.obj is not None and b.kind == "tell" and \
                (b.obj is None or b.obj_ref) and b.topic in ("", "which", "where") and b.about is None:
            # "find the three lightest items in the freezer and tell me what they are"
            b.obj, b.obj_ref, b.topic = a.obj, False, "which" if a.obj.described or a.obj.rank > 1 else "where"
            return b
        if a.kind == "tell" and a.topic and b.kind == "tell" and b.topic in ("", "which", "where", "result") and \
                (b.obj is None or b.obj_ref) and b.about is None:
            # "count the objects in the freezer and tell me the result": the telling is that answer
            if b.person is not None and not b.person_ref:
                a.person = b.person
            return a
        if a.kind in ("answer", "tell") and b.kind == a.kind and b.person is None and not b.topic:
            return a  # "The person in the living room has a question, go answer it"
        if a.kind in ("follow", "guide") and b.kind == "go" and b.place and not a.place:
            a.place = b.place  # "help Jordan find the cupboard", "follow Robin and go to the office"
            return a
        if a.kind in ("follow", "guide") and b.kind in ("follow", "guide") and (b.person_ref or b.person is None):
            # "follow them and escort them (back)": they are led in the end
            a.kind = "guide" if "guide" in (a.kind, b.kind) else a.kind
            a.place = a.place or b.place or ("user" if b.back else "")
            return a
        if a.kind == "follow" and a.person is not None and b.kind == "go" and b.back and not b.place:
            a.kind, a.place = "guide", "user"  # "go with them and come back"
            return a
        return None


def cataphora(sub: Step, main: Step) -> None:
    """A clause moved in front of the one it followed: its pronoun points at what the main clause names ("put the
    coke on the shelf after you get it from the bedroom", "answer Tracy's question after you find her")."""
    if sub.obj_ref and main.obj is not None and not main.obj_ref and main.obj.name and sub.obj is not None:
        sub.obj = replace(main.obj, place=sub.obj.place or main.obj.place)
        sub.obj_ref, main.obj, main.obj_ref = False, None, True
    if sub.person_ref and main.person is not None and not main.person_ref and not main.person.empty:
        sub.person = merge_person(main.person, sub.person)
        sub.person_ref, main.person_ref = False, True

