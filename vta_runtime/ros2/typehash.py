"""RIHS01 type hashes (REP-2011), as rosidl_generator_type_description computes them.

A type hash is the SHA-256 of a type's description (its fields, and those of every type it
refers to) written as JSON in one fixed form. rmw_zenoh puts it in every key, so a key made with
a wrong hash reaches no ROS 2 node at all.

Why not rosbags' own ``Typestore.hash_rihs01``: it types a ``char`` field as FIELD_TYPE_CHAR, but
rosidl_adapter turns a .msg ``char`` into IDL ``uint8`` before hashing, so rosbags gets
``service_msgs/msg/ServiceEventInfo`` wrong, and with it every service and action type (their
``_Event`` types hold it). It also describes messages only; services and actions are composite
types (``request_message``/``response_message``/``event_message``; ``goal``/``result``/... ) that
rosidl builds implicitly. This module follows rosidl's rules and is checked in
``tests/ros2/test_typehash.py`` against the hashes of ROS 2 Jazzy's own build outputs.
"""
from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from typing import Any

#: FieldType ids of type_description_interfaces/msg/FieldType (base types; +48 array,
#: +96 bounded sequence, +144 unbounded sequence)
BASE_TYPE_IDS = {
    "int8": 2, "uint8": 3, "int16": 4, "uint16": 5, "int32": 6, "uint32": 7, "int64": 8, "uint64": 9,
    "float32": 10, "float64": 11, "float128": 12,
    # rosidl_adapter maps .msg 'char' to IDL uint8 and 'byte' to octet (FIELD_TYPE_BYTE)
    "char": 3, "wchar": 14, "bool": 15, "byte": 16, "octet": 16,
    "string": 17, "wstring": 18,
}
NESTED_TYPE_ID = 1
BOUNDED_STRING_OFFSET = 4  # string 17 -> bounded string 21, wstring 18 -> 22
ARRAY, BOUNDED_SEQUENCE, UNBOUNDED_SEQUENCE = 48, 96, 144
EMPTY_MEMBER = "structure_needs_at_least_one_member"

Description = dict[str, Any]


def field(name: str, type_id: int, nested: str = "", capacity: int = 0, string_capacity: int = 0) -> dict:
    """One field of an individual type description (default values play no part in the hash)."""
    return {"name": name, "type": {"type_id": type_id, "capacity": capacity, "string_capacity": string_capacity,
                                   "nested_type_name": nested}}


def nested(name: str, type_name: str) -> dict:
    """A field holding one value of another type."""
    return field(name, NESTED_TYPE_ID, type_name)


def rihs01(type_name: str, describe: Callable[[str], Description]) -> str:
    """The RIHS01 hash of `type_name`; `describe(name)` gives any type's individual description
    ``{"type_name": ..., "fields": [field(...), ...]}``."""
    top = describe(type_name)
    refs: dict[str, Description] = {}
    queue = [f["type"]["nested_type_name"] for f in top["fields"] if f["type"]["nested_type_name"]]
    while queue:
        name = queue.pop()
        if name in refs:
            continue
        refs[name] = describe(name)
        queue.extend(f["type"]["nested_type_name"] for f in refs[name]["fields"] if f["type"]["nested_type_name"])
    full = {"type_description": top, "referenced_type_descriptions": [refs[n] for n in sorted(refs)]}
    # rosidl: json.dumps with these separators, no sorting, ASCII only
    text = json.dumps(full, ensure_ascii=True, allow_nan=False, separators=(", ", ": "), sort_keys=False)
    return "RIHS01_" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def service_description(srv: str) -> Description:
    """The implicit service type: its request, response and event message."""
    return {"type_name": srv, "fields": [nested("request_message", f"{srv}_Request"),
                                         nested("response_message", f"{srv}_Response"),
                                         nested("event_message", f"{srv}_Event")]}


def event_description(srv: str) -> Description:
    """The implicit ``<srv>_Event`` message (service introspection)."""
    return {"type_name": f"{srv}_Event", "fields": [
        nested("info", "service_msgs/msg/ServiceEventInfo"),
        field("request", NESTED_TYPE_ID + BOUNDED_SEQUENCE, f"{srv}_Request", capacity=1),
        field("response", NESTED_TYPE_ID + BOUNDED_SEQUENCE, f"{srv}_Response", capacity=1)]}


def action_description(action: str) -> Description:
    """The implicit action type: goal, result, feedback and its two services and feedback message."""
    return {"type_name": action, "fields": [
        nested("goal", f"{action}_Goal"), nested("result", f"{action}_Result"),
        nested("feedback", f"{action}_Feedback"), nested("send_goal_service", f"{action}_SendGoal"),
        nested("get_result_service", f"{action}_GetResult"),
        nested("feedback_message", f"{action}_FeedbackMessage")]}


def message_description(type_name: str, fields: list[tuple[str, Any]]) -> Description:
    """An individual description from rosbags' field definitions ``[(name, (nodetype, ...)), ...]``."""
    from rosbags.typesys.base import Nodetype

    def one(name: str, desc: Any) -> dict:
        offset, capacity = 0, 0
        kind, rest = desc
        if kind == Nodetype.ARRAY:
            (kind, rest), capacity = rest
            offset = ARRAY
        elif kind == Nodetype.SEQUENCE:
            (kind, rest), capacity = rest
            offset = BOUNDED_SEQUENCE if capacity else UNBOUNDED_SEQUENCE
        if kind == Nodetype.NAME:
            return field(name, NESTED_TYPE_ID + offset, rest, capacity)
        base, bound = rest
        tid = BASE_TYPE_IDS[base]
        if base in ("string", "wstring") and bound:
            return field(name, tid + BOUNDED_STRING_OFFSET + offset, capacity=capacity, string_capacity=bound)
        return field(name, tid + offset, capacity=capacity)

    members = [one(n, d) for n, d in fields] or [field(EMPTY_MEMBER, BASE_TYPE_IDS["uint8"])]
    return {"type_name": type_name, "fields": members}
