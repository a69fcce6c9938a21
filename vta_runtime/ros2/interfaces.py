"""The ROS 2 interfaces the bridge speaks: definitions, CDR payloads and type hashes.

Messages and CDR come from rosbags (pure Python, maintained, with ROS 2 Jazzy's core message
definitions built in); services, actions and Nav2 types are added from the .srv/.action files in
``definitions/`` (and any directory a mapping file names). Type hashes: :mod:`.typehash`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .typehash import (Description, action_description, event_description, message_description, rihs01,
                       service_description)

DEFINITIONS_DIR = Path(__file__).resolve().parent / "definitions"
SEPARATOR = "---"


class CdrError(ValueError):
    """A payload that is not a valid CDR encoding of the expected type."""


class InterfaceError(ValueError):
    """An unknown type, or a definition file that does not parse."""


def _split(text: str, parts: int, origin: str) -> list[str]:
    chunks: list[list[str]] = [[]]
    for line in text.splitlines():
        if line.strip() == SEPARATOR:
            chunks.append([])
        else:
            chunks[-1].append(line)
    if len(chunks) != parts:
        raise InterfaceError(f"{origin}: expected {parts} parts separated by '---', found {len(chunks)}")
    return ["\n".join(c) for c in chunks]


class Interfaces:
    """A rosbags type store of ROS 2 Jazzy plus the services and actions the bridge uses."""

    def __init__(self, extra_dirs: list[str | Path] | tuple = ()) -> None:
        from rosbags.typesys import Stores, get_typestore

        self.store = get_typestore(Stores.ROS2_JAZZY)
        self.services: set[str] = set()
        self.actions: set[str] = set()
        self._hashes: dict[str, str] = {}
        for d in (DEFINITIONS_DIR, *extra_dirs):
            self.load_dir(d)

    # ---- definitions ----------------------------------------------------------------------------
    def load_dir(self, root: str | Path) -> None:
        """Add every ``<pkg>/<msg|srv|action>/<Name>.<ext>`` file under `root`."""
        root = Path(root)
        if not root.is_dir():
            raise InterfaceError(f"{root}: no such interface directory")
        for path in sorted(root.glob("*/*/*")):
            pkg, kind, ext = path.parent.parent.name, path.parent.name, path.suffix.lstrip(".")
            if kind != ext or kind not in ("msg", "srv", "action"):
                continue
            name = f"{pkg}/{kind}/{path.stem}"
            text = path.read_text(encoding="utf-8")
            {"msg": self.add_msg, "srv": self.add_srv, "action": self.add_action}[kind](name, text)

    def add_msg(self, name: str, text: str) -> None:
        """Register one message type from .msg text."""
        from rosbags.typesys import get_types_from_msg

        try:
            # parsed as 'pkg/msg/X' so that a relative field type ('GoalInfo') means the package's
            # message, as in ROS 2; filed under its own name ('pkg/srv/X_Request', 'pkg/action/...')
            pkg, _kind, short = name.split("/")
            (_got, defs), = get_types_from_msg(text, f"{pkg}/msg/{short}").items()
            self.store.register({name: defs})
        except Exception as exc:  # rosbags raises its own parser errors
            raise InterfaceError(f"{name}: {exc}") from None
        self._hashes.clear()

    def add_srv(self, name: str, text: str) -> None:
        """Register a service: its request and response messages."""
        request, response = _split(text, 2, name)
        self.add_msg(f"{name}_Request", request)
        self.add_msg(f"{name}_Response", response)
        self.services.add(name)

    def add_action(self, name: str, text: str) -> None:
        """Register an action: goal, result, feedback, and the services and message rcl_action makes of them."""
        goal, result, feedback = _split(text, 3, name)
        self.add_msg(f"{name}_Goal", goal)
        self.add_msg(f"{name}_Result", result)
        self.add_msg(f"{name}_Feedback", feedback)
        self.add_srv(f"{name}_SendGoal", f"unique_identifier_msgs/UUID goal_id\n{name}_Goal goal\n---\n"
                                         "bool accepted\nbuiltin_interfaces/Time stamp")
        self.add_srv(f"{name}_GetResult", f"unique_identifier_msgs/UUID goal_id\n---\nint8 status\n{name}_Result result")
        self.add_msg(f"{name}_FeedbackMessage", f"unique_identifier_msgs/UUID goal_id\n{name}_Feedback feedback")
        self.actions.add(name)

    def knows(self, name: str) -> bool:
        return name in self.store.fielddefs or name in self.services or name in self.actions

    # ---- type hashes ----------------------------------------------------------------------------
    def describe(self, name: str) -> Description:
        """The individual type description of a message, service, service event or action."""
        if name in self.actions:
            return action_description(name)
        if name in self.services:
            return service_description(name)
        if name.endswith("_Event") and name[: -len("_Event")] in self.services:
            return event_description(name[: -len("_Event")])
        try:
            _consts, fields = self.store.fielddefs[name]
        except KeyError:
            raise InterfaceError(f"unknown ROS 2 type {name!r}") from None
        return message_description(name, fields)

    def type_hash(self, name: str) -> str:
        """The RIHS01 hash rmw_zenoh puts in the keys of `name` (a message, service or action type)."""
        h = self._hashes.get(name)
        if h is None:
            h = self._hashes[name] = rihs01(name, self.describe)
        return h

    # ---- values and CDR ---------------------------------------------------------------------------
    def build(self, name: str, value: Any = None) -> Any:
        """A message of type `name` from a (possibly partial, nested) dict; missing fields are zero."""
        if value is not None and not isinstance(value, dict):
            return value  # already a message object
        try:
            _consts, fields = self.store.fielddefs[name]
        except KeyError:
            raise InterfaceError(f"unknown ROS 2 message type {name!r}") from None
        data = dict(value or {})
        unknown = set(data) - {f for f, _ in fields}
        if unknown:
            raise InterfaceError(f"{name} has no field(s) {', '.join(sorted(unknown))}")
        args = {f: self._field_value(desc, data.get(f)) for f, desc in fields}
        return self.store.types[name](**args)

    def _field_value(self, desc: Any, value: Any) -> Any:
        from rosbags.typesys.base import Nodetype

        kind, rest = desc
        if kind == Nodetype.NAME:
            return self.build(rest, value)
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            (sub_kind, sub_rest), size = rest
            if sub_kind == Nodetype.BASE and sub_rest[0] not in ("string", "wstring"):
                dtype = _NUMPY.get(sub_rest[0], np.uint8)
                n = size if kind == Nodetype.ARRAY else 0
                arr = np.zeros(n, dtype=dtype) if value is None else np.asarray(value, dtype=dtype)
                return arr
            items = list(value or [])
            if kind == Nodetype.ARRAY and not items:
                items = [None] * size
            return [self._field_value((sub_kind, sub_rest), v) for v in items]
        base = rest[0]
        if value is None:
            return "" if base in ("string", "wstring") else False if base == "bool" else \
                0.0 if base.startswith("float") else 0
        return value

    def encode(self, name: str, value: Any = None) -> bytes:
        """CDR (little endian, with its encapsulation header) of a message of type `name`."""
        msg = self.build(name, value)
        try:
            return bytes(self.store.serialize_cdr(msg, name))
        except Exception as exc:
            raise CdrError(f"cannot encode {name}: {exc}") from None

    def decode(self, name: str, payload: bytes) -> Any:
        """The message of type `name` in a CDR payload; CdrError for anything that is not one."""
        if len(payload) < 4 or payload[0] != 0 or payload[1] not in (0, 1):
            raise CdrError(f"{name}: not a CDR payload ({len(payload)} bytes, header {payload[:4].hex()})")
        try:
            return self.store.deserialize_cdr(payload, name)
        except Exception as exc:  # truncated, absurd lengths, bad UTF-8: all the same to the caller
            raise CdrError(f"{name}: {type(exc).__name__}: {exc}") from None


_NUMPY = {"bool": np.bool_, "byte": np.uint8, "octet": np.uint8, "char": np.uint8, "int8": np.int8,
          "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
          "int64": np.int64, "uint64": np.uint64, "float32": np.float32, "float64": np.float64}
