"""The stop spotter in a process of its own: it hears "stop" while everything else is busy.

`StopListener` is the stop path on a stream of audio: its own VAD (Silero behind the energy gate) opens and closes
a `StopStream`, whose due checks the `StopSpotter` runs on the newest audio. `SpotterProcess` runs one in a child
process (`python -m vta_runtime.hearing.spotter`) at the stop path's priority (STOP_NICE, every thread of it):
no GIL, no event loop and no decoder of the parent's is on its way, and its model is not in the parent's memory.

The parent hands it audio from any thread without ever blocking (`feed`: whole frames of at most PIPE_BUF bytes on
a non-blocking pipe, so a frame goes whole or not at all; a child too starved to read loses audio, counted, and the
parent never waits for it). The child answers on its stdout, one JSON line each: ``{"ready": pid}`` once loaded,
``{"stop": text, "confidence": c, "t_mono": t}`` when a check heard a stop (t_mono: the capture time of the newest
audio it checked), ``{"checks": n}`` at each end of speech. `SpotterProcess` calls ``on_stop(t_mono, text,
confidence)`` from its reader thread the moment a stop line comes, and ``on_exit(returncode)`` when the child ends
without being asked to (killed, crashed): whoever hosts it makes the robot safe (actors/asr.py).
"""
from __future__ import annotations

import fcntl
import json
import logging
import os
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable

import numpy as np

from .audio import SAMPLE_RATE
from .memory import ARENAS
from .stop import STOP_NICE, StopSettings, StopSpotter, StopStream

__all__ = ["StopListener", "SpotterProcess"]

log = logging.getLogger("vta.spotter")

#: a frame on the pipe: the pcm's byte count and the capture time of its last sample, then float32 pcm
_HEADER = struct.Struct("<Id")
#: the most pcm bytes in one frame: header + pcm within PIPE_BUF (4096 on Linux), so a write is atomic
_MAX_PCM = (4096 - _HEADER.size) // 4 * 4
#: the parent-to-child pipe's capacity: 16 s of audio (a child that reads late still gets all of it)
_PIPE_BYTES = 1 << 20


class StopListener:
    """The stop path on a stream of 16 kHz mono float32 audio: its own VAD opens the StopStream on speech start
    and closes it at the end; `due()` / `take()` are the stream's. (benchmarks/latency.py runs it offline, the
    spotter process live: the same code.) quiet_whole_s: StopStream's quiet whole look, 160 ms of quiet."""

    def __init__(self, tail_s: float = 1.5, every_s: float = 0.064, quiet_whole_s: float = 0.16) -> None:
        from .endpointer import Endpointer
        from .gate import GatedVAD
        from .preprocess import Preprocessor
        from .vad import SileroVAD

        self.endpointer = Endpointer(vad=GatedVAD(SileroVAD()))
        self.endpointer.expect_verdicts = False  # nobody answers its pauses: the hangover decides
        self.pre = Preprocessor()
        self.stream = StopStream(tail_s=tail_s, every_s=every_s, quiet_whole_s=quiet_whole_s)
        self.speech_n = 0  # starts heard so far (an utterance's number while it is open)
        self.ended = 0  # ends heard so far

    def feed(self, chunk: np.ndarray, t_mono: float = 0.0) -> None:
        chunk = np.nan_to_num(np.asarray(chunk, np.float32), nan=0.0, posinf=0.0, neginf=0.0)
        self.stream.feed(chunk, t_mono)
        for e in self.endpointer.feed(self.pre.process(chunk)[0]):
            if e.kind == "start":
                self.speech_n += 1
                self.stream.begin(f"speech-{self.speech_n}")
            elif e.kind in ("end", "discard"):
                self.stream.end(vad_end=e.kind == "end")
                self.ended += 1

    def due(self) -> bool:
        return self.stream.due()

    def take(self) -> np.ndarray:
        return self.stream.take()


