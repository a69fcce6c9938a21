"""The action contract: one tagged Struct per action a plan step may name, and the one table of limits that
every checker of a step holds it to (pure data: stdlib + msgspec only).

On the wire a plan step IS its typed action, tagged by its name, like msgspec's `Request = Get | Put | Del`:
`{"action": "move", "direction": "left", "distance_m": 2.0}`. A key no Struct has is refused at decoding
(`forbid_unknown_fields`), so a recorded 5 m move can never be read as the 1 m default. Besides the body's
actions a plan may hold control steps (`Stop`, `Pause`, `Resume`, `Cancel`: the dialog sends them as control
commands) and the actions of imported domains that no Struct covers (`DomainStep(name, args)`).

    match step:
        case Move(distance_m=d) if d > limits.max_move_m: ...
        case Turn(angle_deg=a): ...

The dict form (`{action, **args}`: what the parser plans, what the HTTP API and older recordings carry) is
read into a typed action in one place, `as_action`, with the other names senders use (`ARG_ALIASES`).
Every step's `.action` is its name (a DomainStep's own name). An argument given as None counts as not given.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any, ClassVar, Literal

import msgspec

__all__ = ["ActionLimits", "ActionError", "Action", "ACTIONS", "CONTROL", "ARG_ALIASES", "ACTION_ALIASES",
           "as_action", "canonical_args", "plan_step", "step_json", "check_action",
           "Navigate", "ReturnHome", "Status", "Move", "Turn", "Pick", "Place", "Give", "Find", "FindPerson",
           "LookAt", "Follow", "Guide", "Gesture", "Say", "Pour", "Stop", "Pause", "Resume", "Cancel", "DomainStep"]
MoveDirection = Literal["forward", "backward", "left", "right"]
TurnDirection = Literal["left", "right"]


class ActionLimits(msgspec.Struct, frozen=True, kw_only=True):
    """The hard limits of one step: above them a step is refused, by the controller and by the body alike.

    max_move_m: the longest single move; max_turn_deg: the largest single turn (the domain's `hard_max` of the
    move's distance and the turn's angle: `from_domain`); max_follow_s: the longest following.
    """

    max_move_m: float = 20.0
    max_turn_deg: float = 720.0
    max_follow_s: float = 600.0

    #: (intent, slot) of a domain -> the limit its slot type's hard_max sets
    FROM_SLOTS: ClassVar[dict[tuple[str, str], str]] = {("move", "distance_m"): "max_move_m",
                                                         ("turn", "angle_deg"): "max_turn_deg"}

    @classmethod
    def from_domain(cls, domain: Any) -> "ActionLimits":
        """The limits a compiled domain sets (its slot types' `hard_max`, else `max`); the defaults for
        what it does not say."""
        found: dict[str, float] = {}
        for (intent, slot), limit in cls.FROM_SLOTS.items():
            it = domain.intents.get(intent)
            spec = it.slots.get(slot) if it is not None else None
            st = domain.slot_types.get(spec.type) if spec is not None else None
            value = None if st is None else (st.hard_max if st.hard_max is not None else st.max)
            if value is not None:
                found[limit] = float(value)
        return cls(**found)

    def tightened(self, **caps: float | None) -> "ActionLimits":
        """These limits, each no higher than a cap given (None: no cap)."""
        return msgspec.structs.replace(self, **{k: min(getattr(self, k), float(v))
                                                for k, v in caps.items() if v is not None})


class _Action(msgspec.Struct, tag_field="action", kw_only=True, frozen=True, forbid_unknown_fields=True):
    """Base of every action (the tag is the plan step's action name)."""

    @property
    def action(self) -> str:
        """The step's action name (its tag)."""
        return self.__struct_config__.tag


class Navigate(_Action, tag="navigate"):
    location: str = ""


class ReturnHome(_Action, tag="return_home"):
    pass


class Status(_Action, tag="status"):
    pass


class Move(_Action, tag="move"):
    direction: MoveDirection = "forward"
    distance_m: float = 1.0


class Turn(_Action, tag="turn"):
    direction: TurnDirection = "left"
    angle_deg: float = 90.0


class Pick(_Action, tag="pick"):
    """An object by its name and colour, or described for the body to pick out when it sees it ("the
    heaviest object on the desk": category, source, superlative, relation to a reference, count-th); `ordinal`:
    which one in the superlative's order (2: "the second heaviest")."""

    object: str = ""
    color: str = ""
    source: str = ""
    category: str = ""
    superlative: str = ""
    relation: str = ""
    reference: str = ""
    count: int | None = None
    ordinal: int | None = None


class Place(_Action, tag="place"):
    target: str = ""
    object: str = ""
    color: str = ""
    source: str = ""


class Give(_Action, tag="give"):
    recipient: str = "user"
    recipient_location: str = ""


class Find(_Action, tag="find"):
    """Like Pick's object; `count`: how many to look for (0: every one there)."""

    object: str = ""
    color: str = ""
    source: str = ""
    category: str = ""
    superlative: str = ""
    relation: str = ""
    reference: str = ""
    count: int | None = None
    ordinal: int | None = None


class FindPerson(_Action, tag="find_person"):
    name: str = ""
    room: str = ""
    location: str = ""
    posture: str = ""
    gesture: str = ""
    gender: str = ""


class LookAt(_Action, tag="look_at"):
    target: str = ""


class Follow(_Action, tag="follow"):
    target: str = "user"
    source: str = ""
    destination: str = ""
    duration_s: float = 10.0


class Guide(_Action, tag="guide"):
    target: str = ""
    source: str = ""
    destination: str = ""


class Gesture(_Action, tag="gesture"):
    name: str = ""
    target: str = ""


class Say(_Action, tag="say"):
    text: str = ""


class Pour(_Action, tag="pour"):
    object: str = ""
    target: str = ""


# ---- control steps: the dialog turns them into control commands, never into goals -------------------
class Stop(_Action, tag="stop"):
    pass


class Pause(_Action, tag="pause"):
    pass


class Resume(_Action, tag="resume"):
    pass


class Cancel(_Action, tag="cancel"):
    pass


class DomainStep(_Action, tag="domain"):
    """An action of an imported domain that no Struct here covers (a coffee maker's `orderBeverage`), or a
    dict-form step whose arguments do not fit its action's Struct: carried as it was planned, refused by the
    controller (no body here knows it) with the reason."""

    name: str
    args: dict[str, str | float | int | bool | None] = {}

    @property
    def action(self) -> str:
        return self.name


Action = (Navigate | ReturnHome | Status | Move | Turn | Pick | Place | Give | Find | FindPerson | LookAt | Follow
          | Guide | Gesture | Say | Pour | Stop | Pause | Resume | Cancel | DomainStep)
#: every action of the dict form by its name (a DomainStep is any other name)
ACTIONS: dict[str, type] = {t.__struct_config__.tag: t for t in Action.__args__ if t is not DomainStep}
#: the control steps
CONTROL = (Stop, Pause, Resume, Cancel)


class ActionError(ValueError):
    """A step that is no action of the contract, or whose arguments do not fit it."""


# Other names that senders (and older plans) use, read under their canonical name: a step written
# {"distance": 15} is held to the move limit like {"distance_m": 15}, never read as the 1 m default.
ARG_ALIASES: dict[str, dict[str, str]] = {"move": {"distance": "distance_m"}, "turn": {"angle": "angle_deg"},
                                          "follow": {"duration": "duration_s"}, "navigate": {"target": "location"},
                                          "place": {"location": "target"},
                                          "guide": {"person": "target", "location": "destination"}}
ACTION_ALIASES: dict[str, str] = {"go": "navigate", "go_to": "navigate", "put": "place"}


def canonical_args(action: str, args: Mapping[str, Any] | None) -> dict[str, Any]:
    """A dict-form step's arguments with the aliases of `ARG_ALIASES` under their canonical names (the
    action's own name first through `ACTION_ALIASES`). ActionError when one is given twice, differently."""
    action = ACTION_ALIASES.get(action, action)
    out = {k: v for k, v in (args or {}).items() if k != "action"}
    for alias, canon in ARG_ALIASES.get(action, {}).items():
        if alias in out:
            value = out.pop(alias)
            if out.get(canon) is not None and value is not None and out[canon] != value:
                raise ActionError(f"'{action}' gives {canon} twice: {out[canon]!r} and {alias}={value!r}")
            if out.get(canon) is None:
                out[canon] = value
    return out


_AT = re.compile(r"at `\$\.(\w+)`")


def as_action(action: str, args: Mapping[str, Any] | None = None) -> Action:
    """The typed action of a dict-form step `{"action": action, **args}`; ActionError names what does not fit
    (an unknown action, an unknown argument, a value of the wrong kind)."""
    name = ACTION_ALIASES.get(str(action), str(action))
    cls = ACTIONS.get(name)
    if cls is None:
        raise ActionError(f"I can't do '{action}'")
    given = {k: v for k, v in canonical_args(name, args).items() if v is not None}  # None: not given
    try:
        return msgspec.convert({**given, "action": name}, cls)
    except msgspec.ValidationError as exc:
        at = _AT.search(str(exc))
        value = f" ({at.group(1)}={given[at.group(1)]!r})" if at and at.group(1) in given else ""
        raise ActionError(f"'{name}' with bad arguments: {exc}{value}") from None


def plan_step(action: str, args: Mapping[str, Any] | None = None) -> Action:
    """The step a planner's dict-form step travels as: its typed action, else (an imported domain's own
    action, or arguments that do not fit) a DomainStep that keeps it as it was."""
    try:
        return as_action(action, args)
    except ActionError:
        kept = {str(k): v for k, v in (args or {}).items() if k != "action"
                and (v is None or isinstance(v, (str, int, float, bool)))}
        return DomainStep(name=str(action), args=kept)


def step_json(step: Action) -> dict[str, Any]:
    """The dict form of a step for people and reports: its action and the arguments it gives (empty strings and
    unset values left out), `{"action": "pick", "object": "cup", "color": "red"}`."""
    if isinstance(step, DomainStep):
        return {"action": step.name, **step.args}
    fields = msgspec.structs.asdict(step)
    return {"action": step.action, **{k: v for k, v in fields.items() if v != "" and v is not None}}


def check_action(action: Action, limits: ActionLimits) -> str:
    """'' if the action is one for the body and within the limits, else the reason to refuse it."""
    match action:
        case Move(distance_m=d) if not (math.isfinite(d) and 0 < d <= limits.max_move_m):
            return f"a move of {d:g} m is beyond my limit of {limits.max_move_m:g} m"
        case Turn(angle_deg=a) if not (math.isfinite(a) and 0 < a <= limits.max_turn_deg):
            return f"a turn of {a:g} degrees is beyond my limit of {limits.max_turn_deg:g}"
        case Follow(duration_s=s) if not (math.isfinite(s) and 0 < s <= limits.max_follow_s):
            return f"I can follow for up to {limits.max_follow_s:g} s"
        case Pick(ordinal=n) | Find(ordinal=n) if n is not None and not 1 <= n <= 100:
            return f"'{action.action}' of the one at place {n} in order: places go from 1 to 100"
        case Stop() | Pause() | Resume() | Cancel():
            return f"I can't do '{action.action}' as a step of a plan"
        case DomainStep(name=name, args=args):
            try:
                as_action(name, args)
            except ActionError as exc:
                return str(exc)
            return f"'{name}' must come as its typed step"
    return ""
