"""`vta up`: the zenoh router plus one OS process per actor, watched and restarted with backoff.

Status lines go to stdout (`[up] asr: running (pid 123)`, `[up] asr exited (rc -9); restart in 0.5 s`).
Ctrl-C (or SIGTERM) stops the actors in reverse order, then the router.

Like systemd's ``Restart=on-failure`` with ``RestartPreventExitStatus=2`` and ``StartLimitBurst``: a process
that exits with 2 (bad settings, a missing model: restarting cannot help) is not restarted, and one that
needs more than ``[up] restart_limit_burst`` restarts within ``restart_limit_interval_s`` is given up; either
way `vta up` says why (the process's last error line) and stops everything, exit code 2 or 1.
"""
from __future__ import annotations

import asyncio
import collections
import json
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vta_runtime.actor import read_toml
from vta_runtime.config import SettingsFile, UpTable, check_settings

#: the exit code of a process whose input is wrong (settings, model, files): never restarted
EXIT_BAD_INPUT = 2


@dataclass
class Child:
    """One supervised process."""

    name: str
    argv: list[str]
    proc: asyncio.subprocess.Process | None = None
    restarts: int = 0
    started_at: float = 0.0
    stopping: bool = False
    task: asyncio.Task[Any] | None = None
    env: dict[str, str] = field(default_factory=dict)
    last_error: str = ""  # its latest "error: ..." line on stderr: why it exited
    stderr_task: asyncio.Task[Any] | None = None
    restart_times: collections.deque[float] = field(default_factory=collections.deque)


