"""Message definitions. Tagged msgspec Structs with one base; msgpack on the wire.

Schema 2: a plan step is its typed action (messages/actions.py), in plans, parse results, dialog turns and goals;
schema 1 carried `{"action", "args"}` dicts (messages/legacy.py reads those).
"""
from __future__ import annotations

import time
import uuid

import msgspec

from vta_runtime.messages.actions import Action, DomainStep

SCHEMA_VERSION = 2

__all__ = [
    "SCHEMA_VERSION", "Message", "new_id", "stamp",
    "AudioChunk", "SpeechStarted", "SpeechEnded", "StreamEnded", "UtteranceAudio",
    "Transcript", "TurnVerdict", "UtteranceDropped", "TextCommand", "DialogTurn", "ParseResult", "PlanStep",
    "DialogPrompt", "SpokenReply", "ReplyAudio",
    "ActionGoal", "ActionAccepted", "ActionFeedback", "ActionResult", "ActionCancel",
    "Plan", "PlanResult", "Pose2D", "Place", "Furniture", "WorldObject", "UserState", "Person",
    "RobotState", "WorldState", "Geom", "SceneGeometry", "GeomPoses", "EStop", "ControlCommand", "Health", "ALL_MESSAGES",
]


def new_id() -> str:
    """A short unique id for utterances and goals."""
    return uuid.uuid4().hex[:12]


def stamp() -> tuple[float, float]:
    """(monotonic, wall) timestamps for a new message."""
    return time.monotonic(), time.time()


class Message(msgspec.Struct, tag_field="type", kw_only=True, omit_defaults=False):
    """Base of every message: who, when, and which utterance it belongs to."""

    robot: str = "robot1"
    t_mono: float = msgspec.field(default_factory=time.monotonic)
    t_wall: float = msgspec.field(default_factory=time.time)
    utterance_id: str = ""
    schema_version: int = SCHEMA_VERSION


# ---- hearing -------------------------------------------------------------

class AudioChunk(Message, tag="audio_chunk"):
    """PCM from a microphone or file: float32 little-endian mono at `sample_rate`."""

    seq: int = 0
    sample_rate: int = 16000
    dtype: str = "float32"
    pcm: bytes = b""
    source: str = ""
    t_audio: float = 0.0  # seconds since the stream started, of the chunk's first sample
    end_of_stream: bool = False


class SpeechStarted(Message, tag="speech_started"):
    """The VAD heard speech begin (published at once, before the utterance ends)."""

    t_audio: float = 0.0


class SpeechEnded(Message, tag="speech_ended"):
    """The VAD's end-of-speech decision (also for a start it discarded as too short: then no utterance follows)."""

    t_audio: float = 0.0
    duration_s: float = 0.0


class StreamEnded(Message, tag="stream_ended"):
    """The VAD took in an audio stream's end (a played file's `end_of_stream` chunk) and decided every utterance
    in it: what it heard of that stream has been published. t_audio: the stream time of the end."""

    t_audio: float = 0.0


class UtteranceAudio(Message, tag="utterance_audio"):
    """A complete (or, with partial=True, growing) utterance, 16 kHz mono float32."""

    sample_rate: int = 16000
    pcm: bytes = b""
    t_start: float = 0.0  # stream time of the first sample (pre-roll included)
    t_end: float = 0.0  # stream time where the VAD ended speech
    partial: bool = False
    clipped: bool = False
    peak: float = 0.0
    rms: float = 0.0
    t_speech_end_mono: float = 0.0  # monotonic time the end of speech was detected


class Transcript(Message, tag="transcript"):
    """What the ASR heard. No transcript at all is published for non-speech."""

    text: str = ""
    partial: bool = False
    confidence: float = 0.0
    avg_logprob: float = 0.0
    no_speech_prob: float = 0.0
    compression_ratio: float = 0.0
    alternatives: list[str] = []
    # grammar sentences scored against the same audio, best first, and each one's margin: its mean token
    # log-probability minus the transcript's (>= 0: explains the sound at least as well as the transcript)
    rescored: list[str] = []
    rescored_margins: list[float] = []
    language: str = "en"
    asr_ms: float = 0.0
    audio_s: float = 0.0
    t_speech_end_mono: float = 0.0
    source: str = "asr"  # "asr" | "text"


class TurnVerdict(Message, tag="turn_verdict"):
    """What the words up to a pause mean for the end of the turn (answers the VAD's pause candidate)."""

    t_end: float = 0.0  # the pause candidate's end of speech (stream time): which pause this answers
    verdict: str = "unknown"  # complete (the turn may end) | open (the start of a command: hold) | unknown
    text: str = ""  # the words judged (the speculative transcript)
    wait_ms: float = 0.0  # silence the grammar asks for before this turn ends (0: the VAD's own setting)


