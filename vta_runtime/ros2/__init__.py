"""Speaking ROS 2 over rmw_zenoh without a ROS installation.

keys (data keys, liveliness tokens, QoS text), typehash (RIHS01), interfaces (definitions and CDR,
on rosbags), attachment (sequence number, timestamp, GID), node (a node and its endpoints on a
zenoh session), action (an action client: NavigateToPose), mapping (the TOML mapping file).
Imports nothing of the runtime.
"""
from .action import ActionClient, Outcome, pose_stamped, yaw_deg
from .attachment import Attachment, AttachmentError
from .interfaces import CdrError, InterfaceError, Interfaces
from .keys import EntityKind, Qos, RosNameError, data_key, dds_type_name, entity_token, node_token, parse_token
from .mapping import Mapping, MappingError, load_mapping
from .node import Node

__all__ = ["ActionClient", "Outcome", "pose_stamped", "yaw_deg", "Attachment", "AttachmentError", "CdrError",
           "InterfaceError", "Interfaces", "EntityKind", "Qos", "RosNameError", "data_key", "dds_type_name",
           "entity_token", "node_token", "parse_token", "Mapping", "MappingError", "load_mapping", "Node"]
