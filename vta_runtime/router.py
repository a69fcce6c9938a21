"""`vta router`: eclipse-zenoh's own router, opened from Python in router mode (no home-made broker)."""
from __future__ import annotations

import json
import signal
import sys
import threading
from pathlib import Path

import zenoh

#: the packaged router config (found from an installed copy too, whatever the working directory)
DEFAULT_CONFIG = Path(__file__).resolve().parent / "deploy" / "zenoh-router.json5"


def router_config(config: str | None, listen: list[str] | None) -> zenoh.Config:
    """The router's zenoh configuration: the JSON5 file, forced to router mode, endpoints overridable."""
    path = Path(config) if config else DEFAULT_CONFIG
    if path.is_file():
        conf = zenoh.Config.from_file(str(path))
    elif config:
        raise FileNotFoundError(f"zenoh router config not found: {path}")
    else:
        conf = zenoh.Config()
        conf.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:7447"]))
        conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("mode", '"router"')
    if listen:
        conf.insert_json5("listen/endpoints", json.dumps(listen))
    return conf


def run_router(config: str | None = None, listen: list[str] | None = None) -> int:
    """Run until SIGINT/SIGTERM."""
    conf = router_config(config, listen)
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    try:
        session = zenoh.open(conf)
    except zenoh.ZError as exc:
        print(f"error: could not start the zenoh router: {exc}", file=sys.stderr)
        return 2
    eps = conf.get_json("listen/endpoints")
    print(f"zenoh router {session.zid()} listening on {eps}", flush=True)
    done.wait()
    session.close()
    return 0
