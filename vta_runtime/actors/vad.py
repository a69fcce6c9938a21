"""VAD actor: Silero VAD endpointing on the audio key.

Publishes speech-start at once (with a fresh utterance id), the growing utterance while the person
speaks (droppable; for partial transcripts and the stop spotter), a pause candidate after
pause_ms of silence (on the partial key, with t_end = the end of speech, so the ASR can start on
the final while the hangover runs), and the complete utterance, pre-roll included, when the
end-of-speech hangover has passed. Bad chunks (wrong dtype, odd length,
NaN/inf) are refused and counted; they never reach the model.

End of turn by meaning: the ASR answers each pause candidate with a TurnVerdict (what the words so far
mean to the grammar). The start of a command ("... with") holds the utterance open up to hold_ms of
silence; a whole command nothing can follow ends it after complete_ms; one another slot may follow waits
continue_ms (or what the grammar asks for: TurnVerdict.wait_ms); anything else keeps the hangover. A verdict not in
when the hangover is over is waited for (the audio meanwhile is kept, not dropped) up to
verdict_wait_s; after two pauses in a row without one (no ASR, or one that does not answer) the VAD
stops waiting until a verdict comes again.
"""
from __future__ import annotations

import asyncio
import time
from typing import Any

import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor
from vta_runtime.handoff import UtteranceHandoff
from vta_runtime.hearing.endpointer import EndpointerSettings


class VadSettings(EndpointerSettings, kw_only=True, frozen=True):
    """Endpointing settings: every field of hearing.EndpointerSettings (documented there), plus

    preprocess: DC removal, level normalization and clipping detection before the VAD (default True).
    verdicts: here default True (the ASR judges each pause against the grammar).
    verdict_wait_s: wall-clock seconds a missing verdict is waited for after the hangover (default 1.5: never
        longer than an open command is held; the ASR may be busy, and its transcript could not be earlier anyway).
    energy_gate: Silero sleeps while the room is quiet (hearing.gate.GatedVAD; default True).
    asr_wait_s: how long a complete utterance waits for a speech recognizer to be alive (one restarting
        after a crash) before the robot says it did not catch it (default 10 s; vta_runtime.handoff).
    """

    preprocess: bool = True
    verdicts: bool = True
    verdict_wait_s: float = 1.5
    energy_gate: bool = True
    asr_wait_s: float = 10.0


