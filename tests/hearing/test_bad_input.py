"""Bad input: a clear error or no transcript, never a crash."""
import numpy as np
import pytest
import soundfile as sf

from vta_runtime.hearing import (AudioError, Endpointer, EndpointerSettings, ModelNotFound, Preprocessor,
                                 Speaker, load_audio, pcm_from_bytes, resolve_model, to_mono_16k)
from vta_runtime.hearing.commands import commands_dir, synthesize_command

from .conftest import words_of

SR = 16000


def music(seconds=3.0):
    """A little tune: harmonic tones with vibrato, no words."""
    t = np.arange(int(seconds * SR)) / SR
    notes = [262, 330, 392, 523]
    f = np.repeat(notes, t.size // len(notes) + 1)[: t.size] * (1 + 0.01 * np.sin(2 * np.pi * 5 * t))
    ph = 2 * np.pi * np.cumsum(f) / SR
    return (0.3 * (np.sin(ph) + 0.5 * np.sin(2 * ph) + 0.25 * np.sin(3 * ph))).astype(np.float32)


@pytest.mark.parametrize("kind", ["silence", "white", "music", "quiet_hiss"])
def test_non_speech_gives_no_transcript(transcriber, kind):
    rng = np.random.default_rng(1)
    x = {"silence": np.zeros(3 * SR, np.float32),
         "white": (0.3 * rng.standard_normal(3 * SR)).astype(np.float32),
         "music": music(),
         "quiet_hiss": (0.003 * rng.standard_normal(3 * SR)).astype(np.float32)}[kind]
    r = transcriber.transcribe(x)
    assert not r.is_speech and r.text == "" and r.confidence == 0.0


def test_non_speech_stream_gives_no_transcript(endpointer, transcriber):
    rng = np.random.default_rng(2)
    x = np.concatenate([np.zeros(SR), (0.3 * rng.standard_normal(3 * SR)).astype(np.float32), music()])
    ends = [e for e in endpointer.feed(x) + endpointer.flush() if e.kind == "end"]
    # Silero may open on a note onset (measured: one 0.4 s utterance); the ASR guard must drop it.
    assert len(ends) <= 2
    for e in ends:
        r = transcriber.transcribe(e.audio)
        assert not r.is_speech, r


def test_clipped_speech_is_flagged_and_still_understood(endpointer, transcriber):
    x = load_audio(commands_dir() / "go_to_the_kitchen.wav")
    y = np.clip(x * 8.0, -1.0, 1.0)
    pre = Preprocessor()
    _, info = pre.process(y)
    assert info.clipped
    ends = [e for e in endpointer.feed(y) + endpointer.flush() if e.kind == "end"]
    assert len(ends) == 1 and ends[0].clipped
    assert "kitchen" in words_of(transcriber.transcribe(ends[0].audio).text)


def test_8khz_stereo_float_file(tmp_path, transcriber):
    x, _, _ = synthesize_command("Turn left.", Speaker("en-us"))
    import av  # noqa: F401  (resampling goes through PyAV)
    from vta_runtime.hearing.audio import resample
    x8 = resample(x, SR, 8000)
    stereo = np.stack([x8, 0.5 * x8], axis=1)
    p = tmp_path / "cmd8k.flac"
    sf.write(p, stereo, 8000)
    y = load_audio(p)
    assert y.dtype == np.float32 and y.ndim == 1 and abs(y.size - x.size) < 200
    assert "left" in words_of(transcriber.transcribe(y).text)


def test_ogg_and_mp3_files(tmp_path):
    x = load_audio(commands_dir() / "stop.wav")
    for ext in ("ogg", "mp3"):
        p = tmp_path / f"stop.{ext}"
        sf.write(p, x, SR)
        y = load_audio(p)
        assert abs(y.size - x.size) < 2000


def test_truncated_corrupt_empty_missing_files(tmp_path):
    good = (commands_dir() / "stop.wav").read_bytes()
    (tmp_path / "trunc.wav").write_bytes(good[: len(good) // 2])
    (tmp_path / "corrupt.wav").write_bytes(b"RIFF\x10\x00\x00\x00WAVEjunkjunkjunk" + bytes(range(256)))
    (tmp_path / "noise.mp3").write_bytes(np.random.default_rng(0).bytes(5000))
    (tmp_path / "empty.wav").write_bytes(b"")
    for name, msg in [("trunc.wav", "truncated"), ("corrupt.wav", "truncated.*corrupt.wav"),
                      ("noise.mp3", "cannot decode audio file .*noise.mp3"),
                      ("empty.wav", "empty"), ("missing.wav", "not found")]:
        with pytest.raises(AudioError, match=msg):
            load_audio(tmp_path / name)
    # Asked for, a truncated file yields what it holds.
    assert load_audio(tmp_path / "trunc.wav", allow_truncated=True).size > 0


def test_nan_inf_samples(endpointer, transcriber):
    x = load_audio(commands_dir() / "turn_left.wav").copy()
    x[::97] = np.nan
    x[5::211] = np.inf
    x[7::223] = -np.inf
    ends = [e for e in endpointer.feed(x) + endpointer.flush() if e.kind == "end"]
    assert all(np.isfinite(e.audio).all() for e in ends)
    r = transcriber.transcribe(x)
    assert np.isfinite(r.confidence)
    assert transcriber.transcribe(np.full(SR, np.nan, np.float32)).is_speech is False


def test_wrong_dtype_and_shape():
    with pytest.raises(AudioError, match="dtype"):
        pcm_from_bytes(b"\x00" * 64, "complex64")
    with pytest.raises(AudioError, match="whole number"):
        pcm_from_bytes(b"\x00" * 7, "float32")
    with pytest.raises(AudioError):
        pcm_from_bytes("not bytes", "float32")  # type: ignore[arg-type]
    ep = Endpointer()
    with pytest.raises(AudioError):
        ep.feed(np.array(["a", "b"]))
    with pytest.raises(AudioError):
        ep.feed(np.zeros((2, 512), np.float32))
    with pytest.raises(AudioError):
        to_mono_16k(np.zeros(100, np.float32), 0)
    # int16 on the wire decodes to the right scale.
    y = pcm_from_bytes(np.array([16384, -32768], "<i2").tobytes(), "int16")
    assert np.allclose(y, [0.5, -1.0])


def test_absurd_settings_are_refused():
    with pytest.raises(ValueError):
        EndpointerSettings(start_threshold=0.2, end_threshold=0.6)
    with pytest.raises(ValueError):
        EndpointerSettings(max_utterance_s=10000)
    with pytest.raises(ModelNotFound, match="tiny.en"):
        resolve_model("/nonexistent/model")
    with pytest.raises(ModelNotFound):
        resolve_model("")


def test_ten_minute_file_is_bounded(tmp_path):
    """Ten minutes of back-to-back speech: every utterance is capped, memory stays bounded."""
    sp = Speaker("en-us", 200)
    x, _, _ = synthesize_command("go to the kitchen and bring me the red cup and then turn left", sp, 0.0, 0.0)
    reps = int(600 * SR / x.size) + 1
    p = tmp_path / "long.wav"
    sf.write(p, np.tile(x, reps)[: 600 * SR], SR, subtype="PCM_16")
    y = load_audio(p)
    assert y.size == 600 * SR
    ep = Endpointer(EndpointerSettings(max_utterance_s=8.0))
    ends = []
    for i in range(0, y.size, SR):
        for e in ep.feed(y[i:i + SR]):
            if e.kind == "end":
                assert e.audio.size <= 8.0 * SR + 1024
                ends.append(e.forced)
    ends += [e.forced for e in ep.flush() if e.kind == "end"]
    assert len(ends) >= 60 and any(ends)
