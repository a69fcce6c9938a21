"""The stop path through the running actors with real speech: it listens to the microphone itself and
does not wait for the end of the utterance; ordinary speech never stops the robot."""
from __future__ import annotations

import asyncio

from vta_runtime import messages as m
from vta_runtime import operator
from vta_runtime.hearing.commands import DEMO_COMMANDS, commands_dir

from vta_runtime.testing import until

from test_hearing_pipeline import DATA, Pipeline


async def navigate(p: Pipeline, place: str) -> str:
    uid = operator.send_text(p.bus, f"go to the {place}", observer=p.obs)
    await asyncio.wait_for(p.obs.first_command_seen.wait(), 30)
    return uid


async def test_real_stops_halt_a_navigating_robot_before_the_utterance_ends(tmp_path):
    """Eight real speakers say "stop" (Speech Commands) to a robot on its way: most are heard, and each
    stop that is heard goes out before the VAD has even closed that utterance (no hangover, no final)."""
    clips = sorted((DATA / "stop").glob("*.wav"))
    caught = spotted = 0
    async with Pipeline(tmp_path, humanoid_fast=False) as p:
        for i, clip in enumerate(clips):
            p.obs.first_command_seen.clear()
            uid = await navigate(p, ["bedroom", "kitchen", "living room"][i % 3])
            await asyncio.sleep(0.3)
            n0 = len(p.seen)
            await p.by["mic"].play(str(clip))
            await p.obs.wait_all_settled(30)
            new = p.seen[n0:]
            stops = [s for _, s in new if isinstance(s, m.EStop) and s.source == "asr"]
            if stops:
                caught += 1
                spotted += "spotter" in stops[0].reason
                assert p.obs.utterances[uid].plan_status == "cancelled", clip.name
                assert await until(lambda: p.obs.robot.speed < 0.05, 3), clip.name
                # nothing of that utterance may move the robot again
                assert not [g for _, g in new if isinstance(g, m.ActionGoal)], clip.name
        p.assert_healthy()
    # measured offline (a check per 64 ms of new audio): 9 of the 10 real clips of the shared set by the spotter; the
    # n-best alternatives of the transcripts catch some it misses (tiny.en hears "Start"): 8/8 here at load 6-12
    assert caught >= 7, f"only {caught}/{len(clips)} real stops heard"
    # most heard from the audio itself, not from a transcript after the end of the utterance (how soon: the
    # benchmark); the transcripts' share grew with their alternatives (spotted 6 of 8 once at load 6-12)
    assert spotted >= caught - 2, (spotted, caught)


async def test_ordinary_speech_never_stops_the_robot(tmp_path):
    """Real words of other speakers and the bundled spoken commands, said while the robot moves: the
    spotter checks every one of them many times, and never stops the robot."""
    files = [p for w in ("go", "left", "right", "yes", "no", "bird", "tree") for p in sorted((DATA / w).glob("*.wav"))[:2]]
    files += [commands_dir() / f"{stem}.wav" for stem in DEMO_COMMANDS if stem != "stop"]
    async with Pipeline(tmp_path, humanoid_fast=False) as p:
        await navigate(p, "bedroom")
        for f in files:
            await p.by["mic"].play(str(f))
        await p.obs.wait_all_settled(60)
        assert p.by["asr"].stop_checks >= 3 * len(files), p.by["asr"].stop_checks
        assert not p.of(m.EStop), [s.reason for s in p.of(m.EStop)]
        p.assert_healthy()


async def test_a_killed_spotter_process_stops_the_robot_says_so_and_comes_back(tmp_path):
    """kill -9 of the stop spotter's own process while the robot navigates: the robot stops, says why, does not
    move again by itself, and a new spotter process hears the next real "stop"."""
    import os
    import signal

    from vta_runtime import keys

    async with Pipeline(tmp_path, humanoid_fast=False) as p:
        said: list[str] = []
        sub = p.bus.subscribe(keys.REPLY, on_message=lambda k, msg: said.append(msg.text))
        asr = p.by["asr"]
        old = asr.spotter_pid
        uid = await navigate(p, "bedroom")
        assert await until(lambda: p.obs.robot.speed > 0.1, 5), "the robot is not navigating"
        os.kill(old, signal.SIGKILL)
        assert await until(lambda: p.obs.robot.speed < 0.05, 3), "still moving after the spotter was killed"
        assert await until(lambda: p.obs.utterances[uid].plan_status in ("cancelled", "aborted"), 3)
        assert await until(lambda: any("stop word listener" in t for t in said), 3), said
        stops = p.of(m.EStop)
        assert stops and stops[-1].source == "asr" and stops[-1].lost == ["spotter"], stops
        # hearing comes back by itself (a new process), motion does not
        assert await until(lambda: asr.spotter_pid != old and asr._spotter_proc.checks == 0
                           and asr._spotter_proc._ready.is_set(), 60)
        x0 = p.robot_xy()
        await asyncio.sleep(1.0)
        assert p.obs.robot.speed < 0.05 and abs(p.robot_xy()[0] - x0[0]) < 0.05, "moved again by itself"
        n0 = len(p.of(m.EStop))
        p.obs.first_command_seen.clear()
        await navigate(p, "kitchen")
        await asyncio.sleep(0.3)
        await p.by["mic"].play(str(sorted((DATA / "stop").glob("*.wav"))[1]))
        assert await until(lambda: any(s.reason == "stop heard (spotter)" for s in p.of(m.EStop)[n0:]), 10), \
            [s.reason for s in p.of(m.EStop)[n0:]]
        sub.close()
        p.assert_healthy()
