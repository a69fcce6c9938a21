"""The action contract: one tagged Struct per action a plan step may name, and the one table of limits that
every checker of a step holds it to (pure data: stdlib + msgspec only).

On the wire a step stays a `PlanStep` (its action's name and an args dict), so every recording decodes as
before; `as_action` reads that dict form into its typed action (`Move(direction="left", distance_m=2.0)`),
or says in one line what does not fit. Like msgspec's `Request = Get | Put | Del`:

    match as_action(step):
        case Move(distance_m=d) if d > limits.max_move_m: ...
        case Turn(angle_deg=a): ...

Fields not named here (a described object's `superlative`, a search's `count`) stay in the step's args for
the body's skills; here they are ignored. An argument given as None counts as not given.
"""
from __future__ import annotations

import math
from typing import Any, ClassVar, Literal

import msgspec

from vta_runtime.messages.core import PlanStep

__all__ = ["ActionLimits", "ActionError", "Action", "ACTIONS", "ARG_ALIASES", "as_action", "canonical_args",
           "action_step", "check_action",
           "Navigate", "ReturnHome", "Status", "Move", "Turn", "Pick", "Place", "Give", "Find", "FindPerson",
           "LookAt", "Follow", "Guide", "Gesture", "Say", "Pour"]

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


class _Action(msgspec.Struct, tag_field="action", kw_only=True, frozen=True):
    """Base of every action (the tag is the plan step's action name)."""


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
    object: str = ""
    color: str = ""
    source: str = ""


class Place(_Action, tag="place"):
    target: str = ""
    object: str = ""
    color: str = ""
    source: str = ""


class Give(_Action, tag="give"):
    recipient: str = "user"
    recipient_location: str = ""


class Find(_Action, tag="find"):
    object: str = ""
    color: str = ""
    source: str = ""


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


Action = (Navigate | ReturnHome | Status | Move | Turn | Pick | Place | Give | Find | FindPerson | LookAt | Follow
          | Guide | Gesture | Say | Pour)
#: every action by its name
ACTIONS: dict[str, type] = {t.__struct_config__.tag: t for t in Action.__args__}


class ActionError(ValueError):
    """A step that is no action of the contract, or whose arguments do not fit it."""


# Other names of the limited quantities that senders (and the body) accept: checked under their canonical
# name, so a step written {"distance": 15} is held to the move limit like {"distance_m": 15}, never read as
# the 1 m default while the body moves 15 m.
ARG_ALIASES: dict[str, dict[str, str]] = {"move": {"distance": "distance_m"}, "turn": {"angle": "angle_deg"},
                                          "follow": {"duration": "duration_s"}}


def canonical_args(step: PlanStep) -> dict[str, Any]:
    """A step's arguments with the aliases of `ARG_ALIASES` under their canonical names: what the controller
    checks and what it sends the body are the same values. ActionError when one is given twice, differently."""
    args = {k: v for k, v in step.args.items() if k != "action"}
    for alias, canon in ARG_ALIASES.get(step.action, {}).items():
        if alias in args:
            value = args.pop(alias)
            if args.get(canon) is not None and value is not None and args[canon] != value:
                raise ActionError(f"'{step.action}' gives {canon} twice: {args[canon]!r} and {alias}={value!r}")
            if args.get(canon) is None:
                args[canon] = value
    return args


def as_action(step: PlanStep) -> Action:
    """The typed action of a plan step (its dict form); ActionError names what does not fit."""
    if step.action not in ACTIONS:
        raise ActionError(f"I can't do '{step.action}'")
    args = {k: v for k, v in canonical_args(step).items() if v is not None}  # None: not given
    try:
        return msgspec.convert({"action": step.action, **args}, Action)
    except msgspec.ValidationError as exc:
        raise ActionError(f"'{step.action}' with bad arguments: {exc}") from None


def action_step(action: Action) -> PlanStep:
    """The dict form of a typed action, as a plan carries it."""
    args = msgspec.structs.asdict(action)
    return PlanStep(action=type(action).__struct_config__.tag, args=args)


def check_action(action: Action, limits: ActionLimits) -> str:
    """'' if the action is within the limits, else the reason to refuse it."""
    match action:
        case Move(distance_m=d) if not (math.isfinite(d) and 0 < d <= limits.max_move_m):
            return f"a move of {d:g} m is beyond my limit of {limits.max_move_m:g} m"
        case Turn(angle_deg=a) if not (math.isfinite(a) and 0 < a <= limits.max_turn_deg):
            return f"a turn of {a:g} degrees is beyond my limit of {limits.max_turn_deg:g}"
        case Follow(duration_s=s) if not (math.isfinite(s) and 0 < s <= limits.max_follow_s):
            return f"I can follow for up to {limits.max_follow_s:g} s"
    return ""
