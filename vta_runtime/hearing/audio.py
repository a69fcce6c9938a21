"""Audio files and arrays -> 16 kHz mono float32, with clear errors for bad input."""
from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np

SAMPLE_RATE = 16000

__all__ = ["SAMPLE_RATE", "AudioError", "load_audio", "to_mono_16k", "resample", "as_float32_pcm", "pcm_from_bytes"]


class AudioError(ValueError):
    """Audio that cannot be used: unreadable, truncated, empty, wrong dtype or shape."""

    user_error = True  # the user can fix it from the message: `vta` prints it without a traceback


def resample(x: np.ndarray, rate: int, target: int = SAMPLE_RATE) -> np.ndarray:
    """Resample mono float32 audio with FFmpeg's resampler (PyAV ships with faster-whisper)."""
    if rate == target or x.size == 0:
        return x.astype(np.float32, copy=False)
    if not (1000 <= rate <= 384000):
        raise AudioError(f"sample rate {rate} Hz is out of range (1000..384000)")
    import av  # a faster-whisper dependency; imported here so importing hearing stays light

    resampler = av.AudioResampler(format="flt", layout="mono", rate=target)
    out: list[np.ndarray] = []
    step = rate * 10  # 10 s blocks keep FFmpeg's frame sizes modest for long files
    for i in range(0, x.size, step):
        block = np.ascontiguousarray(x[i:i + step], dtype=np.float32)[None, :]
        frame = av.AudioFrame.from_ndarray(block, format="flt", layout="mono")
        frame.sample_rate = rate
        out.extend(f.to_ndarray().reshape(-1) for f in resampler.resample(frame))
    out.extend(f.to_ndarray().reshape(-1) for f in resampler.resample(None))
    return np.concatenate(out).astype(np.float32, copy=False) if out else np.zeros(0, np.float32)


def as_float32_pcm(data: np.ndarray) -> np.ndarray:
    """Integer or float samples -> float32 in [-1, 1]; NaN becomes 0, inf and out-of-range values are clipped."""
    a = np.asarray(data)
    if a.dtype.kind == "i":
        a = a.astype(np.float32) / float(2 ** (8 * a.dtype.itemsize - 1))
    elif a.dtype.kind == "u":
        half = float(2 ** (8 * a.dtype.itemsize - 1))
        a = (a.astype(np.float32) - half) / half
    elif a.dtype.kind == "f":
        with np.errstate(over="ignore"):  # float64 beyond float32's range becomes inf, clipped below
            a = a.astype(np.float32, copy=False)
    else:
        raise AudioError(f"audio samples must be integers or floats, got dtype {a.dtype}")
    if not np.all(np.isfinite(a)):
        a = np.nan_to_num(a, nan=0.0, posinf=1.0, neginf=-1.0)
    if a.size and float(np.abs(a).max()) > 1.0:
        # out-of-range floats (a wrong scale, a corrupt chunk of 1e30s) are clipped, else one such
        # chunk would poison the running DC and gain estimates of the whole stream
        a = np.clip(a, -1.0, 1.0)
    return a


def to_mono_16k(data: np.ndarray, sample_rate: int) -> np.ndarray:
    """Any (frames,) or (frames, channels) array at any rate -> 16 kHz mono float32."""
    a = as_float32_pcm(data)
    if a.ndim == 2:
        # Average channels: keeps the level of a centred voice and never clips.
        a = a.mean(axis=1, dtype=np.float32) if a.shape[1] > 1 else a[:, 0]
    elif a.ndim != 1:
        raise AudioError(f"audio must be 1-D (frames) or 2-D (frames, channels), got shape {a.shape}")
    if not isinstance(sample_rate, (int, np.integer)) or sample_rate <= 0:
        raise AudioError(f"sample rate must be a positive integer, got {sample_rate!r}")
    return resample(np.ascontiguousarray(a), int(sample_rate))


