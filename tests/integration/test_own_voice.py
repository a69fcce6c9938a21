"""The robot must not hear itself: its own TTS reply, mixed into the microphone input, is no command."""
from __future__ import annotations

import asyncio
import collections

import numpy as np
import pytest

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.actors.intent import Reply, is_echo
from vta_runtime.hearing import to_mono_16k
from vta_runtime.testing import AUDIO_ACTORS, EmbeddedRobot


class Room:
    """The room's sound reaching the microphone: 32 ms chunks in real time, silence between the sounds played,
    as a real microphone never stops (an utterance held open for the rest of a command ends on the silence
    that follows; a test that stopped streaming 1 s after the words left it open for ever)."""

    def __init__(self, robot: EmbeddedRobot) -> None:
        self.robot, self.seq, self.queue = robot, 0, collections.deque()
        self.task = asyncio.get_running_loop().create_task(self._stream())

    def play(self, pcm16k: np.ndarray) -> None:
        audio = np.concatenate([np.zeros(4800, np.float32), pcm16k.astype(np.float32)])
        self.queue.extend(audio[i:i + 512] for i in range(0, len(audio), 512))

    async def _stream(self) -> None:
        silence = np.zeros(512, np.float32)
        t0 = asyncio.get_running_loop().time()
        while True:
            chunk = self.queue.popleft() if self.queue else silence
            chunk = np.pad(chunk, (0, 512 - chunk.size))
            self.robot.bus.publish(keys.AUDIO, m.AudioChunk(seq=self.seq, pcm=chunk.tobytes(), t_audio=self.seq * 0.032,
                                                            robot=self.robot.bus.robot), actor="mic")
            self.seq += 1
            await asyncio.sleep(max(0.0, t0 + self.seq * 0.032 - asyncio.get_running_loop().time()))

    def close(self) -> None:
        self.task.cancel()


async def test_robot_voice_in_the_mic_is_not_a_command(tmp_path):
    settings = {"recovery": {"speak": True}, "humanoid": {"fast": True}}
    async with EmbeddedRobot(AUDIO_ACTORS, fast=True, workdir=tmp_path, settings=settings) as robot:
        voices: list[m.ReplyAudio] = []
        sub = robot.bus.subscribe(keys.REPLY_AUDIO, on_message=lambda k, msg: voices.append(msg))
        room = Room(robot)
        try:
            start = robot.state
            rec = await robot.say("say go to the kitchen")
            assert rec.dialog == "execute"
            assert await robot.wait_for(lambda: voices, timeout=30), "the robot did not speak"
            voice = to_mono_16k(np.frombuffer(voices[0].pcm, np.float32)[:, None], voices[0].sample_rate)
            # acoustic loopback: the robot's speaker is heard by its own microphone ("kitchen": a word tiny.en hears
            # reliably in espeak's voice; "bedroom" came out as "mad room" once under load)
            room.play(voice)
            heard = lambda: [u for u in robot.obs.utterances.values() if u.source == "audio" and u.decided.is_set()]
            assert await robot.wait_for(lambda: heard(), timeout=60), "the loopback audio was not transcribed"
            echo = heard()[0]
            assert "kitchen" in echo.transcript.lower(), echo.transcript
            assert echo.dialog == "none" and not echo.plan, echo.to_json()
            assert robot.actors["intent"].counters["own_voice"] == 1
            await asyncio.sleep(1.0)
            assert robot.moved_from(start) < 0.02, "the robot obeyed its own voice"

            # the same sound from the person (long after the robot spoke) is a command: the guard is specific.
            # tiny.en hears espeak's "go to the kitchen" at confidence 0.25-0.65 (espeak-ng's output differs a little
            # from one synthesis to the next in a process), so the robot may ask, or not catch it: the person
            # answers "yes" to "did you mean ...?" and says it again when the robot did not catch it
            robot.actors["intent"].settings.own_voice_window_s = 0.0
            robot.actors["intent"]._said.clear()
            tries = []
            for _ in range(3):
                room.play(voice)
                assert await robot.wait_for(lambda: len(heard()) > 1 + len(tries), timeout=60), \
                    f"the person's command was not decided: {[u.to_json() for u in robot.obs.utterances.values()]}"
                tries.append(heard()[-1])
                if tries[-1].outcome == "confirm":
                    await robot.say("yes")
                if tries[-1].outcome in ("act", "confirm"):
                    break
            assert robot.actors["intent"].counters["own_voice"] == 1, "the person was taken for the robot"
            assert await robot.wait_for(lambda: robot.distance_to("kitchen") < 0.3, timeout=120), \
                [u.to_json() for u in tries]
        finally:
            room.close()
            sub.close()


