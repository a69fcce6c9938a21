"""The packaged deployment profiles (`vta up --profile local|secure`), found from an installed copy too."""
from __future__ import annotations

import difflib
from pathlib import Path

from vta_runtime.actor import SettingsError

#: where the profiles and the router config live inside the package
DEPLOY_DIR = Path(__file__).resolve().parent / "deploy"
PROFILES: dict[str, str] = {
    "local": "the router on tcp/127.0.0.1:7447 and one process per actor, no security",
    "secure": "TLS, a user and password per actor and access control (run `vta deploy init out/secure` first)",
}


def nearest(word: str, choices: list[str] | tuple[str, ...] | set[str]) -> str:
    """' (did you mean X?)' for the closest choice, or '' when nothing is close."""
    close = difflib.get_close_matches(word, sorted(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def profile_path(name: str) -> Path:
    """The TOML file of a packaged profile; a SettingsError naming the profiles otherwise."""
    if name not in PROFILES:
        raise SettingsError(f"unknown profile {name!r}{nearest(name, PROFILES)}; profiles: "
                            + "; ".join(f"{k} ({v})" for k, v in PROFILES.items()))
    return DEPLOY_DIR / f"{name}.toml"