def _wav_truncation(path: Path) -> str | None:
    """For RIFF/WAVE files: a message if the data chunk is shorter than its header claims."""
    try:
        with open(path, "rb") as f:
            head = f.read(12)
            if len(head) < 12 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
                return None
            size = os.fstat(f.fileno()).st_size
            while True:
                ch = f.read(8)
                if len(ch) < 8:
                    return "no data chunk (header only)"
                cid, clen = ch[:4], struct.unpack("<I", ch[4:])[0]
                if cid == b"data":
                    have = size - f.tell()
                    # 0 and 0xFFFFFFFF mark streamed WAVs whose size was never written back.
                    if clen not in (0, 0xFFFFFFFF) and have < clen:
                        return f"data chunk holds {have} of the {clen} bytes its header declares"
                    return None
                f.seek(clen + (clen & 1), os.SEEK_CUR)
    except OSError:
        return None


def load_audio(path: str | os.PathLike, *, allow_truncated: bool = False) -> np.ndarray:
    """Read WAV/FLAC/MP3/OGG (anything libsndfile or FFmpeg reads) as 16 kHz mono float32.

    Raises AudioError for a missing, empty, truncated (unless allow_truncated) or corrupt file.
    NaN/inf samples become silence.
    """
    p = Path(path)
    if not p.is_file():
        raise AudioError(f"audio file not found: {p}")
    if p.stat().st_size == 0:
        raise AudioError(f"audio file is empty: {p}")
    if not allow_truncated:
        trunc = _wav_truncation(p)
        if trunc:
            raise AudioError(f"audio file is truncated ({trunc}): {p}")
    import soundfile as sf

    try:
        data, rate = sf.read(str(p), dtype="float32", always_2d=True)
    except (sf.LibsndfileError, RuntimeError, TypeError, ValueError) as sf_err:
        data, rate = _read_with_av(p, sf_err)
    if data.shape[0] == 0:
        raise AudioError(f"audio file holds no samples: {p}")
    return to_mono_16k(data, rate)


def _read_with_av(p: Path, first_error: Exception) -> tuple[np.ndarray, int]:
    """Fallback decoder (FFmpeg through PyAV) for formats libsndfile lacks (AAC, M4A, ...)."""
    import av

    try:
        with av.open(str(p), metadata_errors="ignore") as container:
            if not container.streams.audio:
                raise AudioError(f"no audio stream in {p}")
            stream = container.streams.audio[0]
            rate = stream.codec_context.sample_rate or SAMPLE_RATE
            resampler = av.AudioResampler(format="flt", layout="mono", rate=rate)
            parts = [f.to_ndarray().reshape(-1)
                     for frame in container.decode(stream) for f in resampler.resample(frame)]
    except av.FFmpegError as e:
        raise AudioError(f"cannot decode audio file {p}: {first_error}; FFmpeg: {e}") from e
    if not parts:
        raise AudioError(f"cannot decode audio file {p}: {first_error}")
    return np.concatenate(parts)[:, None], rate


_WIRE_DTYPES = {"float32": np.dtype("<f4"), "int16": np.dtype("<i2"), "int32": np.dtype("<i4"), "float64": np.dtype("<f8")}


def pcm_from_bytes(data: bytes, dtype: str = "float32") -> np.ndarray:
    """Decode PCM bytes from the audio key (AudioChunk.pcm) into float32; bad dtype or length -> AudioError."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise AudioError(f"PCM must be bytes, got {type(data).__name__}")
    dt = _WIRE_DTYPES.get(dtype)
    if dt is None:
        raise AudioError(f"unsupported PCM dtype {dtype!r}; use one of {sorted(_WIRE_DTYPES)}")
    if len(data) % dt.itemsize:
        raise AudioError(f"{len(data)} bytes is not a whole number of {dtype} samples")
    return as_float32_pcm(np.frombuffer(data, dtype=dt))
