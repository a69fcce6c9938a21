"""Load benchmark: N simulated robots through one zenoh router on this machine.

    python benchmarks/load.py                       # N = 1, 4, 16; 10 s each; plain tcp router
    python benchmarks/load.py --robots 1,4 --duration 20 --secure   # through the secure profile (TLS + auth + ACL)

What one simulated robot is (robot ids robot1..N; real Bus, real zenoh, real message types and QoS):

* its microphone: ``AudioChunk`` of 512 float32 samples (32 ms, 2 KiB) at real-time rate on
  ``vta/<r>/mic/audio`` (droppable), consumed by its VAD stand-in, which counts what arrives;
* its controller: an ``ActionGoal`` every 100 ms on ``vta/<r>/controller/goal`` (command QoS),
  consumed by its body, which checks every sequence number arrives (loss must be zero);
* its stop path: an ``EStop`` every 500 ms on ``vta/<r>/mic/estop`` (urgent QoS), received by the body
  on ``vta/<r>/*/estop``; the latency is publish -> handled on the body's event loop (CLOCK_MONOTONIC is
  shared by every process of the machine);
* its body: a ``RobotState`` at 30 Hz on ``vta/<r>/humanoid/state`` (droppable), read by the controller side.

Every robot's source roles (mic, controller) live in one process and every robot's sink roles
(VAD, body) in another, so that every message crosses the router; a full actor set per robot
(MuJoCo humanoid, ASR, ...) x16 does not fit 2 cores and would measure the actors, not the bus.
Router CPU (% of one core, over the run) and peak RSS come from psutil.

The real actors of several robots on this machine (`--actors`):

    python benchmarks/load.py --actors [--robots 16 --speech-robots 3] [--quick]

First one full robot alone (mic -> vad -> asr -> intent -> recovery -> controller -> humanoid, in real
time), then --speech-robots full robots in one process (one Bus per robot on one zenoh session,
`Bus.for_robot`; the process's one Silero session and one copy of the Whisper weights serve them all)
and the rest of the --robots on the text path (intent -> recovery -> controller -> humanoid) in another,
a typed command each every --text-period s. Every full robot plays the latency benchmark's recordings
(synthesized commands, real Speech Commands clips) as its microphone in real time, in its own order,
starting 0.9 s after the previous one, so that their speech overlaps. Reported: speech end -> first
actuator command per full robot against the robot alone (target: within 1.5x), text commands lost
(target 0), memory and CPU of both processes.
"""
from __future__ import annotations

import argparse
import asyncio
import functools
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _p in (str(ROOT), str(ROOT / "benchmarks")):  # the runtime, and latency.py's recordings and clock
    if _p not in sys.path:
        sys.path.insert(0, _p)

AUDIO_PERIOD_S = 512 / 16000
GOAL_PERIOD_S = 0.1
ESTOP_PERIOD_S = 0.5
STATE_PERIOD_S = 1 / 30


@dataclass
class LoadSettings:
    """Benchmark settings (defaults: N = 1, 4, 16; 10 s per N; plain router)."""

    robots: tuple[int, ...] = (1, 4, 16)
    duration_s: float = 10.0
    drain_s: float = 2.0
    secure: bool = False


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _buses(endpoint: str, config_file: str | None, robots: list[str]) -> dict:
    """One zenoh session per role and process, shared by one Bus per robot (a Bus is bound to a robot id)."""
    from vta_runtime.bus import Bus, BusConfig

    first = Bus.open(BusConfig(robot=robots[0], mode="client", connect=[endpoint], config_file=config_file))
    return {r: first if i == 0 else Bus(first.session, BusConfig(robot=r)) for i, r in enumerate(robots)}


def _close(buses: dict) -> None:
    for b in reversed(list(buses.values())):
        b.close()  # the first one, closed last, closes the shared session


def _robot_ids(n: int) -> list[str]:
    return [f"robot{i}" for i in range(1, n + 1)]


