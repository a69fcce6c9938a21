"""Stop fast path: spot "stop", "halt", "freeze", "emergency stop" in text and in the last second of audio."""
from __future__ import annotations

import re
import threading

import msgspec
import numpy as np

from .asr import AsrResult, AsrSettings, Transcriber
from .audio import SAMPLE_RATE, as_float32_pcm

__all__ = ["StopSettings", "StopSpotter", "STOP_WORDS"]

STOP_WORDS = ("stop", "halt", "freeze", "emergency stop")
# Policy: a stop word right after a negation ("don't stop", "do not stop", "never stop") is not a
# stop, since the person asked for the opposite; any other occurrence is, wherever it is in the
# sentence ("go to the kitchen... stop"). Safety wins ties: "stop, don't stop" still stops.
_NEGATIONS = {"don't", "dont", "not", "never", "nor", "without"}
_WORD = re.compile(r"[a-z']+")


class StopSettings(msgspec.Struct, kw_only=True, frozen=True):
    """Stop-spotter settings.

    words: the stop vocabulary (single words, or two-word phrases such as "emergency stop").
    tail_s: check_audio looks at this much of the end of the audio.
    min_confidence: an audio check needs at least this ASR confidence to count.
    prompt: bias prompt of the light audio check. A short command list measured best on the real
        Speech Commands subset: 5/8 "stop" clips spotted and 0/61 false stops on other words and the
        demo commands (no prompt: 3/8 and 0/61; a prompt of just "Stop.": 4/8 and 0/61).
    """

    words: tuple[str, ...] = STOP_WORDS
    tail_s: float = 1.5
    min_confidence: float = 0.2
    prompt: str = "Stop. Go. Turn left. Turn right. Yes. No. Go to the kitchen."
    max_new_tokens: int = 8


class StopSpotter:
    """Detect stop commands. Give it a Transcriber to share one (and its lock), or None to own one.

    Owning one is what we recommend: the main ASR may be busy for hundreds of ms with a long
    utterance, and the spotter's own Transcriber answers while it is. `asr` are the settings of that
    Transcriber (default tiny.en, 1 thread); with the main ASR's model and thread count it shares the
    main ASR's weights in memory (a second CTranslate2 worker, see hearing.asr.MODEL_WORKERS) yet
    decodes on its own.
    """

    def __init__(self, transcriber: Transcriber | None = None, settings: StopSettings | None = None,
                 asr: AsrSettings | None = None):
        self.settings = s = settings or StopSettings()
        self._own = transcriber is None
        self.transcriber = transcriber or Transcriber(asr or AsrSettings(cpu_threads=1))
        singles = {w for w in s.words if " " not in w}
        self._singles = singles
        self._phrases = [tuple(w.split()) for w in s.words if " " in w]
        self._lock = threading.Lock()
        self.last: AsrResult | None = None

    def load(self) -> "StopSpotter":
        """Load the model now (else on the first check_audio)."""
        self.transcriber.load()
        if self._own:
            self.transcriber.set_bias(prompt=self.settings.prompt)
        return self

    def find(self, text: str) -> str | None:
        """The stop word/phrase found in text, or None (word-boundary aware, negations excluded)."""
        if not isinstance(text, str):
            return None
        words = _WORD.findall(text.lower().replace("\u2019", "'"))
        for i, w in enumerate(words):
            for ph in self._phrases:
                if tuple(words[i:i + len(ph)]) == ph:
                    return " ".join(ph)
            if w in self._singles:
                prev = words[i - 1] if i else ""
                prev2 = " ".join(words[max(0, i - 2):i])
                if prev in _NEGATIONS or prev2 == "do not":
                    continue
                return w
        return None

    def check_text(self, text: str) -> bool:
        """True if text (a partial or final transcript) contains a stop command."""
        return self.find(text) is not None

    def check_audio(self, pcm_tail: np.ndarray) -> bool:
        """Light ASR on the last tail_s of audio (a few tens of ms on one core); True if it says stop."""
        x = as_float32_pcm(np.asarray(pcm_tail))
        if x.ndim != 1 or x.size < int(0.2 * SAMPLE_RATE):
            return False
        x = x[-int(self.settings.tail_s * SAMPLE_RATE):]
        with self._lock:
            if self._own and not self.transcriber.loaded:
                self.load()
            res = self.transcriber.transcribe(x, partial=True, use_prompt=not self._own or bool(self.settings.prompt),
                                              max_new_tokens=self.settings.max_new_tokens)
            self.last = res
        return res.is_speech and res.confidence >= self.settings.min_confidence and self.check_text(res.text)
