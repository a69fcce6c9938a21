"""One actor per module. `ACTORS` maps each actor's name to its module and class (imported lazily,
so `vta actor asr` never loads MuJoCo and `vta actor humanoid` never loads Whisper)."""
from __future__ import annotations

import importlib

ACTORS: dict[str, str] = {
    "mic": "vta_runtime.actors.mic:MicActor",
    "vad": "vta_runtime.actors.vad:VadActor",
    "asr": "vta_runtime.actors.asr:AsrActor",
    "intent": "vta_runtime.actors.intent:IntentActor",
    "recovery": "vta_runtime.actors.recovery:RecoveryActor",
    "controller": "vta_runtime.actors.controller:ControllerActor",
    "humanoid": "vta_runtime.actors.humanoid:HumanoidActor",
    "recorder": "vta_runtime.actors.recorder:RecorderActor",
    "gateway": "vta_runtime.actors.gateway:GatewayActor",
    "ros2": "vta_runtime.actors.ros2:Ros2Actor",
}


def actor_class(name: str) -> type:
    """The class of the actor called `name` (KeyError with the known names otherwise)."""
    try:
        target = ACTORS[name]
    except KeyError:
        raise KeyError(f"unknown actor {name!r}; known: {', '.join(ACTORS)}") from None
    module, cls = target.split(":")
    return getattr(importlib.import_module(module), cls)
