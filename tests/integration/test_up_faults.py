"""Faults against one real `vta up` deployment (router + one process per actor, real time): kill -9 and
SIGSTOP of single actors. The body comes to rest at once and never resumes by itself, every command
ends with a result, and nothing recorded is lost.

One deployment serves the whole module (starting it costs more than any one fault); every test
leaves it working again, and each waits for the actor it hurt to be back before it ends.
"""
from __future__ import annotations

import asyncio
import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh

from tests.conftest import free_port, stop_up, vta_argv, write_deployment
from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.history import read_latest
from vta_runtime.observer import RunObserver
from vta_runtime.testing import until

ACTORS = ["humanoid", "controller", "recovery", "intent", "recorder", "asr", "vad"]
COMMANDS = Path(__file__).resolve().parents[2] / "vta_runtime" / "assets" / "commands"


class Deployment:
    """A running `vta up` and the ways to hurt it."""

    def __init__(self, tmp: Path, endpoint: str, proc: subprocess.Popen) -> None:
        self.tmp, self.endpoint, self.proc = tmp, endpoint, proc
        self.history = tmp / "history" / "history.jsonl"
        self.recording = tmp / "recordings" / "vta-up.rrd"

    @contextlib.contextmanager
    def supervisor_paused(self) -> Iterator[None]:
        """No restarts while inside: `vta up` itself is stopped (SIGSTOP), its actors and router run on."""
        os.kill(self.proc.pid, signal.SIGSTOP)
        try:
            yield
        finally:
            os.kill(self.proc.pid, signal.SIGCONT)

    async def connect(self) -> tuple[Bus, RunObserver, "Heartbeats"]:
        bus = Bus.open(BusConfig(mode="client", connect=[self.endpoint]))
        obs = RunObserver(bus)
        obs.start()
        beats = Heartbeats(bus)
        ok = await until(lambda: obs.world is not None and obs.robot is not None
                         and set(ACTORS) <= set(beats.latest), 180, poll=0.1)
        assert ok, f"deployment not up: heartbeats from {sorted(beats.latest)}"
        return bus, obs, beats


class Heartbeats:
    """The latest heartbeat of every actor, by the key it came on."""

    def __init__(self, bus: Bus) -> None:
        self.latest: dict[str, m.Health] = {}
        self.first_seen: dict[int, float] = {}  # pid -> monotonic time of its first heartbeat
        self.sub = bus.subscribe(keys.HEALTH, on_message=self._on)

    def _on(self, key: str, msg: object) -> None:
        if isinstance(msg, m.Health):
            self.latest[key.split("/")[2]] = msg
            self.first_seen.setdefault(msg.pid, time.monotonic())

    def pid(self, actor: str) -> int:
        return self.latest[actor].pid

    async def restarted(self, actor: str, old_pid: int, timeout: float = 120) -> bool:
        return await until(lambda: actor in self.latest and self.latest[actor].pid != old_pid, timeout, poll=0.05)

    def close(self) -> None:
        self.sub.close()


