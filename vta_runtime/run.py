"""`vta run` and `vta send`: a script of typed and spoken commands played to a robot (the embedded one, or a
running deployment), the first Ctrl-C stopping the robot, and the report of what each command became."""
from __future__ import annotations

import asyncio
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from vta_runtime import operator
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.errors import SettingsError, Unreachable, is_user_error
from vta_runtime.interrupts import Interrupts, until_stopped
from vta_runtime.observer import RunObserver
from vta_runtime.operator import DriveOptions, drive
from vta_runtime.runtime import EMBEDDED_ORDER, EmbeddedRuntime, wait_alive


@dataclass
class Script:
    """What to say to the robot and how to wait for it.

    texts: typed commands, in order. audio: audio files played as the microphone, after the texts.
    mic: listen on the live microphone until Ctrl-C (embedded only). interrupt_after_s: send each next text
    this many sim seconds after the previous one's first command. timeout_s: how long one utterance may take
    to settle. progress: say when the robot starts acting (real time). out: where the human lines go.
    """

    texts: list[str] = field(default_factory=list)
    audio: list[str] = field(default_factory=list)
    mic: bool = False
    interrupt_after_s: float | None = None
    timeout_s: float = 240.0
    progress: bool = False
    out: Any = sys.stdout

    def drive_options(self) -> DriveOptions:
        return DriveOptions(texts=list(self.texts), interrupt_after_s=self.interrupt_after_s,
                            settle_timeout_s=self.timeout_s)


@dataclass
class Assembly:
    """Which actors an embedded run starts and the settings the command line gives them.

    audio: hearing is needed (files or the microphone: mic, vad and asr start). mic: the live microphone, on
    `device`. record: write the Rerun recording (to `record_path`; `viewer` spawns the viewer, `serve_web`
    serves it on `web_port`). fast: simulate and play as fast as possible. domain, model: the domain and the
    ASR model. ros2: a ROS 2 robot is the body instead of the simulation (None: no ROS 2), at that endpoint
    ("": the mapping's); ros2_mirror: the simulation stays the body and ROS 2 only mirrors; ros2_mapping: the
    mapping file.
    """

    audio: bool = False
    mic: bool = False
    device: str | None = None
    fast: bool = False
    record: bool = True
    record_path: str | None = None
    viewer: bool = False
    serve_web: bool = False
    web_port: int | None = None
    domain: str | None = None
    model: str | None = None
    ros2: str | None = None
    ros2_mirror: bool = False
    ros2_mapping: str | None = None

    def names(self) -> list[str]:
        """The actors, in their start order."""
        names = [n for n in EMBEDDED_ORDER if self.audio or n not in ("asr", "vad", "mic")]
        if not self.record:
            names.remove("recorder")
        if self.ros2 is not None or self.ros2_mirror:
            # as the body, the ROS 2 robot takes the simulation's place; mirrored, the simulation stays
            names.insert(names.index("humanoid") + 1, "ros2")
            if not self.ros2_mirror:
                names.remove("humanoid")
        return names

    def overrides(self) -> dict[str, dict[str, Any]]:
        """Each actor's settings from the command line (None: the config file's or the default)."""
        out: dict[str, dict[str, Any]] = {
            "humanoid": {"fast": self.fast or None, "domain": self.domain},
            "mic": {"source": "mic" if self.mic else "none", "realtime": not self.fast, "device": self.device},
            "intent": {"domain": self.domain},
            "recovery": {"domain": self.domain},
            "asr": {"model": self.model, "domain": self.domain},
            "recorder": {"path": self.record_path, "viewer": self.viewer or None,
                         "serve_web": self.serve_web or None, "web_port": self.web_port},
            "controller": {"domain": self.domain},  # the controller and the body hold a step to the same limits
        }
        if self.ros2 is not None or self.ros2_mirror:
            body = not self.ros2_mirror
            out["ros2"] = {"body": body, "mapping": self.ros2_mapping, "connect": [self.ros2] if self.ros2 else None}
            if body:
                out["controller"]["watch"] = ["ros2", "intent", "recovery"]
        return out

    def runtime(self, config: dict[str, Any], robot: str) -> EmbeddedRuntime:
        """The embedded runtime of these actors."""
        return EmbeddedRuntime(self.names(), config=config, overrides=self.overrides(), robot=robot)


