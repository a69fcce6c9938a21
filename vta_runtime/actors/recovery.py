"""Recovery actor: carries out the dialog's decisions. For each ParseResult of the intent actor (the one
decision per utterance, made there in its dialog) it publishes one DialogTurn (what happens now): execute (a
Plan to the controller), ask (a DialogPrompt), reject, stop (the e-stop), cancelled, or timeout (a question
unanswered for answer_timeout_s). It parses nothing itself. It explains failures, speaks its replies and keeps
the history.
"""
from __future__ import annotations

import asyncio
import re
import time
from typing import Any

import msgspec
import numpy as np

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actor import Actor, SeenIds
from vta_runtime.messages.actions import CONTROL, Say, Stop


MAX_SPOKEN = 300  # characters of one reply: ~20 s of voice
#: said instead of publishing a plan while no controller's liveliness token is present (the plan would
#: reach nobody and never end)
NO_CONTROLLER = "I can't move right now: my controller is not running."
_ACTOR_NAME = re.compile(r"^[a-z][a-z0-9_-]{0,31}$")
# how an actor is named when the robot says it lost contact with it ("the ros2" reads badly)
_SPOKEN_NAME = {"ros2": "ROS 2 bridge", "asr": "speech recognizer", "vad": "voice detector",
                "mic": "microphone", "humanoid": "body", "spotter": "stop word listener"}


class RecoverySettings(msgspec.Struct, kw_only=True):
    """Dialog settings.

    domain: the domain whose failure replies are spoken (default "home_robot"; the same as the intent actor's).
    answer_timeout_s: how long a question waits for its answer (default 8 s); then a timeout turn, which also
        drops the question in the intent actor.
    speak: synthesize replies with espeak-ng and publish the audio (default True).
    voice: espeak-ng voice (default "en-us").
    history_dir: where the JSONL history goes (default "out/history"; "" to disable).
    play: play the voice on the local sound device when there is one (default True; the audio is
        published and recorded either way).
    """

    domain: str = "home_robot"
    answer_timeout_s: float = 8.0
    speak: bool = True
    voice: str = "en-us"
    history_dir: str = "out/history"
    play: bool = True


def _legacy_action(p: m.ParseResult) -> str:
    """The turn of a ParseResult recorded before it carried one (replays of old recordings): as its outcome says."""
    return {"act": "execute", "confirm": "ask", "clarify": "ask"}.get(p.outcome, "reject")


