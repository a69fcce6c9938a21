"""Where a real stop's time goes under load: benchmarks/load.py --actors, with each stop of the full robots traced.

    python benchmarks/stop_trace.py --actors --quick --all-stops [load.py's other flags]

Runs load.py's --actors benchmark as it is, and in each full-robot process also writes down, per robot: when the
spotter's check that heard a stop took its audio (the capture time of the newest sample checked), began and ended
(its line arrived), when the ASR actor published the e-stop, when the observer on the robots' event loop got it,
and when the humanoid commanded zero velocity (HomeSim.halt from zenoh's thread where there is one, else HumanoidActor._stop on the loop); plus the event loop's stalls (a 5 ms sleep
that woke over 20 ms late). Afterwards, per real "stop" clip of the fleet run: word end -> each of those.

Columns, ms from the word's end: audio (the newest sample the stop check heard), chk0 / chk1 (that check began /
its line came), pub (the e-stop published), obs (the observer had it), zero v (the body commanded zero velocity);
then ms: arr (how late the newest audio reached the spotter), wait (its capture -> the check began), turn (of that, the
wait for the turn among the spotters of one process), chk (the check itself; before the turn was split out, chk held
the turn's wait too). Per robot, over all its spotter's checks: the turn's wait and the check, on average.
"""
from __future__ import annotations

import asyncio
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _p in (str(ROOT), str(ROOT / "benchmarks")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import load  # noqa: E402

TRACE: dict = {"clock": [], "humanoid": [], "asr_pub": [], "stalls": [], "hits": {}, "obs": {}, "in_thread": [],
               "stacks": {}, "spent": {}}


def _instrument_worker(work: Path) -> None:
    import latency

    from vta_runtime.actors.asr import AsrActor
    from vta_runtime.actors.humanoid import HumanoidActor

    real_mono_of = latency.ChunkClock.mono_of

    def mono_of(self, t_stream):
        v = real_mono_of(self, t_stream)
        TRACE["clock"].append((getattr(self, "_robot", "?"), v))
        return v

    real_init = latency.ChunkClock.__init__

    def init(self, bus):
        real_init(self, bus)
        self._robot = bus.robot

    latency.ChunkClock.__init__, latency.ChunkClock.mono_of = init, mono_of

    real_stop = HumanoidActor._stop

    def h_stop(self, reason):
        TRACE["humanoid"].append((self.robot, time.monotonic(), reason[:60]))
        real_stop(self, reason)

    HumanoidActor._stop = h_stop
    from vta_runtime.sim import HomeSim

    real_halt = getattr(HomeSim, "halt", None)
    if real_halt is not None:  # the body's stop from zenoh's thread (where there is one), ahead of the loop's
        def halt(self, reason=""):
            TRACE["humanoid"].append((getattr(self, "_trace_robot", "?"), time.monotonic(), "halt: " + reason[:50]))
            real_halt(self, reason)

        HomeSim.halt = halt
    real_estop = AsrActor.estop

    def a_estop(self, reason, *a, **kw):
        t = time.monotonic()
        real_estop(self, reason, *a, **kw)
        TRACE["asr_pub"].append((self.robot, t, time.monotonic(), reason[:60]))

    AsrActor.estop = a_estop

    real_open, real_close = load._open_robots, load._close_robots

    async def open_robots(robots, names, tmp):
        first, out = await real_open(robots, names, tmp)

        async def watch() -> None:
            while True:
                t = time.monotonic()
                await asyncio.sleep(0.005)
                late = time.monotonic() - t - 0.005
                if late > 0.02:
                    TRACE["stalls"].append((t, late))

        asyncio.get_running_loop().create_task(watch())
        from vta_runtime import keys

        for rb in out:  # when zenoh's thread had each e-stop (what the loop's humanoid gets later)
            rb["bus"].subscribe_in_thread(keys.ESTOP, lambda k, msg, r=rb["robot"]: TRACE["in_thread"].append(
                (r, time.monotonic(), msg.source, msg.t_mono)))
        import threading
        import traceback

        loop_tid = threading.get_ident()
        beat = [time.monotonic()]

        async def tick() -> None:
            while True:
                beat[0] = time.monotonic()
                await asyncio.sleep(0.005)

        asyncio.get_running_loop().create_task(tick())

        def sampler() -> None:  # where the loop's thread is while the loop is late (> 30 ms since its last beat)
            while True:
                time.sleep(0.01)
                if time.monotonic() - beat[0] > 0.03:
                    f = sys._current_frames().get(loop_tid)
                    if f is not None:
                        st = traceback.extract_stack(f)
                        key = " < ".join(f"{Path(x.filename).name}:{x.name}" for x in st[::-1][:4])
                        TRACE["stacks"][key] = TRACE["stacks"].get(key, 0) + 1

        threading.Thread(target=sampler, daemon=True).start()
        for rb in out:
            rb["actors"]["humanoid"].sim._trace_robot = rb["robot"]
        return first, out

    async def close_robots(first, robots):
        for rb in robots:
            proc = rb["actors"]["asr"]._spotter_proc
            TRACE["hits"][rb["robot"]] = [(t, h) for t, h in (proc.hits if proc else [])]
            TRACE["spent"][rb["robot"]] = {"checks": proc.checks if proc else 0, **getattr(proc, "spent", {})}
            TRACE["obs"][rb["robot"]] = [(s.t_mono, s.source, s.reason[:60]) for s in rb["obs"].stops]
        (work / f"trace-{os.getpid()}.json").write_text(json.dumps(TRACE))
        await real_close(first, robots)

    load._open_robots, load._close_robots = open_robots, close_robots


def _spawn(args: list[str]):
    import subprocess

    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, str(Path(__file__).resolve()), *args], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL)


