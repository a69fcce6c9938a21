"""The secure deployment profile: a local CA, TLS certificates, per-actor credentials and zenoh ACL rules.

`vta deploy init DIR` calls :func:`init_deployment`, which writes (nothing of it is committed):

* ``ca.pem`` / ``ca.key``: a local certificate authority (the key stays in DIR, mode 0600)
* ``router.pem`` / ``router.key``: the router's TLS certificate (SAN: the host, localhost, 127.0.0.1)
* ``users.txt``: the router's ``user:password`` dictionary (mode 0600)
* ``router.json5``: the router's zenoh config: TLS listener, user/password auth, access control
* ``clients/<user>.json5``: one zenoh client config per actor (plus ``operator`` for `vta up`/`vta send`):
  its user, its password and the CA to trust (mode 0600)

The access control rules (``default_permission: deny``) follow the key scheme of :mod:`vta_runtime.keys`:
each user publishes only under its own actor chunk ``vta/<robot>/<user>/**``; so only the controller
publishes actuator goals, only intent/recovery publish parses and plans; every authenticated user may
publish a stop on any ``vta/<robot>/*/estop``; each reads only what it needs (:func:`reads_of`).

With the ROS 2 bridge among the actors (``ros2``), the router also carries the ROS 2 robot (rmw_zenoh
sessions that join it with the ``ros2-robot`` credential) and the rules cover the ROS 2 key space of
the bridge's mapping (:func:`ros2_acl`): only the bridge and the robot's own nodes may publish on
``/cmd_vel`` or call the Nav2 action; no other credential touches the ROS 2 domain at all.
"""
from __future__ import annotations

import datetime as dt
import ipaddress
import json
import os
import re
import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vta_runtime.actor import SettingsError
from vta_runtime.operator import OPERATOR  # the user of `vta up`'s own session and `vta send`: typed commands

#: every actor of the runtime (vta_runtime.runtime.EMBEDDED_ORDER, in start order, then the HTTP gateway)
ALL_ACTORS: tuple[str, ...] = ("recorder", "humanoid", "controller", "recovery", "intent", "asr", "vad", "mic",
                               "gateway")
#: keys a user may publish on besides its own chunk: the HTTP gateway is a remote operator (typed commands)
#: and a remote microphone (push-to-talk); it publishes no parse, plan or goal
DELEGATED: dict[str, tuple[str, ...]] = {"gateway": ("operator/text", "mic/audio"),
                                         # the ROS 2 bridge is the body (the humanoid's streams) and takes
                                         # typed commands from ROS 2's /vta/command
                                         "ros2": ("humanoid/action", "humanoid/state", "humanoid/world",
                                                  "operator/text")}
#: the ROS 2 bridge actor, and the user of the ROS 2 robot's own nodes (Nav2, the base driver: rmw_zenoh
#: sessions given clients/ros2-robot.json5 as ZENOH_SESSION_CONFIG_URI) when the bridge is deployed
ROS2_BRIDGE = "ros2"
ROS2_ROBOT = "ros2-robot"
#: the HTTP gateway's bearer token (`vta serve --secure DIR`, the gateway actor's token_file)
HTTP_TOKEN = "http.token"
#: the router's log filter that shows access-control denials ("... is unauthorized to Put (ingress) on KEY")
ROUTER_LOG_FILTER = "warn,zenoh::net::routing::interceptor::access_control=trace"
#: zenoh ACL message kinds (zenoh 1.x access_control `messages`)
DATA_MESSAGES = ("put", "delete")
_NAME = re.compile(r"^[a-z][a-z0-9_-]{0,31}$")


class SecurityError(SettingsError):
    """A secure deployment that is missing, incomplete or asked for with bad arguments (a user error)."""


