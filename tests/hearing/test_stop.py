"""Stop fast path: text rules, audio spotting mid-sentence, and rare false stops."""
import numpy as np
import pytest

from vta_runtime.hearing import Endpointer, Speaker, load_audio
from vta_runtime.hearing.commands import DEMO_COMMANDS, commands_dir, synthesize_command

from .conftest import DATA, ROBOT_WORDS, clips


@pytest.mark.parametrize("text,stop", [
    ("stop", True), ("Stop!", True), ("halt", True), ("freeze!", True), ("emergency stop", True),
    ("go to the kitchen... stop", True), ("no, stop", True), ("STOP STOP", True),
    ("don't stop", False), ("do not stop", False), ("never stop", False), ("stop, don't stop", True),
    ("put the cup in the freezer", False), ("the bus stopped", False), ("unstoppable", False),
    ("go to the kitchen", False), ("", False),
])
def test_check_text(spotter, text, stop):
    assert spotter.check_text(text) is stop


def test_check_text_rejects_non_strings(spotter):
    assert spotter.check_text(None) is False  # type: ignore[arg-type]


def run_partials(spotter, x):
    """Stream x like the VAD actor: check the tail of every partial; return stream time of the first stop."""
    ep = Endpointer()
    for i in range(0, x.size, 512):
        for e in ep.feed(x[i:i + 512]):
            if e.kind in ("partial", "end") and spotter.check_audio(e.audio):
                return e.t_detect
    return None


def test_stop_spoken_at_the_end_of_a_long_utterance(spotter):
    sp = Speaker("en-us", 170)
    a, _, _ = synthesize_command("Go to the kitchen and bring me the red cup from the table", sp, 0.5, 0.0)
    b, _, _ = synthesize_command("stop!", sp, 0.15, 0.6)
    x = np.concatenate([a, b])
    t = run_partials(spotter, x)
    # Found while the utterance is still open (no need to wait for its end) and after "stop" began.
    assert t is not None and t >= a.size / 16000, t


def test_real_stop_clips_are_spotted_from_audio(spotter):
    found = [spotter.check_audio(x) for _, x in clips("stop")]
    assert sum(found) >= 4, found  # measured: 5/8 (tiny.en hears some speakers' "stop" as "start")


def test_false_stops_are_rare(spotter):
    """Ordinary speech: the non-stop demo commands and the real non-stop words (partials + ends)."""
    checks = false = 0
    for stem, (text, _, _) in DEMO_COMMANDS.items():
        if stem == "stop":
            continue
        x = load_audio(commands_dir() / f"{stem}.wav")
        checks += 1
        false += run_partials(spotter, x) is not None
    for w in [w for w in ROBOT_WORDS if w != "stop"] + ["bird", "tree"]:
        for _, x in clips(w):
            checks += 1
            false += spotter.check_audio(x)
    assert false <= 1, f"{false} false stops in {checks} utterances"  # benchmarks/asr.py measured 0/81


def test_stop_stream_checks_a_silence_once_and_again_when_sound_returns():
    """After speech goes quiet one check hears it all with silence after it (more of the same silence adds
    nothing); sound coming back makes a check due at once, so a 'stop' after a pause is still heard."""
    from vta_runtime.hearing import StopStream

    rng = np.random.default_rng(0)
    loud = lambda: (0.1 * rng.standard_normal(512)).astype(np.float32)  # noqa: E731
    quiet = np.zeros(512, np.float32)
    st = StopStream(every_s=0.064)
    st.begin("u")

    def run(chunks) -> int:
        n = 0
        for c in chunks:
            st.feed(c)
            if st.due():
                st.take()
                n += 1
        return n

    assert run([loud() for _ in range(10)]) >= 4  # speech: a check every 64 ms of new audio
    in_quiet = run([quiet] * 15)  # 480 ms of silence (the VAD's hangover), the stream still open
    assert 1 <= in_quiet <= 2, in_quiet  # up to 64 ms of quiet, then the one check that has silence after it
    assert st.active
    st.feed(loud())
    assert st.due(), "sound after the pause must be checked at once"


