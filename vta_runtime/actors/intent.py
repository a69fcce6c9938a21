"""Intent actor: transcripts and typed commands -> parse results, against the active domain and the
names the world publishes. A "stop" is also sent to the e-stop key right here, before any dialog."""
from __future__ import annotations

import asyncio
import time
from typing import Any

import msgspec

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor


class IntentSettings(msgspec.Struct, kw_only=True):
    """Intent settings.

    domain: domain name (shipped) or path to a domain YAML file (default "home_robot").
    """

    domain: str = "home_robot"


class IntentActor(Actor):
    """Understands what was said."""

    name = "intent"
    settings_type = IntentSettings
    subscribes = (keys.TRANSCRIPT, keys.TEXT, keys.WORLD)
    publishes = (keys.PARSE, keys.ESTOP)

    async def setup(self) -> None:
        from vta_runtime.understanding import Parser, load_domain

        self.parser = Parser(await asyncio.to_thread(load_domain, self.settings.domain))

    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.WorldState():
                self.parser.update_world(msg)
            case m.Transcript(partial=False):
                self._parse(msg.text, msg.utterance_id, msg.confidence, list(msg.alternatives), msg.t_speech_end_mono)
            case m.TextCommand():
                self._parse(msg.text, msg.utterance_id, 1.0, [], msg.t_mono)

    def _parse(self, text: str, uid: str, conf: float, alts: list[str], t_ref: float) -> None:
        t0 = time.perf_counter()
        p = self.parser.parse(text, asr_confidence=conf, alternatives=alts)
        ms = (time.perf_counter() - t0) * 1000.0
        if p.intent == "stop" and p.outcome in ("act", "confirm"):
            self.estop("stop command", uid, t_ref)
        j = p.to_json()
        self.publish(keys.PARSE, m.ParseResult(
            text=text, outcome=j["outcome"], intent=j["intent"] or "", slots=dict(j["slots"]),
            plan=[m.PlanStep(action=s["action"], args={k: v for k, v in s.items() if k != "action"})
                  for s in j["plan"]],
            confidence=float(j["confidence"]), reply=j["reply"] or "", missing=list(getattr(p, "missing", []) or []),
            parse_ms=ms, t_speech_end_mono=t_ref, utterance_id=uid))
