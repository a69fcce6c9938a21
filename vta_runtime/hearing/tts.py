"""The robot's voice: espeak-ng (from the espeakng-loader wheel) through ctypes."""
from __future__ import annotations

import ctypes
import threading

import numpy as np

__all__ = ["Speaker", "TtsError"]

_AUDIO_OUTPUT_SYNCHRONOUS = 2
_espeakCHARS_UTF8 = 1
_espeakRATE, _espeakPITCH = 1, 3
_SYNTH_CB = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.c_void_p)

# espeak-ng keeps one global engine per process: every call goes through this lock.
_LOCK = threading.Lock()
_ENGINE: dict = {}


class TtsError(RuntimeError):
    """espeak-ng could not be loaded or refused the text/voice."""

    user_error = True  # the user can fix it from the message: `vta` prints it without a traceback


def _engine():
    """Load and initialize libespeak-ng once (lazily: no work at import time)."""
    if _ENGINE:
        return _ENGINE
    try:
        import espeakng_loader
    except ImportError as e:
        raise TtsError("text-to-speech needs the package 'espeakng-loader'") from e
    lib = ctypes.cdll.LoadLibrary(str(espeakng_loader.get_library_path()))
    lib.espeak_Initialize.restype = ctypes.c_int
    lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
    rate = lib.espeak_Initialize(_AUDIO_OUTPUT_SYNCHRONOUS, 0, str(espeakng_loader.get_data_path()).encode(), 0)
    if rate <= 0:
        raise TtsError(f"espeak_Initialize failed ({rate})")
    chunks: list[np.ndarray] = []

    def on_audio(wav, n, _events):
        if n > 0:
            chunks.append(np.ctypeslib.as_array(wav, shape=(n,)).copy())
        return 0  # 0 = continue synthesis

    cb = _SYNTH_CB(on_audio)
    lib.espeak_SetSynthCallback(cb)
    lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
    lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
    lib.espeak_Synth.argtypes = [ctypes.c_char_p, ctypes.c_size_t, ctypes.c_uint, ctypes.c_int,
                                 ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p]
    _ENGINE.update(lib=lib, rate=rate, chunks=chunks, cb=cb)  # keep cb alive: ctypes would free it
    return _ENGINE


class Speaker:
    """Synthesize text to float32 PCM with espeak-ng. Thread-safe.

    voice: an espeak-ng voice name, optionally with a variant ("en-us", "en-gb", "en-us+f3").
    rate: words per minute (80..450). pitch: 0..99.
    """

    def __init__(self, voice: str = "en-us", rate: int = 170, pitch: int = 50):
        if not (80 <= int(rate) <= 450):
            raise ValueError(f"rate must be 80..450 words per minute, got {rate}")
        if not (0 <= int(pitch) <= 99):
            raise ValueError(f"pitch must be 0..99, got {pitch}")
        self.voice, self.rate, self.pitch = voice, int(rate), int(pitch)

    @property
    def sample_rate(self) -> int:
        """espeak-ng's output rate (22050 Hz)."""
        return _engine()["rate"]

    def synthesize(self, text: str) -> tuple[np.ndarray, int]:
        """Return (pcm float32 mono in [-1, 1], sample_rate). Empty text gives an empty array."""
        if not isinstance(text, str):
            raise TypeError(f"text must be a str, got {type(text).__name__}")
        with _LOCK:
            eng = _engine()
            lib = eng["lib"]
            if lib.espeak_SetVoiceByName(self.voice.encode()) != 0:
                raise TtsError(f"espeak-ng has no voice {self.voice!r}")
            lib.espeak_SetParameter(_espeakRATE, self.rate, 0)
            lib.espeak_SetParameter(_espeakPITCH, self.pitch, 0)
            eng["chunks"].clear()
            if text.strip():
                data = text.encode("utf-8")
                err = lib.espeak_Synth(data, len(data) + 1, 0, 0, 0, _espeakCHARS_UTF8, None, None)
                if err != 0:
                    raise TtsError(f"espeak_Synth failed ({err}) for {text[:40]!r}")
            pcm = np.concatenate(eng["chunks"]) if eng["chunks"] else np.zeros(0, np.int16)
            eng["chunks"].clear()
        return (pcm.astype(np.float32) / 32768.0), eng["rate"]