# ---- worker: the sources (mic + controller of every robot) ---------------------------------------
async def run_sources(endpoint: str, n: int, duration: float, creds: dict[str, str | None]) -> dict:
    import numpy as np

    from vta_runtime import keys
    from vta_runtime import messages as m
    from vta_runtime.messages.actions import Turn

    robots = _robot_ids(n)
    # one session per role and robot: a Bus is bound to one robot id
    mic = _buses(endpoint, creds.get("mic"), robots)
    ctl = _buses(endpoint, creds.get("controller"), robots)
    sent = {r: {"goals": 0, "audio": 0, "estops": 0} for r in robots}
    states = {r: 0 for r in robots}
    subs = [ctl[r].subscribe(keys.ROBOT_STATE, on_message=lambda k, msg, r=r: states.__setitem__(r, states[r] + 1))
            for r in robots]
    pcm = (np.random.default_rng(0).standard_normal(512).astype("<f4") * 0.01).tobytes()
    await asyncio.sleep(1.0)  # declarations reach the router before the clock starts
    t_end = time.monotonic() + duration

    async def periodic(period: float, fn) -> None:
        nxt = time.monotonic()
        while nxt < t_end:
            fn()
            nxt += period
            await asyncio.sleep(max(0.0, nxt - time.monotonic()))

    def audio(r: str) -> None:
        c = sent[r]
        mic[r].publish(keys.AUDIO, m.AudioChunk(robot=r, seq=c["audio"], pcm=pcm, t_audio=c["audio"] * AUDIO_PERIOD_S),
                       actor="mic")
        c["audio"] += 1

    def goal(r: str) -> None:
        c = sent[r]
        ctl[r].publish(keys.GOAL, m.ActionGoal(robot=r, goal_id=str(c["goals"]), step=Turn(angle_deg=1.0)))
        c["goals"] += 1

    def estop(r: str) -> None:
        c = sent[r]
        mic[r].publish(keys.ESTOP, m.EStop(robot=r, reason=str(c["estops"]), source="mic"), actor="mic")
        c["estops"] += 1

    tasks = []
    for i, r in enumerate(robots):
        # stagger the robots so that their periods do not all fire at the same instant
        await asyncio.sleep(0.003)
        tasks += [asyncio.ensure_future(periodic(AUDIO_PERIOD_S, lambda r=r: audio(r))),
                  asyncio.ensure_future(periodic(GOAL_PERIOD_S, lambda r=r: goal(r))),
                  asyncio.ensure_future(periodic(ESTOP_PERIOD_S, lambda r=r: estop(r)))]
    await asyncio.gather(*tasks)
    await asyncio.sleep(0.5)
    for s in subs:
        s.close()
    _close(mic)
    _close(ctl)
    return {"sent": sent, "states_seen": states}


# ---- worker: the sinks (VAD + body of every robot) -----------------------------------------------
async def run_sinks(endpoint: str, n: int, creds: dict[str, str | None], ready: Path, stop_file: Path) -> dict:
    from vta_runtime import keys
    from vta_runtime import messages as m

    robots = _robot_ids(n)
    body = _buses(endpoint, creds.get("humanoid"), robots)
    vad = _buses(endpoint, creds.get("vad"), robots)
    goals = {r: set() for r in robots}
    audio = {r: 0 for r in robots}
    estops = {r: set() for r in robots}
    lat_ms: list[float] = []
    bad = 0

    def on_goal(r: str, _k: str, msg) -> None:
        nonlocal bad
        if isinstance(msg, m.ActionGoal) and msg.robot == r:
            goals[r].add(int(msg.goal_id))
        else:
            bad += 1

    def on_estop(r: str, _k: str, msg) -> None:
        nonlocal bad
        if isinstance(msg, m.EStop) and msg.robot == r:
            lat_ms.append((time.monotonic() - msg.t_mono) * 1000.0)
            estops[r].add(int(msg.reason))
        else:
            bad += 1

    def on_audio(r: str, _k: str, msg) -> None:
        audio[r] += 1

    subs = []
    for r in robots:
        subs.append(body[r].subscribe(keys.GOAL, on_message=lambda k, msg, r=r: on_goal(r, k, msg)))
        subs.append(body[r].subscribe(keys.ESTOP, on_message=lambda k, msg, r=r: on_estop(r, k, msg)))
        subs.append(vad[r].subscribe(keys.AUDIO, on_message=lambda k, msg, r=r: on_audio(r, k, msg)))
    await asyncio.sleep(1.0)
    ready.write_text("ready")

    async def states(r: str) -> None:
        nxt = time.monotonic()
        while not stop_file.exists():
            body[r].publish(keys.ROBOT_STATE, m.RobotState(robot=r, sim_time=time.monotonic()))
            nxt += STATE_PERIOD_S
            await asyncio.sleep(max(0.0, nxt - time.monotonic()))

    await asyncio.gather(*(states(r) for r in robots))
    for s in subs:
        s.close()
    _close(body)
    _close(vad)
    return {"goals": {r: sorted(v) for r, v in goals.items()}, "estops": {r: len(v) for r, v in estops.items()},
            "audio": audio, "stop_latency_ms": lat_ms, "bad": bad}


# ---- the real actors of several robots (--actors) -----------------------------------------------
#: a full robot: every actor of `vta run` but the recorder (mic -> vad -> asr -> intent -> recovery ->
#: controller -> humanoid); a text robot: the text path only (intent -> recovery -> controller -> humanoid)
FULL_ACTORS = ("humanoid", "controller", "recovery", "intent", "asr", "vad", "mic")
TEXT_ACTORS = ("humanoid", "controller", "recovery", "intent")
TEXTS = ("turn left", "go to the kitchen", "turn right", "go to the bedroom")
STAGGER_S = 0.9  # full robot i starts speaking i x this late, so that their utterances overlap in part
#: [actors.asr] settings of every full robot, alone and together (--asr key=value)
ASR_OVERRIDES: dict[str, object] = {}


def _status_mb(field: str) -> float:
    """This process's VmRSS (now) or VmHWM (peak) in MB."""
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(field + ":")) / 1024.0


