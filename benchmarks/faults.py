"""Fault benchmark: each fault of issue 13 against one real `vta up` deployment (router + one process per actor,
real time), and what became of the robot and of what it was told.

    python benchmarks/faults.py                  # every fault, plain tcp deployment
    python benchmarks/faults.py --secure         # the same through the secure profile (TLS + auth + ACL)
    python benchmarks/faults.py --only controller_kill,router_kill

Per fault it prints:

* to_rest_s: seconds from the fault to the first robot state at rest (speed < 0.05 m/s; the states'
  CLOCK_MONOTONIC stamps, shared by every process of the machine). For a controller kill also
  from_restart_s: from the new controller's first heartbeat (negative: the body was at rest before it).
* moved_m: how far the robot went from the last state before the fault to the first at rest after it
  (the only evidence across a dead router, which carries no states).
* resumed: whether the robot moved by itself in the 3 s after it came to rest (must be never).
* lost_cmds: commands of the fault that never got a result (within 60 s).
* lost_recs: records lost: commands whose turn or result the history lacks, plus bytes a restarted
  recorder took from an earlier recording (it must never shrink).

Targets: rest within 3.0 s of any actor or router loss, within 0.5 s of a controller restart, 0 resumes,
0 commands without a result, 0 records lost. The last line is a one-line summary.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from vta_runtime import keys  # noqa: E402
from vta_runtime import messages as m  # noqa: E402
from vta_runtime import operator  # noqa: E402
from vta_runtime.bus import Bus, BusConfig, encode  # noqa: E402
from vta_runtime.history import read_latest  # noqa: E402
from vta_runtime.observer import RunObserver  # noqa: E402
from vta_runtime.testing import until  # noqa: E402

ACTORS = ["humanoid", "controller", "recovery", "intent", "recorder", "asr", "vad"]
COMMAND_WAV = ROOT / "vta_runtime" / "assets" / "commands" / "turn_left.wav"
FAULTS = ("controller_kill", "controller_freeze", "forged_heartbeat", "intent_kill", "recovery_kill",
          "humanoid_kill", "router_kill", "router_freeze", "recorder_kill", "asr_restart", "oversized_text")
REST = 0.05


@dataclass
class Outcome:
    """What one fault did."""

    fault: str
    to_rest_s: float | None = None
    moved_m: float | None = None  # from the last state before the fault to the first at rest after it
    from_restart_s: float | None = None
    resumed: bool | None = None
    lost_cmds: int = 0
    lost_recs: int = 0
    note: str = ""
    uids: list[str] = field(default_factory=list)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Deployment:
    """`vta up` in a temporary folder, and the bus of an operator watching it."""

    def __init__(self, tmp: Path, secure: bool) -> None:
        self.tmp, self.secure = tmp, secure
        port = _free_port()
        security = ""
        if secure:
            from vta_runtime.security import init_deployment

            init_deployment(tmp / "secure", actors=[*ACTORS, "mic"], port=port)
            self.endpoint = f"tls/127.0.0.1:{port}"
            security = f'[security]\ndir = "{tmp / "secure"}"\n'
        else:
            self.endpoint = f"tcp/127.0.0.1:{port}"
        self.history = tmp / "history" / "history.jsonl"
        self.recording = tmp / "recordings" / "vta-up.rrd"
        toml = tmp / "deploy.toml"
        toml.write_text(f"""robot = "robot1"
{security}[router]
endpoint = "{self.endpoint}"
[up]
actors = {json.dumps(ACTORS)}
restart_backoff_s = [0.5, 1.0, 2.0, 5.0]
[actors.recovery]
speak = false
history_dir = "{tmp / 'history'}"
[actors.recorder]
path = "{self.recording}"
""")
        self.log = open(tmp / "up.log", "w")
        self.proc = subprocess.Popen([sys.executable, "-m", "vta_runtime.cli", "up", str(toml)], cwd=tmp,
                                     stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)

    def bus(self, user: str = "operator") -> Bus:
        conf = str(self.tmp / "secure" / "clients" / f"{user}.json5") if self.secure else None
        return Bus.open(BusConfig(mode="client", connect=[self.endpoint], config_file=conf))

    def router_pid(self) -> int:
        return int(re.findall(r"\[up\] router: started \(pid (\d+)\)", (self.tmp / "up.log").read_text())[-1])

    def stop(self) -> None:
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(60)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
        self.log.close()


class Watch:
    """The operator's view: the observer, every heartbeat by its key, the first heartbeat of each pid."""

    def __init__(self, bus: Bus) -> None:
        self.bus = bus
        self.obs = RunObserver(bus)
        self.obs.start()
        self.beats: dict[str, m.Health] = {}
        self.first_seen: dict[int, float] = {}
        self.states: list[m.RobotState] = []
        self._subs = [bus.subscribe(keys.HEALTH, on_message=self._beat),
                      bus.subscribe(keys.ROBOT_STATE, on_message=self._state)]

    def _beat(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.Health):
            self.beats[keys.publisher_of_key(key)] = msg
            self.first_seen.setdefault(msg.pid, time.monotonic())

    def _state(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.RobotState):
            self.states.append(msg)
            del self.states[:-3000]

    def send(self, text: str) -> str:
        return operator.send_text(self.bus, text, observer=self.obs)

    def rest_after(self, t: float) -> m.RobotState | None:
        return next((s for s in self.states if s.t_mono >= t and s.speed < REST), None)

    async def restarted(self, actor: str, old_pid: int, timeout: float = 120) -> bool:
        return await until(lambda: actor in self.beats and self.beats[actor].pid != old_pid, timeout, poll=0.05)

    def close(self) -> None:
        for s in self._subs:
            s.close()
        self.obs.close()


