"""A cheap energy gate in front of the VAD: while the room is quiet, Silero does not run at all."""
from __future__ import annotations

import collections
import math

import msgspec
import numpy as np

__all__ = ["GateSettings", "QuietDetector", "GatedVAD", "QuietBatcher", "frame_dbfs"]


def frame_dbfs(x: np.ndarray) -> float:
    """RMS level of a frame in dBFS (-inf for digital silence)."""
    if x.size == 0:
        return -math.inf
    ms = float(np.dot(x, x)) / x.size
    return 10.0 * math.log10(ms) if ms > 0.0 else -math.inf


class GateSettings(msgspec.Struct, kw_only=True, frozen=True):
    """Energy gate settings.

    A frame is quiet when its RMS is below `threshold_dbfs`, or below the room's noise floor plus
    `floor_margin_db`, whichever is higher, but never above `ceiling_dbfs`: in a room louder than
    that (music, a fan close by) the model always runs, as without a gate.
    threshold_dbfs: quiet whatever the room (default -60 dBFS).
    floor_margin_db: quiet within this much of the noise floor (default 6 dB; the floor follows the
        quietest frames at once and rises by at most `floor_rise_db_s`).
    ceiling_dbfs: never quiet at or above this (default -45 dBFS).
    hold_frames: the gate closes only after this many quiet frames in a row (default 16: 0.5 s,
        longer than the endpointer's hangover, so an utterance has ended before the VAD sleeps).
    warmup_frames: when the gate opens, the VAD first sees the last quiet frames, up to this many
        (default 8), so its LSTM state and context are those of a running stream.
    """

    threshold_dbfs: float = -60.0
    floor_margin_db: float = 6.0
    floor_rise_db_s: float = 1.0
    ceiling_dbfs: float = -45.0
    hold_frames: int = 16
    warmup_frames: int = 8

    def __post_init__(self):
        if not (-120.0 <= self.threshold_dbfs <= self.ceiling_dbfs <= 0.0):
            raise ValueError("need -120 <= threshold_dbfs <= ceiling_dbfs <= 0")
        if not (0.0 <= self.floor_margin_db <= 40.0) or not (0.0 <= self.floor_rise_db_s <= 60.0):
            raise ValueError("floor_margin_db must be 0..40 and floor_rise_db_s 0..60")
        if not (1 <= self.hold_frames <= 1000) or not (0 <= self.warmup_frames <= 32):
            raise ValueError("hold_frames must be 1..1000 and warmup_frames 0..32")


class QuietDetector:
    """Says whether a frame is quiet (`GateSettings`), following the room's noise floor."""

    def __init__(self, settings: GateSettings | None = None, frame_s: float = 0.032):
        self.settings = settings or GateSettings()
        self._rise = self.settings.floor_rise_db_s * frame_s
        self.reset()

    def reset(self) -> None:
        self.floor_dbfs = math.inf  # unknown: the first frame sets it

    def __call__(self, frame: np.ndarray) -> bool:
        s = self.settings
        db = frame_dbfs(frame)
        # the floor follows quieter frames at once and louder ones slowly (speech barely moves it)
        self.floor_dbfs = max(db, -120.0) if db < self.floor_dbfs else min(self.floor_dbfs + self._rise, db)
        return db < min(max(s.threshold_dbfs, self.floor_dbfs + s.floor_margin_db), s.ceiling_dbfs)


class GatedVAD:
    """The VAD's call interface (frame -> speech probability), with the model asleep in quiet rooms.

    While closed, a frame's probability is 0.0 without running the model (a quiet frame starts no
    speech); the first frame that is not quiet opens the gate, and the model is first fed the last
    `warmup_frames` quiet frames, then that frame, whose probability is returned. The gate closes
    after `hold_frames` quiet frames in a row. Measured on 360 real recordings (300 Speech Commands
    clips, 60 picovoice orders, 1 s of room hiss around each, at -66 and at -54 dBFS) through the
    endpointer: the same utterances as without the gate (tests/hearing/test_gate.py); 5 (at -66) and
    9 (at -54 dBFS) of the 360 start or end more than a frame apart, most of them later with the gate
    where Silero, after a second of hiss, had opened on the hiss before the word (the pre-roll still
    hands the word's first phoneme to the ASR).
    """

    def __init__(self, vad, settings: GateSettings | None = None):
        self.vad = vad
        self.settings = s = settings or GateSettings()
        self.quiet = QuietDetector(s)
        self._recent: collections.deque[np.ndarray] = collections.deque(maxlen=max(1, s.warmup_frames))
        self.frames = 0
        self.model_frames = 0
        self._skip = getattr(vad, "skip", None)
        self.reset()

    def reset(self) -> None:
        """A new stream: the model's state too; the gate starts open (nothing is known of the room)."""
        self.vad.reset()
        self.quiet.reset()
        self._recent.clear()
        self._quiet_run = 0
        self.open = True

    def __call__(self, frame: np.ndarray) -> float:
        s = self.settings
        self.frames += 1
        quiet = self.quiet(frame)
        if not self.open:
            if quiet:
                self._recent.append(frame)
                if self._skip is not None:
                    self._skip(1)  # the model's stream ages through the quiet too (SileroVAD's restart)
                return 0.0
            self.open = True
            for f in (self._recent if s.warmup_frames else ()):
                self.vad(f)
                self.model_frames += 1
            self._recent.clear()
        self._quiet_run = self._quiet_run + 1 if quiet else 0
        self.model_frames += 1
        p = self.vad(frame)
        self._recent.append(frame)
        if self._quiet_run >= s.hold_frames:
            self.open = False
        return p

    def __getattr__(self, name):  # speech_seconds, probabilities, ...: the model's own
        return getattr(self.vad, name)


class QuietBatcher:
    """Groups a source's chunks: one by one while there is sound, `batch` at a time in long quiet.

    A source pushes each chunk and publishes what comes back. After `hold` quiet chunks in a row
    (default 16, 0.5 s: every utterance has ended), quiet chunks are held and sent `batch` at a time
    (default 4: 128 ms), so a listening robot in a quiet room handles a quarter of the messages; the
    first chunk with sound sends what was held and itself at once, so nothing with sound in it,
    and nothing within 0.5 s after it, waits.
    """

    def __init__(self, batch: int = 4, hold: int = 16, settings: GateSettings | None = None):
        self.batch = max(1, int(batch))
        self.hold = max(0, int(hold))
        self.quiet = QuietDetector(settings)
        self._run = 0
        self._held: list[np.ndarray] = []

    def push(self, chunk: np.ndarray) -> list[np.ndarray]:
        """The chunks to send now (concatenated where held together), oldest first."""
        quiet = self.quiet(chunk)
        self._run = self._run + 1 if quiet else 0
        if quiet and self._run > self.hold and self.batch > 1:
            self._held.append(chunk)
            return self.flush() if len(self._held) >= self.batch else []
        return self.flush() + [chunk]

    def flush(self) -> list[np.ndarray]:
        """What is held, as one chunk (or nothing)."""
        held, self._held = self._held, []
        return [np.concatenate(held)] if held else []
