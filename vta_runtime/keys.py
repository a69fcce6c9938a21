"""Every zenoh key, in one place, with the message types and QoS of each stream.

Scheme: ``vta/<robot>/<actor>/<stream>``; the actor chunk names the one publisher.
The e-stop is the exception that proves the rule: any actor may publish a stop, each
on its own ``vta/<robot>/<actor>/estop``, and everything that moves subscribes to
``vta/<robot>/*/estop``. Wildcards appear only in subscriptions.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

from vta_runtime import messages as m

PREFIX = "vta"


class QoS(enum.Enum):
    """Delivery class of a stream."""

    #: may drop under congestion (audio, high-rate state)
    DROPPABLE = "droppable"
    #: must not drop; normal priority
    RELIABLE = "reliable"
    #: must not drop; high priority and express (commands, goals)
    COMMAND = "command"
    #: must not drop; the highest priority, express; overtakes everything queued
    URGENT = "urgent"


@dataclass(frozen=True)
class Stream:
    """One published stream: who publishes it, what it carries and how."""

    actor: str
    name: str
    types: tuple[type, ...]
    qos: QoS
    doc: str = ""

    def key(self, robot: str) -> str:
        """The concrete key for one robot."""
        return f"{PREFIX}/{robot}/{self.actor}/{self.name}"

    def key_expr(self, robot: str) -> str:
        """The key expression to subscribe to (wildcard publisher for multi-publisher streams)."""
        return self.key(robot)

    @property
    def urgent(self) -> bool:
        return self.qos is QoS.URGENT

    @property
    def union(self) -> Any:
        t: Any = self.types[0]
        for other in self.types[1:]:
            t = t | other
        return t


@dataclass(frozen=True)
class AnyPublisherStream(Stream):
    """A stream every actor may publish on (the e-stop)."""

    def key_expr(self, robot: str) -> str:
        return f"{PREFIX}/{robot}/*/{self.name}"

    def key_for(self, robot: str, actor: str) -> str:
        return f"{PREFIX}/{robot}/{actor}/{self.name}"


S = QoS
AUDIO = Stream("mic", "audio", (m.AudioChunk,), S.DROPPABLE, "PCM chunks from a mic, a file or a remote mic")
TEXT = Stream("operator", "text", (m.TextCommand,), S.COMMAND, "typed commands that skip the ASR")
SPEECH = Stream("vad", "speech", (m.SpeechStarted, m.SpeechEnded), S.RELIABLE, "speech start/end events")
UTTERANCE = Stream("vad", "utterance", (m.UtteranceAudio,), S.RELIABLE, "complete utterances")
PARTIAL_AUDIO = Stream("vad", "partial", (m.UtteranceAudio,), S.DROPPABLE, "growing utterance while speaking")
TRANSCRIPT = Stream("asr", "transcript", (m.Transcript,), S.COMMAND, "partial and final transcripts")
TURN_VERDICT = Stream("asr", "turn_verdict", (m.TurnVerdict,), S.COMMAND,
                      "what the words up to a pause mean for the end of the turn")
DROPPED = Stream("asr", "dropped", (m.UtteranceDropped,), S.RELIABLE, "utterances with no speech in them")
PARSE = Stream("intent", "parse", (m.ParseResult,), S.COMMAND, "parse results and decisions")
TURN = Stream("recovery", "turn", (m.DialogTurn,), S.COMMAND, "the dialog decision per utterance")
PROMPT = Stream("recovery", "prompt", (m.DialogPrompt,), S.RELIABLE, "questions back to the user")
REPLY = Stream("recovery", "reply", (m.SpokenReply,), S.RELIABLE, "what the robot says")
REPLY_AUDIO = Stream("recovery", "reply_audio", (m.ReplyAudio,), S.DROPPABLE, "the robot's voice")
PLAN = Stream("recovery", "plan", (m.Plan, m.ControlCommand), S.COMMAND, "plans to execute; pause/resume")
GOAL = Stream("controller", "goal", (m.ActionGoal, m.ActionCancel), S.COMMAND, "actuator goals for the body")
PLAN_RESULT = Stream("controller", "plan_result", (m.PlanResult,), S.COMMAND, "end of a plan")
ACTION = Stream("humanoid", "action", (m.ActionAccepted, m.ActionFeedback, m.ActionResult), S.COMMAND,
                "goal acceptance, feedback and results")
ROBOT_STATE = Stream("humanoid", "state", (m.RobotState,), S.DROPPABLE, "robot state at >= 30 Hz")
WORLD = Stream("humanoid", "world", (m.WorldState,), S.RELIABLE, "named places, furniture, objects, user")
SCENE = Stream("humanoid", "scene", (m.SceneGeometry,), S.RELIABLE, "the scene's geoms, published once")
POSES = Stream("humanoid", "poses", (m.GeomPoses,), S.DROPPABLE, "every geom's pose, ~10 Hz of sim time")
ESTOP = AnyPublisherStream("*", "estop", (m.EStop,), S.URGENT, "stop everything now; any actor may publish")


def health_key(robot: str, actor: str) -> str:
    """Heartbeat stream of one actor."""
    return f"{PREFIX}/{robot}/{actor}/health"


HEALTH = AnyPublisherStream("*", "health", (m.Health,), S.DROPPABLE, "heartbeats with counters")


def liveliness_key(robot: str, actor: str) -> str:
    """The liveliness token an actor holds while it runs."""
    return f"{PREFIX}/{robot}/{actor}"


def liveliness_expr(robot: str) -> str:
    return f"{PREFIX}/{robot}/*"


def all_expr(robot: str) -> str:
    """Everything of one robot (recorder, report)."""
    return f"{PREFIX}/{robot}/**"


STREAMS: tuple[Stream, ...] = (
    AUDIO, TEXT, SPEECH, UTTERANCE, PARTIAL_AUDIO, TRANSCRIPT, TURN_VERDICT, DROPPED, PARSE, TURN, PROMPT, REPLY, REPLY_AUDIO,
    PLAN, GOAL, PLAN_RESULT, ACTION, ROBOT_STATE, WORLD, SCENE, POSES, ESTOP, HEALTH,
)


def stream_of_key(key: str) -> Stream | None:
    """The stream a concrete key belongs to (for decoding recorded or sniffed traffic)."""
    parts = key.split("/")
    if len(parts) != 4 or parts[0] != PREFIX:
        return None
    _, _, actor, name = parts
    for s in STREAMS:
        if s.name == name and (s.actor == actor or isinstance(s, AnyPublisherStream)):
            return s
    return None