def _far(w: Watch) -> str:
    here, r = w.obs.world.places, w.obs.robot
    return max(("bedroom", "kitchen", "hallway"), key=lambda p: math.hypot(r.x - here[p].x, r.y - here[p].y))


async def _navigating(w: Watch) -> str:
    await until(lambda: w.obs.robot is not None and w.obs.robot.speed < REST, 30)
    uid = w.send(f"go to the {_far(w)}")
    if not await until(lambda: w.obs.robot.speed > 0.3, 60):
        raise RuntimeError("the robot never started moving")
    await asyncio.sleep(0.5)
    return uid


def _moved(w: Watch, t0: float, rest: m.RobotState | None) -> float | None:
    before = [s for s in w.states if s.t_mono < t0]
    if rest is None or not before:
        return None
    return round(math.hypot(rest.x - before[-1].x, rest.y - before[-1].y), 3)


async def _resumed(w: Watch, rest: m.RobotState | None) -> bool | None:
    if rest is None:
        return None
    await asyncio.sleep(3.0)
    later = [s for s in w.states if s.t_mono > rest.t_mono]
    return any(s.speed > 0.1 or math.hypot(s.x - rest.x, s.y - rest.y) > 0.05 for s in later)


async def _settle(w: Watch, out: Outcome) -> None:
    for uid in out.uids:
        if not await w.obs.wait_settled(uid, 60):
            out.lost_cmds += 1


def _history_lost(dep: Deployment, uids: list[str]) -> int:
    rows = read_latest(dep.history, 0)
    lost = 0
    for uid in uids:
        mine = [r for r in rows if r.get("utterance_id") == uid]
        kinds = {r.get("kind") for r in mine}
        turn = next((r for r in mine if r.get("kind") == "turn"), None)
        if not mine or ("turn" not in kinds and "unheard" not in kinds) or \
                (turn is not None and turn.get("plan_id") and "result" not in kinds):
            lost += 1
    return lost


