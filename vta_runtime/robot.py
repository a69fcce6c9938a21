"""The robot as a Python object: embedded in your program or joined to a running deployment.

    from vta_runtime import Robot, SyncRobot

    async with Robot(fast=True) as robot:                  # every actor in this process, on an in-process bus
        done = await robot.say("go to the kitchen")          # a typed command; returns once it settled
        heard = await robot.hear("command.wav")              # audio, as from a microphone: VAD -> ASR -> ...
        print(done.outcome, done.results, robot.state.room)

    with SyncRobot(fast=True) as robot:                    # the same, for code without an event loop
        print(robot.say("go to the kitchen").to_json())

    async with Robot(connect=["tcp/127.0.0.1:7447"]) as robot:   # a `vta up` deployment: starts no actor
        ...

What a command became is an :class:`~vta_runtime.observer.UtteranceRecord` (transcript, outcome, intent,
slots, plan, the robot's reply, each step's result). Two doors never act: :meth:`Robot.transcribe` (what the
robot hears in some audio) and :meth:`Robot.parse` (what it would understand, against the world it sees);
both use the same model, bias, domain and world as the running actors, so they agree with `vta run`.
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import math
import os
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime import operator
from vta_runtime.actor import Actor
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.observer import RunObserver, UtteranceRecord
from vta_runtime.runtime import EMBEDDED_ORDER, EmbeddedRuntime, actor_settings

CHUNK = 512  # 32 ms at 16 kHz, as the mic actor publishes
HEARING = ("asr", "vad")
#: fast playback of audio into the VAD: as the mic actor's default, bounded so the VAD never drops audio
FAST_FACTOR = 20.0


@dataclass
class RobotOptions:
    """How to run the robot.

    fast: simulate (and play audio) as fast as possible (default False: real time).
    hearing: start the VAD and ASR so audio can be heard (default True; False starts faster, text only).
    connect: zenoh endpoints of a running deployment to join (`vta up`): no actor is started here.
    zenoh_config: a zenoh JSON5 config file (the secure profile's client credentials).
    robot: the robot id (default "robot1").
    name: the actor chunk this robot's own messages go out under (its stops: vta/<robot>/<name>/estop;
        default "operator").
    domain / model: domain and ASR model of the embedded actors (default home_robot, tiny.en).
    record: a Rerun recording path for the embedded run (default "": none).
    history_dir: the dialog history directory (default "": none).
    speak: synthesize the robot's replies (published on the reply_audio key; default False).
    actors: the embedded actors in start order (default: every actor but the recorder and the mic, whose
        place this object takes; the recorder joins when `record` is set).
    settings: per-actor settings overrides, {actor: {field: value}}.
    config: settings as read from a TOML file ([actors.NAME] tables).
    world_timeout_s: how long start() waits for the body's first world state (default 60 s; an embedded
        robot fails without one, a joined one goes on: its state is None until a body speaks).
    trace_limit: robot states kept in `obs.trace` (default 2000, for a long run; None: all of them).
    """

    fast: bool = False
    hearing: bool = True
    connect: list[str] = field(default_factory=list)
    zenoh_config: str | None = None
    robot: str = "robot1"
    name: str = "operator"
    domain: str | None = None
    model: str | None = None
    record: str = ""
    history_dir: str = ""
    speak: bool = False
    actors: list[str] | None = None
    settings: dict[str, dict[str, Any]] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)
    world_timeout_s: float = 60.0
    trace_limit: int | None = 2000

    def actor_names(self) -> list[str]:
        if self.connect:
            return []
        if self.actors is not None:
            return list(self.actors)
        names = [n for n in EMBEDDED_ORDER if n != "mic" and (n != "recorder" or self.record)]
        return [n for n in names if self.hearing or n not in HEARING]

    def overrides(self) -> dict[str, dict[str, Any]]:
        over: dict[str, dict[str, Any]] = {
            "humanoid": {"fast": self.fast},
            "mic": {"realtime": not self.fast},
            "recovery": {"speak": self.speak, "play": False, "history_dir": self.history_dir},
            "intent": {"domain": self.domain},
            "asr": {"model": self.model, "domain": self.domain},
        }
        if self.domain:
            over["recovery"]["domain"] = self.domain
            over["controller"] = {"domain": self.domain}
            over["humanoid"]["domain"] = self.domain
        if self.record:
            over["recorder"] = {"path": self.record}
        for name, table in self.settings.items():
            over.setdefault(name, {}).update(table)
        return over


class StopTimeout(TimeoutError):
    """The stop went out but no body confirmed it in time (none connected, or it is not answering)."""


def audio_pcm(audio: Any, sample_rate: int = 16000, suffix: str = ".wav") -> np.ndarray:
    """16 kHz mono float32 from a path, the bytes of an audio file, or an array at `sample_rate`.

    Raises hearing.AudioError for anything that is not audio.
    """
    from vta_runtime.hearing import AudioError, load_audio, to_mono_16k

    if isinstance(audio, (str, os.PathLike)):
        return load_audio(audio)
    if isinstance(audio, (bytes, bytearray, memoryview)):
        # through a file: the same checks and decoders (libsndfile, then FFmpeg) as `vta run --audio`
        fd, path = tempfile.mkstemp(suffix=suffix, prefix="vta-audio-")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(audio)
            return load_audio(path)
        finally:
            os.unlink(path)
    a = np.asarray(audio)
    if a.dtype.kind not in "fiu" or a.ndim not in (1, 2) or a.size == 0:
        raise AudioError(f"audio must be a file, file bytes or a 1-D/2-D numeric array, got {a.dtype} {a.shape}")
    return to_mono_16k(a if a.ndim == 2 else a[:, None], sample_rate)


class Robot:
    """The robot: its actors (embedded) or a deployment (connect), what it hears, understands and does.

    Use it as an async context manager, or call `start()` and `close()`. Keyword arguments are
    :class:`RobotOptions` fields.
    """

    def __init__(self, options: RobotOptions | None = None, **kw: Any) -> None:
        self.options = options or RobotOptions(**kw)
        self.runtime: EmbeddedRuntime | None = None
        self.bus: Bus | None = None
        self.obs: RunObserver | None = None
        self._listeners: list[Callable[[str, Any], None]] = []
        self._mic_lock: asyncio.Lock | None = None
        self._mic: operator.RemoteMicrophone | None = None
        self._capture: list[str] | None = None
        self._open_speech = ""
        self._last_speech = 0.0
        self._parser: Any = None
        self._transcriber: Any = None
        self._own_transcriber = False
        self._asr_pool: concurrent.futures.ThreadPoolExecutor | None = None
        self._subs: list[Any] = []
        self._own_bus = True
        self.scene: m.SceneGeometry | None = None
        self.poses: m.GeomPoses | None = None

    # ---- lifecycle --------------------------------------------------------------------------------
    @property
    def actors(self) -> dict[str, Actor]:
        """The embedded actors by name (none when joined to a deployment)."""
        return self.runtime.actors if self.runtime is not None else {}

    @property
    def embedded(self) -> bool:
        """True when this process runs the actors (no `connect`, no bus of someone else's)."""
        return not self.options.connect and self._own_bus

    async def start(self, bus: Bus | None = None) -> "Robot":
        """Open the bus (or use `bus`, an actor's: then no actor is started and the bus stays open at close),
        start the embedded actors and wait for the world."""
        o = self.options
        if bus is not None or o.connect:
            if bus is not None:
                self.bus, self._own_bus = bus, False
            else:
                self.bus = Bus.open(BusConfig(robot=o.robot, mode="client", connect=list(o.connect),
                                              config_file=o.zenoh_config))
            self.obs = RunObserver(self.bus, trace_limit=o.trace_limit)
            self.obs.start()
        else:
            self.runtime = EmbeddedRuntime(o.actor_names(), config=o.config, overrides=o.overrides(), robot=o.robot,
                                           zenoh_config=o.zenoh_config, trace_limit=o.trace_limit)
            await self.runtime.start()
            self.bus, self.obs = self.runtime.bus, self.runtime.obs
        assert self.bus is not None and self.obs is not None
        self._mic_lock = asyncio.Lock()
        self._mic = operator.RemoteMicrophone(self.bus)
        self.obs.listeners.append(self._on)
        for stream in (keys.REPLY_AUDIO, keys.SCENE, keys.POSES):
            self._subs.append(self.bus.subscribe(stream, on_message=self._on_extra))
        self._parser = self._new_parser()
        try:
            await asyncio.wait_for(self.obs.world_ready.wait(), o.world_timeout_s)
        except asyncio.TimeoutError:
            if self.embedded:
                await self.close()
                raise RuntimeError(f"the humanoid published no world state in {o.world_timeout_s:g} s") from None
            # a deployment without a body yet: the robot still hears and understands; state says so
        return self

    async def close(self) -> None:
        """Stop the embedded actors and close the bus."""
        for s in self._subs:
            s.close()
        self._subs = []
        if self.obs is not None:
            self.obs.close()
        if self.runtime is not None:
            await self.runtime.close()
            self.runtime = None
        elif self.bus is not None and self._own_bus:
            self.bus.close()
        if self._asr_pool is not None:
            self._asr_pool.shutdown(wait=False, cancel_futures=True)

    async def __aenter__(self) -> "Robot":
        return await self.start()

    async def __aexit__(self, *exc: Any) -> None:
        await self.close()

    # ---- what happens (for event streams) ----------------------------------------------------------
    def listen(self, fn: Callable[[str, Any], None]) -> Callable[[], None]:
        """Call fn(key, message) on the loop for every message the robot observes; returns an unsubscribe."""
        self._listeners.append(fn)
        return lambda: self._listeners.remove(fn) if fn in self._listeners else None

    def _on_extra(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.SceneGeometry):
            self.scene = msg
        elif isinstance(msg, m.GeomPoses):
            self.poses = msg
        self._on(key, msg)

    def _on(self, key: str, msg: Any) -> None:
        match msg:
            case m.WorldState() if self._parser is not None:
                self._parser.update_world(msg)
                self._update_bias(msg)
            case m.SpeechStarted():
                self._open_speech = msg.utterance_id
                self._last_speech = time.monotonic()
                if self._capture is not None:
                    self._capture.append(msg.utterance_id)
            case m.SpeechEnded():
                self._last_speech = time.monotonic()
                if self._open_speech == msg.utterance_id:
                    self._open_speech = ""
        for fn in list(self._listeners):
            try:
                fn(key, msg)
            except Exception:  # a listener's bug (a closed web socket) must not stop the others
                import logging

                logging.getLogger("vta.robot").exception("listener failed on %s", key)

    # ---- talking to it -------------------------------------------------------------------------------
    def send(self, text: str) -> str:
        """Send one typed command without waiting; its utterance id (the execution id)."""
        assert self.bus is not None and self.obs is not None, "start() the robot first"
        return operator.send_text(self.bus, text, observer=self.obs, actor=self.options.name)

    async def wait(self, utterance_id: str, timeout: float = 180.0) -> UtteranceRecord:
        """Wait until an utterance settled (dropped, answered, refused, or its plan ended); TimeoutError."""
        assert self.obs is not None
        if not await self.obs.wait_settled(utterance_id, timeout):
            raise TimeoutError(f"utterance {utterance_id} did not settle in {timeout:g} s")
        rec = self.obs.utterances[utterance_id]
        if rec.plan_status:
            # `state` after the plan's end: the body's states and the controller's result travel apart, so the
            # latest state here may be from before it (the room read as "hallway" right after "succeeded")
            for _ in range(2):
                await self.obs.state_changed(0.5)
        return rec

    async def say(self, text: str, timeout: float = 180.0) -> UtteranceRecord:
        """A typed command (it skips the ASR); what became of it once it settled."""
        return await self.wait(self.send(text), timeout)

    async def hear(self, audio: Any, sample_rate: int = 16000, *, timeout: float = 180.0,
                   realtime: bool | None = None, wait: bool = True) -> list[UtteranceRecord]:
        """Play audio into the robot as its microphone (a path, file bytes or an array); every utterance
        the VAD found in it, once each settled ([] when there was no speech). One audio source at a time.

        realtime: pace the audio as a live microphone (default: not in `fast` mode).
        """
        pcm = audio_pcm(audio, sample_rate)
        uids = await self.play(pcm, realtime=realtime)
        if not wait:
            return [self.record(u) for u in uids]
        return [await self.wait(u, timeout) for u in uids]

    async def play(self, pcm: np.ndarray, *, realtime: bool | None = None) -> list[str]:
        """Publish 16 kHz mono audio as the microphone and return the utterance ids the VAD gave it."""
        assert self._mic_lock is not None
        rt = (not self.options.fast) if realtime is None else realtime
        async with self._mic_lock:
            self._capture = []
            try:
                pad = np.zeros(int(0.3 * 16000), np.float32)
                try:
                    await self.stream_audio(np.concatenate([pad, np.asarray(pcm, np.float32), pad]), realtime=rt)
                finally:
                    self.end_audio()  # even when cancelled midway: the VAD never keeps a half utterance open
                await self._vad_quiet()
                return list(self._capture)
            finally:
                self._capture = None

    async def begin_talking(self) -> None:
        """Take the microphone for a live stream (push-to-talk): `publish_chunk`s, then `end_audio`,
        then `end_talking`. Other audio waits meanwhile."""
        assert self._mic_lock is not None
        await self._mic_lock.acquire()

    def end_talking(self) -> None:
        """Give the microphone back (after `begin_talking`)."""
        assert self._mic_lock is not None
        if self._mic_lock.locked():
            self._mic_lock.release()

    async def stream_audio(self, pcm: np.ndarray, *, realtime: bool = True) -> None:
        """Publish audio chunks (16 kHz mono float32) on the microphone key, paced like a microphone."""
        assert self.bus is not None
        rate = 1.0 if realtime else FAST_FACTOR
        t0 = time.monotonic()
        for i in range(0, len(pcm), CHUNK):
            due = t0 + (i + CHUNK) / 16000.0 / rate
            await asyncio.sleep(max(0.0, due - time.monotonic()))
            self.publish_chunk(pcm[i:i + CHUNK])

    def publish_chunk(self, pcm: np.ndarray, source: str = "remote") -> None:
        """One chunk of microphone audio (a remote microphone: the console's push-to-talk)."""
        assert self._mic is not None, "start() the robot first"
        self._mic.chunk(pcm, source)

    def end_audio(self) -> None:
        """End of the microphone stream: the VAD closes an utterance still open."""
        assert self._mic is not None, "start() the robot first"
        self._mic.end()

    async def _vad_quiet(self, quiet_s: float = 0.6, timeout: float = 30.0) -> None:
        """After the end of stream: wait until no utterance is open and the VAD was quiet for quiet_s."""
        deadline = time.monotonic() + timeout
        t_end = time.monotonic()
        while time.monotonic() < deadline:
            last = max(t_end, self._last_speech)
            if not self._open_speech and time.monotonic() - last >= quiet_s:
                return
            await asyncio.sleep(0.02)

    async def execute(self, steps: list[m.PlanStep], text: str = "") -> str:
        """Send a plan straight to the controller (which checks every step's limits); its execution id."""
        assert self.bus is not None and self.obs is not None
        return operator.send_plan(self.bus, steps, text=text, observer=self.obs)

    async def stop(self, reason: str = "stop", timeout: float = 2.0) -> m.RobotState:
        """The e-stop. Returns the first robot state showing that the body handled it (zero velocity
        commanded); StopTimeout when no body confirmed within `timeout` (the stop went out anyway)."""
        assert self.bus is not None and self.obs is not None
        before = self.obs.robot.estops if self.obs.robot is not None else None
        t0 = time.monotonic()
        operator.send_stop(self.bus, reason, actor=self.options.name)
        while time.monotonic() - t0 < timeout:
            st = self.obs.robot
            if st is not None and st.stopped and (st.estops > before if before is not None else st.t_mono >= t0):
                return st
            await self.obs.state_changed()
        raise StopTimeout(f"no body confirmed the stop within {timeout:g} s")

    # ---- doors that never act ------------------------------------------------------------------------
    def _new_parser(self) -> Any:
        from vta_runtime.understanding import Parser, load_domain

        parser = Parser(load_domain(self._domain()))
        if self.obs is not None and self.obs.world is not None:
            parser.update_world(self.obs.world)
        return parser

    def _domain(self) -> str:
        o = self.options
        return o.domain or o.settings.get("intent", {}).get("domain") or \
            o.config.get("actors", {}).get("intent", {}).get("domain") or "home_robot"

    def parse(self, text: str) -> Any:
        """What the robot would understand (an understanding.ParseOutcome), against the world it sees now.

        The same domain, world and parser as the intent actor: the same result as `vta run --text`.
        """
        assert self._parser is not None, "start() the robot first"
        return self._parser.parse(text)

    @property
    def transcriber(self) -> Any:
        """The robot's own Transcriber (the embedded ASR actor's), or one with the same settings and bias."""
        asr = self.actors.get("asr")
        if asr is not None:
            return asr.tr
        if self._transcriber is None:
            from vta_runtime.hearing import AsrSettings, Transcriber

            s = actor_settings("asr", self.options.config, self.options.overrides().get("asr"))
            self._transcriber = Transcriber(AsrSettings(model=s.model, language=s.language,
                                                        cpu_threads=s.cpu_threads, beam_size=s.beam_size))
            self._asr_settings = s
            self._names: list[str] = []
            self._update_bias(self.obs.world if self.obs else None, force=True)
        return self._transcriber

    def _update_bias(self, world: m.WorldState | None, force: bool = False) -> None:
        """Keep our own transcriber's prompt as the ASR actor keeps its own (understanding.bias)."""
        if self._transcriber is None or not self._asr_settings.bias:
            return
        from vta_runtime.understanding import Parser, load_domain
        from vta_runtime.understanding.bias import bias_prompt

        names = sorted({*world.places, *world.furniture, *world.objects}) if world is not None else []
        if names != self._names or force:
            self._names = names
            parser = Parser(load_domain(self._asr_settings.domain))
            if world is not None:
                parser.update_world(world)
            self._transcriber.set_bias(prompt=bias_prompt(parser))

    async def transcribe(self, audio: Any, sample_rate: int = 16000, *, words: bool = False,
                         suffix: str = ".wav") -> Any:
        """What the robot hears in some audio (a hearing.AsrResult), without acting on it."""
        pcm = audio_pcm(audio, sample_rate, suffix=suffix)
        return await self.transcribe_pcm(pcm, words=words)

    async def transcribe_pcm(self, pcm: np.ndarray, *, words: bool = False) -> Any:
        """transcribe() for 16 kHz mono float32 audio already decoded."""
        tr = self.transcriber
        if self._asr_pool is None:
            self._asr_pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="robot-asr")
        loop = asyncio.get_running_loop()
        return await loop.run_in_executor(self._asr_pool, lambda: tr.transcribe(pcm, words=words))

    # ---- what a user checks ----------------------------------------------------------------------------
    @property
    def state(self) -> m.RobotState | None:
        """The body's latest state (None before the first one)."""
        return self.obs.robot if self.obs else None

    @property
    def world(self) -> m.WorldState | None:
        """The latest world state (None before the first one)."""
        return self.obs.world if self.obs else None

    def record(self, utterance_id: str) -> UtteranceRecord:
        """What is known about one utterance (KeyError for an id never seen)."""
        assert self.obs is not None
        return self.obs.utterances[utterance_id]

    def history(self, limit: int = 20) -> list[UtteranceRecord]:
        """The latest utterances this robot object has seen, newest first."""
        assert self.obs is not None
        return [self.obs.utterances[u] for u in reversed(self.obs.order[-limit:])]

    def distance_to(self, place: str) -> float:
        """Metres from the robot to a named place of the world."""
        assert self.world is not None and self.state is not None
        p = self.world.places[place]
        return math.hypot(self.state.x - p.x, self.state.y - p.y)


