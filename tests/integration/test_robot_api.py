"""vta_runtime.SyncRobot as a program without an event loop uses it: text and audio in, what became of them out."""
from __future__ import annotations

import pytest

from tests.conftest import ROOT
from vta_runtime import SyncRobot
from vta_runtime.hearing import AudioError

ASSETS = ROOT / "vta_runtime" / "assets" / "commands"


def test_sync_robot_text_audio_parse_transcribe_stop():
    with SyncRobot(fast=True) as robot:
        done = robot.say("go to the kitchen")
        assert done.plan_status == "succeeded" and robot.state.room == "kitchen"
        assert robot.distance_to("kitchen") < 0.3
        start_yaw = robot.state.yaw
        heard = robot.hear((ASSETS / "turn_left.wav").read_bytes())  # the bytes of a file, as a microphone
        assert len(heard) == 1 and "left" in heard[0].transcript.lower(), [h.to_json() for h in heard]
        assert heard[0].dialog == "execute" and heard[0].plan_status == "succeeded"
        assert abs(((robot.state.yaw - start_yaw + 180) % 360 - 180) - 90) <= 5
        # the two doors that never act agree with what the robot did
        assert robot.parse("turn left").to_json()["plan"] == heard[0].plan
        assert "left" in robot.transcribe(ASSETS / "turn_left.wav").text.lower()
        with pytest.raises(AudioError):
            robot.hear(b"RIFF not audio")
        st = robot.stop()
        assert st.stopped and st.estops >= 1
