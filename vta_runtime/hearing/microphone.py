"""Live microphone through sounddevice/PortAudio, with a clear error where there is none."""
from __future__ import annotations

import queue

import numpy as np

__all__ = ["MicrophoneUnavailable", "Microphone", "open_microphone"]

_HINT = "install libportaudio2 (apt-get install libportaudio2) or use --audio FILE"


class MicrophoneUnavailable(RuntimeError):
    """No PortAudio library or no input device."""

    user_error = True  # the user can fix it from the message: `vta` prints it without a traceback


class Microphone:
    """An open input stream; read() returns 16 kHz mono float32 blocks. Use as a context manager."""

    def __init__(self, stream, blocks: "queue.Queue[np.ndarray]", sample_rate: int, block: int):
        self._stream, self._blocks = stream, blocks
        self.sample_rate, self.block = sample_rate, block
        self.overflows = 0

    def read(self, timeout: float | None = 1.0) -> np.ndarray | None:
        """Next block, or None after timeout seconds without audio."""
        try:
            return self._blocks.get(timeout=timeout)
        except queue.Empty:
            return None

    def close(self) -> None:
        """Stop and close the stream."""
        self._stream.stop()
        self._stream.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open_microphone(device: int | str | None = None, sample_rate: int = 16000, block_ms: int = 32,
                    max_queue: int = 500) -> Microphone:
    """Open and start the input device. Raises MicrophoneUnavailable with what to do."""
    try:
        import sounddevice as sd
    except OSError as e:  # sounddevice raises OSError at import when libportaudio is missing
        raise MicrophoneUnavailable(f"PortAudio library not found: {_HINT}") from e
    block = int(sample_rate * block_ms / 1000)
    blocks: queue.Queue[np.ndarray] = queue.Queue(maxsize=max_queue)
    mic: Microphone | None = None

    def callback(indata, frames, time_info, status):
        if status.input_overflow and mic is not None:
            mic.overflows += 1
        try:
            blocks.put_nowait(indata[:, 0].astype(np.float32, copy=True))
        except queue.Full:  # the consumer stalled: drop audio rather than block PortAudio's thread
            if mic is not None:
                mic.overflows += 1

    try:
        stream = sd.InputStream(device=device, channels=1, samplerate=sample_rate, blocksize=block,
                                dtype="float32", callback=callback)
        stream.start()
    except (sd.PortAudioError, ValueError) as e:
        raise MicrophoneUnavailable(f"no usable input device ({e}): {_HINT}") from e
    mic = Microphone(stream, blocks, sample_rate, block)
    return mic