async def _open_robots(robots: list[str], names: tuple[str, ...], tmp: Path) -> tuple:
    """Every robot's actors in this process on one embedded zenoh session (one Bus per robot, sharing the
    process's Silero session and Whisper weights), each robot with its own observer; (first bus, robots)."""
    from vta_runtime.bus import Bus, BusConfig
    from vta_runtime.runtime import EmbeddedRuntime

    first = Bus.open(BusConfig(robot=robots[0], mode="embedded"))
    out = []
    for r in robots:
        bus = first if r == robots[0] else first.for_robot(r)
        over = {"recovery": {"history_dir": str(tmp / f"history-{r}-{os.getpid()}")},
                "mic": {"source": "none", "realtime": True}, "asr": ASR_OVERRIDES}
        rt = await EmbeddedRuntime(names, overrides=over, bus=bus, trace_limit=100).start()
        out.append({"robot": r, "bus": bus, "obs": rt.obs, "actors": rt.actors, "runtime": rt})
    for rb in out:
        await asyncio.wait_for(rb["obs"].world_ready.wait(), 120)
    return first, out


async def _close_robots(first, robots: list[dict]) -> None:
    for rb in robots:
        await rb["runtime"].close()
        if rb["bus"] is not first:
            rb["bus"].close()
    first.close()


async def _wait_file(path: Path, timeout: float = 600.0) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > deadline:
            raise TimeoutError(f"{path} never appeared")
        await asyncio.sleep(0.05)


async def run_speech_robots(ids: list[int], k: int, items: list[dict], tmp: Path, ready: Path,
                            go: Path) -> dict:
    """Full robots number `ids` (of k, 0-based) in this process; each plays every recording in real time as
    its microphone, in its own rotated order, starting STAGGER_S after the previous robot; per recording:
    true speech end -> VAD end, transcript, first actuator command (ActionAccepted) of that robot."""
    robots = [f"robot{i + 1}" for i in ids]
    first, rbs = await _open_robots(robots, FULL_ACTORS, tmp)
    try:
        return await _speak_speech_robots(ids, k, items, rbs, ready, go)
    finally:
        await _close_robots(first, rbs)


