"""`vta router`: eclipse-zenoh's own router, opened from Python in router mode (no home-made broker)."""
from __future__ import annotations

import atexit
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


#: how zenoh's access control words a permitted operation, and its cache bookkeeping; it logs those at the
#: same level (TRACE) and target as the denials, so with denials in the log (the secure profile) every
#: allowed put would be there too
PERMIT = " is authorized to "
NOT_DENIALS = (PERMIT.encode(), b": caching permissions for ")


def log_denials_only() -> None:
    """Drop zenoh's "... is authorized to ..." (and "caching permissions") lines from this process's output.

    zenoh writes its log from Rust straight to a file descriptor (stdout), so the filter sits on the
    descriptors: a pipe each, read by a thread that passes on every line but the permits (one per
    message: issue 13 measured 69 KB/s on an idle secure robot). Denials ("is unauthorized to"), warnings and our
    own lines pass unchanged.
    """
    threads = []
    for fd, stream in ((1, sys.stdout), (2, sys.stderr)):
        stream.flush()
        read_fd, write_fd = os.pipe()
        real = os.dup(fd)
        os.dup2(write_fd, fd)
        os.close(write_fd)

        def relay(read_fd: int = read_fd, real: int = real) -> None:
            with os.fdopen(read_fd, "rb") as lines, os.fdopen(real, "wb", buffering=0) as out:
                for line in lines:
                    if not any(marker in line for marker in NOT_DENIALS):
                        out.write(line)

        t = threading.Thread(target=relay, name=f"log-filter-{fd}", daemon=True)
        t.start()
        threads.append((fd, stream, t))

    def drain() -> None:  # at exit: close each pipe's only writer, let its thread pass on what is left
        for fd, stream, t in threads:
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
            os.close(fd)
            t.join(1.0)

    atexit.register(drain)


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