class UtteranceDropped(Message, tag="utterance_dropped"):
    """The ASR heard no speech in an utterance (silence, noise, music): no transcript follows."""

    reason: str = ""
    no_speech_prob: float = 0.0
    audio_s: float = 0.0


class TextCommand(Message, tag="text_command"):
    """A typed command that skips the ASR (`vta run --text`)."""

    text: str = ""


# ---- understanding / dialog ---------------------------------------------

#: one step of a plan: its typed action (`Move(direction="left", distance_m=2.0)`; messages/actions.py)
PlanStep = Action


class ParseResult(Message, tag="parse_result"):
    """The understood command and the decision about it: the one parse of an utterance, in its dialog (a short
    answer merged into the pending question, a "yes" to a confirmation), and what the dialog does with it now.

    `action` and `say` were appended (older recordings lack them: "" means the dialog turn is not known).
    """

    text: str = ""
    outcome: str = "reject"  # act | confirm | clarify | reject
    intent: str = ""
    slots: dict[str, str | float | int | bool | None] = {}
    plan: list[PlanStep] = []
    confidence: float = 0.0
    reply: str = ""
    missing: list[str] = []
    parse_ms: float = 0.0
    t_speech_end_mono: float = 0.0
    ignored: str = ""  # why this utterance is not a command at all ("own voice"); "" otherwise
    action: str = ""  # the dialog turn: execute | ask | reject | stop | cancelled | timeout | none ("" unknown)
    say: str = ""  # what the robot says for this turn (a question, a confirmation, help)


class DialogPrompt(Message, tag="dialog_prompt"):
    """The recovery actor asks something and waits for a short answer."""

    kind: str = "clarify"  # clarify | confirm | notice | help
    text: str = ""
    expects: list[str] = []
    timeout_s: float = 8.0


class DialogTurn(Message, tag="dialog_turn"):
    """The recovery actor's decision for one utterance: what happens now."""

    action: str = "none"  # execute | ask | reject | stop | cancelled | timeout | none
    outcome: str = ""  # the parse outcome that led here
    intent: str = ""
    slots: dict[str, str | float | int | bool | None] = {}
    plan_id: str = ""
    plan: list[PlanStep] = []
    reply: str = ""
    text: str = ""


class SpokenReply(Message, tag="spoken_reply"):
    """Text the robot says."""

    text: str = ""


class ReplyAudio(Message, tag="reply_audio"):
    """The synthesized voice of a SpokenReply (float32 mono)."""

    text: str = ""
    sample_rate: int = 22050
    pcm: bytes = b""


class Plan(Message, tag="plan"):
    """An ordered list of actions for the controller to execute."""

    plan_id: str = ""
    steps: list[PlanStep] = []
    text: str = ""
    t_speech_end_mono: float = 0.0


class PlanResult(Message, tag="plan_result"):
    """The end of a plan: every step's result."""

    plan_id: str = ""
    # succeeded | failed | cancelled (a person's stop or a new command) | rejected | aborted (a fault ended it:
    # a watchdog, a controller restart; the step's reason says which)
    status: str = "succeeded"
    results: list[dict[str, str]] = []


# ---- actions -------------------------------------------------------------

class ActionGoal(Message, tag="action_goal", forbid_unknown_fields=True):
    """A skill for the humanoid: one typed plan step (navigate, move, turn, pick, place, give, ...).

    No field but its own: a stray `args` beside the step (a schema-1 goal) is refused, never dropped.
    """

    goal_id: str = ""
    plan_id: str = ""
    # the plan step this goal carries out (none given: an empty DomainStep, which every body refuses)
    step: Action = msgspec.field(default_factory=lambda: DomainStep(name=""))

    @property
    def action(self) -> str:
        """The step's action name."""
        return self.step.action


class ActionAccepted(Message, tag="action_accepted"):
    """A goal's acceptance, or its refusal with a reason."""

    goal_id: str = ""
    action: str = ""
    accepted: bool = True
    reason: str = ""


class ActionFeedback(Message, tag="action_feedback"):
    """Progress of a running goal."""

    goal_id: str = ""
    action: str = ""
    progress: float = 0.0
    text: str = ""


class ActionResult(Message, tag="action_result"):
    """The end of a goal."""

    goal_id: str = ""
    plan_id: str = ""
    action: str = ""
    status: str = "succeeded"  # succeeded | failed | cancelled | rejected
    reason: str = ""


class ActionCancel(Message, tag="action_cancel"):
    """Cancel a goal (empty goal_id: whatever runs), or pause/resume it."""

    goal_id: str = ""
    mode: str = "cancel"  # cancel | pause | resume


class ControlCommand(Message, tag="control_command"):
    """Pause/resume/cancel-all from the controller to the body."""

    command: str = "cancel"