async def _speak_speech_robots(ids: list[int], k: int, items: list[dict], rbs: list[dict], ready: Path,
                               go: Path) -> dict:
    from latency import LEAD_S, ChunkClock

    rss_loaded = _status_mb("VmRSS")
    ready.write_text("ready")
    await _wait_file(go)
    cpu0, t0 = time.process_time(), time.monotonic()

    async def speak(i: int, rb: dict) -> list[dict]:
        obs, mic, clock = rb["obs"], rb["actors"]["mic"], ChunkClock(rb["bus"])
        out: list[dict] = []
        heard: list[tuple] = []
        await asyncio.sleep(i * STAGGER_S)
        n = len(items)
        for j in range(n):
            it = items[(j + i * n // max(1, k)) % n]
            known, streams = set(obs.utterances), obs.streams_ended
            t0_stream = mic.t_stream
            await mic.play(it["path"])
            # each file its own stream, as `vta run --audio` plays it: what the VAD heard of it ends with it, and is
            # never credited to the next recording (latency.run_latency)
            mic.end_of_stream()
            await obs.wait_stream_heard(streams, 10.0)
            t_true = clock.mono_of(t0_stream + LEAD_S + it["speech_end_s"])
            deadline = time.monotonic() + 10.0
            recs: list = []
            while time.monotonic() < deadline:  # until it acts, or ends without acting (asked, refused, dropped)
                recs = [obs.utterances[u] for u in obs.order if u not in known and obs.utterances[u].source != "text"]
                if recs and all(r.t_first_command or r.settled.is_set() for r in recs):
                    break
                await asyncio.sleep(0.05)
            heard.append((it, t_true, recs, clock.mono_of(t0_stream)))
        clock.sub.close()
        asr_stops = [st for st in obs.stops if st.source == "asr"]  # the stop path's own
        starts = [h[3] for h in heard[1:]] + [float("inf")]
        for (it, t_true, recs, t_begin), t_next in zip(heard, starts):
            # (read at the end: a first command may come after the next recording began)
            row = {"robot": rb["robot"], "text": it["text"], "kind": it["kind"], "heard": "",
                   "clip": Path(it["path"]).name, "motion": it.get("motion", False)}
            # a real "stop" clip: end of the word -> the first e-stop on the bus from the moment its audio began
            # until the next recording's began (the spotter may hear a stop before the word's true end; back-to-back
            # stop clips: the earlier rule, "no stop within 1 s after the previous clip's", took b87bdb22_nohash_1's
            # stop, heard early, for a second stop of the clip before it, heard late)
            stop_at = [st.t_mono for st in asr_stops if t_begin <= st.t_mono < min(t_next, t_true + 5.0)]
            if it["text"] == "stop" and stop_at:
                row["estop"] = (stop_at[0] - t_true) * 1000.0
            if recs:
                rec = max(recs, key=lambda r: bool(r.t_transcript))
                row["heard"] = rec.transcript
                for name, t in (("vad_end", rec.t_ref), ("transcript", rec.t_transcript),
                                ("first_command", rec.t_first_command)):
                    if t:
                        row[name] = (t - t_true) * 1000.0
            out.append(row)
        return out

    rows = [r for rs in await asyncio.gather(*(speak(i, rb) for i, rb in zip(ids, rbs))) for r in rs]
    cpu = (time.process_time() - cpu0) / (time.monotonic() - t0) * 100.0
    estops = sum(len(rb["obs"].stops) for rb in rbs)
    asr = {rb["robot"]: {"finals": [list(x) for x in rb["actors"]["asr"].final_stats],
                         "stop_checks": rb["actors"]["asr"].stop_checks} for rb in rbs}
    return {"rows": rows, "cpu_pct": cpu, "rss_loaded_mb": rss_loaded, "peak_mb": _status_mb("VmHWM"),
            "estops": estops, "asr": asr}


async def run_text_robots(robots: list[str], period_s: float, tmp: Path, ready: Path, go: Path,
                          stop_file: Path) -> dict:
    """Text-path robots in this process: each gets a typed command every period_s (staggered across the
    robots) until stop_file appears; per command: sent -> first actuator command, or lost."""
    first, rbs = await _open_robots(robots, TEXT_ACTORS, tmp)
    try:
        return await _drive_text_robots(rbs, period_s, ready, go, stop_file)
    finally:
        await _close_robots(first, rbs)


async def _drive_text_robots(rbs: list[dict], period_s: float, ready: Path, go: Path, stop_file: Path) -> dict:
    from vta_runtime import operator

    rss_loaded = _status_mb("VmRSS")
    ready.write_text("ready")
    await _wait_file(go)
    cpu0, t0 = time.process_time(), time.monotonic()
    sent: dict[str, list[str]] = {rb["robot"]: [] for rb in rbs}

    async def drive(i: int, rb: dict) -> None:
        await asyncio.sleep(period_s * i / len(rbs))
        nxt, j = time.monotonic(), i
        while not stop_file.exists():
            uid = operator.send_text(rb["bus"], TEXTS[j % len(TEXTS)], observer=rb["obs"])
            sent[rb["robot"]].append(uid)
            j += 1
            nxt += period_s
            await asyncio.sleep(max(0.0, nxt - time.monotonic()))

    await asyncio.gather(*(drive(i, rb) for i, rb in enumerate(rbs)))
    cpu = (time.process_time() - cpu0) / (time.monotonic() - t0) * 100.0
    deadline = time.monotonic() + 10.0  # the last commands' first goals
    while time.monotonic() < deadline and any(not rb["obs"].utterances[u].t_first_command
                                              for rb in rbs for u in sent[rb["robot"]]):
        await asyncio.sleep(0.1)
    lat, lost = [], []
    for rb in rbs:
        for u in sent[rb["robot"]]:
            rec = rb["obs"].utterances[u]
            if rec.t_first_command:
                lat.append((rec.t_first_command - rec.t_ref) * 1000.0)
            else:
                lost.append({"robot": rb["robot"], "text": rec.transcript, "outcome": rec.outcome or rec.dialog,
                             "reply": rec.reply, "plan": rec.plan_status, "results": rec.results[-1:],
                             "ms": rec.latency_ms(), "sent_s": round(rec.t_ref - t0, 2)})
    return {"sent": sum(len(v) for v in sent.values()), "lat_ms": lat, "lost": lost, "cpu_pct": cpu,
            "rss_loaded_mb": rss_loaded, "peak_mb": _status_mb("VmHWM")}


#: a worker told to end (SIGTERM, SIGINT) that is not gone this long after is ended at once
TERM_GRACE_S = 5.0


async def _until_terminated(work) -> dict | None:
    """A worker's coroutine `work()`, until it returns or SIGTERM/SIGINT comes (the parent's terminate(), Ctrl-C):
    then it is cancelled, its robots closed (each run_* closes them in a finally), and None returned. The signal is
    taken on the event loop (vta_runtime.interrupts), not by a Python handler that raises in whatever code the
    main thread runs: that SystemExit could land inside cleanup code, and asyncio.run then waited for tasks and
    executor threads that never ended (a text worker had to be killed with -9). Should closing hang anyway
    (a zenoh close, a thread that never returns), the process ends itself TERM_GRACE_S after the signal."""
    from vta_runtime.interrupts import Interrupts, until_stopped

    sig = Interrupts()
    task = asyncio.ensure_future(until_stopped(work(), sig.stop))
    stopper = asyncio.ensure_future(sig.stop.wait())
    await asyncio.wait({task, stopper}, return_when=asyncio.FIRST_COMPLETED)
    if sig.interrupted:
        def leave() -> None:
            sys.stderr.flush()
            os._exit(sig.exit_code)

        timer = threading.Timer(TERM_GRACE_S, leave)
        timer.daemon = True
        timer.start()
    stopper.cancel()
    res = await task
    return None if sig.interrupted else res


def _spawn(args: list[str]) -> subprocess.Popen:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, str(Path(__file__).resolve()), *args], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL)