@dataclass
class SecureProfile:
    """What `vta deploy init` generates.

    actors: the actor users to create (an ``operator`` user is always added).
    host: the router's host name or IP address, written into its certificate and its endpoint.
    port: the router's TLS port.
    robot: the robot id the rules are for; ``*`` (default) allows any robot id.
    cert_days: validity of the CA and the router certificate.
    ros2_mapping: with ``ros2`` among the actors, the bridge's mapping file whose ROS 2 names the rules
        cover ("" = the default mapping: a stock Nav2 robot).
    """

    actors: list[str] = field(default_factory=lambda: list(ALL_ACTORS))
    host: str = "127.0.0.1"
    port: int = 7448
    robot: str = "*"
    cert_days: int = 825
    ros2_mapping: str = ""

    def validate(self) -> None:
        """Raise SecurityError for names that cannot be a zenoh key chunk or user, or absurd values."""
        if not self.actors:
            raise SecurityError("no actors given")
        for name in [*self.actors, self.robot if self.robot != "*" else "robot"]:
            if not _NAME.match(name):
                raise SecurityError(f"bad name {name!r}: use 1-32 of a-z, 0-9, '_' and '-', starting with a letter")
        if not self.host or any(c in self.host for c in "/ :\"'[]") and not _is_ipv6(self.host):
            raise SecurityError(f"bad host {self.host!r}")
        if not 1 <= self.port <= 65535:
            raise SecurityError(f"bad port {self.port}: must be 1..65535")
        if not 1 <= self.cert_days <= 3650:
            raise SecurityError(f"bad cert_days {self.cert_days}: must be 1..3650")

    @property
    def users(self) -> list[str]:
        """Every user: the actors, then the operator (and the ROS 2 robot's, with the ROS 2 bridge)."""
        return list(dict.fromkeys([*self.actors, OPERATOR, *([ROS2_ROBOT] if ROS2_BRIDGE in self.actors else [])]))

    def ros2_keys(self) -> Any:
        """The bridge's ROS 2 key space (vta_runtime.ros2.KeySpace), or None without the bridge."""
        if ROS2_BRIDGE not in self.actors:
            return None
        from vta_runtime.ros2 import MappingError, load_mapping

        try:
            return load_mapping(self.ros2_mapping).key_space()
        except MappingError as exc:
            raise SecurityError(str(exc)) from None

    @property
    def endpoint(self) -> str:
        """The endpoint clients connect to."""
        host = f"[{self.host}]" if _is_ipv6(self.host) else self.host
        return f"tls/{host}:{self.port}"

    @property
    def listen_endpoint(self) -> str:
        """The router's listener: the address itself for an IP, every interface for a host name."""
        if _is_ip(self.host):
            return self.endpoint
        return f"tls/0.0.0.0:{self.port}"


def _is_ip(host: str) -> bool:
    try:
        ipaddress.ip_address(host)
        return True
    except ValueError:
        return False


def _is_ipv6(host: str) -> bool:
    return _is_ip(host) and ":" in host


# ---- access control ---------------------------------------------------------------------------
#: users that watch the robot's whole story for a person (vta up's own session, vta send, the HTTP gateway):
#: they read what `RunObserver` reads, the robot's voice, the scene and its poses; never the raw microphone
CONSOLES = (OPERATOR, "gateway")


def reads_of(user: str) -> list[str]:
    """The keys ``user`` may subscribe to and query, as key expressions with ``<robot>`` for the robot chunk.

    The recorder reads everything; a console what a person watching needs (CONSOLES); an actor its own
    chunk and what its class subscribes to (``subscribes``, plus ``reads`` where it reads more through a
    library); everyone the stops and the heartbeats. An unknown user reads only those.
    """
    if user == "recorder":
        return ["vta/<robot>/**"]
    from vta_runtime import keys
    from vta_runtime.actor import ACTORS, actor_class

    streams: tuple[Any, ...] = ()
    if user in CONSOLES:
        from vta_runtime.observer import OBSERVED

        streams = tuple(st for st in OBSERVED if st is not keys.AUDIO) + (keys.REPLY_AUDIO, keys.SCENE, keys.POSES)
    elif user in ACTORS:
        cls = actor_class(user)
        streams = tuple(cls.subscribes) + tuple(getattr(cls, "reads", ()))
    out = [f"vta/<robot>/{user}/**", keys.ESTOP.key_expr("<robot>"), keys.HEALTH.key_expr("<robot>")]
    for st in streams:
        if st.key_expr("<robot>") not in out:
            out.append(st.key_expr("<robot>"))
    return out


