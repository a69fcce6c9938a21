"""Stop fast path: spot "stop", "halt", "freeze", "emergency stop" in text and in the last second of audio."""
from __future__ import annotations

import collections
import math
import os
import re
import threading

import msgspec
import numpy as np

from .asr import AsrResult, AsrSettings, Transcriber
from .audio import SAMPLE_RATE, as_float32_pcm

__all__ = ["StopSettings", "StopSpotter", "StopStream", "STOP_WORDS"]

STOP_WORDS = ("stop", "halt", "freeze", "emergency stop")
# Policy: a stop word right after a negation ("don't stop", "do not stop", "never stop") is not a
# stop, since the person asked for the opposite; any other occurrence is, wherever it is in the
# sentence ("go to the kitchen... stop"). Safety wins ties: "stop, don't stop" still stops.
_NEGATIONS = {"don't", "dont", "not", "never", "nor", "without"}
_WORD = re.compile(r"[a-z']+")
#: audio checks at a time in a process, whichever robots' spotters run them (several robots in one process:
#: benchmarks/load.py --actors): one, on one thread (StopSpotter's default Transcriber): the stop path's budget is
#: one core at its raised priority, the other stays to everything else (with two at once, the text robots' process
#: beside 3 full robots had a watchdog lose its peers and stop a robot at load 15: starved, likely)
_CHECKS = threading.BoundedSemaphore(1)
#: the nice value of the stop path's threads (the spotter's checks and the model workers they run on): above
#: every decode of the main ASR and anything else of normal priority, so that a check does not wait for a core while
#: finals decode (`prioritize_this_thread`). Raising a priority needs CAP_SYS_NICE (root): without it the threads
#: keep the normal priority and only their own model and budget.
STOP_NICE = -10


#: the spotter's own Transcriber: tiny.en on one thread a check, and no Silero pass over each tail (its 47 frames
#: of 32 ms each took the GIL 47 times: under a busy event loop each wait cost up to a switch interval, and a check
#: took 100-1100 ms with three robots in one process). The StopStream only opens on the VAD's speech start and
#: lets the first check wait for `min_s` of it, the part of the gate that mattered (too little speech to hear).
SPOTTER_ASR = AsrSettings(cpu_threads=1, vad_gate_s=0.0)


