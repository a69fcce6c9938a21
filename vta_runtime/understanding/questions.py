"""Answers the robot speaks: the time and the day from the clock, counts, superlatives, where things are, what it
holds, who is where, and the small listed set of questions (with their answers) in the domain file."""
from __future__ import annotations

import datetime as _dt
import itertools
from collections.abc import Callable

from rapidfuzz import fuzz

from .references import (ObjectQuery, PersonQuery, Resolved, count_objects, count_people, objects_fitting,
                         resolve_objects, resolve_people)
from .vocabulary import WorldView, is_are, normalize_name

__all__ = ["Answers"]

_ADJECTIVE = {"heaviest": "heavy", "lightest": "light", "biggest": "big", "largest": "large", "smallest": "small",
              "thinnest": "thin", "tallest": "tall", "leftmost": "far to the left", "rightmost": "far to the right"}
_COMPARATIVE = {"heaviest": "heavier", "lightest": "lighter", "biggest": "bigger", "largest": "larger",
                "smallest": "smaller", "thinnest": "thinner", "tallest": "taller", "leftmost": "further to the left",
                "rightmost": "further to the right"}
_NUMBERS = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"]


def _n(k: int) -> str:
    return _NUMBERS[k] if 0 <= k < len(_NUMBERS) else str(k)


def _gesture(p) -> str:
    """ "raising his left arm" (the world says "raising left arm") """
    own = {"male": "his", "female": "her"}.get(p.gender, "their")
    return p.gesture.replace("raising ", f"raising {own} ")


