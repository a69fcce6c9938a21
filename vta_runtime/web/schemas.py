"""The HTTP contract: request and response bodies as msgspec Structs (the OpenAPI document is built from them).

Requests forbid unknown fields: a misspelled field is a 400 naming it, never silently ignored.
Field limits here are the first check; the handlers check what a type cannot say (base64, audio length).
"""
from __future__ import annotations

from typing import Annotated, Any, Literal

import msgspec

Scalar = str | float | int | bool | None
Text = Annotated[str, msgspec.Meta(max_length=100_000)]  # the real limit (ServeOptions.max_text_chars) says why
Base64 = Annotated[str, msgspec.Meta(max_length=16_000_000)]  # ~12 MB of audio; the audio length limit comes first


class Request(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """Base of every request body."""


# ---- asr ----------------------------------------------------------------------------------------------
class TranscribeRequest(Request):
    """Audio to text. audio_data: the bytes of a wav/flac/mp3/ogg file, base64."""

    audio_data: Base64
    language: str = "en"
    model: str | None = None
    format: str = "wav"
    timeout: Annotated[float, msgspec.Meta(gt=0, le=300)] = 30.0
    word_timestamps: bool = True


class WordTimestamp(msgspec.Struct):
    """One word and when it was said (seconds from the start of the audio)."""

    word: str
    start: float
    end: float


class TranscribeResponse(msgspec.Struct):
    """What was heard. transcription is "" when there was no speech (see no_speech)."""

    transcription: str
    confidence: float
    language: str
    processing_time: float  # seconds, decoding and transcription
    word_timestamps: list[WordTimestamp]
    audio_duration: float
    model: str
    no_speech: str = ""  # why nothing was heard ("" when speech was heard)


# ---- nlp ----------------------------------------------------------------------------------------------
class RequestContext(Request):
    """What the caller knows. Accepted for compatibility; the parse uses the robot's own world."""

    robot_state: dict[str, Any] | None = None
    environment: dict[str, Any] | None = None
    timestamp: float | str | None = None


class ExtractIntentRequest(Request):
    """One utterance to understand (nothing is executed)."""

    text: Text
    context: RequestContext | None = None
    robot_capabilities: list[Annotated[str, msgspec.Meta(max_length=64)]] = []


class Subtask(msgspec.Struct):
    """One step of a multi-step command."""

    action_type: str
    parameters: dict[str, Scalar]
    confidence: float


class Intent(msgspec.Struct):
    """The command understood: NAVIGATE, PICK, ... or COMPLEX_TASK with subtasks."""

    action_type: str
    parameters: dict[str, Scalar]
    confidence: float
    subtasks: list[Subtask] = []


class ExtractIntentResponse(msgspec.Struct):
    """The parse: the intent, the decision (act/confirm/clarify/reject) and what the robot would say."""

    intent: Intent
    outcome: str
    reply: str
    intent_name: str
    slots: dict[str, Scalar]
    plan: list[dict[str, Scalar]]
    processing_time: float  # seconds
    unsupported: list[str] = []  # action types not in robot_capabilities (when given)


# ---- vla / robot ----------------------------------------------------------------------------------------
class VoiceCommandRequest(Request):
    """A spoken command: heard as from the robot's microphone (VAD, ASR, parse, dialog) and executed."""

    audio_data: Base64
    format: str = "wav"
    language: str = "en"
    context: RequestContext | None = None
    timeout: Annotated[float, msgspec.Meta(gt=0, le=600)] = 60.0
    wait: bool = False  # answer when the command has finished, not when it was decided


class PlanStepIn(Request):
    """One step of a plan: an action the controller knows and its parameters."""

    action: Annotated[str, msgspec.Meta(min_length=1, max_length=32)]
    parameters: dict[Annotated[str, msgspec.Meta(max_length=32)], Scalar] = {}


class ExecuteRequest(Request):
    """A typed command (parsed and decided as if said) or a plan (straight to the controller's checks)."""

    command: Text | None = None
    plan: list[PlanStepIn] | None = None
    wait: bool = False
    timeout: Annotated[float, msgspec.Meta(gt=0, le=600)] = 60.0


class StopRequest(Request):
    """Why (optional; it is logged with the stop)."""

    reason: Annotated[str, msgspec.Meta(max_length=200)] = "stop (HTTP)"


class Execution(msgspec.Struct):
    """What became of one command. status: pending, executing, succeeded, failed, cancelled, rejected,
    asked (a question is open), refused (not understood or not allowed), stopped, ignored, no_speech."""

    execution_id: str
    status: str
    source: str
    text: str
    transcription: str
    intent: Intent | None
    outcome: str
    reply: str
    plan: list[dict[str, Scalar]]
    steps_total: int
    steps_done: int
    progress: float
    current_action: str
    results: list[dict[str, str]]
    latency_ms: dict[str, float]
    estimated_completion: str | None = None  # ISO 8601 wall time (real time; sooner in fast mode)
    estimated_duration_s: float | None = None


class CommandResponse(msgspec.Struct):
    """The answer to a command (voice or typed): what was heard and decided, and its execution."""

    status: str
    transcription: str
    intent: Intent | None
    execution_id: str
    estimated_completion: str | None
    reply: str
    outcome: str
    execution: Execution
    utterances: list[Execution] = []  # every utterance the audio held (the first is the one above)


class Pose(msgspec.Struct):
    x: float
    y: float
    yaw: float


class RobotStatus(msgspec.Struct):
    """Where the robot is and what it does."""

    connected: bool
    pose: Pose | None
    room: str
    held_object: str
    current_action: str
    speed: float
    stopped: bool
    paused: bool
    sim_time: float
    current_execution: str | None
    estops: int


class StopResponse(msgspec.Struct):
    """The stop was handled by the body: zero velocity commanded."""

    stopped: bool
    latency_ms: float
    status: RobotStatus


class HistoryResponse(msgspec.Struct):
    executions: list[Execution]


# ---- OpenAI-compatible ------------------------------------------------------------------------------------
class OpenAITranscription(msgspec.Struct):
    text: str


class OpenAIWord(msgspec.Struct):
    word: str
    start: float
    end: float


class OpenAISegment(msgspec.Struct):
    id: int
    seek: int
    start: float
    end: float
    text: str
    tokens: list[int]
    temperature: float
    avg_logprob: float
    compression_ratio: float
    no_speech_prob: float


class OpenAIVerboseTranscription(msgspec.Struct):
    task: Literal["transcribe"]
    language: str
    duration: float
    text: str
    segments: list[OpenAISegment]
    words: list[OpenAIWord] | None = None