def test_stop_stream_hears_a_stop_after_a_long_pause_inside_one_utterance():
    """The VAD may hold an unfinished command open through more silence than the stream's own quiet end (and sends
    no new start for what comes after): a 'stop' said then is still checked; after the VAD's end it waits for a
    new start."""
    from vta_runtime.hearing import StopStream

    rng = np.random.default_rng(1)
    loud = lambda: (0.1 * rng.standard_normal(512)).astype(np.float32)  # noqa: E731
    quiet = np.zeros(512, np.float32)
    st = StopStream(every_s=0.064, quiet_end_s=0.6, reopen_s=2.0)
    st.begin("u")
    for c in [loud() for _ in range(10)] + [quiet] * 30:  # speech, then 960 ms of silence
        st.feed(c)
        if st.due():
            st.take()
    assert not st.active  # closed by its own quiet end
    st.feed(loud())
    assert st.active and st.utterance_id == "u" and st.due(), "the 'stop' after the pause went unchecked"
    st.end()  # the VAD's end: one last look at what came since the last check, then none until its next start
    assert st.due()
    st.take()
    for c in [quiet] * 5 + [loud()]:
        st.feed(c)
    assert not st.due()


def test_stop_stream_takes_a_last_look_when_speech_closes_before_a_slow_check_heard_the_end():
    """On a loaded machine a check takes longer than the word: the one running as the word ended saw only its
    start, and the VAD's end can come before the next is due. One last check is due then, on all of the word."""
    from vta_runtime.hearing import StopStream

    rng = np.random.default_rng(2)
    loud = lambda: (0.1 * rng.standard_normal(512)).astype(np.float32)  # noqa: E731
    st = StopStream(every_s=0.064)
    st.begin("u")
    for c in [loud() for _ in range(4)]:
        st.feed(c)
    assert st.due()
    st.take()  # a slow check on the first 128 ms of the word; the rest of it comes meanwhile
    for c in [loud() for _ in range(6)] + [np.zeros(512, np.float32)] * 3:
        st.feed(c)
    st.end()  # ... and the VAD's end, before that check is back
    assert st.due() and st.take().size >= 13 * 512
    assert not st.due()


def all_looks(spotter, x: np.ndarray) -> list[tuple[str, bool, bool]]:
    """The stop path as the spotter process runs it (its own VAD opens and closes a StopStream), every due look
    run: (text heard, whole-utterance look, stop)."""
    from vta_runtime.hearing.spotter import StopListener

    ls = StopListener()
    y = np.concatenate([np.zeros(4800, np.float32), x, np.zeros(16000, np.float32)])
    out = []
    for i in range(0, y.size, 512):
        ls.feed(y[i:i + 512])
        if ls.due():
            tail = ls.take()
            hit = spotter.check_audio(tail, whole=ls.stream.took_whole)
            out.append((spotter.last.text, ls.stream.took_whole, hit))
    return out


def test_stop_stream_looks_at_a_short_utterance_whole_once_the_vad_ended_it():
    from vta_runtime.hearing import StopStream

    loud = (0.1 * np.random.default_rng(3).standard_normal(512)).astype(np.float32)
    st = StopStream(tail_s=1.5, every_s=0.064)
    st.begin("u")
    for _ in range(20):  # 0.64 s of speech: the tail holds it and the 0.3 s before
        st.feed(loud)
        if st.due():
            st.take()
            assert not st.took_whole  # a look at the growing utterance
    st.end(vad_end=True)
    assert st.due() and st.take().size >= 20 * 512 and st.took_whole
    assert not st.due()
    st.begin("v")
    for _ in range(40):  # 1.28 s: more than the tail holds with the audio before it
        st.feed(loud)
        if st.due():
            st.take()
    st.end(vad_end=True)
    while st.due():
        st.take()
        assert not st.took_whole
    st.begin("w")  # a start the VAD discarded: no utterance to look at whole
    for _ in range(5):
        st.feed(loud)
    st.end(vad_end=False)
    while st.due():
        st.take()
        assert not st.took_whole


def test_a_stop_heard_as_start_is_caught_by_the_look_at_the_whole_word(spotter):
    """Speech Commands 563aa4e6_nohash_2: tiny.en hears this "stop" as "Start" at every look, with "Stop" all but as
    likely in its place (P 0.20 vs 0.21, measured). Only the looks at the whole utterance (once it has gone quiet for
    160 ms, and after the VAD's end) score the stop words in the place of a word heard alone: the first catches it; no
    look at the growing word stops."""
    x = load_audio(DATA / "stop" / "563aa4e6_nohash_2.wav")
    looks = all_looks(spotter, x)
    wholes = [hit for _, whole, hit in looks if whole]
    assert len(wholes) == 2 and wholes[0], looks
    assert not any(hit for _, whole, hit in looks if not whole), looks
    assert spotter.check_audio(x) is False  # the same audio, not known to be a whole utterance: no rival rule


