"""`vta serve`: a started Robot (embedded, or joined to a deployment) behind the HTTP server, until Ctrl-C."""
from __future__ import annotations

import asyncio
import ipaddress
import logging
from typing import Any

from vta_runtime.errors import UserError
from vta_runtime.web.app import ServeOptions, create_app

log = logging.getLogger("vta.web")


class ServeError(UserError, ValueError):
    """Settings that would make the server unsafe or unusable (a user error)."""


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check(opts: ServeOptions) -> None:
    """Refuse to listen beyond this machine without a token: anyone on the network could drive the robot."""
    if not is_loopback(opts.host) and not opts.token:
        raise ServeError(f"listening on {opts.host} without a token lets anyone who reaches it drive the robot: "
                         "give --token-file (the secure profile writes one), or keep --host 127.0.0.1")
    if not 0 <= opts.port <= 65535:
        raise ServeError(f"bad port {opts.port}")


def uvicorn_server(app: Any, opts: ServeOptions) -> Any:
    import uvicorn

    config = uvicorn.Config(app, host=opts.host, port=opts.port, log_level="warning", access_log=False,
                            lifespan="on", ws="websockets-sansio", ws_max_size=2 * 1024 * 1024, timeout_graceful_shutdown=3,
                            # longer than clients keep an idle connection (httpx: 5 s), so that the client, not the
                            # server, closes it: no request is sent on a connection the server is closing
                            timeout_keep_alive=30, backlog=512)
    return uvicorn.Server(config)


async def serve_robot(robot: Any, opts: ServeOptions, ready: Any = None) -> None:
    """Serve a started robot until the server is told to exit (SIGINT/SIGTERM, or server.should_exit)."""
    check(opts)
    server = uvicorn_server(create_app(robot, opts), opts)
    task = asyncio.get_running_loop().create_task(server.serve(), name="http")
    while not server.started and not task.done():
        await asyncio.sleep(0.02)
    if task.done():
        task.result()  # a taken port raises SystemExit(1) in uvicorn
        raise ServeError(f"could not listen on {opts.host}:{opts.port}")
    if ready is not None:
        ready(server)
    await task


async def serve(opts: ServeOptions, robot_options: Any) -> int:
    """Start the robot, serve it, close it. The exit code."""
    from vta_runtime.robot import Robot

    check(opts)
    robot = Robot(robot_options)
    await robot.start()
    where = "joined " + ", ".join(robot_options.connect) if robot_options.connect else "embedded robot"
    try:
        def ready(server: Any) -> None:
            port = server.servers[0].sockets[0].getsockname()[1] if server.servers else opts.port
            print(f"vta serve: http://{opts.host}:{port}/  ({where}; API docs at /docs"
                  f"{'; token required' if opts.token else ''})", flush=True)

        try:
            await serve_robot(robot, opts, ready)
        except SystemExit:
            raise ServeError(f"could not listen on {opts.host}:{opts.port} (in use?)") from None
    finally:
        await robot.close()
    return 0
