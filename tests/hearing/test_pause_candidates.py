"""The VAD's pause events reach the ASR as pause candidates (actors.asr.is_pause_candidate), its growing partials
do not, whether the pause comes after one silent frame or two."""
import numpy as np
import pytest

from vta_runtime import messages as m
from vta_runtime.actors.asr import is_pause_candidate
from vta_runtime.hearing import Endpointer
from vta_runtime.hearing.endpointer import EndpointerSettings

from .conftest import clips


def _as_sent(e) -> m.UtteranceAudio:  # as actors.vad.VadActor._audio puts it on the bus
    return m.UtteranceAudio(pcm=np.ascontiguousarray(e.audio, np.float32).tobytes(), t_start=e.t_start, t_end=e.t_end,
                            partial=True, utterance_id="u")


@pytest.mark.parametrize("pause_ms", [32.0, 64.0])
def test_pauses_are_candidates_and_growing_partials_are_not(pause_ms):
    ep = Endpointer(EndpointerSettings(pause_ms=pause_ms, partial_interval_ms=96.0))
    x = np.concatenate([np.zeros(8000, np.float32)] + [np.concatenate([c, np.zeros(8000, np.float32)])
                                                      for _, c in clips("left")[:2]])
    events = [e for i in range(0, x.size, 512) for e in ep.feed(x[i:i + 512])] + ep.flush()
    pauses = [e for e in events if e.kind == "pause"]
    partials = [e for e in events if e.kind == "partial"]
    assert pauses and partials
    assert all(is_pause_candidate(_as_sent(e)) for e in pauses)
    assert not any(is_pause_candidate(_as_sent(e)) for e in partials)