def test_the_first_word_of_a_command_heard_alone_never_stops(spotter):
    """c877467: with the rival rule on every look, the early looks at "grab the water bottle" (espeak en, 140 wpm)
    heard its first word alone and stopped the robot. No look at it stops now, nor at the other demo commands."""
    x, _, _ = synthesize_command("grab the water bottle", Speaker("en", 140), 0.0, 0.0)
    looks = all_looks(spotter, x)
    assert not any(hit for *_, hit in looks), looks
    for stem, (text, _, _) in DEMO_COMMANDS.items():
        if stem != "stop":
            looks = all_looks(spotter, load_audio(commands_dir() / f"{stem}.wav"))
            assert not any(hit for *_, hit in looks), (text, looks)


def test_the_onset_look_sees_the_first_of_the_word_however_late_it_runs():
    """A loaded machine runs the first look of an utterance late: its audio is still the word's first min_s (as it
    was when the look fell due), and the next look takes the newest."""
    from vta_runtime.hearing import StopStream

    rng = np.random.default_rng(4)
    chunks = [(0.1 * rng.standard_normal(512)).astype(np.float32) for _ in range(12)]
    st = StopStream(tail_s=1.5, every_s=0.064, min_s=0.1)
    st.begin("u")
    for i, c in enumerate(chunks):
        st.feed(c, t_mono=float(i))
    onset = st.take()  # due since the 4th chunk (2048 samples >= 100 ms); nothing looked until now
    assert np.array_equal(onset, np.concatenate(chunks[:4])) and st.took_t_mono == 3.0
    assert st.due(), "the newest audio is next"
    assert np.array_equal(st.take(), np.concatenate(chunks)) and st.took_t_mono == 11.0


@pytest.mark.parametrize("clip", ["988e2f9a_nohash_0", "1eddce1d_nohash_3"])
def test_a_stop_heard_only_on_its_onset_is_caught_when_the_looks_run_late(spotter, clip):
    """These speakers' "stop" is heard as "Stop" on its first 100-200 ms and as "Start" once the whole word is in
    (benchmarks/stop_spotting.py's looks). A machine too busy to look until the word is over (the VAD's end) still
    runs the onset look on the word's beginning, and it stops; before, that late look took the newest audio and heard
    "Start" (benchmarks/stop_trace.py's fleet: caught only by the whole-utterance look, +280-610 ms, or not at all)."""
    from vta_runtime.hearing.spotter import StopListener

    x = load_audio(DATA / "stop" / f"{clip}.wav")
    ls = StopListener()
    y = np.concatenate([np.zeros(4800, np.float32), x, np.zeros(16000, np.float32)])
    for i in range(0, y.size, 512):  # the microphone's frames, and no look taken
        ls.feed(y[i:i + 512])
    assert ls.ended == 1 and ls.due()
    assert spotter.check_audio(ls.take(), whole=ls.stream.took_whole), spotter.last


def test_a_short_utterance_gone_quiet_is_looked_at_whole_before_the_vads_end():
    """quiet_whole_s: 160 ms of quiet after a short utterance make the whole look due then (on that audio, however
    late it runs); the VAD's end still gets its own; a longer utterance gets none."""
    from vta_runtime.hearing import StopStream

    rng = np.random.default_rng(5)
    loud = lambda: (0.1 * rng.standard_normal(512)).astype(np.float32)  # noqa: E731
    quiet = np.zeros(512, np.float32)
    st = StopStream(tail_s=1.5, every_s=0.064, quiet_whole_s=0.16)
    st.begin("u")
    wholes = []
    for i, c in enumerate([loud() for _ in range(15)] + [quiet] * 5 + [loud()] * 3):
        st.feed(c, t_mono=float(i))
        if i == 19:
            assert st.due()
        if i >= 19:
            continue  # a slow check: nothing taken while sound comes back
        while st.due():
            st.take()
            assert not st.took_whole
    x = st.take()  # the quiet whole look, late: the utterance and its 160 ms of quiet, not what came after
    assert st.took_whole and st.took_t_mono == 19.0 and x.size == 20 * 512 and not x[-5 * 512:].any()
    while st.due():
        st.take()
    st.end(vad_end=True)
    assert st.due() and st.take().size > 20 * 512 and st.took_whole
    st.begin("v")  # 1.28 s of speech: more than the tail holds with the audio before it
    for c in [loud() for _ in range(40)] + [quiet] * 8:
        st.feed(c)
        while st.due():
            st.take()
            assert not st.took_whole
