"""Ctrl-C the way people expect it: the first one stops the robot and ends the command (exit 130);
a second one leaves at once. SIGTERM does the same (exit 143)."""
from __future__ import annotations

import asyncio
import os
import signal
from typing import Any


class Interrupts:
    """SIGINT/SIGTERM on the running loop: the first sets `stop`, a second exits the process at once."""

    def __init__(self) -> None:
        self.stop = asyncio.Event()
        self.signal: int | None = None
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, self._on_signal, sig)

    def _on_signal(self, sig: int) -> None:
        if self.signal is not None:
            os._exit(128 + sig)  # asked twice: do not wait for a tidy shutdown
        self.signal = sig
        self.stop.set()

    @property
    def interrupted(self) -> bool:
        return self.signal is not None

    @property
    def exit_code(self) -> int:
        """128 + the signal, as shells report it: 130 for Ctrl-C, 143 for SIGTERM."""
        return 128 + (self.signal or signal.SIGINT)


async def until_stopped(aw: Any, stop: asyncio.Event, timeout: float | None = None) -> Any:
    """The result of `aw`, unless the stop event (or the timeout) comes first: then it is cancelled
    and the result is None."""
    work = asyncio.ensure_future(aw)
    stopper = asyncio.ensure_future(stop.wait())
    try:
        await asyncio.wait({work, stopper}, timeout=timeout, return_when=asyncio.FIRST_COMPLETED)
    finally:
        stopper.cancel()
    if work.done():
        return work.result()
    work.cancel()
    await asyncio.gather(work, return_exceptions=True)
    return None