def _and(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


class Answers:
    """What to say, from the domain file's `tasks` section, the world and a clock (injected for tests)."""

    def __init__(self, tasks: dict | None = None, clock: Callable[[], _dt.datetime] | None = None):
        t = tasks or {}
        self.clock = clock or _dt.datetime.now
        self.jokes = list(t.get("jokes") or ["I would tell you a joke about stairs, but I'm not up to it."])
        self._joke = itertools.cycle(range(len(self.jokes)))
        self.about_me = str(t.get("about_me") or "I am a home robot.")
        self.greeting = str(t.get("question_prompt") or "Hello{name}, what is your question?")
        self.questions = [(normalize_name(q["q"]), str(q["a"])) for q in t.get("questions") or []]
        self.question_cutoff = float(t.get("question_cutoff", 88.0))

    # ---- the clock and the robot itself --------------------------------------------
    def topic(self, topic: str) -> str:
        """The answer for a telling topic: time, day, tomorrow, date, joke, yourself."""
        now = self.clock()
        if topic == "time":
            return f"It is {now.strftime('%I:%M %p').lstrip('0')}."
        if topic == "day":
            return f"Today is {now.strftime('%A')}."
        if topic == "tomorrow":
            return f"Tomorrow is {(now + _dt.timedelta(days=1)).strftime('%A')}."
        if topic == "date":
            return f"Today is {now.strftime('%A, %B')} {now.day}, {now.year}."
        if topic == "joke":
            return self.jokes[next(self._joke)]
        if topic == "yourself":
            return self.about_me
        return ""

    def listed(self, text: str) -> tuple[str, str] | None:
        """(question, answer) of the listed question that `text` asks, if it is one of them."""
        t = normalize_name(text)
        if not t or not self.questions:
            return None
        best = max(self.questions, key=lambda qa: fuzz.ratio(t, qa[0]))
        return best if fuzz.ratio(t, best[0]) >= self.question_cutoff else None

    def ask_prompt(self, name: str = "") -> str:
        """What the robot says to someone who has a question for it."""
        return self.greeting.replace("{name}", f" {name.title()}" if name else "")

    # ---- the world ------------------------------------------------------------------
    def count(self, world: WorldView, objects: ObjectQuery | None = None, people: PersonQuery | None = None) -> str:
        """ "There are two cups on the kitchen table." (None when the world cannot count: go and look.)"""
        if people is not None:
            k = count_people(world, people)
            if k is None:
                return ""
            where = f" at the {people.location}" if people.location else f" in the {people.room}" if people.room else ""
            what = {"female": ("woman", "women"), "male": ("man", "men")}.get(people.gender, ("person", "people"))
            how = " ".join(x for x in (people.posture, people.gesture) if x)
            noun = what[0] if k == 1 else what[1]
            verb = "is" if k == 1 else "are"
            return f"There {verb} {_n(k)} {noun}{' ' + how if how else ''}{where}."
        assert objects is not None
        k = count_objects(world, objects)
        if k is None:
            return ""
        desc = objects.describe(plural=k != 1, rooms=world.rooms).removeprefix("the ")
        return f"There {'is' if k == 1 else 'are'} {_n(k)} {desc}."

    def exists(self, world: WorldView, q: ObjectQuery) -> str:
        """ "is there anything on the bed": "Yes: the green ball."; "are there any books in the bathroom": "No, I
        don't see any books in the bathroom." ("" when the world only has names: go and look.)"""
        found = objects_fitting(world, q)
        if found is None:
            return ""
        if not found:
            return f"No, I don't see any {q.describe(plural=True, rooms=world.rooms).removeprefix('the ')}."
        names = [f"the {o.name}" for o in found[:5]] + ([f"{_n(len(found) - 5)} more"] if len(found) > 5 else [])
        return f"Yes: {_and(names)}."

    @staticmethod
    def color(world: WorldView, q: ObjectQuery, res: Resolved) -> str:
        """ "what color is the book": "The blue book is blue and the red book is red."; "I don't know the color of
        the phone." (what the robot's model of the home says)."""
        objs = (res.ties or res.items)[:5]
        if not objs:
            return (res.reason or f"I don't see {q.describe(rooms=world.rooms)}") + "."
        said = [f"the {o.name} {is_are(o.name)} {o.color}" if o.color else f"I don't know the color of the {o.name}"
                for o in objs]
        s = _and(said)
        return s[0].upper() + s[1:] + "."

    def which(self, world: WorldView, q: ObjectQuery, res: Resolved) -> str:
        """ "The heaviest object on the kitchen counter is the water bottle." """
        if q.among and q.superlative and res.items and q.rank <= 1:
            return self._compared(q, res)
        desc = q.describe(rooms=world.rooms)
        if res.ties and q.rank <= 1:
            names = [f"the {o.name}" for o in res.ties]
            if q.superlative:
                return f"{_and(names)[0].upper()}{_and(names)[1:]} are equally {_ADJECTIVE[q.superlative]}."
            return f"I see {_and(names)}."
        names = [f"the {o.name}" for o in res.items]
        if not names:
            return (res.reason or f"I don't see {desc}") + "."
        verb = "is" if len(names) == 1 else "are"
        return f"{desc[0].upper()}{desc[1:]} {verb} {_and(names)}."

    @staticmethod
    def _compared(q: ObjectQuery, res: Resolved) -> str:
        """ "The water bottle is heavier than the glass."; "No, the water bottle is heavier." (asked whether the
        glass is); "They are equally heavy." """
        adj = _ADJECTIVE[q.superlative]
        if res.ties:
            return f"No, they are equally {adj}." if q.claim else \
                f"{_and([f'the {o.name}' for o in res.ties]).capitalize()} are equally {adj}."
        best = res.items[0]
        more, be = _COMPARATIVE.get(q.superlative, f"more {adj}"), is_are(best.name)
        others = [a for a in q.among if a not in (best.name, best.kind)]
        if q.claim:
            if q.claim in (best.name, best.kind):
                return f"Yes, the {best.name} {be} {more} than the {_and(others)}." if others else "Yes."
            return f"No, the {best.name} {be} {more}."
        if len(q.among) == 2 and len(others) == 1:
            return f"The {best.name} {be} {more} than the {others[0]}."
        return f"The {best.name} {be} the {q.superlative} of them."

    def where(self, world: WorldView, q: ObjectQuery) -> str:
        """ "The phone is on the coffee table in the living room." """
        if world.held_object and q.name in (world.held_object, world.objects.get(world.held_object, None)
                                             and world.objects[world.held_object].kind):
            return f"I'm holding the {world.held_object}."
        res = resolve_objects(world, q)
        objs = res.ties or res.items
        if not objs:
            return (res.reason or f"I don't know where {q.describe()} is") + "."
        out = []
        for o in objs[:3]:
            if o.on == "user":
                out.append(f"you have the {o.name}")
            elif o.on in world.people:
                out.append(f"{o.on.title()} has the {o.name}")
            elif o.on and o.on != "floor":
                out.append(f"the {o.name} {is_are(o.name)} on the {o.on}" + (f" in the {o.room}" if o.room and o.room != o.on else ""))
            elif o.room:
                out.append(f"the {o.name} {is_are(o.name)} in the {o.room}")
        if not out:
            return f"I don't know where {q.describe()} is."
        s = "; ".join(out)
        return s[0].upper() + s[1:] + "."

    def holding(self, world: WorldView) -> str:
        """What the robot holds."""
        return f"I'm holding the {world.held_object}." if world.held_object else "I'm not holding anything."

    def person(self, world: WorldView, q: PersonQuery, what: str) -> str:
        """Name, pose, gender or what is in the hands of the person a description means ("" when the world has not seen them)."""
        res = resolve_people(world, q)
        if not res.known:
            return ""
        if not res.items:
            return (res.reason or f"I don't see {q.describe()}") + "."
        people = res.items
        if what == "name":
            names = _and([p.name.title() for p in people])
            verb = "is" if len(people) == 1 else "are"
            if q.location or q.room:
                return f"{names} {verb} {'at' if q.location else 'in'} the {q.location or q.room}."
            how = " ".join(x for x in (q.posture, q.gesture) if x)  # "who is waving": Sam is waving, in the office
            rooms = {p.room for p in people if p.room}
            where = f" in the {rooms.pop()}" if len(rooms) == 1 else ""
            return f"{names} {verb} {how or 'here'}{',' if how and where else ''}{where}."
        if what == "where":  # "Alex is in the kitchen, by the kitchen table."
            return " ".join(f"{p.name.title()} is in the {p.room}" + (f", by the {p.near}" if p.near else "") + "."
                            if p.room else f"I don't know where {p.name.title()} is." for p in people)
        if what == "pose":  # what they are doing: the posture, and a gesture if they make one
            return " ".join(f"{p.name.title()} is {p.posture or 'there'}{' and ' + _gesture(p) if p.gesture else ''}."
                            for p in people)
        if what == "gender":
            return " ".join(f"{p.name.title()} is {'a woman' if p.gender == 'female' else 'a man' if p.gender == 'male' else 'there'}."
                            for p in people)
        if what == "gesture":
            return " ".join(f"{p.name.title()} is {_gesture(p) or 'not making a gesture'}." for p in people)
        if what == "carrying":  # "what is Alex holding"
            return " ".join(f"{p.name.title()} is holding {_and(['the ' + x for x in p.holding])}." if p.holding
                            else f"{p.name.title()} isn't holding anything." for p in people)
        return ""