def run_fleet(k: int, m_text: int, items_file: Path, work: Path, period_s: float, tag: str, layout: str) -> dict:
    """K full robots (layout "shared": in one process; "process": one process each) and m_text text robots
    in another process, started together; their results."""
    groups = [list(range(k))] if layout == "shared" else [[i] for i in range(k)]
    ready_t, go, stop_file, out_t = (work / f"{tag}-{x}" for x in ("ready-t", "go", "stop", "text.json"))
    readies = [work / f"{tag}-ready-s{g[0]}" for g in groups]
    outs = [work / f"{tag}-speech{g[0]}.json" for g in groups]
    asr = [x for k, v in ASR_OVERRIDES.items() for x in ("--asr", f"{k}={json.dumps(v)}")]
    procs = [_spawn([*asr, "--worker", "speech", "--ids", ",".join(map(str, g)), "--n", str(k),
                     "--items", str(items_file), "--work", str(work), "--ready", str(r), "--go", str(go),
                     "--out", str(o)])
             for g, r, o in zip(groups, readies, outs)]
    if m_text:
        ids = ",".join(f"robot{i}" for i in range(k + 1, k + m_text + 1))
        procs.append(_spawn(["--worker", "text", "--ids", ids, "--period", str(period_s), "--work", str(work),
                             "--ready", str(ready_t), "--go", str(go), "--stop", str(stop_file), "--out", str(out_t)]))
    try:
        deadline = time.monotonic() + 600
        while not (all(r.exists() for r in readies) and (ready_t.exists() or not m_text)):
            if time.monotonic() > deadline or any(p.poll() is not None for p in procs):
                raise RuntimeError(f"{tag}: a robot process did not come up")
            time.sleep(0.1)
        load = os.getloadavg()[0]
        go.write_text("go")
        for p in procs[:len(groups)]:
            p.wait(1800)
        stop_file.write_text("stop")
        for p in procs[len(groups):]:
            p.wait(120)
        if any(p.returncode for p in procs):
            raise RuntimeError(f"{tag}: a robot process failed ({[p.returncode for p in procs]})")
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
    parts = [json.loads(o.read_text()) for o in outs]
    speech = {"rows": [r for p in parts for r in p["rows"]], "cpu_pct": sum(p["cpu_pct"] for p in parts),
              "rss_loaded_mb": sum(p["rss_loaded_mb"] for p in parts), "peak_mb": sum(p["peak_mb"] for p in parts),
              "estops": sum(p["estops"] for p in parts), "asr": {r: a for p in parts for r, a in p["asr"].items()},
              "processes": len(parts)}
    res = {"speech": speech, "load_at_start": load}
    if m_text:
        res["text"] = json.loads(out_t.read_text())
    return res


def _robot_figures(rows: list[dict]) -> dict[str, dict]:
    by: dict[str, list[float]] = {}
    for r in rows:
        by.setdefault(r["robot"], [])
        if r.get("motion") and isinstance(r.get("first_command"), float):  # motion commands only (latency.Item)
            by[r["robot"]].append(r["first_command"])
    return {rob: {"p50": _pct(v, 50), "p95": _pct(v, 95), "n": len(v),
                  "of": sum(r["robot"] == rob and bool(r.get("motion")) for r in rows)} for rob, v in by.items()}


def _all_stops() -> list[dict]:
    """Every real "stop" clip there is (tests/data, and /work/shared's speech_commands when present)."""
    from latency import DATA, true_end

    from vta_runtime.hearing import load_audio

    found = {p.name: p for p in sorted((DATA / "stop").glob("*.wav"))}
    shared = Path("/work/shared/data/speech_commands/stop")
    found.update({p.name: p for p in sorted(shared.glob("*.wav"))} if shared.is_dir() else {})
    return [{"path": str(p), "kind": "real", "text": "stop", "speech_end_s": true_end(load_audio(p))}
            for p in found.values()]


