"""A ROS 2 node on a zenoh session, as rmw_zenoh makes one: tokens, publishers, subscriptions, clients.

Everything a ROS 2 machine running ``RMW_IMPLEMENTATION=rmw_zenoh_cpp`` needs to see this process
as a node: a liveliness token for the node and one per endpoint (``ros2 node list``,
``ros2 topic list``, ``ros2 action list``), CDR payloads on the rmw_zenoh data keys, and the
attachment (sequence number, timestamp, GID) on every publication and request.

Callbacks run on zenoh's threads: they must hand over and return (the actor does
``call_soon_threadsafe``); nothing here touches asyncio.
"""
from __future__ import annotations

import itertools
import threading
from collections.abc import Callable
from typing import Any

import zenoh

from .attachment import Attachment, new_gid
from .interfaces import Interfaces
from .keys import EntityKind, NodeId, Qos, Reliability, data_key, entity_token, node_token, resolve

#: node and entity ids are unique per zenoh session in rmw_zenoh; one counter per process does that
_IDS = itertools.count(1)
_IDS_LOCK = threading.Lock()


def _next_id() -> int:
    with _IDS_LOCK:
        return next(_IDS)


def _undeclare(*objs: Any) -> None:
    for o in objs:
        try:
            o.undeclare()
        except Exception:  # session already closed
            pass


class Node:
    """One ROS 2 node: ``Node(session, interfaces, "vta_bridge", domain_id=0)``."""

    def __init__(self, session: zenoh.Session, interfaces: Interfaces, name: str, *, namespace: str = "/",
                 domain_id: int = 0, enclave: str = "/") -> None:
        self.session = session
        self.interfaces = interfaces
        self.namespace = resolve(namespace) if namespace != "/" else "/"
        self.id = NodeId(domain_id, str(session.info.zid()), _next_id(), self.namespace, name, enclave)
        self._token = session.liveliness().declare_token(node_token(self.id))
        self._endpoints: list[Any] = []

    @property
    def domain_id(self) -> int:
        return self.id.domain_id

    def resolve(self, name: str) -> str:
        return resolve(name, self.namespace, self.id.name)

    def _declare(self, kind: EntityKind, name: str, ros_type: str, type_hash: str, qos: Qos) -> tuple[str, Any]:
        key = data_key(self.domain_id, name, ros_type, type_hash)
        token = self.session.liveliness().declare_token(
            entity_token(self.id, _next_id(), kind, name, ros_type, type_hash, qos))
        return key, token

    def publisher(self, topic: str, ros_type: str, qos: Qos = Qos(), *, express: bool = False) -> "Publisher":
        pub = Publisher(self, self.resolve(topic), ros_type, qos, express)
        self._endpoints.append(pub)
        return pub

    def subscription(self, topic: str, ros_type: str, on_sample: Callable[[bytes, bytes | None], None],
                     qos: Qos = Qos()) -> "Subscription":
        sub = Subscription(self, self.resolve(topic), ros_type, on_sample, qos)
        self._endpoints.append(sub)
        return sub

    def client(self, service: str, srv_type: str, qos: Qos = Qos(), *, type_hash: str = "") -> "Client":
        cli = Client(self, self.resolve(service), srv_type, qos, type_hash)
        self._endpoints.append(cli)
        return cli

    def close(self) -> None:
        """Undeclare every endpoint and the node (its tokens vanish from the ROS 2 graph)."""
        for e in self._endpoints:
            e.close()
        self._endpoints.clear()
        _undeclare(self._token)


class Publisher:
    """A topic publisher; `publish(value)` encodes a dict or message as CDR with its attachment."""

    def __init__(self, node: Node, topic: str, ros_type: str, qos: Qos, express: bool) -> None:
        self.node, self.topic, self.ros_type = node, topic, ros_type
        self.type_hash = node.interfaces.type_hash(ros_type)
        self.key, self._token = node._declare(EntityKind.PUBLISHER, topic, ros_type, self.type_hash, qos)
        self.gid = new_gid()
        self.sequence_number = 0
        cc = zenoh.CongestionControl.BLOCK if qos.reliability == Reliability.RELIABLE else zenoh.CongestionControl.DROP
        self._pub = node.session.declare_publisher(self.key, congestion_control=cc, express=express,
                                                   priority=zenoh.Priority.INTERACTIVE_HIGH if express else None)

    def publish(self, value: Any = None) -> bytes:
        """Publish one message; returns the CDR payload sent."""
        payload = self.node.interfaces.encode(self.ros_type, value)
        self.sequence_number += 1
        self._pub.put(payload, attachment=Attachment.now(self.sequence_number, self.gid).encode())
        return payload

    def close(self) -> None:
        _undeclare(self._pub, self._token)


class Subscription:
    """A topic subscription; `on_sample(payload, attachment)` is called on zenoh's thread."""

    def __init__(self, node: Node, topic: str, ros_type: str, on_sample: Callable[[bytes, bytes | None], None],
                 qos: Qos) -> None:
        self.topic, self.ros_type = topic, ros_type
        self.type_hash = node.interfaces.type_hash(ros_type)
        self.key, self._token = node._declare(EntityKind.SUBSCRIPTION, topic, ros_type, self.type_hash, qos)

        def cb(sample: zenoh.Sample) -> None:
            att = sample.attachment
            on_sample(sample.payload.to_bytes(), att.to_bytes() if att is not None else None)

        self._sub = node.session.declare_subscriber(self.key, cb)

    def close(self) -> None:
        _undeclare(self._sub, self._token)


class Client:
    """A service client: `call(request, on_reply, timeout_s)`; `on_reply(payload, error)` once per call."""

    def __init__(self, node: Node, service: str, srv_type: str, qos: Qos, type_hash: str = "") -> None:
        self.node, self.service, self.srv_type = node, service, srv_type
        self.type_hash = type_hash or node.interfaces.type_hash(srv_type)
        self.key, self._token = node._declare(EntityKind.CLIENT, service, srv_type, self.type_hash, qos)
        self.gid = new_gid()
        self.sequence_number = 0
        self._lock = threading.Lock()

    def call(self, request: Any, on_reply: Callable[[bytes | None, str], None], timeout_s: float) -> int:
        """Send one request; `on_reply(response CDR, "")` or `(None, reason)` comes exactly once."""
        payload = self.node.interfaces.encode(f"{self.srv_type}_Request", request)
        with self._lock:
            self.sequence_number += 1
            seq = self.sequence_number
        done = threading.Event()

        def reply(r: zenoh.Reply) -> None:
            if done.is_set():
                return
            if r.ok is not None:
                att = r.ok.attachment
                try:
                    if att is not None and Attachment.decode(att.to_bytes()).sequence_number != seq:
                        return  # someone else's reply
                except ValueError:
                    pass
                done.set()
                on_reply(r.ok.payload.to_bytes(), "")
            else:
                done.set()
                on_reply(None, f"error reply: {r.err.payload.to_bytes()[:200]!r}")

        def dropped() -> None:
            if not done.is_set():
                done.set()
                on_reply(None, f"no reply from {self.service} within {timeout_s:g} s")

        self.node.session.get(self.key, zenoh.handlers.Callback(reply, dropped), payload=payload,
                              attachment=Attachment.now(seq, self.gid).encode(),
                              target=zenoh.QueryTarget.ALL_COMPLETE, consolidation=zenoh.ConsolidationMode.NONE,
                              timeout=timeout_s)
        return seq

    def close(self) -> None:
        _undeclare(self._token)
