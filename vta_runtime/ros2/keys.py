"""rmw_zenoh's key expressions: data keys, liveliness tokens and the QoS text in them.

From rmw_zenoh's design document (ROS 2 Jazzy, rmw_zenoh_cpp) and as zenoh-ros2-sdk and ros-z build
them (the tests compare with zenoh-ros2-sdk's own builders):

* data: ``<domain_id>/<fully qualified name without its leading '/'>/<DDS type name>/<RIHS01 hash>``,
  e.g. ``0/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45bf16...``; a service's requests go
  to the same form of key (a zenoh queryable), its type name being the service's
  (``..._SendGoal_``, never ``..._SendGoal_Request_``).
* liveliness, one token per node and per endpoint, held while it lives (``ros2 node list`` and
  ``ros2 topic list`` read them)::

    @ros2_lv/<domain>/<zid>/<node id>/<node id>/NN/<enclave>/<namespace>/<node name>
    @ros2_lv/<domain>/<zid>/<node id>/<entity id>/<MP|MS|SS|SC>/<enclave>/<namespace>/<node name>/
        <name>/<DDS type name>/<RIHS01 hash>/<qos>

  names mangled with '/' -> '%' (an empty name or '/' is '%').
"""
from __future__ import annotations

import enum
import re
from dataclasses import dataclass

ADMIN_SPACE = "@ros2_lv"


class EntityKind(str, enum.Enum):
    """The entity kinds of a liveliness token."""

    NODE = "NN"
    PUBLISHER = "MP"
    SUBSCRIPTION = "MS"
    SERVICE = "SS"
    CLIENT = "SC"


class RosNameError(ValueError):
    """A topic, service or node name that ROS 2 would refuse."""


_TOKEN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_TYPE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*/(msg|srv|action)/[A-Z][A-Za-z0-9_]*$")


def validate_name(name: str, what: str = "name") -> str:
    """A fully qualified ROS 2 name ('/a/b'), or RosNameError saying why not."""
    if not name.startswith("/"):
        raise RosNameError(f"{what} {name!r} is not fully qualified (it must start with '/')")
    if name == "/":
        return name
    if name.endswith("/"):
        raise RosNameError(f"{what} {name!r} ends with '/'")
    for tok in name[1:].split("/"):
        if not _TOKEN.match(tok) or "__" in tok:
            raise RosNameError(f"{what} {name!r}: bad token {tok!r} (letters, digits and single '_', "
                             "not starting with a digit)")
    return name


def resolve(name: str, namespace: str = "/", node: str = "") -> str:
    """The fully qualified form of a name: relative names go under the namespace, '~' under the node."""
    ns = namespace.rstrip("/")
    if name.startswith("~"):
        name = f"{ns}/{node}{name[1:]}"
    elif not name.startswith("/"):
        name = f"{ns}/{name}"
    return validate_name(name)


def dds_type_name(ros_type: str) -> str:
    """'geometry_msgs/msg/Twist' -> 'geometry_msgs::msg::dds_::Twist_' (the name in keys and tokens)."""
    if not _TYPE.match(ros_type):
        raise RosNameError(f"type {ros_type!r} is not <package>/<msg|srv|action>/<Name>")
    pkg, kind, name = ros_type.split("/")
    return f"{pkg}::{kind}::dds_::{name}_"


def data_key(domain_id: int, name: str, ros_type: str, type_hash: str) -> str:
    """The zenoh key of a topic or service."""
    return f"{domain_id}/{validate_name(name).lstrip('/')}/{dds_type_name(ros_type)}/{type_hash}"


def mangle(name: str) -> str:
    """A name as one key chunk of a liveliness token."""
    return "%" if name in ("", "/") else name.replace("/", "%")


def demangle(chunk: str) -> str:
    return "/" if chunk == "%" else chunk.replace("%", "/")


class Reliability(enum.IntEnum):
    RELIABLE = 1
    BEST_EFFORT = 2


class Durability(enum.IntEnum):
    TRANSIENT_LOCAL = 1
    VOLATILE = 2


class History(enum.IntEnum):
    KEEP_LAST = 1
    KEEP_ALL = 2


@dataclass(frozen=True)
class Qos:
    """A QoS profile (deadline, lifespan and liveliness left at ROS 2's defaults).

    Defaults are rmw_qos_profile_default: reliable, volatile, keep last 10."""

    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE
    history: History = History.KEEP_LAST
    depth: int = 10

    def token(self) -> str:
        """rmw_zenoh's QoS chunk: ``<rel>:<dur>:<hist>,<depth>:<deadline>:<lifespan>:<liveliness>``;
        a value equal to the default is left empty, the depth is always written."""
        default = Qos()
        rel = "" if self.reliability == default.reliability else str(int(self.reliability))
        dur = "" if self.durability == default.durability else str(int(self.durability))
        hist = "" if self.history == default.history else str(int(self.history))
        depth = str(self.depth) if self.history == History.KEEP_LAST else ""
        return f"{rel}:{dur}:{hist},{depth}:,:,:,,"


@dataclass(frozen=True)
class NodeId:
    """Where a node lives: domain, zenoh session id, node id, enclave, namespace, name."""

    domain_id: int
    zid: str
    node_id: int
    namespace: str
    name: str
    enclave: str = "/"

    def prefix(self, entity_id: int, kind: EntityKind) -> str:
        return (f"{ADMIN_SPACE}/{self.domain_id}/{self.zid}/{self.node_id}/{entity_id}/{kind.value}/"
                f"{mangle(self.enclave)}/{mangle(self.namespace)}/{mangle(self.name)}")


def node_token(node: NodeId) -> str:
    """The liveliness token of a node (``ros2 node list``)."""
    return node.prefix(node.node_id, EntityKind.NODE)


def entity_token(node: NodeId, entity_id: int, kind: EntityKind, name: str, ros_type: str, type_hash: str,
                 qos: Qos = Qos()) -> str:
    """The liveliness token of a publisher, subscription, service server or client."""
    return (f"{node.prefix(entity_id, kind)}/{mangle(validate_name(name))}/{dds_type_name(ros_type)}/"
            f"{type_hash}/{qos.token()}")


@dataclass(frozen=True)
class Token:
    """A parsed liveliness token (a node has empty name/type/hash/qos)."""

    domain_id: int
    zid: str
    node_id: int
    entity_id: int
    kind: EntityKind
    enclave: str
    namespace: str
    node_name: str
    name: str = ""
    dds_type: str = ""
    type_hash: str = ""
    qos: str = ""


def parse_token(key: str) -> Token | None:
    """A liveliness token of the ROS 2 graph, or None for anything else."""
    parts = key.split("/")
    if len(parts) < 9 or parts[0] != ADMIN_SPACE:
        return None
    try:
        kind = EntityKind(parts[5])
        head = dict(domain_id=int(parts[1]), zid=parts[2], node_id=int(parts[3]), entity_id=int(parts[4]),
                    kind=kind, enclave=demangle(parts[6]), namespace=demangle(parts[7]), node_name=parts[8])
    except ValueError:
        return None
    if kind is EntityKind.NODE:
        return Token(**head) if len(parts) == 9 else None
    if len(parts) != 13:
        return None
    return Token(**head, name=demangle(parts[9]), dds_type=parts[10], type_hash=parts[11], qos=parts[12])