def actors_benchmark(k: int, n_total: int, period_s: float, quick: bool, json_out: str | None, layout: str,
                     all_stops: bool = False) -> int:
    """One full robot alone, then K full robots and n_total - K text robots at once; per-robot latency."""
    from latency import make_items

    ratio_target = 1.5
    with tempfile.TemporaryDirectory(prefix="vta-load-actors-") as tmp_s:
        tmp = Path(tmp_s)
        items = [{"path": str(it.path), "kind": it.kind, "text": it.text, "speech_end_s": it.speech_end_s,
                  "motion": it.motion} for it in make_items(tmp, quick)]
        if all_stops:
            have = {Path(it["path"]).name for it in items}
            items += [it for it in _all_stops() if Path(it["path"]).name not in have]
        items_file = tmp / "items.json"
        items_file.write_text(json.dumps(items))
        print(f"{len(items)} recordings per full robot, in real time; load average before: "
              f"{os.getloadavg()[0]:.2f}", flush=True)
        solo = run_fleet(1, 0, items_file, tmp, period_s, "solo", layout)
        print(f"one robot alone: done (load average at its start {solo['load_at_start']:.2f})", flush=True)
        fleet = run_fleet(k, n_total - k, items_file, tmp, period_s, "fleet", layout)
        print(f"{k} full + {n_total - k} text robots: done (load average at their start "
              f"{fleet['load_at_start']:.2f})", flush=True)
    base = _robot_figures(solo["speech"]["rows"])["robot1"]
    figs = _robot_figures(fleet["speech"]["rows"])
    print(f"\nspeech end -> first actuator command, per full robot ({os.cpu_count()} CPUs; "
          f"asr {ASR_OVERRIDES or 'defaults'}; "
          f"{n_total - k} text robots beside them, a command each every {period_s:g} s)")
    print(f"{'robot':>8} {'p50':>7} {'p95':>7} {'commands':>9} {'p50 / alone':>12} {'p95 / alone':>12}")
    print(f"{'alone':>8} {base['p50']:>5.0f}ms {base['p95']:>5.0f}ms {base['n']:>4}/{base['of']:<4}")
    worst = 0.0
    for rob, f in figs.items():
        r50, r95 = f["p50"] / base["p50"], f["p95"] / base["p95"]
        worst = max(worst, r50)
        print(f"{rob:>8} {f['p50']:>5.0f}ms {f['p95']:>5.0f}ms {f['n']:>4}/{f['of']:<4} {r50:>11.2f}x {r95:>11.2f}x")
    sp, sf = solo["speech"], fleet["speech"]
    stops = lambda rows: [f"{r['estop']:.0f}" if isinstance(r.get("estop"), float) else "missed"  # noqa: E731
                          for r in rows if r["text"] == "stop"]
    print(f"end of a real 'stop' clip -> e-stop: alone {', '.join(stops(sp['rows']))} ms; together "
          f"{', '.join(stops(sf['rows']))} ms")
    for tag, rows in (("alone", sp["rows"]), ("together", sf["rows"])):
        st = [r for r in rows if r["text"] == "stop"]
        missed = [f"{r['robot']}:{r['clip']} (heard {r['heard']!r})" for r in st if not isinstance(r.get("estop"), float)]
        print(f"real 'stop' clips caught {tag}: {len(st) - len(missed)}/{len(st)}"
              + (f"; missed: {', '.join(missed)}" if missed else ""))
    where = "one process" if layout == "shared" else f"{k} processes"
    print(f"full robots ({where}): alone {sp['rss_loaded_mb']:.0f} MB loaded / {sp['peak_mb']:.0f} MB peak, "
          f"{sp['cpu_pct']:.0f}% CPU; {k} robots {sf['rss_loaded_mb']:.0f} MB / {sf['peak_mb']:.0f} MB peak "
          f"({sf['peak_mb'] / k:.0f} MB a robot), {sf['cpu_pct']:.0f}% CPU")
    missed_heard = sum(1 for r in sf["rows"] if r.get("motion") and not isinstance(r.get("first_command"), float)) - \
        k * (base["of"] - base["n"])
    text_lost, text_sent = 0, 0
    if "text" in fleet:
        t = fleet["text"]
        text_lost, text_sent = len(t["lost"]), t["sent"]
        print(f"text robots: {t['sent']} commands, {len(t['lost'])} lost; sent -> first command p50 "
              f"{_pct(t['lat_ms'], 50):.0f} ms p95 {_pct(t['lat_ms'], 95):.0f} ms; process {t['rss_loaded_mb']:.0f} MB "
              f"loaded / {t['peak_mb']:.0f} MB peak ({t['peak_mb'] / max(1, n_total - k):.0f} MB a robot), "
              f"{t['cpu_pct']:.0f}% CPU")
        for x in t["lost"][:5]:
            print(f"  lost: {x}")
    if json_out:
        Path(json_out).write_text(json.dumps({"solo": solo, "fleet": fleet}, indent=2))
    ok = worst <= ratio_target and text_lost == 0
    print(f"\nsummary: {k} full robots ({where}) + {n_total - k} text robots on {os.cpu_count()} CPUs: worst robot's "
          f"first-command p50 {worst:.2f}x of one robot alone ({base['p50']:.0f} ms) "
          f"[{'ok' if worst <= ratio_target else 'MISS'}: <= {ratio_target}x]; speech commands not acted on "
          f"beyond the alone run: {missed_heard:+d}; text commands lost {text_lost}/{text_sent} "
          f"[{'ok' if text_lost == 0 else 'FAIL'}]")
    return 0 if ok else 1


# ---- orchestration -------------------------------------------------------------------------------
def _pct(xs: list[float], q: float) -> float:
    if not xs:
        return float("nan")
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q / 100 * (len(s) - 1))))]


