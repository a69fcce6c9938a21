"""vta_runtime: on-device voice-to-action for humanoid robots.

`Robot` (async) and `SyncRobot` (blocking) embed the robot in a program or join a deployment; see
vta_runtime/robot.py. They are imported on first use, so `import vta_runtime` loads nothing heavy.
"""
from __future__ import annotations

from typing import Any

__all__ = ["Robot", "SyncRobot", "RobotOptions"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from vta_runtime import robot

        return getattr(robot, name)
    raise AttributeError(f"module 'vta_runtime' has no attribute {name!r}")
