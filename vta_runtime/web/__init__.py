"""The robot on the web: the HTTP contract, the OpenAI-compatible transcription, the event stream,
the remote microphone and the console page (`vta serve`, or the `gateway` actor of a deployment).

app.py routes, schemas.py the bodies, contract.py the conversions, errors.py the codes, events.py the
stream, docs.py the /docs page, server.py `vta serve`, static/ the console (no build step).
"""
from vta_runtime.web.app import ServeOptions, create_app
from vta_runtime.web.server import ServeError, serve, serve_robot

__all__ = ["ServeOptions", "create_app", "serve", "serve_robot", "ServeError"]