def acl_config(users: list[str], robot: str = "*", ros2: Any = None) -> dict[str, Any]:
    """The zenoh ``access_control`` section: deny by default; each user publishes on its own chunk, reads what
    it needs (reads_of), answers queries only on its own chunk; every user may publish a stop. With ``ros2``
    (the bridge's KeySpace), the ROS 2 domain's rules too (ros2_acl).

    Decided on the router: a denied publication reaches no subscriber, a denied subscription gets nothing
    (checked on the way in, for the declaration, and on the way out, for every sample delivered).
    """
    r = robot
    rules: list[dict[str, Any]] = [
        # who is alive: everyone may watch the liveliness tokens (the dead-man watches need them)
        {"id": "liveliness", "permission": "allow", "flows": ["ingress", "egress"],
         "messages": ["declare_liveliness_subscriber", "liveliness_query", "liveliness_token"],
         "key_exprs": [f"vta/{r}/*"]},
        # declarations travel to everyone: they carry no data
        {"id": "declarations", "permission": "allow", "flows": ["egress"],
         "messages": ["declare_subscriber", "declare_queryable", "query"], "key_exprs": ["vta/**"]},
        # a stop may come from anyone authenticated, on any actor's estop key (a stop is always safe)
        {"id": "estop", "permission": "allow", "flows": ["ingress"], "messages": list(DATA_MESSAGES),
         "key_exprs": [f"vta/{r}/*/estop"]},
    ]
    subjects: list[dict[str, Any]] = []
    policies: list[dict[str, Any]] = [{"id": "everyone", "rules": ["liveliness", "declarations", "estop"],
                                       "subjects": [f"user-{u}" for u in users]}]
    for u in users:
        own = [f"vta/{r}/{u}/**"]
        reads = [k.replace("<robot>", r) for k in reads_of(u)]
        rules += [
            {"id": f"own-{u}", "permission": "allow", "flows": ["ingress"],
             "messages": [*DATA_MESSAGES, "liveliness_token"],
             # `vta/r/u/**` also covers the liveliness token `vta/r/u`
             "key_exprs": [*own, *(f"vta/{r}/{k}" for k in DELEGATED.get(u, ()))]},
            # queryables and their replies only on its own chunk: nobody answers in another actor's name
            {"id": f"answer-{u}", "permission": "allow", "flows": ["ingress"],
             "messages": ["declare_queryable", "reply"], "key_exprs": own},
            {"id": f"read-{u}", "permission": "allow", "flows": ["ingress"],
             "messages": ["declare_subscriber", "query"], "key_exprs": reads},
            {"id": f"receive-{u}", "permission": "allow", "flows": ["egress"],
             "messages": [*DATA_MESSAGES, "reply"], "key_exprs": reads},
        ]
        subjects.append({"id": f"user-{u}", "usernames": [u]})
        policies.append({"id": f"own-{u}", "rules": [f"own-{u}", f"answer-{u}", f"read-{u}", f"receive-{u}"],
                         "subjects": [f"user-{u}"]})
    if ros2 is not None:
        more_rules, more_policies = ros2_acl(ros2)
        rules += more_rules
        policies += more_policies
    return {"enabled": True, "default_permission": "deny", "rules": rules, "subjects": subjects,
            "policies": policies}


