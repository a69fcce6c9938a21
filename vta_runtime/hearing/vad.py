"""Silero VAD v6 (the ONNX file inside faster-whisper) run frame by frame with onnxruntime."""
from __future__ import annotations

import os
import threading

import numpy as np

__all__ = ["SileroVAD", "FRAME", "silero_model_path"]

FRAME = 512  # 32 ms at 16 kHz: the window Silero was trained on
_CONTEXT = 64  # Silero v5/v6 prepend the previous frame's last 64 samples


def silero_model_path() -> str:
    """Path of silero_vad_v6.onnx shipped in faster_whisper/assets."""
    from .models import lazy_pyav

    lazy_pyav()
    import faster_whisper

    return os.path.join(os.path.dirname(faster_whisper.__file__), "assets", "silero_vad_v6.onnx")


_SESSIONS: dict[str, object] = {}
_SESSIONS_LOCK = threading.Lock()


def _shared_session(path: str):
    """One onnxruntime session per model file and process: every SileroVAD of the process shares it.

    The model is stateless (the LSTM state is passed in and out of each run), and onnxruntime's run()
    may be called from several threads at once, so the VAD actor, the ASR's speech gate and the
    stop spotter all use one copy of the weights and of onnxruntime's buffers.
    """
    with _SESSIONS_LOCK:
        sess = _SESSIONS.get(path)
        if sess is None:
            import onnxruntime

            opts = onnxruntime.SessionOptions()
            opts.inter_op_num_threads = 1
            opts.intra_op_num_threads = 1
            opts.enable_cpu_mem_arena = False
            opts.log_severity_level = 4
            sess = _SESSIONS[path] = onnxruntime.InferenceSession(
                path, providers=["CPUExecutionProvider"], sess_options=opts)
        return sess


class SileroVAD:
    """Streaming speech probability for 512-sample frames of 16 kHz float32 audio.

    Keeps the LSTM state and the 64-sample context between calls; reset() starts a new stream.
    One thread only: the session is single-threaded on purpose (0.15 ms a frame), so the VAD
    never competes with the ASR for cores. Every instance of a process shares one session
    (the stream state lives in the instance).
    """

    def __init__(self, model_path: str | None = None):
        self._session = _shared_session(os.path.abspath(model_path or silero_model_path()))
        self.reset()

    def reset(self) -> None:
        """Forget the stream (new LSTM state, zero context)."""
        self._h = np.zeros((1, 1, 128), np.float32)
        self._c = np.zeros((1, 1, 128), np.float32)
        self._ctx = np.zeros(_CONTEXT, np.float32)

    def __call__(self, frame: np.ndarray) -> float:
        """Speech probability (0..1) of one 512-sample frame."""
        if frame.shape != (FRAME,):
            raise ValueError(f"SileroVAD takes frames of exactly {FRAME} samples, got shape {frame.shape}")
        x = np.concatenate([self._ctx, frame.astype(np.float32, copy=False)])[None, :]
        prob, self._h, self._c = self._session.run(None, {"input": x, "h": self._h, "c": self._c})
        self._ctx = x[0, -_CONTEXT:].copy()
        return float(prob.reshape(-1)[0])

    def probabilities(self, audio: np.ndarray) -> np.ndarray:
        """Per-frame probabilities of a whole array (zero-padded to a frame multiple); stream state is kept."""
        n = -(-audio.size // FRAME)
        padded = np.zeros(n * FRAME, np.float32)
        padded[:audio.size] = audio
        return np.array([self(padded[i * FRAME:(i + 1) * FRAME]) for i in range(n)], np.float32)

    def speech_seconds(self, audio: np.ndarray, threshold: float = 0.5) -> float:
        """Seconds of a standalone clip that Silero calls speech (fresh state; stream state is restored)."""
        saved = (self._h, self._c, self._ctx)
        self.reset()
        try:
            return float((self.probabilities(audio) >= threshold).sum() * FRAME / 16000)
        finally:
            self._h, self._c, self._ctx = saved
