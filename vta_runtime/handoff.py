"""Handing complete utterances to a speech recognizer that is alive, losing none without a trace.

A publication reaches only the subscribers that exist when it is made: an utterance that ends while the
ASR restarts (after a crash, or still loading its model) would vanish. So the VAD keeps each utterance
until an ASR answered it (a final transcript or a "no speech" notice with its id); it sends it when an
ASR's liveliness token is present, sends again what a vanished ASR never answered once a new one is
there, and gives up after a bounded wait with a notice on ``vta/<robot>/vad/unheard`` (the dialog says it
did not catch that, and the history keeps it).
"""
from __future__ import annotations

import asyncio
import time
from dataclasses import dataclass
from typing import Any

from vta_runtime import keys
from vta_runtime import messages as m


@dataclass
class Pending:
    """One utterance on its way to an ASR."""

    utterance: m.UtteranceAudio
    since: float  # monotonic: when it ended
    sent: bool = False


class UtteranceHandoff:
    """Owned by the actor that publishes utterances (the VAD); `submit` instead of publishing directly.

    wait_s: the longest an utterance waits for an ASR to be alive; answer_s: the longest an ASR that took it
    may take to answer; max_pending: utterances kept at most (the oldest gives up first).
    """

    def __init__(self, actor: Any, asr: str = "asr", wait_s: float = 10.0, answer_s: float = 60.0,
                 max_pending: int = 8) -> None:
        self.actor = actor
        self.asr = asr
        self.wait_s = wait_s
        self.answer_s = answer_s
        self.max_pending = max_pending
        self.pending: dict[str, Pending] = {}
        self.asr_alive = False
        self._token: Any = None

    def start(self) -> None:
        """Watch the ASR's liveliness and expire waiting utterances (call from the actor's setup)."""
        self._token = self.actor.bus.watch_liveliness(self._on_liveliness)
        self.actor.spawn(self._expire_loop(), "handoff")

    def close(self) -> None:
        if self._token is not None:
            self._token.undeclare()
            self._token = None

    def submit(self, utt: m.UtteranceAudio) -> None:
        """A complete utterance: to the ASR now if one is alive, else as soon as one is."""
        while len(self.pending) >= self.max_pending:
            oldest = next(iter(self.pending))
            self._give_up(self.pending.pop(oldest), "too many utterances waited for the speech recognizer")
        p = self.pending[utt.utterance_id] = Pending(utt, time.monotonic())
        if self.asr_alive:
            self._send(p)
        else:
            self.actor.log.warning("no speech recognizer is running: utterance %s waits (up to %g s)",
                                   utt.utterance_id, self.wait_s)

    def answered(self, msg: Any) -> None:
        """A transcript or a no-speech notice: its utterance is in the ASR's hands no more."""
        if isinstance(msg, m.Transcript) and msg.partial:
            return
        self.pending.pop(msg.utterance_id, None)

    def _send(self, p: Pending) -> None:
        p.sent = self.actor.publish(keys.UTTERANCE, p.utterance)
        p.since = time.monotonic()

    def _on_liveliness(self, name: str, alive: bool) -> None:
        if name != self.asr or alive == self.asr_alive:
            return
        self.asr_alive = alive
        for p in self.pending.values():
            if alive and not p.sent:
                self.actor.log.info("a speech recognizer is back: sending utterance %s", p.utterance.utterance_id)
                self._send(p)
            elif not alive and p.sent:  # it died with the utterance unanswered: the next one gets it again
                p.sent = False
                p.since = time.monotonic()

    async def _expire_loop(self) -> None:
        while True:
            await asyncio.sleep(0.25)
            now = time.monotonic()
            for uid, p in list(self.pending.items()):
                if not p.sent and now - p.since > self.wait_s:
                    self._give_up(self.pending.pop(uid), f"no speech recognizer was running for {self.wait_s:g} s")
                elif p.sent and now - p.since > self.answer_s:
                    self._give_up(self.pending.pop(uid), f"the speech recognizer did not answer in {self.answer_s:g} s")

    def _give_up(self, p: Pending, reason: str) -> None:
        u = p.utterance
        self.actor.log.warning("utterance %s not heard: %s", u.utterance_id, reason)
        self.actor.publish(keys.UNHEARD, m.UtteranceDropped(reason=reason, audio_s=len(u.pcm) / 4 / max(u.sample_rate, 1),
                                                            utterance_id=u.utterance_id))