def _child_main(argv: list[str]) -> int:
    """The spotter process: audio frames on stdin, JSON lines on stdout (see the module's docstring)."""
    try:  # first: every thread started from here on (the reader, the model's workers) inherits it
        os.setpriority(os.PRIO_PROCESS, 0, STOP_NICE)
    except OSError:
        pass  # without CAP_SYS_NICE: normal priority, still no GIL or loop of the parent's
    try:
        # with autogroup scheduling (Linux's default on desktops and on this machine) a nice value counts only within
        # its session's group, and the groups share the CPU evenly: a nice -10 thread in a busy session got no more
        # than its session's share (a check took 640-720 ms at load 10). This process is a session of its own
        # (SpotterProcess starts it so); its group gets the stop path's nice against every other group.
        with open("/proc/self/autogroup", "w") as f:
            f.write(str(STOP_NICE))
    except OSError:
        pass  # no autogroup, or not permitted: the per-thread nice above is what there is
    opts = json.loads(argv[0]) if argv else {}
    turn = opts.get("turn_fd", -1)  # one check at a time among the spotters of one parent (see _TURN)
    spot = StopSpotter(settings=StopSettings(**opts.get("stop", {}))).load()
    listener = StopListener(tail_s=opts.get("tail_s", 1.5), every_s=opts.get("every_s", 0.064))
    out = sys.stdout
    cond = threading.Condition()
    eof = threading.Event()
    inp = sys.stdin.buffer
    said = threading.Lock()

    def say(obj: dict) -> None:
        with said:
            out.write(json.dumps(obj) + "\n")
            out.flush()

    def read() -> None:
        ended = 0
        # (checks and spent are the check loop's, read here at each end of speech)
        try:
            while True:
                head = inp.read(_HEADER.size)
                if len(head) < _HEADER.size:
                    break
                n, t_mono = _HEADER.unpack(head)
                body = inp.read(n)
                if len(body) < n:
                    break
                pcm = np.frombuffer(body, np.float32)
                with cond:
                    arrived[0] = time.monotonic() - t_mono
                    listener.feed(pcm, t_mono)
                    cond.notify()
                    if listener.ended != ended:
                        ended = listener.ended
                        say({"checks": checks, **{k: round(v, 1) for k, v in spent.items()}})
        finally:
            eof.set()
            with cond:
                cond.notify()

    checks = 0
    spent = {"turn_ms": 0.0, "check_ms": 0.0, "waits": 0}  # all checks so far: waiting for the turn, checking
    arrived = [0.0]  # how late the newest frame came (s after its capture): the parent's share of a delay
    stopped = 0  # the utterance number whose stop was said (no second stop for the same one)
    threading.Thread(target=read, name="spotter-intake", daemon=True).start()
    say({"ready": os.getpid()})
    st = listener.stream
    while not eof.is_set():
        with cond:
            while not eof.is_set() and not (listener.due() and listener.speech_n != stopped):
                cond.wait()
            if eof.is_set():
                break
        t_due = time.monotonic()
        waited = _take_turn(turn)
        t_turn = time.monotonic()
        try:
            # the audio is taken once the turn is ours: the newest there is when the check can run (taken before
            # the turn, it was as old as the other spotters' checks took; the onset look's is kept, StopStream)
            with cond:
                if not (listener.due() and listener.speech_n != stopped):
                    continue
                n, tail, lag_in = listener.speech_n, listener.take(), arrived[0]
                t_mono, whole = st.took_t_mono, st.took_whole
            t_check = time.monotonic()
            hit = spot.check_audio(tail, whole=whole)
            t_done = time.monotonic()
        finally:
            _give_turn(turn)
        checks += 1
        spent["turn_ms"] += (t_turn - t_due) * 1000.0
        spent["check_ms"] += (t_done - t_check) * 1000.0
        spent["waits"] += waited
        if hit:
            stopped = n
            last = spot.last
            say({"stop": last.text if last else "stop", "confidence": float(last.confidence) if last else 1.0,
                 "t_mono": t_mono, "arrived_ms": lag_in * 1000.0, "waited_ms": (t_check - t_mono) * 1000.0,
                 "turn_ms": (t_turn - t_due) * 1000.0, "check_ms": (t_done - t_check) * 1000.0, "whole": whole})
        if turn >= 0:
            # a spotter waiting for the turn has it next: a POSIX lock is no queue, and the one that just gave it up,
            # due again at once on a loaded machine, could take it back before the waiter the release woke ran
            time.sleep(_TURN_YIELD_S)
    if os.environ.get("VTA_SPOTTER_PEAK"):  # benchmarks/latency.py: this process's peak memory, as it ends
        with open("/proc/self/status") as f:
            hwm = [line.split()[1] for line in f if line.startswith("VmHWM:")]
        print("VTA_SPOTTER_PEAK_KB", hwm[0] if hwm else "nan", file=sys.stderr, flush=True)
    return 0


#: the spotter processes one process starts (several robots in one process: benchmarks/load.py --actors) take turns,
#: one check at a time, as the spotters did in one process before (hearing.stop._CHECKS): the stop path's budget is
#: one core at its raised priority, the other stays to everything else (two at once once starved a text robots'
#: process beside 3 full robots at load 15). A POSIX lock on one file they all inherit: it is per process.
_TURN: list[int] = []


#: after a check, this long before the spotter tries for the turn again: a waiter the release woke takes it first
_TURN_YIELD_S = 0.001


def _take_turn(fd: int) -> bool:
    """The check's turn among the spotters of one parent (`_TURN`); True if another held it and it was waited for."""
    if fd < 0:
        return False
    try:
        fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:
        fcntl.lockf(fd, fcntl.LOCK_EX)
        return True


def _give_turn(fd: int) -> None:
    if fd >= 0:
        fcntl.lockf(fd, fcntl.LOCK_UN)


def _turn_fd() -> int:
    if not _TURN:
        _TURN.append(os.memfd_create("vta-spotter-turn", 0))
    return _TURN[0]