def _pct(xs, q):
    xs = sorted(x for x in xs if x == x)
    return xs[min(len(xs) - 1, int(round(q / 100 * (len(xs) - 1))))] if xs else float("nan")


def report(work: Path) -> None:
    for tag in ("solo", "fleet"):
        rows = [r for p in sorted(work.glob(f"{tag}-speech*.json")) for r in json.loads(p.read_text())["rows"]]
        traces = [json.loads(p.read_text()) for p in sorted(work.glob(f"{tag}-trace-*.json"))]
        tr = {k: [] for k in ("clock", "humanoid", "asr_pub", "stalls", "in_thread")}
        stacks: dict = {}
        hits, obs, spent = {}, {}, {}
        for t in traces:
            for k in tr:
                tr[k] += t[k]
            hits.update(t["hits"])
            spent.update(t.get("spent", {}))
            for k, v in t.get("stacks", {}).items():
                stacks[k] = stacks.get(k, 0) + v
            obs.update(t["obs"])
        print(f"\n== {tag}: per real 'stop' clip, ms from the word's end (t_true) ==")
        for rob, sp in sorted(spent.items()):  # every check of the spotter, not only the ones that heard a stop
            n = max(1, sp.get("checks", 0))
            if "turn_ms" in sp:
                print(f"  {rob}: {sp.get('checks', 0)} checks, waiting for the turn {sp['turn_ms'] / n:.0f} ms a check "
                      f"({100 * sp.get('waits', 0) / n:.0f}% waited), checking {sp['check_ms'] / n:.0f} ms a check")
        print(f"{'robot':>7} {'clip':>22} {'audio':>6} {'chk0':>6} {'chk1':>6} {'pub':>6} {'obs':>6} {'zero v':>7} "
              f"{'pub->0v':>7} {'arr':>5} {'wait':>5} {'turn':>5} {'chk':>5} {'stall':>6}  heard")
        by_robot: dict[str, list] = {}
        for rob, v in tr["clock"]:
            by_robot.setdefault(rob, []).append(v)
        per_robot_rows: dict[str, list] = {}
        for r in rows:
            per_robot_rows.setdefault(r["robot"], []).append(r)
        agg = {k: [] for k in ("zero", "pub0v", "obs", "pub", "pub->thread")}
        for rob, rs in per_robot_rows.items():
            marks = by_robot.get(rob, [])
            pairs = [(marks[2 * i], marks[2 * i + 1]) for i in range(len(marks) // 2)]
            begins = [b for _, b in pairs][1:] + [float("inf")]
            for r, (t_true, t_begin), t_next in zip(rs, pairs, begins):
                if r["text"] != "stop":
                    continue
                win = lambda t: t_begin <= t < min(t_next, t_true + 5.0)  # noqa: E731
                hs = [h for _, h in hits.get(rob, []) if win(h.get("t_mono", 0.0) + 1e-3)]
                pubs = [p for p in tr["asr_pub"] if p[0] == rob and win(p[1])]
                pub_t = pubs[0][1] if pubs else float("inf")
                zs = [z for z in tr["humanoid"] if z[0] == rob and win(z[1]) and z[1] >= pub_t]
                ins = [z for z in tr["in_thread"] if z[0] == rob and win(z[1]) and z[1] >= pub_t]
                os_ = [o for o in obs.get(rob, []) if o[1] == "asr" and win(o[0])]
                ms = lambda t: (t - t_true) * 1000.0  # noqa: E731
                h = hs[0] if hs else None
                line_t = next((t for t, hh in hits.get(rob, []) if hh is h), None)
                pub = pubs[0][1] if pubs else float("nan")
                zero = min(z[1] for z in zs) if zs else float("nan")
                ob = os_[0][0] if os_ else float("nan")
                st = sum(late for t, late in tr["stalls"] if win(t) and t <= (zero if zero == zero else t_true + 2))
                worst = max([late for t, late in tr["stalls"] if win(t) and t <= (zero if zero == zero else t_true + 2)],
                            default=0.0)
                chk0 = ms(h["t_mono"] + h["waited_ms"] / 1000.0) if h else float("nan")
                chk1 = ms(line_t) if line_t else float("nan")
                print(f"{rob:>7} {r['clip'][:22]:>22} {ms(h['t_mono']) if h else float('nan'):6.0f} {chk0:6.0f} "
                      f"{chk1:6.0f} {ms(pub):6.0f} {ms(ob):6.0f} {ms(zero):7.0f} {(zero - pub) * 1000:7.0f} "
                      f"{h['arrived_ms'] if h else float('nan'):5.0f} {h['waited_ms'] if h else float('nan'):5.0f} "
                      f"{h.get('turn_ms', float('nan')) if h else float('nan'):5.0f} "
                      f"{h['check_ms'] if h else float('nan'):5.0f} {worst * 1000:6.0f}  "
                      f"{(h or {}).get('stop', '')!r} / {pubs[0][3] if pubs else ''!r}")
                agg["zero"].append(ms(zero))
                agg["pub0v"].append((zero - pub) * 1000)
                agg["obs"].append(ms(ob))
                agg["pub"].append(ms(pub))
                agg["pub->thread"].append((ins[0][1] - pub) * 1000 if ins else float("nan"))
        for k, v in agg.items():  # (zero: word end -> zero velocity; pub: -> e-stop published; obs: -> observed)
            print(f"  {k}: p50 {_pct(v, 50):.0f} p95 {_pct(v, 95):.0f} max {max([x for x in v if x == x], default=float('nan')):.0f} ms "
                  f"(n {sum(x == x for x in v)}/{len(v)})")
        stalls = [late * 1000 for _, late in tr["stalls"]]
        print(f"  event loop stalls > 20 ms: {len(stalls)}, p50 {_pct(stalls, 50):.0f} p95 {_pct(stalls, 95):.0f} "
              f"max {max(stalls, default=0):.0f} ms")
        tot = sum(stacks.values()) or 1
        for k, v in sorted(stacks.items(), key=lambda kv: -kv[1])[:12]:
            print(f"  {100 * v / tot:5.1f}%  {k}")


def main() -> int:
    argv = sys.argv[1:]
    if argv[:1] == ["--report"]:  # the traces of an earlier run again
        report(Path(argv[1]))
        return 0
    if "--worker" in argv:
        work = Path(argv[argv.index("--work") + 1])
        tag = Path(argv[argv.index("--ready") + 1]).name.split("-")[0]
        if argv[argv.index("--worker") + 1] == "speech":
            _instrument_worker(work)
            real_close = load._close_robots

            async def close_tagged(first, robots):  # the trace's name carries the run's tag
                await real_close(first, robots)
                for p in work.glob(f"trace-{os.getpid()}.json"):
                    p.rename(work / f"{tag}-{p.name}")

            load._close_robots = close_tagged
        return load.main(argv)
    load._spawn = _spawn
    import tempfile

    work = Path(tempfile.mkdtemp(prefix="vta-stop-trace-"))
    json_out = work / "out.json"
    real_tmp = tempfile.TemporaryDirectory

    class _Keep:  # the fleet's work folder stays (its traces), under ours
        def __init__(self, prefix=""):
            self.name = str(work)

        def __enter__(self):
            return self.name

        def __exit__(self, *a):
            return False

    load.tempfile.TemporaryDirectory = _Keep
    try:
        rc = load.main(argv + ["--json", str(json_out)])
    finally:
        load.tempfile.TemporaryDirectory = real_tmp
        report(work)
    print(f"(traces in {work})")
    return rc


if __name__ == "__main__":
    sys.exit(main())
