"""The bridge's wire format against independent references, without ROS installed.

Type hashes: against ROS 2 Jazzy's own build outputs (tests/data/ros2, with provenance).
Keys, liveliness tokens, attachments: against zenoh-ros2-sdk's builders (another implementation
of rmw_zenoh's design). CDR: decoded by Cyclone DDS's own Python CDR layer (cyclonedds-idl), from
types declared here, not from the bridge's definitions.
"""

import json
import time
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from tests.ros2.dds_types import Bool, SendGoalRequest, String, Twist, Vector3
from vta_runtime.ros2 import (Attachment, AttachmentError, CdrError, EntityKind, Interfaces, Qos, data_key,
                              dds_type_name, entity_token, node_token, parse_token)
from vta_runtime.ros2.keys import NodeId

DATA = Path(__file__).resolve().parents[1] / "data" / "ros2"
REFERENCE = json.loads((DATA / "type_hashes.json").read_text())


@pytest.fixture(scope="module")
def interfaces() -> Interfaces:
    return Interfaces([DATA / "interfaces"])  # + test_msgs/action/Fibonacci, whose hashes are published


def test_type_hashes_equal_ros2_jazzy_build_outputs(interfaces):
    published = REFERENCE["published"]["hashes"]
    assert published["std_msgs/msg/String"] == \
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"  # as in rmw_zenoh's design doc
    wrong = {n: interfaces.type_hash(n) for n, h in published.items() if interfaces.type_hash(n) != h}
    assert not wrong, f"hashes differ from ROS 2's own: {wrong}"
    # services and actions are composite types (request/response/event; goal/result/feedback/...):
    for composite in ("action_msgs/srv/CancelGoal", "test_msgs/action/Fibonacci",
                      "test_msgs/action/Fibonacci_SendGoal", "test_msgs/action/Fibonacci_GetResult",
                      "test_msgs/action/Fibonacci_FeedbackMessage", "service_msgs/msg/ServiceEventInfo"):
        assert composite in published


def test_navigate_to_pose_hashes_equal_rosidl_generator(interfaces):
    generated = REFERENCE["nav2_generated"]["hashes"]
    assert len(generated) >= 10
    assert {n: interfaces.type_hash(n) for n in generated} == generated


def test_keys_and_tokens_equal_zenoh_ros2_sdk(interfaces):
    from zenoh_ros2_sdk.entity import EndpointEntity, EntityKind as SdkKind, NodeEntity
    from zenoh_ros2_sdk.keyexpr import endpoint_liveliness_keyexpr, node_liveliness_keyexpr, topic_keyexpr
    from zenoh_ros2_sdk.qos import QosProfile
    from zenoh_ros2_sdk.utils import ros2_to_dds_type

    twist = interfaces.type_hash("geometry_msgs/msg/Twist")
    key = data_key(0, "/cmd_vel", "geometry_msgs/msg/Twist", twist)
    assert key == "0/cmd_vel/geometry_msgs::msg::dds_::Twist_/" \
                  "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
    assert key == topic_keyexpr(0, "/cmd_vel", ros2_to_dds_type("geometry_msgs/msg/Twist"), twist)
    srv = "nav2_msgs/action/NavigateToPose_SendGoal"
    assert dds_type_name(srv) == "nav2_msgs::action::dds_::NavigateToPose_SendGoal_"
    assert data_key(7, "/robot1/navigate_to_pose/_action/send_goal", srv, "RIHS01_x") == \
        "7/robot1/navigate_to_pose/_action/send_goal/nav2_msgs::action::dds_::NavigateToPose_SendGoal_/RIHS01_x"

    node = NodeId(domain_id=3, zid="aac3178e146ba6f1fc6e6a4085e77f21", node_id=4, namespace="/robot1", name="vta_bridge")
    sdk_node = NodeEntity(domain_id=3, session_id=node.zid, node_id=4, node_name="vta_bridge", namespace="/robot1")
    assert node_token(node) == node_liveliness_keyexpr(sdk_node) == \
        "@ros2_lv/3/aac3178e146ba6f1fc6e6a4085e77f21/4/4/NN/%/%robot1/vta_bridge"
    for kind, sdk_kind, qos, sdk_qos in [(EntityKind.PUBLISHER, SdkKind.PUBLISHER, Qos(), QosProfile()),
                                         (EntityKind.SUBSCRIPTION, SdkKind.SUBSCRIPTION, Qos(depth=1), QosProfile(history_depth=1)),
                                         (EntityKind.CLIENT, SdkKind.CLIENT, Qos(), QosProfile())]:
        mine = entity_token(node, 9, kind, "/robot1/cmd_vel", "geometry_msgs/msg/Twist", twist, qos)
        sdk = endpoint_liveliness_keyexpr(EndpointEntity(node=sdk_node, entity_id=9, kind=sdk_kind, name="/robot1/cmd_vel",
                                                         dds_type_name=ros2_to_dds_type("geometry_msgs/msg/Twist"),
                                                         type_hash=twist, qos=sdk_qos.encode()))
        assert mine == sdk
        parsed = parse_token(mine)
        assert (parsed.kind, parsed.name, parsed.node_name, parsed.namespace, parsed.type_hash) == \
            (kind, "/robot1/cmd_vel", "vta_bridge", "/robot1", twist)
    assert entity_token(node, 9, EntityKind.PUBLISHER, "/a", "std_msgs/msg/String", "H").endswith("/H/::,10:,:,:,,")


