"""End of turn by meaning, in the endpointer, on a real order with a pause inside it: the verdict on each pause
holds the start of a command open, ends a whole one sooner, and a missing verdict is waited for, never guessed."""
from pathlib import Path

import numpy as np

from vta_runtime.hearing import Endpointer, Preprocessor, load_audio
from vta_runtime.hearing.endpointer import EndpointerSettings

# "Give me a double shot" (pause) "large drip coffee" (pause) "with brown sugar": the hangover alone cuts it in three
PAUSED = Path(__file__).resolve().parents[1] / "data" / "picovoice" / "5d9cd8a3-50d2-4202-bf07-9aa6e1268b31.flac"


def _order() -> np.ndarray:
    """The recording as the VAD actor sees it (after the preprocessor)."""
    pre, x = Preprocessor(), load_audio(PAUSED)
    return np.concatenate([pre.process(x[i:i + 512])[0] for i in range(0, x.size, 512)])


def _run(ep: Endpointer, x: np.ndarray, answer) -> tuple[list, list]:
    """Feed 32 ms chunks; answer(event) -> (verdict, wait_ms) for each pause, or None: no answer (then give up)."""
    ep.reset()
    events, pauses = [], []
    for i in range(0, x.size, 512):
        queue = ep.feed(x[i:i + 512])
        while queue:
            e = queue.pop(0)
            events.append(e)
            if e.kind == "pause":
                pauses.append(e)
                got = answer(e)
                if got is not None:
                    queue += ep.verdict(e.t_end, *got)
            elif e.kind == "wait":
                assert ep.waiting
                queue += ep.give_up()
    events += ep.flush()
    return [e for e in events if e.kind == "end"], pauses


def test_the_hangover_alone_cuts_a_paused_order():
    ends, _ = _run(Endpointer(), _order(), lambda e: None)
    assert len(ends) == 3  # today's cut-off: three utterances, none of them the order


def test_an_open_verdict_keeps_a_paused_order_one_utterance():
    ep = Endpointer(EndpointerSettings(verdicts=True))
    ends, pauses = _run(ep, _order(), lambda e: ("open", None))
    assert len(ends) == 1 and len(pauses) >= 2
    assert ends[0].t_end > pauses[0].t_end + 0.5  # the speech after the first pause is in it


def test_a_missing_verdict_is_waited_for_then_the_hangover_decides():
    ep = Endpointer(EndpointerSettings(verdicts=True))
    ends, _ = _run(ep, _order(), lambda e: None)  # nobody answers: every pause waits, then gives up
    plain, _ = _run(Endpointer(), _order(), lambda e: None)
    assert [round(e.t_end, 3) for e in ends] == [round(e.t_end, 3) for e in plain]


def test_a_complete_verdict_ends_sooner_than_the_hangover():
    x = _order()
    ep = Endpointer(EndpointerSettings(verdicts=True))
    ends, _ = _run(ep, x, lambda e: ("complete", None))
    plain, _ = _run(Endpointer(), x, lambda e: None)
    first, first_plain = ends[0], plain[0]
    assert abs(first.t_end - first_plain.t_end) < 1e-6
    assert first.t_detect - first.t_end < first_plain.t_detect - first_plain.t_end - 0.1


def test_a_verdict_asks_for_its_own_silence_and_stale_ones_are_ignored():
    x = _order()
    ep = Endpointer(EndpointerSettings(verdicts=True))
    ends, _ = _run(ep, x, lambda e: ("continuable", 1200.0))  # a grammar that waits 1.2 s after a whole command
    assert len(ends) == 1
    ep.reset()
    assert ep.verdict(1.0, "open") == []  # no pause awaits a verdict: nothing happens