class RecoveryActor(Actor):
    """Carries out the dialog turns of one robot."""

    name = "recovery"
    settings_type = RecoverySettings
    subscribes = (keys.PARSE, keys.PLAN_RESULT, keys.ESTOP, keys.GOAL, keys.UNHEARD)
    publishes = (keys.TURN, keys.PROMPT, keys.REPLY, keys.REPLY_AUDIO, keys.PLAN, keys.ESTOP)

    async def setup(self) -> None:
        from vta_runtime.understanding import load_domain

        self.history: Any = None
        self.domain = await asyncio.to_thread(load_domain, self.settings.domain)
        self._asked_at: float | None = None  # when the pending question was asked (None: none pending)
        self.speaker: Any = None
        if self.settings.speak:
            from vta_runtime.hearing import Speaker

            self.speaker = Speaker(voice=self.settings.voice)
        if self.settings.history_dir:
            from vta_runtime.history import History

            self.history = History(self.settings.history_dir)
        self._plans: dict[str, m.DialogTurn] = {}
        self._ended = SeenIds()  # plans whose end was handled
        self._pending_uid = ""
        # who is alive (liveliness tokens): a plan goes out only while a controller is there to carry it out
        self._alive: set[str] = set()
        self._alive_watch = self.bus.watch_liveliness(self._on_token)
        self._alive |= await asyncio.to_thread(self.bus.alive_actors, 1.0)
        self.spawn(self._ticker(), "ticker")

    def _on_token(self, actor: str, alive: bool) -> None:
        (self._alive.add if alive else self._alive.discard)(actor)

    async def _ticker(self) -> None:
        from vta_runtime.understanding.dialog import TIMEOUT_REPLY

        while True:
            await asyncio.sleep(0.25)
            if self._asked_at is not None and time.monotonic() - self._asked_at > self.settings.answer_timeout_s:
                self._asked_at = None
                self._emit(m.ParseResult(action="timeout", outcome="", say=TIMEOUT_REPLY), self._pending_uid, text="")

    async def handle(self, key: str, msg: Any) -> None:
        match msg:
            case m.ActionGoal(step=Say(text=text)):
                # a plan's words are spoken when the controller gets to them: after going to whom they are for
                if text:
                    self._say(text, msg.utterance_id)
            case m.ActionGoal() | m.ActionCancel():
                pass
            case m.ParseResult(ignored=why) if why:
                # not a command at all (the robot's own voice): no reply, or it would talk to itself
                dt = m.DialogTurn(action="none", outcome="reject", text=msg.text, reply="", utterance_id=msg.utterance_id)
                self.publish(keys.TURN, dt)
                if self.history is not None:
                    self.history.append_turn(msg.utterance_id, dt, note=why)
            case m.ParseResult():
                self._emit(msg, msg.utterance_id, msg.text, t_ref=msg.t_speech_end_mono)
            case m.UtteranceDropped():  # spoken, but no speech recognizer took it: say so, keep a trace
                self._say("Sorry, I didn't catch that. Please say it again.", msg.utterance_id)
                if self.history is not None:
                    self.history.append_unheard(msg.utterance_id, msg.reason)
            case m.PlanResult() if self._ended.seen_before(msg.plan_id):
                pass  # the same end again: the controller re-sends what a fault may have swallowed
            case m.PlanResult():
                done = self._plans.pop(msg.plan_id, None)
                for r in msg.results:
                    # what the body found out is the answer: "I'm in the kitchen, holding the red cup"
                    if r.get("action") in ("status", "find", "find_person") and r.get("status") == "succeeded" \
                            and r.get("reason"):
                        self._say(r["reason"], msg.utterance_id)
                failed = next((r for r in msg.results if r.get("status") not in ("succeeded",)), None)
                if failed and msg.status in ("failed", "rejected", "aborted"):
                    from vta_runtime.understanding.dialog import failure_reply

                    reply = failure_reply(self.domain, failed.get("action", ""), failed.get("status", ""),
                                          failed.get("reason", ""))
                    if reply:
                        self._say(reply, msg.utterance_id)
                if self.history is not None:  # also the end of a plan an earlier dialog process started
                    self.history.append_result(msg.utterance_id, done, msg)

    async def handle_urgent(self, key: str, msg: Any) -> None:
        if isinstance(msg, m.EStop):
            # a stop from anywhere (the spotter, another actor) also drops a pending question (the intent
            # actor drops it too)
            self._asked_at = None
            # what is said comes from this template only; a stop's reason is logged, never read out (anyone
            # may send a stop, with any reason): a dead-man stop is explained when it comes from an actor
            # that keeps a watchdog, naming the actors it lost
            src = keys.publisher_of_key(key)
            lost = [a for a in msg.lost if _ACTOR_NAME.match(a)][:3]
            if src in keys.WATCHDOGS and lost:
                names = [_SPOKEN_NAME.get(a, a) for a in lost]
                self._say(f"I stopped: I lost contact with the {' and the '.join(names)}.", msg.utterance_id)
            self.log.info("stop from %s: %s", src, msg.reason[:200])

    def _emit(self, parse: m.ParseResult, uid: str, text: str, t_ref: float = 0.0) -> None:
        action = parse.action or _legacy_action(parse)
        plan_steps = list(parse.plan) if action in ("execute", "stop") else []
        plan_id = ""
        control = [s for s in plan_steps if isinstance(s, CONTROL)]
        if action == "stop" or (action == "execute" and control and isinstance(control[0], Stop)):
            self.estop("stop command", uid, t_ref)
            action = "stop"
            plan_steps = []
        elif action == "execute" and control:
            self.publish(keys.PLAN, m.ControlCommand(command=control[0].action, utterance_id=uid))
            plan_steps = [s for s in plan_steps if not isinstance(s, CONTROL)]
            if not plan_steps:
                action = control[0].action
        refused = action == "execute" and bool(plan_steps) and "controller" not in self._alive
        if refused:
            self.log.warning("no controller is running: refusing the plan of %r", text[:80])
            action, plan_steps = "reject", []
        if action == "execute" and plan_steps:
            plan_id = m.new_id()
            self.publish(keys.PLAN, m.Plan(plan_id=plan_id, steps=plan_steps, text=text, utterance_id=uid,
                                           t_speech_end_mono=t_ref))
        elif action == "execute":
            action = "none"
        reply = NO_CONTROLLER if refused else parse.say if parse.action else parse.reply
        dt = m.DialogTurn(action=action, outcome=parse.outcome, intent=parse.intent, slots=dict(parse.slots),
                          plan_id=plan_id, plan=plan_steps, reply=reply, text=text, utterance_id=uid)
        if plan_id:
            self._plans[plan_id] = dt
        self.publish(keys.TURN, dt)
        if action == "ask":
            self._pending_uid = uid
            self._asked_at = time.monotonic()
            self.publish(keys.PROMPT, m.DialogPrompt(kind=parse.outcome or "clarify", text=reply,
                                                     timeout_s=self.settings.answer_timeout_s, utterance_id=uid))
        elif action not in ("none",):
            self._asked_at = None  # any other turn settles the question (an answer, a new command, a stop)
        if reply:
            self._say(reply, uid)
        if self.history is not None:
            self.history.append_turn(uid, dt)

    def _say(self, text: str, uid: str) -> None:
        text = text[:MAX_SPOKEN]  # bounded speech, bounded audio
        self.publish(keys.REPLY, m.SpokenReply(text=text, utterance_id=uid))
        if self.speaker is not None:
            self.spawn(self._voice(text, uid), "tts")

    async def _voice(self, text: str, uid: str) -> None:
        pcm, sr = await asyncio.to_thread(self.speaker.synthesize, text)
        self.publish(keys.REPLY_AUDIO, m.ReplyAudio(text=text, sample_rate=sr,
                                                    pcm=np.asarray(pcm, np.float32).tobytes(), utterance_id=uid))
        if self.settings.play and self._can_play is not False:
            await asyncio.to_thread(self._play, pcm, sr)

    _can_play: bool | None = None

    def _play(self, pcm: np.ndarray, sr: int) -> None:
        """Play on the default output device; without PortAudio or a device, say so once and go on."""
        try:
            import sounddevice as sd

            sd.play(np.asarray(pcm, np.float32), sr, blocking=True)
            self._can_play = True
        except Exception as exc:  # sounddevice raises OSError without PortAudio, PortAudioError without a device
            if self._can_play is None:
                self.log.info("not playing replies (no sound output: %s); they are still published", exc)
            self._can_play = False

    async def cleanup(self) -> None:
        if getattr(self, "history", None) is not None:
            self.history.close()
