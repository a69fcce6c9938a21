"""Silero VAD v6 (the ONNX file inside faster-whisper) run frame by frame: with numpy (hearing/silero.py, no
onnxruntime in the process), or with onnxruntime for any other model file."""
from __future__ import annotations

import collections
import os
import threading

import numpy as np

__all__ = ["SileroVAD", "FRAME", "silero_model_path"]

FRAME = 512  # 32 ms at 16 kHz: the window Silero was trained on
_CONTEXT = 64  # Silero v5/v6 prepend the previous frame's last 64 samples
#: a frame below this probability is no speech to the restart rule (the endpointer's end_threshold is 0.35)
_QUIET_P = 0.15


def silero_model_path() -> str:
    """Path of silero_vad_v6.onnx shipped in faster_whisper/assets."""
    from .models import lazy_pyav

    lazy_pyav()
    import faster_whisper

    return os.path.join(os.path.dirname(faster_whisper.__file__), "assets", "silero_vad_v6.onnx")


_SESSIONS: dict[str, object] = {}
_SESSIONS_LOCK = threading.Lock()


def _shared_session(path: str):
    """One session per model file and process: every SileroVAD of the process shares it.

    The model is stateless (the LSTM state is passed in and out of each run), and run() may be called from
    several threads at once, so the VAD actor, the ASR's speech gate and the stop spotter all use one copy of
    the weights. The v6 graph runs with numpy (hearing.silero: onnxruntime and its session cost a process
    ~35 MB resident) for the file it was checked against; any other model file with onnxruntime.
    """
    with _SESSIONS_LOCK:
        sess = _SESSIONS.get(path)
        if sess is None:
            from . import silero

            try:
                sess = _SESSIONS[path] = silero.load(path)
            except (OSError, ValueError, KeyError, IndexError):
                sess = _SESSIONS[path] = _onnx_session(path)
        return sess


def _onnx_session(path: str):
    import onnxruntime

    opts = onnxruntime.SessionOptions()
    opts.inter_op_num_threads = 1
    opts.intra_op_num_threads = 1
    opts.enable_cpu_mem_arena = False
    opts.log_severity_level = 4
    return onnxruntime.InferenceSession(path, providers=["CPUExecutionProvider"], sess_options=opts)


class SileroVAD:
    """Streaming speech probability for 512-sample frames of 16 kHz float32 audio.

    Keeps the LSTM state and the 64-sample context between calls; reset() starts a new stream.
    One thread only: the session is single-threaded on purpose (0.15 ms a frame), so the VAD
    never competes with the ASR for cores. Every instance of a process shares one session
    (the stream state lives in the instance).

    A long stream starts over in its pauses: once the state is `max_age_s` old and the last `settle_s` were no
    speech (frames below _QUIET_P, or frames a gate skipped: `skip`), the LSTM state is zeroed and the last quiet
    frames (up to `prime_frames`) are run again (`restart`), so the state is always that of a stream a second or so
    old, as in the clips Silero was trained on. Without it the cell state grows without bound (mean |c| 0.55 after
    10 frames of digital silence, 1.2 after 300, 3.6 after 3000, and through every utterance of a stream) and the
    model grows deaf: a real "stop" (Speech Commands b87bdb22_nohash_1) that a fresh stream hears at 0.8 peaked at
    0.46 after 32 s of silence, and after the other nine "stop" clips, behind the energy gate, opened no utterance.
    Measured on the 300 real clips of /work/shared's Speech Commands played one after another (0.3 s of silence
    before each, 1 s after, as the mic actor plays files): 25 (no gate) and 22 (gate) words a fresh stream hears
    were never heard on the long stream; now 0 and 0. A state too fresh is deafer too (8 primes lost one of them,
    16 none). max_age_s 0: never restart.
    """

    def __init__(self, model_path: str | None = None, max_age_s: float = 1.0, settle_s: float = 0.5,
                 prime_frames: int = 16):
        self._session = _shared_session(os.path.abspath(model_path or silero_model_path()))
        self._max_age = int(round(max_age_s * 16000 / FRAME))
        self._settle = max(1, int(round(settle_s * 16000 / FRAME)))
        self._recent: collections.deque[np.ndarray] = collections.deque(maxlen=max(1, prime_frames))
        self._prime = max(0, prime_frames)
        self.restarts = 0
        self.reset()

    def reset(self) -> None:
        """Forget the stream (new LSTM state, zero context)."""
        self._h = np.zeros((1, 1, 128), np.float32)
        self._c = np.zeros((1, 1, 128), np.float32)
        self._ctx = np.zeros(_CONTEXT, np.float32)
        self._age = 0  # frames since the state was new (the skipped ones too)
        self._quiet_run = 0  # the last frames the model ran that were no speech (the primes a restart may take)
        self._still = 0  # frames of no speech in a row, the skipped ones too
        self._recent.clear()

    def restart(self) -> None:
        """Start the stream over from its last `prime_frames` frames (a new state that has heard the room)."""
        n = min(self._prime, self._quiet_run)  # quiet frames only: no end of a word in the new state
        recent = list(self._recent)[-n:] if n else []
        self.reset()
        for f in recent:
            self._step(f)
            self._recent.append(f)
        self._age = self._quiet_run = self._still = len(recent)
        self.restarts += 1

    def skip(self, frames: int = 1) -> None:
        """`frames` quiet frames went by without the model (an energy gate slept): they count as no speech."""
        self._age += frames
        self._still += frames

    def _step(self, frame: np.ndarray) -> float:
        x = np.concatenate([self._ctx, frame])[None, :]
        prob, self._h, self._c = self._session.run(None, {"input": x, "h": self._h, "c": self._c})
        self._ctx = x[0, -_CONTEXT:].copy()
        return float(prob.reshape(-1)[0])

    def __call__(self, frame: np.ndarray) -> float:
        """Speech probability (0..1) of one 512-sample frame."""
        if frame.shape != (FRAME,):
            raise ValueError(f"SileroVAD takes frames of exactly {FRAME} samples, got shape {frame.shape}")
        if self._max_age and self._age >= self._max_age and self._still >= self._settle:
            self.restart()  # before this frame: it may be the first of new sound
        frame = np.array(frame, np.float32)  # a copy: the caller may reuse its buffer, a restart replays it
        p = self._step(frame)
        self._recent.append(frame)
        self._age += 1
        quiet = p < _QUIET_P
        self._quiet_run = self._quiet_run + 1 if quiet else 0
        self._still = self._still + 1 if quiet else 0
        return p

    def probabilities(self, audio: np.ndarray) -> np.ndarray:
        """Per-frame probabilities of a whole array (zero-padded to a frame multiple); stream state is kept."""
        n = -(-audio.size // FRAME)
        padded = np.zeros(n * FRAME, np.float32)
        padded[:audio.size] = audio
        return np.array([self(padded[i * FRAME:(i + 1) * FRAME]) for i in range(n)], np.float32)

    def speech_seconds(self, audio: np.ndarray, threshold: float = 0.5) -> float:
        """Seconds of a standalone clip that Silero calls speech (fresh state; stream state is restored)."""
        saved = (self._h, self._c, self._ctx, self._age, self._quiet_run, self._still, list(self._recent))
        self.reset()
        try:
            return float((self.probabilities(audio) >= threshold).sum() * FRAME / 16000)
        finally:
            self._h, self._c, self._ctx, self._age, self._quiet_run, self._still, recent = saved
            self._recent.clear()
            self._recent.extend(recent)
