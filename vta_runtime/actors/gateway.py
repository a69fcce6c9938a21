"""Gateway actor: the HTTP API, the OpenAI-compatible transcription and the web console (vta_runtime.web) in a
`vta up` deployment. It is a remote operator (typed commands) and a remote microphone (push-to-talk, voice
commands) on the bus; it parses and transcribes on its own copy of the robot's domain and model, never for
the robot: what the robot does is decided by its own intent and dialog actors.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import msgspec

from vta_runtime import keys
from vta_runtime.actor import Actor, SettingsError


class GatewaySettings(msgspec.Struct, kw_only=True):
    """HTTP gateway settings.

    host / port: where to listen (default 127.0.0.1:8080; another host needs a token).
    token_file: a file holding the bearer token every API request must carry (default "": none; the secure
        profile's is DIR/http.token).
    rate_limit: requests per second per client, 0 for none (default 0; the stop is never limited).
    allow_plans: take plans on POST /api/v1/robot/execute (default True; False in the secure profile, where
        only the dialog may publish plans).
    max_audio_s / max_text_chars: the longest audio and text accepted (default 30 s, 500 characters).
    domain / model: the robot's domain and ASR model, for the parse and transcription doors (defaults
        home_robot, tiny.en: set them as the intent and asr actors have them).
    """

    host: str = "127.0.0.1"
    port: int = 8080
    token_file: str = ""
    rate_limit: int = 0
    allow_plans: bool = True
    max_audio_s: float = 30.0
    max_text_chars: int = 500
    domain: str = "home_robot"
    model: str = "tiny.en"


class GatewayActor(Actor):
    """Serves the robot over HTTP from inside a deployment."""

    name = "gateway"
    settings_type = GatewaySettings
    publishes = (keys.TEXT, keys.AUDIO, keys.ESTOP)

    async def setup(self) -> None:
        from vta_runtime.robot import Robot, RobotOptions
        from vta_runtime.web import ServeOptions
        from vta_runtime.web.server import check

        s = self.settings
        token = None
        if s.token_file:
            try:
                token = Path(s.token_file).read_text().strip() or None
            except OSError as exc:
                raise SettingsError(f"[actors.gateway] token_file: {exc}") from None
        self.opts = ServeOptions(host=s.host, port=s.port, token=token, rate_limit=s.rate_limit or None,
                                 allow_plans=s.allow_plans, max_audio_s=s.max_audio_s, max_text_chars=s.max_text_chars)
        check(self.opts)
        self.robot = Robot(RobotOptions(name=self.name, robot=self.robot_id(), domain=s.domain, model=s.model,
                                        world_timeout_s=0.0))
        await self.robot.start(bus=self.bus)
        self.server: Any = None

    def robot_id(self) -> str:
        return self.bus.robot

    async def run(self) -> None:
        from vta_runtime.web import serve_robot

        def ready(server: Any) -> None:
            self.server = server
            self.log.warning("serving http://%s:%d/", self.opts.host, self.opts.port)

        await serve_robot(self.robot, self.opts, ready)

    async def cleanup(self) -> None:
        if self.server is not None:
            self.server.should_exit = True
        await self.robot.close()
