"""Every message that crosses the bus, defined once (pure data: stdlib + msgspec only).

Each message carries the robot id, a monotonic and a wall timestamp, and the
utterance id that ties audio -> transcript -> intent -> action result.
Schemas evolve only by appending fields that have defaults.
"""
from vta_runtime.messages.core import *  # noqa: F401,F403
from vta_runtime.messages.core import __all__  # noqa: F401