def test_attachment_reads_back_with_zenoh_ros2_sdk():
    from zenoh_ros2_sdk.attachment import Attachment as SdkAttachment

    gid = bytes(range(16))
    raw = Attachment.now(42, gid).encode()
    theirs = SdkAttachment.from_bytes(raw)
    assert (theirs.sequence_id, theirs.gid) == (42, gid)
    assert abs(theirs.timestamp_ns - time.time_ns()) < 5e9
    assert Attachment.decode(SdkAttachment(7, 123, gid).to_bytes()) == Attachment(7, 123, gid)
    for bad in (b"", b"\x00" * 16, raw[:-1], raw + b"\x00", raw[:16] + b"\xff\xff\xff\xff\xff\xff"):
        with pytest.raises(AttachmentError):
            Attachment.decode(bad)


# ---- CDR, read back by Cyclone DDS's CDR layer from types declared in tests/ros2/dds_types.py ----
def test_cdr_reads_back_with_cyclone_dds(interfaces):
    assert String.deserialize(interfaces.encode("std_msgs/msg/String", {"data": "go to the kitchen – ✓"})) == \
        String("go to the kitchen – ✓")
    assert Bool.deserialize(interfaces.encode("std_msgs/msg/Bool", {"data": True})) == Bool(True)
    tw = Twist.deserialize(interfaces.encode("geometry_msgs/msg/Twist", {"linear": {"x": 0.2}, "angular": {"z": -0.5}}))
    assert tw == Twist(Vector3(0.2, 0.0, 0.0), Vector3(0.0, 0.0, -0.5))
    from vta_runtime.ros2 import pose_stamped

    gid = bytes(range(16))
    req = SendGoalRequest.deserialize(interfaces.encode("nav2_msgs/action/NavigateToPose_SendGoal_Request", {
        "goal_id": {"uuid": list(gid)}, "goal": {"pose": pose_stamped(2.0, 5.4, 90.0, "map")}}))
    assert bytes(req.goal_id) == gid
    p = req.goal.pose
    assert (p.header.frame_id, p.pose.position.x, p.pose.position.y) == ("map", 2.0, 5.4)
    assert p.pose.orientation.z == pytest.approx(2 ** -0.5) and p.pose.orientation.w == pytest.approx(2 ** -0.5)
    # and the other way: what a DDS/rmw node writes, the bridge reads
    assert interfaces.decode("std_msgs/msg/String", String("stop").serialize()).data == "stop"


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=64))
def test_malformed_cdr_is_a_clear_error(payload):
    iface = _SHARED
    for name in ("std_msgs/msg/String", "nav_msgs/msg/Odometry", "action_msgs/msg/GoalStatusArray",
                 "nav2_msgs/action/NavigateToPose_FeedbackMessage"):
        try:
            iface.decode(name, payload)
        except CdrError as exc:
            assert name in str(exc)


_SHARED = Interfaces()


def test_mapping_file_is_the_defaults_and_bad_mappings_are_refused(tmp_path):
    from vta_runtime.ros2 import Mapping, MappingError, load_mapping

    assert load_mapping(Path(__file__).resolve().parents[2] / "deploy" / "ros2_mapping.toml") == Mapping()
    for text, why in [('[topics]\ncmd_vel = "/cmd vel"', "bad token"), ('[topics]\ncmd_vell = "/x"', "cmd_vell"),
                      ('domain_id = 999', "0..232"), ('[actions]\npick = "gripper"', "must be one of"),
                      ('[velocity]\nlinear_mps = 5.0', "max_"), ('domain_id = "zero"', "int")]:
        p = tmp_path / "m.toml"
        p.write_text(text)
        with pytest.raises(MappingError, match=why):
            load_mapping(p)