class SpotterProcess:
    """A StopListener + StopSpotter in a child process. Thread-safe `feed`; callbacks from its reader thread.

    on_stop(t_mono, text, confidence): a stop was heard (t_mono: the capture time of the newest audio checked).
    on_exit(returncode): the child ended without `close()` (kill -9, a crash): it hears nothing any more.
    """

    def __init__(self, on_stop: Callable[[float, str, float], None], on_exit: Callable[[int], None],
                 settings: StopSettings | None = None, tail_s: float = 1.5, every_s: float = 0.064) -> None:
        self.on_stop = on_stop
        self.on_exit = on_exit
        self.opts = {"stop": {f: getattr(settings, f) for f in settings.__struct_fields__} if settings else {},
                     "tail_s": tail_s, "every_s": every_s}
        self.proc: subprocess.Popen | None = None
        self._ready = threading.Event()
        self._closing = False
        self._lock = threading.Lock()
        self.checks = 0  # checks the child ran (as of its latest end of speech)
        #: as of then, over all its checks: ms waiting for the turn (turn_ms), ms checking (check_ms), turns waited for
        self.spent: dict[str, float] = {}
        self.dropped = 0  # frames the child's full pipe refused
        #: (when the line came, its JSON: t_mono, text, how late the newest audio arrived, how long after its capture
        #: the check began, how long it took), newest last
        self.hits: list[tuple[float, dict]] = []

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc is not None else None

    @property
    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def start(self) -> "SpotterProcess":
        """Start the child (loading its model takes it a second or two: `wait_ready`)."""
        # glibc reads MALLOC_ARENA_MAX as the child starts: its few threads share ARENAS arenas (hearing.memory)
        env = dict(os.environ, OMP_NUM_THREADS="1", MALLOC_ARENA_MAX=str(ARENAS))
        self._ready.clear()
        turn = _turn_fd()
        self.proc = subprocess.Popen([sys.executable, "-m", "vta_runtime.hearing.spotter",
                                      json.dumps({**self.opts, "turn_fd": turn})],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, close_fds=True,
                                     pass_fds=(turn,), start_new_session=True)
        fd = self.proc.stdin.fileno()
        try:
            fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, _PIPE_BYTES)
        except OSError:
            pass  # the default 64 KiB (2 s of audio)
        os.set_blocking(fd, False)
        threading.Thread(target=self._read, args=(self.proc,), name="spotter-reader", daemon=True).start()
        return self

    def wait_ready(self, timeout: float = 60.0) -> bool:
        """True once the child has loaded its model and listens; False after the timeout or when it ended first."""
        deadline = time.monotonic() + timeout
        while not self._ready.wait(0.1):
            if not self.alive or time.monotonic() > deadline:
                return self._ready.is_set()
        return True

    def feed(self, pcm: bytes | np.ndarray, t_mono: float) -> None:
        """Hand float32 pcm to the child; never blocks (a full pipe drops the frame, counted)."""
        proc = self.proc
        if proc is None or self._closing:
            return
        data = pcm if isinstance(pcm, bytes) else np.ascontiguousarray(pcm, np.float32).tobytes()
        fd = proc.stdin.fileno() if proc.stdin else -1
        if fd < 0:
            return
        with self._lock:
            for i in range(0, len(data), _MAX_PCM):
                part = data[i:i + _MAX_PCM]
                try:
                    os.write(fd, _HEADER.pack(len(part), t_mono) + part)
                except BlockingIOError:
                    self.dropped += 1
                except (BrokenPipeError, OSError, ValueError):
                    return  # the child is gone: the reader thread says so

    def _read(self, proc: subprocess.Popen) -> None:
        from .stop import prioritize_this_thread

        prioritize_this_thread()
        assert proc.stdout is not None
        for line in proc.stdout:
            try:
                msg = json.loads(line)
            except ValueError:
                continue
            if "stop" in msg:
                self.hits.append((time.monotonic(), msg))
                del self.hits[:-64]
                try:
                    self.on_stop(float(msg.get("t_mono", 0.0)), str(msg["stop"]), float(msg.get("confidence", 0.0)))
                except Exception:  # the host's fault, not the child's: logged, the child goes on
                    log.exception("the stop spotter's on_stop failed")
            elif "checks" in msg:
                self.checks = int(msg["checks"])
                self.spent = {k: float(v) for k, v in msg.items() if k != "checks"}
            elif "ready" in msg:
                self._ready.set()
        rc = proc.wait()
        if not self._closing and proc is self.proc:
            log.error("the stop spotter process %d ended (exit %s)", proc.pid, rc)
            try:
                self.on_exit(rc)
            except Exception:
                log.exception("the stop spotter's on_exit failed")

    def close(self, timeout: float = 2.0) -> None:
        """End the child: its input closes, it exits; killed after `timeout`."""
        self._closing = True
        proc = self.proc
        if proc is None:
            return
        try:
            if proc.stdin:
                proc.stdin.close()
        except OSError:
            pass
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout)


if __name__ == "__main__":
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr)
    try:
        sys.exit(_child_main(sys.argv[1:]))
    except (BrokenPipeError, KeyboardInterrupt):  # the parent went: nobody to tell
        os._exit(0)
