"""`vta deploy init`: what it writes is complete, private, valid for zenoh, and bad requests are refused."""
from __future__ import annotations

import ipaddress
import json
import stat

import pytest
import zenoh
from cryptography import x509

from tests.conftest import ROOT, run_vta
from vta_runtime.security import (ALL_ACTORS, OPERATOR, Deployment, SecurityError, acl_config, init_deployment,
                                  may_publish)
from vta_runtime.supervisor import Supervisor


def test_init_writes_a_ca_a_router_certificate_and_one_credential_per_actor(tmp_path):
    paths = init_deployment(tmp_path / "sec", actors=["controller", "mic"], host="robot.local")
    d = tmp_path / "sec"
    assert {p.relative_to(d).as_posix() for p in paths} >= {
        "ca.pem", "ca.key", "router.pem", "router.key", "users.txt", "router.json5",
        "clients/controller.json5", "clients/mic.json5", f"clients/{OPERATOR}.json5"}
    # secrets are readable by their owner only
    for name in ("ca.key", "router.key", "users.txt", "router.json5", "clients/mic.json5"):
        assert stat.S_IMODE((d / name).stat().st_mode) == 0o600, name
    # the router's certificate is issued by the CA and names the host, localhost and 127.0.0.1
    ca = x509.load_pem_x509_certificate((d / "ca.pem").read_bytes())
    cert = x509.load_pem_x509_certificate((d / "router.pem").read_bytes())
    cert.verify_directly_issued_by(ca)
    san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert "robot.local" in san.get_values_for_type(x509.DNSName)
    assert ipaddress.ip_address("127.0.0.1") in san.get_values_for_type(x509.IPAddress)
    # one distinct password per user, and each client config holds exactly its own
    users = dict(line.split(":", 1) for line in (d / "users.txt").read_text().splitlines())
    assert set(users) == {"controller", "mic", OPERATOR}
    assert len(set(users.values())) == 3 and all(len(p) >= 24 for p in users.values())
    mic = json.loads((d / "clients/mic.json5").read_text())
    assert mic["transport"]["auth"]["usrpwd"] == {"user": "mic", "password": users["mic"]}
    assert mic["connect"]["endpoints"] == ["tls/robot.local:7448"]
    # zenoh itself accepts every generated config
    zenoh.Config.from_file(str(d / "router.json5"))
    for p in (d / "clients").iterdir():
        zenoh.Config.from_file(str(p))


def test_default_is_every_actor_and_the_template_is_valid_zenoh_config(tmp_path):
    init_deployment(tmp_path / "s")
    assert {p.stem for p in (tmp_path / "s" / "clients").iterdir()} == {*ALL_ACTORS, OPERATOR}
    zenoh.Config.from_file(str(ROOT / "deploy" / "secure-router.json5"))


def test_rules_deny_by_default_and_follow_the_key_scheme():
    acl = acl_config(["controller", "intent", "recovery", "mic"])
    assert acl["enabled"] and acl["default_permission"] == "deny"
    assert may_publish("controller", "vta/robot1/controller/goal")
    assert not may_publish("mic", "vta/robot1/controller/goal")
    assert not may_publish("controller", "vta/robot1/recovery/plan")
    assert may_publish("recovery", "vta/robot1/recovery/plan") and may_publish("intent", "vta/robot1/intent/parse")
    assert all(may_publish(u, "vta/robot1/humanoid/estop") for u in ("mic", "intent", "controller"))
    assert not may_publish("mic", "other/robot1/mic/audio")


def test_each_user_reads_only_what_it_needs():
    from vta_runtime.security import may_read

    audio = "vta/robot1/mic/audio"
    # the VAD cuts utterances from it, the ASR's stop spotter listens to it from the first 100 ms
    assert may_read("vad", audio) and may_read("asr", audio) and may_read("recorder", audio)
    assert not any(may_read(u, audio) for u in ("intent", "recovery", "controller", "humanoid", "operator", "gateway"))
    assert may_read("humanoid", "vta/robot1/controller/goal") and not may_read("intent", "vta/robot1/controller/goal")
    assert may_read("operator", "vta/robot1/recovery/turn") and may_read("recovery", "vta/robot1/recovery/plan")
    assert all(may_read(u, "vta/robot1/mic/estop") and may_read(u, "vta/robot1/mic/health")
               for u in ("mic", "asr", "operator", "someone"))
    assert not may_read("someone", "vta/robot1/humanoid/state")  # an unknown user: stops and heartbeats only
    rules = {r["id"]: r for r in acl_config(["mic", "controller"])["rules"]}
    assert rules["answer-mic"]["key_exprs"] == ["vta/*/mic/**"]  # queryables only on its own chunk


