"""End-to-end hearing latency through the running actors (not a test: prints numbers and a summary).

Recordings whose true speech end is known - synthesized commands (espeak-ng, silence around them)
and real Speech Commands clips (true end: the last 10 ms within 35 dB of the loudest, on the clean
clip) - are streamed in real time through mic -> vad -> asr -> intent -> recovery -> controller ->
humanoid on the embedded bus. Reported, p50/p95 from the true speech end:
final transcript, parse result, first actuator command at the humanoid (ActionAccepted).
Also: stop latency (end of "stop" -> zero velocity commanded by the body) during navigation and
while another utterance is being transcribed; ASR real-time factor; peak RSS of `vta run` (the main process and
the stop spotter's own process, each); idle CPU with only mic + VAD (and the spotter's process) listening; and the tutorials' baseline (fixed 5 s windows, then faster-whisper's
transcribe() on each whole window) on the same audio, with the ratio.

Run: .venv/bin/python benchmarks/latency.py [--quick]   (about 4 minutes; --quick about 2)
"""
from __future__ import annotations

import argparse
import asyncio
import functools
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import soundfile as sf

from vta_runtime.evaluation import percentile

pct = functools.partial(percentile, empty=float("nan"))  # NaN, not 0, for an empty list: nothing measured

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "speech_commands"
SR = 16000
LEAD_S = 0.3  # the mic actor's lead_silence_s default
#: issue 16's targets, on the 2-core reference machine
TARGETS = {"first_p50": 200.0, "first_p95": 350.0, "stop_p95": 150.0, "idle_cpu": 3.0, "rss_mb": 500.0}

COMMANDS = ["Go to the kitchen.", "Turn left.", "Go to the bedroom.", "Turn right.", "Move forward one meter.",
            "Go to the living room.", "Pick up the red cup.", "Move backward half a meter.",
            "Bring me the blue book.", "Turn around."]
VOICES = [("en-us", 160), ("en-us+f3", 180)]
REAL_WORDS = ["stop", "go", "left", "right", "yes", "no"]
LONG = "bring me the blue book from the kitchen table and then go to the living room and wait there for me"


@dataclass
class Item:
    """One recording with its true speech end (seconds into the file)."""

    path: Path
    kind: str  # synth | real
    text: str
    speech_end_s: float
    #: a motion command: it must reach a first actuator command (the real one-word clips are none: "go" asks
    #: where, "left" / "yes" / "no" alone are no command, "stop" moves nothing)
    motion: bool = False
    t_true_mono: float = 0.0
    uid: str = ""
    lat: dict[str, float] = field(default_factory=dict)
    dlat: dict[str, float] = field(default_factory=dict)  # the same through `vta up`


def true_end(x: np.ndarray, rel_db: float = -35.0) -> float:
    from vta_runtime.hearing.commands import speech_bounds

    return speech_bounds(x, rel_db)[1]




def make_items(tmp: Path, quick: bool) -> list[Item]:
    from vta_runtime.hearing import Speaker, load_audio
    from vta_runtime.hearing.commands import synthesize_command

    items: list[Item] = []
    for v, rate in VOICES[: 1 if quick else 2]:
        sp = Speaker(v, rate)
        for i, text in enumerate(COMMANDS):
            x, _, end = synthesize_command(text, sp, lead_s=0.5, tail_s=0.5)
            p = tmp / f"synth_{v.replace('+', '_')}_{i}.wav"
            sf.write(p, x, SR, subtype="PCM_16")
            items.append(Item(p, "synth", text, end, motion=True))
    for w in REAL_WORDS:
        for p in sorted((DATA / w).glob("*.wav"))[: 1 if quick else 2]:
            x = load_audio(p)
            items.append(Item(p, "real", w, true_end(x)))
    return items


async def open_pipeline(tmp: Path, humanoid_fast: bool):
    """Every actor but the recorder in this process (`vta run`'s single process), started, the world seen."""
    from vta_runtime.runtime import EMBEDDED_ORDER, EmbeddedRuntime

    over = {"humanoid": {"fast": humanoid_fast}, "recovery": {"history_dir": str(tmp / "history")},
            "asr": dict(ASR_OVERRIDES), "vad": dict(VAD_OVERRIDES),
            "mic": {"source": "none", "realtime": True}}
    rt = await EmbeddedRuntime([n for n in EMBEDDED_ORDER if n != "recorder"], overrides=over).start()
    if not await rt.wait_world(60):
        await rt.close()
        raise TimeoutError("no world state from the humanoid after 60 s")
    return rt


class ChunkClock:
    """Maps stream time of the mic to the monotonic time that sample was 'captured' (published)."""

    def __init__(self, bus) -> None:
        from vta_runtime import keys

        self.marks: list[tuple[float, float]] = []  # (stream time of the chunk's end, t_mono)
        self.sub = bus.subscribe(keys.AUDIO, on_message=self._on)

    def _on(self, key, msg) -> None:
        if getattr(msg, "pcm", None) is not None and msg.pcm:
            self.marks.append((msg.t_audio + len(msg.pcm) / 4 / SR, msg.t_mono))

    def mono_of(self, t_stream: float) -> float:
        for end, mono in self.marks:
            if end >= t_stream:
                return mono - (end - t_stream)
        return float("nan")