def ros2_acl(ks: Any) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Rules and policies for the ROS 2 domain on the same router: the bridge (``ros2``) publishes its own
    topics and /cmd_vel, calls the Nav2 action's services, takes in the topics it subscribes to and
    declares only its own node's tokens; the ROS 2 robot's nodes (``ros2-robot``) do anything in the
    domain except publish the bridge's own topics or pose as its node; both see the ROS 2 graph. No
    other user has any rule here, so none may publish on /cmd_vel, send a Nav2 goal or read the domain.
    """
    pub, data, query = list(DATA_MESSAGES), ["declare_subscriber", "declare_queryable"], ["query", "reply"]
    rule = lambda rid, flows, messages, exprs, permission="allow": {  # noqa: E731
        "id": rid, "permission": permission, "flows": flows, "messages": messages, "key_exprs": exprs}
    rules = [
        # the ROS 2 graph (`ros2 node list`, the Nav2 server's tokens the bridge watches)
        rule("ros2-graph", ["ingress", "egress"], ["declare_liveliness_subscriber", "liveliness_query"], [ks.graph]),
        rule("ros2-graph-see", ["egress"], ["liveliness_token"], [ks.graph]),
        rule("ros2-declarations", ["egress"], data, [ks.domain]),
        rule("ros2-bridge-publish", ["ingress"], pub, ks.publishes),
        rule("ros2-bridge-token", ["ingress"], ["liveliness_token"], [ks.tokens]),
        rule("ros2-bridge-call", ["ingress"], ["query"], ks.calls),
        rule("ros2-bridge-answers", ["egress"], ["reply"], ks.calls),
        rule("ros2-bridge-subscribe", ["ingress"], ["declare_subscriber"], ks.subscribes),
        rule("ros2-bridge-receive", ["egress"], pub, ks.subscribes),
        rule("ros2-robot-domain", ["ingress", "egress"], [*pub, *data, *query], [ks.domain]),
        rule("ros2-robot-tokens", ["ingress"], ["liveliness_token"], [ks.graph]),
        # deny wins over allow in zenoh's ACL: the robot's nodes cannot speak as the bridge
        rule("ros2-robot-not-bridge", ["ingress"], pub, ks.own, "deny"),
        rule("ros2-robot-not-bridge-token", ["ingress"], ["liveliness_token"], [ks.tokens], "deny"),
    ]
    policies = [
        {"id": "ros2-both", "rules": ["ros2-graph", "ros2-graph-see", "ros2-declarations"],
         "subjects": [f"user-{ROS2_BRIDGE}", f"user-{ROS2_ROBOT}"]},
        {"id": "ros2-bridge", "subjects": [f"user-{ROS2_BRIDGE}"],
         "rules": [r["id"] for r in rules if r["id"].startswith("ros2-bridge-")]},
        {"id": "ros2-robot", "subjects": [f"user-{ROS2_ROBOT}"],
         "rules": [r["id"] for r in rules if r["id"].startswith("ros2-robot-")]},
    ]
    return rules, policies


def may_read(user: str, key: str) -> bool:
    """Whether the generated rules let ``user`` receive what is published on the concrete ``key``."""
    parts = key.split("/")
    if len(parts) != 4 or parts[0] != "vta":
        return False
    for expr in reads_of(user):
        e = expr.split("/")
        if e[-1] == "**" and parts[2:len(e) - 1] == e[2:-1]:
            return True
        if len(e) == 4 and all(x in ("*", "<robot>") or x == p for x, p in zip(e[2:], parts[2:])):
            return True
    return False


def may_publish(user: str, key: str) -> bool:
    """Whether the generated rules let ``user`` publish on the concrete ``key`` (for docs and checks)."""
    parts = key.split("/")
    if len(parts) < 3 or parts[0] != "vta":
        return False
    if len(parts) == 4 and parts[3] == "estop":
        return True
    return parts[2] == user or "/".join(parts[2:]) in DELEGATED.get(user, ())


# ---- certificates -------------------------------------------------------------------------------
def _write(path: Path, data: bytes | str, secret: bool = False) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode() if isinstance(data, str) else data
    # create secrets with 0600 from the start: never world-readable, not even for a moment
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600 if secret else 0o644)
    with os.fdopen(fd, "wb") as f:
        f.write(raw)
    if secret:
        os.chmod(path, 0o600)
    return path


def make_certificates(profile: SecureProfile) -> dict[str, bytes]:
    """A CA and a router certificate signed by it (ECDSA P-256), PEM: ca.pem, ca.key, router.pem, router.key."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    now = dt.datetime.now(dt.timezone.utc) - dt.timedelta(minutes=5)  # tolerate small clock skew
    until = now + dt.timedelta(days=profile.cert_days)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "vta-runtime local CA")])
    ca = (x509.CertificateBuilder().subject_name(ca_name).issuer_name(ca_name).public_key(ca_key.public_key())
          .serial_number(x509.random_serial_number()).not_valid_before(now).not_valid_after(until)
          .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
          .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                                       content_commitment=False, key_encipherment=False, data_encipherment=False,
                                       key_agreement=False, encipher_only=False, decipher_only=False), critical=True)
          .add_extension(x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key()), critical=False)
          .sign(ca_key, hashes.SHA256()))
    key = ec.generate_private_key(ec.SECP256R1())
    names: list[x509.GeneralName] = [x509.DNSName("localhost"), x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]
    if _is_ip(profile.host):
        ip = x509.IPAddress(ipaddress.ip_address(profile.host))
        if ip not in names:
            names.append(ip)
    elif profile.host != "localhost":
        names.append(x509.DNSName(profile.host))
    cert = (x509.CertificateBuilder()
            .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "vta-router")]))
            .issuer_name(ca_name).public_key(key.public_key()).serial_number(x509.random_serial_number())
            .not_valid_before(now).not_valid_after(until)
            .add_extension(x509.SubjectAlternativeName(names), critical=False)
            .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
            .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH]), critical=False)
            .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca_key.public_key()), critical=False)
            .sign(ca_key, hashes.SHA256()))

    def pem_key(k: Any) -> bytes:
        return k.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                               serialization.NoEncryption())

    return {"ca.pem": ca.public_bytes(serialization.Encoding.PEM), "ca.key": pem_key(ca_key),
            "router.pem": cert.public_bytes(serialization.Encoding.PEM), "router.key": pem_key(key)}


