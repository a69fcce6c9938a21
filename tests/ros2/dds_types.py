"""ROS 2 message types declared the way a DDS program declares them (Cyclone DDS's Python IDL layer),
independently of the bridge's definitions: the tests decode what the bridge writes with these.

No `from __future__ import annotations` here: cyclonedds-idl reads the annotations as types.
"""
from dataclasses import dataclass

import cyclonedds_idl as idl
import cyclonedds_idl.types as t


@dataclass
class String(idl.IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@dataclass
class Bool(idl.IdlStruct, typename="std_msgs::msg::dds_::Bool_"):
    data: bool


@dataclass
class Vector3(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: t.float64
    y: t.float64
    z: t.float64


@dataclass
class Twist(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
class Time(idl.IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: t.int32
    nanosec: t.uint32


@dataclass
class Header(idl.IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Quaternion(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: t.float64
    y: t.float64
    z: t.float64
    w: t.float64


@dataclass
class Pose(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Vector3  # Point has the same layout
    orientation: Quaternion


@dataclass
class PoseStamped(idl.IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
class Goal(idl.IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_Goal_"):
    pose: PoseStamped
    behavior_tree: str


@dataclass
class SendGoalRequest(idl.IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_SendGoal_Request_"):
    goal_id: t.array[t.uint8, 16]
    goal: Goal