def run_one(n: int, s: LoadSettings, work: Path) -> dict:
    """One N: a fresh router, the sink and the source processes, and the router's CPU/RSS while they run."""
    import psutil

    port = _free_port()
    creds: dict[str, str | None] = {}
    router_argv = [sys.executable, "-m", "vta_runtime.cli", "router"]
    if s.secure:
        from vta_runtime.security import init_deployment

        d = work / f"secure-{n}"
        init_deployment(d, actors=["mic", "controller", "humanoid", "vad"], port=port)
        router_argv += ["--config", str(d / "router.json5")]
        endpoint = f"tls/127.0.0.1:{port}"
        creds = {u: str(d / "clients" / f"{u}.json5") for u in ("mic", "controller", "humanoid", "vad")}
    else:
        endpoint = f"tcp/127.0.0.1:{port}"
        router_argv += ["--listen", endpoint]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.pop("RUST_LOG", None)
    router = subprocess.Popen(router_argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rp = psutil.Process(router.pid)
    ready, stop_file = work / f"ready-{n}", work / f"stop-{n}"
    sink_out, src_out = work / f"sink-{n}.json", work / f"src-{n}.json"
    worker = [sys.executable, str(Path(__file__).resolve()), "--endpoint", endpoint, "--n", str(n),
              "--creds", json.dumps(creds)]
    sink = src = None
    try:
        _wait_port(port)
        sink = subprocess.Popen([*worker, "--worker", "sink", "--ready", str(ready), "--stop", str(stop_file),
                                 "--out", str(sink_out)], cwd=ROOT, env=env)
        deadline = time.monotonic() + 60
        while not ready.exists():
            if time.monotonic() > deadline or sink.poll() is not None:
                raise RuntimeError("the sink process did not come up")
            time.sleep(0.05)
        cpu0, t0 = rp.cpu_times(), time.monotonic()
        src = subprocess.Popen([*worker, "--worker", "source", "--duration", str(s.duration_s),
                                "--out", str(src_out)], cwd=ROOT, env=env)
        rss_peak = 0
        while src.poll() is None:
            rss_peak = max(rss_peak, rp.memory_info().rss)
            time.sleep(0.2)
        cpu1, t1 = rp.cpu_times(), time.monotonic()
        time.sleep(s.drain_s)
        stop_file.write_text("stop")
        sink.wait(60)
        if src.returncode or sink.returncode:
            raise RuntimeError(f"worker failed (source rc {src.returncode}, sink rc {sink.returncode})")
    finally:
        for p in (src, sink, router):
            if p is not None and p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
    sent, got = json.loads(src_out.read_text()), json.loads(sink_out.read_text())
    robots = _robot_ids(n)
    goals_sent = sum(sent["sent"][r]["goals"] for r in robots)
    goals_lost = sum(len(set(range(sent["sent"][r]["goals"])) - set(got["goals"][r])) for r in robots)
    estops_sent = sum(sent["sent"][r]["estops"] for r in robots)
    estops_lost = estops_sent - sum(got["estops"][r] for r in robots)
    audio_sent = sum(sent["sent"][r]["audio"] for r in robots)
    audio_got = sum(got["audio"][r] for r in robots)
    cpu = (cpu1.user + cpu1.system - cpu0.user - cpu0.system) / max(1e-9, t1 - t0) * 100.0
    lat = got["stop_latency_ms"]
    return {"robots": n, "goals_sent": goals_sent, "goals_lost": goals_lost, "estops_sent": estops_sent,
            "estops_lost": estops_lost, "audio_sent": audio_sent, "audio_dropped": audio_sent - audio_got,
            "stop_p50_ms": _pct(lat, 50), "stop_p95_ms": _pct(lat, 95), "stop_max_ms": max(lat, default=float("nan")),
            "router_cpu_pct": cpu, "router_rss_mib": rss_peak / 2**20, "wrong_robot_or_type": got["bad"],
            "msgs_per_s": (goals_sent + estops_sent + audio_sent) / s.duration_s + n / STATE_PERIOD_S}


def _wait_port(port: int, timeout: float = 15.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), 0.2):
                return
        except OSError:
            time.sleep(0.05)
    raise TimeoutError(f"router not listening on {port}")