class VadActor(Actor):
    """Turns a stream of audio chunks into utterances."""

    name = "vad"
    settings_type = VadSettings
    # the ASR's answers close each utterance's handoff; its turn verdicts decide the end of a turn
    subscribes = (keys.AUDIO, keys.TRANSCRIPT, keys.DROPPED, keys.TURN_VERDICT)
    publishes = (keys.SPEECH, keys.UTTERANCE, keys.PARTIAL_AUDIO, keys.UNHEARD)

    async def setup(self) -> None:
        from vta_runtime.hearing import Endpointer, Preprocessor, SileroVAD
        from vta_runtime.hearing.gate import GatedVAD

        vad = await asyncio.to_thread(SileroVAD)
        self.endpointer = Endpointer(self.settings, vad=GatedVAD(vad) if self.settings.energy_gate else vad)
        self.pre = Preprocessor() if self.settings.preprocess else None
        self.inbox.lossy_limit = 8192  # 260 s of audio: fast file playback must never drop
        self.utterance_id = ""
        self.bad_chunks = 0
        self._clipped = False
        self._unanswered = 0  # pauses in a row whose verdict never came
        self._flush_due = False  # the stream ended while a verdict was awaited
        self._wait_task: asyncio.Task[Any] | None = None
        self.handoff = UtteranceHandoff(self, wait_s=self.settings.asr_wait_s)
        self.handoff.start()

    async def handle(self, key: str, msg: Any) -> None:
        from vta_runtime.hearing import AudioError, pcm_from_bytes

        if isinstance(msg, (m.Transcript, m.UtteranceDropped)):
            self.handoff.answered(msg)
            return
        if isinstance(msg, m.TurnVerdict):
            if msg.utterance_id == self.utterance_id:
                self._unanswered = 0
                self.endpointer.expect_verdicts = self.settings.verdicts
                self._emit(self.endpointer.verdict(msg.t_end, msg.verdict, msg.wait_ms or None))
                self._flush_when_decided()
            return
        if not isinstance(msg, m.AudioChunk):
            return
        if msg.end_of_stream:
            # a file played faster than real time may end while a pause awaits its verdict: flush once it came
            self._flush_due = True
            self._flush_when_decided()
            return
        if msg.sample_rate != 16000:
            self.bad_chunks += 1
            self.log.warning("refused audio chunk on %s: sample rate %d, need 16000", key, msg.sample_rate)
            return
        try:
            pcm = pcm_from_bytes(msg.pcm, msg.dtype)
        except AudioError as exc:
            self.bad_chunks += 1
            self.counters["bad_chunks"] += 1
            self.log.warning("refused audio chunk on %s: %s", key, exc)
            return
        clipped = False
        if self.pre is not None:
            pcm, info = self.pre.process(pcm)
            clipped = info.clipped
        self._emit(self.endpointer.feed(pcm, clipped=clipped))

    def _flush_when_decided(self) -> None:
        if self._flush_due and not self.endpointer.waiting:
            self._flush_due = False
            self._emit(self.endpointer.flush())
            # whoever played the stream (vta run --audio, a test) knows that all it held has been heard
            self.publish(keys.SPEECH, m.StreamEnded(t_audio=self.endpointer.t_stream))

    async def _wait_verdict(self, t_end: float) -> None:
        await asyncio.sleep(self.settings.verdict_wait_s)
        if self.endpointer.waiting and self.endpointer.awaited == t_end:
            self._unanswered += 1
            self.log.info("no turn verdict on the pause at %.2f s within %.1f s: the hangover decides", t_end,
                          self.settings.verdict_wait_s)
            if self._unanswered >= 2:
                self.endpointer.expect_verdicts = False  # nobody answers: the hangover alone, until one does
                self.log.info("no turn verdicts from the ASR: ending utterances by the hangover alone")
            self._emit(self.endpointer.give_up())
            self._flush_when_decided()

    def _emit(self, events: list[Any]) -> None:
        for ev in events:
            now = time.monotonic()
            if ev.kind == "wait":
                self._wait_task = self.spawn(self._wait_verdict(ev.t_end), "verdict-wait")
                continue
            if ev.kind == "start":
                self.utterance_id = m.new_id()
                self.publish(keys.SPEECH, m.SpeechStarted(t_audio=ev.t_audio, utterance_id=self.utterance_id))
            elif ev.kind in ("partial", "pause") and self.utterance_id:
                self.publish(keys.PARTIAL_AUDIO, self._audio(ev, partial=True, now=now))
            elif ev.kind == "end" and self.utterance_id:
                self.publish(keys.SPEECH, m.SpeechEnded(t_audio=ev.t_end, duration_s=ev.speech_s,
                                                        utterance_id=self.utterance_id))
                self.handoff.submit(self._audio(ev, partial=False, now=now))
                self.utterance_id = ""
            elif ev.kind == "discard" and self.utterance_id:
                # a start too short to be speech: its end is said too (nothing else follows it)
                self.publish(keys.SPEECH, m.SpeechEnded(t_audio=ev.t_end, duration_s=ev.speech_s,
                                                        utterance_id=self.utterance_id))
                self.utterance_id = ""

    def _audio(self, ev: Any, partial: bool, now: float) -> m.UtteranceAudio:
        audio = ev.audio if ev.audio is not None else np.zeros(0, np.float32)
        return m.UtteranceAudio(pcm=np.ascontiguousarray(audio, np.float32).tobytes(), t_start=ev.t_start,
                                t_end=ev.t_end, partial=partial, clipped=ev.clipped, peak=ev.peak, rms=ev.rms,
                                t_speech_end_mono=now, utterance_id=self.utterance_id)

    async def cleanup(self) -> None:
        self.handoff.close()
