"""The mapping file: which ROS 2 names, frames and interfaces the bridge uses (TOML).

Every field has a default that fits a stock Nav2 robot on ROS 2 Jazzy with rmw_zenoh (domain 0,
``/navigate_to_pose``, ``/cmd_vel``, ``/odom``, ``/amcl_pose``, frame ``map``), so an empty file, or
none, works; ``deploy/ros2_mapping.toml`` writes every default out with its meaning.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import msgspec

from .keys import ADMIN_SPACE, RosNameError, mangle, resolve

#: what one of the runtime's actions can become on the ROS 2 side
INTERFACES = ("nav2", "cmd_vel", "robot_says")


class MappingError(ValueError):
    """A mapping file that cannot be used, with the reason."""


class Topics(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """Topic names ('' switches one off). Out: transcript, intent, robot_says, cmd_vel, estop.
    In: command (typed commands), odom (pose and velocity), pose (a map-frame pose, e.g. AMCL's)."""

    transcript: str = "/vta/transcript"
    intent: str = "/vta/intent"
    robot_says: str = "/vta/robot_says"
    cmd_vel: str = "/cmd_vel"
    estop: str = "/vta/estop"
    command: str = "/vta/command"
    odom: str = "/odom"
    pose: str = "/amcl_pose"


class Frames(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """The frame the places' poses (and so the Nav2 goals) are in."""

    map: str = "map"


class Nav2(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """The NavigateToPose action.

    action: its name; type: its type; behavior_tree: '' = the server's default tree.
    answer_timeout_s: how long the server may take to accept or refuse a goal or a cancel.
    result_timeout_s: the longest navigation waited for before the goal is cancelled and failed.
    """

    action: str = "/navigate_to_pose"
    type: str = "nav2_msgs/action/NavigateToPose"
    behavior_tree: str = ""
    answer_timeout_s: float = 5.0
    result_timeout_s: float = 600.0


class Velocity(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """Moves and turns as velocity commands on cmd_vel: speeds, command rate, and the limits
    no command exceeds."""

    linear_mps: float = 0.2
    angular_dps: float = 30.0
    rate_hz: float = 10.0
    max_linear_mps: float = 0.5
    max_angular_dps: float = 90.0


class PlacePose(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """A named place as a pose in the map frame (metres, degrees)."""

    x: float
    y: float
    yaw_deg: float = 0.0


class KeySpace(msgspec.Struct, frozen=True):
    """The zenoh key expressions the bridge uses on the ROS 2 side with one mapping (for access control).

    publishes: data keys of its publishers; own: those only the bridge publishes (cmd_vel is not one:
    a Nav2 robot's controller publishes it too); subscribes: the topics it takes in; calls: the action
    services it queries (send_goal, get_result, cancel_goal); tokens: its liveliness tokens (node and
    endpoints); graph: every token of the domain; domain: every data key of the domain.
    """

    publishes: list[str]
    own: list[str]
    subscribes: list[str]
    calls: list[str]
    tokens: str
    graph: str
    domain: str


class Mapping(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """Everything the bridge needs to know about the ROS 2 side.

    domain_id: ROS_DOMAIN_ID of the robot (0).
    connect: zenoh endpoints of the ROS 2 side's router (rmw_zenohd's default: tcp/127.0.0.1:7447).
    node_name / namespace: how the bridge appears in ``ros2 node list``.
    interface_dirs: extra folders of .msg/.srv/.action files (``<pkg>/<kind>/<Name>.<kind>``).
    actions: which of the runtime's actions become which ROS 2 interface: "nav2" (NavigateToPose
        to a place), "cmd_vel" (a timed velocity command: move, turn), "robot_says" (say).
        Actions not named here are refused by the ROS 2 body with a reason.
    places: the places the robot can be sent to, as poses in `frames.map`; none given: the demo
        home's places (vta_runtime.sim.layout).
    home: the place ``return_home`` goes to.
    estop_period_s: /vta/estop is republished this often (latched-like: late subscribers learn it).
    odom_timeout_s: no odometry this long while moving = the body is lost: stop, cancel, fail.
    cancel_on_start: cancel every NavigateToPose goal when the bridge starts (a bridge restarted
        after a crash must not leave its old goal driving the robot).
    """

    domain_id: int = 0
    connect: list[str] = msgspec.field(default_factory=lambda: ["tcp/127.0.0.1:7447"])
    node_name: str = "vta_bridge"
    namespace: str = "/"
    interface_dirs: list[str] = []
    topics: Topics = msgspec.field(default_factory=Topics)
    frames: Frames = msgspec.field(default_factory=Frames)
    nav2: Nav2 = msgspec.field(default_factory=Nav2)
    velocity: Velocity = msgspec.field(default_factory=Velocity)
    actions: dict[str, str] = msgspec.field(default_factory=lambda: {
        "navigate": "nav2", "return_home": "nav2", "move": "cmd_vel", "turn": "cmd_vel", "say": "robot_says"})
    places: dict[str, PlacePose] = {}
    home: str = "charging station"
    estop_period_s: float = 1.0
    odom_timeout_s: float = 2.0
    cancel_on_start: bool = True

    def validate(self, origin: str = "mapping") -> "Mapping":
        if not 0 <= self.domain_id <= 232:
            raise MappingError(f"{origin}: domain_id {self.domain_id} is outside 0..232")
        try:
            resolve(self.namespace)
            for field in msgspec.structs.fields(self.topics):
                name = getattr(self.topics, field.name)
                if name:
                    resolve(name, self.namespace, self.node_name)
            resolve(self.nav2.action, self.namespace, self.node_name)
            resolve(f"/{self.node_name}")
        except RosNameError as exc:
            raise MappingError(f"{origin}: {exc}") from None
        for action, iface in self.actions.items():
            if iface not in INTERFACES:
                raise MappingError(f"{origin}: [actions] {action} = {iface!r}: must be one of {', '.join(INTERFACES)}")
        v = self.velocity
        for name in ("linear_mps", "angular_dps", "rate_hz", "max_linear_mps", "max_angular_dps"):
            val = getattr(v, name)
            if not (0 < val < 1e6):
                raise MappingError(f"{origin}: [velocity] {name} = {val} must be > 0")
        if v.linear_mps > v.max_linear_mps or v.angular_dps > v.max_angular_dps:
            raise MappingError(f"{origin}: [velocity] speeds exceed their max_* limits")
        for name in ("estop_period_s", "odom_timeout_s"):
            if not 0 < getattr(self, name) < 3600:
                raise MappingError(f"{origin}: {name} must be > 0 s")
        if not 0 < self.nav2.answer_timeout_s <= self.nav2.result_timeout_s:
            raise MappingError(f"{origin}: [nav2] needs 0 < answer_timeout_s <= result_timeout_s")
        return self

    def key_space(self) -> KeySpace:
        """The bridge's keys with this mapping (any type and hash: a robot's own nav2_msgs may differ)."""
        d, ns, node, t = self.domain_id, self.namespace, self.node_name, self.topics

        def keys(*names: str) -> list[str]:
            return [f"{d}/{resolve(n, ns, node).lstrip('/')}/*/*" for n in names if n]

        action = resolve(self.nav2.action, ns, node)
        own = keys(t.transcript, t.intent, t.robot_says, t.estop)
        return KeySpace(publishes=[*own, *keys(t.cmd_vel)], own=own,
                        subscribes=keys(t.command, t.odom, t.pose, f"{action}/_action/feedback"),
                        calls=keys(*(f"{action}/_action/{s}" for s in ("send_goal", "get_result", "cancel_goal"))),
                        # @ros2_lv/<domain>/<zid>/<node id>/<entity id>/<kind>/<enclave>/<namespace>/<node>/...
                        tokens=f"{ADMIN_SPACE}/{d}/*/*/*/*/*/{mangle(resolve(ns) if ns != '/' else '/')}/"
                               f"{mangle(node)}/**",
                        graph=f"{ADMIN_SPACE}/{d}/**", domain=f"{d}/**")


def load_mapping(path: str | Path | None = None) -> Mapping:
    """The mapping in a TOML file (None or '': every default), checked; MappingError if unusable."""
    if not path:
        return Mapping().validate("default mapping")
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f)
    except FileNotFoundError:
        raise MappingError(f"{path}: no such mapping file") from None
    except tomllib.TOMLDecodeError as exc:
        raise MappingError(f"{path}: {exc}") from None
    try:
        mapping = msgspec.convert(table, type=Mapping, strict=False)
    except msgspec.ValidationError as exc:
        raise MappingError(f"{path}: {exc}") from None
    return mapping.validate(str(path))
