"""Reaching the router: say that we wait for it, and give up after a timeout instead of hanging silently.

zenoh's own open blocks until a router in ``connect`` answers; `open_bus` runs it on a helper thread,
says "waiting for the router at tcp/..." when it takes longer than a moment, and turns zenoh's
timeout into :class:`~vta_runtime.errors.Unreachable` (exit code 1). Ctrl-C interrupts the wait.

zenoh's open cannot be cancelled: after Ctrl-C its thread is still inside zenoh, and zenoh does not support
being called while the process exits (its runtime is torn down under it). `exit_now_if_abandoned` lets the
command line leave at once in that case instead of running the interpreter's and zenoh's exit under it.
"""
from __future__ import annotations

import asyncio
import dataclasses
import logging
import os
import sys
import threading
from typing import Callable

import zenoh

from vta_runtime.bus import Bus, BusConfig
from vta_runtime.errors import Unreachable, UserError

#: how long opening may take before we say that we are waiting
GRACE_S = 0.5
#: opener threads still inside zenoh's open: each takes itself out when the open returns
_OPENING: set[threading.Thread] = set()


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


async def open_bus(config: BusConfig, timeout_s: float | None = None,
                   say: Callable[[str], None] = _stderr) -> Bus:
    """Open the bus; for a client, wait for the router up to `timeout_s` seconds (None: forever).

    The wait is an await (Ctrl-C cancels it); zenoh's blocking open runs on a daemon thread, so a
    process that gives up is never held back by it.
    """
    if not config.connect or config.mode == "embedded":
        return Bus.open(config)
    config = dataclasses.replace(config, connect_timeout_s=timeout_s)
    where = ", ".join(config.connect)
    loop = asyncio.get_running_loop()
    opened: asyncio.Future[Bus] = loop.create_future()

    def hand_over(bus: Bus | None, exc: BaseException | None) -> None:
        if opened.cancelled():
            if bus is not None:
                bus.close()  # nobody waits for it any more
        elif exc is not None:
            opened.set_exception(exc)
        else:
            opened.set_result(bus)

    def opener() -> None:
        bus, error = None, None
        try:
            bus = Bus.open(config)
        except Exception as exc:
            error = exc
        finally:
            _OPENING.discard(threading.current_thread())
        try:
            loop.call_soon_threadsafe(hand_over, bus, error)
        except RuntimeError:  # the loop is gone: the process is leaving
            if bus is not None:
                bus.close()

    thread = threading.Thread(target=opener, name="zenoh-open", daemon=True)
    _OPENING.add(thread)
    thread.start()
    try:
        return await asyncio.wait_for(asyncio.shield(opened), GRACE_S)
    except asyncio.TimeoutError:
        say(f"waiting for the router at {where}" + (f" (giving up after {timeout_s:g} s)" if timeout_s is not None
                                                  else "; Ctrl-C to give up"))
    except zenoh.ZError as exc:
        raise _user_error(exc, where, timeout_s) from None
    try:
        return await opened
    except zenoh.ZError as exc:
        raise _user_error(exc, where, timeout_s) from None


def _user_error(exc: zenoh.ZError, where: str, timeout_s: float | None) -> UserError:
    if "Unable to connect" in str(exc):
        return Unreachable(f"no router answered at {where} within {timeout_s:g} s "
                           "(is `vta up` or `vta router` running there?)")
    return UserError(f"could not open the zenoh session for {where}: {exc}")


def exit_now_if_abandoned(rc: int) -> None:
    """When a zenoh open given up on (Ctrl-C while waiting for the router) is still running: flush what was
    said and end the process with `rc` at once. Otherwise return (the normal exit follows)."""
    if not _OPENING:
        return
    logging.shutdown()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:
            pass
    os._exit(rc)
