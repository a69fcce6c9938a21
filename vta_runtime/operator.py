"""What an operator sends a robot: typed commands, stops, plans and microphone audio, each on its key as the
operator (or a named console), and `drive`, a script of commands that waits for each one to settle.

Every door that commands a robot from outside its actors (`vta run`, `vta send`, `vta up --text`, the
`Robot` API, the HTTP server, tests and benchmarks) publishes through these functions.
"""
from __future__ import annotations

import asyncio
import sys
import time
from dataclasses import dataclass, field
import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus
from vta_runtime.messages.actions import step_json
from vta_runtime.observer import RunObserver

#: the key chunk (and the secure profile's user) an operator's commands and stops go out under
OPERATOR = "operator"


def send_text(bus: Bus, text: str, *, observer: RunObserver | None = None, actor: str = OPERATOR,
              utterance_id: str = "") -> str:
    """Publish a typed command (it skips the ASR); its utterance id. With an observer, the utterance is on
    record from this moment: its latencies count from now."""
    uid = utterance_id or m.new_id()
    if observer is not None:
        observer.record(uid, "text", time.monotonic())
    bus.publish(keys.TEXT, m.TextCommand(text=text, utterance_id=uid, robot=bus.robot), actor=actor)
    return uid


def send_stop(bus: Bus, reason: str, *, actor: str = OPERATOR) -> None:
    """Publish the e-stop on the operator's own stop key."""
    bus.publish(keys.ESTOP, m.EStop(reason=reason, source=actor, robot=bus.robot), actor=actor)


def send_plan(bus: Bus, steps: list[m.PlanStep], *, text: str = "", observer: RunObserver | None = None) -> str:
    """Publish a plan straight to the controller (which checks every step's limits); its execution id."""
    uid, plan_id = m.new_id(), m.new_id()
    if observer is not None:
        rec = observer.record(uid, "plan", time.monotonic())
        rec.transcript, rec.plan_id, rec.dialog = text, plan_id, "execute"
        rec.parse_confidence = 1.0  # the caller's own plan: nothing was guessed
        rec.plan = [step_json(s) for s in steps]
    bus.publish(keys.PLAN, m.Plan(plan_id=plan_id, steps=list(steps), text=text, utterance_id=uid,
                                  robot=bus.robot, t_speech_end_mono=time.monotonic()))
    return uid


async def stop_and_wait(bus: Bus, obs: RunObserver, reason: str, settle_s: float = 3.0) -> bool:
    """Publish a stop as the operator and wait (bounded) until the robot reports that it is at rest."""
    send_stop(bus, reason)
    deadline = time.monotonic() + settle_s
    while time.monotonic() < deadline:
        st = obs.stops[-1] if obs.stops else None
        if st is not None and st.time_to_still_s is not None:
            return True
        await asyncio.sleep(0.02)
    return False


class RemoteMicrophone:
    """Audio on the microphone's key from outside the mic actor (a console's push-to-talk, `Robot.hear`):
    chunk numbers and stream time go on across calls, as one microphone's would."""

    def __init__(self, bus: Bus) -> None:
        self.bus = bus
        self.seq = 0
        self.t_audio = 0.0

    def chunk(self, pcm: np.ndarray, source: str = "remote") -> None:
        """One chunk of 16 kHz mono float32 audio."""
        data = np.ascontiguousarray(pcm, np.float32)
        self.bus.publish(keys.AUDIO, m.AudioChunk(seq=self.seq, pcm=data.tobytes(), source=source,
                                                  t_audio=self.t_audio, robot=self.bus.robot), actor="mic")
        self.seq += 1
        self.t_audio += len(data) / 16000.0

    def end(self) -> None:
        """End of the stream: the VAD closes an utterance still open."""
        self.bus.publish(keys.AUDIO, m.AudioChunk(seq=self.seq, end_of_stream=True, t_audio=self.t_audio,
                                                  robot=self.bus.robot), actor="mic")
        self.seq += 1


# ---- a script of commands --------------------------------------------------------------------------
@dataclass
class DriveOptions:
    """What to say to the robot and how to wait for it."""

    texts: list[str] = field(default_factory=list)
    audio: bool = False
    settle_timeout_s: float = 240.0
    interrupt_after_s: float | None = None  # send the next text this long (sim s) after the previous one's first command


async def wait_sim_time(obs: RunObserver, seconds: float, timeout: float = 60.0) -> None:
    """Wait until the robot's sim clock advanced by `seconds`."""
    t0 = obs.robot.sim_time if obs.robot else 0.0
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if obs.robot and obs.robot.sim_time - t0 >= seconds:
            return
        await asyncio.sleep(0.005)


async def drive(bus: Bus, obs: RunObserver, opts: DriveOptions, stop: asyncio.Event | None = None) -> bool:
    """Say each text in order (or let the audio play) and wait for every utterance to settle."""
    stop = stop or asyncio.Event()
    try:
        await asyncio.wait_for(obs.world_ready.wait(), 60)
    except asyncio.TimeoutError:
        print("warning: no world state from the humanoid after 60 s", file=sys.stderr)
    ok = True
    for i, text in enumerate(opts.texts):
        if stop.is_set():
            return False
        obs.first_command_seen.clear()
        uid = send_text(bus, text, observer=obs)
        last = i == len(opts.texts) - 1
        if opts.interrupt_after_s is not None and not last:
            try:
                await asyncio.wait_for(obs.first_command_seen.wait(), opts.settle_timeout_s)
            except asyncio.TimeoutError:
                pass
            await wait_sim_time(obs, opts.interrupt_after_s)
            continue
        if not await obs.wait_settled(uid, opts.settle_timeout_s):
            print(f"warning: utterance {text!r} did not settle in {opts.settle_timeout_s:g} s", file=sys.stderr)
            ok = False
    if opts.audio:
        waiter = asyncio.ensure_future(obs.audio_done.wait())
        stopper = asyncio.ensure_future(stop.wait())
        await asyncio.wait({waiter, stopper}, timeout=opts.settle_timeout_s * 4,
                           return_when=asyncio.FIRST_COMPLETED)
        waiter.cancel()
        stopper.cancel()
    ok = await obs.wait_all_settled(opts.settle_timeout_s) and ok
    return ok