def print_table(rows: list[dict], secure: bool) -> None:
    print(f"\nload benchmark ({'secure: TLS + user/password + ACL' if secure else 'plain tcp'} router, "
          f"{os.cpu_count()} CPUs)")
    head = (f"{'robots':>6} {'msg/s':>7} {'goals':>7} {'lost':>5} {'stops':>6} {'lost':>5} {'audio drop':>10} "
            f"{'stop p50':>9} {'p95':>7} {'max':>7} {'router cpu':>10} {'rss':>8}")
    print(head)
    print("-" * len(head))
    for r in rows:
        drop = 100.0 * r["audio_dropped"] / max(1, r["audio_sent"])
        print(f"{r['robots']:>6} {r['msgs_per_s']:>7.0f} {r['goals_sent']:>7} {r['goals_lost']:>5} "
              f"{r['estops_sent']:>6} {r['estops_lost']:>5} {drop:>9.2f}% "
              f"{r['stop_p50_ms']:>7.2f}ms {r['stop_p95_ms']:>5.2f}ms {r['stop_max_ms']:>5.1f}ms "
              f"{r['router_cpu_pct']:>9.1f}% {r['router_rss_mib']:>5.1f}MiB")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--robots", default=None, help="comma-separated robot counts (default 1,4,16; --actors: 16)")
    ap.add_argument("--duration", type=float, default=LoadSettings.duration_s, help="seconds of load per count")
    ap.add_argument("--secure", action="store_true", help="through the secure profile (TLS, auth, ACL)")
    ap.add_argument("--json", help="also write the rows here")
    ap.add_argument("--actors", action="store_true",
                    help="the real actors instead: --speech-robots full robots (ASR) in one process and the rest "
                         "of --robots (one count) on the text path in another, against one full robot alone")
    ap.add_argument("--speech-robots", type=int, default=3, help="full robots with --actors (default 3)")
    ap.add_argument("--text-period", type=float, default=4.0, help="seconds between a text robot's commands (4)")
    ap.add_argument("--quick", action="store_true", help="--actors: fewer recordings")
    ap.add_argument("--all-stops", action="store_true",
                    help="--actors: every full robot also hears every real 'stop' clip there is (catch rate under load)")
    ap.add_argument("--asr", action="append", default=[], metavar="KEY=VALUE",
                    help="--actors: an ASR actor setting of every full robot (e.g. cpu_threads=1); repeatable")
    ap.add_argument("--layout", choices=["shared", "process"], default="shared",
                    help="--actors: the full robots in one process (shared, default) or one process each")
    # worker mode (internal)
    ap.add_argument("--worker", choices=["source", "sink", "speech", "text"], help=argparse.SUPPRESS)
    ap.add_argument("--items", help=argparse.SUPPRESS)
    ap.add_argument("--work", help=argparse.SUPPRESS)
    ap.add_argument("--go", help=argparse.SUPPRESS)
    ap.add_argument("--ids", help=argparse.SUPPRESS)
    ap.add_argument("--period", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--endpoint", help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--creds", default="{}", help=argparse.SUPPRESS)
    ap.add_argument("--ready", help=argparse.SUPPRESS)
    ap.add_argument("--stop", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    from latency import parse_overrides

    from vta_runtime.actors.asr import AsrActorSettings

    try:
        ASR_OVERRIDES.update(parse_overrides(a.asr, AsrActorSettings, "--asr"))
    except ValueError as e:
        ap.error(str(e))
    if a.worker:
        creds = json.loads(a.creds)
        if a.worker == "speech":
            work = functools.partial(run_speech_robots, [int(x) for x in a.ids.split(",")], a.n,
                                     json.loads(Path(a.items).read_text()), Path(a.work), Path(a.ready), Path(a.go))
        elif a.worker == "text":
            work = functools.partial(run_text_robots, a.ids.split(","), a.period, Path(a.work), Path(a.ready),
                                     Path(a.go), Path(a.stop))
        elif a.worker == "source":
            work = functools.partial(run_sources, a.endpoint, a.n, a.duration, creds)
        else:
            work = functools.partial(run_sinks, a.endpoint, a.n, creds, Path(a.ready), Path(a.stop))
        res = asyncio.run(_until_terminated(work))
        if res is None:  # terminated: nothing to report
            return 128 + signal.SIGTERM
        Path(a.out).write_text(json.dumps(res))
        return 0
    a.robots = a.robots or ("16" if a.actors else "1,4,16")
    try:
        counts = tuple(int(x) for x in a.robots.split(",") if x.strip())
    except ValueError:
        ap.error(f"--robots must be comma-separated integers, got {a.robots!r}")
    if not counts or any(c < 1 or c > 256 for c in counts) or not 1 <= a.duration <= 3600:
        ap.error("robot counts must be 1..256 and --duration 1..3600 s")
    if a.actors:
        if len(counts) != 1 or not 1 <= a.speech_robots <= counts[0] or a.text_period <= 0:
            ap.error("--actors takes one --robots count (the total, default 16) >= --speech-robots >= 1")
        return actors_benchmark(a.speech_robots, counts[0], a.text_period, a.quick, a.json, a.layout, a.all_stops)
    s = LoadSettings(robots=counts, duration_s=a.duration, secure=a.secure)
    rows = []
    with tempfile.TemporaryDirectory(prefix="vta-load-") as tmp:
        for n in s.robots:
            rows.append(run_one(n, s, Path(tmp)))
            print(f"robots={n}: done", flush=True)
    print_table(rows, s.secure)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=2))
    lost = sum(r["goals_lost"] + r["estops_lost"] for r in rows)
    worst = max(rows, key=lambda r: r["stop_p95_ms"])
    print(f"\nsummary: command/stop loss {lost} ({'OK' if lost == 0 else 'FAIL'}); worst stop p95 "
          f"{worst['stop_p95_ms']:.2f} ms at {worst['robots']} robots; router at {rows[-1]['robots']} robots: "
          f"{rows[-1]['router_cpu_pct']:.0f}% CPU, {rows[-1]['router_rss_mib']:.0f} MiB")
    return 0 if lost == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