# ---- zenoh configs --------------------------------------------------------------------------------
def router_config(directory: Path, profile: SecureProfile) -> dict[str, Any]:
    """The router's zenoh config (absolute paths into ``directory``)."""
    d = directory.resolve()
    return {
        "mode": "router",
        "listen": {"endpoints": [profile.listen_endpoint]},
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "transport": {
            "link": {"tls": {"listen_certificate": str(d / "router.pem"),
                             "listen_private_key": str(d / "router.key"),
                             "root_ca_certificate": str(d / "ca.pem")}},
            # the router authenticates clients against the dictionary; its own user is unused by clients
            "auth": {"usrpwd": {"user": "router", "password": secrets.token_urlsafe(24),
                                "dictionary_file": str(d / "users.txt")}},
        },
        "access_control": acl_config(profile.users, profile.robot, profile.ros2_keys()),
    }


def client_config(directory: Path, profile: SecureProfile, user: str, password: str) -> dict[str, Any]:
    """One user's zenoh client config: its credentials, the CA to trust and the router's endpoint."""
    return {
        "mode": "client",
        "connect": {"endpoints": [profile.endpoint]},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {
            "link": {"tls": {"root_ca_certificate": str((directory / "ca.pem").resolve())}},
            "auth": {"usrpwd": {"user": user, "password": password}},
        },
    }