async def stop_on_interrupt(bus: Bus, obs: RunObserver) -> None:
    """Ctrl-C: stop the robot, wait until it is at rest and its plan's result is in."""
    print("interrupted: stopping the robot (Ctrl-C again to quit at once)", file=sys.stderr, flush=True)
    if not await operator.stop_and_wait(bus, obs, "operator interrupt (Ctrl-C)"):
        print("warning: the robot did not report that it is at rest", file=sys.stderr)
    await obs.wait_all_settled(2.0, quiet_s=0.2)  # the stopped plan's result belongs in the report


async def _progress(obs: RunObserver, out: Any) -> None:
    """Real time: say when the robot starts acting on an utterance (a long wait otherwise looks like a hang)."""
    told: set[str] = set()
    while True:
        for uid in list(obs.order):
            r = obs.utterances[uid]
            if r.t_first_command and uid not in told:
                told.add(uid)
                print(f"[{uid}] acting on {r.transcript!r} (Ctrl-C stops the robot)", file=out, flush=True)
        await asyncio.sleep(0.05)


async def _play(mic: Any, obs: RunObserver, files: list[str], timeout: float) -> bool:
    """Play each file into the mic; say so for a file in which nothing was heard. False: unreadable audio."""
    readable = True
    for f in files:
        before, streams = set(obs.order), obs.streams_ended
        if not await mic.play(f):
            readable = False
            continue
        # each file ends its own utterances, and what the VAD heard of it is known before the next one plays
        # (under load its inbox may hold seconds of audio when the last chunk has been sent)
        mic.end_of_stream()
        await obs.wait_stream_heard(streams, timeout)
        await obs.wait_all_settled(timeout)
        new = [obs.utterances[u] for u in obs.order if u not in before]
        if not any(r.transcript and not r.dropped for r in new):
            print(f"no speech heard in {f}", file=sys.stderr, flush=True)
    return readable


async def run_embedded(rt: EmbeddedRuntime, script: Script, report: Callable[[dict[str, Any]], None], *,
                       capture: str | None = None, serve_web: bool = False, verbose: bool = False) -> int:
    """`vta run`: start the runtime, play the script, report; the exit code.

    serve_web: the recorder's web viewer keeps serving the finished run until Ctrl-C. A user error while an
    actor starts (a bad model, a missing device) is one line naming the actor, unless `verbose`.
    """
    try:
        await rt.start()
    except Exception as exc:
        if not rt.failed or not is_user_error(exc) or verbose:
            raise
        raise SettingsError(f"actor {rt.failed!r} could not start: {exc}") from None
    try:
        return await _run_started(rt, script, report, capture, serve_web)
    finally:
        await rt.close()


