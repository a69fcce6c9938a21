"""Silero without onnxruntime: the numpy graph (hearing/silero.py) hears what onnxruntime's session hears."""
import numpy as np
import pytest

from vta_runtime.hearing import Endpointer, Preprocessor, SileroVAD, load_audio
from vta_runtime.hearing import silero, vad
from vta_runtime.hearing.commands import commands_dir
from vta_runtime.hearing.gate import GatedVAD

from .conftest import DATA


def _stream() -> np.ndarray:
    """Real words and commands one after another, with quiet between them (as the mic actor plays files)."""
    paths = sorted(DATA.glob("*/*.wav"))[::3] + sorted(commands_dir().glob("*.wav"))
    quiet = np.zeros(8000, np.float32)
    return np.concatenate([np.concatenate([quiet, load_audio(p), quiet]) for p in paths])


def _heard(session, x: np.ndarray) -> tuple[np.ndarray, list[tuple[str, float]]]:
    """(per-frame probabilities, the endpointer's starts and ends) with `session` as every SileroVAD's model."""
    path = vad.silero_model_path()
    saved = vad._SESSIONS.get(path)
    vad._SESSIONS[path] = session
    try:
        probs = SileroVAD().probabilities(x)
        ep, pre, ev = Endpointer(vad=GatedVAD(SileroVAD())), Preprocessor(), []
        for i in range(0, x.size, 512):
            ev += ep.feed(pre.process(x[i:i + 512])[0])
        ev += ep.flush()
    finally:
        vad._SESSIONS.pop(path, None)
        if saved is not None:
            vad._SESSIONS[path] = saved
    return probs, [(e.kind, e.t_audio if e.kind == "start" else e.t_end) for e in ev
                   if e.kind in ("start", "end", "discard")]


def test_the_numpy_silero_hears_the_same_utterances_as_onnxruntime():
    """A minute of real speech: the same utterances cut at the same samples, probabilities equal to float32
    rounding (measured: at most 2.6e-5 apart, and the same starts and ends, over 53 minutes of
    tests/data, picovoice_dev and the bundled commands, each file alone)."""
    pytest.importorskip("onnxruntime")
    x = _stream()
    path = vad.silero_model_path()
    p_onnx, cuts_onnx = _heard(vad._onnx_session(path), x)
    p_np, cuts_np = _heard(silero.load(path), x)
    assert len(cuts_onnx) >= 20
    assert cuts_np == cuts_onnx
    assert float(np.abs(p_np - p_onnx).max()) < 1e-4


def test_the_vad_of_a_process_runs_without_onnxruntime():
    """The bundled model runs with numpy: a process that listens loads no onnxruntime for it."""
    assert isinstance(SileroVAD()._session, silero.SileroNumpy)


def test_a_file_that_is_not_silero_v6_is_refused(tmp_path):
    bad = tmp_path / "other.onnx"
    bad.write_bytes(b"\x08\x07")  # a ModelProto with an ir_version and no graph
    with pytest.raises(ValueError):
        silero.load(str(bad))


def test_another_model_file_runs_with_onnxruntime(tmp_path):
    """The numpy graph runs only the file it was checked against: a changed one (here one weight) goes to
    onnxruntime, which runs any graph."""
    ort = pytest.importorskip("onnxruntime")
    data = bytearray(open(vad.silero_model_path(), "rb").read())
    data[-100] ^= 1  # inside the last initializer's raw data: still a valid model
    other = tmp_path / "silero_other.onnx"
    other.write_bytes(bytes(data))
    with pytest.raises(ValueError):
        silero.load(str(other))
    assert isinstance(SileroVAD(str(other))._session, ort.InferenceSession)