def init_deployment(directory: Path | str, actors: list[str] | None = None, host: str = "127.0.0.1",
                    port: int = 7448, robot: str = "*", force: bool = False, ros2_mapping: str = "") -> list[Path]:
    """Generate a CA, the router's certificate, credentials and the router/client configs into ``directory``.

    With ``ros2`` among ``actors``, also the ROS 2 robot's credential and the ROS 2 domain's rules for the
    bridge's mapping (``ros2_mapping``; "" = the default one).
    Returns the written paths. Refuses (SecurityError) to overwrite an existing deployment unless ``force``.
    """
    profile = SecureProfile(actors=[a.strip() for a in actors if a.strip()] if actors is not None
                            else list(ALL_ACTORS), host=host, port=port, robot=robot, ros2_mapping=ros2_mapping)
    profile.validate()
    profile.ros2_keys()  # a bad mapping fails before anything is written
    d = Path(directory)
    if (d / "router.json5").exists() and not force:
        raise SecurityError(f"{d} already holds a deployment (router.json5); remove it or use force=True")
    d.mkdir(parents=True, exist_ok=True)
    os.chmod(d, 0o700)
    written = []
    for name, data in make_certificates(profile).items():
        written.append(_write(d / name, data, secret=name.endswith(".key")))
    passwords = {u: secrets.token_urlsafe(24) for u in profile.users}
    written.append(_write(d / "users.txt", "".join(f"{u}:{p}\n" for u, p in passwords.items()), secret=True))
    written.append(_write(d / "router.json5", json.dumps(router_config(d, profile), indent=2) + "\n",
                          secret=True))
    for u, p in passwords.items():
        written.append(_write(d / "clients" / f"{u}.json5",
                              json.dumps(client_config(d, profile, u, p), indent=2) + "\n", secret=True))
    written.append(_write(d / HTTP_TOKEN, secrets.token_urlsafe(32) + "\n", secret=True))
    written.append(_write(d / "profile.json", json.dumps({"actors": profile.actors, "users": profile.users,
                                                          "endpoint": profile.endpoint, "robot": profile.robot},
                                                         indent=2) + "\n"))
    return written


# ---- using a generated deployment ---------------------------------------------------------------
@dataclass(frozen=True)
class Deployment:
    """A generated deployment directory, checked to be complete."""

    directory: Path

    @classmethod
    def load(cls, directory: Path | str) -> "Deployment":
        """Check that ``directory`` was made by `vta deploy init`; a clear SecurityError otherwise."""
        d = Path(directory)
        missing = [n for n in ("router.json5", "users.txt", "ca.pem", "router.pem", "router.key")
                   if not (d / n).is_file()]
        if missing:
            raise SecurityError(f"secure deployment {d} is missing {', '.join(missing)}: "
                                f"run `vta deploy init {d}` first")
        return cls(d)

    @property
    def router_config(self) -> Path:
        return self.directory / "router.json5"

    @property
    def http_token(self) -> Path:
        """The HTTP gateway's bearer token file (older deployments have none: SecurityError)."""
        p = self.directory / HTTP_TOKEN
        if not p.is_file():
            raise SecurityError(f"{self.directory} has no {HTTP_TOKEN}: regenerate it with `vta deploy init`")
        return p

    @property
    def endpoint(self) -> str:
        """The router's endpoint, as `vta deploy init` wrote it."""
        try:
            return json.loads((self.directory / "profile.json").read_text())["endpoint"]
        except (OSError, ValueError, KeyError):
            raise SecurityError(f"{self.directory}/profile.json is missing or broken: run `vta deploy init`") from None

    def client_config(self, user: str) -> Path:
        """The zenoh client config of one user; SecurityError if it has none."""
        p = self.directory / "clients" / f"{user}.json5"
        if not p.is_file():
            raise SecurityError(f"no credentials for {user!r} in {self.directory}: run "
                                f"`vta deploy init {self.directory} --actors ...` with it included")
        return p
