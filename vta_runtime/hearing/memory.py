"""A process's own memory: how many malloc arenas its threads spread their allocations over."""
from __future__ import annotations

import ctypes
import ctypes.util
import logging

__all__ = ["limit_malloc_arenas"]

log = logging.getLogger(__name__)

_M_ARENA_MAX = -8  # glibc's mallopt parameter (malloc.h)

#: arenas for a whole robot's process: glibc's default is 8 per core, and every thread that allocates (zenoh's,
#: CTranslate2's and onnxruntime's workers, the executor's: ~60 in `vta run`) may get one of its own, each keeping
#: its freed memory. Measured on `vta run --fast` (the demo, no recording): peak 380 MB with glibc's default, 357 MB
#: with 2 arenas, 351 MB with 1; 2 leaves the ASR's two workers an arena each.
ARENAS = 2


def limit_malloc_arenas(arenas: int = ARENAS) -> bool:
    """Cap glibc's malloc arenas for the threads that allocate from now on (call it first thing in a process: an
    arena already made stays). False where there is no glibc (musl, macOS): nothing changes."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    ok = mallopt(_M_ARENA_MAX, int(arenas)) == 1
    if not ok:
        log.debug("mallopt(M_ARENA_MAX, %d) refused", arenas)
    return ok