class SyncRobot:
    """:class:`Robot` for code without an event loop: the same doors, blocking. Its loop runs in a thread."""

    def __init__(self, options: RobotOptions | None = None, **kw: Any) -> None:
        self.robot = Robot(options, **kw)
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, name="vta-robot", daemon=True)

    def _call(self, coro: Any, timeout: float | None = None) -> Any:
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(timeout)

    def start(self) -> "SyncRobot":
        self._thread.start()
        self._call(self.robot.start())
        return self

    def close(self) -> None:
        if self._thread.is_alive():
            self._call(self.robot.close())
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(10)

    def __enter__(self) -> "SyncRobot":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def say(self, text: str, timeout: float = 180.0) -> UtteranceRecord:
        """See Robot.say."""
        return self._call(self.robot.say(text, timeout))

    def hear(self, audio: Any, sample_rate: int = 16000, timeout: float = 180.0) -> list[UtteranceRecord]:
        """See Robot.hear."""
        return self._call(self.robot.hear(audio, sample_rate, timeout=timeout))

    def transcribe(self, audio: Any, sample_rate: int = 16000, words: bool = False) -> Any:
        """See Robot.transcribe."""
        return self._call(self.robot.transcribe(audio, sample_rate, words=words))

    def parse(self, text: str) -> Any:
        """See Robot.parse."""
        async def run() -> Any:
            return self.robot.parse(text)

        return self._call(run())

    def stop(self, reason: str = "stop", timeout: float = 2.0) -> m.RobotState:
        """See Robot.stop."""
        return self._call(self.robot.stop(reason, timeout))

    @property
    def state(self) -> m.RobotState | None:
        return self.robot.state

    @property
    def world(self) -> m.WorldState | None:
        return self.robot.world

    def distance_to(self, place: str) -> float:
        return self.robot.distance_to(place)
