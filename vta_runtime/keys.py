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
KB = 1024
MB = 1024 * KB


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
    #: the largest payload (encoded bytes) the stream carries: refused on publish and dropped on receive
    max_bytes: int = 64 * KB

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
    """A stream every actor may publish on, each on its own key (the e-stop, heartbeats).

    claims: the message field that names its publisher (EStop.source, Health.actor). It is only a
    claim: the bus sets it from the key's actor chunk, which access control reserves to that actor.
    """

    claims: str = ""

    def key_expr(self, robot: str) -> str:
        return f"{PREFIX}/{robot}/*/{self.name}"

    def key_for(self, robot: str, actor: str) -> str:
        return f"{PREFIX}/{robot}/{actor}/{self.name}"


S = QoS
AUDIO = Stream("mic", "audio", (m.AudioChunk,), S.DROPPABLE, "PCM chunks from a mic, a file or a remote mic",
               max_bytes=256 * KB)  # 4 s of float32 at 16 kHz in one chunk (the mic sends 32 ms)
TEXT = Stream("operator", "text", (m.TextCommand,), S.COMMAND, "typed commands that skip the ASR",
              max_bytes=16 * KB)  # the parser refuses text past 400 characters anyway
SPEECH = Stream("vad", "speech", (m.SpeechStarted, m.SpeechEnded, m.StreamEnded), S.RELIABLE, "speech start/end events",
                max_bytes=4 * KB)
UTTERANCE = Stream("vad", "utterance", (m.UtteranceAudio,), S.RELIABLE, "complete utterances",
                   max_bytes=8 * MB)  # the endpointer's longest utterance (120 s at most) with pre-roll
PARTIAL_AUDIO = Stream("vad", "partial", (m.UtteranceAudio,), S.DROPPABLE, "growing utterance while speaking",
                       max_bytes=8 * MB)
UNHEARD = Stream("vad", "unheard", (m.UtteranceDropped,), S.RELIABLE,
                 "utterances no speech recognizer took (none alive in time)", max_bytes=4 * KB)
TRANSCRIPT = Stream("asr", "transcript", (m.Transcript,), S.COMMAND, "partial and final transcripts")
TURN_VERDICT = Stream("asr", "turn_verdict", (m.TurnVerdict,), S.COMMAND,
                      "what the words up to a pause mean for the end of the turn")
DROPPED = Stream("asr", "dropped", (m.UtteranceDropped,), S.RELIABLE, "utterances with no speech in them",
                 max_bytes=4 * KB)
PARSE = Stream("intent", "parse", (m.ParseResult,), S.COMMAND, "parse results and decisions")
TURN = Stream("recovery", "turn", (m.DialogTurn,), S.COMMAND, "the dialog decision per utterance")
PROMPT = Stream("recovery", "prompt", (m.DialogPrompt,), S.RELIABLE, "questions back to the user",
                max_bytes=16 * KB)
REPLY = Stream("recovery", "reply", (m.SpokenReply,), S.RELIABLE, "what the robot says", max_bytes=16 * KB)
REPLY_AUDIO = Stream("recovery", "reply_audio", (m.ReplyAudio,), S.DROPPABLE, "the robot's voice",
                     max_bytes=4 * MB)  # the longest reply the dialog speaks, float32 at 22 kHz
PLAN = Stream("recovery", "plan", (m.Plan, m.ControlCommand), S.COMMAND, "plans to execute; pause/resume")
GOAL = Stream("controller", "goal", (m.ActionGoal, m.ActionCancel), S.COMMAND, "actuator goals for the body",
              max_bytes=16 * KB)
PLAN_RESULT = Stream("controller", "plan_result", (m.PlanResult,), S.COMMAND, "end of a plan")
ACTION = Stream("humanoid", "action", (m.ActionAccepted, m.ActionFeedback, m.ActionResult), S.COMMAND,
                "goal acceptance, feedback and results")
ROBOT_STATE = Stream("humanoid", "state", (m.RobotState,), S.DROPPABLE, "robot state at >= 30 Hz",
                     max_bytes=16 * KB)
WORLD = Stream("humanoid", "world", (m.WorldState,), S.RELIABLE, "named places, furniture, objects, user",
               max_bytes=1 * MB)
SCENE = Stream("humanoid", "scene", (m.SceneGeometry,), S.RELIABLE, "the scene's geoms, published once",
               max_bytes=4 * MB)
POSES = Stream("humanoid", "poses", (m.GeomPoses,), S.DROPPABLE, "every geom's pose, ~10 Hz of sim time",
               max_bytes=4 * MB)
ESTOP = AnyPublisherStream("*", "estop", (m.EStop,), S.URGENT, "stop everything now; any actor may publish",
                           max_bytes=4 * KB, claims="source")


#: the actors that keep a dead-man watchdog (their stops name the actors they lost: EStop.lost); the ASR's is
#: over its stop spotter process
WATCHDOGS = ("controller", "humanoid", "asr")


def health_key(robot: str, actor: str) -> str:
    """Heartbeat stream of one actor."""
    return f"{PREFIX}/{robot}/{actor}/health"


HEALTH = AnyPublisherStream("*", "health", (m.Health,), S.DROPPABLE, "heartbeats with counters",
                            max_bytes=4 * KB, claims="actor")


def liveliness_key(robot: str, actor: str) -> str:
    """The liveliness token an actor holds while it runs."""
    return f"{PREFIX}/{robot}/{actor}"


def liveliness_expr(robot: str) -> str:
    return f"{PREFIX}/{robot}/*"


def all_expr(robot: str) -> str:
    """Everything of one robot (recorder, report)."""
    return f"{PREFIX}/{robot}/**"


STREAMS: tuple[Stream, ...] = (
    AUDIO, TEXT, SPEECH, UTTERANCE, PARTIAL_AUDIO, UNHEARD, TRANSCRIPT, TURN_VERDICT, DROPPED, PARSE, TURN, PROMPT,
    REPLY, REPLY_AUDIO,
    PLAN, GOAL, PLAN_RESULT, ACTION, ROBOT_STATE, WORLD, SCENE, POSES, ESTOP, HEALTH,
)


def publisher_of_key(key: str) -> str:
    """The actor chunk of a concrete key vta/<robot>/<actor>/<stream> ("" for anything else)."""
    parts = key.split("/")
    return parts[2] if len(parts) == 4 and parts[0] == PREFIX else ""


def max_bytes_of_key(key: str) -> int:
    """The payload limit of a concrete key (the largest of any stream for keys of no stream)."""
    s = stream_of_key(key)
    return s.max_bytes if s is not None else max(x.max_bytes for x in STREAMS)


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
