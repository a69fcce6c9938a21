"""The model's turns (hearing.asr._Turns): one call at a time, the most urgent waiting one first."""
import threading
import time

from vta_runtime.hearing.asr import _AFTER, _BEAM, _FIRST, _PARTIAL, _Turns


def test_waiting_calls_run_one_at_a_time_most_urgent_first():
    turns = _Turns()
    order: list[str] = []
    inside = []

    def call(name: str, stage: int, audio_s: float) -> None:
        with turns.turn(stage, audio_s):
            inside.append(name)
            assert len(inside) == 1, inside  # never two at once
            order.append(name)
            time.sleep(0.01)
            inside.remove(name)

    with turns.turn(_FIRST, 1.0):  # busy: everyone below waits
        threads = []
        for name, stage, audio_s in (("partial", _PARTIAL, 1.0), ("rescore", _AFTER, 1.0), ("beam", _BEAM, 1.0),
                                     ("long pause", _FIRST, 3.0), ("short pause", _FIRST, 1.0)):
            t = threading.Thread(target=call, args=(name, stage, audio_s))
            t.start()
            threads.append(t)
            time.sleep(0.02)  # arrived in this order
    for t in threads:
        t.join(5)
    assert order == ["short pause", "long pause", "beam", "rescore", "partial"]


def test_a_free_model_is_taken_at_once_and_a_failing_call_gives_its_turn_back():
    turns = _Turns()
    try:
        with turns.turn(_FIRST, 1.0):
            raise RuntimeError("decode failed")
    except RuntimeError:
        pass
    done = threading.Event()
    t = threading.Thread(target=lambda: (turns.turn(_PARTIAL, 1.0).__enter__(), done.set()))
    t.start()
    assert done.wait(2.0)