async def _run_started(rt: EmbeddedRuntime, script: Script, report: Callable[[dict[str, Any]], None],
                       capture: str | None, serve_web: bool) -> int:
    assert rt.bus is not None and rt.obs is not None
    bus, obs, out = rt.bus, rt.obs, script.out
    sig = Interrupts()
    recording = None
    if capture:
        from vta_runtime.replay import Capture

        recording = Capture(bus, capture)  # every message, for `vta replay`
    rec = rt.get("recorder")
    loop = asyncio.get_running_loop()
    progress = loop.create_task(_progress(obs, out), name="run:progress") if script.progress else None

    async def session() -> tuple[bool, bool]:
        """(every utterance settled, every audio file was readable)"""
        ok = await drive(bus, obs, script.drive_options(), sig.stop)
        readable = True
        mic = rt.get("mic")
        if mic is not None and script.audio:
            readable = await _play(mic, obs, script.audio, script.timeout_s)
            mic.end_of_stream()
            ok = await drive(bus, obs, DriveOptions(audio=True, settle_timeout_s=script.timeout_s), sig.stop) and ok
        elif script.mic:
            print("listening on the microphone; Ctrl-C to stop", file=out)
            await sig.stop.wait()
        return ok, readable

    serving = None
    try:
        ok, readable = await until_stopped(session(), sig.stop) or (False, True)
        if sig.interrupted and not script.mic:
            await stop_on_interrupt(bus, obs)
    finally:
        if progress is not None:
            progress.cancel()
        result = obs.report()
        if rec is not None:
            result["recording"] = rec.path
        obs.close()
        serving = rec if serve_web and getattr(rec, "web_url", "") and not sig.interrupted else None
        await rt.stop(keep=[serving] if serving is not None else [])
        if recording is not None:
            recording.close()
    obs.print_summary(out)
    if rec is not None:
        print(f"recording: {rec.path}  (open it with: rerun {rec.path})", file=out)
    if recording is not None:
        print(f"messages: {recording.path} ({recording.count}; replay with: vta replay {recording.path})", file=out)
    report(result)
    if serving is not None:
        # the printed URL stays good: the viewer serves the finished recording until Ctrl-C
        print(f"the web viewer keeps serving this run at {serving.web_url}; Ctrl-C to stop", file=out, flush=True)
        await sig.stop.wait()
    if not readable:
        print("error: some audio could not be read (see above); nothing was done with it", file=sys.stderr)
        return 2
    if sig.interrupted and serving is None and not script.mic:
        return sig.exit_code
    return 0 if ok else 1


async def send(config: BusConfig, script: Script, report: Callable[[dict[str, Any]], None]) -> int:
    """`vta send`: play the script to a running robot, report; the exit code (Unreachable: no robot)."""
    from vta_runtime.connection import open_bus

    bus = await open_bus(config, script.timeout_s)
    sig = Interrupts()
    obs = RunObserver(bus)
    obs.start()
    try:
        if not await until_stopped(obs.world_ready.wait(), sig.stop, script.timeout_s):
            if sig.interrupted:
                return sig.exit_code
            raise Unreachable(f"no robot {bus.robot!r} answered on {', '.join(config.connect)} within "
                              f"{script.timeout_s:g} s (no world state: is its humanoid actor running?)")
        ok = await until_stopped(drive(bus, obs, script.drive_options(), sig.stop), sig.stop)
        if script.audio and not sig.interrupted:
            ok = await until_stopped(_send_audio(bus, obs, script.audio, script.timeout_s), sig.stop) and ok
        if sig.interrupted:
            await stop_on_interrupt(bus, obs)
    finally:
        obs.close()
        result = obs.report()
        bus.close()
    obs.print_summary(script.out)
    report(result)
    if sig.interrupted:
        return sig.exit_code
    return 0 if ok else 1


async def _send_audio(bus: Bus, obs: RunObserver, files: list[str], timeout: float) -> bool:
    """Stream each file in real time on the robot's audio key, as its microphone would, and wait for what
    was heard in it to settle. The same pacing and chunks as the mic actor: it plays them."""
    from vta_runtime.actors.mic import MicActor, MicSettings

    # what is said before the robot's VAD and ASR have loaded their models would be lost: wait for their heartbeats
    missing = await wait_alive(bus, {"vad", "asr"}, timeout)
    if missing:
        raise Unreachable(f"the robot's {' and '.join(sorted(missing))} actor did not answer within "
                          f"{timeout:g} s: is it deployed with the actors that hear (vad, asr)?")
    mic = MicActor(bus, MicSettings(source="none", realtime=True))
    await mic.setup()
    ok = True
    for f in files:
        if not await mic.play(f):
            print(f"error: {mic.errors[-1]}", file=sys.stderr)
            ok = False
        ok = await obs.wait_all_settled(timeout) and ok
    return ok
