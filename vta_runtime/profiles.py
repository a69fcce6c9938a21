"""The packaged deployment profiles (`vta up --profile local|secure|ros2|ros2-secure`), found from an installed
copy too."""
from __future__ import annotations

from pathlib import Path

from vta_runtime.errors import SettingsError, did_you_mean

#: where the profiles and the router config live inside the package
DEPLOY_DIR = Path(__file__).resolve().parent / "deploy"
PROFILES: dict[str, str] = {
    "local": "the router on tcp/127.0.0.1:7447 and one process per actor, no security",
    "secure": "TLS, a user and password per actor and access control (run `vta deploy init out/secure` first)",
    "ros2": "a ROS 2 robot (rmw_zenoh on tcp/127.0.0.1:7447) as the body; the runtime's router on 7448",
    "ros2-secure": "ros2 with TLS, credentials and access control, the ROS 2 robot on the same router "
                   "(run `vta deploy init out/secure --ros2` first)",
}


def profile_path(name: str) -> Path:
    """The TOML file of a packaged profile; a SettingsError naming the profiles otherwise."""
    if name not in PROFILES:
        raise SettingsError(f"unknown profile {name!r}{did_you_mean(name, PROFILES)}; profiles: "
                            + "; ".join(f"{k} ({v})" for k, v in PROFILES.items()))
    return DEPLOY_DIR / f"{name}.toml"