@dataclass
class Supervisor:
    """Starts, watches and stops a deployment."""

    config_path: str
    config: dict[str, Any]
    fast: bool = False
    children: dict[str, Child] = field(default_factory=dict)
    log: Any = None
    out: Any = None  # where status lines go (stdout; stderr when stdout carries a JSON report)
    settings: SettingsFile = field(default_factory=SettingsFile)
    #: set when the deployment cannot go on (an actor exited with 2, or restarted too often); rc says how
    failed: asyncio.Event | None = None
    failure_rc: int = 0

    @classmethod
    def from_file(cls, path: str, fast: bool = False) -> "Supervisor":
        """A supervisor for a deployment TOML, checked strictly before anything starts."""
        config = read_toml(path)
        return cls(path, config, fast=fast, settings=check_settings(config, path))

    @property
    def endpoint(self) -> str:
        return self.config.get("router", {}).get("endpoint", "tcp/127.0.0.1:7447")

    @property
    def security(self) -> Any:
        """The generated secure deployment named by [security] dir, or None (plain local profile)."""
        sec = self.config.get("security")
        if not sec:
            return None
        from vta_runtime.security import Deployment

        return Deployment.load(sec.get("dir", "out/secure"))

    @property
    def robot(self) -> str:
        return self.config.get("robot", "robot1")

    def _say(self, text: str) -> None:
        print(f"[up] {text}", file=self.out or sys.stdout, flush=True)

    def _argv(self, *args: str) -> list[str]:
        return [sys.executable, "-m", "vta_runtime.cli", *args]

    def plan(self) -> list[Child]:
        up = self.config.get("up", {})
        router = self.config.get("router", {})
        sec = self.security
        kids = []
        if router.get("start", True):
            argv = self._argv("router", "--listen", self.endpoint)
            env: dict[str, str] = {}
            if sec is not None:
                from vta_runtime.security import ROUTER_LOG_FILTER

                argv += ["--config", str(sec.router_config)]
                env["RUST_LOG"] = os.environ.get("RUST_LOG", ROUTER_LOG_FILTER)  # ACL denials in the log
            elif router.get("config"):
                argv += ["--config", router["config"]]
            kids.append(Child("router", argv, env=env))
        for name in up.get("actors", []):
            argv = self._argv("actor", name, "--connect", self.endpoint, "--robot", self.robot,
                              "--config", self.config_path)
            if sec is not None:
                argv += ["--zenoh-config", str(sec.client_config(name))]  # this actor's own credentials
            if name == "humanoid" and self.fast:
                argv += ["--set", json.dumps({"fast": True})]
            kids.append(Child(name, argv))
        return kids

    async def _spawn(self, child: Child) -> None:
        env = dict(os.environ, PYTHONUNBUFFERED="1", **child.env)
        child.proc = await asyncio.create_subprocess_exec(
            *child.argv, env=env, start_new_session=True, stderr=asyncio.subprocess.PIPE,
            stdout=None if self.out in (None, sys.stdout) else self.out)
        child.started_at = time.monotonic()
        child.last_error = ""
        loop = asyncio.get_running_loop()
        child.stderr_task = loop.create_task(self._relay(child, child.proc.stderr), name=f"stderr:{child.name}")
        self._say(f"{child.name}: started (pid {child.proc.pid})")

    async def _relay(self, child: Child, stream: asyncio.StreamReader) -> None:
        """Pass the child's stderr on unchanged, remembering its last error line (the reason it may exit)."""
        while line := await stream.readline():
            text = line.decode(errors="replace")
            sys.stderr.write(text)
            sys.stderr.flush()
            if text.startswith("error: "):
                child.last_error = text[len("error: "):].strip()

    def _give_up(self, child: Child, rc: int, why: str) -> None:
        reason = f": {child.last_error}" if child.last_error else ""
        self._say(f"{child.name}: exited (rc {rc}){reason}; {why}")
        self.failure_rc = self.failure_rc or (EXIT_BAD_INPUT if rc == EXIT_BAD_INPUT else 1)
        if self.failed is not None:
            self.failed.set()

    async def _watch(self, child: Child) -> None:
        up = self.settings.up or UpTable()
        backoff = up.restart_backoff_s
        while not child.stopping:
            assert child.proc is not None
            rc = await child.proc.wait()
            if child.stderr_task is not None:
                await child.stderr_task  # the last error line is in before we report it
            if child.stopping:
                return
            if rc == EXIT_BAD_INPUT:
                self._give_up(child, rc, "not restarting (exit code 2: fix the settings or input it names); "
                                         "stopping the deployment")
                return
            now = time.monotonic()
            child.restart_times.append(now)
            while child.restart_times and now - child.restart_times[0] > up.restart_limit_interval_s:
                child.restart_times.popleft()
            if len(child.restart_times) > up.restart_limit_burst:
                self._give_up(child, rc, f"restarted {up.restart_limit_burst} times within "
                                         f"{up.restart_limit_interval_s:g} s; giving up ([up] restart_limit_burst); "
                                         "stopping the deployment")
                return
            # a process that ran a while before dying starts its backoff afresh
            if now - child.started_at > 30:
                child.restarts = 0
            delay = backoff[min(child.restarts, len(backoff) - 1)]
            child.restarts += 1
            self._say(f"{child.name}: exited (rc {rc}); restart #{child.restarts} in {delay:g} s")
            await asyncio.sleep(delay)
            if not child.stopping:
                await self._spawn(child)

    async def start(self) -> None:
        for child in self.plan():
            if self.failed is not None and self.failed.is_set():
                return  # something before it cannot run: start nothing more
            self.children[child.name] = child
            await self._spawn(child)
            child.task = asyncio.get_running_loop().create_task(self._watch(child), name=f"watch:{child.name}")
            if child.name == "router":
                await wait_port(self.endpoint, 10.0, give_up=self.failed)

    async def stop(self) -> None:
        # the actors first, all at once, and the router only after they are gone: an actor that shuts
        # down cleanly says goodbye through the router, so its watchers see an exit, not a lost robot
        actors = [c for c in reversed(list(self.children.values())) if c.name != "router"]
        await self._stop_children(actors)
        await self._stop_children([c for c in self.children.values() if c.name == "router"])

    async def _stop_children(self, children: list[Child]) -> None:
        for child in children:
            child.stopping = True
            if child.proc and child.proc.returncode is None:
                try:
                    child.proc.send_signal(signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for child in children:
            if child.proc and child.proc.returncode is None:
                try:
                    await asyncio.wait_for(child.proc.wait(), 8.0)
                except asyncio.TimeoutError:
                    child.proc.kill()
                    await child.proc.wait()
            if child.task:
                child.task.cancel()
            self._say(f"{child.name}: stopped")

    async def wait_alive(self, bus: Any, timeout: float) -> set[str]:
        """Wait until every actor's liveliness token is seen (or the deployment failed)."""
        want = {n for n in self.children if n != "router"}
        deadline = time.monotonic() + timeout
        alive: set[str] = set()
        while time.monotonic() < deadline and not (self.failed and self.failed.is_set()):
            alive = await asyncio.to_thread(bus.alive_actors, 1.0)
            if want <= alive:
                return alive
            await asyncio.sleep(0.3)
        return alive

    async def main(self, texts: list[str] | None, report: str | None, timeout: float, once: bool) -> int:
        from vta_runtime.bus import BusConfig
        from vta_runtime.connection import open_bus
        from vta_runtime.interrupts import until_stopped
        from vta_runtime.observer import RunObserver
        from vta_runtime.operator import OPERATOR, DriveOptions, drive
        from vta_runtime.runtime import install_signal_handlers

        stop = asyncio.Event()
        install_signal_handlers(stop)
        self.failed = stop  # a deployment that cannot go on stops like Ctrl-C, with failure_rc
        self.out = sys.stderr if report == "-" else sys.stdout
        sec = self.security
        bus = None
        rc = 0
        try:
            await self.start()
            if stop.is_set():
                return self.failure_rc or rc
            bus = await open_bus(BusConfig(robot=self.robot, mode="client", connect=[self.endpoint],
                                           config_file=str(sec.client_config(OPERATOR)) if sec is not None else None),
                                 30.0, say=self._say)
            alive = await self.wait_alive(bus, 120.0)
            if stop.is_set():
                return self.failure_rc or rc
            missing = {n for n in self.children if n != "router"} - alive
            self._say("all actors alive: " + ", ".join(sorted(alive)) if not missing
                      else f"actors not alive after 120 s: {', '.join(sorted(missing))}")
            if once:
                obs = RunObserver(bus)
                obs.start()
                ok = await until_stopped(drive(bus, obs, DriveOptions(texts=list(texts or []),
                                                                      settle_timeout_s=timeout), stop), stop)
                obs.close()
                obs.print_summary(self.out)
                if report == "-":
                    print(json.dumps(obs.report(), indent=2), flush=True)
                elif report:
                    Path(report).write_text(json.dumps(obs.report(), indent=2))
                rc = 0 if ok else 1
            else:
                last = ""
                while not stop.is_set():
                    try:
                        await asyncio.wait_for(stop.wait(), 5.0)
                    except asyncio.TimeoutError:
                        alive = await asyncio.to_thread(bus.alive_actors, 1.0)
                        line = "alive: " + ", ".join(sorted(alive))
                        if line != last:
                            self._say(line)
                            last = line
        finally:
            if bus is not None:
                bus.close()
            await self.stop()
        return self.failure_rc or rc

    def run(self, texts: list[str] | None = None, report: str | None = None, timeout: float = 240.0,
            once: bool = False) -> int:
        return asyncio.run(self.main(texts, report, timeout, once))


async def wait_port(endpoint: str, timeout: float, give_up: asyncio.Event | None = None) -> bool:
    """Wait until a tcp/HOST:PORT endpoint accepts connections (False after the timeout or `give_up`)."""
    hostport = endpoint.split("/", 1)[-1]
    host, _, port = hostport.rpartition(":")
    host = host.strip("[]")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not (give_up is not None and give_up.is_set()):
        try:
            _, w = await asyncio.open_connection(host, int(port))
            w.close()
            return True
        except OSError:
            await asyncio.sleep(0.1)
    return False