class EStop(Message, tag="estop"):
    """Stop everything now. Handled before anything else, by every actor that moves.

    `source` is a claim: receivers take the publisher from the key (vta/<robot>/<actor>/estop).
    `lost` names the actors a watchdog lost (a dead-man stop), empty for any other stop.
    """

    reason: str = ""
    source: str = ""
    t_speech_end_mono: float = 0.0
    lost: list[str] = []


# ---- world ---------------------------------------------------------------

class Pose2D(msgspec.Struct, kw_only=True):
    """A planar pose in metres and degrees."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


class Place(msgspec.Struct, kw_only=True):
    """A named place the robot can go to."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    room: str = ""


class Furniture(msgspec.Struct, kw_only=True):
    """A piece of furniture: its centre, half sizes and top height."""

    x: float = 0.0
    y: float = 0.0
    room: str = ""
    half_x: float = 0.0
    half_y: float = 0.0
    top_z: float = 0.0


class WorldObject(msgspec.Struct, kw_only=True):
    """A movable object; `name` is "<color> <kind>" or the kind alone."""

    kind: str = ""
    color: str = ""
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    room: str = ""
    on: str = ""  # furniture it rests on, "user" or a person's name when handed over, "" if none
    held: bool = False
    visible: bool = False
    # physical properties, read from the MuJoCo model (appended: older messages decode with the defaults)
    mass: float = 0.0  # kg
    size: list[float] = []  # full extent along x, y, z in metres
    category: str = ""  # what kind of thing it is ("tableware", "drink", "fruit", ...)


class UserState(msgspec.Struct, kw_only=True):
    """The person the robot serves."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    room: str = ""


class Person(msgspec.Struct, kw_only=True):
    """Someone in the home besides the user: where they are, their posture and gesture, the gender word for them."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0  # degrees
    room: str = ""
    near: str = ""  # the furniture they are at ("" none close)
    posture: str = "standing"  # standing | sitting | lying
    gesture: str = ""  # "" | waving | raising left arm | raising right arm | pointing left | pointing right
    gender: str = ""  # female | male | ""
    holding: list[str] = []  # objects handed to them


class RobotState(Message, tag="robot_state"):
    """The humanoid's state, published at >= 30 Hz."""

    sim_time: float = 0.0
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0
    speed: float = 0.0
    held_object: str = ""
    room: str = ""
    activity: str = "idle"
    goal_id: str = ""
    paused: bool = False
    stopped: bool = False
    wall_contacts: int = 0
    distance_travelled: float = 0.0
    estops: int = 0  # e-stops the body has handled since it started: a stop's sender waits for it to grow


class WorldState(Message, tag="world_state"):
    """Everything nameable in the scene, published by the humanoid."""

    sim_time: float = 0.0
    places: dict[str, Place] = {}
    furniture: dict[str, Furniture] = {}
    objects: dict[str, WorldObject] = {}
    user: UserState = msgspec.field(default_factory=UserState)
    robot_pose: Pose2D = msgspec.field(default_factory=Pose2D)
    held_object: str = ""
    people: dict[str, Person] = {}  # by name (appended: older messages decode with no people)


class Geom(msgspec.Struct, kw_only=True):
    """One MuJoCo geom of the scene, for 3D views."""

    name: str = ""
    body: str = ""
    type: str = "box"  # box | sphere | capsule | cylinder | plane | ellipsoid | mesh
    size: list[float] = []
    rgba: list[float] = []
    group: int = 0


class SceneGeometry(Message, tag="scene_geometry"):
    """The scene's geoms (static description), published once and on request by the humanoid."""

    geoms: list[Geom] = []


class GeomPoses(Message, tag="geom_poses"):
    """Where every geom is now: positions (N x 3) and row-major rotation matrices (N x 9), flattened."""

    sim_time: float = 0.0
    names: list[str] = []
    pos: list[float] = []
    rot: list[float] = []
    planned_path: list[list[float]] = []


class Health(Message, tag="health"):
    """An actor's heartbeat with its counters."""

    actor: str = ""
    state: str = "running"
    received: int = 0
    published: int = 0
    decode_errors: int = 0
    handler_errors: int = 0
    dropped: int = 0
    pid: int = 0
    urgent_received: int = 0
    # a fresh id per start of the actor: a new one means the actor restarted (whatever its pid)
    incarnation: str = ""
    oversized: int = 0  # payloads refused for their size, sent or received (keys.py max_bytes)


ALL_MESSAGES = (
    AudioChunk, SpeechStarted, SpeechEnded, StreamEnded, UtteranceAudio, Transcript, TurnVerdict, UtteranceDropped,
    TextCommand, ParseResult, DialogTurn, DialogPrompt, SpokenReply, ReplyAudio, Plan, PlanResult,
    ActionGoal, ActionAccepted, ActionFeedback, ActionResult, ActionCancel, ControlCommand,
    EStop, RobotState, WorldState, SceneGeometry, GeomPoses, Health,
)
