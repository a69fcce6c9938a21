"""Hearing: audio I/O, VAD endpointing, fast biased ASR, stop spotting and the robot's voice.

Importing this package loads no model; each class loads its model when first used.
"""
from .asr import AsrResult, AsrSettings, Transcriber, build_prompt, repair_loops
from .audio import SAMPLE_RATE, AudioError, load_audio, pcm_from_bytes, to_mono_16k
from .endpointer import Endpointer, EndpointerSettings, VadEvent
from .microphone import Microphone, MicrophoneUnavailable, open_microphone
from .models import ModelNotFound, resolve_model
from .preprocess import ChunkInfo, Preprocessor, PreprocessSettings
from .stop import STOP_WORDS, StopSettings, StopSpotter, StopStream
from .tts import Speaker, TtsError
from .vad import SileroVAD

__all__ = [
    "SAMPLE_RATE", "AudioError", "load_audio", "pcm_from_bytes", "to_mono_16k",
    "Preprocessor", "PreprocessSettings", "ChunkInfo",
    "SileroVAD", "Endpointer", "EndpointerSettings", "VadEvent",
    "Transcriber", "AsrSettings", "AsrResult", "build_prompt", "repair_loops",
    "resolve_model", "ModelNotFound",
    "StopSpotter", "StopSettings", "StopStream", "STOP_WORDS",
    "Speaker", "TtsError",
    "open_microphone", "Microphone", "MicrophoneUnavailable",
]
