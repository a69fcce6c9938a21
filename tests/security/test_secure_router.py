"""The secure router (real eclipse-zenoh process): who may connect, who may publish what."""
from __future__ import annotations

import asyncio
import json
import time

import pytest
import zenoh

from vta_runtime import keys
from vta_runtime import messages as m
from vta_runtime.bus import Bus, BusConfig
from vta_runtime.messages.actions import Navigate, Turn

CONNECT_TIMEOUT_MS = 1500


def _open_raw(endpoint: str, **inserts: str) -> zenoh.Session:
    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("connect/timeout_ms", str(CONNECT_TIMEOUT_MS))
    conf.insert_json5("scouting/multicast/enabled", "false")
    for k, v in inserts.items():
        conf.insert_json5(k.replace("__", "/"), v)
    return zenoh.open(conf)


def _bus(endpoint: str, d, user: str) -> Bus:
    return Bus.open(BusConfig(mode="client", connect=[endpoint], config_file=str(d / "clients" / f"{user}.json5")))


def test_clients_without_valid_credentials_cannot_connect(secure_router):
    endpoint, d, _log = secure_router
    ca = json.dumps(str(d / "ca.pem"))
    users = dict(line.split(":", 1) for line in (d / "users.txt").read_text().splitlines())
    tcp = endpoint.replace("tls/", "tcp/")
    attempts = {
        "plain tcp, no credentials": dict(tcp_endpoint=tcp),
        "tls, no credentials": dict(transport__link__tls__root_ca_certificate=ca),
        "tls, wrong password": dict(transport__link__tls__root_ca_certificate=ca,
                                    transport__auth__usrpwd__user='"controller"',
                                    transport__auth__usrpwd__password='"guess"'),
        "tls, unknown user": dict(transport__link__tls__root_ca_certificate=ca,
                                  transport__auth__usrpwd__user='"intruder"',
                                  transport__auth__usrpwd__password=json.dumps(users["controller"])),
        "right password, untrusted server certificate": dict(
            transport__auth__usrpwd__user='"controller"',
            transport__auth__usrpwd__password=json.dumps(users["controller"])),
    }
    for what, inserts in attempts.items():
        ep = inserts.pop("tcp_endpoint", endpoint)
        with pytest.raises(zenoh.ZError):
            s = _open_raw(ep, **inserts)
            s.close()
            pytest.fail(f"{what}: connected")
    # the same way, with the generated credentials, connects
    s = zenoh.open(zenoh.Config.from_file(str(d / "clients" / "controller.json5")))
    s.close()


async def test_only_the_owner_publishes_goals_and_plans_and_denials_are_logged(secure_router):
    endpoint, d, log = secure_router
    body = _bus(endpoint, d, "humanoid")      # the robot's body listens to goals
    ctl = _bus(endpoint, d, "recovery")       # the controller listens to plans
    got: list[tuple[str, object]] = []
    subs = [body.subscribe(keys.GOAL, on_message=lambda k, msg: got.append((k, msg))),
            ctl.subscribe(keys.PLAN, on_message=lambda k, msg: got.append((k, msg)))]
    mic, controller, recovery = (_bus(endpoint, d, u) for u in ("mic", "controller", "recovery"))
    try:
        await asyncio.sleep(1.0)  # subscriptions reach the router
        goal = m.ActionGoal(goal_id="evil", step=Navigate(location="kitchen"))
        plan = m.Plan(plan_id="evil-plan", steps=[Navigate(location="kitchen")])
        mic.publish(keys.GOAL, goal)            # authenticated, but no permission on controller/goal
        mic.publish(keys.PLAN, plan)            # nor on recovery/plan
        controller.publish(keys.PLAN, plan)     # the controller may not invent plans either
        controller.publish(keys.GOAL, m.ActionGoal(goal_id="legit", step=Turn(angle_deg=10)))
        recovery.publish(keys.PLAN, m.Plan(plan_id="legit-plan"))
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and len(got) < 2:
            await asyncio.sleep(0.05)
        await asyncio.sleep(0.5)  # anything denied would have arrived by now
        ids = sorted(getattr(msg, "goal_id", "") or getattr(msg, "plan_id", "") for _k, msg in got)
        assert ids == ["legit", "legit-plan"], got
    finally:
        for s in subs:
            s.close()
        for b in (body, ctl, mic, controller, recovery):
            b.close()
    text = log.read_text(errors="replace")
    assert "Username(mic)" in text and "unauthorized to Put (ingress) on vta/robot1/controller/goal" in text
    assert "unauthorized to Put (ingress) on vta/robot1/recovery/plan" in text
    assert " is authorized to " not in text and "caching permissions" not in text  # denials only


