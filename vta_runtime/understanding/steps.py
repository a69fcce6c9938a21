"""What a task is read into: tagged words (Tok), the phrases of a clause (Phrase), one deed (Step) and what the task
parser decided (TaskResult)."""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from .references import ObjectQuery, PersonQuery, WorldObjectView

__all__ = ["Tok", "Phrase", "Step", "TaskResult", "merge_person"]


#: what may be asked about a person ("what is Alex holding": carrying)
PERSON_TOPICS = ("name", "pose", "gender", "gesture", "carrying")
#: what a person is like, as opposed to who they are
PERSON_TRAITS = ("pose", "gender", "gesture", "carrying")

@dataclass
class Tok:
    """A tagged span of the utterance."""

    kind: str  # verb | place | object | category | thing | name | person | pron | user | gesture | posture |
    #           superlative | relation | topic | pquestion | qword | holding | number | word
    value: str
    words: tuple[str, ...]
    extra: dict = field(default_factory=dict)

    @property
    def text(self) -> str:
        return " ".join(self.words)



@dataclass
class Phrase:
    """An object, a person, the user or a place, as it stands in a clause."""

    kind: str  # obj | person | user | place
    obj: ObjectQuery | None = None
    person: PersonQuery | None = None
    place: str = ""
    prep: str = ""  # for places: the preposition before them
    pronoun: bool = False  # "it", "her": the one mentioned before
    owner: "Phrase | None" = None  # for places: the object or person they locate
    plural: bool = False
    quantity: int = 0  # "three objects": how many
    text: str = ""  # for pronouns: the word said
    room: bool = False  # for places: a room (not furniture)



@dataclass
class Step:
    """One deed of a task."""

    kind: str  # go | meet | find | take | bring | put | give | follow | guide | tell | answer | listed | count | pour
    obj: ObjectQuery | None = None
    obj_ref: bool = False  # "it": the object before
    person: PersonQuery | None = None
    person_ref: bool = False  # "her", "them": the person before
    user: bool = False  # the user is the recipient / the listener / the one followed
    place: str = ""  # go: where; put / bring / follow / guide: where to
    topic: str = ""  # tell: time | day | tomorrow | date | joke | yourself | which | count | where | holding |
    #                  name | pose | gender | gesture
    about: PersonQuery | None = None  # the person a question is about (name, pose, count ...)
    quantity: int = 0  # "find three objects"
    question: str = ""  # listed: the question asked
    unknown: list[str] = field(default_factory=list)  # content words nothing explained
    via: str = ""  # a place said on the way ("go to the kitchen and ...")
    text: str = ""
    fetch: bool = False  # "get the soap from the sink": take it and bring it (to the user unless said)
    lost: bool = False  # an unknown word stands where a role goes ("to Jordan" with no Jordan): no reading
    back: bool = False  # "back", "here": to where the command was given
    go_first: str = ""  # tell: "go to the dining room and tell me what objects are there": go there, then say
    visit: bool = False  # tell about a person found first ("find the person in the office and tell me their name"):
    #                      go to them, come back, then say
    container: ObjectQuery | None = None  # pour: into what
    answered: WorldObjectView | None = None  # tell: the one object the answer named ("it" in the next command)



@dataclass
class TaskResult:
    """What the task parser decided (the parser turns it into a ParseOutcome)."""

    outcome: str
    intent: str = ""
    slots: dict = field(default_factory=dict)
    plan: list[dict] = field(default_factory=list)
    reply: str = ""
    quality: float = 1.0
    missing: list[str] = field(default_factory=list)
    choices: list = field(default_factory=list)
    parts: list[tuple[str, dict]] = field(default_factory=list)  # (intent, slots) per deed
    unknown: list[str] = field(default_factory=list)
    task_like: bool = True  # people, descriptions, questions, compositions: more than a plain command
    grounded: bool = False  # a refusal because of what the world says ("I don't see a girl in the kitchen")
    phrase: str = ""  # what it would do, for "did you mean ...?" ("tell you the time")
    act_reply: str = ""  # for a question asked before acting: what is said on "yes" (else `reply`)
    resolved: dict = field(default_factory=dict)  # what the world filled in: {"object", "color"} an answer named


def merge_person(a: PersonQuery, b: PersonQuery | None) -> PersonQuery:
    if b is None:
        return a
    out = replace(a)
    for k in ("name", "gender", "posture", "gesture", "room", "location"):
        if not getattr(out, k) and getattr(b, k):
            setattr(out, k, getattr(b, k))
    return out

