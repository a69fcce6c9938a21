"""The MuJoCo home and humanoid with onboard skill controllers.

    from vta_runtime.sim import HomeSim, SimSettings, SimEvent
    sim = HomeSim(SimSettings())
    sim.submit("g1", "navigate", {"location": "kitchen"})
    while True: events = sim.step_control() ...
"""
from .event import SimEvent
from .home import HomeSim
from .settings import SimSettings

__all__ = ["HomeSim", "SimSettings", "SimEvent"]