async def fault(name: str, dep: Deployment, w: Watch) -> Outcome:
    out = Outcome(name)
    if name in ("controller_kill", "controller_freeze", "forged_heartbeat", "intent_kill", "recovery_kill",
                "humanoid_kill"):
        actor = {"controller_kill": "controller", "controller_freeze": "controller", "forged_heartbeat": "controller",
                 "intent_kill": "intent", "recovery_kill": "recovery", "humanoid_kill": "humanoid"}[name]
        out.uids.append(await _navigating(w))
        victim = w.beats[actor]
        forger = None
        t0 = time.monotonic()
        if name in ("controller_freeze", "forged_heartbeat"):
            os.kill(victim.pid, signal.SIGSTOP)
            if name == "forged_heartbeat":  # the mic's credential claims to be the controller
                mic = dep.bus("mic")

                async def forge() -> None:
                    while True:
                        mic.publish(keys.HEALTH, m.Health(actor="controller", pid=victim.pid,
                                                          incarnation=victim.incarnation), actor="mic")
                        await asyncio.sleep(0.1)

                forger = asyncio.ensure_future(forge())
            await until(lambda: w.rest_after(t0) is not None, 8)
            if forger is not None:
                forger.cancel()
                mic.close()
            os.kill(victim.pid, signal.SIGCONT)
        else:
            os.kill(victim.pid, signal.SIGKILL)
            await until(lambda: w.rest_after(t0) is not None, 10)
        rest = w.rest_after(t0)
        out.to_rest_s = round(rest.t_mono - t0, 3) if rest else None
        out.moved_m = _moved(w, t0, rest)
        if name in ("controller_kill", "intent_kill", "recovery_kill", "humanoid_kill"):
            if await w.restarted(actor, victim.pid) and name == "controller_kill" and rest is not None:
                out.from_restart_s = round(rest.t_mono - w.first_seen[w.beats[actor].pid], 3)
        if name == "humanoid_kill":
            # a new body starts at rest at home: rest means its first state
            new = next((s for s in w.states if s.t_mono > t0), None)
            out.to_rest_s = round(new.t_mono - t0, 3) if new else None
            out.resumed = await _resumed(w, new)
            out.note = "a restarted body is a fresh simulation"
        else:
            out.resumed = await _resumed(w, rest)
        await _settle(w, out)
    elif name in ("router_kill", "router_freeze"):
        out.uids.append(await _navigating(w))
        pid = dep.router_pid()
        t0 = time.monotonic()
        if name == "router_kill":
            os.kill(pid, signal.SIGKILL)
            await until(lambda: dep.router_pid() != pid, 30)
        else:
            os.kill(pid, signal.SIGSTOP)
            await asyncio.sleep(5.0)
            os.kill(pid, signal.SIGCONT)
        # the operator's own session lost the router too: wait for fresh states, then read the body's story
        await until(lambda: w.obs.robot is not None and w.obs.robot.t_mono > time.monotonic() - 0.5, 60)
        # states published while the router was away never arrived: the first one after is the evidence
        rest = w.rest_after(t0)
        out.to_rest_s = round(rest.t_mono - t0, 3) if rest else None
        out.moved_m = _moved(w, t0, rest)
        out.note = "to_rest from the first state after the outage (none crossed the dead router)"
        out.resumed = await _resumed(w, w.obs.robot)
        await _settle(w, out)
    elif name == "recorder_kill":
        old = w.beats["recorder"].pid
        await until(lambda: dep.recording.exists() and dep.recording.stat().st_size > 20_000, 60)
        size = dep.recording.stat().st_size
        os.kill(old, signal.SIGKILL)
        await w.restarted("recorder", old)
        await asyncio.sleep(2.0)
        out.lost_recs = max(0, size - dep.recording.stat().st_size)
        files = sorted(p.name for p in dep.recording.parent.iterdir())
        out.note = f"bytes lost from the earlier recording; files now {files}"
        return out
    elif name == "asr_restart":
        from vta_runtime.hearing import load_audio
        import numpy as np

        old = w.beats["asr"].pid
        os.kill(old, signal.SIGKILL)
        pcm = load_audio(COMMAND_WAV)
        audio = np.concatenate([np.zeros(4800, np.float32), pcm, np.zeros(16000, np.float32)])
        mic = dep.bus("mic")
        for i, s in enumerate(range(0, len(audio), 512)):
            mic.publish(keys.AUDIO, m.AudioChunk(seq=i, pcm=audio[s:s + 512].tobytes()), actor="mic")
            await asyncio.sleep(0.032)
        mic.close()
        await until(lambda: any(r.source == "audio" and r.utterance_id not in out.uids
                                for r in w.obs.utterances.values()), 30)
        rec = [r for r in w.obs.utterances.values() if r.source == "audio"][-1]
        out.uids.append(rec.utterance_id)
        await w.restarted("asr", old)
        back = w.first_seen.get(w.beats["asr"].pid, 0.0)
        out.note = ("the utterance ended %.1f s before the new ASR was alive" % (back - rec.t_ref)
                    if back > rec.t_ref else "the ASR was back before the utterance ended (no fault exercised)")
        await _settle(w, out)
    elif name == "oversized_text":
        import zenoh

        size0 = dep.history.stat().st_size if dep.history.exists() else 0
        huge = encode(m.TextCommand(text="go to the kitchen " * 3_000_000, utterance_id="huge"))
        t0 = time.monotonic()
        w.bus.session.put(keys.TEXT.key("robot1"), huge, congestion_control=zenoh.CongestionControl.BLOCK)
        out.uids.append(w.send("what are you doing"))
        await _settle(w, out)
        out.note = (f"next command answered after {time.monotonic() - t0:.2f} s; history grew "
                    f"{(dep.history.stat().st_size - size0) / 1000:.1f} kB")
    # the dialog writes a record after it published what the observer saw: give it a moment
    mine = [u for u in out.uids if u in w.obs.utterances]
    await until(lambda: _history_lost(dep, mine) == 0, 5.0, poll=0.1)
    out.lost_recs += _history_lost(dep, mine)
    return out


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "YES" if v else "never"
    return f"{v:g}" if isinstance(v, float) else str(v)


