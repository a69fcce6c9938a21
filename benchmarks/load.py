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
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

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
        ctl[r].publish(keys.GOAL, m.ActionGoal(robot=r, goal_id=str(c["goals"]), action="turn", args={"degrees": 1.0}))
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
    ap.add_argument("--robots", default="1,4,16", help="comma-separated robot counts")
    ap.add_argument("--duration", type=float, default=LoadSettings.duration_s, help="seconds of load per count")
    ap.add_argument("--secure", action="store_true", help="through the secure profile (TLS, auth, ACL)")
    ap.add_argument("--json", help="also write the rows here")
    # worker mode (internal)
    ap.add_argument("--worker", choices=["source", "sink"], help=argparse.SUPPRESS)
    ap.add_argument("--endpoint", help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--creds", default="{}", help=argparse.SUPPRESS)
    ap.add_argument("--ready", help=argparse.SUPPRESS)
    ap.add_argument("--stop", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.worker:
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
        creds = json.loads(a.creds)
        if a.worker == "source":
            res = asyncio.run(run_sources(a.endpoint, a.n, a.duration, creds))
        else:
            res = asyncio.run(run_sinks(a.endpoint, a.n, creds, Path(a.ready), Path(a.stop)))
        Path(a.out).write_text(json.dumps(res))
        return 0
    try:
        counts = tuple(int(x) for x in a.robots.split(",") if x.strip())
    except ValueError:
        ap.error(f"--robots must be comma-separated integers, got {a.robots!r}")
    if not counts or any(c < 1 or c > 256 for c in counts) or not 1 <= a.duration <= 3600:
        ap.error("robot counts must be 1..256 and --duration 1..3600 s")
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
