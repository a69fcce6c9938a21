"""Mic actor: the audio source. A live microphone, audio files, or nothing (a remote mic elsewhere
publishes on the same key). Publishes 32 ms chunks of 16 kHz mono float32.

Files play in real time by default (live-like) or `fast` (as fast as the VAD keeps up, for
evaluation). A file that cannot be read is a clear error and the rest of the playlist goes on.
"""
from __future__ import annotations

import asyncio
import time
from typing import Any

import msgspec
import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor

CHUNK = 512  # 32 ms at 16 kHz: one Silero frame


class MicSettings(msgspec.Struct, kw_only=True):
    """Audio source settings.

    source: "file" (play `files`), "mic" (live microphone via PortAudio), or "none" (another process
        publishes audio, or the run is text only). Default "none".
    files: audio files to play in order (any format/rate/channels). Default none.
    realtime: play files at their real pace (default True); False = fast, paced at `fast_factor` x.
    fast_factor: speed-up when not realtime (default 20; bounded so the VAD's queue never drops audio).
    lead_silence_s / tail_silence_s: silence played around each file (default 0.3 / 1.0 s), so the
        endpointer can close an utterance that ends at the end of a file.
    device: PortAudio device name or index for the live microphone (default: the system default).
    quiet_batch: after 0.5 s of quiet, chunks go out this many at a time (default 4: 128 ms), a quarter of
        the messages while nobody speaks; the first chunk with sound goes out at once with what was held
        (hearing.gate.QuietBatcher). 1 = always one chunk at a time.
    """

    source: str = "none"
    files: list[str] = []
    realtime: bool = True
    fast_factor: float = 20.0
    lead_silence_s: float = 0.3
    tail_silence_s: float = 1.0
    device: str | int | None = None
    quiet_batch: int = 4


class MicActor(Actor):
    """Publishes audio chunks from a file playlist or a microphone."""

    name = "mic"
    settings_type = MicSettings
    publishes = (keys.AUDIO,)

    async def setup(self) -> None:
        self.seq = 0
        self.t_stream = 0.0
        self.errors: list[str] = []
        self._mic: Any = None
        from vta_runtime.hearing.gate import QuietBatcher

        self._batcher = QuietBatcher(batch=self.settings.quiet_batch)
        if self.settings.source == "mic":
            from vta_runtime.hearing import open_microphone

            # raises MicrophoneUnavailable with what to install, or to use --audio FILE
            self._mic = open_microphone(device=self.settings.device, sample_rate=16000, block_ms=32)

    def _chunk(self, pcm: np.ndarray, source: str, eos: bool = False) -> None:
        self.publish(keys.AUDIO, m.AudioChunk(seq=self.seq, pcm=np.ascontiguousarray(pcm, np.float32).tobytes(),
                                              source=source, t_audio=self.t_stream, end_of_stream=eos))
        self.seq += 1
        self.t_stream += len(pcm) / 16000.0

    async def play(self, path: str) -> bool:
        """Play one file as chunks; False (and a logged, clear error) when it cannot be read."""
        from vta_runtime.hearing import AudioError, load_audio

        try:
            audio = await asyncio.to_thread(load_audio, path)
        except AudioError as exc:
            self.errors.append(str(exc))
            self.log.error("%s", exc)
            return False
        s = self.settings
        audio = np.concatenate([np.zeros(int(s.lead_silence_s * 16000), np.float32), audio,
                                np.zeros(int(s.tail_silence_s * 16000), np.float32)])
        rate = 1.0 if s.realtime else max(1.0, s.fast_factor)
        t0 = time.monotonic()
        for i in range(0, len(audio), CHUNK):
            if self.stopping.is_set():
                return True
            out = self._batcher.push(audio[i:i + CHUNK])
            if not out:
                continue
            # a chunk goes out when its last sample would have been captured, as from a real microphone
            due = t0 + (i + CHUNK) / 16000.0 / rate
            await asyncio.sleep(max(0.0, due - time.monotonic()))
            for pcm in out:
                self._chunk(pcm, source=path)
        for pcm in self._batcher.flush():  # the file's end is not held back
            self._chunk(pcm, source=path)
        return True

    def end_of_stream(self) -> None:
        self._chunk(np.zeros(0, np.float32), source="", eos=True)

    async def run(self) -> None:
        s = self.settings
        if s.source == "file":
            for path in s.files:
                await self.play(path)
            self.end_of_stream()
            await self.stopping.wait()
        elif s.source == "mic":
            while not self.stopping.is_set():
                # PortAudio's callback fills a queue; a worker thread waits on it, never the event loop
                block = await asyncio.to_thread(self._mic.read, 0.5)
                if block is not None:
                    for pcm in self._batcher.push(block):
                        self._chunk(pcm, source="mic")
        else:
            await self.stopping.wait()

    async def cleanup(self) -> None:
        if self._mic is not None:
            await asyncio.to_thread(self._mic.close)
