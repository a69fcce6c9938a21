"""The int8 copy of a Whisper model: it hears exactly what the float model loaded as int8 hears, and a model it
cannot copy is loaded as before."""
import json
import shutil
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from vta_runtime.hearing import load_audio
from vta_runtime.hearing.models import int8_copy, resolve_model

from .conftest import DATA


def _hear(folder, clips):
    """Encoder outputs, token ids and scores of tiny.en loaded with compute_type int8 from `folder`."""
    import ctranslate2
    from faster_whisper.feature_extractor import FeatureExtractor

    model = ctranslate2.models.Whisper(str(folder), device="cpu", compute_type="int8", intra_threads=1)
    fe = FeatureExtractor()
    out = []
    for x in clips:
        feats = fe(x)[:, :x.size // 160 + 50]
        enc = model.encode(ctranslate2.StorageView.from_array(np.ascontiguousarray(feats[None], np.float32)))
        res = model.generate(enc, [[50257, 50362]], max_length=20, return_scores=True)[0]
        out.append((np.array(enc), res.sequences_ids[0], res.scores[0]))
    return out


def test_the_int8_copy_hears_bit_for_bit_what_the_float_model_hears(tmp_path):
    model = resolve_model("tiny.en")
    copy = int8_copy(model, tmp_path)
    assert copy != model and (copy / "tokenizer.json").is_file()
    # int8 on disk: about half the float16 file (what the loader no longer converts)
    assert (copy / "model.bin").stat().st_size < 0.6 * (model / "model.bin").stat().st_size
    assert int8_copy(model, tmp_path) == copy  # made once
    clips = [load_audio(p) for p in sorted((DATA / "stop").glob("*.wav"))[:2] + sorted((DATA / "go").glob("*.wav"))[:1]]
    for (e1, ids1, s1), (e2, ids2, s2) in zip(_hear(model, clips), _hear(copy, clips), strict=True):
        assert np.array_equal(e1, e2)
        assert ids1 == ids2 and s1 == s2


def test_a_model_it_cannot_copy_is_loaded_as_it_is(tmp_path, caplog):
    bad = tmp_path / "bad"
    shutil.copytree(resolve_model("tiny.en"), bad, ignore=shutil.ignore_patterns("model.bin"))
    (bad / "model.bin").write_bytes(b"\x06\x00\x00\x00garbage")
    assert int8_copy(bad, tmp_path / "cache") == bad
    assert "no int8 copy" in caplog.text
    assert not list((tmp_path / "cache").rglob("model.bin*"))  # nothing half-written left behind


def test_copies_made_at_once_give_one_whole_model(tmp_path):
    """The main ASR and the spotter's process make the copy at the same moment on a first run: each gets a whole
    folder, and nothing half-written is left."""
    model = resolve_model("tiny.en")
    with ThreadPoolExecutor(3) as pool:
        got = set(pool.map(lambda _: int8_copy(model, tmp_path), range(3)))
    assert len(got) == 1 and (copy := got.pop()) != model
    json.loads((copy / "tokenizer.json").read_text())
    assert sorted(f.name for f in copy.iterdir()) == sorted(f.name for f in model.iterdir())