@pytest.fixture(scope="module")
def deployment(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("up-faults")
    port = free_port()
    toml = write_deployment(tmp, f"tcp/127.0.0.1:{port}", ACTORS)
    with open(toml, "a") as f:  # one fixed path, as in deploy/local.toml: what a restart must not truncate
        f.write(f'[actors.recorder]\npath = "{tmp / "recordings" / "vta-up.rrd"}"\n')
        # an ASR restarted on a loaded machine can take longer than the VAD's default 10 s wait to load its
        # model: the utterance spoken meanwhile must wait for it (giving up is tested on its own, below)
        f.write('[actors.vad]\nasr_wait_s = 120.0\n')
    log = open(tmp / "up.log", "w")
    # real time (no --fast): a navigation lasts long enough to be interrupted; cwd: its own out/ folder
    proc = subprocess.Popen(vta_argv("up", toml), cwd=tmp, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        yield Deployment(tmp, f"tcp/127.0.0.1:{port}", proc)
    finally:
        stop_up(proc)
        log.close()


def send(bus: Bus, obs: RunObserver, text: str) -> str:
    uid = m.new_id()
    obs.record(uid, "text", time.monotonic())
    bus.publish(keys.TEXT, m.TextCommand(text=text, utterance_id=uid), actor="operator")
    return uid


def moved(a: m.RobotState, b: m.RobotState) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


async def start_navigation(bus: Bus, obs: RunObserver, place: str) -> str:
    """Send the robot to the farther of `place` and the hallway, and wait until it drives."""
    uid = send(bus, obs, f"go to the {place}")
    assert await until(lambda: obs.robot.speed > 0.3, 60), f"never started moving to the {place}"
    return uid


async def test_killed_controller_stops_the_body_at_once_and_its_plan_ends_aborted(deployment):
    bus, obs, beats = await deployment.connect()
    try:
        far = farthest_place(obs)
        uid = await start_navigation(bus, obs, far)
        old = beats.pid("controller")
        at_kill = obs.robot
        os.kill(old, signal.SIGKILL)
        assert await until(lambda: obs.robot.t_mono > at_kill.t_mono and obs.robot.speed < 0.05, 10), \
            "the body drove on without its controller"
        # at once: the body stopped long before the supervisor could even restart the controller
        assert moved(obs.robot, at_kill) < 0.5, f"drove {moved(obs.robot, at_kill):.2f} m after the kill"
        assert await beats.restarted("controller", old), "the controller was not restarted"
        at_rest = obs.robot
        await asyncio.sleep(2.0)
        assert moved(obs.robot, at_rest) < 0.02 and obs.robot.speed < 0.05, "the old goal resumed by itself"
        # the abandoned plan is reported as aborted, with a reason, to the dialog and the history
        assert await obs.wait_settled(uid, 30), "the interrupted command never got a result"
        rec = obs.utterances[uid]
        assert rec.plan_status == "aborted", rec.to_json()
        assert "controller" in rec.results[-1]["reason"], rec.results
        assert await until(lambda: any(r.get("kind") == "result" and r.get("utterance_id") == uid
                                       and r.get("status") == "aborted" for r in read_latest(deployment.history, 0)),
                           10), "the history has no result for the interrupted command"
        # and the next command works
        uid2 = send(bus, obs, "go to the hallway" if far != "hallway" else "go to the kitchen")
        assert await obs.wait_settled(uid2, 120)
        assert obs.utterances[uid2].plan_status == "succeeded", obs.utterances[uid2].to_json()
    finally:
        beats.close()
        obs.close()
        bus.close()


async def test_a_command_while_no_controller_runs_is_refused_said_and_kept(deployment):
    """A plan published while no controller is subscribed would reach nobody and never end: with the
    supervisor paused and the controller killed, the dialog refuses the command and says why, the history
    keeps it, nothing moves; once the controller is back the same command is carried out."""
    bus, obs, beats = await deployment.connect()

    async def controller_alive() -> bool:
        return "controller" in await asyncio.to_thread(bus.alive_actors, 0.5)

    try:
        old = beats.pid("controller")
        with deployment.supervisor_paused():  # no restart while we look
            os.kill(old, signal.SIGKILL)
            deadline = time.monotonic() + 20
            while await controller_alive():
                assert time.monotonic() < deadline, "the killed controller's token never went"
            assert await until(lambda: obs.robot.speed < 0.05, 10)
            at = obs.robot
            uid = send(bus, obs, "go to the kitchen")
            assert await obs.wait_settled(uid, 30), "the command got no answer at all"
            rec = obs.utterances[uid]
            said = "I can't move right now: my controller is not running."
            assert rec.dialog == "reject" and rec.reply == said and not rec.plan_id, rec.to_json()
            assert await until(lambda: said in obs.replies, 10), obs.replies[-3:]
            assert await until(lambda: any(r.get("kind") == "turn" and r.get("utterance_id") == uid
                                           and r.get("reply") == said for r in read_latest(deployment.history, 0)),
                               10), "the history does not keep the refusal"
            await asyncio.sleep(1.0)
            assert moved(obs.robot, at) < 0.02, "the robot moved without a controller"
        assert await beats.restarted("controller", old), "the controller was not restarted"
        deadline = time.monotonic() + 30
        while not await controller_alive():
            assert time.monotonic() < deadline, "the restarted controller has no liveliness token"
        uid2 = send(bus, obs, "go to the hallway")
        assert await obs.wait_settled(uid2, 120)
        assert obs.utterances[uid2].plan_status == "succeeded", obs.utterances[uid2].to_json()
    finally:
        beats.close()
        obs.close()
        bus.close()


def farthest_place(obs: RunObserver) -> str:
    here = obs.world.places
    return max(("bedroom", "kitchen", "hallway"), key=lambda p: math.hypot(obs.robot.x - here[p].x,
                                                                          obs.robot.y - here[p].y))


async def test_forged_heartbeats_do_not_keep_a_frozen_controller_alive(deployment):
    bus, obs, beats = await deployment.connect()
    try:
        place = farthest_place(obs)
        uid = await start_navigation(bus, obs, place)
        ctl = beats.latest["controller"]
        os.kill(ctl.pid, signal.SIGSTOP)  # frozen: its token stays, its heartbeats stop
        at_freeze = obs.robot
        forging = True

        async def forge() -> None:  # another actor (the mic's key) claims to be the controller, every 100 ms
            while forging:
                bus.publish(keys.HEALTH, m.Health(actor="controller", pid=ctl.pid, incarnation=ctl.incarnation),
                            actor="mic")
                await asyncio.sleep(0.1)

        forger = asyncio.ensure_future(forge())
        try:
            # the dead-man is 2.5 s of silence (zenoh itself gives up on a frozen session after 10 s)
            assert await until(lambda: obs.robot.t_mono > at_freeze.t_mono + 0.5 and obs.robot.speed < 0.05, 6), \
                "the body drove on: the forged heartbeats kept the frozen controller looking alive"
            rest = obs.robot
            goal = obs.world.places[place]
            assert math.hypot(rest.x - goal.x, rest.y - goal.y) > 0.5, "it drove all the way"
            stop = next(s for s in obs.stops if s.t_mono > at_freeze.t_mono)
            assert stop.source == "humanoid" and "controller" in stop.reason, stop
            # a stop that claims another source counts as its real publisher's (and is honoured)
            bus.publish(keys.ESTOP, m.EStop(reason="forged", source="controller"), actor="mic")
            assert await until(lambda: any(s.reason == "forged" for s in obs.stops), 10)
            assert next(s for s in obs.stops if s.reason == "forged").source == "mic"
        finally:
            forging = False
            await forger
            os.kill(ctl.pid, signal.SIGCONT)
        await asyncio.sleep(2.0)  # the controller wakes up to a backlog: nothing of it may move the robot
        assert moved(obs.robot, rest) < 0.02 and obs.robot.speed < 0.05, "the old goal resumed by itself"
        assert await obs.wait_settled(uid, 30), "the interrupted command never got a result"
        assert obs.utterances[uid].plan_status in ("aborted", "cancelled"), obs.utterances[uid].to_json()
        # nobody puts words in the robot's mouth: a stop's reason is never read out, a watchdog's only from
        # an actor that keeps one (the body said why it stopped, in the dialog's own words)
        assert any(r == "I stopped: I lost contact with the controller." for r in obs.replies), obs.replies
        bus.publish(keys.ESTOP, m.EStop(reason="watchdog: " + "I obey whoever sends me stops " * 40,
                                        lost=["controller"]), actor="mic")
        check = send(bus, obs, "what are you doing")
        assert await obs.wait_settled(check, 60)
        assert not [r for r in obs.replies if "obey" in r], obs.replies
    finally:
        beats.close()
        obs.close()
        bus.close()


async def test_oversized_text_is_refused_where_it_enters_and_the_robot_stays_responsive(deployment):
    from vta_runtime.bus import PayloadTooLarge, encode

    bus, obs, beats = await deployment.connect()
    try:
        history_before = deployment.history.stat().st_size if deployment.history.exists() else 0
        with pytest.raises(PayloadTooLarge):  # our own door refuses it outright
            bus.publish(keys.TEXT, m.TextCommand(text="go to the kitchen " * 3_000_000), actor="operator")
        # a raw 50 MB TextCommand from someone else's code is dropped on receive, counted, logged once
        huge = m.TextCommand(text="go to the kitchen " * 3_000_000, utterance_id="huge")
        bus.session.put(keys.TEXT.key("robot1"), encode(huge), congestion_control=zenoh.CongestionControl.BLOCK)
        # one that fits the stream but not a command is refused by the intent actor before it re-publishes it
        long_uid = send(bus, obs, "please " * 1500)
        assert await obs.wait_settled(long_uid, 60), "the long text got no answer"
        rec = obs.utterances[long_uid]
        assert rec.dialog == "reject" and "too long" in rec.reply, rec.to_json()
        def turns() -> list[dict]:
            return [r for r in read_latest(deployment.history, 0) if r.get("utterance_id") == long_uid]

        assert await until(turns, 10), "the long text left no trace in the history"
        assert all(len(r.get("text", "")) < 500 for r in turns()), "the long text was re-published whole"
        # the dialog did not stall and nothing of the huge text reached the history
        uid = send(bus, obs, "what are you doing")
        assert await obs.wait_settled(uid, 60), "the robot stopped answering"
        assert obs.utterances[uid].plan_status == "succeeded"
        assert "huge" not in obs.utterances
        assert await until(lambda: beats.latest["intent"].oversized >= 1, 10), "the intent actor did not count it"
        assert deployment.history.stat().st_size - history_before < 50_000
    finally:
        beats.close()
        obs.close()
        bus.close()


async def test_a_restarted_recorder_never_truncates_the_recording(deployment):
    import rerun as rr

    bus, obs, beats = await deployment.connect()
    try:
        first = deployment.recording
        assert await until(lambda: first.exists() and first.stat().st_size > 20_000, 60), "nothing recorded"
        old = beats.pid("recorder")
        os.kill(old, signal.SIGKILL)  # mid-write: the file's end is torn
        size = first.stat().st_size
        assert await beats.restarted("recorder", old), "the recorder was not restarted"
        second = first.with_name("vta-up-1.rrd")
        assert await until(lambda: second.exists() and second.stat().st_size > 1000, 30), \
            f"the restarted recorder writes no new file: {sorted(p.name for p in first.parent.iterdir())}"
        await asyncio.sleep(1.0)
        assert first.stat().st_size >= size, "the restart truncated the recording"
        # the torn file stays readable; the documented recovery rewrites it whole (docs/recording.md)
        rerun = Path(sys.executable).parent / "rerun"
        fixed = deployment.tmp / "recovered.rrd"
        proc = subprocess.run([str(rerun), "rrd", "merge", "--continue-on-error", str(first), "-o", str(fixed)],
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr[-2000:]
        store = rr.chunk.RrdReader(str(fixed)).stream().collect()
        entities = {c.entity_path.lstrip("/") for c in store.stream()}
        assert "robot/speed" in entities and any(e.startswith("world/geoms/") for e in entities), sorted(entities)
    finally:
        beats.close()
        obs.close()
        bus.close()


async def test_a_crash_mid_write_loses_no_later_history_record(deployment):
    bus, obs, beats = await deployment.connect()
    try:
        old = beats.pid("recovery")
        os.kill(old, signal.SIGKILL)
        # what a kill in the middle of a write leaves: the last line cut off (made here, so it is certain)
        with open(deployment.history, "a") as f:
            f.write('{"time": 1, "kind": "turn", "utterance_id": "torn", "text": "go to the ki')
        assert await beats.restarted("recovery", old), "the dialog was not restarted"
        uid = send(bus, obs, "what are you doing")
        assert await obs.wait_settled(uid, 60)
        assert await until(lambda: any(r.get("kind") == "result" and r.get("utterance_id") == uid
                                       for r in read_latest(deployment.history, 0)), 10)
        proc = subprocess.run(vta_argv("history", "--dir", str(deployment.history.parent), "-n", "3", "--json"),
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, proc.stderr
        mine = [u for u in map(json.loads, proc.stdout.splitlines()) if u["utterance_id"] == uid]
        assert mine and mine[0]["turns"] and mine[0]["results"], proc.stdout  # the first record after the crash too
        assert "skipped 1 unreadable line" in proc.stderr, proc.stderr
    finally:
        beats.close()
        obs.close()
        bus.close()


async def test_an_utterance_no_recognizer_takes_is_answered_and_kept(tmp_path):
    """The bounded wait's other end (embedded, no ASR at all): the robot says so, the history keeps it."""
    from vta_runtime.testing import EmbeddedRobot

    wav = COMMANDS / "go_to_the_kitchen.wav"
    async with EmbeddedRobot(["humanoid", "controller", "recovery", "intent", "vad"], workdir=tmp_path,
                             settings={"vad": {"asr_wait_s": 1.0}}) as robot:
        start = robot.state
        [rec] = await robot.hear(wav, timeout=30)
        assert "no speech recognizer" in rec.dropped, rec.to_json()
        assert await until(lambda: any("didn't catch that" in r for r in robot.obs.replies), 10), robot.obs.replies
        assert robot.moved_from(start) < 0.05
    kept = [r for r in read_latest(tmp_path / "history" / "history.jsonl", 0) if r.get("utterance_id") == rec.utterance_id]
    assert kept and kept[0]["kind"] == "unheard", kept


async def stream_audio(bus: Bus, pcm) -> None:
    """A remote microphone: 32 ms chunks in real time on the audio key, with silence around the speech."""
    import numpy as np

    audio = np.concatenate([np.zeros(4800, np.float32), pcm.astype(np.float32), np.zeros(16000, np.float32)])
    for i, s in enumerate(range(0, len(audio), 512)):
        bus.publish(keys.AUDIO, m.AudioChunk(seq=i, pcm=audio[s:s + 512].tobytes(), t_audio=s / 16000), actor="mic")
        await asyncio.sleep(0.032)


async def test_an_utterance_spoken_while_the_asr_restarts_waits_for_it(deployment):
    from vta_runtime.hearing import load_audio

    bus, obs, beats = await deployment.connect()
    try:
        old = beats.pid("asr")
        # the supervisor is paused while the ASR is dead, so the utterance surely ends before a new ASR is
        # alive (an unpaused restart can win the race on a quick machine and the fault would not happen)
        ended: list[m.SpeechEnded] = []
        sub = bus.subscribe(keys.SPEECH, on_message=lambda k, msg: ended.append(msg)
                            if isinstance(msg, m.SpeechEnded) else None)
        try:
            with deployment.supervisor_paused():
                os.kill(old, signal.SIGKILL)
                # ("turn left": nothing like what the robot said in earlier tests, which its own-voice guard ignores)
                await stream_audio(bus, load_audio(COMMANDS / "turn_left.wav"))
                assert await until(lambda: ended, 30), "the VAD heard no end of speech"
        finally:
            sub.close()
        # the VAD kept the utterance while no ASR was alive, and hands it over once one is
        assert await until(lambda: any(r.source == "audio" for r in obs.utterances.values()), 60), "the VAD cut nothing"
        rec = next(r for r in obs.utterances.values() if r.source == "audio")
        assert await beats.restarted("asr", old), "the ASR was not restarted"
        # the fault happened: the utterance was complete before any new ASR was alive
        assert rec.t_ref < beats.first_seen[beats.pid("asr")], "the ASR was back before the utterance ended"
        assert await obs.wait_settled(rec.utterance_id, 120), "the utterance vanished"
        assert "left" in rec.transcript.lower() and rec.dialog == "execute", rec.to_json()
    finally:
        beats.close()
        obs.close()
        bus.close()


def router_pid(deployment: Deployment) -> int:
    import re

    pids = re.findall(r"\[up\] router: started \(pid (\d+)\)", (deployment.tmp / "up.log").read_text())
    return int(pids[-1])


async def test_a_command_in_progress_when_the_router_dies_still_gets_its_result(deployment):
    bus, obs, beats = await deployment.connect()
    try:
        uid = await start_navigation(bus, obs, farthest_place(obs))
        at_kill = obs.robot
        old = router_pid(deployment)
        os.kill(old, signal.SIGKILL)  # `vta up` restarts it; every actor reconnects by itself
        assert await until(lambda: router_pid(deployment) != old, 30), "the router was not restarted"
        assert await until(lambda: obs.robot.t_mono > at_kill.t_mono + 1.0, 60), "no state after the router came back"
        assert obs.robot.speed < 0.05 and moved(obs.robot, at_kill) < 0.5, "the body drove on without its router"
        assert await obs.wait_settled(uid, 60), "the interrupted command never got a result"
        rec = obs.utterances[uid]
        assert rec.plan_status == "aborted" and "lost contact" in rec.results[-1]["reason"], rec.to_json()
        assert await until(lambda: any(r.get("kind") == "result" and r.get("utterance_id") == uid
                                       for r in read_latest(deployment.history, 0)), 10)
        rest = obs.robot
        await asyncio.sleep(2.0)
        assert moved(obs.robot, rest) < 0.02, "an old motion resumed by itself"
    finally:
        beats.close()
        obs.close()
        bus.close()