async def test_any_authenticated_actor_may_publish_a_stop(secure_router):
    endpoint, d, _log = secure_router
    body = _bus(endpoint, d, "humanoid")
    stops: list[str] = []
    sub = body.subscribe(keys.ESTOP, on_message=lambda k, msg: stops.append(k))
    users = ["mic", "asr", "intent", "controller", "recovery"]
    buses = {u: _bus(endpoint, d, u) for u in users}
    try:
        await asyncio.sleep(1.0)
        for u, b in buses.items():
            b.publish(keys.ESTOP, m.EStop(reason="test", source=u), actor=u)
        # a stop on another actor's estop key is allowed too: a stop is always safe
        buses["mic"].publish(keys.ESTOP, m.EStop(reason="test", source="mic"), actor="controller")
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and len(stops) < len(users) + 1:
            await asyncio.sleep(0.05)
    finally:
        sub.close()
        for b in [body, *buses.values()]:
            b.close()
    assert sorted(stops) == sorted([f"vta/robot1/{u}/estop" for u in users] + ["vta/robot1/controller/estop"])


async def test_each_actor_reads_only_what_it_needs_and_answers_only_on_its_own_keys(secure_router):
    endpoint, d, log = secure_router
    vad, intent, mic, humanoid, controller = (_bus(endpoint, d, u) for u in ("vad", "intent", "mic", "humanoid", "controller"))
    got: dict[str, list[str]] = {"vad": [], "intent": [], "intent-everything": []}
    subs = [vad.subscribe(keys.AUDIO, on_message=lambda k, msg: got["vad"].append(k)),
            intent.subscribe(keys.AUDIO, on_message=lambda k, msg: got["intent"].append(k))]
    # a credential that asks for everything gets only what it may read (the router filters what it delivers)
    everything = intent.session.declare_subscriber("vta/**", lambda s: got["intent-everything"].append(str(s.key_expr)))
    # a queryable on the controller's goal key, declared with the mic's credential, answers nobody
    forged = mic.session.declare_queryable(keys.GOAL.key("robot1"), lambda q: q.reply(keys.GOAL.key("robot1"), b"forged"))
    real = controller.session.declare_queryable(keys.GOAL.key("robot1"), lambda q: q.reply(keys.GOAL.key("robot1"), b"real"))
    try:
        await asyncio.sleep(1.0)
        # zenoh evaluates (and logs) the rules of a key once, when it first sees it; after that, allowed
        # traffic must not grow the router's log at all
        mic.publish(keys.AUDIO, m.AudioChunk(seq=0), actor="mic")
        mic.publish(keys.ESTOP, m.EStop(reason="test"), actor="mic")
        await asyncio.sleep(0.5)
        size0 = log.stat().st_size
        for i in range(1, 21):
            mic.publish(keys.AUDIO, m.AudioChunk(seq=i), actor="mic")
            await asyncio.sleep(0.02)
        mic.publish(keys.ESTOP, m.EStop(reason="test"), actor="mic")
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and len(got["vad"]) < 21:
            await asyncio.sleep(0.05)
        answers = await asyncio.to_thread(lambda: [r.ok.payload.to_bytes() for r in
                                                   humanoid.session.get(keys.GOAL.key("robot1"), timeout=2) if r.ok])
        grown = log.stat().st_size - size0
    finally:
        for s in subs:
            s.close()
        everything.undeclare()
        forged.undeclare()
        real.undeclare()
        for b in (vad, intent, mic, humanoid, controller):
            b.close()
    # (the VAD and the ASR's stop spotter hear it; the intent, which works on text, does not)
    assert len(got["vad"]) == 21 and got["intent"] == [], "the intent heard the microphone"
    # (zenoh may refuse the declaration outright or filter what it delivers: either way, no audio)
    assert not [k for k in got["intent-everything"] if not k.endswith(("/estop", "/health"))], got["intent-everything"]
    assert answers == [b"real"], answers
    text = log.read_text(errors="replace")
    assert " is authorized to " not in text, "the router logs what it allows"
    assert grown == 0, f"allowed traffic grew the router's log by {grown} bytes"
