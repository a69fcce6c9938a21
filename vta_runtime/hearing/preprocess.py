"""Stream preprocessing: DC removal, bounded level normalization, clipping and bad-sample detection."""
from __future__ import annotations

import msgspec
import numpy as np

from .audio import AudioError, as_float32_pcm

__all__ = ["PreprocessSettings", "ChunkInfo", "Preprocessor"]


class PreprocessSettings(msgspec.Struct, kw_only=True, frozen=True):
    """Preprocessing settings.

    dc_remove: subtract a running estimate of the DC offset (cheap mics drift).
    normalize: slow automatic gain toward target_dbfs while the level is above gate_dbfs;
        never more than max_gain_db of boost or max_cut_db of cut, so background hiss is not pumped up.
    clip_level: |sample| at or above this counts as clipped; clip_fraction flags a chunk as clipped.
    Noise suppression is not offered: nothing measured here showed that it helps Whisper or Silero
    (both are trained on noisy audio), and spectral gating smears the onsets the endpointer needs.
    """

    dc_remove: bool = True
    dc_time_s: float = 0.5  # time constant of the DC estimate
    normalize: bool = True
    target_dbfs: float = -20.0
    gate_dbfs: float = -45.0  # chunks quieter than this do not move the gain (silence, hiss)
    max_gain_db: float = 18.0
    max_cut_db: float = 12.0
    gain_time_s: float = 1.0  # time constant of the gain: slow, so words keep their dynamics
    clip_level: float = 0.99
    clip_fraction: float = 0.001


class ChunkInfo(msgspec.Struct, kw_only=True):
    """What the preprocessor saw in one chunk (levels are of the input, before gain)."""

    peak: float = 0.0
    rms: float = 0.0
    clipped: bool = False
    clipped_samples: int = 0
    nonfinite_samples: int = 0
    gain_db: float = 0.0


class Preprocessor:
    """Stateful per-stream preprocessing at 16 kHz; process() takes chunks of any length."""

    def __init__(self, settings: PreprocessSettings | None = None, sample_rate: int = 16000):
        self.settings = settings or PreprocessSettings()
        self.sample_rate = sample_rate
        self.reset()

    def reset(self) -> None:
        """Start a new stream."""
        self._dc = 0.0
        self._gain_db = 0.0

    def process(self, chunk: np.ndarray) -> tuple[np.ndarray, ChunkInfo]:
        """Return (processed float32 chunk, ChunkInfo). Integer input is scaled; NaN/inf become 0."""
        a = np.asarray(chunk)
        if a.ndim != 1:
            raise AudioError(f"preprocessor takes mono 1-D chunks, got shape {a.shape}")
        nonfinite = int(a.size - np.isfinite(a).sum()) if a.dtype.kind == "f" else 0
        x = as_float32_pcm(a)
        s = self.settings
        info = ChunkInfo(nonfinite_samples=nonfinite)
        if x.size == 0:
            info.gain_db = self._gain_db
            return x, info
        info.peak = float(np.abs(x).max())
        info.rms = float(np.sqrt(np.mean(x * x, dtype=np.float64)))
        info.clipped_samples = int(np.count_nonzero(np.abs(x) >= s.clip_level))
        info.clipped = info.clipped_samples >= max(1, int(s.clip_fraction * x.size))
        dur = x.size / self.sample_rate
        if s.dc_remove:
            # Exponential average of chunk means: removes offset and drift, not speech (which has no DC).
            alpha = min(1.0, dur / s.dc_time_s)
            self._dc += alpha * (float(x.mean()) - self._dc)
            x = x - np.float32(self._dc)
        if s.normalize:
            level = 20 * np.log10(max(float(np.sqrt(np.mean(x * x, dtype=np.float64))), 1e-9))
            if level > s.gate_dbfs:
                want = float(np.clip(s.target_dbfs - level, -s.max_cut_db, s.max_gain_db))
                self._gain_db += min(1.0, dur / s.gain_time_s) * (want - self._gain_db)
            if self._gain_db != 0.0:
                x = np.clip(x * np.float32(10 ** (self._gain_db / 20)), -1.0, 1.0)
        info.gain_db = self._gain_db
        return x.astype(np.float32, copy=False), info