@pytest.mark.parametrize("kwargs, words", [
    (dict(actors=[]), "no actors"),
    (dict(actors=["Bad Name"]), "bad name"),
    (dict(actors=["a/b"]), "bad name"),
    (dict(actors=["mic"], port=0), "bad port"),
    (dict(actors=["mic"], port=70000), "bad port"),
    (dict(actors=["mic"], host="a b"), "bad host"),
    (dict(actors=["mic"], host="tls/x"), "bad host"),
])
def test_bad_requests_are_refused_clearly(tmp_path, kwargs, words):
    with pytest.raises(SecurityError, match=words):
        init_deployment(tmp_path / "s", **kwargs)
    assert not (tmp_path / "s" / "users.txt").exists()


def test_existing_deployment_is_not_overwritten(tmp_path):
    init_deployment(tmp_path / "s", actors=["mic"])
    before = (tmp_path / "s" / "users.txt").read_text()
    with pytest.raises(SecurityError, match="already holds"):
        init_deployment(tmp_path / "s", actors=["mic"])
    assert (tmp_path / "s" / "users.txt").read_text() == before
    init_deployment(tmp_path / "s", actors=["mic"], force=True)
    assert (tmp_path / "s" / "users.txt").read_text() != before


def test_cli_deploy_init_and_its_clear_refusal(tmp_path):
    proc = run_vta("deploy", "init", str(tmp_path / "s"), "--actors", "controller,humanoid", "--host", "10.0.0.5")
    assert proc.returncode == 0, proc.stderr
    assert "router.json5" in proc.stdout
    assert json.loads((tmp_path / "s" / "profile.json").read_text())["endpoint"] == "tls/10.0.0.5:7448"
    again = run_vta("deploy", "init", str(tmp_path / "s"))
    assert again.returncode == 2 and "already holds" in again.stderr and "Traceback" not in again.stderr


def test_up_without_generated_credentials_says_what_to_run(tmp_path):
    toml = tmp_path / "d.toml"
    toml.write_text(f'[security]\ndir = "{tmp_path / "nothing"}"\n[up]\nactors = ["humanoid"]\n')
    proc = run_vta("up", str(toml), "--text", "go to the kitchen", timeout=60)
    assert proc.returncode == 2
    assert "vta deploy init" in proc.stderr and "Traceback" not in proc.stderr
    # an actor with no credentials in the directory is named
    init_deployment(tmp_path / "sec", actors=["humanoid"])
    toml.write_text(f'[security]\ndir = "{tmp_path / "sec"}"\n[up]\nactors = ["humanoid", "asr"]\n')
    with pytest.raises(SecurityError, match="no credentials for 'asr'"):
        Supervisor.from_file(str(toml)).plan()
    assert Deployment.load(tmp_path / "sec").client_config("humanoid").is_file()


def test_deploy_init_with_the_ros2_bridge_and_every_packaged_profile_is_valid(tmp_path):
    from vta_runtime.actor import read_toml
    from vta_runtime.config import check_settings
    from vta_runtime.profiles import PROFILES, profile_path

    proc = run_vta("deploy", "init", str(tmp_path / "s"), "--actors", "controller,recovery,intent", "--ros2")
    assert proc.returncode == 0, proc.stderr
    assert {p.stem for p in (tmp_path / "s" / "clients").iterdir()} == {
        "controller", "recovery", "intent", "ros2", "ros2-robot", OPERATOR}
    zenoh.Config.from_file(str(tmp_path / "s" / "router.json5"))
    acl = \
        json.loads((tmp_path / "s" / "router.json5").read_text())["access_control"]
    rules = {r["id"]: r for r in acl["rules"]}
    assert rules["ros2-bridge-publish"]["key_exprs"][-1] == "0/cmd_vel/*/*"
    assert rules["ros2-bridge-call"]["key_exprs"][0] == "0/navigate_to_pose/_action/send_goal/*/*"
    assert may_publish("ros2", "vta/robot1/humanoid/state") and not may_publish("mic", "vta/robot1/humanoid/state")
    bad = tmp_path / "bad.toml"
    bad.write_text("domain_id = 999\n")
    proc = run_vta("deploy", "init", str(tmp_path / "t"), "--ros2-mapping", str(bad))
    assert proc.returncode == 2 and "domain_id 999" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "t" / "users.txt").exists()
    for name in PROFILES:  # a typo in a packaged profile is caught here, not on a robot
        check_settings(read_toml(str(profile_path(name))), name)
