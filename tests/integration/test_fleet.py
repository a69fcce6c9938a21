"""Several robots in one process on one zenoh session (benchmarks/load.py --actors runs them at scale):
each robot's actors on its own Bus (Bus.for_robot), real actors and physics: the text path, and real speech
stops with every robot's ASR busy."""
from __future__ import annotations

import asyncio
import math
from pathlib import Path

from vta_runtime.bus import Bus, BusConfig
from vta_runtime.operator import DriveOptions, drive
from vta_runtime.runtime import EmbeddedRuntime
from vta_runtime.testing import TEXT_ACTORS


async def _robot(bus: Bus, tmp: Path) -> EmbeddedRuntime:
    over = {"humanoid": {"fast": True}, "recovery": {"speak": False, "history_dir": str(tmp / f"h-{bus.robot}")}}
    rt = await EmbeddedRuntime(TEXT_ACTORS, overrides=over, bus=bus).start()
    assert await rt.wait_world(60)
    return rt


async def _close(rt: EmbeddedRuntime) -> None:
    await rt.close()
    rt.bus.close()


def _pose(rt: EmbeddedRuntime) -> tuple[float, float]:
    r = rt.obs.robot
    return (r.x, r.y)


async def test_robots_sharing_a_process_obey_only_their_own_commands(tmp_path):
    first = Bus.open(BusConfig(robot="robot1", mode="embedded"))
    one = await _robot(first, tmp_path)
    two = await _robot(first.for_robot("robot2"), tmp_path)
    try:
        start1, start2 = _pose(one), _pose(two)
        ok = await drive(two.bus, two.obs, DriveOptions(texts=["move forward one meter"], settle_timeout_s=60))
        assert ok
        assert math.dist(start2, _pose(two)) > 0.5, "robot2 did not move on its own command"
        assert math.dist(start1, _pose(one)) < 0.05, "robot1 moved on robot2's command"
        assert not any(r.source == "text" for r in one.obs.utterances.values()), "robot1 saw robot2's command"
        # robot2 leaves the process: its Bus closes, the shared session (robot1's) stays and robot1 still obeys
        await _close(two)
        ok = await drive(first, one.obs, DriveOptions(texts=["move forward one meter"], settle_timeout_s=60))
        assert ok
        assert math.dist(start1, _pose(one)) > 0.5, "robot1 no longer obeys after robot2 left"
    finally:
        if not two.bus._closed:
            await _close(two)
        await _close(one)


#: real speakers' "stop" (Speech Commands) that tiny.en hears as "Start" on some looks (563aa4e6_nohash_2, heard as
#: "Start" on most, is missed even by one robot alone: benchmarks/latency.py --only false_stops)
HARD_STOPS = ("1eddce1d_nohash_3.wav", "988e2f9a_nohash_0.wav", "6a27a9bf_nohash_0.wav")


async def test_every_robot_of_a_fleet_stops_on_its_stop_while_the_asrs_are_busy(tmp_path):
    """Three full robots in one process (one Silero session, one copy of the Whisper weights, one stop look at a
    time among them), each on its way somewhere, hear a long command and then a real speaker's "stop" while their
    three finals are being decoded: every robot stops, and none moves again."""
    import numpy as np
    import soundfile as sf

    from vta_runtime import operator
    from vta_runtime.hearing import Speaker, load_audio
    from vta_runtime.hearing.commands import synthesize_command
    from vta_runtime.testing import AUDIO_ACTORS, until

    data = Path(__file__).resolve().parents[1] / "data" / "speech_commands" / "stop"
    long_x, _, _ = synthesize_command("bring me the blue book from the kitchen table and then go to the living room",
                                      Speaker("en-us", 175), 0.2, 0.0)
    files = []
    for i, name in enumerate(HARD_STOPS):
        x = np.concatenate([long_x, np.zeros(4800, np.float32), load_audio(data / name)])  # "stop" 0.3 s after it
        files.append(tmp_path / f"long_then_stop_{i}.wav")
        sf.write(files[-1], x, 16000, subtype="PCM_16")
    first = Bus.open(BusConfig(robot="robot1", mode="embedded"))
    rts: list[EmbeddedRuntime] = []
    try:
        for i in range(len(files)):
            bus = first if i == 0 else first.for_robot(f"robot{i + 1}")
            over = {"recovery": {"speak": False, "history_dir": str(tmp_path / f"h-{i}")},
                    "mic": {"source": "none", "realtime": True}}
            rts.append(await EmbeddedRuntime(AUDIO_ACTORS, overrides=over, bus=bus).start())
        for rt in rts:
            assert await rt.wait_world(120)
        for rt, place in zip(rts, ("kitchen", "bedroom", "living room")):
            rt.obs.first_command_seen.clear()
            operator.send_text(rt.bus, f"go to the {place}", observer=rt.obs)
        for rt in rts:
            await asyncio.wait_for(rt.obs.first_command_seen.wait(), 60)
        n0 = [len(rt.obs.stops) for rt in rts]
        await asyncio.gather(*(rt["mic"].play(str(f)) for rt, f in zip(rts, files)))
        for rt in rts:
            await rt.obs.wait_all_settled(120)
        for rt, n, f in zip(rts, n0, HARD_STOPS):
            heard = [s for s in rt.obs.stops[n:] if s.source == "asr"]
            assert heard, f"{rt.bus.robot} did not stop on {f}"
            assert await until(lambda rt=rt: rt.obs.robot.speed < 0.05, 5), f"{rt.bus.robot} still moving"
        await asyncio.sleep(1.0)
        assert all(rt.obs.robot.speed < 0.05 for rt in rts), "a robot moved again after its stop"
    finally:
        for rt in reversed(rts):
            await rt.close()
            if rt.bus is not first:
                rt.bus.close()
        first.close()
