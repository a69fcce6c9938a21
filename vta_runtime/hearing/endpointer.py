"""Endpointing on Silero probabilities: speech start at once, partials while speaking, the utterance at its end,
held open or ended sooner by what the words so far mean (a turn verdict on each pause)."""
from __future__ import annotations

import collections
import math

import msgspec
import numpy as np

from .audio import SAMPLE_RATE, AudioError, as_float32_pcm
from .vad import FRAME, SileroVAD

__all__ = ["EndpointerSettings", "VadEvent", "Endpointer"]

_FRAME_S = FRAME / SAMPLE_RATE


class EndpointerSettings(msgspec.Struct, kw_only=True, frozen=True):
    """Endpointer settings (times are rounded to whole 32 ms frames).

    start_threshold / end_threshold: Silero probability that opens / keeps an utterance
        (hysteresis: a dip below start but above end does not end speech).
    start_ms: speech this long above start_threshold opens an utterance ('start' is published then).
    min_speech_ms: utterances with less speech than this are dropped ('discard'): clicks, coughs.
    hangover_ms: silence after speech that ends the utterance. The latency floor of the whole
        pipeline; 250 ms keeps words like "stop ... now" together while meeting a 350 ms budget.
    pre_roll_ms: audio kept before the start so the first phoneme reaches the ASR.
    max_utterance_s: an utterance is ended (forced=True) at this length: bounded memory and latency.
    partial_interval_ms: a 'partial' event with the growing audio is emitted this often while speaking (none
        without new speech since the last one).
    pause_ms: after this much silence inside an open utterance a 'pause' event carries the audio up to
        then (0 = never). The ASR transcribes it speculatively while the hangover runs, so the final
        transcript is ready when the end is confirmed (its t_end equals the 'end' event's t_end when
        no speech came back). 32 ms, one silent frame: the verdict on the words comes 32 ms sooner than at 64 ms, and
        the decode it waits for has that much more time before the silence a whole command asks for (128 ms) is over
        (benchmarks/latency.py's recordings offline: pause p50 87 -> 55 ms after the true end, 35 pause decodes instead
        of 33, every final the last pause's; picovoice_dev 99.7% as at 64 ms).
    verdicts: wait at each pause for a turn verdict (`Endpointer.verdict`): whether the words so far are a
        whole command nothing can follow ('complete': the utterance ends after complete_ms of silence), a whole
        command that may go on ('continuable': after continue_ms), the start of one ('open': only after
        hold_ms) or none of these ('unknown': after hangover_ms, as without verdicts). A verdict
        not in by the end of the hangover pauses the endpointer ('wait' event; audio fed meanwhile is kept)
        until it comes or `give_up()` is called. Default False: no verdicts, the hangover alone decides.
    hold_ms: silence an open command may keep before its utterance ends anyway (default 1500: real
        speakers pause up to about a second before "... sugar", and never longer than this is waited).
    complete_ms: silence after which a complete command ends (default 96: at its verdict).
    continue_ms: silence after which a continuable command ends (default 250, the hangover).
    """

    start_threshold: float = 0.5
    end_threshold: float = 0.35
    start_ms: float = 64.0
    min_speech_ms: float = 150.0
    hangover_ms: float = 250.0
    pre_roll_ms: float = 320.0
    max_utterance_s: float = 15.0
    partial_interval_ms: float = 320.0
    pause_ms: float = 32.0
    verdicts: bool = False
    hold_ms: float = 1500.0
    complete_ms: float = 96.0
    continue_ms: float = 250.0

    def __post_init__(self):
        if not (0.0 < self.end_threshold <= self.start_threshold < 1.0):
            raise ValueError("need 0 < end_threshold <= start_threshold < 1")
        for name in ("start_ms", "min_speech_ms", "hangover_ms", "pre_roll_ms", "partial_interval_ms", "pause_ms",
                     "hold_ms", "complete_ms", "continue_ms"):
            if not (0.0 <= getattr(self, name) <= 60000.0) or math.isnan(getattr(self, name)):
                raise ValueError(f"{name} must be within 0..60000 ms")
        if not (0.5 <= self.max_utterance_s <= 120.0):
            raise ValueError("max_utterance_s must be within 0.5..120 s")


class VadEvent(msgspec.Struct, kw_only=True):
    """An endpointer decision.

    kind: 'start' (speech began; at once), 'partial' (growing utterance audio while speaking),
        'pause' (pause_ms of silence: the audio so far, a candidate for the final; t_end = end of speech),
        'wait' (verdicts on: the hangover is over and the pause's verdict is not in; nothing more is decided
        until `verdict()` or `give_up()`),
        'end' (the complete utterance), 'discard' (a start that proved too short to be speech:
        forget it; no 'end' follows).
    t_audio: stream time (s) the event refers to: speech start for 'start', the current time for
        'partial', the estimated true end of speech for 'end'/'discard'.
    t_detect: stream time (s) when the decision was made (t_audio + hangover for 'end').
    audio: 16 kHz float32, pre-roll included ('partial', 'end'); None for 'start'/'discard'.
    """

    kind: str
    t_audio: float
    t_detect: float
    t_start: float = 0.0  # stream time of audio[0]
    t_end: float = 0.0  # estimated end of speech
    audio: np.ndarray | None = None
    speech_s: float = 0.0
    clipped: bool = False
    forced: bool = False  # ended by max_utterance_s
    peak: float = 0.0
    rms: float = 0.0


