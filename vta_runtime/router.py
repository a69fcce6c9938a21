"""`vta router`: eclipse-zenoh's own router, opened from Python in router mode (no home-made broker)."""
from __future__ import annotations

import json
import os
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


#: log lines of zenoh's access control that record an allowed operation or the building of its cache:
#: zenoh logs those and denials at the same (trace) level, and the permits are most of it (~70 kB/s on an
#: idle robot, ~6 GB a day); only denials are kept
PERMIT_MARKS = (b" is authorized to ", b"caching permissions for")


def keep_denials_only(stream_fd: int) -> threading.Thread:
    """Route one of this process's output streams (zenoh's Rust logger writes to stdout) through a filter
    that drops the permits."""
    read_end, write_end = os.pipe()
    real = os.dup(stream_fd)
    os.dup2(write_end, stream_fd)
    os.close(write_end)

    def pump() -> None:
        with os.fdopen(read_end, "rb") as src, os.fdopen(real, "wb", buffering=0) as dst:
            for line in src:
                if not any(mark in line for mark in PERMIT_MARKS):
                    dst.write(line)

    t = threading.Thread(target=pump, name="router-log-filter", daemon=True)
    t.start()
    return t


def run_router(config: str | None = None, listen: list[str] | None = None, log_permits: bool = False) -> int:
    """Run until SIGINT/SIGTERM. Access-control permits are dropped from the log unless `log_permits`."""
    if not log_permits and "access_control" in os.environ.get("RUST_LOG", ""):
        for fd in (1, 2):
            keep_denials_only(fd)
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