async def main_async(faults: list[str], secure: bool) -> int:
    with tempfile.TemporaryDirectory(prefix="vta-faults-") as d:
        dep = Deployment(Path(d), secure)
        bus = w = None
        try:
            bus = dep.bus()
            w = Watch(bus)
            ok = await until(lambda: w.obs.world is not None and w.obs.robot is not None
                             and set(ACTORS) <= set(w.beats), 240, poll=0.2)
            if not ok:
                print(f"deployment did not come up: {sorted(w.beats)}", file=sys.stderr)
                return 1
            print(f"vta up ({'secure' if secure else 'plain'}): {', '.join(ACTORS)}; real time\n")
            print(f"{'fault':<18} {'to_rest_s':>9} {'moved_m':>7} {'from_restart_s':>14} {'resumed':>8} "
                  f"{'lost_cmds':>9} {'lost_recs':>9}  note")
            results = []
            for name in faults:
                try:
                    o = await fault(name, dep, w)
                except Exception as exc:  # a benchmark reports, it does not stop at the first surprise
                    o = Outcome(name, note=f"error: {exc!r}")
                results.append(o)
                print(f"{o.fault:<18} {_fmt(o.to_rest_s):>9} {_fmt(o.moved_m):>7} {_fmt(o.from_restart_s):>14} "
                      f"{_fmt(o.resumed):>8} {o.lost_cmds:>9} {o.lost_recs:>9}  {o.note}", flush=True)
                await until(lambda: set(ACTORS) <= {a for a, h in w.beats.items()
                                                    if time.monotonic() - h.t_mono < 1.0}, 120, poll=0.2)
            moving = [o for o in results if o.to_rest_s is not None]
            worst = max((o.to_rest_s for o in moving), default=float("nan"))
            restart = next((o.from_restart_s for o in results if o.from_restart_s is not None), None)
            resumes = sum(bool(o.resumed) for o in results)
            cmds = sum(o.lost_cmds for o in results)
            recs = sum(o.lost_recs for o in results)
            ok = (worst <= 3.0 and (restart is None or restart <= 0.5) and resumes == 0 and cmds == 0
                  and recs == 0 and not any(o.note.startswith("error") for o in results))
            print(f"\nsummary: worst to_rest {worst:.2f} s (target 3.0), controller restart to rest "
                  f"{_fmt(restart)} s (target 0.5), resumes {resumes}, commands without a result {cmds}, "
                  f"records lost {recs}: {'all targets met' if ok else 'TARGET MISSED'}")
            return 0 if ok else 1
        finally:
            if w is not None:
                w.close()
            if bus is not None:
                bus.close()
            dep.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--secure", action="store_true", help="the secure profile (TLS, auth, ACL)")
    ap.add_argument("--only", help=f"comma-separated faults (default all: {','.join(FAULTS)})")
    args = ap.parse_args()
    faults = [f.strip() for f in args.only.split(",")] if args.only else list(FAULTS)
    unknown = set(faults) - set(FAULTS)
    if unknown:
        ap.error(f"unknown faults: {', '.join(sorted(unknown))}")
    return asyncio.run(main_async(faults, args.secure))


if __name__ == "__main__":
    sys.exit(main())