def _frames(ms: float) -> int:
    return int(round(ms / 1000.0 / _FRAME_S))


class Endpointer:
    """Feed 16 kHz mono audio in chunks of any size; get VadEvents back."""

    def __init__(self, settings: EndpointerSettings | None = None, vad: SileroVAD | None = None):
        self.settings = s = settings or EndpointerSettings()
        self.vad = vad or SileroVAD()
        self._start_n = max(1, _frames(s.start_ms))
        self._hang_n = max(1, _frames(s.hangover_ms))
        self._pre_n = _frames(s.pre_roll_ms)
        self._max_n = max(self._start_n + 1, int(s.max_utterance_s / _FRAME_S))
        self._partial_n = max(1, _frames(s.partial_interval_ms))
        self._min_n = _frames(s.min_speech_ms)
        self._pause_n = _frames(s.pause_ms) if s.pause_ms > 0 else 0
        self._hold_n = max(self._hang_n, _frames(s.hold_ms))
        self._complete_n = max(1, min(self._hang_n, _frames(s.complete_ms)))
        self._continue_n = max(1, _frames(s.continue_ms))
        #: wait for verdicts (settings.verdicts); a caller turns it off while nobody answers
        self.expect_verdicts = s.verdicts
        #: keep every frame's speech probability in `probabilities` (an evaluation asks where speech was)
        self.keep_probabilities = False
        self.reset()

    def reset(self) -> None:
        """Start a new stream (stream time back to 0)."""
        self.vad.reset()
        self._pending = np.zeros(0, np.float32)
        self._frame_i = 0  # index of the next frame
        self._ring: collections.deque[np.ndarray] = collections.deque(maxlen=self._pre_n + self._start_n)
        self._above = 0
        self._utt: list[np.ndarray] | None = None
        self._clip_hint = False
        self.last_prob = 0.0
        self._awaiting: float | None = None  # t_end of the pause whose verdict is awaited
        self._verdict: str | None = None  # the verdict on the current pause
        self._wait_n: int | None = None  # the silence (frames) it asks for, when not the setting's
        self._blocked = False
        self.verdicts_applied = 0
        self.probabilities: list[float] = []

    @property
    def in_speech(self) -> bool:
        """True while an utterance is open."""
        return self._utt is not None

    @property
    def t_stream(self) -> float:
        """Stream time (s) of the audio consumed so far (whole frames)."""
        return self._frame_i * _FRAME_S

    @property
    def waiting(self) -> bool:
        """True while the endpointer waits for a verdict (verdicts on): audio fed meanwhile is kept, not decided."""
        return self._blocked

    @property
    def awaited(self) -> float | None:
        """t_end of the pause whose verdict is awaited (None: none)."""
        return self._awaiting

    def verdict(self, t_end: float, kind: str | None, wait_ms: float | None = None) -> list[VadEvent]:
        """The meaning of the words up to the pause that ended speech at t_end: 'complete', 'continuable', 'open'
        or 'unknown' (None: none will come); wait_ms: the silence this verdict asks for instead of the setting for its
        kind (the grammar's own, e.g. a Rhino context's endpoint duration). A verdict on an older pause (speech
        came back since) is ignored. Returns the events it decides at once (the 'end' of a complete command, then
        whatever kept audio decides)."""
        if self._utt is None or self._awaiting is None or abs(t_end - self._awaiting) > 1e-6:
            return []
        self._verdict = kind if kind in ("complete", "continuable", "open") else "unknown"
        self._wait_n = max(1, _frames(wait_ms)) if wait_ms and 0 < wait_ms <= 5000 else None
        self._awaiting = None
        self.verdicts_applied += 1
        events: list[VadEvent] = []
        if self._frame_i - 1 - self._speech_last >= self._silence_needed():
            events.append(self._close(forced=False))
        self._blocked = False
        return events + self.feed(np.zeros(0, np.float32))

    def give_up(self) -> list[VadEvent]:
        """Stop waiting for the awaited verdict: the hangover decides this pause (see `verdict`)."""
        return self.verdict(self._awaiting, None) if self._awaiting is not None else []

    def _silence_needed(self) -> int:
        if self._verdict is not None and self._wait_n is not None:
            return self._wait_n
        return {"open": self._hold_n, "complete": self._complete_n, "continuable": self._continue_n}.get(
            self._verdict or "", self._hang_n)

    def feed(self, samples: np.ndarray, clipped: bool = False) -> list[VadEvent]:
        """Consume samples (any length; int or float, NaN/inf -> 0). clipped: the source saw clipping."""
        a = np.asarray(samples)
        if a.ndim != 1:
            raise AudioError(f"endpointer takes mono 1-D audio, got shape {a.shape}")
        x = as_float32_pcm(a)
        self._clip_hint |= bool(clipped)
        buf = np.concatenate([self._pending, x]) if self._pending.size else x
        n = buf.size // FRAME
        events: list[VadEvent] = []
        i = 0
        while i < n and not self._blocked:
            events.extend(self._step(buf[i * FRAME:(i + 1) * FRAME]))
            i += 1
        self._pending = buf[i * FRAME:].copy()  # a verdict awaited: the rest waits with the part frame
        return events

    def flush(self) -> list[VadEvent]:
        """End of stream: pad the last partial frame with silence and close an open utterance."""
        events: list[VadEvent] = []
        expect, self.expect_verdicts = self.expect_verdicts, False  # nothing more will come to judge
        try:
            events += self.give_up()  # (decides the audio kept meanwhile too)
            if self._pending.size:
                events += self.feed(np.zeros(FRAME - self._pending.size, np.float32))
            events += self.give_up()
        finally:
            self.expect_verdicts = expect
        if self._utt is not None:
            events.append(self._close(forced=False))
        return events

    # -- internals -----------------------------------------------------------

    def _step(self, frame: np.ndarray) -> list[VadEvent]:
        s = self.settings
        p = self.last_prob = self.vad(frame)
        if self.keep_probabilities:
            self.probabilities.append(p)
        i = self._frame_i
        self._frame_i += 1
        t_now = self._frame_i * _FRAME_S
        if self._utt is None:
            self._ring.append(frame)
            self._above = self._above + 1 if p >= s.start_threshold else 0
            if self._above < self._start_n:
                return []
            self._utt = list(self._ring)
            self._ring.clear()
            self._utt_first = i + 1 - len(self._utt)  # frame index of audio[0]
            self._speech_first = i + 1 - self._start_n
            self._speech_last = i  # last frame at or above end_threshold
            self._speech_frames = self._start_n
            self._since_partial = 0
            self._partial_speech_last = -1
            self._clip_hint = False
            return [VadEvent(kind="start", t_audio=self._speech_first * _FRAME_S, t_detect=t_now,
                             t_start=self._utt_first * _FRAME_S)]
        self._utt.append(frame)
        if p >= s.end_threshold:
            self._speech_last = i
            self._speech_frames += 1
            self._verdict = self._awaiting = None  # speech came back: the next pause is judged anew
        events: list[VadEvent] = []
        silence = i - self._speech_last
        if self._awaiting is not None and silence >= self._hang_n and self._verdict is None:
            self._blocked = True  # decide nothing before the verdict (or give_up)
            events.append(VadEvent(kind="wait", t_audio=t_now, t_detect=t_now, t_start=self._utt_first * _FRAME_S,
                                   t_end=self._awaiting))
        elif silence >= self._silence_needed():
            events.append(self._close(forced=False))
        elif len(self._utt) >= self._max_n:
            events.append(self._close(forced=True))
        elif self._pause_n and i - self._speech_last == self._pause_n and self._pause_n < self._hang_n \
                and self._speech_frames >= self._min_n:
            if self.expect_verdicts:
                self._awaiting, self._verdict = (self._speech_last + 1) * _FRAME_S, None
            events.append(VadEvent(kind="pause", t_audio=t_now, t_detect=t_now, t_start=self._utt_first * _FRAME_S,
                                   t_end=(self._speech_last + 1) * _FRAME_S, audio=np.concatenate(self._utt),
                                   speech_s=self._speech_frames * _FRAME_S))
        else:
            self._since_partial += 1
            # only with speech since the last one: a partial of added silence tells nothing (so a partial after a
            # pause means speech came back)
            if self._since_partial >= self._partial_n and self._speech_frames >= self._min_n and \
                    self._speech_last > self._partial_speech_last:
                self._partial_speech_last = self._speech_last
                self._since_partial = 0
                audio = np.concatenate(self._utt)
                events.append(VadEvent(kind="partial", t_audio=t_now, t_detect=t_now,
                                       t_start=self._utt_first * _FRAME_S, t_end=t_now, audio=audio,
                                       speech_s=self._speech_frames * _FRAME_S))
        return events

    def _close(self, forced: bool) -> VadEvent:
        utt, self._utt = self._utt, None
        self._above = 0
        self._awaiting = self._verdict = None
        self._blocked = False
        t_now = self._frame_i * _FRAME_S
        t_end = t_now if forced else (self._speech_last + 1) * _FRAME_S
        speech_s = self._speech_frames * _FRAME_S
        if self._speech_frames < self._min_n:
            return VadEvent(kind="discard", t_audio=t_end, t_detect=t_now,
                            t_start=self._utt_first * _FRAME_S, t_end=t_end, speech_s=speech_s)
        audio = np.concatenate(utt)
        peak = float(np.abs(audio).max())
        clipped = self._clip_hint or int(np.count_nonzero(np.abs(audio) >= 0.99)) >= max(1, audio.size // 1000)
        return VadEvent(kind="end", t_audio=t_end, t_detect=t_now, t_start=self._utt_first * _FRAME_S,
                        t_end=t_end, audio=audio, speech_s=speech_s, clipped=clipped, forced=forced,
                        peak=peak, rms=float(np.sqrt(np.mean(audio * audio, dtype=np.float64))))