async def test_one_utterance_heard_twice_moves_the_robot_once(tmp_path):
    # a VAD re-sends an utterance that a vanished ASR may have answered already: the second final of the
    # same utterance must not run the command again
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        start = robot.state
        uid = m.new_id()
        robot.obs.record(uid, "audio", 0.0)
        final = m.Transcript(text="go forward one meter", confidence=0.9, utterance_id=uid, robot=robot.bus.robot)
        robot.bus.publish(keys.TRANSCRIPT, final, actor="asr")
        assert await robot.obs.wait_settled(uid, 60), "the command never ended"
        assert abs(robot.moved_from(start) - 1.0) < 0.3, robot.moved_from(start)
        robot.bus.publish(keys.TRANSCRIPT, final, actor="asr")
        await asyncio.sleep(3.0)  # (a second run of a 1 m move would have begun long before this)
        assert abs(robot.moved_from(start) - 1.0) < 0.3, "the same utterance ran twice"
        assert robot.actors["intent"].counters["duplicates"] == 1


def test_an_echo_is_the_reply_or_its_clauses_never_a_short_command_inside_it():
    assert not is_echo("go to the kitchen", Reply.of("Going to the kitchen."))  # a word apart: the person
    assert not is_echo("go to the kitchen", Reply.of("I am idle in the kitchen, holding nothing."))
    status = Reply.of("I'm in the kitchen, holding the red cup.")
    assert is_echo("I'm in the kitchen holding the red cup", status)   # all of it
    assert is_echo("I'm in the kitchen", status) and is_echo("holding the red cap", status)  # a clause, misheard
    assert not is_echo("go to the kitchen", status)                     # the person's command
    question = Reply.of("Which one do you mean: the red cup or the blue cup?")
    assert is_echo("the red cup or the blue cup", question)
    assert not is_echo("the red cup", question)                         # the person's answer
    assert not is_echo("go to the kitchen", Reply.of("I will go to the kitchen and then pick up the cup."))
    assert is_echo("Did you mean move forward five meters?", Reply.of("Did you mean move forward 5 meters?"))


async def _heard(robot: EmbeddedRobot, text: str) -> str:
    """A final transcript of `text` from the recognizer, as the microphone would bring it; its dialog turn."""
    uid = m.new_id()
    robot.obs.record(uid, "audio", 0.0)
    robot.bus.publish(keys.TRANSCRIPT, m.Transcript(text=text, confidence=0.9, utterance_id=uid,
                                                    robot=robot.bus.robot), actor="asr")
    assert await robot.obs.wait_settled(uid, 60), f"{text!r} was never decided"
    return robot.obs.utterances[uid].dialog


async def test_a_command_inside_the_robots_last_reply_is_still_obeyed(tmp_path):
    # seen: after the robot said where it was ("... in the kitchen ..."), the person's "go to the kitchen" was
    # taken for the robot's own voice and ignored
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        replies: list[str] = []
        sub = robot.bus.subscribe(keys.REPLY, on_message=lambda k, msg: replies.append(msg.text))
        await robot.say("go to the kitchen")
        replies.clear()
        await robot.say("where are you")
        assert await robot.wait_for(lambda: any("kitchen" in r.lower() for r in replies), timeout=30), replies
        said = next(r for r in replies if "kitchen" in r.lower())
        assert await _heard(robot, said) == "none"               # its own reply, heard back: no command
        assert await _heard(robot, "go to the kitchen") == "execute"  # the person's command, inside that reply
        sub.close()