async def open_deployment(tmp: Path):
    """`vta up` (the zenoh router and one process per actor, recorder off) on a free port, and a client
    bus that plays the recordings as a remote microphone: (bus, obs, the `vta up` process, a mic)."""
    import socket

    from vta_runtime.actors.mic import MicActor, MicSettings
    from vta_runtime.bus import Bus, BusConfig
    from vta_runtime.runtime import wait_alive
    from vta_runtime.observer import RunObserver

    with socket.socket() as so:
        so.bind(("127.0.0.1", 0))
        port = so.getsockname()[1]
    asr = "".join(f"{k} = {json.dumps(v)}\n" for k, v in ASR_OVERRIDES.items())
    vad = "".join(f"{k} = {json.dumps(v)}\n" for k, v in VAD_OVERRIDES.items())
    dep = tmp / "deploy.toml"
    dep.write_text(f"""robot = "robot1"
[router]
endpoint = "tcp/127.0.0.1:{port}"
[up]
actors = ["humanoid", "controller", "recovery", "intent", "asr", "vad", "mic"]
[actors.humanoid]
fast = true
[actors.recovery]
history_dir = "{tmp / 'history-up'}"
[actors.asr]
{asr}[actors.vad]
{vad}""")
    up = subprocess.Popen([str(Path(sys.executable).parent / "vta"), "up", str(dep)], cwd=tmp,
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    await asyncio.sleep(1.0)
    bus = Bus.open(BusConfig(mode="client", connect=[f"tcp/127.0.0.1:{port}"]))
    obs = RunObserver(bus)
    obs.start()
    await asyncio.wait_for(obs.world_ready.wait(), 180)
    missing = await wait_alive(bus, {"vad", "asr", "intent", "recovery", "controller"}, 180)
    if missing:
        raise RuntimeError(f"vta up: {', '.join(sorted(missing))} never came up")
    mic = MicActor(bus, MicSettings(source="none", realtime=True))
    await mic.setup()
    return bus, obs, up, mic


def close_deployment(bus, obs, up) -> None:
    obs.close()
    bus.close()
    up.send_signal(signal.SIGINT)
    try:
        up.wait(60)
    except subprocess.TimeoutExpired:
        os.killpg(up.pid, signal.SIGKILL)
        up.wait()


class StageClock:
    """When each utterance's last pause candidate and its turn verdict, its dialog turn, plan and first actuator goal
    went out (benchmark instrumentation on the bus: the VAD's end split into the pause, the ASR's decode of it and the
    silence after; the time after the parse into dialog, controller and body)."""

    def __init__(self, bus) -> None:
        from vta_runtime import keys

        self.at: dict[str, dict[str, float]] = {}
        self.subs = [bus.subscribe(k, on_message=self._on)
                     for k in (keys.PARTIAL_AUDIO, keys.TURN_VERDICT, keys.TURN, keys.PLAN, keys.GOAL)]

    def _on(self, key, msg) -> None:
        from vta_runtime import messages as m
        from vta_runtime.actors.asr import is_pause_candidate

        uid = getattr(msg, "utterance_id", "")
        if isinstance(msg, m.UtteranceAudio):
            if uid and is_pause_candidate(msg):  # the last one before the end is the one that decided
                self.at.setdefault(uid, {})["pause"] = time.monotonic()
            return
        if isinstance(msg, m.TurnVerdict):
            if uid:
                self.at.setdefault(uid, {})["verdict"] = time.monotonic()
            return
        stage = {m.DialogTurn: "turn", m.Plan: "plan", m.ActionGoal: "goal"}.get(type(msg))
        if stage and uid:
            self.at.setdefault(uid, {}).setdefault(stage, time.monotonic())

    def close(self) -> None:
        for s in self.subs:
            s.close()


#: the stages timed from the true speech end, in order (the chart draws vad_end, transcript, parse, first_command);
#: pause: the VAD's last pause candidate (64 ms of silence) went out, verdict: the ASR's turn verdict on it came back
LAT_STAGES = ("pause", "verdict", "vad_end", "transcript", "parse", "turn", "plan", "goal", "first_command")


async def run_latency(items: list[Item], tmp: Path, distributed: bool = False) -> dict:
    """Each recording in real time through the actors; latencies into item.lat (embedded, `vta run`'s
    single process) or item.dlat (distributed: `vta up`, the recordings from a remote microphone).

    Each file is one stream, as `vta run --audio` plays it: the mic says end of stream after it, and the next file
    plays only once the VAD has taken that in (StreamEnded) and every utterance heard in it settled, so an
    utterance is never credited to the file after it."""
    if distributed:
        bus, obs, up, mic = await open_deployment(tmp)
        asr = None
    else:
        rt = await open_pipeline(tmp, humanoid_fast=True)
        bus, obs = rt.bus, rt.obs
        mic, asr = rt["mic"], rt["asr"]
    clock, stages = ChunkClock(bus), StageClock(bus)
    try:
        # one recording first ("yes"), not counted: the first decode of a freshly loaded model (a `vta up` ASR process's) is
        # seconds slower than the rest, which would tell of the start, not of the steady state measured here
        warm = next((i for i in items if i.text == "yes"), items[-1])  # decoded, moves nothing, asks nothing
        streams = obs.streams_ended
        await mic.play(str(warm.path))
        mic.end_of_stream()
        await obs.wait_stream_heard(streams, 30)
        await obs.wait_all_settled(30)
        for it in items:
            lat = it.dlat if distributed else it.lat
            known, streams = set(obs.utterances), obs.streams_ended
            t0_stream = mic.t_stream
            t_item = time.monotonic()
            await mic.play(str(it.path))
            mic.end_of_stream()
            if not await obs.wait_stream_heard(streams, 30):
                print(f"  (the VAD never took in the end of {it.path.name} within 30 s)")
            if not await obs.wait_all_settled(30):
                print(f"  (not settled 30 s after {it.path.name} ({time.monotonic() - t_item:.0f} s): "
                      f"{[(r.transcript, r.dialog, r.plan_status) for r in obs.utterances.values() if not r.settled.is_set()]})")
            it.t_true_mono = clock.mono_of(t0_stream + LEAD_S + it.speech_end_s)
            new = [u for u in obs.order if u not in known and obs.utterances[u].source != "text"]
            if not new:
                lat["outcome"] = "nothing heard"  # type: ignore[assignment]
                continue
            rec = obs.utterances[new[0]] if len(new) == 1 else max(
                (obs.utterances[u] for u in new), key=lambda r: bool(r.t_transcript))
            it.uid = rec.utterance_id
            at = stages.at.get(rec.utterance_id, {})
            for name, t in (("pause", at.get("pause")), ("verdict", at.get("verdict")),
                            ("vad_end", rec.t_ref), ("transcript", rec.t_transcript), ("parse", rec.t_parse),
                            ("turn", at.get("turn")), ("plan", at.get("plan")), ("goal", at.get("goal")),
                            ("first_command", rec.t_first_command)):
                if t:
                    lat[name] = (t - it.t_true_mono) * 1000.0
            lat["heard"] = rec.transcript  # type: ignore[assignment]
            lat["outcome"] = rec.dialog or rec.dropped or "?"  # type: ignore[assignment]
            if len(new) > 1:
                lat["utterances"] = len(new)  # type: ignore[assignment]
        if asr is None:
            return {"speculative_hits": float("nan")}
        for st in asr.final_stats:
            print(f"  asr final {st[0]}: speculative {st[1]}, waited {st[2]:.0f} ms after the end, asr {st[3]:.0f} ms")
        return {"speculative_hits": asr.speculative_hits}
    finally:
        clock.sub.close()
        stages.close()
        if distributed:
            close_deployment(bus, obs, up)
        else:
            await rt.close()


async def run_stops(tmp: Path, trials: int) -> list[dict]:
    """A navigating robot; a long utterance, then 'stop' while that utterance is being transcribed,
    and 'stop' at the end of a long sentence with no pause (mid-utterance)."""
    from vta_runtime import operator
    from vta_runtime.hearing import Speaker
    from vta_runtime.hearing.commands import synthesize_command

    sp = Speaker("en-us", 175)
    long_x, _, _ = synthesize_command(LONG, sp, 0.2, 0.0)
    stop_x, _, stop_end = synthesize_command("stop!", sp, 0.3, 0.8)  # 0.3 s after the long one ends
    mid_x, _, mid_end = synthesize_command("go to the kitchen and then stop", sp, 0.2, 0.8)
    files = {"after_long": (np.concatenate([long_x, stop_x]), long_x.size / SR + stop_end),
             "mid_sentence": (mid_x, mid_end)}
    paths = {}
    for k, (x, end) in files.items():
        p = tmp / f"stop_{k}.wav"
        sf.write(p, x, SR, subtype="PCM_16")
        paths[k] = (p, end)
    rt = await open_pipeline(tmp, humanoid_fast=False)
    bus, obs = rt.bus, rt.obs
    mic, asr, hum = rt["mic"], rt["asr"], rt["humanoid"]
    clock = ChunkClock(bus)
    zero_at: list[float] = []
    busy_at: list[int] = []
    real_estop = hum.sim.estop

    def timed_estop(reason: str = "") -> None:  # instrumentation: when the body commands zero velocity
        zero_at.append(time.monotonic())
        busy_at.append(asr._busy)
        real_estop(reason)

    hum.sim.estop = timed_estop
    real_halt = getattr(hum.sim, "halt", None)  # the e-stop from zenoh's thread, ahead of the loop's (actors/humanoid.py)

    def timed_halt(reason: str = "") -> None:
        zero_at.append(time.monotonic())
        busy_at.append(asr._busy)
        real_halt(reason)

    if real_halt is not None:
        hum.sim.halt = timed_halt
    heard_at: list[tuple[float, str]] = []  # when and how the ASR published its e-stop (the spotter, or a transcript)
    real_asr_estop = asr.estop

    def timed_asr_estop(reason: str, *a, **kw) -> None:
        heard_at.append((time.monotonic(), "spotter" if "spotter" in reason else "transcript"))
        real_asr_estop(reason, *a, **kw)

    asr.estop = timed_asr_estop
    out = []
    try:
        places = ["bedroom", "kitchen", "living room"]
        for i in range(trials):
            kind = "after_long" if i % 2 == 0 else "mid_sentence"
            obs.first_command_seen.clear()
            target = places[i % len(places)]
            if obs.world and obs.robot:
                p = obs.world.places[target]
                if np.hypot(p.x - obs.robot.x, p.y - obs.robot.y) < 2.0:
                    target = places[(i + 1) % len(places)]
            operator.send_text(bus, f"go to the {target}", observer=obs)
            await asyncio.wait_for(obs.first_command_seen.wait(), 30)
            await asyncio.sleep(0.5)
            n0, h0 = len(zero_at), len(heard_at)
            t0_stream = mic.t_stream
            path, end = paths[kind]
            speed = obs.robot.speed if obs.robot else 0.0
            await mic.play(str(path))
            t_true = clock.mono_of(t0_stream + LEAD_S + end)
            await obs.wait_all_settled(30)
            heard = heard_at[h0] if len(heard_at) > h0 else (float("nan"), "none")
            hits = asr._spotter_proc.hits if asr._spotter_proc is not None else []
            hit = next((h for t, h in reversed(hits) if abs(t - heard[0]) < 0.05), {}) if heard[1] == "spotter" else {}
            if len(zero_at) > n0:
                out.append({"kind": kind, "ms": (zero_at[n0] - t_true) * 1000.0, "asr_busy": busy_at[n0] > 0,
                            "speed_before": speed, "heard_ms": (heard[0] - t_true) * 1000.0, "by": heard[1],
                            "checked_to_ms": (hit["t_mono"] - t_true) * 1000.0 if hit else float("nan"),
                            "arrived_ms": hit.get("arrived_ms", float("nan")),
                            "waited_ms": hit.get("waited_ms", float("nan")), "check_ms": hit.get("check_ms", float("nan"))})
            else:
                out.append({"kind": kind, "ms": float("nan"), "asr_busy": False, "speed_before": speed,
                            "heard_ms": float("nan"), "by": heard[1]})
            await asyncio.sleep(0.3)
    finally:
        hum.sim.estop, asr.estop = real_estop, real_asr_estop
        if real_halt is not None:
            hum.sim.halt = real_halt
        clock.sub.close()
        await rt.close()
    return out


def spot_stream(spot, x: np.ndarray) -> tuple[bool, int]:
    """The stop path offline, as the spotter process runs it (hearing.spotter.StopListener: its own VAD opens and
    closes a StopStream), but every due check is run: as many looks as a fast machine gets. (stop heard, checks run)."""
    from vta_runtime.hearing.spotter import StopListener

    ls = StopListener()
    n = 0
    for i in range(0, x.size, 512):
        ls.feed(x[i:i + 512])
        if ls.due():
            n += 1
            if spot.check_audio(ls.take()):
                return True, n
    return False, n


def false_stop_rate() -> tuple[int, int, int, int]:
    """The stop path on ordinary speech (every non-stop clip and synthesized command) and on the real
    "stop" clips (tests/data, and /work/shared's when present): (false, ordinary, caught, stops)."""
    from vta_runtime.hearing import Speaker, StopSpotter, load_audio
    from vta_runtime.hearing.commands import synthesize_command

    spot = StopSpotter().load()
    pad = lambda x: np.concatenate([np.zeros(int(LEAD_S * SR), np.float32), x, np.zeros(SR, np.float32)])  # noqa: E731
    xs = [load_audio(p) for w in ["go", "left", "right", "yes", "no", "bird", "tree"]
          for p in sorted((DATA / w).glob("*.wav"))]
    for v, r in VOICES:
        xs += [synthesize_command(t, Speaker(v, r))[0] for t in COMMANDS + [LONG]]
    false = sum(spot_stream(spot, pad(x))[0] for x in xs)
    stops = {p.name: p for p in sorted((DATA / "stop").glob("*.wav"))}
    shared = Path("/work/shared/data/speech_commands/stop")
    stops.update({p.name: p for p in sorted(shared.glob("*.wav"))} if shared.is_dir() else {})
    caught = sum(spot_stream(spot, pad(load_audio(p)))[0] for p in stops.values())
    return false, len(xs), caught, len(stops)


def baseline(items: list[Item]) -> dict:
    """The tutorials' pipeline on the same audio: fixed 5 s windows, then transcribe() on each window."""
    from faster_whisper import WhisperModel

    from vta_runtime.hearing import load_audio, resolve_model

    model = WhisperModel(str(resolve_model("tiny.en")), device="cpu", compute_type="int8", cpu_threads=2)
    stream, ends = [], []
    t = 0.0
    for it in items:
        x = np.concatenate([np.zeros(int(LEAD_S * SR), np.float32), load_audio(it.path), np.zeros(SR, np.float32)])
        ends.append((it, t + LEAD_S + it.speech_end_s))
        stream.append(x)
        t += x.size / SR
    audio = np.concatenate(stream)
    win = 5 * SR
    cost, texts = [], []
    for i in range(0, audio.size, win):
        t0 = time.perf_counter()
        segs, _ = model.transcribe(audio[i:i + win], language="en")
        texts.append(" ".join(s.text for s in segs))
        cost.append(time.perf_counter() - t0)
    lat = []
    for it, e in ends:
        k = int(e // 5)
        lat.append(((k + 1) * 5 - e + cost[min(k, len(cost) - 1)]) * 1000.0)
    return {"transcript_ms": lat, "window_cost_ms": [c * 1000 for c in cost]}


def _proc_mb(field_name: str) -> float:
    """VmRSS / VmHWM of this process in MB (Linux)."""
    return _pid_mb("self", field_name)


def _pid_mb(pid: int | str | None, field_name: str) -> float:
    """VmRSS / VmHWM of a process in MB (Linux); NaN when it is not there."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field_name + ":"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def _pss_mb(pid: int | str | None) -> float:
    """Proportional set size of a process in MB (Linux): its private pages, and each shared page divided by the
    number of processes that map it; NaN when it is not there."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


# Runs `vta run ARGS` in this interpreter and prints the process's own peak RSS at exit. Not
# getrusage(RUSAGE_CHILDREN) of a subprocess: a child forked from this benchmark starts with the
# benchmark's own resident pages counted in its high-water mark, which made earlier runs report
# the benchmark's size (934-1005 MB) instead of vta's (about 460 MB without, 590 MB with the recorder).
_PEAK_RUNNER = (
    "import sys\n"
    "from vta_runtime.cli import main\n"
    "try:\n    rc = main(sys.argv[1:])\n"
    "finally:\n"
    "    hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM:')][0].split()[1]\n"
    "    print('VTA_PEAK_KB', hwm, file=sys.stderr)\n"
    "sys.exit(rc)\n")


def peak_rss_mb(tmp: Path, *extra: str) -> tuple[float, float]:
    """Peak RSS (MB) of `vta run --fast` on the bundled demo, recording on unless extra says otherwise: (the main
    process, the stop spotter's own process)."""
    proc = subprocess.run([sys.executable, "-c", _PEAK_RUNNER, "run", "--fast", "--report", str(tmp / "rss.json"),
                           "--record", str(tmp / "rss.rrd"), *extra], cwd=tmp, capture_output=True, text=True,
                          timeout=300, env=dict(os.environ, VTA_SPOTTER_PEAK="1"))
    if proc.returncode != 0:
        print(proc.stderr[-2000:], file=sys.stderr)
    got = {}
    for line in proc.stderr.splitlines():
        if line.startswith(("VTA_PEAK_KB", "VTA_SPOTTER_PEAK_KB")):
            name, kb = line.split()[:2]
            got[name] = int(kb) / 1024.0 if kb.isdigit() else float("nan")
    return got.get("VTA_PEAK_KB", float("nan")), got.get("VTA_SPOTTER_PEAK_KB", float("nan"))


async def _memory_child(tmp: Path) -> None:
    """Per-component memory: RSS deltas as the embedded runtime loads, then the demo's growth and peak (JSON)."""
    from vta_runtime.hearing.memory import limit_malloc_arenas

    limit_malloc_arenas()  # as `vta run` does, first thing
    rows: list[tuple[str, float]] = []
    last = _proc_mb("VmRSS")

    def mark(name: str) -> None:
        nonlocal last
        now = _proc_mb("VmRSS")
        rows.append((name, now - last))
        last = now

    from vta_runtime.runtime import EMBEDDED_ORDER, EmbeddedRuntime

    rows.append(("python, numpy, msgspec, zenoh, the runtime", last))
    from vta_runtime.hearing.models import lazy_pyav

    lazy_pyav()  # as the ASR does: PyAV only when a file needs FFmpeg
    import ctranslate2  # noqa: F401
    import faster_whisper  # noqa: F401
    mark("speech libraries (ctranslate2, faster-whisper; PyAV on first use; Silero runs with numpy)")
    from vta_runtime.hearing import AsrSettings, SileroVAD, Transcriber

    SileroVAD()
    mark("Silero VAD (one per process, numpy: hearing/silero.py)")
    Transcriber(AsrSettings()).load()
    mark("Whisper tiny.en weights (main ASR)")
    over = {"humanoid": {"fast": True}, "recorder": {"path": str(tmp / "mem.rrd")},
            "recovery": {"history_dir": str(tmp / "history")}, "mic": {"realtime": False}}
    rt = await EmbeddedRuntime(EMBEDDED_ORDER, overrides=over).start(on_started=lambda a: mark(f"actor {a.name}"))
    await rt.wait_world(60)
    obs, mic = rt.obs, rt["mic"]
    demo = ROOT / "vta_runtime" / "assets" / "commands"
    for f in ("go_to_the_kitchen.wav", "pick_up_the_red_cup.wav"):
        await mic.play(str(demo / f))
        await obs.wait_all_settled(120)
    mark("growth while running the demo (decoder buffers, recording, caches)")
    peak = _proc_mb("VmHWM")
    spotter = _pid_mb(rt["asr"].spotter_pid, "VmHWM")
    # the two processes share the pages of the same libraries and files (CTranslate2, numpy, python):
    # RSS counts them in each, the proportional set size once
    pss = _pss_mb("self") + _pss_mb(rt["asr"].spotter_pid)
    await rt.close()
    print(json.dumps({"rows": rows, "peak_mb": peak, "spotter_mb": spotter, "pss_mb": pss}))


def memory_table(tmp: Path) -> tuple[list[tuple[str, float]], float, float, float]:
    """(rows of the main process, its peak, the spotter process's peak, both processes' PSS after the demo)."""
    proc = subprocess.run([sys.executable, __file__, "--memory-child", str(tmp)], capture_output=True, text=True,
                          timeout=300)
    try:
        out = json.loads(proc.stdout.strip().splitlines()[-1])
        return ([tuple(r) for r in out["rows"]], out["peak_mb"], out.get("spotter_mb", float("nan")),
                out.get("pss_mb", float("nan")))
    except (IndexError, ValueError, KeyError):
        print(proc.stderr[-2000:], file=sys.stderr)
        return [], float("nan"), float("nan"), float("nan")


async def _idle_child(seconds: float) -> None:
    """Only mic + VAD, listening to real-time silence with a little hiss; prints % of one core."""
    from vta_runtime.runtime import EmbeddedRuntime

    tmp = Path(tempfile.mkdtemp())
    x = (0.002 * np.random.default_rng(0).standard_normal(int((seconds + 2) * SR))).astype(np.float32)
    sf.write(tmp / "hiss.wav", x, SR)
    from vta_runtime import keys
    from vta_runtime.hearing.spotter import SpotterProcess

    rt = await EmbeddedRuntime(["vad", "mic"], overrides={"mic": {"source": "none", "lead_silence_s": 0.0,
                                                                  "tail_silence_s": 0.0}}).start()
    # the stop spotter's own process listens too (as the ASR actor feeds it: from the bus's thread)
    spot = SpotterProcess(lambda *a: None, lambda rc: None).start()
    await asyncio.to_thread(spot.wait_ready, 120)
    sub = rt.bus.subscribe_in_thread(keys.AUDIO, lambda k, msg: spot.feed(msg.pcm, msg.t_mono))

    def spot_cpu() -> float:
        with open(f"/proc/{spot.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    play = asyncio.ensure_future(rt["mic"].play(str(tmp / "hiss.wav")))
    await asyncio.sleep(1.0)  # settle
    c0, w0, s0 = time.process_time(), time.monotonic(), spot_cpu()
    await asyncio.sleep(seconds)
    c1, w1, s1 = time.process_time(), time.monotonic(), spot_cpu()
    play.cancel()
    sub.close()
    spot.close()
    await rt.close()
    print(json.dumps({"cpu_pct": 100.0 * (c1 - c0) / (w1 - w0), "spotter_pct": 100.0 * (s1 - s0) / (w1 - w0)}))


def idle_cpu(seconds: float = 10.0) -> tuple[float, float]:
    """(% of one core of the process with mic + VAD, % of the stop spotter's own process)."""
    proc = subprocess.run([sys.executable, __file__, "--idle-child", str(seconds)], capture_output=True, text=True,
                          timeout=180)
    try:
        out = json.loads(proc.stdout.strip().splitlines()[-1])
        return out["cpu_pct"], out["spotter_pct"]
    except (IndexError, ValueError, KeyError):
        print(proc.stderr[-2000:], file=sys.stderr)
        return float("nan"), float("nan")


STAGES = (("vad_end", (90, 140, 210)), ("transcript", (230, 150, 40)), ("parse", (120, 180, 90)),
          ("first_command", (200, 70, 70)))


def print_items(items: list[Item], which: str) -> None:
    for it in items:
        lat = {k: (round(v) if isinstance(v, float) else v) for k, v in getattr(it, which).items()}
        print(f"  {it.kind:5s} {it.text!r:28s} {lat}")


def print_split(items: list[Item], which: str) -> None:
    """The medians of the steps between consecutive stages, over the motion commands that reached a first command:
    where the time after the true speech end goes."""
    done = [getattr(i, which) for i in items if i.motion and isinstance(getattr(i, which).get("first_command"), float)]
    if not done:
        return
    parts = [f"speech end -> pause {pct([d['pause'] for d in done if 'pause' in d], 50):.0f}"]
    for a, b in zip(LAT_STAGES, LAT_STAGES[1:]):
        v = [d[b] - d[a] for d in done if isinstance(d.get(a), float) and isinstance(d.get(b), float)]
        parts.append(f"{a} -> {b} {pct(v, 50):.0f}")
    print("  medians of each step (ms): " + ", ".join(parts))


def write_chart(items: list[Item], path: Path) -> Path:
    """A PNG: per utterance, one bar per stage (VAD end, transcript, parse, first command), in ms from
    the true end of speech, so a person sees where the time goes (bars left of 0: before the true end)."""
    from PIL import Image, ImageDraw

    rows = [it for it in items if any(isinstance(it.lat.get(k), float) for k, _ in STAGES)]
    vals = [it.lat[k] for it in rows for k, _ in STAGES if isinstance(it.lat.get(k), float)]
    lo, hi = min([0.0] + vals), max([200.0] + vals)
    lo, hi = 100 * ((lo // 100) - (lo % 100 > 0 and lo < 0)), 100 * (hi // 100 + 1)
    left, right, top, row_h, bar_h = 300, 40, 60, 34, 7
    width = 1200
    height = top + row_h * len(rows) + 70
    img = Image.new("RGB", (width, height), "white")
    d = ImageDraw.Draw(img)
    x = lambda ms: left + (ms - lo) / (hi - lo) * (width - left - right)  # noqa: E731
    d.text((10, 10), "From the true end of speech to each stage, per utterance (ms)", fill="black")
    for i, (name, color) in enumerate(STAGES):
        d.rectangle([10 + 170 * i, 32, 24 + 170 * i, 44], fill=color)
        d.text((30 + 170 * i, 32), name.replace("_", " "), fill="black")
    step = 100 if hi - lo <= 1500 else 250
    for ms in range(int(lo), int(hi) + 1, step):
        d.line([x(ms), top - 4, x(ms), top + row_h * len(rows)], fill=(220, 220, 220) if ms else "black")
        d.text((x(ms) - 12, top + row_h * len(rows) + 6), f"{ms}", fill="black")
    for r, it in enumerate(rows):
        y0 = top + r * row_h + 4
        d.text((10, y0 + 8), f"{it.kind} {it.text[:34]}", fill="black")
        for j, (name, color) in enumerate(STAGES):
            v = it.lat.get(name)
            if isinstance(v, float):
                y = y0 + j * bar_h
                d.rectangle([min(x(0), x(v)), y, max(x(0), x(v)), y + bar_h - 2], fill=color)
    for ms, label in ((200, "target p50"), (350, "p95")):
        if lo <= ms <= hi:
            d.line([x(ms), top - 4, x(ms), top + row_h * len(rows)], fill=(200, 70, 70), width=1)
            d.text((x(ms) + 3, top - 16), label, fill=(200, 70, 70))
    path.parent.mkdir(parents=True, exist_ok=True)
    img.save(path)
    return path


def endpointing(items: list[Item], rounds: int = 2) -> dict[str, dict[str, list[float]]]:
    """Where the time from the true speech end goes, stage by stage, offline (no actors): each recording through the
    preprocessor and endpointer in 32 ms chunks, the pause candidates transcribed and judged as the ASR actor does.
    Stream-time stages do not depend on the machine's load: 'pause' (true end -> the pause candidate that became the
    final) and 'silence' (true end -> the silence the verdict asks for is over). 'decode' is the ASR time of that
    pause's transcript and verdict (wall and CPU ms, this machine now); 'end' = max(pause + decode, silence): the
    VAD's end when nothing else competes for the cores. Two configurations, interleaved per recording so that both
    see the same load: 'now' (the defaults) and 'before' (beam-5 verdicts, pauses at 96 ms, no settle time: the
    endpointing before greedy-first)."""
    from vta_runtime.actors.asr import AsrActorSettings
    from vta_runtime.hearing import AsrSettings, Endpointer, Preprocessor, Transcriber, load_audio
    from vta_runtime.hearing.endpointer import EndpointerSettings
    from vta_runtime.understanding import Parser, load_domain
    from vta_runtime.understanding.bias import bias_prompt
    from vta_runtime.understanding.turn_end import TurnEnd

    a = AsrActorSettings()
    parser = Parser(load_domain(a.domain))
    tr = Transcriber(AsrSettings(beam_size=a.beam_size, cpu_threads=a.cpu_threads)).load()
    tr.set_bias(prompt=bias_prompt(parser))
    configs = {"now": (EndpointerSettings(verdicts=True), TurnEnd(parser), True),
               "before": (EndpointerSettings(verdicts=True, pause_ms=96.0), TurnEnd(parser, settle_ms=0), False)}
    out: dict[str, dict[str, list[float]]] = {k: {} for k in configs}
    for _ in range(rounds):
        for it in items:
            x = np.concatenate([np.zeros(int(LEAD_S * SR), np.float32), load_audio(it.path), np.zeros(SR, np.float32)])
            t_true = LEAD_S + it.speech_end_s
            for name, (eps, turn, greedy) in configs.items():
                ep, pre = Endpointer(eps), Preprocessor()
                last = None  # (pause t_detect, decode wall ms, decode cpu ms, t_end)
                end = None
                for i in range(0, x.size + 512, 512):
                    evs = ep.feed(pre.process(x[i:i + 512])[0]) if i < x.size else ep.flush()
                    while evs:
                        e = evs.pop(0)
                        if e.kind == "pause":
                            verdict = ["unknown", None]

                            def on_text(res, turn=turn, verdict=verdict):
                                if res.is_speech:
                                    verdict[:] = turn.wait_ms(res.text)

                            keep = (lambda res, turn=turn: turn.assess(res.text)[2] or
                                    turn.judge(res.text) == "open") if greedy else None
                            w0, c0 = time.perf_counter(), time.process_time()
                            tr.transcribe(e.audio, on_text=on_text, keep_greedy=keep)
                            last = (e.t_detect, (time.perf_counter() - w0) * 1000, (time.process_time() - c0) * 1000,
                                    e.t_end)
                            evs += ep.verdict(e.t_end, verdict[0], verdict[1])
                        elif e.kind == "wait":
                            evs += ep.give_up()
                        elif e.kind == "end" and end is None:
                            end = e
                    if end is not None:
                        break
                if end is None or last is None or abs(last[3] - end.t_end) > 1e-6:
                    continue  # no utterance, or its final was no pause candidate (decoded at the end)
                st = out[name]
                pause, silence = (last[0] - t_true) * 1000, (end.t_detect - t_true) * 1000
                for k, v in (("pause", pause), ("silence", silence), ("decode", last[1]), ("decode_cpu", last[2]),
                             ("end", max(pause + last[1], silence))):
                    st.setdefault(k, []).append(v)
    return out


def parse_overrides(kvs: list[str], settings_type: type, flag: str) -> dict[str, object]:
    """--asr / --vad KEY=VALUE arguments as a settings table for the actor, checked against its settings record
    (a missing '=', an unknown key, a value of the wrong type or out of range: ValueError, saying which and why).
    A VALUE that reads as JSON (a number, true/false, a list, a quoted string) is taken as that, else as a string."""
    from vta_runtime.actor import load_settings
    from vta_runtime.errors import SettingsError

    table: dict[str, object] = {}
    for kv in kvs:
        k, eq, v = kv.partition("=")
        k = k.strip()
        if not eq or not k:
            raise ValueError(f"{flag} takes KEY=VALUE (e.g. {flag} pause_ms=32), got {kv!r}")
        try:
            table[k] = json.loads(v)
        except ValueError:
            table[k] = v
    try:
        load_settings(settings_type, table, origin=flag)
    except SettingsError as e:
        raise ValueError(str(e)) from None
    return table


#: [actors.asr] / [actors.vad] settings for the run (--asr / --vad key=value)
ASR_OVERRIDES: dict[str, object] = {}
VAD_OVERRIDES: dict[str, object] = {}
SECTIONS = ("latency", "endpointing", "distributed", "stop", "false_stops", "baseline", "rtf", "memory", "idle")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer recordings and stop trials")
    ap.add_argument("--only", metavar="LIST", help=f"comma-separated sections to run (default all): {','.join(SECTIONS)}")
    ap.add_argument("--asr", action="append", default=[], metavar="KEY=VALUE",
                    help="an ASR actor setting for the runs through the actors (e.g. cpu_threads=1); repeatable")
    ap.add_argument("--vad", action="append", default=[], metavar="KEY=VALUE",
                    help="a VAD actor setting for the runs through the actors (e.g. pause_ms=32); repeatable")
    ap.add_argument("--png", default=str(ROOT / "out" / "latency-stages.png"),
                    help="where the per-utterance stage chart goes (default out/latency-stages.png)")
    ap.add_argument("--idle-child", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--memory-child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.idle_child:
        asyncio.run(_idle_child(args.idle_child))
        return
    if args.memory_child:
        asyncio.run(_memory_child(Path(args.memory_child)))
        return
    from vta_runtime.actors.asr import AsrActorSettings
    from vta_runtime.actors.vad import VadSettings

    for table, kvs, flag, kind in ((ASR_OVERRIDES, args.asr, "--asr", AsrActorSettings),
                                   (VAD_OVERRIDES, args.vad, "--vad", VadSettings)):
        try:
            table.update(parse_overrides(kvs, kind, flag))
        except ValueError as e:
            ap.error(str(e))
    only = set(args.only.split(",")) if args.only else set(SECTIONS)
    unknown = only - set(SECTIONS)
    if unknown:
        ap.error(f"unknown section(s) {', '.join(sorted(unknown))}; known: {', '.join(SECTIONS)}")
    tmp = Path(tempfile.mkdtemp(prefix="vta-latency-"))
    ok = lambda c: "ok" if c else "MISS"  # noqa: E731
    summary: list[str] = []
    items = make_items(tmp, args.quick) if only & {"latency", "endpointing", "distributed", "baseline", "rtf"} else []
    series: dict[str, list[float]] = {}
    if "latency" in only:
        print(f"{len(items)} recordings ({sum(i.kind == 'synth' for i in items)} synthesized, "
              f"{sum(i.kind == 'real' for i in items)} real), streamed in real time through the actors")
        info = asyncio.run(run_latency(items, tmp))
        print_items(items, "lat")
        series = {k: [i.lat[k] for i in items if isinstance(i.lat.get(k), float) and (i.motion or k != "first_command")]
                  for k in LAT_STAGES}
        for k, v in series.items():
            print(f"true speech end -> {k:13s}: p50 {pct(v, 50):6.0f} ms  p95 {pct(v, 95):6.0f} ms  (n={len(v)})")
        motion = [i for i in items if i.motion]
        missed = [f"{i.text!r} heard {i.lat.get('heard', '')!r} -> {i.lat.get('outcome', '?')}" for i in motion
                  if not isinstance(i.lat.get("first_command"), float)]
        others = ", ".join(f"{i.text!r} -> {i.lat.get('outcome', '?')}" for i in items if not i.motion)
        print(f"first command: {len(motion) - len(missed)} of {len(motion)} motion commands"
              + (f"; MISSED (misheard or not acted on): {'; '.join(missed)}" if missed else "") + f"; not counted, no motion command by itself (the "
              f"dialog's decision; one may answer the question before it): {others}")
        print_split(items, "lat")
        print(f"speculative finals used: {info['speculative_hits']}")
        print(f"chart: {write_chart(items, Path(args.png))}")
        f = series["first_command"]
        summary.append(f"first command p50 {pct(f, 50):.0f} ms [{ok(pct(f, 50) <= TARGETS['first_p50'])}] "
                       f"p95 {pct(f, 95):.0f} ms [{ok(pct(f, 95) <= TARGETS['first_p95'])}] "
                       f"({len(f)}/{len(motion)} motion commands; load {os.getloadavg()[0]:.1f})")
    if "endpointing" in only:
        print(f"uptime: {os.getloadavg()[0]:.1f} load; stages from the true speech end, offline (ms, p50 / p95):")
        stages = endpointing(items)
        for name, st in stages.items():
            print(f"  {name:6s} " + "  ".join(f"{k} {pct(v, 50):.0f} / {pct(v, 95):.0f}" for k, v in st.items())
                  + f"  (n={len(st.get('end', []))})")
        now, before = stages["now"].get("end", []), stages["before"].get("end", [])
        summary.append(f"endpointing (offline, no competition) end p50 {pct(now, 50):.0f} ms p95 {pct(now, 95):.0f} ms "
                       f"(before: {pct(before, 50):.0f} / {pct(before, 95):.0f} ms)")
    if "distributed" in only:
        asyncio.run(run_latency(items, tmp, distributed=True))
        print("the same recordings through `vta up` (router + one process per actor), a remote microphone:")
        print_items(items, "dlat")
        print_split(items, "dlat")
        print(f"{'from the true speech end':27s}  {'embedded p50/p95':>18s}  {'distributed p50/p95':>20s}")
        for k in LAT_STAGES:
            e = [i.lat[k] for i in items if isinstance(i.lat.get(k), float) and (i.motion or k != "first_command")]
            d = [i.dlat[k] for i in items if isinstance(i.dlat.get(k), float) and (i.motion or k != "first_command")]
            print(f"  {k:25s}  {pct(e, 50):7.0f} / {pct(e, 95):5.0f} ms  {pct(d, 50):8.0f} / {pct(d, 95):5.0f} ms")
        d = [i.dlat["first_command"] for i in items if isinstance(i.dlat.get("first_command"), float) and i.motion]
        e = series.get("first_command", [])
        gap = pct(d, 50) - pct(e, 50)
        summary.append(f"distributed first command p50 {pct(d, 50):.0f} ms p95 {pct(d, 95):.0f} ms"
                       + (f" ({gap:+.0f} ms vs embedded) [{ok(gap <= 30)}]" if e else ""))
    if "stop" in only:
        stops = asyncio.run(run_stops(tmp, 4 if args.quick else 8))
        sms = [s["ms"] for s in stops if s["ms"] == s["ms"]]
        for s in stops:
            print(f"  stop {s['kind']:12s}: {s['ms']:6.0f} ms (e-stop out at {s['heard_ms']:5.0f} ms, by the {s['by']}; "
                  f"asr busy at the stop: {s['asr_busy']}, robot speed before {s['speed_before']:.2f} m/s)")
            if s.get("check_ms", float("nan")) == s.get("check_ms"):
                print(f"      the spotter's check: its audio up to {s['checked_to_ms']:5.0f} ms, which reached the "
                      f"spotter {s['arrived_ms']:3.0f} ms after capture; began {s['waited_ms']:3.0f} ms after capture, "
                      f"took {s['check_ms']:3.0f} ms")
        print(f"stop: end of 'stop' -> zero velocity commanded: p50 {pct(sms, 50):.0f} ms p95 {pct(sms, 95):.0f} ms "
              f"({len(sms)}/{len(stops)} stopped; asr busy in {sum(s['asr_busy'] for s in stops)})")
        summary.append(f"stop p95 {pct(sms, 95):.0f} ms [{ok(pct(sms, 95) <= TARGETS['stop_p95'])}] "
                       f"({len(sms)}/{len(stops)} stopped)")
    if "false_stops" in only:
        fs, ft, sc, st = false_stop_rate()
        print(f"false stops on ordinary speech: {fs}/{ft} ({fs / ft:.1%}); real 'stop' clips caught: {sc}/{st}")
        summary.append(f"false stops {fs}/{ft}; real stops caught {sc}/{st}")
    if "baseline" in only:
        base = baseline(items)
        bt = base["transcript_ms"]
        rtf_ms = pct(base["window_cost_ms"], 50)
        print(f"baseline (5 s windows + transcribe()): transcript p50 {pct(bt, 50):.0f} ms p95 {pct(bt, 95):.0f} ms; "
              f"window cost p50 {rtf_ms:.0f} ms (RTF {rtf_ms / 5000:.3f})")
        if series.get("transcript"):
            tr_, f = series["transcript"], series["first_command"]
            # the baseline's first command = its transcript + our own parse->command overhead
            over = [i.lat["first_command"] - i.lat["transcript"] for i in items if "first_command" in i.lat
                    and "transcript" in i.lat]
            bfirst = [b + pct(over, 50) for b in bt]
            summary.append(f"transcript p50 {pct(tr_, 50):.0f} ms vs baseline {pct(bt, 50):.0f} ms "
                           f"({pct(bt, 50) / pct(tr_, 50):.1f}x faster; first command {pct(bfirst, 50) / pct(f, 50):.1f}x)")
    if "rtf" in only:
        from vta_runtime.hearing import AsrSettings, Transcriber, load_audio

        tr = Transcriber(AsrSettings()).load()
        ms, au = 0.0, 0.0
        for it in items:
            x = load_audio(it.path)
            ms += tr.transcribe(x).asr_ms
            au += x.size / SR
        rtf = ms / 1000.0 / au
        print(f"ASR real-time factor (our Transcriber, short window, whole recordings): {rtf:.3f}")
        summary.append(f"RTF {rtf:.3f}")
    if "memory" in only:
        rows, peak, spot_peak, pss = memory_table(tmp)
        print("memory of the embedded runtime, RSS added by each part as it loads (MB):")
        for name, mb in rows:
            print(f"  {mb:7.1f}  {name}")
        print(f"  {peak:7.1f}  peak of the main process (the demo, recorder on)")
        print(f"  {spot_peak:7.1f}  peak of the stop spotter's own process (its VAD and tiny.en; not in the above)")
        print(f"  {pss:7.1f}  both processes after the demo, shared library pages counted once (PSS)")
        rss, spot = peak_rss_mb(tmp)
        rss_nr, spot_nr = peak_rss_mb(tmp, "--no-record")
        print(f"peak RSS of `vta run --fast` (demo): {rss:.0f} MB (+ the spotter process {spot:.0f} MB = {rss + spot:.0f}"
              f" MB); with --no-record: {rss_nr:.0f} MB (+ {spot_nr:.0f} = {rss_nr + spot_nr:.0f} MB)")
        # the robot is both processes: the target holds for their sum
        summary.append(f"RSS {rss + spot:.0f} MB [{ok(rss + spot <= TARGETS['rss_mb'])}] (main {rss:.0f} + spotter "
                       f"process {spot:.0f} MB; --no-record {rss_nr + spot_nr:.0f} MB)")
    if "idle" in only:
        cpu, spot = idle_cpu()
        print(f"idle CPU, mic + VAD listening: {cpu:.1f}% of one core; the stop spotter's process listening too: "
              f"{spot:.1f}% (together {cpu + spot:.1f}%)")
        summary.append(f"idle CPU {cpu:.1f}% + spotter {spot:.1f}% [{ok(cpu + spot <= TARGETS['idle_cpu'])}]")
    print("SUMMARY " + "; ".join(summary))


if __name__ == "__main__":
    main()