def prioritize_this_thread() -> bool:
    """Give the calling thread (and every thread it starts from now on) the stop path's priority; False if not
    permitted (then nothing changes)."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), STOP_NICE)
        return True
    except (OSError, AttributeError):
        return False


class StopSettings(msgspec.Struct, kw_only=True, frozen=True):
    """Stop-spotter settings.

    words: the stop vocabulary (single words, or two-word phrases such as "emergency stop").
    tail_s: check_audio looks at this much of the end of the audio.
    min_confidence: an audio check needs at least this ASR confidence to count. 0.45: checked every
        64 ms on the growing utterance (StopStream), the first 100 ms of a word are often heard as
        "Stop." at 0.35-0.41 ("dog", "down", "five", "on", "up"); real stops scored 0.47-0.84.
    last_words: an audio check counts only when the stop word is among the last this many words it
        heard (a stop older than that was checked when it was the newest; "Stop the lots of all men"
        was a misheard "lots of almond"). Transcripts keep the any-occurrence rule (`find`).
        Measured with both rules on the growing utterance (offline, a check per 64 ms of new audio):
        13/14 stops caught (9/10 real Speech Commands "stop" clips, 4/4 synthesized, two of them at the
        end of a sentence), 0/352 false stops (290 other real words, 22 synthesized commands, 40 real
        picovoice orders); with 0.2 and any word: 14/352 false stops. Again on 2026-12-16 (this own 1-thread model,
        no Silero pass, StopStream.min_s, every due check): real stops 9/10 (563aa4e6_nohash_2 heard "Start" on
        most looks), synthesized 8/8, false stops 2/347 (the 290 other real words, 2 noise clips, 31 picovoice
        orders, 24 synthesized commands): "seven" of speaker 51055bda heard "Stop him.", one order "Can I get a
        stop?"; the settings before (2 threads, a Silero pass) stop on the same two.
    rival_min_p / rival_ratio: the whole utterance heard as one word (`check_audio(whole=True)`: the VAD's end came,
        and the check's audio holds all of the utterance) that is no stop word, heard at least min_confidence, is
        scored against each single stop word forced in its place (`Transcriber.transcribe(rivals=...)`): a stop word
        at least rival_min_p likely and at least rival_ratio as likely as the word heard counts as heard (safety wins
        the tie). tiny.en hears some speakers' "stop" as "Start" at every look (Speech Commands 563aa4e6_nohash_2:
        P(Stop) 0.196 against P(Start) 0.214 in its place: caught; 1eddce1d_nohash_3: 0.199 against 0.469, ratio 0.42:
        not caught by this rule offline). The closest of the other words (benchmarks/stop_spotting.py, every look of
        78 ordinary, 310 picovoice_dev and 290 Speech Commands clips): "up" of b87bdb22, P 0.084, ratio 0.48; espeak's
        British "top": P 0.22, ratio 0.47. Never on a check of the growing utterance: those hear the first word of
        every command alone ("Grab" of "grab the water bottle" stopped the robot when the rule applied to every
        check, c877467).
    prompt: bias prompt of the light audio check. A short command list measured best on the real
        Speech Commands subset: 5/8 "stop" clips spotted and 0/61 false stops on other words and the
        demo commands (no prompt: 3/8 and 0/61; a prompt of just "Stop.": 4/8 and 0/61).
    """

    words: tuple[str, ...] = STOP_WORDS
    tail_s: float = 1.5
    min_confidence: float = 0.45
    last_words: int = 2
    prompt: str = "Stop. Go. Turn left. Turn right. Yes. No. Go to the kitchen."
    max_new_tokens: int = 8
    rival_min_p: float = 0.15
    rival_ratio: float = 0.5


class StopSpotter:
    """Detect stop commands. Give it a Transcriber to share one (and its lock), or None to own one.

    Owning one is what we recommend: the main ASR may be busy for hundreds of ms with a long
    utterance, and the spotter's own Transcriber answers while it is. `asr` are the settings of that
    Transcriber (default tiny.en, 1 thread: its own model, apart from a main ASR's 2-thread one, whose workers
    run at the stop path's priority, STOP_NICE). Given the main ASR's model and thread count it shares the
    main ASR's weights and workers instead (one of them is kept free of transcriptions for the checks, see
    hearing.asr.MODEL_WORKERS) but competes with its decodes for the cores.
    """

    def __init__(self, transcriber: Transcriber | None = None, settings: StopSettings | None = None,
                 asr: AsrSettings | None = None):
        self.settings = s = settings or StopSettings()
        self._own = transcriber is None
        self.transcriber = transcriber or Transcriber(asr or SPOTTER_ASR)
        singles = {w for w in s.words if " " not in w}
        self._singles = singles
        self._phrases = [tuple(w.split()) for w in s.words if " " in w]
        self._lock = threading.Lock()
        self.last: AsrResult | None = None

    def load(self) -> "StopSpotter":
        """Load the model now (else on the first check_audio)."""
        if self._own and not self.transcriber.loaded:
            # the model's worker threads (and Silero's) are started here and inherit this thread's priority: the
            # stop path's, for as long as the load takes; this (borrowed) thread gets its own priority back
            tid = threading.get_native_id()
            before = os.getpriority(os.PRIO_PROCESS, tid)
            prioritize_this_thread()
            try:
                self.transcriber.load()
            finally:
                try:
                    os.setpriority(os.PRIO_PROCESS, tid, before)
                except OSError:
                    pass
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

    def _heard_last(self, text: str) -> bool:
        words = _WORD.findall(text.lower().replace("\u2019", "'"))
        n = max(1, self.settings.last_words)
        return self.find(" ".join(words[-n - 1:])) is not None and any(
            w in self._singles or any(w in ph for ph in self._phrases) for w in words[-n:])

    def check_audio(self, pcm_tail: np.ndarray, whole: bool = False) -> bool:
        """Light ASR on the last tail_s of audio (a few tens of ms on one core); True if it says stop.

        whole: the audio holds the whole utterance and the VAD has ended it (StopStream.took_whole): a single word
        heard that is no stop word is scored against the stop words in its place (rival_min_p / rival_ratio)."""
        x = as_float32_pcm(np.asarray(pcm_tail))
        if x.ndim != 1 or x.size < int(0.2 * SAMPLE_RATE):
            return False
        x = x[-int(self.settings.tail_s * SAMPLE_RATE):]
        with _CHECKS, self._lock:
            if self._own and not self.transcriber.loaded:
                self.load()
            res = self.transcriber.transcribe(x, partial=True, use_prompt=not self._own or bool(self.settings.prompt),
                                              max_new_tokens=self.settings.max_new_tokens,
                                              rivals=self._rivals if whole else None)
            self.last = res
        return self.decide(res)

    def decide(self, res: AsrResult) -> bool:
        """Whether a check's result is a stop: a stop word among its last words, or (rival_scores, a whole
        utterance of one word) a stop word all but as likely as the word heard."""
        if not (res.is_speech and res.confidence >= self.settings.min_confidence):
            return False
        return self._heard_last(res.text) or self._rival_won(res)

    def _rivals(self, res: AsrResult) -> list[str]:
        """The stop words to score in the place of a clearly heard word alone that is no stop (else none)."""
        words = _WORD.findall(res.text.lower().replace("\u2019", "'"))
        if res.confidence < self.settings.min_confidence or len(words) != 1 or self.find(res.text):
            return []
        cap = res.text.strip()[:1].isupper()
        return [w.capitalize() if cap else w for w in sorted(self._singles)]

    def _rival_won(self, res: AsrResult) -> bool:
        s = self.settings
        return any(lp >= math.log(s.rival_min_p) and lp - heard >= math.log(s.rival_ratio)
                   for _, lp, heard in res.rival_scores)


class StopStream:
    """The stop path's own view of the microphone: the latest audio, and when the spotter looks at it.

    It does not wait for the endpointer's hangover or for a final utterance: from the VAD's speech
    start (`begin`) until its end (`end`), a check of the newest `tail_s` of audio is due whenever
    `every_s` of new audio has come since the previous check began, so a "stop" is scored on the
    growing utterance from its first 100-200 ms on (`min_s` after the start) and every few tens of ms
    after. The checks are
    run by the caller on one worker of their own, one at a time (a slow check is never queued
    behind: the next one takes the newest audio). A start whose end never comes (the VAD dropped
    it as too short) ends by itself after `quiet_end_s` of quiet; sound within `reopen_s` after that opens it
    again (the VAD may still hold that utterance open: what follows belongs to it, and gets no start of its own).

    Once quiet (the energy gate's QuietDetector) has lasted `every_s` when a check takes its audio, that
    check has heard every word so far with silence after it, and checks on more of the same silence
    hear nothing new: none is due again until sound comes back (`once_in_quiet`). This spares the
    checks during a pause and the VAD's hangover, which run while the main ASR decodes the final.

    When speech closes (the VAD's end, the stream's own quiet end, max_s) and no check has taken its audio in quiet
    since the last sound, one last check is due (`last_look`), even though the stream is closed: on a loaded machine
    a check takes 100-400 ms, so the one running while a short word ended saw only its start, and the VAD's end came
    before the next (5 of 8 real "stop" clips heard in real time at load 9, with few looks each).

    At the VAD's end (`end(vad_end=True)`) of an utterance short enough that the tail holds all of it (with
    `pre_s` before its start), one more look is due at the whole of it (`took_whole` after its `take()`): the only
    check where a word heard alone is the utterance itself, not the first word of a longer one
    (StopSpotter.check_audio(whole=True)).

    The first look of an utterance (the onset look) is of its first `min_s`, however late it runs: the audio is kept
    as it was when that look fell due, and `take()` hands it out before the newest. Some speakers' "stop" is heard as
    "Stop" only on its first 100-200 ms and as "Start" once the whole word is in (Speech Commands 988e2f9a_nohash_0,
    1eddce1d_nohash_3; benchmarks/stop_spotting.py's looks): a loaded machine that ran that look late heard the whole
    word instead, and the stop waited for the look at the whole utterance after the VAD's end (+280-610 ms in
    benchmarks/stop_trace.py's fleet). Run on time, as offline, the onset look sees the same audio either way.
    `took_t_mono` is the capture time of the newest sample of the audio the latest take() handed out.

    `quiet_whole_s` (0: none; the spotter's StopListener: 0.16): a short utterance (the tail holds it with `pre_s`)
    that has gone quiet this long gets the look at the whole of it then, on that audio however late it runs, without
    waiting for the VAD's end (its hangover, ~300 ms after the word); the VAD's end still has its own. A stop heard as
    "Start" is caught that much sooner. Measured with the spotter's StopListener, every look run (offline): in the
    fleet's microphone stream (benchmarks/stop_trace.py's recordings back to back) 1eddce1d_nohash_3 +322 -> +162 ms
    and 988e2f9a_nohash_0 +308 -> +20 ms from the word's end; alone, 563aa4e6_nohash_2 +286 -> +158 ms. The new looks
    stopped no other clip: ordinary 0/78, picovoice_dev 0/310, Speech Commands' other words 0/290 (344 looks; the
    closest, "Off", P(Stop) 0.018 at 0.041 of the word heard). With 96 ms, 988e2f9a's look came in the quiet before
    its "p" and heard "Start"; with 192 ms, 1eddce1d's heard "Start" at ratio < 0.5.
    """

    def __init__(self, tail_s: float = 1.5, every_s: float = 0.064, quiet_end_s: float = 0.6,
                 max_s: float = 20.0, once_in_quiet: bool = True, min_s: float = 0.1, reopen_s: float = 2.0,
                 pre_s: float = 0.3, quiet_whole_s: float = 0.0):
        from .gate import QuietDetector

        self.tail_n = int(tail_s * SAMPLE_RATE)
        self.every_n = max(1, int(every_s * SAMPLE_RATE))
        self.quiet_end_n = int(quiet_end_s * SAMPLE_RATE)
        self.max_n = int(max_s * SAMPLE_RATE)
        self.min_n = int(min_s * SAMPLE_RATE)
        self.reopen_n = int(reopen_s * SAMPLE_RATE)
        self.pre_n = int(pre_s * SAMPLE_RATE)
        self.quiet_whole_n = int(quiet_whole_s * SAMPLE_RATE)
        self._dormant = ""  # the utterance that quiet paused (not the VAD's end), and the audio since
        self._dormant_n = 0
        self._quiet = QuietDetector()
        self._ring: collections.deque[np.ndarray] = collections.deque()
        self._ring_n = 0
        self.t_mono = 0.0  # when the newest audio was captured (the mic's stamp)
        self.utterance_id = ""
        self._total = 0  # samples fed since begin()
        self._checked_at = 0  # _total when the last check took its audio
        self._quiet_n = 0
        self.once_in_quiet = once_in_quiet
        self._quiet_checked = False  # a check took its audio in the current stretch of quiet
        self.last_look = False  # speech closed with audio no check has heard in quiet: one more check is due
        self.whole_look = False  # the VAD ended an utterance the tail holds whole: a look at all of it is due
        # (and, quiet_whole_s, one gone quiet: its audio kept in _qwhole)
        self.took_whole = False  # the latest take() was that look
        self.took_t_mono = 0.0  # the capture time of the newest sample the latest take() handed out
        self._onset: tuple[np.ndarray, float, int] | None = None  # the onset look's audio, t_mono, _total
        self._qwhole: tuple[np.ndarray, float, int] | None = None  # the quiet whole look's, likewise
        self._whole_quiet = False  # a whole look fell due in the current stretch of quiet

    @property
    def active(self) -> bool:
        """True while speech is open."""
        return bool(self.utterance_id)

    def begin(self, utterance_id: str) -> None:
        """The VAD heard speech start: check from now on (the ring still holds the audio before it)."""
        self.utterance_id = utterance_id or "speech"
        self._dormant, self.last_look, self.whole_look = "", False, False
        self._total = self._checked_at = self._quiet_n = 0
        self._quiet_checked = False
        self._onset = self._qwhole = None
        self._whole_quiet = False

    def end(self, vad_end: bool = False) -> None:
        """Speech closed; `vad_end`: by the VAD's end of an utterance (not a start it discarded)."""
        open_ = self.active or bool(self._dormant)
        self._closing()
        if vad_end and open_ and self._total + self.pre_n <= self.tail_n:
            self.whole_look = True
        self.utterance_id = self._dormant = ""

    def _closing(self) -> None:
        if self.active and self._total > self._checked_at and not self._quiet_checked:
            self.last_look = True

    def feed(self, pcm: np.ndarray, t_mono: float = 0.0) -> None:
        """Append a chunk of 16 kHz mono float32 audio (any length)."""
        if pcm.size == 0:
            return
        self._ring.append(pcm)
        self._ring_n += pcm.size
        while self._ring_n - self._ring[0].size >= self.tail_n:
            self._ring_n -= self._ring.popleft().size
        self.t_mono = t_mono
        if self.active:
            before = self._total
            self._total += pcm.size
            if self._checked_at == 0 and before < max(1, self.min_n) <= self._total:
                # the onset look falls due: its audio is this, whenever it runs
                self._onset = (self._tail(), t_mono, self._total)
            if self._quiet(pcm):
                self._quiet_n += pcm.size
            else:
                self._quiet_n, self._quiet_checked, self._whole_quiet = 0, False, False
            if (self.quiet_whole_n and not self._whole_quiet and self._quiet_n >= self.quiet_whole_n
                    and self._total + self.pre_n <= self.tail_n and self._total - self._quiet_n >= self.min_n):
                # a short utterance gone quiet: the look at the whole of it, on this audio whenever it runs
                self._qwhole, self._whole_quiet = (self._tail(), t_mono, self._total), True
            if self._total >= self.max_n:
                self.end()
            elif self._quiet_n >= self.quiet_end_n:
                self._closing()
                # quiet, but the VAD may hold the utterance open for longer (the start of a command waits up to
                # 1.5 s, EndpointerSettings.hold_ms) and send no new start for what is said next: sound within
                # reopen_s resumes the checks of the same utterance
                self._dormant, self._dormant_n, self.utterance_id = self.utterance_id, 0, ""
        elif self._dormant:
            self._dormant_n += pcm.size
            if self._dormant_n > self.reopen_n:
                self._dormant = ""
            elif not self._quiet(pcm):
                self.utterance_id, self._dormant = self._dormant, ""
                self._quiet_n, self._quiet_checked = 0, False

    def due(self) -> bool:
        """A check should start now."""
        return self.last_look or self.whole_look or self._onset is not None or self._qwhole is not None or (
            self.active and self._total - self._checked_at >= min(self.every_n, self._total)
            and self._total >= max(1, self.min_n) and not (self.once_in_quiet and self._quiet_checked))

    def take(self) -> np.ndarray:
        """The audio for a check (marks the check as started): the onset look's while it is pending, then the quiet
        whole look's, else the newest tail_s."""
        if self._onset is not None:
            x, self.took_t_mono, self._checked_at = self._onset
            self._onset, self.took_whole = None, False  # a last or whole look still due is the next take's
            return x
        if self._qwhole is not None:
            x, self.took_t_mono, self._checked_at = self._qwhole
            self._qwhole, self.took_whole = None, True
            if self._whole_quiet:  # still the same quiet: it heard all there is
                self._quiet_checked, self.last_look = True, False
            return x
        self._checked_at = self._total
        self.took_whole, self.last_look, self.whole_look = self.whole_look, False, False
        self.took_t_mono = self.t_mono
        if self._quiet_n >= self.every_n:
            self._quiet_checked = True
        return self._tail()

    def _tail(self) -> np.ndarray:
        x = np.concatenate(self._ring) if self._ring else np.zeros(0, np.float32)
        return x[-self.tail_n:]
